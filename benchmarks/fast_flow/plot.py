"""Plots newton.png from newton.csv: Newton iterations per step of the
direct solver against unknowns (left), assembly and MUMPS time (right)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "newton.csv"))))
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
direct = [r for r in rows if r["solver"] == "direct"]
n = [float(r["unknowns"]) for r in direct]
left.semilogx(n, [float(r["newton_iterations_per_step"]) for r in direct], "o-", label="direct")
left.set_ylim(0, None)
left.set_xlabel("unknowns")
left.set_ylabel("Newton iterations per step")
left.set_title("2D Couette, local-equilibrium law")
left.legend()
left.grid(True, alpha=0.3)
right.loglog(n, [float(r["assembly_time_s"]) for r in direct], "o-", label="assembly")
right.loglog(n, [float(r["solve_time_s"]) for r in direct], "s-", label="MUMPS")
right.set_xlabel("unknowns")
right.set_ylabel("time over 3 steps [s]")
right.set_title("direct solver")
right.legend()
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "newton.png"), dpi=110)
