#!/usr/bin/env bash
# The suite's main job on simulated hardware, from one command: sets up the machine,
# builds the programs, then runs each part of the mission against its simulator and
# says what happened:
#   1. the PTU: simulator on a pseudo-terminal, driven through the real driver;
#   2. localization: stereo captures of the rover rendered by the simulated lander
#      cameras, then localized;
#   3. the hub: modules connecting, registering, messaging;
#   4. the marker board: through the hub, the rover daemon and the board simulator;
#   5. the rover: drive modes on simulated tracks, through the hub and the rover daemon.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
export BUILD=${BUILD:-build/release}

"$root/scripts/setup.sh"
cmake -S "$root" -B "$root/$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$root/$BUILD" -j"${ROSA_JOBS:-2}"

parts=(ptu localize hub marker rover)
failed=()
for part in "${parts[@]}"; do
  script="$root/scripts/demo-$part.sh"
  echo
  echo "================ $part ================"
  if "$script"; then
    echo "---- $part: done"
  else
    echo "---- $part: FAILED"
    failed+=("$part")
  fi
done

echo
if [ ${#failed[@]} -gt 0 ]; then
  echo "demo: failed parts: ${failed[*]}"
  exit 1
fi
echo "demo: every part ran on the simulated hardware"
