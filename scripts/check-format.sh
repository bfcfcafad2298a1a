#!/usr/bin/env bash
# Fails if any tracked C++ file differs from what clang-format (the checked-in
# .clang-format, clang-format 14) would make of it. Fix with: clang-format -i FILE
set -euo pipefail
cd "$(dirname "$0")/.."
bad=$(git ls-files '*.cpp' '*.h' | while read -r f; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || echo "$f"
done)
if [ -n "$bad" ]; then
  printf 'not clang-formatted:\n%s\n' "$bad" >&2
  exit 1
fi
echo "format: every C++ file is clang-formatted"
