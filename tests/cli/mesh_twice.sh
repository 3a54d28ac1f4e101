#!/usr/bin/env bash
# Meshes a scene twice into two directories and checks that every file is
# byte-identical (determinism), then leaves the first for the meshio test.
set -eu
GOUGE=$1; SCENE=$2; OUT=$3
rm -rf "$OUT" "$OUT-again"
"$GOUGE" mesh "$SCENE" -o "$OUT"
"$GOUGE" mesh "$SCENE" -o "$OUT-again" > /dev/null
for f in mesh.msh mesh.vtu sensors.csv packing.csv; do
  test -s "$OUT/$f" || { echo "missing $OUT/$f"; exit 1; }
  cmp "$OUT/$f" "$OUT-again/$f" || { echo "not deterministic: $f"; exit 1; }
done
rm -rf "$OUT-again"
echo "identical files from two runs"
