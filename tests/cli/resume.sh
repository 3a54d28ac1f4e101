#!/usr/bin/env bash
# Checkpoint and resume (README.md, "Checkpoint, resume and status"):
#   1. runs killed with SIGKILL at deterministic points (during consolidation,
#      during shear, in the middle of a write to sensors.h5 and to frames.h5,
#      in the middle of writing a checkpoint), then `gouge run --resume`, give
#      sensors.h5 and frames.h5 bitwise identical, dataset by dataset and
#      attribute by attribute, to an uninterrupted run (h5_same.py);
#   2. a SIGKILL at a random wall-clock moment after the first checkpoint, and
#      a SIGTERM (which writes a checkpoint where the run stops), then
#      --resume, the same;
#   3. a run stopped at --until and resumed without it equals the whole run
#      (a longer experiment goes on from a checkpoint);
#   4. refusals: no checkpoint (exit 2), another scene or build (exit 2,
#      naming what differs), a damaged checkpoint or output (exit 1); none of
#      them changes a file;
#   5. gouge status tells how far a run got and whether it resumes.
# The kills come from the test-only fault hooks: GOUGE_TEST_KILL_AT_STEP
# (gouge run) and fault_write.so's kill mode (a SIGKILL after a given byte
# of one file, the same byte on every run).
set -u
GOUGE=$1; FAULT=$2; SCENE=$3; PY=$4; OUT=$5
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$OUT"; mkdir -p "$OUT"
fail() { echo "FAIL: $*"; exit 1; }
# run NAME ARGS...: gouge with output in $OUT/NAME.log, status in $rc
run() { local n=$1; shift; "$GOUGE" "$@" > "$OUT/$n.log" 2>&1; rc=$?; }
same() { "$PY" "$HERE/h5_same.py" "$OUT/ref" "$1" || fail "$2: the resumed files differ from the uninterrupted run"; }
fresh() { rm -rf "$1"; mkdir -p "$1"; cp "$OUT/ref/mesh.msh" "$1/"; }
sums() { (cd "$1" && md5sum sensors.h5 frames.h5 checkpoint.h5 2> /dev/null); }

# --- the uninterrupted run ------------------------------------------------------
run ref run "$SCENE" -o "$OUT/ref" -q
[ $rc = 0 ] || { cat "$OUT/ref.log"; fail "the reference run exited $rc"; }
[ -f "$OUT/ref/checkpoint.h5" ] || fail "a finished run left no checkpoint.h5"
steps=$(sed -n 's/^steps \([0-9]*\),.*/\1/p' "$OUT/ref.log")
shear=$(sed -n 's/.*(shear from \([0-9.e+-]*\) s).*/\1/p' "$OUT/ref.log")
[ -n "$steps" ] && [ "$steps" -gt 12000 ] || fail "the reference run took $steps steps; resume.toml should take ~14.4 k"
echo "ok: reference run, $steps steps, shear from $shear s"

