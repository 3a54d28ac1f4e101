#!/usr/bin/env bash
# `gouge run` into a directory that already holds a mesh (docs/mesh-format.md,
# "Provenance"):
#   1. a bodies scene, twice into one directory: both runs exit 0 and the
#      second reuses the mesh (its bodies keep their materials); a run that
#      meshes a bodies scene itself gives the files of a run on `gouge
#      mesh`'s file (it runs the mesh as mesh.msh holds it), and its
#      checkpoint resumes;
#   2. tiny.toml with another grains.seed into the directory of the first:
#      --keep-mesh refuses with exit 2 and leaves mesh.msh as it was; without
#      it the mesh is rebuilt (another packing, the files `gouge mesh` writes)
#      and the run exits 0; a change the mesh does not depend on reuses it;
#   3. a mesh.msh without provenance (an old file) is rebuilt, or refused
#      under --keep-mesh.
set -u
GOUGE=$1; SRC=$2; OUT=$3; PY=$4
rm -rf "$OUT"; mkdir -p "$OUT"
fail() { echo "FAIL: $*"; exit 1; }
# run NAME ARGS...: runs gouge, output in $OUT/NAME.log, status in $rc
run() { local n=$1; shift; "$GOUGE" "$@" > "$OUT/$n.log" 2>&1; rc=$?; }

# --- 1. bodies scene, twice -------------------------------------------------
B=$SRC/data/verification/collision.toml
run bodies1 run "$B" -o "$OUT/bodies" --steps 20 -q
[ $rc = 0 ] || { cat "$OUT/bodies1.log"; fail "first run of a bodies scene exited $rc"; }
run bodies2 run "$B" -o "$OUT/bodies" --steps 20 -q
[ $rc = 0 ] || { cat "$OUT/bodies2.log"; fail "second run of a bodies scene into the same directory exited $rc"; }
grep -q "rebuilding\|meshing" "$OUT/bodies2.log" && fail "the second run did not reuse the mesh of the same scene"
echo "ok: a bodies scene runs twice into one directory, the second time on the same mesh"
# (hertz.toml: its mesher orders the triangles otherwise than mesh.msh does)
H=$SRC/data/verification/hertz.toml
run hself run "$H" -o "$OUT/hself" --steps 300 -q --threads 1
[ $rc = 0 ] || { cat "$OUT/hself.log"; fail "hertz.toml, meshed by the run, exited $rc"; }
run hmesh mesh "$H" -o "$OUT/hfile" -q
[ $rc = 0 ] || { cat "$OUT/hmesh.log"; fail "gouge mesh hertz.toml exited $rc"; }
run hfile run "$H" -o "$OUT/hfile" --steps 300 -q --threads 1
[ $rc = 0 ] || { cat "$OUT/hfile.log"; fail "hertz.toml on gouge mesh's file exited $rc"; }
"$PY" "$SRC/tests/cli/h5_same.py" "$OUT/hself" "$OUT/hfile" sensors.h5 frames.h5 checkpoint.h5 ||
  fail "a run that meshed hertz.toml itself differs from one on gouge mesh's file"
run hres run "$H" -o "$OUT/hself" --resume --steps 400 -q --threads 1
[ $rc = 0 ] || { cat "$OUT/hres.log"; fail "the checkpoint of a run that meshed hertz.toml itself does not resume (exit $rc)"; }
echo "ok: a run that meshes a bodies scene itself runs mesh.msh's mesh: the same files, and it resumes"

# --- 2. gouge scene, another seed ---------------------------------------------
T=$SRC/data/scenes/tiny.toml
D=$OUT/tiny
grep -q '^seed = 3$' "$T" || fail "tiny.toml no longer sets grains.seed = 3; adapt this test"
sed 's/^seed = 3$/seed = 4/' "$T" > "$OUT/tiny-seed4.toml"
sed 's/^duration = 1e-3$/duration = 2e-3/' "$T" > "$OUT/tiny-longer.toml"
cmp -s "$T" "$OUT/tiny-longer.toml" && fail "could not change run.duration of tiny.toml"
run tiny1 run "$T" -o "$D" --steps 5 -q
[ $rc = 0 ] || { cat "$OUT/tiny1.log"; fail "first run of tiny.toml exited $rc"; }
cp "$D/mesh.msh" "$OUT/mesh.first"; cp "$D/packing.csv" "$OUT/packing.first"

