#!/usr/bin/env bash
# The 3D suspension of prm/sdpd_suspension_pressure.prm sheared at imposed
# particle pressure (permeable planes and a barostat) against the same
# spheres at imposed solid fraction (benchmarks/suspension_calibration/
# friction.csv): the scene at Pi = 0.6 (in a box 34 high: the layer
# dilates), 1.2, 2.4 and 4.8 (one placement each, seed 1), and at Pi = 1.2
# with a layer twice as tall (36 in a box 48 high) to see what the planes
# do to the core. Writes
# pressure.csv beside this script and pressure.png (plot.py), also copied
# to doc/figures/suspension_pressure.png. THREADS (default 2) per run.
# PLANES=rough runs prm/sdpd_suspension_pressure_rough.prm (frozen spheres
# on the planes) at Pi = 0.6, 1.2, 2.4 and 4.8 instead and writes rough.csv
# (the figure shows both CSVs).
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
planes=${PLANES:-flat}
case $planes in
  flat) out=$here/results scene=sdpd_suspension_pressure.prm table=pressure.csv ;;
  rough) out=$here/results_rough scene=sdpd_suspension_pressure_rough.prm table=rough.csv ;;
  *) echo "PLANES: flat or rough, not '$planes'" >&2; exit 2 ;;
esac
threads=${THREADS:-2}
[ -z "${ONLY_CSV:-}" ] && rm -rf "$out"
mkdir -p "$out"
run() { # name pressure [extra prm lines]
  cat > "$out/$1.prm" <<PRM
include $top/prm/$scene
subsection particles
  set threads = $threads
end
subsection particle pressure
  set pressure = $2
end
subsection output
  set directory = $out/$1
  set progress = false
end
${3:-}
PRM
  "$exe" "$out/$1.prm" > "$out/$1.log" 2>&1 || echo "$1 failed (see $out/$1.log)"
}
# ONLY_CSV=1 rebuilds the CSV and the figure from the results in place
if [ -z "${ONLY_CSV:-}" ] && [ "$planes" = rough ]; then
  for pressure in 0.6 1.2 2.4 4.8; do run "layer24_pressure$pressure" "$pressure"; done
elif [ -z "${ONLY_CSV:-}" ]; then
  run layer18_pressure0.6 0.6 $'subsection particles\n  set box = 18, 34, 18\nend'
  for pressure in 1.2 2.4 4.8; do run "layer18_pressure$pressure" "$pressure"; done
  run layer36_pressure1.2 1.2 $'subsection particles\n  set box = 18, 48, 18\nend\nsubsection particle pressure\n  set layer height = 36\nend'
fi
"$python" - "$out" "$here" "$table" <<'PY'
import csv, glob, json, os, sys
results, here, table = sys.argv[1], sys.argv[2], sys.argv[3]
names = ["plane_pressure", "layer_gap", "layer_solid_fraction", "core_solid_fraction",
         "core_shear_rate", "plane_shear_stress", "outside_shear_rate", "layer_shear_stress",
         "viscous_number", "macroscopic_friction", "layer_viscosity_ratio"]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    case = os.path.basename(os.path.dirname(path))
    s = json.load(open(path))
    if s.get("status") != "success":
        print(case, "did not succeed:", s.get("status"), s.get("error", ""))
        continue
    m = s["measures"]
    row = [case.split("_")[0].replace("layer", ""), m["imposed_particle_pressure"]]
    for n in names:
        row += [m[n], m[n + "_block_error"]]
    rows.append(row + [m["largest_overlap_over_run"], m["steps"], s["wall_time_s"]])
rows.sort(key=lambda r: (float(r[0]), r[1]))
with open(os.path.join(here, table), "w", newline="") as f:
    w = csv.writer(f)
    header = ["layer_height", "imposed_particle_pressure"]
    for n in names:
        header += [n, n + "_error"]
    w.writerow(header + ["largest_overlap", "steps", "wall_time_s"])
    w.writerows(rows)
PY
"$python" "$here/plot.py"
