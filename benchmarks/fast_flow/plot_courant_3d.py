"""Plots courant_3d.png from courant_3d.csv: FGMRES iterations per Newton
iteration against the Courant number of one step (left: the 3D Couette
flow with and without convective inertia, the 3D fast chute), and against
the unknowns of the 3D chute at a Courant number of 1 on 1 and 2 ranks
(middle), with the solve time per Newton iteration of FGMRES and MUMPS
(right). The largest chutes (LARGEST=1 bash courant_3d.sh) are added from
courant_3d_largest.csv if it exists."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "courant_3d.csv"))))
largest = os.path.join(here, "courant_3d_largest.csv")
if os.path.exists(largest):
    rows += list(csv.DictReader(open(largest)))
fig, (left, middle, right) = plt.subplots(1, 3, figsize=(15, 4.2))


def per_newton_time(row):
    return float(row["solve_time_s"]) / (float(row["newton_iterations_per_step"]) *
                                         float(row["steps"]))


sweeps = [("couette", "o-", "C0", "3D Couette, 4^3 cells"),
          ("couette-without-convection", "s--", "C2", "3D Couette, no convective inertia"),
          ("chute", "d-", "C3", "3D fast chute, 2 x 16 x 2 cells")]
for case, style, color, label in sweeps:
    sel = sorted((r for r in rows if r["study"] == "sweep" and r["case"] == case),
                 key=lambda r: float(r["courant_number"]))
    left.loglog([float(r["courant_number"]) for r in sel],
                [float(r["linear_iterations_per_newton_iteration"]) for r in sel], style,
                color=color, label=label)
left.set_xlabel("Courant number dt |v|max / h of the step")
left.set_ylabel("FGMRES iterations per Newton iteration")
left.set_title("fast regime, 3D, AMG with ILU smoother")
left.legend(fontsize=7)
left.grid(True, which="both", alpha=0.3)
for ranks, style, color in [("1", "o-", "C0"), ("2", "s--", "C1")]:
    sel = sorted((r for r in rows if r["study"] == "mesh" and r["case"] == "chute"
                  and r["ranks"] == ranks), key=lambda r: float(r["unknowns"]))
    n = [float(r["unknowns"]) for r in sel]
    label = f"FGMRES, AMG kept, {ranks} rank{'s' if ranks == '2' else ''}"
    middle.semilogx(n, [float(r["linear_iterations_per_newton_iteration"]) for r in sel], style,
                    color=color, label=label)
    right.loglog(n, [per_newton_time(r) for r in sel], style, color=color, label=label)
sel = sorted((r for r in rows if r["study"] == "mesh" and r["case"] == "chute-direct"),
             key=lambda r: float(r["unknowns"]))
right.loglog([float(r["unknowns"]) for r in sel], [per_newton_time(r) for r in sel], "^:",
             color="C2", label="MUMPS, 1 rank")
middle.set_ylim(0, 40)
middle.set_xlabel("unknowns")
middle.set_ylabel("FGMRES iterations per Newton iteration")
middle.set_title("3D fast chute at Courant number 1")
middle.legend(fontsize=7)
middle.grid(True, alpha=0.3)
right.set_xlabel("unknowns")
right.set_ylabel("solve time per Newton iteration [s]")
right.set_title("3D fast chute at Courant number 1")
right.legend(fontsize=7)
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "courant_3d.png"), dpi=120)
