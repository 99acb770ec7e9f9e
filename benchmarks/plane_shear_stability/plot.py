"""Plots stability.png from stability.csv: the largest growth rate against
|k| for the two laws (left, positive rates), and the fluctuation-energy
law's rates for four relaxation rates (right)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "stability.csv"))))
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
cases = [("local equilibrium", "")] + [("fluctuation energy", l) for l in ["2", "1e2", "1e4", "1e6"]]
for law, relaxation in cases:
    sel = [r for r in rows if r["law"] == law and r["relaxation_rate"] == relaxation]
    k = [float(r["wave_number"]) for r in sel]
    rate = [float(r["growth_rate"]) for r in sel]
    label = law if not relaxation else "fluctuation energy, lambda = " + relaxation
    style = "k-o" if not relaxation else "-s"
    right.semilogx(k, rate, style, ms=3, label=label)
    if not relaxation or relaxation == "2":
        left.loglog([x for x, y in zip(k, rate) if y > 0], [y for y in rate if y > 0], style,
                    ms=3, label=label)
left.loglog([1e3, 1e5], [3.5e3, 3.5e7], "k:", label="|k|^2")
left.set_xlabel("|k|")
left.set_ylabel("largest growth rate (positive ones)")
left.set_title("plane shear, rho 0.3, gamma 10, a 0.05")
left.legend(fontsize=8)
left.grid(True, alpha=0.3)
right.set_yscale("symlog", linthresh=1)
right.set_xlabel("|k|")
right.set_ylabel("largest growth rate")
right.set_title("relaxation moves the cut-off (kappa 0.01)")
right.legend(fontsize=7)
right.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "stability.png"), dpi=120)
