#!/usr/bin/env bash
# Regenerates the golden files on purpose and shows what changed against the
# previous ones: `git diff --stat` of data/golden, then every value that moved.
# usage: tests/golden/regen.sh [--only SET]...   (BUILD_DIR=... to use another build)
# Commit the new files together with the change that moved them, and say why.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build}
gold=$root/data/golden
cmake --build "$build" --target golden_tool -j"$(nproc 2>/dev/null || echo 2)" >/dev/null
tool=$build/tests/golden/golden_tool
old=$(mktemp -d)
trap 'rm -rf "$old"' EXIT
mkdir -p "$gold"
cp "$gold"/*.json "$old"/ 2>/dev/null || true

commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=()
# the tree is dirty when anything but the golden files themselves differs from HEAD
if [ -n "$(git -C "$root" status --porcelain --untracked-files=no -- . ':!data/golden' 2>/dev/null)" ]; then
  dirty=(--dirty)
fi
"$tool" --write "$gold" --commit "$commit" "${dirty[@]}" "$@"

echo
echo "== git diff --stat -- data/golden"
git -C "$root" diff --stat -- data/golden || true
echo
echo "== values that moved (old -> new)"
rc=0
for f in "$gold"/*.json; do
  set_name=$(basename "$f" .json)
  if [ ! -e "$old/$set_name.json" ]; then
    echo "$set_name: new golden file"
    continue
  fi
  "$tool" --diff "$old" "$gold" --only "$set_name" || rc=$?
done
[ "$rc" -le 1 ] || exit "$rc"
exit 0
