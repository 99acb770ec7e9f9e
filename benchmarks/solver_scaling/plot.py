#!/usr/bin/env python3
"""Setup, assembly and solve time per unknown, and FGMRES iterations."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = sorted(csv.DictReader(open(sys.argv[1])), key=lambda r: float(r["n_dofs"]))
n = [float(r["n_dofs"]) for r in rows]
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
for key, label in [("setup_time_s", "setup"), ("assembly_time_s", "assembly"), ("solve_time_s", "solve (AMG setup + FGMRES)")]:
    axes[0].loglog(n, [float(r[key]) / x * 1e6 for r, x in zip(rows, n)], "o-", label=label)
axes[0].set_xlabel("unknowns")
axes[0].set_ylabel("wall time per unknown [microseconds]")
axes[0].legend()
axes[0].grid(True, which="both", alpha=0.3)
axes[1].semilogx(n, [float(r["linear_iterations"]) for r in rows], "s-")
axes[1].set_xlabel("unknowns")
axes[1].set_ylabel("FGMRES iterations to 1e-8")
axes[1].set_ylim(bottom=0)
axes[1].grid(True, which="both", alpha=0.3)
fig.suptitle("micropolar: solver scaling, 2D micropolar Newtonian, one process")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
