"""Plots scaling_3d.png from scaling_3d.csv: FGMRES iterations per Newton
iteration against unknowns (left), solve time per Newton iteration of
FGMRES (AMG kept or rebuilt, 1 and 2 ranks) and MUMPS (right), the 3D
Couette flow of the law with fluctuation energy; with the row of
largest_3d.csv if it exists."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "scaling_3d.csv"))))
# the largest run (LARGEST=1 bash scaling_3d.sh), if it was made
largest = os.path.join(here, "largest_3d.csv")
if os.path.exists(largest):
    rows += list(csv.DictReader(open(largest)))
rows.sort(key=lambda r: float(r["unknowns"]))
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
cases = [("fgmres-kept", "1", "o-", "C0", "FGMRES, AMG kept, 1 rank"),
         ("fgmres-kept", "2", "s--", "C1", "FGMRES, AMG kept, 2 ranks"),
         ("fgmres-rebuilt", "1", "d-.", "C3", "FGMRES, AMG built every solve, 1 rank"),
         ("direct", "1", "^:", "C2", "MUMPS, 1 rank")]
for solver, ranks, style, color, label in cases:
    sel = [r for r in rows if r["solver"] == solver and r["ranks"] == ranks]
    if not sel:
        continue
    n = [float(r["unknowns"]) for r in sel]
    newton = [float(r["newton_iterations_per_step"]) * float(r["steps"]) for r in sel]
    if solver != "direct":
        left.semilogx(n, [float(r["linear_iterations_per_newton_iteration"]) for r in sel], style,
                      color=color, label=label)
    right.loglog(n, [float(r["solve_time_s"]) / k for r, k in zip(sel, newton)], style,
                 color=color, label=label)
left.set_ylim(0, 55)
left.set_xlabel("unknowns")
left.set_ylabel("FGMRES iterations per Newton iteration")
left.set_title("3D Couette, law with fluctuation energy, fixed Courant number")
left.legend(fontsize=7)
left.grid(True, alpha=0.3)
right.set_xlabel("unknowns")
right.set_ylabel("solve time per Newton iteration [s]")
right.legend(fontsize=7)
right.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "scaling_3d.png"), dpi=120)
