#!/usr/bin/env bash
# The rover's mobility on simulated tracks: a hub, the rover daemon (`rosad --sim`) and
# `rosa rover` driving modes 3, 7 (forward and tail first) and 6, a geofence refusal and a
# watchdog stop. Exits non-zero when anything does not behave.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA="$BUILD/apps/rosa/rosa"
ROSAD="$BUILD/apps/rosad/rosad"
for program in "$ROSA" "$ROSAD"; do
    [[ -x "$program" ]] || { echo "demo-rover: $program is not built (BUILD=$BUILD)" >&2; exit 1; }
done

work=$(mktemp -d /tmp/rosa-demo-rover.XXXXXX)
pids=()
cleanup() {
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
    rm -rf "$work"
}
trap cleanup EXIT

say() { echo "demo-rover: $*"; }
fail() { echo "demo-rover: FAILED: $*" >&2; exit 1; }

head -c 32 /dev/urandom | base64 > "$work/secret"
chmod 600 "$work/secret"
cat > "$work/rosad.json" <<JSON
{"modules": {"marker": {"enabled": false},
             "mobility": {"tether_reach_mm": 15000, "watchdog_timeout_ms": 800}}}
JSON

"$ROSA" hub --listen 127.0.0.1:0 --secret-file "$work/secret" > "$work/hub.log" 2>&1 &
pids+=($!)
port=""
for _ in $(seq 100); do
    port=$(grep -o 'listening on 127.0.0.1:[0-9]*' "$work/hub.log" | head -1 | sed 's/.*://' || true)
    [[ -n "$port" ]] && break
    sleep 0.05
done
[[ -n "$port" ]] || fail "the hub did not start: $(cat "$work/hub.log")"
say "hub listening on 127.0.0.1:$port"

"$ROSAD" --hub "127.0.0.1:$port" --secret-file "$work/secret" --sim --config "$work/rosad.json" \
    > "$work/rosad.log" 2>&1 &
pids+=($!)
rover=("$ROSA" rover --hub "127.0.0.1:$port" --secret-file "$work/secret")
for _ in $(seq 50); do
    "${rover[@]}" status --json > "$work/status.json" 2>/dev/null && break
    sleep 0.1
done
grep -q '"state"' "$work/status.json" || fail "rosad did not publish a status: $(tail -5 "$work/rosad.log")"
say "rover daemon up on simulated tracks; it starts at the lander, facing +Y"

# One status document per snapshot (each `rosa rover` call connects afresh), fields from it.
snapshot() { "${rover[@]}" status --json > "$work/status.json" 2>/dev/null; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$work/status.json" "$1"; }
where() { snapshot; say "  now at X $(field x_mm) mm, Y $(field y_mm) mm, heading $(field heading_deg) deg"; }

say "mode 3: straight ahead 300 mm at 300 mm/s ..."
"${rover[@]}" drive straight --speed 300 --distance 300 --wait 2>/dev/null | sed 's/^/  rover: /'
where

say "mode 7: face the point (500, 800) turning on the spot, then drive to it ..."
"${rover[@]}" drive face --x 500 --y 800 --speed 300 --omega 90 --wait 2>/dev/null | sed 's/^/  rover: /'
where

say "mode 6: along an arc to (500, 1500) ..."
"${rover[@]}" drive arc-to --x 500 --y 1500 --speed 300 --wait 2>/dev/null | sed 's/^/  rover: /'

say "geofence: asking for 20 m straight ahead (the tether reaches 15 m) ..."
if "${rover[@]}" drive straight --speed 200 --distance 20000 --wait 2> "$work/refusal" > /dev/null; then
    fail "the geofence let a 20 m drive through"
fi
say "  refused, as it must be: $(sed 's/^rosa: //' "$work/refusal" | grep -v 'hub client' | head -1)"

say "watchdog: drive without keep-alives (no --wait) and let the link go quiet ..."
"${rover[@]}" drive basic --left 80 --right 80 > /dev/null 2>&1
sleep 1.2
snapshot
reason=$(field last_stop_reason)
[[ "$reason" == *watchdog* ]] || fail "the watchdog did not stop the rover (last stop: '$reason')"
say "  the rover stopped by itself: $reason"

say "mode 7 tail first: back up to the lander (0, 0), rewinding the tether ..."
"${rover[@]}" drive face --x 0 --y 0 --tail-first --speed 300 --omega 90 --wait 2>/dev/null \
    | sed 's/^/  rover: /'
snapshot
distance=$(field distance_from_lander_mm)
python3 -c "import sys; sys.exit(0 if float('$distance') <= 25 else 1)" \
    || fail "the rover ended $distance mm from the lander"
say "  back at the lander: $distance mm from it, state $(field state)"
say "all mobility checks passed"
