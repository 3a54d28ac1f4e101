#!/usr/bin/env bash
# The golden comparison must be able to fail. On copies of the golden files:
# an unchanged copy passes; a value moved by 1e-9 (relative) fails naming it;
# a value moved by 1e-14 passes and is reported as within tolerance; a changed
# run checksum fails; a missing or corrupt file exits 2 with a clear message.
# usage: selftest.sh GOLDEN_TOOL GOLDEN_DIR WORK_DIR PYTHON
set -u
tool=$1 gold=$2 work=$3 py=$4
rm -rf "$work" && mkdir -p "$work"
fails=0
expect() { # expect RC PATTERN DESCRIPTION -- COMMAND...
  local want=$1 pat=$2 what=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$want" ] || ! grep -q -- "$pat" <<<"$out"; then
    echo "selftest FAIL: $what: exit $rc (want $want), output lacks \"$pat\":"
    echo "$out" | sed 's/^/  | /'
    fails=$((fails + 1))
  else
    echo "selftest ok: $what (exit $rc)"
  fi
}
# perturb FILE CASE VALUE FACTOR: multiply one recorded value in place
perturb() {
  "$py" - "$@" <<'PYEOF'
import json, sys
path, case, value, factor = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
d = json.load(open(path))
c = next(c for c in d["cases"] if c["name"] == case)
v = next(v for v in c["values"] if v[0] == value)
v[2] = v[2] * factor
json.dump(d, open(path, "w"), indent=1)
PYEOF
}

cp "$gold"/damping.json "$work"/
expect 0 "all match" "unchanged copy passes" -- "$tool" --compare "$work" --only damping

perturb "$work"/damping.json approaching fn 1.000000001
expect 1 "fn .*OUT OF TOLERANCE" "fn moved by 1e-9 fails, naming fn" -- \
  "$tool" --compare "$work" --only damping

cp "$gold"/damping.json "$work"/
perturb "$work"/damping.json approaching fn 1.00000000000001
expect 0 "fn .*within tolerance" "fn moved by 1e-14 is reported and passes" -- \
  "$tool" --compare "$work" --only damping

cp "$gold"/run_collision.json "$work"/
"$py" - "$work"/run_collision.json <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
c = d["cases"][0]
c["checksum"] = "0" * 16 if c["checksum"] != "0" * 16 else "1" * 16
json.dump(d, open(sys.argv[1], "w"), indent=1)
PYEOF
expect 1 "checksum differs" "a changed run checksum fails" -- \
  "$tool" --diff "$gold" "$work" --only run_collision

rm -f "$work"/damping.json
expect 2 "golden file missing" "a missing file exits 2" -- "$tool" --compare "$work" --only damping

head -c 200 "$gold"/damping.json > "$work"/damping.json
expect 2 "not valid JSON" "a truncated file exits 2" -- "$tool" --compare "$work" --only damping

expect 2 "unknown set" "an unknown set exits 2" -- "$tool" --compare "$gold" --only nosuch

[ "$fails" -eq 0 ] || { echo "selftest: $fails check(s) failed"; exit 1; }
echo "selftest: all checks passed"
