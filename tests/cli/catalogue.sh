#!/usr/bin/env bash
# The bad-input catalogue: every command (check, mesh, run, analyze, export,
# render) fed truncated, corrupted, empty, non-UTF-8 and huge inputs, an
# output path that cannot be written, a disk that fills up (fault_write.so)
# and a signal. The rule asserted for each case:
#   exit 2: bad input; the message names the file or key and what is wrong;
#           nothing is written (no new or changed file, no output directory);
#   exit 1: a failure while running; the message names the file; what is left
#           is valid (check_outputs.py): no temporary leftovers, HDF5 files
#           open and say complete = 0, meshes and tables read.
# Usage: catalogue.sh GOUGE FAULT_LIB BASE_RUN WORK TINY_SCENE PYTHON
# BASE_RUN is a finished short tiny run (ctest fixture catalogue_run).
set -u
G=$1 FAULT=$2 BASE=$3 W=$4 TINY=$5 PY=$6
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$W"
mkdir -p "$W"
passed=0 failed=0
ok() {
  passed=$((passed + 1))
  local last
  last=$(tail -n1 <<<"$2")
  echo "ok   $1: ${last:0:200}"
}
bad() { failed=$((failed + 1)); echo "FAIL $1: $2"; }

# Files under a directory with size and checksum: "nothing written" means this
# listing is unchanged.
snap() { [ -d "$1" ] && (cd "$1" && find . -type f -print0 | sort -z | xargs -0 -r md5sum) || echo "(no directory)"; }