run same run "$T" -o "$D" --steps 5 -q --keep-mesh
[ $rc = 0 ] || { cat "$OUT/same.log"; fail "rerun of the same scene with --keep-mesh exited $rc"; }
grep -q "rebuilding" "$OUT/same.log" && fail "the same scene rebuilt its mesh"

run longer run "$OUT/tiny-longer.toml" -o "$D" --steps 5 -q --keep-mesh
[ $rc = 0 ] || { cat "$OUT/longer.log"; fail "a change of run.duration refused the mesh (exit $rc)"; }
cmp -s "$D/mesh.msh" "$OUT/mesh.first" || fail "a change of run.duration rewrote mesh.msh"
echo "ok: the same mesh values reuse mesh.msh (also after a change of run.duration)"

run keep run "$OUT/tiny-seed4.toml" -o "$D" --steps 5 -q --keep-mesh
[ $rc = 2 ] || { cat "$OUT/keep.log"; fail "--keep-mesh with another grains.seed exited $rc, not 2"; }
grep -q "grains.seed changed: 3 -> 4" "$OUT/keep.log" || { cat "$OUT/keep.log"; fail "the refusal does not name grains.seed"; }
grep -q "drop --keep-mesh" "$OUT/keep.log" || { cat "$OUT/keep.log"; fail "the refusal does not say what to do"; }
cmp -s "$D/mesh.msh" "$OUT/mesh.first" || fail "--keep-mesh refused but mesh.msh changed"
echo "ok: --keep-mesh refuses another grains.seed with exit 2 and leaves mesh.msh alone"

run rebuild run "$OUT/tiny-seed4.toml" -o "$D" --steps 5 -q
[ $rc = 0 ] || { cat "$OUT/rebuild.log"; fail "run with another grains.seed exited $rc"; }
grep -q "mesh.msh was built from a different scene (grains.seed changed: 3 -> 4); rebuilding" \
  "$OUT/rebuild.log" || { cat "$OUT/rebuild.log"; fail "no rebuild message naming grains.seed"; }
cmp -s "$D/packing.csv" "$OUT/packing.first" && fail "the rebuilt mesh has the old packing"
run mesh4 mesh "$OUT/tiny-seed4.toml" -o "$OUT/tiny-seed4-mesh" -q
[ $rc = 0 ] || { cat "$OUT/mesh4.log"; fail "gouge mesh of the seed-4 scene exited $rc"; }
for f in mesh.msh mesh.vtu sensors.csv packing.csv; do
  cmp -s "$D/$f" "$OUT/tiny-seed4-mesh/$f" || fail "the rebuilt $f is not what gouge mesh writes"
done
echo "ok: another grains.seed rebuilds the mesh (the files gouge mesh writes) and the run exits 0"

# --- 3. a mesh.msh from before the provenance ------------------------------------
awk '/^\$GougeMesh$/{skip=1} !skip{print} /^\$EndGougeMesh$/{skip=0}' "$D/mesh.msh" > "$OUT/old.msh"
grep -q GougeMesh "$OUT/old.msh" && fail "could not strip the section"
cp "$OUT/old.msh" "$D/mesh.msh"
run oldkeep run "$OUT/tiny-seed4.toml" -o "$D" --steps 5 -q --keep-mesh
[ $rc = 2 ] || { cat "$OUT/oldkeep.log"; fail "--keep-mesh with a mesh without provenance exited $rc"; }
grep -q "records no provenance" "$OUT/oldkeep.log" || { cat "$OUT/oldkeep.log"; fail "no reason given"; }
run old run "$OUT/tiny-seed4.toml" -o "$D" --steps 5 -q
[ $rc = 0 ] || { cat "$OUT/old.log"; fail "run over a mesh without provenance exited $rc"; }
grep -q "rebuilding" "$OUT/old.log" || fail "a mesh without provenance was not rebuilt"
cmp -s "$D/mesh.msh" "$OUT/tiny-seed4-mesh/mesh.msh" || fail "the rebuilt mesh.msh is not gouge mesh's"
echo "ok: a mesh.msh without provenance is rebuilt, or refused under --keep-mesh"
echo "rerun: all cases pass"