# --- 1. deterministic kills -----------------------------------------------------
# kill_case NAME EXPECT_STAGE ENV...: a run killed by the hook in ENV, then --resume
kill_case() {
  local n=$1 stage=$2; shift 2
  local d=$OUT/$n
  fresh "$d"
  # (an inner shell, so that bash's "Killed" notice goes to the log)
  bash -c '"$@"; exit $?' _ env "$@" "$GOUGE" run "$SCENE" -o "$d" -q > "$OUT/$n.log" 2>&1; rc=$?
  [ $rc = 137 ] || { cat "$OUT/$n.log"; fail "$n: the fault hook did not kill the run (exit $rc)"; }
  run "$n-status" status "$d"
  [ $rc = 0 ] || { cat "$OUT/$n-status.log"; fail "$n: gouge status exited $rc"; }
  grep -q "incomplete (complete = 0)" "$OUT/$n-status.log" || { cat "$OUT/$n-status.log"; fail "$n: status does not say the run is incomplete"; }
  grep -q "stage $stage" "$OUT/$n-status.log" || { cat "$OUT/$n-status.log"; fail "$n: the last checkpoint is not in stage $stage (adapt the kill point)"; }
  grep -q "^resumable: gouge run SCENE -o" "$OUT/$n-status.log" || { cat "$OUT/$n-status.log"; fail "$n: status does not say it resumes"; }
  run "$n-resume" run "$SCENE" -o "$d" -q --resume
  [ $rc = 0 ] || { cat "$OUT/$n-resume.log"; fail "$n: --resume exited $rc"; }
  grep -q "resuming from .*checkpoint.h5 at step" "$OUT/$n-resume.log" || fail "$n: --resume did not say where it resumed"
  same "$d" "$n"
  [ -e "$d/checkpoint.h5.tmp" ] && fail "$n: a checkpoint.h5.tmp was left after the resumed run"
  echo "ok: $n: killed, resumed ($(grep -o 'step [0-9]*, t = [0-9.e+-]* s' "$OUT/$n-status.log" | head -1)), bitwise identical"
}
kill_case consolidation 0 GOUGE_TEST_KILL_AT_STEP=5000
kill_case shear 1 GOUGE_TEST_KILL_AT_STEP=11500
# In the middle of HDF5 writes: byte budgets past the first checkpoint.
kill_case sensors-write 0 LD_PRELOAD="$FAULT" GOUGE_FAULT_KILL=1 GOUGE_FAULT_DIR="$OUT/sensors-write" \
  GOUGE_FAULT_FILE=sensors.h5 GOUGE_FAULT_WRITE_BYTES=400000
kill_case frames-write 1 LD_PRELOAD="$FAULT" GOUGE_FAULT_KILL=1 GOUGE_FAULT_DIR="$OUT/frames-write" \
  GOUGE_FAULT_FILE=frames.h5 GOUGE_FAULT_WRITE_BYTES=340000
# In the middle of the third checkpoint: the second one must be what resumes.
ck=$(stat -c %s "$OUT/ref/checkpoint.h5")
kill_case checkpoint-write 0 LD_PRELOAD="$FAULT" GOUGE_FAULT_KILL=1 GOUGE_FAULT_DIR="$OUT/checkpoint-write" \
  GOUGE_FAULT_FILE=checkpoint.h5.tmp GOUGE_FAULT_WRITE_BYTES=$((ck * 5 / 2))
grep -q "checkpoint: step 4000," "$OUT/checkpoint-write-status.log" || { cat "$OUT/checkpoint-write-status.log"; fail "the kill inside the third checkpoint did not leave the second (step 4000)"; }

# --- 2. a kill at a random moment -----------------------------------------------
# At a random moment after the first checkpoint appeared (so that the kill
# lands anywhere in the run's middle on a loaded machine as on an idle one).
for i in 1 2; do
  d=$OUT/random$i
  fresh "$d"
  wait_ms=$((RANDOM % 800))
  "$GOUGE" run "$SCENE" -o "$d" -q > "$OUT/random$i.log" 2>&1 &
  pid=$!
  for _ in $(seq 200); do [ -f "$d/checkpoint.h5" ] && break; sleep 0.05; done
  sleep "$(awk "BEGIN { print $wait_ms / 1000 }")"
  kill -9 $pid 2> /dev/null
  wait $pid 2> /dev/null; rc=$?
  [ -f "$d/checkpoint.h5" ] || { cat "$OUT/random$i.log"; fail "random kill $i: no checkpoint appeared within 10 s"; }
  if [ $rc = 137 ]; then what="killed $wait_ms ms after the first checkpoint"; else what="ended (exit $rc) before the kill"; fi
  run "random$i-resume" run "$SCENE" -o "$d" -q --resume
  [ $rc = 0 ] || { cat "$OUT/random$i-resume.log"; fail "random kill $i ($what): --resume exited $rc"; }
  same "$d" "random kill $i"
  echo "ok: random kill $i: $what, resumed bitwise identical"
done

