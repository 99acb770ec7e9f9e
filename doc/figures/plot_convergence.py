#!/usr/bin/env python3
"""Error against mesh size for the verification scenes, from the CSV that
benchmarks/work_precision/run.sh writes. Usage: plot_convergence.py CSV PNG"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

series = defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    series[(r["scene"], r["k"])].append(r)
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
for ax, field, title in [(axes[0], "velocity_l2_relative_error", "velocity"), (axes[1], "spin_l2_relative_error", "spin")]:
    for (scene, k), rows in sorted(series.items()):
        h = [float(r["h"]) for r in rows]
        e = [float(r[field]) for r in rows]
        ax.loglog(h, e, "o-" if scene.startswith("micropolar") else "s--", label=f"{scene}, Q{int(k) + 1}")
        ax.loglog(h[-2:], [e[-1] * (x / h[-1]) ** (int(k) + 2) for x in h[-2:]], "k:", lw=0.8)
    ax.set_xlabel("h (largest cell diameter)")
    ax.set_title(f"relative L2 error of the {title} (dotted: slope k+2)")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("relative L2 error")
axes[1].legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
