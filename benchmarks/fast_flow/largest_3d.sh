#!/usr/bin/env bash
# The largest 3D run of the fast regime's iterative solver: the Couette flow
# of prm/fast_couette_fluctuation_3d.prm on 16^3 hexahedra (225,448
# unknowns), 2 steps at the fixed Courant number of scaling_3d.sh
# (dt = 0.08 / 16), FGMRES with the AMG hierarchies kept, 1 rank. Writes
# largest_3d.csv beside this script, with the columns of scaling_3d.csv
# (13 min here).
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
n=16
{
  echo "include $top/prm/fast_couette_fluctuation_3d.prm"
  printf 'subsection geometry\n  set generator arguments = %d,%d,%d : 0,0,0 : 1,1,1 : true\nend\n' \
    "$n" "$n" "$n"
  printf 'subsection time stepping\n  set time step = 0.005\n  set end time = 0.01\nend\n'
  printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\nend\n' \
    "$work/run"
} > "$work/run.prm"
/usr/bin/time -f "%M" -o "$work/run.memory" "$exe" "$work/run.prm" > /dev/null
"$python" - "$work" "$here" "$n" <<'PY'
import csv, json, os, sys
work, here, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
s = json.load(open(os.path.join(work, "run", "summary.json")))
m = s["measures"]
newton = m["nonlinear_iterations"]
memory = int(open(os.path.join(work, "run.memory")).read().split()[-1]) / 1024
with open(os.path.join(here, "largest_3d.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["solver", "ranks", "n", "unknowns", "steps", "newton_iterations_per_step",
                "linear_iterations_per_newton_iteration", "preconditioner_builds", "step_cuts",
                "wall_time_s", "assembly_time_s", "solve_time_s", "peak_memory_mb",
                "mean_pressure"])
    w.writerow(["fgmres-kept", 1, n, s["n_dofs"], m["steps"], newton / m["steps"],
                m["linear_iterations"] / newton, m["preconditioner_builds"], m["step_cuts"],
                s["wall_time_s"], m["assembly_time_s"], m["solve_time_s"], memory,
                m["mean_pressure"]])
PY
