#!/usr/bin/env bash
# postproc/paraview/chains.py under pvpython on a run's frames.xmf and
# contacts.xmf, headless on a private Xvfb; the image must hold the pale
# grains and the coloured network, not just background. Skipped (exit 77)
# when ParaView's pvpython is not installed (GOUGE_PVPYTHON names another one).
# usage: paraview_chains.sh CHAINS_PY RUN_DIR OUT PYTHON
set -uo pipefail
SCRIPT=$1 RUN=$2 OUT=$3 PY=$4
PV=${GOUGE_PVPYTHON:-$(command -v pvpython || true)}
if [ -z "$PV" ]; then
  echo "SKIP: pvpython not found (Debian package paraview; GOUGE_PVPYTHON=/path/to/pvpython to use another)"
  exit 77
fi
command -v Xvfb > /dev/null || { echo "FAIL: Xvfb (package xvfb) is needed to run pvpython headless"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"
# Our own X server on a free display (-displayfd picks it), ended on exit.
exec 3> "$OUT/display"
Xvfb -displayfd 3 -screen 0 1600x1200x24 -nolisten tcp > "$OUT/xvfb.log" 2>&1 &
xpid=$!
trap 'kill $xpid 2> /dev/null' EXIT
for _ in $(seq 50); do [ -s "$OUT/display" ] && break; sleep 0.1; done
n=$(head -1 "$OUT/display")
[ -n "$n" ] || { cat "$OUT/xvfb.log"; echo "FAIL: Xvfb did not start"; exit 1; }
DISPLAY=":$n" timeout 240 "$PV" "$SCRIPT" "$RUN" --out "$OUT/chains.png" --size 800x400 > "$OUT/pv.log" 2>&1 ||
  { tail -20 "$OUT/pv.log"; echo "FAIL: chains.py under $PV"; exit 1; }
"$PY" - "$OUT/chains.png" <<'PYEOF' || { echo "FAIL: the ParaView image"; exit 1; }
import sys
import matplotlib.image as mpimg
import numpy as np
a = np.rint(mpimg.imread(sys.argv[1])[:, :, :3] * 255).astype(int)
h, w, _ = a.shape
white = (a > 245).all(axis=2).mean()
grain = (((a.max(axis=2) - a.min(axis=2)) < 40) & (a.mean(axis=2) > 120) & (a.mean(axis=2) < 240)).mean()
# the colour bars sit at the right edge: the network is looked for left of them
c = a[:, : int(0.8 * w)]
coloured = ((c.max(axis=2) - c.min(axis=2)) > 60).mean()
ncol = len(np.unique(a.reshape(-1, 3), axis=0))
print(f"chains.png {w}x{h}: background {white:.3f}, pale grains {grain:.3f}, coloured {coloured:.4f}, {ncol} colours")
assert (w, h) == (800, 400)
assert 0.05 < white < 0.97, "background only, or none"
assert grain > 0.02, "no grains drawn"
assert coloured > 0.002 and ncol > 20, "no coloured network or stress"
PYEOF
echo "paraview_chains.sh: ok"
