#!/usr/bin/env bash
# The PTU slice on simulated hardware: starts `rosa ptu-sim` on a pty, drives it through
# the real driver with `rosa ptu` (status, a move with --wait, a refused move that does not
# move, halt, a raw command), says what happened, and cleans up.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${BUILD:-build/release}"
case "$BUILD" in /*) ;; *) BUILD="$ROOT/$BUILD" ;; esac
ROSA="$BUILD/apps/rosa/rosa"
[[ -x "$ROSA" ]] || { echo "demo-ptu: $ROSA not found; build first (BUILD=$BUILD)" >&2; exit 1; }

WORK="$(mktemp -d "${TMPDIR:-/tmp}/rosa-demo-ptu.XXXXXX")"
LINK="$WORK/ptu"
SIM_PID=""
cleanup() {
    if [[ -n "$SIM_PID" ]] && kill -0 "$SIM_PID" 2>/dev/null; then
        kill -TERM "$SIM_PID" 2>/dev/null || true
        wait "$SIM_PID" 2>/dev/null || true
    fi
    rm -rf "$WORK"
}
trap cleanup EXIT INT TERM

say() { printf '\n== %s\n' "$*"; }
fail() { echo "demo-ptu: FAILED: $*" >&2; exit 1; }
json() { python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }

say "Starting the PTU-46-70 simulator (10x time scale, junk in the line at start) on $LINK"
"$ROSA" ptu-sim --link "$LINK" --time-scale 10 --reset-seconds 20 --fault junk >"$WORK/sim.log" 2>&1 &
SIM_PID=$!
for _ in $(seq 100); do [[ -L "$LINK" ]] && break; sleep 0.05; done
[[ -L "$LINK" ]] || fail "the simulator did not create $LINK"
head -1 "$WORK/sim.log"

say "Status through the real driver (it drains the junk, turns echo off, asks for limits)"
"$ROSA" ptu --port "$LINK" status || fail "status"

say "Move to pan 30°, tilt -10° and wait until the motion has ended"
START=$(date +%s.%N)
MOVE=$("$ROSA" ptu --port "$LINK" move --pan 30 --tilt -10 --wait --json) || fail "move"
END=$(date +%s.%N)
PAN=$(echo "$MOVE" | json "round(d['pan_deg'],3)")
TILT=$(echo "$MOVE" | json "round(d['tilt_deg'],3)")
echo "arrived at pan ${PAN}°, tilt ${TILT}° after $(python3 -c "print(round($END-$START,2))") s real time (2.3 s of PTU time)"
python3 -c "import sys; sys.exit(0 if abs($PAN-30)<0.01 and abs($TILT+10)<0.01 else 1)" || fail "did not arrive"

say "Ask for pan 200°: outside the limits, so the driver must refuse it and send nothing"
if REFUSED=$("$ROSA" ptu --port "$LINK" move --pan 200 --json 2>"$WORK/refused.err"); then
    fail "a pan of 200° was accepted"
fi
cat "$WORK/refused.err"
AFTER=$("$ROSA" ptu --port "$LINK" status --json | json "round(d['pan_deg'],3)")
echo "the PTU is still at pan ${AFTER}°"
python3 -c "import sys; sys.exit(0 if abs($AFTER-30)<0.01 else 1)" || fail "the refused move moved the PTU"

say "Slow the pan down (raw PS200: 200 positions/s), start a long move to pan -120° and halt it on the way"
"$ROSA" ptu --port "$LINK" raw PS200 >/dev/null || fail "raw PS200"
"$ROSA" ptu --port "$LINK" move --pan -120 >/dev/null || fail "long move"
sleep 0.3
"$ROSA" ptu --port "$LINK" halt || fail "halt"
sleep 0.3
HALTED=$("$ROSA" ptu --port "$LINK" status --json | json "round(d['pan_deg'],2)")
echo "pan stopped at ${HALTED}°, short of -120°"
python3 -c "import sys; sys.exit(0 if $HALTED > -119 else 1)" || fail "halt did not stop the pan"
"$ROSA" ptu --port "$LINK" raw PS1000 >/dev/null || fail "raw PS1000"

say "A raw controller command: V (firmware version), then an illegal one, POS"
"$ROSA" ptu --port "$LINK" raw V || fail "raw V"
if "$ROSA" ptu --port "$LINK" raw POS 2>/dev/null; then fail "POS was accepted"; fi
echo "(the controller answered POS with an error, as a real PTU-46 does)"

say "Stopping the simulator"
kill -TERM "$SIM_PID"
wait "$SIM_PID" || true
SIM_PID=""
[[ ! -e "$LINK" ]] || fail "the simulator left $LINK behind"
echo "simulator stopped and removed its link"
say "PTU demo finished: all steps behaved as expected"
