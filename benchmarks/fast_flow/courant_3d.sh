#!/usr/bin/env bash
# What limits the fast regime's 3D iterative solver: the Courant number.
# FGMRES iterations per Newton iteration of one step against the Courant
# number C = dt |v|max / h (h: smallest vertex distance over the velocity
# degree, the summary's advective_time_step_limit = h / |v|max), and at a
# fixed C against the mesh size, all in one sitting:
#  - sweep: the 3D Couette flow of prm/fast_couette_fluctuation_3d.prm (4^3
#    hexahedra) with and without convective inertia, and the 3D fast chute
#    of prm/chute_fast_fluctuation_3d.prm (2 x 16 x 2 hexahedra), one step
#    at C = 0.5 to 16;
#  - mesh: the 3D chute on n x 8n x n hexahedra (n = 2 to 8) at C = 1,
#    two steps, FGMRES with the AMG kept on 1 and 2 ranks and MUMPS on 1
#    rank (n <= 4).
# Writes courant_3d.csv beside this script and courant_3d.png
# (plot_courant_3d.py), also copied to doc/figures.
# With LARGEST=1 in the environment it runs only the largest chutes, n = 10
# and 14 (445,608 and 1,186,200 unknowns) on 1 and 2 ranks, with the peak
# memory of the largest rank (/usr/bin/time), into courant_3d_largest.csv,
# which the plot adds (27 min here).
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
# the largest speed of the exact chute, 2/3 B at the lid (model.md 4.6)
chute_speed=$("$python" -c "
from math import *
g, th, mu, Te, a, rho0, rhos = 1, 18 * pi / 180, 0.5, 1, 0.05, 0.64, 1
rho = rhos * (10 * tan(th) / (3 * sqrt(10) * mu))**3
print(2 / 3 * sqrt(50 * g * cos(th) * (rho0 - rho) / (3 * Te * a**2 * rho0)))")
run() { # name scene n steps dt ranks solver [extra prm lines]
  local name=$1 scene=$2 n=$3 steps=$4 dt=$5 ranks=$6 solver=$7
  shift 7
  {
    echo "include $top/prm/$scene.prm"
    if [ "$scene" = chute_fast_fluctuation_3d ]; then
      printf 'subsection geometry\n  set generator arguments = %d,%d,%d : 0,0,0 : 0.125,1,0.125 : true\nend\n' \
        "$n" $((8 * n)) "$n"
    else
      printf 'subsection geometry\n  set generator arguments = %d,%d,%d : 0,0,0 : 1,1,1 : true\nend\n' \
        "$n" "$n" "$n"
    fi
    printf 'subsection time stepping\n  set time step = %s\n  set end time = %s\nend\n' \
      "$dt" "$("$python" -c "print($steps * $dt)")"
    printf 'subsection linear solver\n  set type = %s\n  set max iterations = 20000\nend\n' "$solver"
    printf '%s\n' "$@"
    printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\n  set profile =\nend\n' \
      "$work/$name"
  } > "$work/$name.prm"
  /usr/bin/time -f "%M" -o "$work/$name.memory" \
    mpirun -np "$ranks" "$exe" "$work/$name.prm" > "$work/$name.log"
}
csv_name=courant_3d.csv
if [ "${LARGEST:-0}" = 1 ]; then
  csv_name=courant_3d_largest.csv
  for n in 10 14; do
    dt=$("$python" -c "print(1 / (8 * $n) / 2 / $chute_speed)")
    run "mesh_chute_1_${n}_1" chute_fast_fluctuation_3d "$n" 2 "$dt" 1 fgmres
    run "mesh_chute_2_${n}_1" chute_fast_fluctuation_3d "$n" 2 "$dt" 2 fgmres
  done
else
for courant in 0.5 1 2 4 8 16; do
  dt=$("$python" -c "print($courant * 0.125 / 10)") # h = 1/4 / 2, |v|max = U = 10
  run "sweep_couette_1_4_$courant" fast_couette_fluctuation_3d 4 1 "$dt" 1 fgmres
  run "sweep_couette-without-convection_1_4_$courant" fast_couette_fluctuation_3d 4 1 "$dt" 1 fgmres \
    "subsection material" "  set convective inertia = false" "end"
  if [ "$courant" != 16 ]; then
    dt=$("$python" -c "print($courant * (1 / 16 / 2) / $chute_speed)")
    run "sweep_chute_1_2_$courant" chute_fast_fluctuation_3d 2 1 "$dt" 1 fgmres
  fi
done
for n in 2 3 4 5 6 8; do
  dt=$("$python" -c "print(1 / (8 * $n) / 2 / $chute_speed)")
  run "mesh_chute_1_${n}_1" chute_fast_fluctuation_3d "$n" 2 "$dt" 1 fgmres
  run "mesh_chute_2_${n}_1" chute_fast_fluctuation_3d "$n" 2 "$dt" 2 fgmres
  if [ "$n" -le 4 ]; then
    run "mesh_chute-direct_1_${n}_1" chute_fast_fluctuation_3d "$n" 2 "$dt" 1 direct
  fi
done
fi
"$python" - "$work" "$here" "$csv_name" <<'PY'
import csv, glob, json, os, re, sys
work, here, csv_name = sys.argv[1], sys.argv[2], sys.argv[3]
largest = csv_name != "courant_3d.csv"
rows = []
for path in sorted(glob.glob(os.path.join(work, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    study, case, ranks, n, courant = name.split("_")
    dt = float(re.search(r"set time step = (\S+)", open(os.path.join(work, name + ".prm")).read())[1])
    s = json.load(open(path))
    m = s["measures"]
    newton = m["nonlinear_iterations"]
    direct = case.endswith("direct")
    rows.append([study, case, int(ranks), int(n), s["n_dofs"], float(courant),
                 dt, dt / m["advective_time_step_limit"],
                 m["steps"], m["step_cuts"], newton / m["steps"],
                 1 if direct else m["linear_iterations"] / newton, m["preconditioner_builds"],
                 s["wall_time_s"], m["solve_time_s"], m["mean_pressure"],
                 m["max_mass_relative_change"]]
                + ([float(open(os.path.join(work, name + ".memory")).read().split()[-1]) / 1024.,
                    m["assembly_time_s"]] if largest else []))
rows.sort(key=lambda r: (r[0], r[1], r[2], r[4], r[5]))
with open(os.path.join(here, csv_name), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["study", "case", "ranks", "n", "unknowns", "asked_courant", "time_step",
                "courant_number", "steps", "step_cuts", "newton_iterations_per_step",
                "linear_iterations_per_newton_iteration", "preconditioner_builds",
                "wall_time_s", "solve_time_s", "mean_pressure", "max_mass_relative_change"]
               + (["peak_memory_mb", "assembly_time_s"] if largest else []))
    w.writerows(rows)
PY
"$python" "$here/plot_courant_3d.py" "$here"
cp "$here/courant_3d.png" "$top/doc/figures/fast_flow_courant_3d.png"
