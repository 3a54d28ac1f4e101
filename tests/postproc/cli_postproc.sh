#!/usr/bin/env bash
# `gouge analyze|export|render` on bad input: exit code 2 and a message that
# names the problem. Usage: cli_postproc.sh GOUGE OUTDIR
set -u
gouge=$1
out=$2
rm -rf "$out"
mkdir -p "$out/empty"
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
expect 2 "does not exist" -- "$gouge" analyze "$out/missing"
expect 2 "sensors.h5" -- "$gouge" analyze "$out/empty"
expect 2 "frames.h5" -- "$gouge" export "$out/empty"
expect 2 "frames.h5" -- "$gouge" render "$out/empty"
expect 2 "does not exist" -- "$gouge" export --xdmf "$out/missing"
expect 2 "frames.h5" -- "$gouge" export --xdmf "$out/empty"
[ ! -e "$out/empty/frames.xmf" ] && [ ! -e "$out/empty/contacts.xmf" ] || { echo "FAIL: export --xdmf wrote XDMF files on bad input"; fail=1; }
expect 2 "field" -- "$gouge" render "$out/empty" --field nonsense
expect 2 "contacts" -- "$gouge" render "$out/empty" --field nonsense
expect 2 "window" -- "$gouge" render "$out/empty" --window 3,1
exit $fail
