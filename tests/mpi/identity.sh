#!/usr/bin/env bash
# MPI runs against the serial run, bit for bit (README.md, "Running on a
# cluster"): every dataset and attribute of sensors.h5, frames.h5 and
# checkpoint.h5 the same (h5_same.py), for
#   1. tiny.toml from t = 0 on 2, 3 and 4 ranks, and with the "pair"
#      contact law on 2 and 3;
#   2. resume.toml (tiny's cell, 100x the load, consolidation then shear) on
#      2 ranks from t = 0 through the shear stage, and on 3 with every
#      released spring energy term through its second gather (test hook);
#   3. resume across rank counts: a checkpoint written in the shear stage on
#      1 rank resumed on 3, one written on 2 ranks resumed on 4 and on 1;
#   4. a periodic demo-like cell (demo.toml, 4932 elements) on 2, 3 and 4 ranks;
#      a bodies scene (hertz.toml) on 2 and 3;
#      then tiny, resume and demo (also 2 ranks x 2 threads) with the ranks'
#      shares redrawn mid-run;
#   5. a SIGKILL of every rank mid-run (the test hook) resumed on another K;
#   6. refusals: more ranks than the mesh's blocks (exit 2, nothing
#      written), --resume of a damaged checkpoint (exit 1, on every rank);
#   7. run guards: the serial run's step, message and files, for the
#      dissipation guard on 2 ranks (checked once the step's block partials
#      have arrived) and the penetration guard on 2 and 3 ranks (a
#      check_interval scan of each rank's own pairs, gathered); and
#      an inverted element on 2 and 3 ranks (known on every rank only during
#      the node pass, which the mid-step gather overlaps);
#   8. gouge bench on 2 ranks prints every rank's split of the step, and the
#      grain law's share per rank.
# More ranks than cores (--oversubscribe) are slow on a loaded 2-core
# machine (each exchange waits for every rank to be scheduled), so the 3- and
# 4-rank cases run few steps.
set -u
GOUGE=$1; MPIRUN=$2; SRC=$3; PY=$4; OUT=$5
HERE=$(cd "$(dirname "$0")" && pwd)
SAME=$SRC/tests/cli/h5_same.py
TINY=$SRC/data/scenes/tiny.toml RES=$SRC/tests/cli/resume.toml DEMO=$SRC/data/scenes/demo.toml
rm -rf "$OUT"; mkdir -p "$OUT"
fail() { echo "FAIL: $*"; exit 1; }
# (no single-copy transfers: a container without ptrace rights refuses them)
MPIOPT=(--allow-run-as-root --oversubscribe --mca mpi_yield_when_idle 1 --mca btl_vader_single_copy_mechanism none)
mpi() { local k=$1; shift; "$MPIRUN" "${MPIOPT[@]}" -np "$k" "$@"; }
# run NAME K ARGS...: gouge on K ranks (1 = no mpirun), log in $OUT/NAME.log, status in $rc
run() {
  local n=$1 k=$2; shift 2
  if [ "$k" = 1 ]; then "$GOUGE" "$@" > "$OUT/$n.log" 2>&1; else mpi "$k" "$GOUGE" "$@" > "$OUT/$n.log" 2>&1; fi
  rc=$?
}
ok_run() { run "$@"; [ $rc = 0 ] || { cat "$OUT/$1.log"; fail "$1 exited $rc"; }; }
same() { "$PY" "$SAME" "$1" "$2" sensors.h5 frames.h5 checkpoint.h5 || fail "$3: the files differ from the serial run's"; echo "ok: $3"; }
seed() { rm -rf "$2"; mkdir -p "$2"; cp "$1/mesh.msh" "$2/"; }

# --- 1. tiny.toml from t = 0 --------------------------------------------------
ok_run tiny1 1 run "$TINY" -o "$OUT/tiny1" -q --steps 1200
for k in 2 3 4; do
  seed "$OUT/tiny1" "$OUT/tiny$k"
  ok_run "tiny$k" "$k" run "$TINY" -o "$OUT/tiny$k" -q --steps 1200 --threads 1
  grep -q "$k ranks x 1 thread per rank" "$OUT/tiny$k.log" || { cat "$OUT/tiny$k.log"; fail "tiny on $k ranks does not say '$k ranks x 1 thread per rank'"; }
  same "$OUT/tiny1" "$OUT/tiny$k" "tiny.toml, 1200 steps, $k ranks"
