"""Plots rheology.png from rheology.csv: mu(I), phi(I), spin over half the vorticity."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "rheology.csv"))))
fig, axes = plt.subplots(1, 3, figsize=(14, 4))
for dim, colour in (("2", "tab:blue"), ("3", "tab:red")):
    for stiffness, marker, fill in (("10000.0", "o", True), ("100000.0", "s", False)):
        sel = [r for r in rows if r["dimension"] == dim and r["stiffness_level"] == stiffness]
        if not sel:
            continue
        label = dim + "D, k_n/(p d) = " + ("1e4" if stiffness == "10000.0" else "1e5")
        I = [float(r["inertial_number"]) for r in sel]
        for ax, key in zip(axes, ("stress_ratio", "solid_fraction", "spin_over_half_vorticity")):
            ax.errorbar(I, [float(r[key]) for r in sel],
                        yerr=[float(r[key + "_standard_error"]) for r in sel],
                        fmt=marker + ("-" if fill else ""), color=colour, capsize=3,
                        mfc=colour if fill else "none", label=label)
for ax, title in zip(axes, ("stress ratio mu_eff = sigma_xy / P_yy", "solid fraction",
                            "mean spin / half the vorticity")):
    ax.set_xscale("log")
    ax.set_xlabel("inertial number I")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
axes[0].legend(fontsize=8)
fig.suptitle("Dry frictional grains (mu_p = 0.5) in simple shear at imposed pressure")
fig.tight_layout()
fig.savefig(os.path.join(here, "rheology.png"), dpi=110)
