#!/usr/bin/env bash
# install_test.sh BUILD PREFIX BINDIR VERSION CXX LAUNCHER SANITIZE CALIBRATION
# Installs the build with DESTDIR into a temporary root (so nothing lands on the machine,
# whatever the prefix), checks the layout, builds tests/install/consumer against it with
# find_package(rosa) and checks what it prints.
set -euo pipefail
build=$1 prefix=$2 bindir=$3 version=$4 cxx=$5 launcher=$6 sanitize=$7 calibration=$8
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install test: $*" >&2; exit 1; }

if ! DESTDIR=$tmp/root cmake --install "$build" >"$tmp/install.log" 2>&1; then
  # A build that made only some targets (the ThreadSanitizer stage) has nothing to install:
  # skipped (ctest's SKIP_RETURN_CODE), not failed. Anything else missing is a failure.
  missing=$(tr '\n' ' ' <"$tmp/install.log" |
            sed -n 's/.*file INSTALL cannot find *"\([^"]*\)".*/\1/p')
  if [ -n "$missing" ] && [ "${missing#"$build"/}" != "$missing" ]; then
    echo "install test: skipped: $missing is not built (install needs the whole tree)"
    exit 77
  fi
  cat "$tmp/install.log"
  fail "cmake --install failed"
fi
root=$tmp/root$prefix
etc=$tmp/root$([ "$prefix" = /usr ] && echo /etc || echo "$prefix/etc")
for f in "$tmp/root$bindir/rosad" "$tmp/root$bindir/rosa-hub" "$tmp/root$bindir/rosa" \
         "$root/lib/systemd/system/rosad.service" "$root/lib/sysusers.d/rosa.conf" \
         "$etc/rosa/rosad.json" "$etc/udev/rules.d/99-rosa-marker.rules" \
         "$root/share/doc/rosa/rosad.md" "$root/include/rosa/ptu/protocol.h"; do
  [ -e "$f" ] || fail "not installed: ${f#"$tmp/root"}"
done
config=$(find "$root" -name rosaConfig.cmake -path '*/cmake/rosa/*')
[ -n "$config" ] || fail "no rosaConfig.cmake installed"
grep -q "PACKAGE_VERSION \"$version\"" "$(dirname "$config")/rosaConfigVersion.cmake" ||
  fail "rosaConfigVersion.cmake does not say $version"
grep -qx "ExecStart=$bindir/rosad --config .*/rosa/rosad.json" "$root/lib/systemd/system/rosad.service" ||
  fail "the unit does not start $bindir/rosad"
rosad_version=$("$tmp/root$bindir/rosad" --version)
[ "$rosad_version" = "rosad $version" ] || fail "installed rosad --version says '$rosad_version'"
# The installed package files must not point back into the tree.
if grep -l "$source_dir" "$(dirname "$config")"/*.cmake; then
  fail "the CMake package files name the source tree"
fi

flags=()
if [ -n "$sanitize" ]; then
  flags=("-DCMAKE_CXX_FLAGS=-fsanitize=$sanitize" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=$sanitize")
fi
if [ -n "$launcher" ]; then flags+=("-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher"); fi
cmake -S "$here/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$root" "${flags[@]}" >"$tmp/configure.log" ||
  { cat "$tmp/configure.log"; fail "the consumer does not configure against the install"; }
cmake --build "$tmp/consumer" >"$tmp/build.log" ||
  { cat "$tmp/build.log"; fail "the consumer does not build against the install"; }
output=$("$tmp/consumer/rosa_consumer" "$calibration")
echo "$output"
expected="rosa $version
ptu: [PP-500 ]
stereo: 120.0 -40.0 3000.0"
[ "$output" = "$expected" ] || fail "unexpected output; expected:
$expected"
echo "install test: installed layout and consumer OK"
