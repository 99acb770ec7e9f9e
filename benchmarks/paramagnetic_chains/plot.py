"""The figure of benchmarks/paramagnetic_chains/run.sh: the lag of chains
that follow the field against the free-draining prediction, and the map of
chains that follow or not against N and Mn with the free-draining critical
Mn_c(N)."""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here, target = sys.argv[1], sys.argv[2]
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(f"{here}/chains.csv"))]
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
for n, colour in zip([2, 3, 4, 6], ["C0", "C1", "C2", "C3"]):
    these = [r for r in rows if r["beads"] == n and r["follows"] == 1]
    a.loglog([r["free_draining_sin_2alpha"] for r in these],
             [max(1e-6, math.sin(2 * r["lag_angle"])) for r in these], "o-", color=colour, label=f"N = {n}")
a.plot([1e-3, 3], [1e-3, 3], "k--", lw=1, label="free-draining rigid chain")
a.set_xlabel("free-draining sin 2 alpha = Mn N (N^2 - 1) / (6 S_N)")
a.set_ylabel("measured sin 2 alpha (2D SDPD)")
a.set_title("chains that follow the field")
a.legend(fontsize=8)
for r in rows:
    b.plot(r["beads"], r["mason_number"], "o" if r["follows"] else "x",
           color="C0" if r["follows"] else "C3", ms=8)
ns = list(range(2, 9))
b.plot(ns, [6 * sum((n - k) / k**3 for k in range(1, n)) / (n * (n * n - 1)) for n in ns],
       "k--", lw=1, label="free-draining Mn_c(N) (3D beads)")
b.set_yscale("log")
b.set_xlabel("beads N")
b.set_ylabel("Mason number")
b.set_title("o: follows the field for half a turn, x: does not")
b.legend(fontsize=8)
fig.tight_layout()
fig.savefig(f"{here}/chains.png", dpi=110)
fig.savefig(target, dpi=110)
