#!/usr/bin/env bash
# The marker board slice on simulated hardware: the board simulator on a pty, the hub,
# rosad driving the board, commands sent through the hub, the board's state read back,
# and rosad's idle CPU and memory. Usage: BUILD=build/release scripts/demo-marker.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA=$BUILD/apps/rosa/rosa
ROSAD=$BUILD/apps/rosad/rosad
IDLE_SECONDS=${IDLE_SECONDS:-5}
for program in "$ROSA" "$ROSAD"; do
  [[ -x $program ]] || { echo "demo-marker: $program is not built" >&2; exit 1; }
done

WORK=$(mktemp -d /tmp/rosa-demo-marker.XXXXXX)
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

say() { echo "demo-marker: $*"; }
# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local deadline=$((SECONDS + $1)); shift
  until "$@" >/dev/null 2>&1; do
    (( SECONDS < deadline )) || return 1
    sleep 0.1
  done
}

SECRET=$WORK/hub.secret
head -c 32 /dev/urandom | base64 > "$SECRET"
chmod 600 "$SECRET"
PORT=$((20000 + RANDOM % 20000))
HUB=127.0.0.1:$PORT
HUBCTL=("$ROSA" hubctl --hub "$HUB" --secret-file "$SECRET")

say "starting the marker board simulator on $WORK/marker (2400 8N1, line noise at start)"
"$ROSA" marker-sim --link "$WORK/marker" --fault junk --log-level warn > "$WORK/sim.log" 2>&1 &
PIDS+=($!)
wait_for 5 test -e "$WORK/marker" || { say "the simulator did not start"; cat "$WORK/sim.log"; exit 1; }

say "starting the hub on $HUB"
"$ROSA" hub --listen "$HUB" --secret-file "$SECRET" --log-level warn > "$WORK/hub.log" 2>&1 &
PIDS+=($!)
wait_for 5 "${HUBCTL[@]}" list || { say "the hub did not start"; cat "$WORK/hub.log"; exit 1; }

cat > "$WORK/rosad.json" <<JSON
{"hub": "$HUB", "secret_file": "$SECRET", "log_level": "warn",
 "modules": {"marker": {"port": "$WORK/marker"}, "mobility": {"enabled": false}}}
JSON
say "starting rosad (marker module on $WORK/marker)"
"$ROSAD" --config "$WORK/rosad.json" > "$WORK/rosad.log" 2>&1 &
ROSAD_PID=$!
PIDS+=($ROSAD_PID)
board_state() {
  "${HUBCTL[@]}" subscribe --major 101 --minor 1 --from rosad --count 1 --wait 5 2>/dev/null
}
# The LEDs of a published state, one word per LED: "rear=on:0 middle=off:90 front=on:200".
leds_of() {
  python3 - "$1" 2>/dev/null <<'PY' || echo "unreadable"
import json, sys
doc = json.loads(json.loads(sys.argv[1])["data"])
if doc["board"] != "ok":
    print("lost")
else:
    leds = doc["leds"]
    print(" ".join(f"{n}={'on' if leds[n]['on'] else 'off'}:{leds[n]['brightness']}"
                   for n in ("rear", "middle", "front")))
PY
}
wait_for 10 board_state || { say "rosad did not publish the board's state"; cat "$WORK/rosad.log"; exit 1; }

send() {
  "${HUBCTL[@]}" send --to rosad --major 100 --minor 1 --data "$1" > /dev/null
}
say "through the hub: front LED to brightness 200 and on, middle LED to 90 (left off), rear on"
send '{"led": "front", "brightness": 200, "on": true}'
send '{"led": "middle", "brightness": 90}'
send '{"led": "rear", "on": true}'

# The board's state as rosad publishes it (it reads it from the board), until it matches.
expected="rear=on:0 middle=off:90 front=on:200"
state=""; leds=""
deadline=$((SECONDS + 10))
while (( SECONDS < deadline )); do
  state=$(board_state || true)
  leds=$(leds_of "$state")
  [[ $leds == "$expected" ]] && break
done
if [[ $leds != "$expected" ]]; then
  say "FAILED: the board reports $leds, not $expected"
  exit 1
fi
say "the board reports, read back through rosad and the hub:"
python3 - "$state" <<'PY'
import json, sys
doc = json.loads(json.loads(sys.argv[1])["data"])
for name in ("rear", "middle", "front"):
    led = doc["leds"][name]
    print(f"demo-marker:   {name:6} LED {'on ' if led['on'] else 'off'}  brightness {led['brightness']}")
print(f"demo-marker:   (board on {doc['port']})")
PY

say "measuring rosad at idle for ${IDLE_SECONDS} s"
ticks() { awk '{print $14 + $15}' "/proc/$ROSAD_PID/stat"; }
hz=$(getconf CLK_TCK)
before=$(ticks); start=$(date +%s.%N)
sleep "$IDLE_SECONDS"
after=$(ticks); end=$(date +%s.%N)
rss=$(awk '/VmRSS/ {print $2}' "/proc/$ROSAD_PID/status")
python3 - "$before" "$after" "$start" "$end" "$hz" "$rss" <<'PY'
import sys
b, a, s, e, hz, rss = map(float, sys.argv[1:])
print(f"demo-marker: rosad idle: {100 * (a - b) / hz / (e - s):.2f} % of one core, "
      f"resident memory {rss / 1024:.1f} MiB")
PY

say "stopping rosad with SIGTERM"
kill -TERM "$ROSAD_PID"
status=0; wait "$ROSAD_PID" || status=$?
[[ $status == 0 ]] || { say "FAILED: rosad exited with $status"; cat "$WORK/rosad.log"; exit 1; }
say "done: the board was driven through the hub and read back; rosad stopped cleanly"
