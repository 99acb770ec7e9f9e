#!/usr/bin/env bash
# The dilatation test of model.md 4.4 (prm/dilatation.prm): error of the
# density and pressure profiles against the formula under the lid, against
# wall time, over meshes (15 to 120 cells, dt 2) and over time steps
# (dt 0.5 to 4 on 60 cells), each run to t = 600 from the same dense
# start. Writes dilatation.csv beside this script and dilatation.png
# (plot_dilatation.py), also copied to doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results_dilatation
rm -rf "$out"
mkdir -p "$out"
base=$top/prm/dilatation.prm
run() { # name cells dt
  scene "$1" "$base" "$out" \
    "subsection geometry" "  set generator arguments = 1,$2 : 0,0 : $("$python" -c "print(3/$2)"),3 : true" "end" \
    "subsection time stepping" "  set time step = $3" "  set end time = 600" "end" > /dev/null
}
for cells in 15 30 60 120; do run mesh_$cells $cells 2; done
for dt in 0.5 1 4; do run dt_$dt 60 $dt; done
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    s = json.load(open(path))
    m = s["measures"]
    name = os.path.basename(os.path.dirname(path))
    prm = open(os.path.join(results, name + ".prm")).read()
    cells = int(prm.split("generator arguments = 1,")[1].split(" ")[0])
    dt = float(prm.split("set time step = ")[1].split()[0])
    rows.append([name, cells, dt, s["n_dofs"], m["steps"], m["nonlinear_iterations"] / m["steps"],
                 m["step_cuts"], s["wall_time_s"], m["fast_state_density_error"],
                 m["fast_state_pressure_error"], m["max_mass_relative_change"],
                 m["fast_state_exact_density"], m["max_density"]])
rows.sort(key=lambda r: (r[0][:2], r[1], r[2]))
with open(os.path.join(here, "dilatation.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["run", "cells", "dt", "unknowns", "steps", "newton_iterations_per_step",
                "step_cuts", "wall_time_s", "density_error", "pressure_error",
                "max_mass_relative_change", "exact_base_density", "max_density"])
    w.writerows(rows)
PY
"$python" "$here/plot_dilatation.py" "$here"
cp "$here/dilatation.png" "$top/doc/figures/dilatation_work_precision.png"
