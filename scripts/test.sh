#!/usr/bin/env bash
# Sets up the machine, checks formatting, builds the suite and runs every test: first a
# release build, then the same tests under AddressSanitizer and UndefinedBehaviorSanitizer,
# then a short bounded fuzz run. Exits non-zero if anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${ROSA_JOBS:-2}

"$root/scripts/setup.sh"
"$root/scripts/check-format.sh"

echo "== release build"
cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DROSA_WARNINGS_AS_ERRORS=ON
cmake --build "$root/build/release" -j"$jobs"
echo "== release tests"
ctest --test-dir "$root/build/release" --output-on-failure -j"$jobs"

echo "== sanitizer build (address, undefined)"
# Test discovery runs the test programs during the build, so the options apply there too.
# Leak checking is off: Qt and fontconfig keep allocations alive until exit by design.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
# -O1: the renderers and calibrations run 3-5x faster than at -O0, and ASan still reports
# every access; asserts stay on (Debug).
cmake -S "$root" -B "$root/build/asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DROSA_SANITIZE=address,undefined -DROSA_BUILD_BENCH=OFF
cmake --build "$root/build/asan" -j"$jobs"
echo "== sanitizer tests"
ctest --test-dir "$root/build/asan" --output-on-failure -j"$jobs"

if [ -x "$root/scripts/fuzz.sh" ]; then
  echo "== fuzz (bounded)"
  "$root/scripts/fuzz.sh"
fi
echo "== all tests passed"
