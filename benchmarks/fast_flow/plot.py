"""Plots newton.png from newton.csv."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "newton.csv"))))
n = [float(r["unknowns"]) for r in rows]
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
left.semilogx(n, [float(r["newton_iterations_per_step"]) for r in rows], "o-")
left.set_ylim(0, None)
left.set_xlabel("unknowns")
left.set_ylabel("Newton iterations per step")
left.set_title("fast simple shear, perturbed density (bdf2, dt 0.1)")
left.grid(True, alpha=0.3)
right.loglog(n, [float(r["assembly_time_s"]) for r in rows], "o-", label="assembly (AD)")
right.loglog(n, [float(r["solve_time_s"]) for r in rows], "s-", label="MUMPS")
right.set_xlabel("unknowns")
right.set_ylabel("time over 20 steps [s]")
right.legend()
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "newton.png"), dpi=110)
