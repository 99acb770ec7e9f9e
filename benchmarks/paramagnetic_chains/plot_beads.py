"""The figure of beads.py: critical Mason number against N, fragments of a
40-bead chain against Mn, and the lag of flexible chains over the rigid
chain's. Usage: python3 plot_beads.py DIR FIGURE"""
import csv, math, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here, figure = sys.argv[1], sys.argv[2]
critical = list(csv.DictReader(open(f"{here}/beads_critical.csv")))
fragments = list(csv.DictReader(open(f"{here}/beads_fragments.csv")))
styles = {"free_draining": ("C0", "free draining"), "rotne_prager": ("C3", "Rotne-Prager")}
fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))

ax = axes[0]
for key, (colour, label) in styles.items():
    rows = [r for r in critical if r["mobility"] == key]
    n = [int(r["beads"]) for r in rows]
    mid = [math.sqrt(float(r["critical_mason_low"]) * float(r["critical_mason_high"])) for r in rows]
    ax.loglog(n, mid, "o", color=colour, label=f"beads, {label}")
    ax.loglog(n, [float(r["rigid_critical_mason"]) for r in rows], "--", color=colour,
              label=f"rigid chain, {label}")
nn = [2 + 0.1 * k for k in range(190)]
ax.loglog(nn, [7.2 / x**2 for x in nn], ":", color="grey", label="7.2 / N$^2$")
ax.set_xticks([2, 3, 4, 6, 10, 20])
ax.set_xticklabels(["2", "3", "4", "6", "10", "20"])
ax.set_xlabel("beads N")
ax.set_ylabel("critical Mason number Mn$_c$")
ax.legend(fontsize=8)
ax.set_title("breakup of an N-bead chain")

ax = axes[1]
for key, (colour, label) in styles.items():
    rows = [r for r in fragments if r["mobility"] == key]
    mn = [float(r["mason_number"]) for r in rows]
    ax.loglog(mn, [float(r["largest_fragment"]) for r in rows], "s", color=colour,
              label=f"largest fragment, {label}")
    ax.loglog(mn, [float(r["weight_average_fragment"]) for r in rows], "^", color=colour,
              mfc="none", label=f"weight-average fragment, {label}")
    crit = [r for r in critical if r["mobility"] == key]
    ax.loglog([math.sqrt(float(r["critical_mason_low"]) * float(r["critical_mason_high"]))
               for r in crit], [int(r["beads"]) for r in crit], "-", color=colour, lw=0.8,
              label=f"N* from Mn$_c$(N), {label}")
m = [0.002 * 1.1**k for k in range(60)]
ax.loglog(m, [(7.2 / x) ** 0.5 for x in m], ":", color="grey", label="(7.2 / Mn)$^{1/2}$")
ax.set_xlabel("Mason number Mn")
ax.set_ylabel("beads")
ax.legend(fontsize=7)
ax.set_title("a 40-bead chain after three turns")

ax = axes[2]
for key, (colour, label) in styles.items():
    rows = [r for r in critical if r["mobility"] == key]
    ax.plot([int(r["beads"]) for r in rows], [float(r["lag_ratio_at_tenth"]) for r in rows], "o-",
            color=colour, label=label)
ax.axhline(1.0, color="grey", lw=0.8)
ax.set_xlabel("beads N")
ax.set_ylabel("sin 2$\\alpha$ / rigid chain's, at Mn = Mn$_c^{rigid}$/10")
ax.legend(fontsize=8)
ax.set_title("flexible chains lag more than rigid ones")
fig.tight_layout()
fig.savefig(f"{here}/beads.png", dpi=110)
fig.savefig(figure, dpi=110)
