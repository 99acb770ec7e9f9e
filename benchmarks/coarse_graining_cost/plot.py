"""cost.png from cost.csv (run.sh): the user CPU time of the short eta_r(phi)
job with every sample coarse-grained and with none, per binary."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(here, "cost.csv"))))
labels = {"before": "Gauss line kernel (before)", "after": "closed-form line kernel"}
fig, ax = plt.subplots(figsize=(6, 3.5))
names, values = [], []
for binary in ("before", "after"):
    for interval, what in (("0", "no coarse-graining"), ("1", "every sample coarse-grained")):
        for r in rows:
            if r["binary"] == binary and r["coarse_graining_interval"] == interval:
                names.append("%s\n%s" % (labels[binary], what))
                values.append(float(r["user_s"]))
ax.barh(names, values, color=["0.7", "C0", "0.7", "C1"][: len(values)])
ax.set_xlabel("user CPU time [s], short eta_r(phi) job (3 states)")
for y, v in enumerate(values):
    ax.text(v, y, " %.0f s" % v, va="center", fontsize=8)
ax.tick_params(axis="y", labelsize=7)
fig.tight_layout()
fig.savefig(os.path.join(here, "cost.png"), dpi=110)
