"""Plots rheology.png from rheology.csv: the relative viscosity of the SDPD
suspension against the solid fraction with Zarraga et al. (2000) and Boyer
et al. (2011), and N1, N2 over the shear stress with Dai et al. (2013)."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "rheology.csv"))))
viscosity, shear_rate = 5.0, 0.1  # of prm/sdpd_suspension_frictional.prm


def zarraga(phi):
    return math.exp(-2.34 * phi) / (1 - phi / 0.62) ** 3


def boyer(phi):
    phi_c, mu1, mu2, i0 = 0.585, 0.32, 0.7, 0.005
    ratio = phi / (phi_c - phi)
    mu_c = mu1 + (mu2 - mu1) / (1 + i0 * ratio ** 2)
    return 1 + 2.5 * phi / (1 - phi / phi_c) + mu_c * ratio ** 2


fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
grid = [0.005 * k for k in range(1, 111)]
axes[0].plot(grid, [zarraga(p) for p in grid], "k--", label="Zarraga et al. 2000")
axes[0].plot(grid, [boyer(p) for p in grid], "k:", label="Boyer et al. 2011")
axes[0].plot(grid, [1 + 2.5 * p for p in grid], color="grey", lw=0.8, label="Einstein")
styles = {"frictional": ("o-", "tab:red", "contacts, mu_p = 0.5"),
          "frictionless": ("s--", "tab:blue", "contacts, mu_p = 0"),
          "lubrication_only": ("^:", "tab:green", "lubrication only"),
          "stiffer": ("D", "black", "contacts, mu_p = 0.5, 4 k_n"),
          "stiffest": ("*", "black", "contacts, mu_p = 0.5, 16 k_n")}
for case, (fmt, colour, label) in styles.items():
    sel = sorted((r for r in rows if r["case"] == case), key=lambda r: float(r["solid_fraction"]))
    if not sel:
        continue
    phi = [float(r["solid_fraction"]) for r in sel]
    eta = [float(r["relative_viscosity"]) for r in sel]
    axes[0].errorbar(phi, eta, yerr=[float(r["relative_viscosity_error"]) for r in sel],
                     fmt=fmt, color=colour, capsize=3, label=label)
    if case == "frictional":
        tau = [e * viscosity * shear_rate for e in eta]
        for key, marker, name in (("first", "o", "N1"), ("second", "s", "N2")):
            axes[1].errorbar(phi, [float(r[key + "_normal_stress_difference"]) / t
                                   for r, t in zip(sel, tau)],
                             yerr=[float(r[key + "_normal_stress_difference_error"]) / t
                                   for r, t in zip(sel, tau)],
                             fmt=marker + "-", capsize=3, label=name + " / tau, mu_p = 0.5")
axes[1].plot(grid, [-4.4 * p ** 3 for p in grid], "k--", label="N2 / tau = -4.4 phi^3 (Dai et al.)")
axes[1].axhline(0, color="grey", lw=0.6)
axes[0].set_yscale("log")
axes[0].set_xlim(0, 0.56)
axes[0].set_ylim(0.9, 60)
axes[0].set_xlabel("solid fraction phi (lattice particles inside bodies)")
axes[0].set_ylabel("relative viscosity eta_r")
axes[0].legend(fontsize=8)
axes[1].set_xlim(0, 0.56)
axes[1].set_xlabel("solid fraction phi")
axes[1].set_ylabel("normal stress difference / shear stress")
axes[1].legend(fontsize=8)
fig.suptitle("SDPD spheres of radius 3 spacings in simple shear, 18^3 box, strain 15")
fig.tight_layout()
fig.savefig(os.path.join(here, "rheology.png"), dpi=110)
