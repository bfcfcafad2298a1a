#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan, and runs each for a
# bounded time: the hub's frame decoder and handshake, the PTU and marker-board serial
# lines, the capture-set manifest. Exits non-zero if a target crashes, leaks, breaks a
# round trip, or finds an accepted forgery.
#   FUZZ_SECONDS=12 scripts/fuzz.sh        (seconds per target; default 12)
#   FUZZ_OUT=build-fuzz scripts/fuzz.sh    (where the binaries and crash files go)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${FUZZ_OUT:-$root/build-fuzz}"
seconds="${FUZZ_SECONDS:-12}"
cxx="${CXX_FUZZ:-clang++}"
mkdir -p "$out"

targets=(frame_decoder handshake device_lines capture_manifest)
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$root/libs/core/include")
sources() {  # the library sources and link flags each target needs
  case "$1" in
    frame_decoder|handshake)
      echo "-I$root/libs/hub/include $root/libs/hub/src/protocol.cpp -lcrypto" ;;
    device_lines)
      echo "-I$root/libs/marker/include -I$root/libs/ptu/include $root/libs/marker/src/protocol.cpp" \
           "$root/libs/ptu/src/protocol.cpp $root/libs/core/src/led.cpp" ;;
    capture_manifest)
      echo "-I$root/libs/capture/include -I/usr/include/opencv4 $root/libs/capture/src/capture_set.cpp" \
           "$root/libs/core/src/led.cpp $root/libs/core/src/atomic_file.cpp $root/libs/core/src/bounded_file.cpp" \
           "-lopencv_core -lopencv_imgcodecs -lopencv_imgproc" ;;
  esac
}
for target in "${targets[@]}"; do
  echo "fuzz: building fuzz_$target"
  # shellcheck disable=SC2046
  "$cxx" "${flags[@]}" "$root/fuzz/fuzz_$target.cpp" $(sources "$target") -o "$out/fuzz_$target"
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
mkdir -p "$out/corpus/device_lines" "$out/corpus/capture_manifest"
printf '\x03*R1128\r\n*S 1128 0000 0255\r\nOR\rBF128\rS\r' > "$out/corpus/device_lines/marker"
printf '\x05PP-500 * Current Pan position is -500\r\n' > "$out/corpus/device_lines/ptu"
for set in "$root"/data/recordings/line-01.5m "$root"/data/recordings/repeat-2.0m-1; do
  cp "$set/capture.json" "$out/corpus/capture_manifest/$(basename "$set").json"
done

status=0
for target in "${targets[@]}"; do
  echo "fuzz: running fuzz_$target for ${seconds} s"
  mkdir -p "$out/crashes/$target"
  corpora=("$out/corpus/$target")
  [[ -d "$root/fuzz/corpus/$target" ]] && corpora+=("$root/fuzz/corpus/$target")
  max_len=4096
  [[ "$target" == capture_manifest ]] && max_len=16384  # a recorded manifest is ~5 KB
  if ! ASAN_OPTIONS=detect_leaks=1 "$out/fuzz_$target" -max_total_time="$seconds" \
      -max_len="$max_len" -rss_limit_mb=1024 -print_final_stats=1 \
      -artifact_prefix="$out/crashes/$target/" "${corpora[@]}" > "$out/fuzz_$target.log" 2>&1; then
    echo "fuzz: fuzz_$target FAILED (see $out/fuzz_$target.log and $out/crashes/$target/)"
    tail -40 "$out/fuzz_$target.log"
    status=1
  else
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/fuzz_$target.log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz: fuzz_$target ok ($runs inputs, no crash)"
  fi
done
exit $status
