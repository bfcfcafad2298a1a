#!/usr/bin/env bash
# Demo of the hub: start `rosa hub`, show that a wrong secret is refused, a module
# subscribes and receives published state, a command reaches a module by name, a send to
# a missing module is refused, and the hub's list and stats.
#   BUILD=build/release scripts/demo-hub.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/release}
ROSA="$BUILD/apps/rosa/rosa"
[ -x "$ROSA" ] || { echo "demo-hub: $ROSA not found (build first, or set BUILD)"; exit 1; }

work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "demo-hub: FAILED: $*"; exit 1; }
# wait_for FILE PATTERN SECONDS
wait_for() {
  local end=$((SECONDS + $3))
  until grep -q "$2" "$1" 2>/dev/null; do
    [ $SECONDS -lt $end ] || return 1
    sleep 0.1
  done
}

head -c 32 /dev/urandom | base64 > "$work/hub.secret"
chmod 600 "$work/hub.secret"
echo "demo-hub: made a deployment secret (32 random bytes, mode 600)"

"$ROSA" hub --listen 127.0.0.1:0 --secret-file "$work/hub.secret" > "$work/hub.out" 2> "$work/hub.log" &
pids+=($!)
wait_for "$work/hub.out" "listening on" 10 || fail "the hub did not start: $(cat "$work/hub.log")"
port=$(sed -n 's/.*:\([0-9]*\)$/\1/p' "$work/hub.out")
echo "demo-hub: the hub listens on 127.0.0.1:$port (loopback only)"
ctl=("$ROSA" hubctl --hub "127.0.0.1:$port" --secret-file "$work/hub.secret")

head -c 32 /dev/urandom | base64 > "$work/wrong.secret"
chmod 600 "$work/wrong.secret"
if "$ROSA" hubctl --hub "127.0.0.1:$port" --secret-file "$work/wrong.secret" list 2> "$work/wrong.err"; then
  fail "a client with the wrong secret got in"
fi
echo "demo-hub: a client with the wrong secret was refused: $(tail -1 "$work/wrong.err")"

# A stand-in for rosad's marker module: waits for one marker command.
"${ctl[@]}" --name rosad subscribe --major 100 --count 1 --wait 20 > "$work/rosad.out" 2> "$work/rosad.err" &
pids+=($!)
# A ground-station viewer: two marker-state messages from rosad-state.
"${ctl[@]}" --name viewer subscribe --major 101 --from rosad-state --count 2 --wait 20 > "$work/viewer.out" 2> "$work/viewer.err" &
pids+=($!)
wait_for "$work/rosad.err" "subscribed" 10 || fail "rosad stand-in did not subscribe"
wait_for "$work/viewer.err" "subscribed" 10 || fail "viewer did not subscribe"
echo "demo-hub: two modules registered and subscribed:"
"${ctl[@]}" list | sed 's/^/    /'

echo "demo-hub: ping rosad through the hub (3 round trips): $("${ctl[@]}" ping rosad --count 3 | sed 's/^rosad: //' | paste -sd' ')"

"${ctl[@]}" --name marker-control send --to rosad --major 100 --minor 1 --data '{"led":"rear","on":true}' > /dev/null
wait_for "$work/rosad.out" '"major":100' 10 || fail "the command did not reach rosad"
echo "demo-hub: marker-control sent a command; rosad received: $(cat "$work/rosad.out")"

if "${ctl[@]}" send --to nobody --major 100 --minor 1 --data x > /dev/null 2> "$work/nobody.err"; then
  fail "a send to a missing module was reported as queued"
fi
echo "demo-hub: a command to a module that is not there is refused: $(tail -1 "$work/nobody.err")"

"${ctl[@]}" --name rosad-state publish --major 101 --minor 0 --data '{"leds":{"rear":{"on":true,"brightness":7}}}' > /dev/null
printf '\x00\xff\x10' > "$work/binary.bin"
"${ctl[@]}" --name rosad-state publish --major 101 --minor 1 --file "$work/binary.bin" > /dev/null
wait_for "$work/viewer.out" 'data_base64' 10 || fail "the viewer did not get both state messages"
echo "demo-hub: rosad-state published twice; the viewer printed one JSON line per message:"
sed 's/^/    /' "$work/viewer.out"

"${ctl[@]}" stats --json > "$work/stats.json"
refused=$(sed -n 's/.*"wrong_secret": *\([0-9]*\).*/\1/p' "$work/stats.json" | head -1)
echo "demo-hub: hub stats (rosa hubctl stats):"
"${ctl[@]}" stats | sed 's/^/    /'
echo "demo-hub: wrong-secret refusals counted by the hub: ${refused:-?}"
[ "${refused:-0}" -ge 1 ] || fail "the refusal was not counted"
echo "demo-hub: the hub's log (connections, registrations, refusals):"
grep -E "refused|registered" "$work/hub.log" | head -6 | sed 's/^/    /'
echo "demo-hub: OK"
