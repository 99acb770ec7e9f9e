#!/usr/bin/env bash
# The 3D fast chute (prm/chute_fast_3d.prm, from its exact state) on 1 and
# 2 MPI ranks against mesh size: boxes of n x 8n x n hexahedra (n = 2, 3,
# 4; periodic in x and z), 3 steps of dt 0.5 with the direct solver
# (MUMPS). Newton iterations per step, assembly and solve time, mass
# change. Writes chute_3d.csv beside this script and chute_3d.png
# (plot_chute_3d.py), also copied to doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results_chute_3d
rm -rf "$out"
mkdir -p "$out"
for n in 2 3 4; do
  ny=$((8 * n))
  width=$("$python" -c "print(1 / 8)")
  for ranks in 1 2; do
    name=ranks${ranks}_n$n
    {
      echo "include $top/prm/chute_fast_3d.prm"
      printf 'subsection geometry\n  set generator arguments = %d,%d,%d : 0,0,0 : %s,1,%s : true\nend\n' \
        "$n" "$ny" "$n" "$width" "$width"
      printf 'subsection time stepping\n  set end time = 1.5\nend\n'
      printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\n  set profile =\nend\n' \
        "$out/$name"
    } > "$out/$name.prm"
    mpirun -np "$ranks" "$exe" "$out/$name.prm" > "$out/$name.log"
  done
done
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    ranks, n = name.split("_")
    s = json.load(open(path))
    m = s["measures"]
    rows.append([int(ranks[5:]), int(n[1:]), s["n_dofs"], m["steps"],
                 m["nonlinear_iterations"] / m["steps"], m["step_cuts"], s["wall_time_s"],
                 m["assembly_time_s"], m["solve_time_s"], m["max_mass_relative_change"],
                 m["fast_state_pressure_error"]])
rows.sort(key=lambda r: (r[0], r[2]))
with open(os.path.join(here, "chute_3d.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["ranks", "n", "unknowns", "steps", "newton_iterations_per_step", "step_cuts",
                "wall_time_s", "assembly_time_s", "solve_time_s", "max_mass_relative_change",
                "fast_state_pressure_error"])
    w.writerows(rows)
PY
"$python" "$here/plot_chute_3d.py" "$here"
cp "$here/chute_3d.png" "$top/doc/figures/fast_chute_3d.png"
