#!/usr/bin/env bash
# SDPD throughput on the work of issue 12's LAMMPS measurement: a 3D
# periodic box, simple cubic lattice of spacing 1, mass 1, Lucy kernel of
# support h = 2 and h = 3, Tait equation of state (exponent 7, c0 10,
# rho0 1), eta 1, k_B T 1, dt 0.01, 22^3, 46^3 and 100^3 particles, one
# thread. Each case three times, the fastest kept (this VM's speed varies by
# up to 1.4x); the 46^3 box once more without a skin (the list rebuilt every
# step), to show what the skin buys. Writes lammps_work.csv and
# lammps_work.png beside this script.
#
# LAMMPS itself is not run: Debian's lammps package is built without the
# DPD-SMOOTH package of sdpd/taitwater/isothermal. Its figures in the plot
# are the ones issue 12 reports for this work (3.2e5 to 3.7e5
# particle-steps per CPU-second at h = 2, about 1e5 at h = 3).
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results_lammps_work
# --tables-only: the CSV and the plot from the runs already in results_lammps_work
runs=true
[ "${1:-}" = "--tables-only" ] && runs=false
if $runs; then
  rm -rf "$out"
  mkdir -p "$out"
fi
case_of() { # name side cutoff steps skin: the 3D lattice, one thread
  sdpd_scene "$1" "$out" 3 "$2, $2, $2" "$3" "$4" 1 "set equation of state = tait" \
    "set sound speed = 10" "set neighbour skin = $5"
}
for repeat in 1 2 3; do
  $runs || break
  for h in 2 3; do
    # about 3e6 particle-steps (h = 2) or 1.5e6 (h = 3) a case, at least 10 steps
    for side in 22 46 100; do
      n=$((side * side * side))
      steps=$(((h == 2 ? 3000000 : 1500000) / n))
      steps=$((steps < 10 ? 10 : steps))
      case_of h${h}_n${side}_skin0.3_r$repeat $side $h $steps 0.3
    done
  done
done
for h in 2 3; do
  $runs || break
  case_of h${h}_n46_skin0_r1 46 $h $(((h == 2 ? 3000000 : 1500000) / 97336)) 0
done
"$python" - "$out" "$here/lammps_work.csv" <<'PY'
import json, pathlib, sys
best = {}
for s in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    d = json.loads(s.read_text()); m = d["measures"]
    case, repeat = s.parent.name.rsplit("_r", 1)
    h = int(case.split("_")[0][1:]); skin = float(case.rsplit("skin", 1)[1])
    row = (h, skin, int(d["n_particles"]), m["mean_neighbours_end"], int(m["steps"]), int(m["neighbour_list_builds"]),
           m["run_time_s"], m["particle_steps_per_second"], m["peak_memory_mb"])
    if case not in best or row[7] > best[case][7]:
        best[case] = row
with open(sys.argv[2], "w") as f:
    f.write("support_h,skin,particles,mean_neighbours_end,steps,list_builds,run_time_s,"
            "particle_steps_per_second,peak_memory_mb\n")
    for r in sorted(best.values()):
        f.write(",".join(str(x) for x in r) + "\n")
PY
"$python" - "$here/lammps_work.csv" "$here/lammps_work.png" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
fig, ax = plt.subplots(figsize=(6, 4))
for h, colour in (("2", "C0"), ("3", "C1")):
    sel = sorted((r for r in rows if r["support_h"] == h and float(r["skin"]) > 0), key=lambda r: int(r["particles"]))
    ax.loglog([int(r["particles"]) for r in sel], [float(r["particle_steps_per_second"]) for r in sel], "o-",
              color=colour, label=f"this module, h = {h} ({float(sel[-1]['mean_neighbours_end']):.0f} neighbours), skin 0.3")
    for r in rows:
        if r["support_h"] == h and float(r["skin"]) == 0:
            ax.loglog([int(r["particles"])], [float(r["particle_steps_per_second"])], "x", color=colour, ms=9,
                      label=f"h = {h}, no skin (list rebuilt every step)")
# issue 12's LAMMPS figures for this work (not run here)
ax.fill_between([1e4, 1e6], 3.2e5, 3.7e5, color="C0", alpha=0.2, label="LAMMPS h = 2 (issue 12: 3.2e5 to 3.7e5)")
ax.loglog([1e4, 1e6], [1e5, 1e5], "--", color="C1", label="LAMMPS h = 3 (issue 12: about 1e5)")
ax.set_xlabel("particles")
ax.set_ylabel("particle-steps per second, one core")
ax.set_ylim(3e4, 2e6)
ax.legend(fontsize=7, loc="upper left")
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
PY
echo "wrote $here/lammps_work.csv and lammps_work.png"
