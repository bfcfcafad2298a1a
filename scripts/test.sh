#!/usr/bin/env bash
# Sets up the machine, checks formatting, builds the suite and runs every test: first a
# release build and its Debian packages installed on a clean Debian 12 root, then the same
# tests under AddressSanitizer and UndefinedBehaviorSanitizer, then the threaded
# libraries' tests under ThreadSanitizer, then a short bounded fuzz run. Exits non-zero if
# anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${ROSA_JOBS:-2}

# How long each stage took and the slowest tests of each tree, printed at the end, so that
# CI's time is measured on every run (docs/testing.md).
start=$SECONDS
stage_start=$SECONDS
stage_name=""
stage_times=()
stage() {
  if [ -n "$stage_name" ]; then stage_times+=("$((SECONDS - stage_start)) s  $stage_name"); fi
  stage_name=$1
  stage_start=$SECONDS
  echo "== $1"
}
slowest_tests() {
  # ctest keeps each test's last time in CTestCostData.txt: "name runs seconds".
  local data="$root/build/$1/Testing/Temporary/CTestCostData.txt"
  [ -f "$data" ] || return 0
  echo "slowest tests ($1):"
  sed '/^---/,$d' "$data" | sort -k3 -g -r | head -n 10 |
    awk '{ printf "  %7.1f s  %s\n", $3, $1 }'
}

stage "set-up and format check"
"$root/scripts/setup.sh"
"$root/scripts/check-format.sh"

stage "release build"
cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DROSA_WARNINGS_AS_ERRORS=ON
cmake --build "$root/build/release" -j"$jobs"
stage "release tests"
ctest --test-dir "$root/build/release" --output-on-failure -j"$jobs"

stage "Debian packages on a clean Debian 12 root"
# The rover package into a fresh debootstrapped root, booted with systemd: rosad must come
# up as a service (docs/installing.md).
"$root/scripts/check-packages.sh" "$root/build/release"

stage "sanitizer build (address, undefined)"
# Test discovery runs the test programs during the build, so the options apply there too.
# Leak checking is off: Qt and fontconfig keep allocations alive until exit by design.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
# -O1: the renderers and calibrations run 3-5x faster than at -O0, and ASan still reports
# every access; asserts stay on (Debug).
cmake -S "$root" -B "$root/build/asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DROSA_SANITIZE=address,undefined -DROSA_BUILD_BENCH=OFF
cmake --build "$root/build/asan" -j"$jobs"
stage "sanitizer tests"
ctest --test-dir "$root/build/asan" --output-on-failure -j"$jobs"

stage "thread sanitizer build (the threaded libraries' tests)"
# TSan cannot share a build with ASan, so it gets its own, of only the test programs of
# the code that runs threads: the hub's loop, rosad and its modules, the drivers against
# their simulator threads, the ground-side clients, and the CLI processes over them
# (docs/testing.md says why these). Only these are built, so ctest runs exactly them (not
# the install check, which needs the whole tree).
tsan_tests=(test_hub_server test_hub_limits test_hub_qt test_hub_cli
            test_rosad test_rosad_marker test_rosad_mobility test_rover_cli test_rosad_camera
            test_ptu_simulator test_ptu_driver test_ptu_cli test_marker test_marker_cli
            test_serial test_marker_client test_mobility_client test_camera_client)
# Suppressions are for third-party internals only (each one says why); a race in our
# code fails the stage.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/tsan.supp"
cmake -S "$root" -B "$root/build/tsan" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DROSA_SANITIZE=thread -DROSA_BUILD_BENCH=OFF \
  -DROSA_BUILD_GUI=OFF
cmake --build "$root/build/tsan" -j"$jobs" --target "${tsan_tests[@]}"
stage "thread sanitizer tests"
ctest --test-dir "$root/build/tsan" --output-on-failure -j"$jobs" --no-tests=error \
  --exclude-regex '_NOT_BUILT$' --label-exclude install

if [ -x "$root/scripts/fuzz.sh" ]; then
  stage "fuzz (bounded)"
  "$root/scripts/fuzz.sh"
fi
stage "done"
echo "stage times:"
printf '  %s\n' "${stage_times[@]}"
echo "total: $((SECONDS - start)) s"
for tree in release asan tsan; do slowest_tests "$tree"; done
echo "== all tests passed"
