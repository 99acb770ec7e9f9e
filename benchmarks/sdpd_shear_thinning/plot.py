"""The figure of benchmarks/sdpd_shear_thinning/run.sh: the suspension's
viscosity over the matrix's at the same imposed rate, against the Carreau
number, beside the Newtonian matrix's relative viscosity; and the fluid's
mean shear rate over the imposed one."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here, target = sys.argv[1], sys.argv[2]
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(f"{here}/thinning.csv"))]
matrix = {r["time_constant"]: r["viscosity_ratio"] for r in rows if r["solid_fraction"] == 0}
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
for phi, colour in zip([0.2, 0.3, 0.4], ["C0", "C1", "C2"]):
    these = [r for r in rows if r["solid_fraction"] == phi]
    newtonian = [r for r in these if r["time_constant"] == 0][0]
    eta_r0 = newtonian["viscosity_ratio"] / matrix[0]
    thinning = [r for r in these if r["time_constant"] > 0]
    cu = [r["carreau_number"] for r in thinning]
    eta_r = [r["viscosity_ratio"] / matrix[r["time_constant"]] for r in thinning]
    err = [r["viscosity_ratio_error"] / matrix[r["time_constant"]] for r in thinning]
    a.errorbar(cu, eta_r, yerr=err, fmt="o-", color=colour, label=f"phi = {phi}, Carreau matrix")
    a.axhline(eta_r0, color=colour, ls="--", lw=1, label=f"phi = {phi}, Newtonian matrix")
    b.plot(cu, [r["fluid_shear_rate_over_imposed"] for r in thinning], "o-", color=colour,
           label=f"phi = {phi}")
    b.axhline(1 / (1 - phi), color=colour, ls=":", lw=1)
a.set_xscale("log")
a.set_xlabel("Carreau number lambda gamma_dot")
a.set_ylabel("eta_suspension / eta_matrix at the imposed rate")
a.set_title("2D disks, lubrication and contacts, no noise")
a.legend(fontsize=7)
b.set_xscale("log")
b.set_xlabel("Carreau number lambda gamma_dot")
b.set_ylabel("mean SPH shear rate of the fluid / imposed")
b.set_title("dotted: 1/(1 - phi), the continuum bound")
b.legend(fontsize=8)
fig.tight_layout()
fig.savefig(f"{here}/thinning.png", dpi=110)
fig.savefig(target, dpi=110)
