#!/usr/bin/env bash
# `gouge green` on bad input: exit code 2, a message that names the problem,
# and no green.h5 left behind; a run with output.face_record = false has no
# face record, and gouge green says which key to set.
# Usage: cli_green.sh GOUGE OUTDIR TINY_TOML
set -u
gouge=$1
out=$2
tiny=$3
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
# output.face_record = false: the run writes no face record; gouge green
# refuses it and names the key.
cp "$tiny" "$out/noface.toml"
printf '\n[output]\nface_record = false\n' >>"$out/noface.toml"
if ! "$gouge" run "$out/noface.toml" -o "$out/noface" --until 2e-5 -q >/dev/null 2>"$out/noface.err"; then
  echo "FAIL: the face_record = false run failed: $(cat "$out/noface.err")"
  fail=1
else
  expect 2 "face_record" -- "$gouge" green "$out/noface"
  [ ! -e "$out/noface/green.h5" ] || { echo "FAIL: green.h5 written without a face record"; fail=1; }
fi
exit $fail
