"""The figure of particles.py: the critical Mason number of chains of
paramagnetic single SDPD particles against N (with its power-law fit and
the bead model's free-draining and Rotne-Prager values from
beads_critical.csv), and the lag below Mn_c. Usage: python3
plot_particles.py DIR FIGURE"""
import csv, math, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

here, figure = sys.argv[1], sys.argv[2]
critical = list(csv.DictReader(open(f"{here}/particles_critical.csv")))
lag = list(csv.DictReader(open(f"{here}/particles_lag.csv")))
beads = list(csv.DictReader(open(f"{here}/beads_critical.csv")))
fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))

ax = axes[0]
n = np.array([int(r["particles"]) for r in critical])
low = np.array([float(r["follows_up_to"]) for r in critical])
high = np.array([float(r["slips_from"]) for r in critical])
mid = np.sqrt(low * high)
ax.errorbar(n, mid, yerr=[mid - low, high - mid], fmt="o", color="C2", capsize=3,
            label="SDPD single particles (2D)")
slope, intercept = np.polyfit(np.log(n), np.log(mid), 1)
nn = np.linspace(n.min(), n.max(), 50)
ax.loglog(nn, np.exp(intercept) * nn**slope, "-", color="C2", lw=0.8,
          label=f"fit: Mn$_c$ ~ N$^{{{slope:.2f}}}$")
for key, colour, label in [("free_draining", "C0", "beads, free draining (3D)"),
                           ("rotne_prager", "C3", "beads, Rotne-Prager (3D)")]:
    rows = [r for r in beads if r["mobility"] == key]
    ax.loglog([int(r["beads"]) for r in rows],
              [math.sqrt(float(r["critical_mason_low"]) * float(r["critical_mason_high"]))
               for r in rows], "x", color=colour, label=label)
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xticks([2, 4, 6, 10, 20])
ax.set_xticklabels(["2", "4", "6", "10", "20"])
ax.set_xlabel("particles (beads) in the chain N")
ax.set_ylabel("critical Mason number Mn$_c$")
ax.legend(fontsize=8)
ax.set_title("breakdown of a rotating chain")

ax = axes[1]
for k, size in enumerate(sorted({int(r["particles"]) for r in lag})):
    rows = sorted([r for r in lag if int(r["particles"]) == size and r["follows"] == "1"],
                  key=lambda r: float(r["mason_number"]))
    ax.loglog([float(r["mason_number"]) for r in rows],
              [math.sin(2 * float(r["lag_angle"])) for r in rows], "o-", color=f"C{k}",
              label=f"N = {size}")
ax.set_xlabel("Mason number Mn")
ax.set_ylabel("sin 2 alpha (mean lag alpha, second quarter turn)")
ax.legend(fontsize=8)
ax.set_title("lag of chains that follow the field")
fig.tight_layout()
fig.savefig(f"{here}/particles.png", dpi=110)
fig.savefig(figure, dpi=110)
