#!/usr/bin/env bash
# The fast regime's 3D iterative solver against mesh size: the Couette flow
# of prm/fast_couette_fluctuation_3d.prm (the well-posed law) on n^3
# hexahedra (n = 4, 6, 8, 10), 2 steps at a fixed Courant number
# (dt = 0.08 / n). FGMRES with the AMG hierarchies kept (the default) on 1
# and 2 MPI ranks, FGMRES with them built for every solve (n <= 8), and
# MUMPS (n <= 8), all in one sitting. Newton iterations per step, FGMRES
# iterations per Newton iteration, preconditioner builds, assembly and solve
# time, peak memory of rank 0. Writes scaling_3d.csv beside this script and
# scaling_3d.png (plot_scaling_3d.py), also copied to doc/figures.
# With LARGEST=1 in the environment it runs only the largest case, 16^3
# hexahedra (225,448 unknowns, FGMRES with the hierarchies kept, 1 rank;
# 13 min here), into largest_3d.csv, which the plot adds.
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
run() { # name n ranks solver reuse
  local name=$1 n=$2 ranks=$3 solver=$4 reuse=$5
  local dt
  dt=$("$python" -c "print(0.08 / $n)")
  {
    echo "include $top/prm/fast_couette_fluctuation_3d.prm"
    printf 'subsection geometry\n  set generator arguments = %d,%d,%d : 0,0,0 : 1,1,1 : true\nend\n' \
      "$n" "$n" "$n"
    printf 'subsection time stepping\n  set time step = %s\n  set end time = %s\nend\n' \
      "$dt" "$("$python" -c "print(2 * $dt)")"
    printf 'subsection linear solver\n  set type = %s\n  set reuse preconditioner = %s\nend\n' \
      "$solver" "$reuse"
    printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\nend\n' \
      "$work/$name"
  } > "$work/$name.prm"
  /usr/bin/time -f "%M" -o "$work/$name.memory" \
    mpirun -np "$ranks" "$exe" "$work/$name.prm" > /dev/null
}
csv_name=scaling_3d.csv
if [ "${LARGEST:-0}" = 1 ]; then
  csv_name=largest_3d.csv
  run "fgmres-kept_1_16" 16 1 fgmres true
else
  for n in 4 6 8 10; do
    run "fgmres-kept_1_$n" "$n" 1 fgmres true
    run "fgmres-kept_2_$n" "$n" 2 fgmres true
    if [ "$n" -le 8 ]; then
      run "fgmres-rebuilt_1_$n" "$n" 1 fgmres false
      run "direct_1_$n" "$n" 1 direct true
    fi
  done
fi
"$python" - "$work" "$here" "$csv_name" <<'PY'
import csv, glob, json, os, sys
work, here, csv_name = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
for path in sorted(glob.glob(os.path.join(work, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    solver, ranks, n = name.split("_")
    s = json.load(open(path))
    m = s["measures"]
    newton = m["nonlinear_iterations"]
    memory = int(open(os.path.join(work, name + ".memory")).read().split()[-1]) / 1024
    rows.append([solver, int(ranks), int(n), s["n_dofs"], m["steps"], newton / m["steps"],
                 m["linear_iterations"] / newton if solver != "direct" else 1,
                 m["preconditioner_builds"], m["step_cuts"], s["wall_time_s"],
                 m["assembly_time_s"], m["solve_time_s"], memory, m["mean_pressure"]])
rows.sort(key=lambda r: (r[0], r[1], r[3]))
with open(os.path.join(here, csv_name), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["solver", "ranks", "n", "unknowns", "steps", "newton_iterations_per_step",
                "linear_iterations_per_newton_iteration", "preconditioner_builds", "step_cuts",
                "wall_time_s", "assembly_time_s", "solve_time_s", "peak_memory_mb",
                "mean_pressure"])
    w.writerows(rows)
PY
"$python" "$here/plot_scaling_3d.py" "$here"
cp "$here/scaling_3d.png" "$top/doc/figures/fast_flow_scaling_3d.png"
