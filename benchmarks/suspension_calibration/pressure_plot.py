"""mu(J) and phi(J) of the 3D frictional suspension calibrated at imposed
particle pressure (pressure.csv, written by pressure.sh: the layer core's
phi, J and mu between rough planes, with block errors) and at imposed
solid fraction (friction.csv), each with its calibrated closure, against
Boyer, Guazzelli and Pouliquen's (2011) fits of their experiments:
pressure.png beside this script and doc/figures/suspension_pressure_friction.png."""
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
sys.path.insert(0, os.path.join(top, "benchmarks"))
import boyer2011  # noqa: E402


def calibration(csv_name, prm_name):
    """The states of a calibration, its phi_c, its contact friction
    mu_1 + (mu_2 - mu_1)/(1 + J_0/J) as a function of J, and a label of it
    (the constant form, mu_1 = mu_2 = mu_c, has no reference viscous number)."""
    rows = list(csv.DictReader(open(os.path.join(here, csv_name))))
    text = open(os.path.join(top, "prm", "calibrated", prm_name)).read()
    entry = lambda name: re.search(name + r"\s+= ([0-9.eE+-]+)", text)
    phi_c = float(entry("critical solid fraction").group(1))
    mu_1 = float(entry("static friction").group(1))
    mu_2 = float(entry("limiting friction").group(1))
    J_0 = float(entry("reference viscous number").group(1)) if entry("reference viscous number") else 1.
    contact = lambda j: mu_1 + (mu_2 - mu_1) * j / (j + J_0)
    name = ("mu_c = %.2f" % mu_1 if mu_2 == mu_1
            else "mu_1 = %.2f, mu_2 = %.2f, J_0 = %.2f" % (mu_1, mu_2, J_0))
    get = lambda name: [float(r[name]) for r in rows]
    return get, phi_c, contact, name


grid = [10 ** (-3 + 4 * k / 200) for k in range(201)]
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for (csv_name, prm_name, label, marker, line) in (
        ("pressure.csv", "suspension_pressure_3d.prm", "imposed Pi (rough planes)", "s", "-"),
        ("friction.csv", "suspension_friction_3d.prm", "imposed phi", "o", ":")):
    get, phi_c, contact, constants = calibration(csv_name, prm_name)
    J, dJ = get("viscous_number"), get("viscous_number_error")
    axes[0].errorbar(J, get("friction"), xerr=dJ, yerr=get("friction_error"), fmt=marker,
                     capsize=3, label="SDPD spheres, " + label)
    axes[0].plot(grid, [contact(j) + j + 2.5 * phi_c * math.sqrt(j) for j in grid], "k" + line,
                 label="calibrated (%s): %s" % (label, constants))
    axes[1].errorbar(J, get("solid_fraction"), xerr=dJ, yerr=get("solid_fraction_error"),
                     fmt=marker, capsize=3, label="SDPD spheres, " + label)
    axes[1].plot(grid, [phi_c / (1 + math.sqrt(j)) for j in grid], "k" + line,
                 label="calibrated (%s): phi_c = %.3f" % (label, phi_c))
axes[0].plot(grid, [boyer2011.friction(j) for j in grid], "k--", label="Boyer et al. 2011")
axes[1].plot(grid, [boyer2011.solid_fraction(j) for j in grid], "k--", label="Boyer et al. 2011")
axes[0].set_xscale("log")
axes[0].set_yscale("log")
axes[0].set_xlabel("viscous number J = eta_f gamma_dot / Pi")
axes[0].set_ylabel("macroscopic friction mu = tau / Pi")
axes[1].set_xscale("log")
axes[1].set_xlabel("viscous number J")
axes[1].set_ylabel("solid fraction phi")
for ax in axes:
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(here, "pressure.png"), dpi=110)
fig.savefig(os.path.join(top, "doc", "figures", "suspension_pressure_friction.png"), dpi=110)
