#!/usr/bin/env bash
# Regenerates data/recordings/ deterministically with `rosa render --seed` (default realism,
# thesis calibration): the thesis's experiments (docs/capture-format.md lists the sets).
# Frames are stored as crops around the LEDs (`--crop`), the very pixels of the whole
# frames, so that all of them fit in a few MiB.
#   BUILD=build/release scripts/make-recordings.sh [--force]
# --force removes the existing sets first; without it an existing set is an error.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA="$BUILD/apps/rosa/rosa"
CALIB=data/calib/thesis-lander.yaml
OUT=${OUT:-data/recordings}
CROP=16
[[ -x "$ROSA" ]] || { echo "make-recordings: $ROSA not built" >&2; exit 1; }

SETS=()  # name  rover X,Y,HEADING  LEDs  PTU-and-capture-options  seed
seed=100
# Table 5: the line ahead of the lander, rover 45 degrees off the line of sight.
for d in 1.0 1.5 2.0 2.5 3.0 3.5 4.0 5.0 6.0 7.0 8.0 9.0 10.0 11.0 12.0 13.0; do
  mm=$(awk "BEGIN{printf \"%d\", -1000*$d}")
  SETS+=("$(printf 'line-%04.1fm' "$d") $mm,0,135 rear,middle,front --aim $((seed++))")
done
# The side lines 0.5 m either side, driving straight away: LEDs along the line of sight.
for side in left:-500 right:500; do
  for d in 1.0 1.5 2.0 2.5 3.0 3.5 4.0; do
    mm=$(awk "BEGIN{printf \"%d\", -1000*$d}")
    SETS+=("side-${side%%:*}-$(printf '%03.1fm' "$d") $mm,${side##*:},180 rear,middle,front --aim $((seed++))")
  done
done
# Table 7: five captures at three near points, 8 exposures of each state.
for d in 1.5 2.0 2.5; do
  mm=$(awk "BEGIN{printf \"%d\", -1000*$d}")
  for k in 1 2 3 4 5; do
    SETS+=("repeat-${d}m-$k $mm,0,135 middle --aim,--exposures=8 $((seed++))")
  done
done
# Appendix A: points seen from pan 0 and pan 10 degrees at tilt -30 degrees.
for p in 1.7:-1700,-350 2.0:-2000,-500 2.3:-2300,-650; do
  for pan in 0 10; do
    SETS+=("appendix-a-${p%%:*}m-pan$(printf '%02d' "$pan") ${p##*:},135 middle --pan=$pan,--tilt=-30 $((seed++))")
  done
done

if [[ "${1:-}" == "--force" ]]; then
  for s in "${SETS[@]}"; do read -r name _ <<<"$s"; rm -rf "${OUT:?}/$name"; done
fi
mkdir -p "$OUT"
for s in "${SETS[@]}"; do
  read -r name rover leds options seed <<<"$s"
  # shellcheck disable=SC2086
  "$ROSA" render --calib "$CALIB" --rover "$rover" --leds "$leds" ${options//,/ } \
    --crop "$CROP" --seed "$seed" --out "$OUT/$name" >/dev/null
done
echo "${#SETS[@]} sets, $(du -sh --apparent-size "$OUT" | cut -f1)"
