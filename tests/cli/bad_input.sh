#!/usr/bin/env bash
# Each kind of bad input must give exit code 2, a message that names the
# problem, and no output directory at all.
set -u
GOUGE=$1
WORK=$2
rm -rf "$WORK"; mkdir -p "$WORK"
fails=0; passed=0

case_() { # name, expected-substring, scene-text ('' = no file)
  local name=$1 expect=$2 text=$3
  local scene="$WORK/$name.toml" out="$WORK/out-$name"
  if [ -n "$text" ]; then printf '%b' "$text" > "$scene"; else scene="$WORK/missing-$name.toml"; fi
  for cmd in mesh check; do
    local args=("$cmd" "$scene")
    [ "$cmd" = mesh ] && args+=(-o "$out")
    local msg rc
    msg=$("$GOUGE" "${args[@]}" 2>&1 >/dev/null); rc=$?
    if [ $rc -ne 2 ]; then echo "FAIL $name ($cmd): exit $rc, expected 2: $msg"; fails=$((fails+1)); continue; fi
    if [[ "$msg" != *"$expect"* ]]; then echo "FAIL $name ($cmd): message lacks '$expect': $msg"; fails=$((fails+1)); continue; fi
    if [ -e "$out" ]; then echo "FAIL $name ($cmd): wrote $out"; fails=$((fails+1)); continue; fi
    passed=$((passed+1))
    echo "ok   $name ($cmd): $msg"
  done
}

case_ syntax      "syntax error"                 '[geometry]\nlayer_length = = 1\n'
case_ syntax_line ".toml:3:"                     '[geometry]\nlayer_length = 0.024\nperiodic = tru\n'
case_ unknown     'did you mean "geometry.layer_thickness"' '[geometry]\nlayer_thicknes = 0.01\n'
case_ type        "expected a number"            '[drive]\nvelocity = "fast"\n'
case_ negative    "out of range"                 '[geometry]\nblock_thickness = -0.02\n'
case_ poisson     "[0, 0.5)"                     '[materials.grain]\npoisson_ratio = 0.5\n'
case_ thin        "thinner than the largest grain" '[geometry]\nlayer_thickness = 1.0e-3\n'
case_ sensors     "do not fit"                   '[sensors]\ncount = 500\n'
case_ ring        "6 K^2"                        '[grains]\npattern = "ring"\ntriangles = 100\n'
case_ farfield    "not inside a block"           '[sensors]\nfarfield = [[0.01, 0.0]]\n'
case_ missing     "cannot open scene file"       ''

# Bad arguments are bad input too.
msg=$("$GOUGE" mesh 2>&1); rc=$?
if [ $rc -eq 2 ]; then passed=$((passed+1)); else echo "FAIL no-args: exit $rc"; fails=$((fails+1)); fi

# An output directory that cannot be created is a clear I/O error (exit 1).
good="$WORK/good.toml"
printf '[sensors]\ncount = 10\n' > "$good"
touch "$WORK/a-file"
msg=$("$GOUGE" mesh "$good" -o "$WORK/a-file/sub" 2>&1 >/dev/null); rc=$?
if [ $rc -eq 1 ] && [[ "$msg" == *"cannot create output directory"* ]]; then
  passed=$((passed+1)); echo "ok   unwritable: $msg"
else echo "FAIL unwritable: exit $rc: $msg"; fails=$((fails+1)); fi

echo "$passed passed, $fails failed"
[ $fails -eq 0 ]