# SIGTERM: the run stops with exit 1 after writing a checkpoint where it stopped.
d=$OUT/sigterm
fresh "$d"
"$GOUGE" run "$SCENE" -o "$d" -q > "$OUT/sigterm.log" 2>&1 &
pid=$!
# The signal handler is installed before the files are created: wait for
# sensors.h5 (start-up takes over 0.8 s on a loaded machine), then a moment.
for _ in $(seq 200); do [ -f "$d/sensors.h5" ] && break; sleep 0.02; done
sleep 0.3
kill -TERM $pid 2> /dev/null
wait $pid 2> /dev/null; rc=$?
if [ $rc = 1 ]; then
  grep -q "interrupted by signal 15 .*checkpoint.h5 continues it (gouge run --resume)" "$OUT/sigterm.log" || { cat "$OUT/sigterm.log"; fail "SIGTERM: the message does not point at the checkpoint"; }
  run sigterm-resume run "$SCENE" -o "$d" -q --resume
  [ $rc = 0 ] || { cat "$OUT/sigterm-resume.log"; fail "SIGTERM: --resume exited $rc"; }
  same "$d" "SIGTERM then --resume"
  echo "ok: SIGTERM writes a checkpoint where the run stopped; --resume gives the same files"
else
  [ $rc = 0 ] || { cat "$OUT/sigterm.log"; fail "SIGTERM: exit $rc, not 1"; }
  echo "ok: SIGTERM came after the run had ended (exit 0); nothing to check"
fi

# --- 3. a longer run from a checkpoint --------------------------------------------
d=$OUT/extend
fresh "$d"
run extend1 run "$SCENE" -o "$d" -q --until 1.2e-4
[ $rc = 0 ] || { cat "$OUT/extend1.log"; fail "the run to --until 1.2e-4 exited $rc"; }
run extend2 run "$SCENE" -o "$d" -q --resume
[ $rc = 0 ] || { cat "$OUT/extend2.log"; fail "resuming a finished --until run exited $rc"; }
same "$d" "--until then --resume"
echo "ok: a run to --until 1.2e-4 s, resumed to the scene's end, equals the whole run"

# --- 4. refusals ----------------------------------------------------------------------
d=$OUT/none
fresh "$d"
run none run "$SCENE" -o "$d" -q --resume
[ $rc = 2 ] || { cat "$OUT/none.log"; fail "--resume without a checkpoint exited $rc, not 2"; }
grep -q "there is no checkpoint" "$OUT/none.log" || { cat "$OUT/none.log"; fail "--resume without a checkpoint does not say so"; }
[ -e "$d/sensors.h5" ] && fail "--resume without a checkpoint wrote sensors.h5"
echo "ok: --resume without a checkpoint: exit 2, says so, writes nothing"

# A killed run to refuse resuming in various ways; its files must never change.
d=$OUT/refuse
fresh "$d"
bash -c '"$@"; exit $?' _ env GOUGE_TEST_KILL_AT_STEP=7000 "$GOUGE" run "$SCENE" -o "$d" -q > /dev/null 2>&1
before=$(sums "$d")
sed 's/^velocity = .*//; s/^\[drive\]$/[drive]\nvelocity = 0.001/' "$SCENE" > "$OUT/other.toml"
run other run "$OUT/other.toml" -o "$d" -q --resume
[ $rc = 2 ] || { cat "$OUT/other.log"; fail "--resume with another scene exited $rc, not 2"; }
grep -q "drive.velocity changed: 0.0005 -> 0.001" "$OUT/other.log" || { cat "$OUT/other.log"; fail "the refusal does not name drive.velocity"; }
[ "$(sums "$d")" = "$before" ] || fail "a refused resume (another scene) changed the files"
echo "ok: another scene: exit 2 naming drive.velocity, nothing changed"

sed 's/^seed = 3$/seed = 4/' "$SCENE" > "$OUT/seed4.toml"
cmp -s "$SCENE" "$OUT/seed4.toml" && fail "could not change grains.seed of resume.toml"
mesh_before=$(md5sum < "$d/mesh.msh")
run seed4 run "$OUT/seed4.toml" -o "$d" -q --resume
[ $rc = 2 ] || { cat "$OUT/seed4.log"; fail "--resume with another mesh (grains.seed) exited $rc, not 2"; }
grep -q "mesh.msh does not match this scene: grains.seed changed: 3 -> 4" "$OUT/seed4.log" || { cat "$OUT/seed4.log"; fail "the refusal does not name grains.seed"; }
[ "$(sums "$d")" = "$before" ] && [ "$(md5sum < "$d/mesh.msh")" = "$mesh_before" ] || fail "a refused resume (another mesh) changed the files or rebuilt the mesh"
echo "ok: another mesh (grains.seed): exit 2 naming it, the mesh is not rebuilt, nothing changed"

