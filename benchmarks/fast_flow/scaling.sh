#!/usr/bin/env bash
# The fast regime's iterative solver against mesh size in 2D, on the
# well-posed law (prm/fast_couette_fluctuation.prm: Couette flow of the law
# with fluctuation energy; doc/verification_fast.md, "Solvers"):
#  - FGMRES with the block preconditioner, 4 x 4 cells refined 2 to 6 times
#    (3.8e3 to 9.2e5 unknowns), at a fixed Courant number (dt = 0.08 / 2^r:
#    0.02 to 0.00125) and at a fixed dt of 0.001, 2 steps each;
#  - MUMPS on the same steps at the fixed Courant number, refined 2 to 5
#    times (refinement 6 needs more than 20 minutes).
#  - for comparison, the same FGMRES runs on the local-equilibrium law
#    (benchmarks/fast_flow/couette_2d.prm, ill-posed in 2D), refined 2 to 4
#    times.
# Newton iterations per step, FGMRES iterations per Newton iteration,
# assembly and solve time, peak memory. Writes scaling.csv beside this
# script and scaling.png (plot_scaling.py), also copied to doc/figures.
# Usage: scaling.sh [MICROPOLAR]
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
couette=$top/prm/fast_couette_fluctuation.prm
run() { # name refinements dt solver [scene]
  local name=$1 r=$2 dt=$3 solver=$4 base=${5:-$couette}
  {
    echo "include $base"
    printf 'subsection geometry\n  set global refinements = %s\nend\n' "$r"
    printf 'subsection time stepping\n  set time step = %s\n  set end time = %s\nend\n' \
      "$dt" "$("$python" -c "print(2 * $dt)")"
    printf 'subsection linear solver\n  set type = %s\nend\n' "$solver"
    printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\nend\n' \
      "$work/$name"
  } > "$work/$name.prm"
  /usr/bin/time -f "%M" -o "$work/$name.memory" "$exe" "$work/$name.prm" > /dev/null
}
for r in 2 3 4 5 6; do
  dt=$("$python" -c "print(0.08 / 2 ** $r)")
  run "fgmres_courant_r$r" "$r" "$dt" fgmres
  run "fgmres_dt0.001_r$r" "$r" 0.001 fgmres
  if [ "$r" -le 5 ]; then run "direct_courant_r$r" "$r" "$dt" direct; fi
  if [ "$r" -le 4 ]; then
    run "equilibrium-fgmres_courant_r$r" "$r" "$dt" fgmres "$here/couette_2d.prm" || true
    run "equilibrium-fgmres_dt0.001_r$r" "$r" 0.001 fgmres "$here/couette_2d.prm" || true
  fi
done
"$python" - "$work" "$here" <<'PY'
import csv, glob, json, os, sys
work, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(work, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    solver, policy, r = name.split("_")
    law = "local equilibrium" if solver.startswith("equilibrium-") else "fluctuation energy"
    solver = solver.replace("equilibrium-", "")
    s = json.load(open(path))
    m = s["measures"]
    newton = m["nonlinear_iterations"]
    memory = int(open(os.path.join(work, name + ".memory")).read().split()[-1]) / 1024
    rows.append([law, solver, "fixed Courant" if policy == "courant" else "fixed dt",
                 int(r[1:]), s["n_dofs"], m["final_time"] / m["steps"], m["steps"],
                 newton / m["steps"], m["linear_iterations"] / newton if solver == "fgmres" else 1,
                 m["step_cuts"], s["wall_time_s"], m["assembly_time_s"], m["solve_time_s"],
                 memory, m["max_mass_relative_change"]])
rows.sort(key=lambda r: (r[0], r[1], r[2], r[4]))
with open(os.path.join(here, "scaling.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["law", "solver", "time_step_policy", "refinements", "unknowns", "dt", "steps",
                "newton_iterations_per_step", "linear_iterations_per_newton_iteration",
                "step_cuts", "wall_time_s", "assembly_time_s", "solve_time_s", "peak_memory_mb",
                "max_mass_relative_change"])
    w.writerows(rows)
PY
"$python" "$here/plot_scaling.py" "$here"
cp "$here/scaling.png" "$top/doc/figures/fast_flow_scaling.png"
