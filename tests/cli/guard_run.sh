#!/bin/bash
# A run stopped by a run guard (solver/src/guards.cpp): gouge run exits 1 with
# the guard's message on stderr, and the files written so far are valid and
# marked complete = 0 (check_outputs.py).
# Usage: guard_run.sh GOUGE SCENE OUT_DIR PYTHON
set -u
bin=$1 scene=$2 out=$3 py=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
"$bin" run "$scene" -o "$out/run" -q > "$out/stdout" 2> "$out/stderr"
rc=$?
fail=0
if [ $rc -ne 1 ]; then
  echo "FAIL: gouge run exited $rc, expected 1"
  fail=1
fi
if ! grep -q "penetration too deep" "$out/stderr" || ! grep -q "body grain" "$out/stderr" ||
  ! grep -q "(step " "$out/stderr"; then
  echo "FAIL: stderr does not name the penetration guard, the bodies and the step:"
  fail=1
fi
cat "$out/stderr"
for f in sensors.h5 frames.h5; do
  [ -f "$out/run/$f" ] || {
    echo "FAIL: $f missing"
    fail=1
  }
done
"$py" "$here/check_outputs.py" "$out/run" --complete 0 || fail=1
# at least the first sample made it to the file
"$py" - "$out/run/sensors.h5" << 'PY' || fail=1
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    n = f["time"].shape[0]
    print("sensors.h5: %d samples, complete = %d" % (n, f.attrs["complete"]))
    sys.exit(0 if n >= 1 else 1)
PY
[ $fail -eq 0 ] && echo "OK: guard stop exits 1, files valid and marked incomplete"
exit $fail
