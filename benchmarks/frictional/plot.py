#!/usr/bin/env python3
"""Plots the CSV files of benchmarks/frictional: plot.py CSV_DIR FIGURE_DIR."""
import csv
import math
import pathlib
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

src, figures = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
read = lambda name: list(csv.DictReader(open(src / name)))
f = lambda row, key: float(row[key])

tan_star = lambda m: 3 * math.sqrt(10) / 10 * m


def theory_and_measured(name, x, y, theory, labels, png):
    """One figure: the theory curve over x and the measured points."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(theory[0], theory[1], "k-", label=labels[0])
    ax.plot(x, y, "o", label=labels[1])
    ax.set_xlabel(labels[2])
    ax.set_ylabel(labels[3])
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(src / png, dpi=120)


rows = read("critical_angle.csv")
grid = [0.15 + 0.01 * i for i in range(200)]
theory_and_measured("critical angle", [f(r, "mu") for r in rows],
                    [f(r, "critical_angle_deg") for r in rows],
                    (grid, [math.degrees(math.atan(tan_star(m))) for m in grid]),
                    [r"theory $\tan\theta^* = 3\sqrt{10}/10\,\mu$", "angle-of-repose job",
                     r"friction coefficient $\mu$", r"critical angle $\theta^*$ (deg)"],
                    "critical_angle.png")

rows = read("acceleration.csv")
star = math.degrees(math.atan(tan_star(0.7)))
grid = [star + 0.05 * i for i in range(0, 221)]
eq33 = lambda t: math.cos(math.radians(t)) * (math.tan(math.radians(t)) - tan_star(0.7))
theory_and_measured("acceleration", [f(r, "theta_deg") for r in rows],
                    [f(r, "slab_acceleration") for r in rows], (grid, [eq33(t) for t in grid]),
                    ["eq. (33)", "slab above mid-depth", r"slope $\theta$ (deg), $\mu = 0.7$",
                     r"$d\bar u/dt$ / g"], "acceleration.png")

# basal profiles
rows = read("basal_profiles.csv")
fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharey=True)
for a in sorted({f(r, "grain_radius") for r in rows}):
    sel = [r for r in rows if f(r, "grain_radius") == a and f(r, "y") <= 0.15]
    y = [f(r, "y") for r in sel]
    axes[0].plot([f(r, "velocity_x") for r in sel], y, label=f"u, a = {a}")
    axes[1].plot([f(r, "spin") for r in sel], y, label=f"spin w, a = {a}")
    axes[1].plot([f(r, "half_vorticity") for r in sel], y, "--", label=f"half vorticity, a = {a}")
axes[0].set_xlabel("velocity u")
axes[1].set_xlabel("spin")
axes[0].set_ylabel("y / h")
for ax in axes:
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
fig.suptitle(r"creep at $\theta = 30^\circ$, basal layer")
fig.tight_layout()
fig.savefig(src / "basal_profiles.png", dpi=120)

# work precision
rows = [r for r in read("work_precision.csv") if r["status"] == "success"]
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for k in sorted({r["pressure_degree"] for r in rows if r["measure"] == "slab_acceleration"}):
    for d in sorted({r["delta"] for r in rows}):
        sel = [r for r in rows if r["measure"] == "slab_acceleration" and r["pressure_degree"] == k
               and r["delta"] == d]
        if sel:
            axes[0].loglog([f(r, "wall_time_s") for r in sel], [max(f(r, "error"), 1e-8) for r in sel],
                           "o-", label=f"Q{int(k)+1}-Q{k}, delta {d}")
for d in sorted({r["delta"] for r in rows}):
    sel = [r for r in rows if r["measure"] == "critical_angle_deg" and r["delta"] == d]
    if sel:
        axes[1].loglog([f(r, "wall_time_s") for r in sel], [max(f(r, "error"), 1e-5) for r in sel],
                       "s-", label=f"delta {d}")
axes[0].set_title("slab acceleration vs eq. (33), a/h = 0.0025")
axes[0].set_ylabel("relative error")
axes[1].set_title("critical angle vs theory, a/h = 0.01")
axes[1].set_ylabel("|error| (deg)")
for ax in axes:
    ax.set_xlabel("wall time (s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(src / "work_precision.png", dpi=120)

for name in ["critical_angle.png", "acceleration.png", "basal_profiles.png"]:
    shutil.copy(src / name, figures / ("frictional_" + name))
shutil.copy(src / "work_precision.png", figures / "frictional_work_precision.png")
