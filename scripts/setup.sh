#!/usr/bin/env bash
# Installs every Debian 12 package the ROSA suite needs to build, test and run.
# Non-interactive and idempotent: packages already present are left alone, and apt is
# only asked when something is missing. docs/dependencies.md says why each one is here.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev clang-format
  # a compiler cache kept outside the tree, so a rebuild or a fresh clone starts warm
  ccache
  # libraries
  qtbase5-dev libqt5charts5-dev libopencv-dev libeigen3-dev libserialport-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libzmq3-dev libssl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # bench_hub starts a real NATS broker (2.9) as a child to compare the hub with
  nats-server
  # real stereo chessboard photographs we did not make (OpenCV's stereo_calib sample set)
  opencv-doc
  # seeing windows as an operator does (screenshots under Xvfb)
  xvfb xauth imagemagick fonts-dejavu-core
  # the demo scripts read the programs' --json output with python3
  python3
  # Debian packages (cpack) and the clean-root check (scripts/check-packages.sh)
  dpkg-dev file debootstrap systemd-container
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
