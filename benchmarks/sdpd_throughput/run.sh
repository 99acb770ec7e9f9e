#!/usr/bin/env bash
# SDPD throughput: particle-steps per second of periodic boxes at rest
# (k_B T = 1, Lucy kernel, cut-off 3.1 spacings: 28 neighbours on the
# initial lattice and 29 in the molten fluid in 2D, 3D
# cut-off 2 spacings: 26 neighbours on the lattice), 1e3 to 1e6 particles,
# 1 and 2 threads.
# Writes throughput.csv and throughput.png beside this script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
# each case three times, the fastest kept: this VM's speed varies by up to
# 1.4x from run to run with the load of its host
for repeat in 1 2 3; do
  for threads in 1 2; do
    # 2D: 32^2 .. 1024^2 particles
    for side in 32 100 316 1000; do
      steps=$(( 3000000 / (side * side) + 5 ))
      sdpd_scene d2_n${side}_t${threads}_r$repeat "$out" 2 "$side, $side" 3.1 $steps $threads
    done
    # 3D: 10^3 .. 100^3 particles
    for side in 10 22 46 100; do
      steps=$(( 1500000 / (side * side * side) + 3 ))
      sdpd_scene d3_n${side}_t${threads}_r$repeat "$out" 3 "$side, $side, $side" 2 $steps $threads
    done
  done
done
"$python" - "$out" "$here/throughput.csv" <<'PY'
import json, pathlib, sys
best = {}
for s in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    d = json.loads(s.read_text()); m = d["measures"]
    case, repeat = s.parent.name.rsplit("_r", 1)
    row = (int(d["dimension"]), int(d["n_particles"]), int(case.rsplit("_t", 1)[1]), m["mean_neighbours"],
           int(m["steps"]), m["run_time_s"], m["particle_steps_per_second"],
           1e9 / m["particle_steps_per_second"], m["peak_memory_mb"])
    if case not in best or row[6] > best[case][6]:
        best[case] = row
rows = sorted(best.values())
# memory per particle: the growth of the peak resident memory over the
# smallest run of the same dimension (the libraries take about 150 MB)
base = {}
for r in rows:
    base.setdefault(r[0], r)
with open(sys.argv[2], "w") as f:
    f.write("dimension,particles,threads,mean_neighbours,steps,run_time_s,particle_steps_per_second,"
            "ns_per_particle_step,peak_memory_mb,memory_bytes_per_particle\n")
    for r in rows:
        b = base[r[0]]
        per = (r[8] - b[8]) * 1048576 / (r[1] - b[1]) if r[1] > b[1] else float("nan")
        f.write(",".join(str(x) for x in r[:9] + (per,)) + "\n")
PY
"$python" "$here/plot.py" "$here/throughput.csv" "$here/throughput.png"
echo "wrote $here/throughput.csv and throughput.png"