done
# the "pair" contact law (its pairs travel whole, not compact, and its
# energy terms are two a pair), 20000 steps: its grains touch from about
# step 6000, so the contact energy of most samples is not 0
cp "$TINY" "$OUT/tinypair.toml"; printf '\n[contact]\nlaw = "pair"\n' >> "$OUT/tinypair.toml"
grep -c '^\[contact\]' "$OUT/tinypair.toml" | grep -qx 1 || fail "tinypair.toml: tiny.toml already has a [contact] table; set the law inside it"
ok_run tinypair1 1 run "$OUT/tinypair.toml" -o "$OUT/tinypair1" -q --steps 20000
"$PY" -c "import h5py, sys; v = h5py.File(sys.argv[1], 'r')['energy/contact'][:]; sys.exit(0 if (v > 0).sum() > len(v) // 4 else 1)" "$OUT/tinypair1/sensors.h5" || fail "tinypair.toml: too few samples with contact energy to test its sum"
for k in 2 3; do
  seed "$OUT/tinypair1" "$OUT/tinypair$k"
  ok_run "tinypair$k" "$k" run "$OUT/tinypair.toml" -o "$OUT/tinypair$k" -q --steps 20000 --threads 1
  same "$OUT/tinypair1" "$OUT/tinypair$k" "tiny.toml with the pair law, 20000 steps, $k ranks"
done
# two threads in each of two ranks (hybrid): below solver.parallel_min a
# scene runs one thread per rank, so these copies set it to 0
TINY0=$OUT/tiny_p0.toml DEMO0=$OUT/demo_p0.toml
for f in TINY DEMO; do cp "${!f}" "$OUT/$(basename "${!f}" .toml)_p0.toml"; done
printf '\n[solver]\nparallel_min = 0\n' | tee -a "$TINY0" >> "$DEMO0"
ok_run tinyp1 1 run "$TINY0" -o "$OUT/tinyp1" -q --steps 1200 --threads 1
seed "$OUT/tinyp1" "$OUT/tiny2x2"
ok_run tiny2x2 2 run "$TINY0" -o "$OUT/tiny2x2" -q --steps 1200 --threads 2
grep -q "2 ranks x 2 threads per rank" "$OUT/tiny2x2.log" || { cat "$OUT/tiny2x2.log"; fail "the hybrid run does not say '2 ranks x 2 threads per rank'"; }
same "$OUT/tinyp1" "$OUT/tiny2x2" "tiny.toml, 1200 steps, 2 ranks x 2 threads"

# --- 2. consolidation and shear on 2 ranks -------------------------------------
ok_run ref 1 run "$RES" -o "$OUT/ref" -q --steps 8000
grep -q "shear from [0-9]" "$OUT/ref.log" || fail "resume.toml did not reach its shear stage in 8000 steps"
seed "$OUT/ref" "$OUT/res2"
ok_run res2 2 run "$RES" -o "$OUT/res2" -q --steps 8000 --threads 1
same "$OUT/ref" "$OUT/res2" "resume.toml, consolidation and shear (8000 steps), 2 ranks"
# the energy that ended grain contacts release, summed in the serial order
# from each owner's terms, through its second gather: GOUGE_TEST_REL_TERMS=0
# leaves no room for them in the mid-step gather, so that every step with a
# released term gathers them all once more (case 8 checks that such steps
# occur). This tests that exchange, not the terms' order: the terms these
# runs release are +0 (a contact ends once its normal force, and with it the
# Coulomb cap on its spring, has gone to zero).
seed "$OUT/ref" "$OUT/rel3"
GOUGE_TEST_REL_TERMS=0 mpi 3 -x GOUGE_TEST_REL_TERMS "$GOUGE" run "$RES" -o "$OUT/rel3" -q \
  --steps 8000 --threads 1 > "$OUT/rel3.log" 2>&1 || { cat "$OUT/rel3.log"; fail "rel3 exited $?"; }
same "$OUT/ref" "$OUT/rel3" "resume.toml, 8000 steps, 3 ranks, every released term gathered twice"

