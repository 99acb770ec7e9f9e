"""Plots chute_3d.png from chute_3d.csv (the 3D fast chute on 1 and 2 ranks)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "chute_3d.csv"))))
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
for ranks, marker in (("1", "o"), ("2", "s")):
    sel = [r for r in rows if r["ranks"] == ranks]
    n = [float(r["unknowns"]) for r in sel]
    left.semilogx(n, [float(r["newton_iterations_per_step"]) for r in sel], marker + "-",
                  label=ranks + " rank" + ("s" if ranks != "1" else ""))
    right.loglog(n, [float(r["wall_time_s"]) for r in sel], marker + "-",
                 label="wall, " + ranks + " rank" + ("s" if ranks != "1" else ""))
    right.loglog(n, [float(r["assembly_time_s"]) for r in sel], marker + ":",
                 label="assembly, " + ranks + " rank" + ("s" if ranks != "1" else ""))
left.set_ylim(0, None)
left.set_xlabel("unknowns")
left.set_ylabel("Newton iterations per step")
left.set_title("3D fast chute, 3 steps of dt 0.5, MUMPS")
left.legend()
left.grid(True, alpha=0.3)
right.set_xlabel("unknowns")
right.set_ylabel("time over 3 steps [s]")
right.legend(fontsize=8)
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "chute_3d.png"), dpi=110)
