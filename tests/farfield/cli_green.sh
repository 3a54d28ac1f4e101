#!/usr/bin/env bash
# `gouge green` on bad input: exit code 2, a message that names the problem,
# and no green.h5 left behind. Usage: cli_green.sh GOUGE OUTDIR
set -u
gouge=$1
out=$2
rm -rf "$out"
mkdir -p "$out/empty" "$out/nosensors"
touch "$out/nosensors/mesh.msh"
fail=0
expect() { # expect CODE PATTERN -- command...
  local code=$1 pat=$2
  shift 3
  local msg
  msg=$("$@" 2>&1 >/dev/null)
  local rc=$?
  if [ "$rc" != "$code" ]; then echo "FAIL: '$*' exited $rc, expected $code: $msg"; fail=1; return; fi
  if ! grep -q -- "$pat" <<<"$msg"; then echo "FAIL: '$*' message lacks '$pat': $msg"; fail=1; fi
}
expect 2 "does not exist" -- "$gouge" green "$out/missing"
expect 2 "mesh.msh" -- "$gouge" green "$out/empty"
expect 2 "sensors.h5" -- "$gouge" green "$out/nosensors"
expect 2 "length" -- "$gouge" green "$out/empty" --length -1
expect 2 "length" -- "$gouge" green "$out/empty" --length nan
for d in empty nosensors; do
  [ ! -e "$out/$d/green.h5" ] && [ ! -e "$out/$d/green.h5.partial" ] || { echo "FAIL: green.h5 written on bad input in $d"; fail=1; }
done
exit $fail
