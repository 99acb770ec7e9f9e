#!/usr/bin/env bash
# Runs one regression scene and compares its summary.json with the stored one.
#   run.sh MICROPOLAR COMPARE SCENE.prm EXPECTED.json
# The tolerances are the scene's '# regression:' line (relative, absolute,
# ignore). Run from the build folder; the output goes to regression_output/.
set -euo pipefail
micropolar=$1
compare=$2
scene=$3
expected=$4
name=$(basename "$scene" .prm)
line=$(grep -m1 '^# regression:' "$scene" | sed 's/^# regression://')
relative=$(echo "$line" | sed -n 's/.*relative *= *\([^,]*\).*/\1/p')
absolute=$(echo "$line" | sed -n 's/.*absolute *= *\([^,]*\).*/\1/p')
ignore=$(echo "$line" | sed -n 's/.*ignore *= *\(.*\)$/\1/p')
rm -rf "regression_output/$name"
"$micropolar" "$scene" > "regression_$name.log" 2>&1 || {
  echo "micropolar $scene failed (exit $?):"
  tail -20 "regression_$name.log"
  exit 1
}
exec "$compare" "$expected" "regression_output/$name/summary.json" "${relative:-1e-10}" \
  "${absolute:-0}" $ignore