cp "$d/checkpoint.h5" "$OUT/ck.keep"
"$PY" - "$d/checkpoint.h5" << 'EOF'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    del f.attrs["build"]
    f.attrs["build"] = "gouge 0.0.1; another compiler"
EOF
run build run "$SCENE" -o "$d" -q --resume
[ $rc = 2 ] || { cat "$OUT/build.log"; fail "--resume of another build's checkpoint exited $rc, not 2"; }
grep -q "the build differs (checkpoint: gouge 0.0.1; another compiler" "$OUT/build.log" || { cat "$OUT/build.log"; fail "the refusal does not name the build"; }
run build-status status "$d"
grep -q "not resumable by this gouge" "$OUT/build-status.log" || { cat "$OUT/build-status.log"; fail "status does not say another build cannot resume"; }
cp "$OUT/ck.keep" "$d/checkpoint.h5"
echo "ok: another build: exit 2 naming it; status says so"

# A byte flipped in the middle of the state, then a truncated file: exit 1.
size=$(stat -c %s "$d/checkpoint.h5")
printf '\x5a\xa5\x5a\xa5' | dd of="$d/checkpoint.h5" bs=1 seek=$((size * 3 / 4)) conv=notrunc status=none
before=$(sums "$d")
run damaged run "$SCENE" -o "$d" -q --resume
[ $rc = 1 ] || { cat "$OUT/damaged.log"; fail "--resume with a damaged checkpoint exited $rc, not 1"; }
grep -q "is damaged" "$OUT/damaged.log" || { cat "$OUT/damaged.log"; fail "the message does not say the checkpoint is damaged"; }
[ "$(sums "$d")" = "$before" ] || fail "a refused resume (damaged checkpoint) changed the files"
head -c $((size / 2)) "$OUT/ck.keep" > "$d/checkpoint.h5"
before=$(sums "$d")
run truncated run "$SCENE" -o "$d" -q --resume
[ $rc = 1 ] || { cat "$OUT/truncated.log"; fail "--resume with a truncated checkpoint exited $rc, not 1"; }
[ "$(sums "$d")" = "$before" ] || fail "a refused resume (truncated checkpoint) changed the files"
cp "$OUT/ck.keep" "$d/checkpoint.h5"
echo "ok: a damaged or truncated checkpoint: exit 1, nothing changed"

# A sample below the checkpoint changed in sensors.h5: exit 1, not extended.
"$PY" - "$d/sensors.h5" << 'EOF'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    f["friction"][1] = 0.5
EOF
before=$(sums "$d")
run outdamaged run "$SCENE" -o "$d" -q --resume
[ $rc = 1 ] || { cat "$OUT/outdamaged.log"; fail "--resume onto a damaged sensors.h5 exited $rc, not 1"; }
grep -q "rows of /friction are not the ones the checkpoint recorded" "$OUT/outdamaged.log" || { cat "$OUT/outdamaged.log"; fail "the message does not name /friction"; }
[ "$(sums "$d")" = "$before" ] || fail "a refused resume (damaged sensors.h5) changed the files"
echo "ok: sensors.h5 changed below the checkpoint: exit 1 naming /friction, nothing changed"

# --- 5. status of a finished run ------------------------------------------------------
run status-ref status "$OUT/ref"
grep -q "^$OUT/ref: complete, [0-9]* samples up to t = " "$OUT/status-ref.log" || { cat "$OUT/status-ref.log"; fail "status of the finished run"; }
grep -q "^resumable:" "$OUT/status-ref.log" || { cat "$OUT/status-ref.log"; fail "a finished run's checkpoint should resume (to a later end)"; }
run status-none status "$OUT"
[ $rc = 2 ] || { cat "$OUT/status-none.log"; fail "status of a directory without a run exited $rc, not 2"; }
echo "ok: gouge status on a finished run and on a directory without one"
