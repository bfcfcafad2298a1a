#!/usr/bin/env bash
# Builds the Debian packages from a build directory and installs rosa-rover into a clean
# Debian 12 root booted under systemd (systemd-nspawn), then checks that rosad runs there
# as the system user rosa (docs/installing.md, "The clean-root check").
#   scripts/check-packages.sh [BUILD_DIR]      (default build/release; built if needed)
# Environment:
#   ROSA_CLEAN_ROOT=DIR   a debootstrapped bookworm root with systemd, systemd-sysv, dbus;
#                         only ever copied, never changed (default: made once with
#                         debootstrap in build/clean-root/bookworm)
#   ROSA_KEEP_TRIAL=1     keep the booted copy's folder afterwards, for a look
# Needs root (debootstrap, nspawn) and the network to the Debian archive (the package's
# dependencies are downloaded into the copy first; rosad then runs without a network, so
# it only ever tries its configured hub address on a namespace with no route).
set -euo pipefail
root_dir=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath -m "${1:-$root_dir/build/release}")
jobs=${ROSA_JOBS:-2}
[ "$(id -u)" -eq 0 ] || { echo "check-packages: run as root (debootstrap, systemd-nspawn)" >&2; exit 2; }
start=$(date +%s)
say() { echo "== check-packages [$(( $(date +%s) - start ))s]: $*"; }