# --- 3. resume across rank counts -----------------------------------------------
# a checkpoint in the shear stage (step 7400), written on 1 rank, resumed on 3
seed "$OUT/ref" "$OUT/r13"
ok_run r13a 1 run "$RES" -o "$OUT/r13" -q --steps 7400
ok_run r13b 3 run "$RES" -o "$OUT/r13" -q --resume --steps 600 --threads 1
same "$OUT/ref" "$OUT/r13" "checkpoint of 1 rank resumed on 3"
# written on 2 ranks, resumed on 4, and on 1
seed "$OUT/ref" "$OUT/r24"
ok_run r24a 2 run "$RES" -o "$OUT/r24" -q --steps 7400 --threads 1
cp -r "$OUT/r24" "$OUT/r21"
ok_run r24b 4 run "$RES" -o "$OUT/r24" -q --resume --steps 600 --threads 1
same "$OUT/ref" "$OUT/r24" "checkpoint of 2 ranks resumed on 4"
ok_run r21b 1 run "$RES" -o "$OUT/r21" -q --resume --steps 600
same "$OUT/ref" "$OUT/r21" "checkpoint of 2 ranks resumed on 1"

# --- 4. a periodic demo-like cell --------------------------------------------------
ok_run demo1 1 run "$DEMO" -o "$OUT/demo1" -q --steps 400
for k in 2 3 4; do
  seed "$OUT/demo1" "$OUT/demo$k"
  ok_run "demo$k" "$k" run "$DEMO" -o "$OUT/demo$k" -q --steps 400 --threads 1
  same "$OUT/demo1" "$OUT/demo$k" "demo.toml, 400 steps, $k ranks"
done

# --- 4a. a bodies scene: a disk pressed on a block (Hertz), 3026 nodes -------------
# (its samples read every node, which the ranks make whole first; the
# contact energy's terms are summed on through the ranks). The serial run
# and the 2-rank run mesh the scene themselves (rank 0 builds it, the others
# read its file): both must run the mesh as mesh.msh holds it, whose
# triangles this scene's mesher orders otherwise; the 3-rank run reads it.
HERTZ=$SRC/data/verification/hertz.toml
ok_run hertz1 1 run "$HERTZ" -o "$OUT/hertz1" -q --steps 12000 --threads 1
"$PY" -c "import h5py, sys; v = h5py.File(sys.argv[1], 'r')['energy/contact'][:]; sys.exit(0 if (v > 0).sum() >= len(v) // 2 else 1)" "$OUT/hertz1/sensors.h5" || fail "hertz.toml: too few samples with contact energy to test its sum"
rm -rf "$OUT/hertz2"
ok_run hertz2 2 run "$HERTZ" -o "$OUT/hertz2" -q --steps 12000 --threads 1
same "$OUT/hertz1" "$OUT/hertz2" "hertz.toml (bodies), 12000 steps, 2 ranks, meshed by the run"
seed "$OUT/hertz1" "$OUT/hertz3"
ok_run hertz3 3 run "$HERTZ" -o "$OUT/hertz3" -q --steps 12000 --threads 1
same "$OUT/hertz1" "$OUT/hertz3" "hertz.toml (bodies), 12000 steps, 3 ranks"
# a checkpoint of a run that meshed the scene itself resumes (its mesh hash
# is the file's)
ok_run hertz1r 2 run "$HERTZ" -o "$OUT/hertz2" -q --resume --steps 12300 --threads 1
echo "ok: hertz.toml resumed on 2 ranks from the checkpoint of a run that meshed it"

# --- 4b. the ranks' shares redrawn mid-run ----------------------------------------
# (the test hook GOUGE_TEST_RESHARE=N moves every cut by a third of a share,
# by turns, every N steps and at each rebuild, whatever the ranks' times say;
# N off the 50-step check scans, which synchronise every node anyway)
reshare() { # NAME K N SCENE STEPS REF [THREADS]
  local n=$1 k=$2 every=$3 scene=$4 steps=$5 ref=$6 th=${7:-1}
  seed "$ref" "$OUT/$n"
  GOUGE_TEST_RESHARE=$every mpi "$k" -x GOUGE_TEST_RESHARE "$GOUGE" run "$scene" -o "$OUT/$n" -q \
    --steps "$steps" --threads "$th" > "$OUT/$n.log" 2>&1 || { cat "$OUT/$n.log"; fail "$n exited $?"; }
  same "$ref" "$OUT/$n" "$n: $(basename "$scene"), $steps steps, $k ranks x $th threads, shares redrawn every $every steps"
}
reshare tiny3s 3 37 "$TINY" 1200 "$OUT/tiny1"
reshare res2s 2 97 "$RES" 8000 "$OUT/ref"
reshare demo2s 2 37 "$DEMO" 400 "$OUT/demo1"
ok_run demop1 1 run "$DEMO0" -o "$OUT/demop1" -q --steps 400 --threads 1
reshare demo2x2s 2 37 "$DEMO0" 400 "$OUT/demop1" 2

