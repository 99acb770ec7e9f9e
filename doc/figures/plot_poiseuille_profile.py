#!/usr/bin/env python3
"""The default scene's result: velocity and spin across the channel from
profile_NNNN.csv, against the exact solution of model.md 4.1.
Usage: plot_poiseuille_profile.py OUTPUT_DIR PNG"""
import csv
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = pathlib.Path(sys.argv[1])
profile = sorted(out.glob("profile_*.csv"))[-1]
lines = profile.read_text().splitlines()
rows = list(csv.DictReader(lines[1:]))
y = [float(r["y"]) for r in rows]
u = [float(r["velocity_x"]) for r in rows]
w = [float(r["spin"]) for r in rows]

a, chi, G, h = 0.25, 1.0, 1.0, 1.0
mu, kappa, gamma = -chi / 10, chi / 2, 2 * a * a * chi / 5
lam = math.sqrt(kappa * (2 * mu + kappa) / (gamma * (mu + kappa)))
K = G / (2 * mu + kappa)
ys = [-h + 2 * h * k / 400 for k in range(401)]
u_exact = [K * (h * h - s * s - kappa * h / ((mu + kappa) * lam) * (math.cosh(lam * h) - math.cosh(lam * s)) / math.sinh(lam * h)) for s in ys]
w_exact = [K * (s - h * math.sinh(lam * s) / math.sinh(lam * h)) for s in ys]
half_vorticity = [K * s for s in ys]  # -1/2 du/dy of the parabola K (h^2 - y^2)

fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
axes[0].plot(u_exact, ys, "k-", lw=1, label="exact (Eringen 1966)")
axes[0].plot(u[::4], y[::4], "o", ms=4, label="micropolar, Q2-Q1")
axes[0].set_xlabel("velocity u")
axes[0].set_ylabel("y / h")
axes[1].plot(w_exact, ys, "k-", lw=1, label="exact spin")
axes[1].plot(half_vorticity, ys, ":", color="gray", label="half vorticity of the Stokes parabola")
axes[1].plot(w[::4], y[::4], "o", ms=4, label="micropolar spin")
axes[1].set_xlabel("spin omega")
for ax in axes:
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
fig.suptitle(f"Micropolar Poiseuille flow, a/h = {a}: spin departs from half the vorticity near the no-spin walls")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
