#!/usr/bin/env bash
# format-check: every tracked C++ source must already be formatted by
# .clang-format. Lists the files that are not and how to fix them; exit 1.
# Usage: tests/format_check.sh [CLANG_FORMAT]
set -u
cf=${1:-clang-format}
cd "$(dirname "$0")/.."
if ! command -v "$cf" >/dev/null 2>&1; then
  echo "format-check: '$cf' not found (Debian package clang-format)" >&2
  exit 1
fi
bad=()
while IFS= read -r f; do
  [ -f "$f" ] || continue
  if ! "$cf" --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find . -name '*.cpp' -o -name '*.hpp')
if ((${#bad[@]})); then
  echo "format-check: ${#bad[@]} file(s) differ from .clang-format:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix with: cmake --build build --target format   (or: clang-format -i FILE)" >&2
  exit 1
fi
echo "format-check: all tracked C++ sources match .clang-format"