# --- 5. every rank killed at one step, resumed on another rank count -------------
seed "$OUT/ref" "$OUT/kill"
# (an inner shell, so that bash's "Killed" notice goes to the log)
GOUGE_TEST_KILL_AT_STEP=7700 bash -c '"$@"' _ "$MPIRUN" "${MPIOPT[@]}" \
  -x GOUGE_TEST_KILL_AT_STEP -np 2 "$GOUGE" run "$RES" -o "$OUT/kill" -q --steps 8000 --threads 1 \
  > "$OUT/kill.log" 2>&1
rc=$?
[ $rc != 0 ] || { cat "$OUT/kill.log"; fail "the kill hook did not stop the 2-rank run"; }
ok_run kill-resume 3 run "$RES" -o "$OUT/kill" -q --resume --steps 1000 --threads 1
grep -q "resuming from .*checkpoint.h5 at step 6000" "$OUT/kill-resume.log" || { cat "$OUT/kill-resume.log"; fail "the killed run did not resume from its step-6000 checkpoint"; }
# resumed at 6000 and run 1000 steps: the serial run's first 7000 steps
ok_run ref7 1 run "$RES" -o "$OUT/ref7" -q --steps 7000
same "$OUT/ref7" "$OUT/kill" "2 ranks killed at step 7700, resumed on 3 from step 6000"

# --- 6. refusals --------------------------------------------------------------------
mkdir -p "$OUT/many"
cp "$OUT/tiny1/mesh.msh" "$OUT/many/"
run many 8 run "$TINY" -o "$OUT/many" -q --steps 10 --threads 1
[ $rc = 2 ] || { cat "$OUT/many.log"; fail "tiny.toml on 8 ranks exited $rc, not 2"; }
grep -q "8 ranks for a mesh of .* at most [0-9]* ranks" "$OUT/many.log" || { cat "$OUT/many.log"; fail "the refusal does not say how many ranks the mesh takes"; }
[ "$(grep -c 'error' "$OUT/many.log")" = 1 ] || { cat "$OUT/many.log"; fail "the refusal is not printed once (by rank 0)"; }
[ -e "$OUT/many/sensors.h5" ] && fail "the refused run wrote sensors.h5"
echo "ok: 8 ranks for tiny.toml refused (exit 2) before any output"
cp -r "$OUT/ref" "$OUT/damaged"
printf 'garbage' | dd of="$OUT/damaged/checkpoint.h5" bs=1 seek=100 conv=notrunc 2> /dev/null
sums=$(cd "$OUT/damaged" && md5sum sensors.h5 frames.h5)
run damaged 2 run "$RES" -o "$OUT/damaged" -q --resume --threads 1
[ $rc = 1 ] || [ $rc = 2 ] || { cat "$OUT/damaged.log"; fail "--resume of a damaged checkpoint on 2 ranks exited $rc"; }
[ "$(cd "$OUT/damaged" && md5sum sensors.h5 frames.h5)" = "$sums" ] || fail "the refused resume changed the files"
echo "ok: a damaged checkpoint is refused on 2 ranks (exit $rc), nothing changed"

# --- 7. run guards ---------------------------------------------------------------
# resume.toml with a dissipation tolerance no step meets, and with a contact
# too soft for its load (penetration)
cp "$RES" "$OUT/gdiss.toml"; printf '\n[solver]\nguard_dissipation = 1e-300\n' >> "$OUT/gdiss.toml"
cp "$RES" "$OUT/gpen.toml"; printf '\n[contact]\npenalty_factor = 0.01\n' >> "$OUT/gpen.toml"
# (the penetration is scanned on each rank's own pairs and gathered: on 3
# ranks too)
for g in gdiss gpen gpen3; do
  k=2 t=$g
  [ $g = gpen3 ] && k=3 t=gpen
  if [ $k = 2 ]; then
    run "${t}1" 1 run "$OUT/$t.toml" -o "$OUT/${t}1" -q --steps 8000
    [ $rc = 1 ] || { cat "$OUT/${t}1.log"; fail "$t.toml: the serial run exited $rc, not 1 (no guard stopped it)"; }
  fi
  seed "$OUT/${t}1" "$OUT/${t}$k"
  run "${t}$k" $k run "$OUT/$t.toml" -o "$OUT/${t}$k" -q --steps 8000 --threads 1
  [ $rc = 1 ] || { cat "$OUT/${t}$k.log"; fail "$t.toml on $k ranks exited $rc, not 1"; }
  m1=$(grep "error:" "$OUT/${t}1.log"); m2=$(grep "error:" "$OUT/${t}$k.log")
  [ -n "$m1" ] && [ "$m1" = "$m2" ] || fail "$t.toml: the $k-rank run's message differs from the serial run's:
