#!/usr/bin/env bash
# Chain-length statistics of a dilute suspension chaining up in a constant
# field (doc/sdpd.md, Paramagnetic beads in a Stokes fluid): the scene of
# prm/beads_chaining.prm (40 beads, 3D, volume fraction 0.029,
# Rotne-Prager) from eight random placements (seeds 1 to 8). Writes
# chaining.csv here: at t = 0, 100, 200, 500, 1000 and 2000 the mean number
# of chains of each length over the placements, the mean cluster size
# and its standard error over the placements, and the run times.
# Usage: bash benchmarks/paramagnetic_chains/run_chaining.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
for seed in 1 2 3 4 5 6 7 8; do
  cat > "$work/seed$seed.prm" <<PRM
include $top/prm/beads_chaining.prm
subsection beads
  set seed = $seed
end
subsection output
  set directory         = $work/seed$seed
  set snapshot interval = 0
end
PRM
  "$exe" "$work/seed$seed.prm"
done
"$python" - "$work" "$here/chaining.csv" <<'PY'
import csv, json, math, sys
work, out = sys.argv[1], sys.argv[2]
times = [0, 100, 200, 500, 1000, 2000]
runs = []
for seed in range(1, 9):
    rows = list(csv.reader(open(f"{work}/seed{seed}/chain_lengths.csv")))
    header, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
    wall = json.load(open(f"{work}/seed{seed}/summary.json"))["measures"]["run_time_s"]
    runs.append((data, wall))
n = len(runs[0][0][0]) - 1
with open(out, "w") as f:
    f.write("time,placements,mean_cluster_size,mean_cluster_size_error,"
            + ",".join(f"chains_of_{k}" for k in range(1, 11)) + ",chains_longer_than_10,run_time_s\n")
    for t in times:
        sizes, hist = [], [0.0] * n
        for data, _ in runs:
            row = min(data, key=lambda r: abs(r[0] - t))
            counts = row[1:]
            sizes.append(n / sum(counts))
            hist = [h + c / len(runs) for h, c in zip(hist, counts)]
        mean = sum(sizes) / len(sizes)
        error = math.sqrt(sum((s - mean) ** 2 for s in sizes) / (len(sizes) - 1) / len(sizes))
        f.write(f"{t},{len(runs)},{mean:.4f},{error:.4f}," + ",".join(f"{h:.3f}" for h in hist[:10])
                + f",{sum(hist[10:]):.3f},{sum(w for _, w in runs):.1f}\n")
print(open(out).read())
PY
