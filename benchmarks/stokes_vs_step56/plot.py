#!/usr/bin/env python3
"""step-56 against micropolar's Stokes limit: time and iterations against size."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
data = defaultdict(list)
for r in rows:
    data[r["code"]].append(
        (int(r["n_dofs"]), float(r["setup_assembly_solve_s"]), int(r["linear_iterations"]),
         float(r["velocity_l2_error"]))
    )
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.2))
for code, marker in [("step-56", "o"), ("micropolar", "s")]:
    points = sorted(data[code])
    n = [p[0] for p in points]
    left.loglog(n, [p[1] for p in points], marker=marker, label=code)
    right.semilogx(n, [p[2] for p in points], marker=marker, label=code)
    for p in points:
        left.annotate(f"{p[1]:.3g} s", (p[0], p[1]), textcoords="offset points", xytext=(4, -10),
                      fontsize=8)
left.set_xlabel("unknowns")
left.set_ylabel("setup + assembly + solve [s], one thread")
left.set_title("3D Stokes, Q2-Q1, step-56's problem")
left.legend()
right.set_xlabel("unknowns")
right.set_ylabel("FGMRES iterations")
right.set_title("step-56: GMG V-cycle; micropolar: AMG W-cycle")
right.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
