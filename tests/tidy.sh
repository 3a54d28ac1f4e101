#!/usr/bin/env bash
# clang-tidy over every project translation unit in BUILD/compile_commands.json
# with the checks of .clang-tidy. Exit 1 and the warnings when any is found.
# Usage: tests/tidy.sh [BUILD_DIR] [JOBS]
set -u
cd "$(dirname "$0")/.."
build=${1:-build}
jobs=${2:-$(nproc 2>/dev/null || echo 2)}
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: $build/compile_commands.json missing: configure first (./run build)" >&2
  exit 1
fi
tidy=$(command -v clang-tidy-14 || command -v clang-tidy) || {
  echo "tidy: clang-tidy not found (Debian package clang-tidy)" >&2
  exit 1
}
mapfile -t files < <(git ls-files '*.cpp')
log=$(mktemp)
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 4 "$tidy" -p "$build" --quiet >"$log" 2>/dev/null
n=$(grep -c -E ': (warning|error): ' "$log")
if [ "$n" -gt 0 ]; then
  grep -E -A3 ': (warning|error): ' "$log"
  echo "tidy: $n finding(s) in ${#files[@]} files" >&2
  rm -f "$log"
  exit 1
fi
rm -f "$log"
echo "tidy: ${#files[@]} files clean under .clang-tidy"
