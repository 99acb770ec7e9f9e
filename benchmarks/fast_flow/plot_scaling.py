"""Plots scaling.png from scaling.csv: Newton and FGMRES iterations
against unknowns (left), solve time per Newton iteration of FGMRES and
MUMPS (right)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "scaling.csv"))))
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
for solver, policy, style, color in [("fgmres", "fixed Courant", "o-", "C0"),
                                     ("fgmres", "fixed dt", "s--", "C1"),
                                     ("direct", "fixed Courant", "^:", "C2")]:
    sel = [r for r in rows if r["law"] == "fluctuation energy" and r["solver"] == solver and
           r["time_step_policy"] == policy]
    if not sel:
        continue
    n = [float(r["unknowns"]) for r in sel]
    label = ("FGMRES" if solver == "fgmres" else "MUMPS") + ", " + policy
    if solver == "fgmres":
        left.semilogx(n, [float(r["linear_iterations_per_newton_iteration"]) for r in sel], style,
                      color=color, label=label + ": FGMRES per Newton")
    left.semilogx(n, [float(r["newton_iterations_per_step"]) for r in sel], style, alpha=0.4,
                  color=color, label=label + ": Newton per step")
    right.loglog(n, [float(r["solve_time_s"]) / (float(r["newton_iterations_per_step"]) *
                                                  float(r["steps"])) for r in sel], style,
                 color=color, label=label)
sel = [r for r in rows if r["law"] == "local equilibrium" and r["time_step_policy"] == "fixed Courant"]
if sel:
    left.semilogx([float(r["unknowns"]) for r in sel],
                  [float(r["linear_iterations_per_newton_iteration"]) for r in sel], "kx-",
                  label="local-equilibrium law (ill-posed), fixed Courant: FGMRES per Newton")
left.set_yscale("log")
left.set_ylim(0.15, 80)
left.set_xlabel("unknowns")
left.set_ylabel("iterations")
left.set_title("2D Couette, law with fluctuation energy")
left.legend(fontsize=6, loc="lower left")
left.grid(True, alpha=0.3)
right.set_xlabel("unknowns")
right.set_ylabel("solve time per Newton iteration [s]")
right.legend(fontsize=7)
right.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "scaling.png"), dpi=120)
