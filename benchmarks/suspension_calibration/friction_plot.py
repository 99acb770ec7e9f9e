"""mu(J) and phi(J) of the 3D frictional suspension (friction.csv, written by
friction.sh) against the calibrated closure and Boyer, Guazzelli and
Pouliquen's (2011) fits of their experiments (mu_1 = 0.32, mu_2 = 0.7,
J_0 = 0.005, phi_c = 0.585): friction.png beside this script and in
doc/figures/suspension_friction.png."""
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
rows = list(csv.DictReader(open(os.path.join(here, "friction.csv"))))
calibrated = open(os.path.join(top, "prm", "calibrated", "suspension_friction_3d.prm")).read()
phi_c = float(re.search(r"critical solid fraction\s+= ([0-9.eE+-]+)", calibrated).group(1))
mu_c = float(re.search(r"static friction\s+= ([0-9.eE+-]+)", calibrated).group(1))
get = lambda name: [float(r[name]) for r in rows]
J, dJ, mu, dmu, phi = get("viscous_number"), get("viscous_number_error"), get("friction"), get(
    "friction_error"), get("solid_fraction")
grid = [10 ** (-3 + 4 * k / 200) for k in range(201)]
sys.path.insert(0, os.path.join(top, "benchmarks"))
import boyer2011

boyer_mu, boyer_phi = boyer2011.friction, boyer2011.solid_fraction
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
ax = axes[0]
ax.errorbar(J, mu, xerr=dJ, yerr=dmu, fmt="o", capsize=3, label="SDPD spheres (block errors)")
ax.plot(grid, [mu_c + j + 2.5 * phi_c * math.sqrt(j) for j in grid], "k-",
        label="calibrated: mu_c = %.2f, phi_c = %.3f" % (mu_c, phi_c))
ax.plot(grid, [boyer_mu(j) for j in grid], "k--", label="Boyer et al. 2011")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("viscous number J = eta_f gamma_dot / Pi")
ax.set_ylabel("macroscopic friction mu = tau / Pi")
ax.legend(fontsize=8)
ax = axes[1]
ax.errorbar(J, phi, xerr=dJ, fmt="o", capsize=3, label="SDPD spheres")
ax.plot(grid, [phi_c / (1 + math.sqrt(j)) for j in grid], "k-", label="calibrated")
ax.plot(grid, [boyer_phi(j) for j in grid], "k--", label="Boyer et al. 2011")
ax.set_xscale("log")
ax.set_xlabel("viscous number J")
ax.set_ylabel("solid fraction phi")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(here, "friction.png"), dpi=110)
fig.savefig(os.path.join(top, "doc", "figures", "suspension_friction.png"), dpi=110)
