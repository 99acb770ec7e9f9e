#!/usr/bin/env bash
# The fast regime's nonlinear and linear iterations against mesh size on a
# two-dimensional flow (couette_2d.prm: Couette flow of the collisional
# law from a density perturbed along both axes):
#  - direct solver (MUMPS), 4 x 4 cells refined 3 to 6 times (1.4e4 to
#    8.6e5 unknowns), 3 steps of dt 0.01: Newton iterations per step,
#    assembly and solve time;
#  - FGMRES with the block preconditioner, refined 2 to 4 times, at dt 0.01
#    and 0.001, 2 steps: linear iterations per Newton iteration.
# Writes newton.csv beside this script and newton.png (plot.py), also
# copied to doc/figures.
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
for dt in 0.01 0.001; do
  for r in 2 3 4; do
    scene fgmres_dt${dt}_r$r "$couette" "$out" \
      "subsection geometry" "  set global refinements = $r" "end" \
      "subsection linear solver" "  set type = fgmres" "  set max iterations = 5000" "end" \
      "subsection time stepping" "  set time step = $dt" "  set end time = $("$python" -c "print(2*$dt)")" "end" \
      > /dev/null || true
  done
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
                 m["linear_iterations"] / newton if solver == "fgmres" else 1, m["step_cuts"],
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