# The tools: debootstrap (the clean root), systemd-nspawn (booting it), dpkg-shlibdeps.
tools=(debootstrap systemd-container dpkg-dev file)
missing=()
for p in "${tools[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# 1. The packages: the unit and maintainer scripts carry the install prefix, so the build
#    is configured for /usr (nothing is recompiled for that).
say "packages from $build"
if [ -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root_dir" -B "$build" -DCMAKE_INSTALL_PREFIX=/usr >/dev/null
else
  cmake -S "$root_dir" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_INSTALL_PREFIX=/usr -DROSA_BUILD_BENCH=OFF -DROSA_BUILD_TESTS=OFF >/dev/null
fi
cmake --build "$build" -j"$jobs"
out=$build/packages
rm -rf "$out"
(cd "$build" && cpack -G DEB -B "$out" >"$build/cpack.log") || { cat "$build/cpack.log"; exit 1; }
rover=$(ls "$out"/rosa-rover_*.deb)
for deb in "$out"/*.deb; do
  echo "-- $(basename "$deb")"
  dpkg-deb --field "$deb" Depends Recommends | sed 's/^/   /'
done
if dpkg-deb --field "$rover" Depends | grep -qi 'libqt'; then
  echo "check-packages: rosa-rover depends on Qt" >&2; exit 1
fi

# 2. A copy of a clean Debian 12 root with systemd.
clean=${ROSA_CLEAN_ROOT:-$root_dir/build/clean-root/bookworm}
if [ ! -x "$clean/lib/systemd/systemd" ]; then
  [ -z "${ROSA_CLEAN_ROOT:-}" ] || { echo "check-packages: $clean has no systemd" >&2; exit 1; }
  say "debootstrap bookworm into $clean (once)"
  rm -rf "$clean.tmp"
  mkdir -p "$(dirname "$clean")"
  debootstrap --variant=minbase --include=systemd,systemd-sysv,dbus bookworm "$clean.tmp" \
    http://deb.debian.org/debian >"$clean.log" 2>&1 || { tail -20 "$clean.log"; exit 1; }
  mv "$clean.tmp" "$clean"
fi
logs=$build/check-packages  # the copy, and the fetch, boot and install logs of the last run
mkdir -p "$logs"
trial=$logs/trial-$$
machine=rosa-check-$$
nspawn_pid=
cleanup() {
  if [ -n "$nspawn_pid" ] && kill -0 "$nspawn_pid" 2>/dev/null; then
    kill "$nspawn_pid"  # nspawn shuts the container's systemd down
    for _ in $(seq 1 30); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 1; done
    kill -9 "$nspawn_pid" 2>/dev/null || true
  fi
  if [ -z "${ROSA_KEEP_TRIAL:-}" ]; then rm -rf "$trial"; fi
}
trap cleanup EXIT
say "copying the clean root $clean to $trial"
cp -a "$clean" "$trial"
mkdir -p "$trial/root/packages"
cp "$rover" "$trial/root/packages/"
deb=/root/packages/$(basename "$rover")
nspawn=(systemd-nspawn --quiet --register=no --keep-unit -D "$trial" --machine "$machine")

# 3. The package's dependencies, fetched with the network but without booting.
say "fetching rosa-rover's dependencies into the copy"
"${nspawn[@]}" --pipe sh -c "apt-get update -qq && \
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --download-only $deb" >"$logs/fetch.log" 2>&1 ||
  { tail -30 "$logs/fetch.log"; exit 1; }

# 4. Boot it (systemd as PID 1, no network), install the package, and look at rosad.
say "booting the copy under systemd"
"${nspawn[@]}" --boot --private-network --console=passive >"$logs/boot.log" 2>&1 &
nspawn_pid=$!
init_pid=
for _ in $(seq 1 60); do
  init_pid=$(pgrep -P "$nspawn_pid" | head -1 || true)
  if [ -n "$init_pid" ]; then
    state=$(nsenter -t "$init_pid" -a systemctl is-system-running 2>/dev/null || true)
    case "$state" in running|degraded) break ;; esac
  fi
  sleep 1
done
[ -n "$init_pid" ] || { cat "$logs/boot.log"; echo "check-packages: the copy did not boot" >&2; exit 1; }
inside() { nsenter -t "$init_pid" -a "$@"; }
echo "   system state: $(inside systemctl is-system-running || true)"
say "apt-get install $deb (under systemd, no network: from the fetched archives)"
inside env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$deb" >"$logs/install.log" 2>&1 ||
  { tail -40 "$logs/install.log"; echo "check-packages: apt-get install failed" >&2; exit 1; }
grep -E "newly installed|rosa" "$logs/install.log" | sed 's/^/   /'

say "rosad under systemd"
active=no
for _ in $(seq 1 20); do
  if inside systemctl is-active --quiet rosad; then active=yes; break; fi
  sleep 0.5
done
sleep 3  # still running a few seconds later, not restarting
inside systemctl status --no-pager --lines=8 rosad || true
enabled=$(inside systemctl is-enabled rosad || true)
state=$(inside systemctl is-active rosad || true)
restarts=$(inside systemctl show -p NRestarts --value rosad)
main_pid=$(inside systemctl show -p MainPID --value rosad)
user=$(inside stat -c %U "/proc/$main_pid" 2>/dev/null || true)
echo "   is-enabled: $enabled, is-active: $state, restarts: $restarts, user: ${user:-?}"
if [ "$active" != yes ] || [ "$state" != active ] || [ "$enabled" != enabled ] ||
   [ "$restarts" != 0 ] || [ "$user" != rosa ]; then
  echo "check-packages: FAILED: rosad is not running under systemd as rosa" >&2
  inside journalctl -u rosad --no-pager | tail -20 >&2 || true
  exit 1
fi

# 5. The other maintainer-script paths: reinstall (rosad restarted), remove (stopped,
#    configuration kept), purge (configuration and generated secret gone).
say "reinstall, remove, purge"
failed() { echo "check-packages: FAILED: $*" >&2; exit 1; }
inside env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --reinstall "$deb" >/dev/null
inside systemctl is-active --quiet rosad || failed "rosad not running after a reinstall"
[ "$(inside systemctl show -p MainPID --value rosad)" != "$main_pid" ] ||
  failed "a reinstall did not restart rosad"
inside env DEBIAN_FRONTEND=noninteractive apt-get remove -y -q rosa-rover >/dev/null
! inside systemctl is-active --quiet rosad || failed "rosad still running after remove"
inside test -e /etc/rosa/rosad.json || failed "remove deleted the configuration"
inside env DEBIAN_FRONTEND=noninteractive apt-get purge -y -q rosa-rover >/dev/null
! inside test -e /etc/rosa/rosad.json || failed "purge left /etc/rosa/rosad.json"
! inside test -e /etc/rosa/hub.secret || failed "purge left the generated hub secret"
echo "   reinstall restarted rosad; remove stopped it and kept /etc/rosa; purge removed it"
say "rosa-rover installs on a clean Debian 12 root and rosad runs under systemd: OK"
