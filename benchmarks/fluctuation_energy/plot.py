"""Plots work_precision.png from layer.csv and relaxation.csv."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]


def read(name):
    with open(os.path.join(here, name)) as f:
        return list(csv.DictReader(f))


fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
layer = read("layer.csv")
for solver, style in (("direct", "-"), ("fgmres", "--")):
    for degree, color in (("1", "C0"), ("2", "C1"), ("3", "C2")):
        rows = [r for r in layer if r["solver"] == solver and r["degree"] == degree]
        left.loglog([float(r["wall_time_s"]) for r in rows],
                    [float(r["relative_l2_error"]) for r in rows], style + "o", color=color,
                    label=f"Q{degree}, {solver}")
left.set_xlabel("wall time of the run [s]")
left.set_ylabel("relative L2 error of eps")
left.set_title("steady conduction layer (model.md 4.6)")
left.legend(fontsize=8)
left.grid(True, which="both", alpha=0.3)

relaxation = read("relaxation.csv")
for scheme, color in (("bdf1", "C3"), ("bdf2", "C4")):
    rows = [r for r in relaxation if r["scheme"] == scheme]
    right.loglog([float(r["dt"]) for r in rows], [float(r["relative_l2_error"]) for r in rows],
                 "o-", color=color, label=scheme)
right.set_xlabel("time step")
right.set_ylabel("relative L2 error of eps at t = 2")
right.set_title("relaxation at rate lambda (model.md 4.7)")
right.legend()
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "work_precision.png"), dpi=110)