$m1
$m2"
  "$PY" "$SAME" "$OUT/${t}1" "$OUT/${t}$k" sensors.h5 frames.h5 || fail "$t.toml: the $k-rank run's files differ from the serial run's"
  echo "ok: $t.toml stops $k ranks with the serial run's message and files: ${m1:0:60}..."
done

# tiny.toml crushed (1e10 Pa, the penetration guard off): a formation element
# inverts at step 7338
cp "$TINY" "$OUT/ginv.toml"
printf '\n[drive]\nnormal_stress = 1e10\n\n[solver]\nguard_penetration = 0\n' >> "$OUT/ginv.toml"
run ginv1 1 run "$OUT/ginv.toml" -o "$OUT/ginv1" -q --steps 9000
[ $rc = 1 ] || { cat "$OUT/ginv1.log"; fail "ginv.toml: the serial run exited $rc, not 1"; }
m1=$(grep "error:" "$OUT/ginv1.log")
case "$m1" in *inverted*) ;; *) fail "ginv.toml: the serial run did not stop at an inverted element: $m1";; esac
for k in 2 3; do
  seed "$OUT/ginv1" "$OUT/ginv$k"
  run "ginv$k" $k run "$OUT/ginv.toml" -o "$OUT/ginv$k" -q --steps 9000 --threads 1
  [ $rc = 1 ] || { cat "$OUT/ginv$k.log"; fail "ginv.toml on $k ranks exited $rc, not 1"; }
  mk=$(grep "error:" "$OUT/ginv$k.log")
  [ "$m1" = "$mk" ] || fail "ginv.toml: the $k-rank run's message differs from the serial run's:
$m1
$mk"
  "$PY" "$SAME" "$OUT/ginv1" "$OUT/ginv$k" sensors.h5 frames.h5 || fail "ginv.toml: the $k-rank run's files differ from the serial run's"
done
echo "ok: an inverted element stops 2 and 3 ranks with the serial run's message and files: ${m1:0:60}..."

# --- 8. gouge bench on 2 ranks: each rank's split of the step -------------------
ok_run bench2 2 bench "$TINY" --consolidation 1e-4 --steps 50 --scale 1 --threads 1
for q in 0 1; do
  grep -Eq "^ +rank $q: [0-9.]+ ms/step outside the exchanges \(element pass [0-9.]+\), [0-9.]+ in them" \
    "$OUT/bench2.log" || { cat "$OUT/bench2.log"; fail "gouge bench on 2 ranks printed no split for rank $q"; }
done
grep -Eq "^ +samples: [1-9][0-9]*, [0-9]+ us each" "$OUT/bench2.log" ||
  { cat "$OUT/bench2.log"; fail "gouge bench on 2 ranks printed no samples' cost"; }
echo "ok: gouge bench on 2 ranks prints each rank's time outside and inside the exchanges, and the samples' cost"
# the grain law per rank, and the steps of resume.toml's shear whose
# released terms took the second gather under the test hook (case 2)
GOUGE_TEST_REL_TERMS=0 mpi 2 -x GOUGE_TEST_REL_TERMS "$GOUGE" bench "$RES" \
  --steps 3000 --scale 1 --threads 1 > "$OUT/bench2r.log" 2>&1 || { cat "$OUT/bench2r.log"; fail "bench2r exited $?"; }
grep -Eq "^ +grain law per rank: rank 0 computes the contacts of [0-9]+ % of the pairs; [1-9][0-9]* steps" \
  "$OUT/bench2r.log" || { cat "$OUT/bench2r.log"; fail "gouge bench on 2 ranks: no step's released energy took the second gather"; }
echo "ok: gouge bench on 2 ranks prints the grain law's share, and released terms took the second gather"
echo "PASS"