# expect2 NAME SUBSTRING DIR -- command...: exit 2, message has SUBSTRING, DIR
# unchanged (DIR "" = nothing to watch; a DIR that did not exist must not appear).
expect2() {
  local name=$1 want=$2 dir=$3
  shift 4
  local before msg rc
  before=$(snap "$dir")
  msg=$(timeout 60 "$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -ne 2 ]; then bad "$name" "exit $rc, expected 2: ${msg:0:300}"; return; fi
  if [[ "$msg" != *"$want"* ]]; then bad "$name" "message lacks '$want': ${msg:0:300}"; return; fi
  if [ -n "$dir" ] && [ "$(snap "$dir")" != "$before" ]; then bad "$name" "wrote into $dir"; return; fi
  ok "$name" "$msg"
}

# expect1 NAME SUBSTRING DIR -- command...: exit 1, message has SUBSTRING, and
# what DIR holds passes check_outputs.py.
expect1() {
  local name=$1 want=$2 dir=$3
  shift 4
  local msg rc chk
  msg=$(timeout 120 "$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -ne 1 ]; then bad "$name" "exit $rc, expected 1: ${msg:0:300}"; return; fi
  if [[ "$msg" != *"$want"* ]]; then bad "$name" "message lacks '$want': ${msg:0:300}"; return; fi
  if ! chk=$("$PY" "$HERE/check_outputs.py" "$dir" 2>&1); then bad "$name" "left invalid files: $chk"; return; fi
  ok "$name" "$msg"
}

# A disk that fills after N bytes written under DIR (fault_write.c), as a
# command prefix: $(full DIR N) gouge ... The sanitizer runtime, if any, does
# not mind coming after the preloaded library.
full() {
  echo env LD_PRELOAD="$FAULT" GOUGE_FAULT_DIR="$1" GOUGE_FAULT_WRITE_BYTES="$2" \
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0"
}

# A fresh copy of the base run (mesh.msh, sensors.h5, frames.h5, ...).
fresh() { rm -rf "$W/$1" && cp -r "$BASE" "$W/$1" && echo "$W/$1"; }

lines() { # FILE CODE: python on the list of lines L, written back
  "$PY" -c "import sys; p = sys.argv[1]; L = open(p).read().split('\n'); $2; open(p, 'w').write('\n'.join(L))" "$1"
}
h5edit() { "$PY" -c "import h5py, numpy as np, sys; f = h5py.File(sys.argv[1], 'r+'); $2" "$1"; }
truncate_to() { head -c "$2" "$1" > "$1.cut" && mv "$1.cut" "$1"; }
garble() { # FILE OFFSET COUNT: overwrite with 0xff bytes
  printf '\xff%.0s' $(seq "$3") | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
size() { stat -c %s "$1"; }

[ -f "$BASE/sensors.h5" ] || { echo "FAIL no base run in $BASE (fixture catalogue_run)"; exit 1; }

t0=$SECONDS
section() { echo "---- $1 ($((SECONDS - t0)) s so far)"; }
section scenes
# ---- 1. scenes: check, mesh and run --------------------------------------------
scene_case() { # name, substring, scene text (printf %b)
  local name=$1 want=$2 s="$W/$1.toml"
  printf '%b' "$3" > "$s"
  expect2 "scene $name (check)" "$want" "" -- "$G" check "$s"
  expect2 "scene $name (mesh)" "$want" "$W/out-$name" -- "$G" mesh "$s" -o "$W/out-$name"
  expect2 "scene $name (run)" "$want" "$W/out-$name" -- "$G" run "$s" -o "$W/out-$name" --until 1e-6 -q
}
scene_case empty "is empty" ''
scene_case comments_only "is empty" '# a scene\n\n   \n'
scene_case non_utf8_value "invalid utf-8" 'kind = "gouge"\nname = "caf\xe9"\n'
scene_case non_utf8_comment "invalid utf-8" '# \xff\xfe\nkind = "gouge"\n'
scene_case nul_byte "control characters" 'name = "a\x00b"\n'
scene_case huge_1e308 "geometry.layer_length" '[geometry]\nlayer_length = 1e308\n'
scene_case huge_1e400 "1e400" '[geometry]\nlayer_length = 1e400\n'
scene_case huge_int "64 bits" '[grains]\nseed = 99999999999999999999\n'
scene_case sensors_1e12 "sensors.count" '[sensors]\ncount = 1000000000000\n'
scene_case terabytes "32-bit" '[geometry]\nlayer_length = 10.0\nlayer_thickness = 1.0\nperiodic = false\n[grains]\ndiameter_small = 1e-4\ndiameter_large = 1.2e-4\n'
scene_case zero_duration "run.duration" '[run]\nduration = 0\n'
scene_case negative_triangles "grains.triangles" '[grains]\ntriangles = -24\n'
scene_case negative_stress "drive.normal_stress" '[drive]\nnormal_stress = -1e6\n'
scene_case nan "must be finite" '[drive]\nvelocity = nan\n'
scene_case inf "must be finite" '[drive]\nnormal_stress = inf\n'
scene_case minus_inf "must be finite" '[geometry]\nlayer_length = -inf\n'
mkdir -p "$W/a-directory.toml"
expect2 "scene is a directory (check)" "is a directory" "" -- "$G" check "$W/a-directory.toml"
expect2 "scene is a directory (mesh)" "is a directory" "$W/out-dir" -- "$G" mesh "$W/a-directory.toml" -o "$W/out-dir"

# Numeric options: nan, inf and negative values are bad input too.
d=$(fresh options)
expect2 "run --until nan" "--until: must be a finite number" "$d" -- "$G" run "$TINY" -o "$d" --until nan -q
expect2 "run --until -1" "--until: must be > 0" "$d" -- "$G" run "$TINY" -o "$d" --until -1 -q
expect2 "run --steps -5" "--steps: must be >= 0" "$d" -- "$G" run "$TINY" -o "$d" --steps -5 -q
expect2 "analyze --event-threshold nan" "--event-threshold: must be a finite number" "$d" -- "$G" analyze "$d" --event-threshold nan
expect2 "export --chain-threshold inf" "--chain-threshold: must be a finite number" "$d" -- "$G" export "$d" --chain-threshold inf
expect2 "render --frame 1000000000000" "is not in" "$d" -- "$G" render "$d" --frame 1000000000000

section "mesh.msh"
# ---- 2. mesh.msh: gouge run on a broken mesh ------------------------------------
# The run directory already holds a finished run: a refused mesh must leave
# its sensors.h5 and frames.h5 untouched.
msh_case() { # name, substring, edit command on $m
  local name=$1 want=$2 d m
  d=$(fresh "msh-$name")
  m="$d/mesh.msh"
  eval "$3"
  expect2 "mesh.msh $name (run)" "$want" "$d" -- "$G" run "$TINY" -o "$d" --until 1e-6 -q
}
msize=$(size "$BASE/mesh.msh")
msh_case empty "mesh.msh" ': > "$m"'
msh_case cut_10pc "mesh.msh:" 'truncate_to "$m" $((msize / 10))'
msh_case cut_50pc "mesh.msh:" 'truncate_to "$m" $((msize / 2))'
msh_case cut_90pc "mesh.msh:" 'truncate_to "$m" $((msize * 9 / 10))'
msh_case cut_last_line "expected \$EndPeriodic" 'truncate_to "$m" $((msize - 5))'
msh_case cut_before_periodic "\$Periodic section is missing" \
  'n=$(grep -n "^\$EndElements" "$m" | cut -d: -f1); head -n "$n" "$m" > "$m.x" && mv "$m.x" "$m"'
msh_case cut_before_elements "\$Elements missing" \
  'n=$(grep -n "^\$EndNodes" "$m" | cut -d: -f1); head -n "$n" "$m" > "$m.x" && mv "$m.x" "$m"'
msh_case garbage_bytes "mesh.msh:" 'garble "$m" $((msize / 2)) 64'
msh_case binary_noise "mesh.msh" \
  '"$PY" -c "import random, sys; random.seed(1); open(sys.argv[1], \"wb\").write(bytes(random.randrange(256) for _ in range(4096)))" "$m"'
msh_case wrong_node_count "node count does not match" \
  'lines "$m" "i = L.index(\"\$Nodes\") + 1; a = L[i].split(); a[1] = str(int(a[1]) + 1); L[i] = \" \".join(a)"'
msh_case missing_node "unknown node 99999" \
  'lines "$m" "i = L.index(\"\$Elements\") + 3; a = L[i].split(); a[1] = \"99999\"; L[i] = \" \".join(a)"'
msh_case huge_node_count "more than a file of" \
  'lines "$m" "i = L.index(\"\$Nodes\") + 1; a = L[i].split(); a[1] = \"1000000000000\"; L[i] = \" \".join(a)"'
msh_case negative_count "is negative" \
  'lines "$m" "i = L.index(\"\$Elements\") + 1; a = L[i].split(); a[0] = \"-3\"; L[i] = \" \".join(a)"'
msh_case repeated_node "repeated node" \
  'lines "$m" "i = next(k for k in range(L.index(\"\$Elements\") + 2, len(L)) if L[k].split()[0::2] == [\"2\", \"2\"]) + 1; a = L[i].split(); a[2] = a[1]; L[i] = \" \".join(a)"'

section "hdf5"
# ---- 3. sensors.h5 and frames.h5: analyze, export, render ------------------------
h5_case() { # name, file (sensors|frames), substring, edit command on $f, commands...
  local name=$1 which=$2 want=$3 edit=$4 d f
  shift 4
  d=$(fresh "h5-$name")
  f="$d/$which.h5"
  eval "$edit"
  for cmd in "$@"; do
    case $cmd in
    analyze) expect2 "$which.h5 $name (analyze)" "$want" "$d" -- "$G" analyze "$d" --no-plots --no-render ;;
    export) expect2 "$which.h5 $name (export)" "$want" "$d" -- "$G" export "$d" ;;
    render) expect2 "$which.h5 $name (render)" "$want" "$d" -- "$G" render "$d" --field particles --width 64 ;;
    esac
  done
}
# The dataset paths the edits below spell out are the documented ones
# (docs/output-format.md; the C++ code takes them from gouge/layout/layout.hpp).
for p in /time /friction /sensors/top/vx /mesh/tri /mesh/reference_position /mesh/body_role \
  /frames/NNNNNN/position /frames/NNNNNN/contacts/pair /frames/NNNNNN/contacts/normal_force \
  /frames/NNNNNN/contacts/tangential_force /frames/NNNNNN/contacts/normal \
  /frames/NNNNNN/contacts/sliding; do
  if grep -qF "| \`$p\` |" "$HERE/../../docs/output-format.md"; then ok "documented: $p" ""
  else bad "documented: $p" "not in docs/output-format.md"; fi
