"""mu(J) and phi(J) of the 3D frictional suspension sheared at imposed
particle pressure between flat planes (pressure.csv, written by run.sh) and
rough ones (rough.csv, PLANES=rough bash run.sh) beside the same spheres
at imposed solid fraction (../suspension_calibration/friction.csv) and
Boyer, Guazzelli and Pouliquen's (2011) fits of their experiments (mu_1 =
0.32, mu_2 = 0.7, J_0 = 0.005, phi_c = 0.585): pressure.png beside this
script and doc/figures/suspension_pressure.png."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
pressure = list(csv.DictReader(open(os.path.join(here, "pressure.csv"))))
# the rough planes (PLANES=rough bash run.sh), when run: layer 24
rough_path = os.path.join(here, "rough.csv")
if os.path.exists(rough_path):
    pressure += list(csv.DictReader(open(rough_path)))
fraction = list(csv.DictReader(open(os.path.join(top, "benchmarks", "suspension_calibration",
                                                 "friction.csv"))))
get = lambda rows, name: [float(r[name]) for r in rows]
grid = [10 ** (-2 + 2.5 * k / 200) for k in range(201)]
sys.path.insert(0, os.path.join(top, "benchmarks"))
import boyer2011

boyer_mu, boyer_phi = boyer2011.friction, boyer2011.solid_fraction
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for ax, what in zip(axes, ["mu", "phi"]):
    fJ, fdJ = get(fraction, "viscous_number"), get(fraction, "viscous_number_error")
    if what == "mu":
        ax.errorbar(fJ, get(fraction, "friction"), xerr=fdJ, yerr=get(fraction, "friction_error"),
                    fmt="s", capsize=3, color="C0", label="imposed solid fraction")
    else:
        ax.errorbar(fJ, get(fraction, "solid_fraction"), xerr=fdJ, fmt="s", capsize=3,
                    color="C0", label="imposed solid fraction")
    for height, marker, colour in [("18", "o", "C1"), ("36", "D", "C2"), ("24", "^", "C3")]:
        rows = [r for r in pressure if r["layer_height"] == height]
        if not rows:
            continue
        J, dJ = get(rows, "viscous_number"), get(rows, "viscous_number_error")
        label = ("imposed pressure, rough planes, layer 24" if height == "24" else
                 "imposed pressure, flat planes, layer %s" % height)
        if what == "mu":
            ax.errorbar(J, get(rows, "macroscopic_friction"), xerr=dJ,
                        yerr=get(rows, "macroscopic_friction_error"), fmt=marker, capsize=3,
                        color=colour, label=label)
        else:
            ax.errorbar(J, get(rows, "core_solid_fraction"), xerr=dJ,
                        yerr=get(rows, "core_solid_fraction_error"), fmt=marker, capsize=3,
                        color=colour, label=label + ": core")
            ax.errorbar(J, get(rows, "layer_solid_fraction"), xerr=dJ,
                        yerr=get(rows, "layer_solid_fraction_error"), fmt=marker,
                        mfc="none", color=colour, capsize=3, label=label + ": whole layer")
    if what == "mu":
        ax.plot(grid, [boyer_mu(j) for j in grid], "k--", label="Boyer et al. 2011")
        ax.set_yscale("log")
        ax.set_ylabel("macroscopic friction mu = tau / Pi")
    else:
        ax.plot(grid, [boyer_phi(j) for j in grid], "k--", label="Boyer et al. 2011")
        ax.set_ylabel("solid fraction phi")
    ax.set_xscale("log")
    ax.set_xlabel("viscous number J = eta_f gamma_dot / Pi")
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(here, "pressure.png"), dpi=110)
fig.savefig(os.path.join(top, "doc", "figures", "suspension_pressure.png"), dpi=110)
