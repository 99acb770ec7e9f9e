#!/usr/bin/env bash
# Hadamard's test of the fast regime in plane shear (doc/theory.md,
# "Well-posedness of the fast regime"): the job 'plane shear stability' on
#  - the local-equilibrium law (prm/plane_shear_stability.prm),
#  - the law with fluctuation energy (prm/plane_shear_stability_fluctuation.prm)
#    at relaxation rates lambda = 2, 1e2, 1e4 and 1e6,
# |k| from 1 to 1e5 (21 values), 360 directions each. Writes stability.csv
# (the most unstable direction of each |k|), check.csv (the job's growth
# rates against check.py, an independent implementation of the same
# linearization written from model.md alone) and stability.png, also copied
# to doc/figures/plane_shear_stability.png. Usage: run.sh [MICROPOLAR]
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
wave_numbers=$("$python" -c "print(', '.join('%g' % 10 ** (i / 4) for i in range(21)))")
grid=("subsection plane shear stability" "  set wave numbers = $wave_numbers" "end")
scene equilibrium "$top/prm/plane_shear_stability.prm" "$work" "${grid[@]}" > /dev/null
for lambda in 2 1e2 1e4 1e6; do
  scene "fluctuation_$lambda" "$top/prm/plane_shear_stability_fluctuation.prm" "$work" "${grid[@]}" \
    "subsection fluctuation energy" "  set relaxation rate = $lambda" "end" > /dev/null
done
"$python" - "$work" "$here" <<'PY'
import csv, json, os, sys
work, here = sys.argv[1], sys.argv[2]
rows = []
for name in ["equilibrium"] + ["fluctuation_" + l for l in ["2", "1e2", "1e4", "1e6"]]:
    s = json.load(open(os.path.join(work, name, "summary.json")))
    law = "local equilibrium" if name == "equilibrium" else "fluctuation energy"
    relaxation = "" if name == "equilibrium" else name.split("_")[1]
    for r in s["most_unstable"]:
        rows.append([law, relaxation, r["wave_number"], r["angle_deg"], r["growth_rate"],
                     r["frequency"]])
with open(os.path.join(here, "stability.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["law", "relaxation_rate", "wave_number", "angle_deg", "growth_rate", "frequency"])
    w.writerows(rows)
PY
"$python" "$here/check.py" "$work/equilibrium/growth_rates.csv" "$work/fluctuation_2/growth_rates.csv" \
  > "$here/check.csv"
cat "$here/check.csv"
"$python" "$here/plot.py" "$here"
cp "$here/stability.png" "$top/doc/figures/plane_shear_stability.png"