done
ssize=$(size "$BASE/sensors.h5")
fsize=$(size "$BASE/frames.h5")
for at in 0 100 $((ssize / 2)) $((ssize - 1)); do
  h5_case "cut_at_$at" sensors "sensors.h5" "truncate_to \"\$f\" $at" analyze
done
for at in 0 100 $((fsize / 2)) $((fsize - 1)); do
  h5_case "cut_at_$at" frames "frames.h5" "truncate_to \"\$f\" $at" analyze export render
done
h5_case garbage_superblock sensors "not a readable HDF5 file" 'garble "$f" 0 512' analyze
h5_case garbage_superblock frames "not a readable HDF5 file" 'garble "$f" 0 512' analyze export render
h5_case friction_2d sensors "one-dimensional" \
  'h5edit "$f" "n = f[\"time\"].shape[0]; del f[\"friction\"]; f[\"friction\"] = np.zeros((n, 3))"' analyze
h5_case time_2d sensors "one-dimensional" \
  'h5edit "$f" "n = f[\"time\"].shape[0]; del f[\"time\"]; f[\"time\"] = np.zeros((n, 2))"' analyze
h5_case sensors_1d sensors "sensor count mismatch" \
  'h5edit "$f" "n = f[\"time\"].shape[0]; del f[\"sensors/top/vx\"]; f[\"sensors/top/vx\"] = np.zeros(n)"' analyze
