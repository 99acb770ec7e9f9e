#!/usr/bin/env bash
# The fast regime (scene/equations = fast) in simple shear: Newton and
# linear iterations per step and wall time against mesh size, and the
# error of p and sigma_yx against model.md 4.3 at the end of a perturbed
# run (the relaxation, not the discretization, sets it). Writes
# newton.csv beside this script and newton.png (plot.py), also copied to
# doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
shear=$top/prm/fast_simple_shear.prm
for r in 0 1 2 3 4; do
  scene shear_r$r "$shear" "$out" \
    "subsection geometry" "  set global refinements = $r" "end" \
    "subsection time stepping" "  set time step = 0.1" "  set end time = 2" "end" > /dev/null
done
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, math, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "shear_r*", "summary.json"))):
    s = json.load(open(path))
    m = s["measures"]
    rows.append([s["n_dofs"], m["steps"], m["nonlinear_iterations"] / m["steps"],
                 m["max_linear_iterations_per_step"], m["step_cuts"], s["wall_time_s"],
                 m["assembly_time_s"], m["solve_time_s"], m["max_mass_relative_change"]])
rows.sort()
with open(os.path.join(here, "newton.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["unknowns", "steps", "newton_iterations_per_step", "max_linear_iterations_per_step",
                "step_cuts", "wall_time_s", "assembly_time_s", "solve_time_s",
                "max_mass_relative_change"])
    w.writerows(rows)
PY
"$python" "$here/plot.py" "$here"
cp "$here/newton.png" "$top/doc/figures/fast_flow_newton.png"
