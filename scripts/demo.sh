#!/usr/bin/env bash
# The suite's main job on simulated hardware, from one command: sets up the machine,
# builds the programs, then runs the mission of the thesis's Table 5 on one simulated world
# (hub, rosad with simulated tracks and marker board, the PTU-46 on a pseudo-terminal, the
# two lander cameras): the rover drives to 16 stops straight ahead of the lander, 1 m to
# 13 m; at each the lander tracks it with the PTU, localizes its LEDs by stereo and sends
# the fix to the rover. It prints where the report is (report.json, stops.csv,
# summary.html, plots, every stop's capture set).
#
#   scripts/demo.sh                 the line mission (about 4 minutes after the build)
#   ROUTE=route1 scripts/demo.sh    another route (line, route1, route2, short)
#   scripts/demo.sh --parts         also each part alone against its simulator (PTU,
#                                   localization, hub, marker board, drive modes)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
export BUILD=${BUILD:-build/release}
route=${ROUTE:-line}

"$root/scripts/setup.sh"
cmake -S "$root" -B "$root/$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$root/$BUILD" -j"${ROSA_JOBS:-2}"

failed=()
if [ "${1:-}" = "--parts" ]; then
  for part in ptu localize hub marker rover; do
    echo
    echo "================ $part ================"
    if "$root/scripts/demo-$part.sh"; then
      echo "---- $part: done"
    else
      echo "---- $part: FAILED"
      failed+=("$part")
    fi
  done
fi

echo
echo "================ mission: $route ================"
out="$root/out/mission-$route-$(date +%Y%m%d-%H%M%S)"
if "$root/$BUILD/apps/rosa/rosa" mission --sim --route "$route" --out "$out"; then
  echo "---- mission: done"
else
  echo "---- mission: FAILED (the report says which stops: $out/summary.html)"
  failed+=(mission)
fi

echo
if [ ${#failed[@]} -gt 0 ]; then
  echo "demo: failed: ${failed[*]}"
  exit 1
fi
echo "demo: the mission ran on the simulated hardware; report: $out/summary.html"