h5_case no_time sensors "no samples" 'h5edit "$f" "del f[\"time\"]"' analyze
h5_case huge_declared sensors "more than a file of" \
  'h5edit "$f" "del f[\"friction\"]; f.create_dataset(\"friction\", shape=(10**12,), chunks=(1024,), dtype=\"f8\")"' analyze
h5_case tri_2_columns frames "/mesh/tri" \
  'h5edit "$f" "t = f[\"mesh/tri\"][:, :2]; del f[\"mesh/tri\"]; f[\"mesh/tri\"] = t"' analyze export render
h5_case tri_bad_node frames "refers to node 1000000" \
  'h5edit "$f" "f[\"mesh/tri\"][0, 1] = 1000000"' analyze export render
h5_case frame_wrong_length frames "no complete frame" \
  'h5edit "$f" "g = f[\"frames/000000\"]; x = g[\"position\"][:5]; del g[\"position\"]; g[\"position\"] = x"' export render
h5_case contact_bad_element frames "refers to element" \
  'h5edit "$f" "g = f[\"frames/000000/contacts\"]; [g.__delitem__(k) for k in list(g)]; g[\"pair\"] = np.array([[10**7, 0]], \"i4\"); [g.__setitem__(k, np.ones(1)) for k in (\"normal_force\", \"tangential_force\")]; g[\"normal\"] = np.ones((1, 2)); g[\"sliding\"] = np.zeros(1, \"u1\")"' export render
h5_case huge_declared frames "more than a file of" \
  'h5edit "$f" "del f[\"mesh/reference_position\"]; f.create_dataset(\"mesh/reference_position\", shape=(10**12, 2), chunks=(1024, 2), dtype=\"f8\")"' export render
# Layout versions (docs/output-format.md): layout 1 had no layout_version
# attribute and is refused with the advice to rerun; a newer one is refused.
for which in sensors frames; do
  h5_case layout_1 $which "layout 1" 'h5edit "$f" "del f.attrs[\"layout_version\"]"' analyze
  h5_case layout_3 $which "newer than this gouge" 'h5edit "$f" "f.attrs[\"layout_version\"] = np.int32(3)"' analyze
done
h5_case layout_1 frames "layout 1" 'h5edit "$f" "del f.attrs[\"layout_version\"]"' export render
# Body roles decide which block is which.
h5_case no_body_role frames "/mesh/body_role" 'h5edit "$f" "del f[\"mesh/body_role\"]"' analyze export render
h5_case bad_body_role frames "is not a role" 'h5edit "$f" "f[\"mesh/body_role\"][0] = 9"' analyze export render

# A run marked incomplete is analysed, with a warning that says so.
d=$(fresh incomplete)
h5edit "$d/sensors.h5" 'f.attrs["complete"] = np.int32(0)'
h5edit "$d/frames.h5" 'f.attrs["complete"] = np.int32(0)'
msg=$("$G" analyze "$d" --no-plots --no-render 2>&1 >/dev/null)
rc=$?
if [ $rc -eq 0 ] && [[ "$msg" == *"sensors.h5' is marked incomplete"* ]] && [[ "$msg" == *"frames.h5' is marked incomplete"* ]] &&
  grep -q '"run_complete": false' "$d/analysis/summary.json"; then
  ok "complete = 0 (analyze)" "$(head -n1 <<<"$msg")"
