#!/usr/bin/env bash
# Ensemble of sheared tiny packings: grain-level vs per-pair contact state,
# standard vs inertia-preserving lumping (docs/verification.md, "Grain
# contacts in the gouge"). Prints one table row per (law, lumping) with the
# mean and spread over the seeds of: mean mu over the shear stage, the sliding
# fraction of contacts in stick phases, and the stick-slip drops.
# Usage: bench/ensemble_contact.sh [BUILD_DIR] [OUT_DIR] [SEEDS...]
# (defaults: build, out/ensemble, seeds 1 2 3). Two runs at a time; about
# 2 minutes per run on one core of the development machine.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/ensemble}
shift $(( $# > 2 ? 2 : $# )) || true
seeds=("$@")
((${#seeds[@]})) || seeds=(1 2 3)
mkdir -p "$out"
variants=()
for law in grain pair; do
  for lump in standard inertia; do
    for seed in "${seeds[@]}"; do
      name="$law-$lump-$seed"
      variants+=("$name")
      # tiny.toml driven at 50 mm/s for 20 ms: 1 mm of slip, 0.7 grain
      # diameters (inertial number V0/H d sqrt(rho/N) = 5e-3)
      /usr/bin/python3 - "$name" "$law" "$lump" "$seed" "$out/$name.toml" <<'PY'
import sys, re
name, law, lump, seed, path = sys.argv[1:]
s = open("data/scenes/tiny.toml").read()
s = s.replace('name = "tiny"', 'name = "%s"' % name)
s = re.sub(r"^seed = \d+", "seed = %s\nmass_lumping = \"%s\"" % (seed, lump), s, count=1, flags=re.M)
s = s.replace("[run]\n", "[run]\n")
s = re.sub(r"^duration = .*$", "duration = 0.02", s, count=1, flags=re.M)
s += '\n[contact]\nlaw = "%s"\n\n[drive]\nvelocity = 50.0e-3\nramp_time = 1.0e-3\n\n[output]\nframe_interval = 2.5e-4\n' % law
open(path, "w").write(s)
PY
    done
  done
done
run_one() {
  local name=$1
  "$build/gouge" run "$out/$name.toml" -o "$out/$name" -q --threads 1 > "$out/$name.log" 2>&1 &&
    "$build/gouge" analyze "$out/$name" --brief >> "$out/$name.log" 2>&1 ||
    echo "ensemble: $name failed (see $out/$name.log)" >&2
}
t0=$(date +%s)
for ((i = 0; i < ${#variants[@]}; i += 2)); do
  run_one "${variants[i]}" &
  if ((i + 1 < ${#variants[@]})); then run_one "${variants[i + 1]}" & fi
  wait
  echo "ensemble: $((i + 2 > ${#variants[@]} ? ${#variants[@]} : i + 2)) / ${#variants[@]} runs, $(( $(date +%s) - t0 )) s" >&2
done
/usr/bin/python3 bench/ensemble_table.py "$out" "${variants[@]}"
