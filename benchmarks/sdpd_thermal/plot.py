"""The figure of benchmarks/sdpd_thermal/run.sh: the conduction profile
against the linear one, and the mode's decay-rate error against run time."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here, target = sys.argv[1], sys.argv[2]
profile = list(csv.DictReader(open(f"{here}/conduction_profile.csv")))
mode = list(csv.DictReader(open(f"{here}/mode.csv")))
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
y = [float(r["y"]) for r in profile]
T = [float(r["temperature"]) for r in profile]
a.plot(y, T, "o", label="SDPD, mean of the slabs")
a.plot([0, 24], [1.0, 1.2], "k--", lw=1, label="walls' temperatures, linear")
a.set_xlabel("y")
a.set_ylabel("temperature")
a.set_title("steady conduction between walls (kappa = 40)")
a.legend()
t = [float(r["run_time_s"]) for r in mode]
e = [abs(float(r["relative_error"])) for r in mode]
b.loglog(t, e, "o-")
for r, ti, ei in zip(mode, t, e):
    b.annotate(f"L = {r['length']}, kh = {float(r['k_h']):.2f}", (ti, ei), fontsize=8)
b.set_xlabel("run time [s] (2 threads)")
b.set_ylabel("|decay rate / (kappa k^2 / rho c_v) - 1|")
b.set_title("temperature mode, one e-fold")
fig.tight_layout()
fig.savefig(f"{here}/sdpd_thermal.png", dpi=110)
fig.savefig(target, dpi=110)
