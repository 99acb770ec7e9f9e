"""The figure of bodies.py: the critical Mason number of chains of N
paramagnetic rigid disks in 2D SDPD against N, beside the single SDPD
particles (particles_critical.csv), the beads in a Stokes fluid
(beads_critical.csv) and the free-draining rigid chain's Mn_c = 6 S_N /
(N (N^2 - 1)), and the same disks at eta = 10 if bodies_viscous.csv is
there; and the lag of the body chains that follow, with the angle
at the chain's centre (above the lag: the S-shape). Usage: python3
plot_bodies.py DIR FIGURE"""
import csv, math, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

here, figure = sys.argv[1], sys.argv[2]
read = lambda name: list(csv.DictReader(open(f"{here}/{name}")))
bodies, lag = read("bodies_critical.csv"), read("bodies_lag.csv")
particles, beads = read("particles_critical.csv"), read("beads_critical.csv")
fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))

ax = axes[0]
n = np.array([int(r["bodies"]) for r in bodies])
low = np.array([float(r["follows_up_to"]) for r in bodies])
high = np.array([float(r["slips_from"]) for r in bodies])
mid = np.sqrt(low * high)
ax.errorbar(n, mid, yerr=[mid - low, high - mid], fmt="o", color="C1", capsize=3,
            label="SDPD rigid disks, radius 3 (2D)")
long = n >= 6
slope, intercept = np.polyfit(np.log(n[long]), np.log(mid[long]), 1)
nn = np.linspace(6, n.max(), 50)
ax.plot(nn, np.exp(intercept) * nn**slope, "-", color="C1", lw=0.8,
        label=f"fit N >= 6: Mn$_c$ ~ N$^{{{slope:.2f}}}$")
try:  # the same chains at eta = 10 (bodies.py viscous), a tenth of their Reynolds number
    viscous = read("bodies_viscous.csv")
    vn = np.array([int(r["bodies"]) for r in viscous])
    vlow = np.array([float(r["follows_up_to"]) for r in viscous])
    vhigh = np.array([float(r["slips_from"]) for r in viscous])
    vmid = np.sqrt(vlow * vhigh)
    ax.errorbar(vn, vmid, yerr=[vmid - vlow, vhigh - vmid], fmt="D", color="C5", capsize=3, ms=4,
                label="SDPD rigid disks, eta = 10 (Re / 10)")
except FileNotFoundError:
    pass
ax.plot([int(r["particles"]) for r in particles],
        [float(r["critical_mason_number"]) for r in particles], "s", color="C2",
        label="SDPD single particles (2D)")
for key, colour, label in [("free_draining", "C0", "beads, free draining (3D)"),
                           ("rotne_prager", "C3", "beads, Rotne-Prager (3D)")]:
    rows = [r for r in beads if r["mobility"] == key]
    ax.plot([int(r["beads"]) for r in rows],
            [math.sqrt(float(r["critical_mason_low"]) * float(r["critical_mason_high"]))
             for r in rows], "x", color=colour, label=label)
nf = np.arange(2, 21)
ax.plot(nf, [6 * sum((k - j) / j**3 for j in range(1, k)) / (k * (k * k - 1)) for k in nf],
        "--", color="k", lw=0.8, label="free-draining rigid chain, 6 S$_N$ / (N (N$^2$ - 1))")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xticks([2, 3, 4, 6, 10, 14, 20])
ax.set_xticklabels(["2", "3", "4", "6", "10", "14", "20"])
ax.set_xlabel("bodies (particles, beads) in the chain N")
ax.set_ylabel("critical Mason number Mn$_c$")
ax.legend(fontsize=7)
ax.set_title("breakdown of a rotating chain")

ax = axes[1]
for k, size in enumerate(sorted({int(r["bodies"]) for r in lag})):
    rows = sorted([r for r in lag if int(r["bodies"]) == size and r["follows"] == "1"],
                  key=lambda r: float(r["mason_number"]))
    mn = [float(r["mason_number"]) for r in rows]
    ax.loglog(mn, [math.sin(2 * float(r["lag_angle"])) for r in rows], "o-", color=f"C{k}",
              label=f"N = {size}")
    ax.loglog(mn, [math.sin(2 * float(r["centre_angle"])) for r in rows], ":", color=f"C{k}")
ax.set_xlabel("Mason number Mn")
ax.set_ylabel("sin 2 alpha (lag: o-, angle at the centre: dotted)")
ax.legend(fontsize=8)
ax.set_title("2D body chains that follow the field")
fig.tight_layout()
fig.savefig(f"{here}/bodies.png", dpi=110)
fig.savefig(figure, dpi=110)
