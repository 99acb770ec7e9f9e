#!/usr/bin/env python3
"""Error against wall time (and against unknowns) from work_precision.csv."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
series = defaultdict(list)
for r in rows:
    series[(r["scene"], r["k"])].append(r)

fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
markers = {"1": "o", "2": "s", "3": "^"}
for (scene, k), rs in sorted(series.items()):
    t = [float(r["wall_time_s"]) for r in rs]
    n = [float(r["n_dofs"]) for r in rs]
    e = [float(r["velocity_l2_relative_error"]) for r in rs]
    label = f"{scene}, Q{int(k) + 1}-Q{k}"
    style = "-" if scene.startswith("micropolar") else "--"
    axes[0].loglog(t, e, style, marker=markers.get(k, "x"), label=label)
    axes[1].loglog(n, e, style, marker=markers.get(k, "x"), label=label)
axes[0].set_xlabel("wall time per cycle [s] (setup, assembly, solve, one process)")
axes[1].set_xlabel("unknowns")
for ax in axes:
    ax.set_ylabel("relative L2 error of the velocity")
    ax.grid(True, which="both", alpha=0.3)
axes[1].legend(fontsize=8)
fig.suptitle("micropolar: error against run time")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
