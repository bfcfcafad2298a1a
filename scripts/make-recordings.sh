#!/usr/bin/env bash
# Regenerates data/recordings/ deterministically with `rosa render --seed` (default
# realism, thesis calibration). The sets are a budgeted subset of the thesis's experiments
# (docs/capture-format.md explains the choice); the full experiments are rendered in memory
# by bench/localization_eval.
#   BUILD=build/release scripts/make-recordings.sh [--force]
# --force removes the existing sets first; without it an existing set is an error.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA="$BUILD/apps/rosa/rosa"
CALIB=data/calib/thesis-lander.yaml
OUT=${OUT:-data/recordings}
[[ -x "$ROSA" ]] || { echo "make-recordings: $ROSA not built" >&2; exit 1; }

# name            rover X,Y,HEADING   LEDs               PTU                 seed
SETS=(
  "line-01.5m     -1500,0,135         rear,middle,front  --aim               101"
  "line-04m       -4000,0,135         middle             --aim               102"
  "line-07m       -7000,0,135         middle,front       --aim               103"
  "line-13m       -13000,0,135        middle             --aim               104"
  "side-left-02m  -2000,-500,180      middle,front       --aim               105"
  "repeat-02m-1   -2000,0,135         middle             --aim               201"
  "repeat-02m-2   -2000,0,135         middle             --aim               202"
  "repeat-02m-3   -2000,0,135         middle             --aim               203"
  "repeat-02m-4   -2000,0,135         middle             --aim               204"
  "repeat-02m-5   -2000,0,135         middle             --aim               205"
  "appendix-a-pan00 -1700,-350,135    middle             --pan=0,--tilt=-30  301"
  "appendix-a-pan10 -1700,-350,135    middle             --pan=10,--tilt=-30 302"
)

if [[ "${1:-}" == "--force" ]]; then
  for s in "${SETS[@]}"; do read -r name _ <<<"$s"; rm -rf "${OUT:?}/$name"; done
fi
mkdir -p "$OUT"
for s in "${SETS[@]}"; do
  read -r name rover leds ptu seed <<<"$s"
  # shellcheck disable=SC2086
  "$ROSA" render --calib "$CALIB" --rover "$rover" --leds "$leds" ${ptu//,/ } \
    --seed "$seed" --out "$OUT/$name"
done
du -sh "$OUT"
