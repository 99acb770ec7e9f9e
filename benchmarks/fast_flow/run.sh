#!/usr/bin/env bash
# The fast regime's Newton iterations against mesh size on a
# two-dimensional flow (couette_2d.prm: Couette flow of the
# local-equilibrium collisional law from a density perturbed along both
# axes), with the direct solver (MUMPS): 4 x 4 cells refined 3 to 6 times
# (1.4e4 to 8.6e5 unknowns), 3 steps of dt 0.01: Newton iterations per
# step, assembly and solve time. The iterative solver is measured by
# scaling.sh, on the law with fluctuation energy (this law is ill-posed in
# 2D: doc/theory.md, "Well-posedness of the fast regime"). Writes
# newton.csv beside this script and newton.png (plot.py), also copied to
# doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
couette=$here/couette_2d.prm
for r in 3 4 5 6; do
  scene direct_dt0.01_r$r "$couette" "$out" \
    "subsection geometry" "  set global refinements = $r" "end" \
    "subsection linear solver" "  set type = direct" "end" > /dev/null
done
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    solver, dt, r = name.split("_")
    s = json.load(open(path))
    m = s["measures"]
    newton = m["nonlinear_iterations"]
    rows.append([solver, float(dt[2:]), int(r[1:]), s["n_dofs"], m["steps"], newton / m["steps"],
                 1, m["step_cuts"],
                 s["wall_time_s"], m["assembly_time_s"], m["solve_time_s"],
                 m["max_mass_relative_change"]])
rows.sort(key=lambda r: (r[0], r[1], r[3]))
with open(os.path.join(here, "newton.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["solver", "dt", "refinements", "unknowns", "steps", "newton_iterations_per_step",
                "linear_iterations_per_newton_iteration", "step_cuts", "wall_time_s",
                "assembly_time_s", "solve_time_s", "max_mass_relative_change"])
    w.writerows(rows)
PY
"$python" "$here/plot.py" "$here"
cp "$here/newton.png" "$top/doc/figures/fast_flow_newton.png"