else bad "complete = 0 (analyze)" "exit $rc: $msg"; fi
msg=$("$G" export "$d" 2>&1 >/dev/null)
rc=$?
if [ $rc -eq 0 ] && [[ "$msg" == *"marked incomplete"* ]]; then ok "complete = 0 (export)" "$msg"
else bad "complete = 0 (export)" "exit $rc: $msg"; fi

section "unwritable"
# ---- 4. paths that cannot be written -----------------------------------------------
mkdir -p "$W/unwritable"
: > "$W/unwritable/a-file"
expect1 "unwritable -o (mesh)" "a-file/sub" "$W/unwritable" -- "$G" mesh "$TINY" -o "$W/unwritable/a-file/sub" -q
expect1 "unwritable -o (run)" "a-file/sub" "$W/unwritable" -- "$G" run "$TINY" -o "$W/unwritable/a-file/sub" -q
d=$(fresh unwritable-render)
expect1 "unwritable -o (render)" "a-file/x.png" "$d" -- "$G" render "$d" -o "$W/unwritable/a-file/x.png" --width 64
d=$(fresh unwritable-export)
: > "$d/vtu"
expect1 "vtu is a file (export)" "vtu" "$d" -- "$G" export "$d"

section "disk full"
# ---- 5. a disk that fills up -------------------------------------------------------
for n in 0 2000 40000; do
  d="$W/full-mesh-$n"
  mkdir -p "$d"
  expect1 "disk full after $n B (mesh)" "No space left on device" "$d" -- $(full "$d" "$n") "$G" mesh "$TINY" -o "$d" -q
  [ -e "$d/mesh.msh" ] && bad "disk full after $n B (mesh)" "left a mesh.msh" || true
done
for n in 0 3000 30000 150000; do
  d=$(fresh "full-run-$n")
  expect1 "disk full after $n B (run)" "$d/" "$d" -- $(full "$d" "$n") "$G" run "$TINY" -o "$d" --until 2e-4 -q
  chk=$("$PY" "$HERE/check_outputs.py" "$d" --complete 0) || bad "disk full after $n B (run)" "$chk"
done
for n in 0 5000; do
  d=$(fresh "full-analyze-$n")
  "$G" analyze "$d" --no-plots --no-render > /dev/null 2>&1
  before=$(snap "$d/analysis")
  expect1 "disk full after $n B (analyze)" "full-analyze-$n/analysis" "$d" -- $(full "$d" "$n") "$G" analyze "$d" --no-plots --no-render
  [ "$(snap "$d/analysis")" = "$before" ] || bad "disk full after $n B (analyze)" "the previous analysis/ changed"
done
for n in 0 30000; do
  d=$(fresh "full-export-$n")
  expect1 "disk full after $n B (export)" "vtu" "$d" -- $(full "$d" "$n") "$G" export "$d"
  [ -e "$d/fields.pvd" ] && bad "disk full after $n B (export)" "wrote fields.pvd" || true
done
d=$(fresh full-render)
expect1 "disk full (render)" "particles_00000.png" "$d" -- $(full "$d" 0) "$G" render "$d" --field particles --width 64

section "signal"
# ---- 6. a signal: the files so far, marked incomplete ----------------------------------
d=$(fresh signal)
rm -f "$d/sensors.h5" "$d/frames.h5"
"$G" run "$TINY" -o "$d" -q > /dev/null 2> "$W/signal.err" &
pid=$!
for _ in $(seq 100); do [ -s "$d/sensors.h5" ] && break; sleep 0.1; done
sleep 1
kill -TERM $pid
wait $pid
rc=$?
msg=$(cat "$W/signal.err")
if [ $rc -eq 1 ] && [[ "$msg" == *"interrupted by signal 15"* ]] &&
  chk=$("$PY" "$HERE/check_outputs.py" "$d" --complete 0 2>&1); then
  ok "SIGTERM (run)" "$(grep -m1 interrupted <<<"$msg")"
else bad "SIGTERM (run)" "exit $rc: $msg ${chk:-}"; fi

section end
echo "$passed passed, $failed failed"
[ $failed -eq 0 ]
