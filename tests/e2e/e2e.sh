#!/usr/bin/env bash
# tiny.toml through the whole pipeline, each stage reading what the previous
# one wrote; e2e_check.py then checks files, layouts and figures.
# Usage: e2e.sh GOUGE SCENE OUTDIR PYTHON
set -eu
G=$1 SCENE=$2 OUT=$3 PY=$4
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$OUT"
mkdir -p "$OUT"
t0=$SECONDS
stage() { echo "e2e: [$((SECONDS - t0)) s] $*"; }
stage gouge mesh
"$G" mesh "$SCENE" -o "$OUT" -q > "$OUT/mesh.txt"
stage gouge run
"$G" run "$SCENE" -o "$OUT" -q > "$OUT/run.txt"
cat "$OUT/run.txt"
stage gouge analyze
"$G" analyze "$OUT" > "$OUT/analyze.txt"
stage gouge export
"$G" export "$OUT"
stage gouge render
"$G" render "$OUT" --field sigma1 -o "$OUT/render_sigma1.png"
stage checks
"$PY" "$HERE/e2e_check.py" "$OUT"
stage done
