#!/usr/bin/env python3
"""Plots throughput.csv: time per particle-step against particles."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
fig, ax = plt.subplots(figsize=(6, 4))
for dim in ("2", "3"):
    for threads in ("1", "2"):
        sel = [r for r in rows if r["dimension"] == dim and r["threads"] == threads]
        if sel:
            ax.loglog([int(r["particles"]) for r in sel], [float(r["ns_per_particle_step"]) for r in sel],
                      "o-", label=f"{dim}D, {threads} thread(s), {float(sel[-1]['mean_neighbours']):.0f} neighbours")
ax.axhline(2000, color="k", ls=":", label="goal 2D: 5e5 particle-steps/s per core")
ax.set_xlabel("particles")
ax.set_ylabel("wall time per particle-step (ns)")
ax.set_ylim(top=ax.get_ylim()[1] * 2.2)  # room for the legend above the lines
ax.legend(fontsize=7, loc="upper right")
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
