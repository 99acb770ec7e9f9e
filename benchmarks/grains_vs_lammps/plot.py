"""Plots throughput.png from throughput.csv (this module against LAMMPS on the same grains)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "throughput.csv"))))
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
for code, threads, marker, label in (("micropolar", "1", "o-", "micropolar, 1 thread"),
                                     ("micropolar", "2", "o--", "micropolar, 2 threads"),
                                     ("lammps", "1", "s-", "LAMMPS gran/hooke/history, 1 core")):
    sel = [r for r in rows if r["code"] == code and r["threads"] == threads]
    if not sel:
        continue
    n = [float(r["atoms"]) for r in sel]
    left.loglog(n, [float(r["atom_steps_per_second"]) for r in sel], marker, label=label)
    right.loglog(n, [float(r["peak_memory_mb"]) for r in sel], marker, label=label)
left.set_xlabel("grains (with the base)")
left.set_ylabel("grain-steps per second")
left.set_title("the same chute, same steps, one sitting")
left.legend(fontsize=8)
left.grid(True, which="both", alpha=0.3)
right.set_xlabel("grains (with the base)")
right.set_ylabel("peak resident memory [MB]")
right.legend(fontsize=8)
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "throughput.png"), dpi=110)
