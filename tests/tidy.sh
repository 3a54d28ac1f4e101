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
# clang-tidy exits non-zero on a finding (WarningsAsErrors) and on a file it
# cannot process; xargs then exits 123. Both fail the check.
rc=0
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 4 "$tidy" -p "$build" --quiet >"$log" 2>&1 || rc=$?
n=$(grep -c -E ': (warning|error): ' "$log")
if [ "$rc" -ne 0 ] || [ "$n" -gt 0 ]; then
  grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter|^Error while processing' "$log" | head -200
  echo "tidy: $n finding(s) in ${#files[@]} files (clang-tidy exit status $rc)" >&2
  rm -f "$log"
  exit 1
fi
rm -f "$log"
echo "tidy: ${#files[@]} files clean under .clang-tidy"
