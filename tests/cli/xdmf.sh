#!/usr/bin/env bash
# frames.xmf / contacts.xmf of a short run (xdmf.toml), read back against
# frames.h5 (xdmf_check.py: meshio's TimeSeriesReader, h5py); the contact VTU
# files of `gouge export`; the chains of `gouge analyze` referenced;
# `gouge render --field contacts`; `gouge export
# --xdmf` on the same run stripped of the XDMF datasets (a run of an older
# gouge: they are copied into xdmf.h5, and say so); a killed run leaves no
# frames.xmf that looks complete.
# usage: xdmf.sh GOUGE RUN_DIR OUT PYTHON
set -uo pipefail
GOUGE=$1 RUN=$2 OUT=$3 PY=$4
HERE=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"
[ -s "$RUN/frames.xmf" ] && [ -s "$RUN/contacts.xmf" ] || fail "gouge run wrote no frames.xmf / contacts.xmf in $RUN"
! ls "$RUN"/*.tmp* > /dev/null 2>&1 || fail "gouge run left temporary files in $RUN"
cp -r "$RUN" "$OUT/run"
D=$OUT/run

"$GOUGE" export "$D" > "$OUT/export.log" 2>&1 || { cat "$OUT/export.log"; fail "gouge export"; }
nvtu=$(ls "$D"/vtu/contacts_*.vtu | wc -l)
nfr=$(ls "$D"/vtu/frame_*.vtu | wc -l)
[ "$nvtu" = "$nfr" ] && [ "$nvtu" -ge 3 ] || fail "$nvtu contact VTU files for $nfr frames"
grep -q 'file="vtu/contacts_000000.vtu"' "$D/contacts.pvd" || fail "contacts.pvd does not list contacts_000000.vtu"
"$PY" "$HERE/xdmf_check.py" "$D" --exported || fail "xdmf_check.py on the run (and its exported contact VTU files)"

# gouge analyze writes the chains beside its tables (analysis/chains.h5) and
# points frames.xmf and contacts.xmf at them. A low threshold (1 kPa): this
# short run has not reached the paper's 0.4 MPa.
"$GOUGE" analyze "$D" --no-plots --no-render --chain-threshold 1e3 > "$OUT/analyze.log" 2>&1 ||
  { tail -5 "$OUT/analyze.log"; fail "gouge analyze"; }
"$PY" - "$D" <<'PYEOF' || fail "the chains of gouge analyze in frames.xmf / contacts.xmf"
import sys
import h5py
import meshio
import numpy as np
d = sys.argv[1]
C = h5py.File(d + "/analysis/chains.h5", "r")
with meshio.xdmf.TimeSeriesReader(d + "/frames.xmf") as R:
    R.read_points_cells()
    k = R.num_steps - 1
    t, p, c = R.read_data(k)
    ch = C["frames/%06d/chain" % k][:]
    assert np.array_equal(c["chain"][0], ch), "chain attribute differs from chains.h5"
    assert (ch >= 0).any(), "no chain at 1 kPa"
    assert np.array_equal(c["chain_isolated"][0], C["frames/%06d/isolated" % k][:])
x = open(d + "/contacts.xmf").read()
assert ("analysis/chains.h5:/frames/%06d/network_chain" % k) in x
nc = C["frames/%06d/network_chain" % k][:]
assert (nc >= 0).any(), "no line in a chain"
print(f"analyze: step {k}: {(ch >= 0).sum()} chain triangles, {(nc >= 0).sum()} of {len(nc)} lines in chains")
PYEOF

# The network drawn: line widths from |F_n| / median; an image of the
# requested size with more than the grains' and background's colours, and
# darker pixels (the lines) than the same frame drawn without the network.
last=$(ls "$D"/vtu/frame_*.vtu | tail -1 | sed 's/.*frame_0*\([0-9][0-9]*\)\.vtu/\1/')
"$GOUGE" render "$D" --field contacts --width 640 -o "$OUT/contacts.png" > "$OUT/render.log" 2>&1 ||
  { cat "$OUT/render.log"; fail "gouge render --field contacts"; }
# frame 0 has no contact yet: the same picture without lines
"$GOUGE" render "$D" --field contacts --frame 0 --width 640 -o "$OUT/contacts0.png" > /dev/null 2>&1 ||
  fail "gouge render --field contacts --frame 0"
"$PY" - "$OUT/contacts.png" "$OUT/contacts0.png" <<'PYEOF' || fail "the contacts image"
import sys
import matplotlib.image as mpimg
import numpy as np
def stats(f):
    a = np.rint(mpimg.imread(f)[:, :, :3] * 255).astype(int)
    assert a.shape[1] == 640, a.shape
    dark = ((a < 64).all(axis=2)).mean()
    grain = ((a[:, :, 0] == 246) & (a[:, :, 1] == 241)).mean()
    orange = ((a[:, :, 0] > 200) & (a[:, :, 1] > 90) & (a[:, :, 1] < 150) & (a[:, :, 2] < 40)).mean()
    return dark, grain, orange
d1, g1, o1 = stats(sys.argv[1])
d0, g0, o0 = stats(sys.argv[2])
print(f"contacts.png: dark {d1:.4f}, pale grain {g1:.3f}, orange (sliding) {o1:.4f}; "
      f"frame 0 (no contacts): dark {d0:.4f}, orange {o0:.4f}")
assert g1 > 0.05, "no pale grains"
assert (d1 + o1) - (d0 + o0) > 0.002, "no network lines over the frame without contacts"
PYEOF

# An older run: the same files without the XDMF datasets and XDMF files.
O=$OUT/old
cp -r "$RUN" "$O"
rm -f "$O"/*.xmf
"$PY" - "$O/frames.h5" <<'PYEOF' || fail "stripping the XDMF datasets"
import sys, h5py
with h5py.File(sys.argv[1], "r+") as F:
    for g in F["frames"].values():
        for n in ("displacement3", "velocity3", "network"):
            del g[n]
PYEOF
"$GOUGE" export --xdmf "$O" > "$OUT/old.log" 2>&1 || { cat "$OUT/old.log"; fail "gouge export --xdmf"; }
grep -q "copied into $O/xdmf.h5" "$OUT/old.log" || { cat "$OUT/old.log"; fail "export --xdmf does not say what it copied"; }
"$PY" "$HERE/xdmf_check.py" "$O" || fail "xdmf_check.py on the older run exported with --xdmf"
"$GOUGE" export --xdmf "$D" > "$OUT/new.log" 2>&1 || fail "gouge export --xdmf on a new run"
grep -q "nothing copied" "$OUT/new.log" && [ ! -e "$D/xdmf.h5" ] || { cat "$OUT/new.log"; fail "export --xdmf copied from a run that has every dataset"; }

# A run killed outright leaves no frames.xmf of the previous run behind, and
# an interrupted one (SIGTERM) one that says complete = 0.
K=$OUT/killed
cp -r "$RUN" "$K"
GOUGE_TEST_KILL_AT_STEP=120000 "$GOUGE" run "$HERE/xdmf.toml" -o "$K" --until 3e-3 -q > /dev/null 2>&1
[ ! -e "$K/frames.xmf" ] || fail "a killed run left a frames.xmf"
"$GOUGE" export --xdmf "$K" > /dev/null 2>&1 || fail "export --xdmf after a kill"
grep -q '<Information Name="complete" Value="0"/>' "$K/frames.xmf" || fail "frames.xmf of a killed run does not say complete = 0"
echo "xdmf.sh: all checks passed"
