#!/usr/bin/env bash
# Builds the hub's libFuzzer targets (fuzz/) with clang, ASan and UBSan, and runs each for
# a bounded time. Exits non-zero if a target crashes, leaks, or finds an accepted forgery.
#   FUZZ_SECONDS=12 scripts/fuzz.sh        (seconds per target; default 12)
#   FUZZ_OUT=build-fuzz scripts/fuzz.sh    (where the binaries and crash files go)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${FUZZ_OUT:-$root/build-fuzz}"
seconds="${FUZZ_SECONDS:-12}"
cxx="${CXX_FUZZ:-clang++}"
mkdir -p "$out"

flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$root/libs/hub/include" -I"$root/libs/core/include")
for target in frame_decoder handshake; do
  echo "fuzz: building fuzz_$target"
  "$cxx" "${flags[@]}" "$root/fuzz/fuzz_$target.cpp" "$root/libs/hub/src/protocol.cpp" \
    -lcrypto -o "$out/fuzz_$target"
done

# Seed corpora: valid frames, written fresh so the fuzzer starts from real protocol bytes.
seed() {  # seed DIR NAME HEX
  mkdir -p "$1"
  printf "$(echo "$3" | sed 's/../\\x&/g')" > "$1/$2"
}
seed "$out/corpus/frame_decoder" ack   "01524801200000000400000001"
seed "$out/corpus/frame_decoder" beat  "03524801$(printf '%02x' 60)00000000"
seed "$out/corpus/frame_decoder" msg   "0552480114000000210000000500640002000000000007026773000000000005726f7361640000000002aabb"
seed "$out/corpus/frame_decoder" sub   "025248011e0000000b000000010065010004016d"
seed "$out/corpus/handshake" hello     "5248010100000020$(printf '%064d' 0)"
seed "$out/corpus/handshake" challenge "5248010200000020$(printf '%064d' 1)"
seed "$out/corpus/handshake" auth      "5248010100000020$(printf '%064d' 0)5248010300000020$(printf '%064d' 2)"

status=0
for target in frame_decoder handshake; do
  echo "fuzz: running fuzz_$target for ${seconds} s"
  mkdir -p "$out/crashes/$target"
  if ! ASAN_OPTIONS=detect_leaks=1 "$out/fuzz_$target" -max_total_time="$seconds" \
      -max_len=4096 -rss_limit_mb=1024 -print_final_stats=1 \
      -artifact_prefix="$out/crashes/$target/" "$out/corpus/$target" \
      "$root/fuzz/corpus/$target" > "$out/fuzz_$target.log" 2>&1; then
    echo "fuzz: fuzz_$target FAILED (see $out/fuzz_$target.log and $out/crashes/$target/)"
    tail -40 "$out/fuzz_$target.log"
    status=1
  else
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/fuzz_$target.log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz: fuzz_$target ok ($runs inputs, no crash)"
  fi
done
exit $status
