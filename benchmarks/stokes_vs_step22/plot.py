#!/usr/bin/env python3
"""Bar chart: setup + assembly + solve time of step-22 and micropolar."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
times = defaultdict(dict)
for r in rows:
    times[int(r["n_dofs"])][r["code"]] = float(r["setup_assembly_solve_s"])
sizes = sorted(times)
fig, ax = plt.subplots(figsize=(6.5, 4.2))
width = 0.38
for i, code in enumerate(["step-22", "micropolar"]):
    values = [times[n].get(code, 0.) for n in sizes]
    bars = ax.bar([k + (i - 0.5) * width for k in range(len(sizes))], values, width, label=code)
    for b, v in zip(bars, values):
        ax.text(b.get_x() + b.get_width() / 2, v, f"{v:.1f} s", ha="center", va="bottom", fontsize=9)
ax.set_xticks(range(len(sizes)))
ax.set_xticklabels([f"{n:,} unknowns" for n in sizes])
ax.set_ylabel("setup + assembly + solve [s], one process")
ax.set_title("2D Stokes, Q2-Q1, global refinement")
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
