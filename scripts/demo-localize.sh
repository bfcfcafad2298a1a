#!/usr/bin/env bash
# Localization on the simulated lander cameras: render a scene, localize it, compare.
#   BUILD=build/release scripts/demo-localize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA="$BUILD/apps/rosa/rosa"
CALIB=data/calib/thesis-lander.yaml
[[ -x "$ROSA" ]] || { echo "demo-localize: $ROSA not built" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

echo "== The rover stops 3.5 m ahead of the lander, 0.4 m to the side, heading 150 deg."
echo "   The simulated cameras image its LEDs one at a time (PTU aimed as the tracker does):"
"$ROSA" render --calib "$CALIB" --rover -3500,400,150 --aim --seed 7 --out "$WORK/stop"
echo
echo "== Localization (Gaussian-fit centroids, undistorted, refined):"
"$ROSA" localize --calib "$CALIB" "$WORK/stop"
echo
echo "== The thesis's method on the same images (plain centroid, distortion ignored):"
"$ROSA" localize --calib "$CALIB" --method thesis "$WORK/stop"
echo
"$ROSA" localize --calib "$CALIB" --json "$WORK/stop" > "$WORK/ours.json"
python3 - "$WORK/ours.json" "$WORK/stop/capture.json" <<'PY'
import json, math, sys
ours = json.load(open(sys.argv[1])); truth = json.load(open(sys.argv[2]))["truth"]
m = ours["rover"]["base_mm"]; t = truth["leds"]["middle"]["base_mm"]
err = math.dist(m, t)
print(f"== Truth: middle LED at ({t[0]:.1f}, {t[1]:.1f}, {t[2]:.1f}) mm, heading {truth['rover']['heading_deg']} deg")
print(f"   Measured position is {err:.1f} mm off ({100*err/math.hypot(*t):.3f} % of the distance),"
      f" heading {ours['rover']['heading_deg']} deg")
if err > 20: sys.exit("demo-localize: position error too large")
PY
echo
echo "== A recorded capture set (data/recordings/line-07.0m, 7 m out):"
"$ROSA" localize --calib "$CALIB" data/recordings/line-07.0m
echo
echo "== A capture in which the rover is out of view: the middle LED fails, exit status 1:"
"$ROSA" render --calib "$CALIB" --rover -3000,0,180 --pan 90 --tilt -20 --leds middle --seed 3 --out "$WORK/away" 2>/dev/null >/dev/null
if "$ROSA" localize --calib "$CALIB" "$WORK/away"; then
  echo "demo-localize: expected a failure" >&2; exit 1
else
  echo "   (exit status $? as expected)"
fi
echo
echo "demo-localize: OK"
