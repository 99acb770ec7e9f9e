"""Error of the dilatation test against wall time (dilatation.csv):
meshes at dt 2 and time steps on 60 cells, density and pressure."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(here, "dilatation.csv"))))
mesh = sorted((r for r in rows if r["run"].startswith("mesh")), key=lambda r: int(r["cells"]))
steps = sorted((r for r in rows if r["run"].startswith("dt") or (r["run"] == "mesh_60")),
               key=lambda r: float(r["dt"]))
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for key, marker in (("density_error", "o"), ("pressure_error", "s")):
    axes[0].loglog([float(r["wall_time_s"]) for r in mesh], [float(r[key]) for r in mesh],
                   marker + "-", label=key.replace("_", " "))
    axes[1].loglog([float(r["dt"]) for r in steps], [float(r[key]) for r in steps],
                   marker + "-", label=key.replace("_", " "))
for r in mesh:
    axes[0].annotate(r["cells"] + " cells", (float(r["wall_time_s"]), float(r["density_error"])),
                     textcoords="offset points", xytext=(4, 4), fontsize=8)
axes[0].set_xlabel("wall time [s] (dt 2, t = 600)")
axes[0].set_ylabel("relative L2 error against model.md 4.4")
axes[0].set_title("meshes: rate 2 in h (ln p in Q1)")
axes[1].set_xlabel("time step (60 cells, t = 600)")
axes[1].set_title("time steps: the steady error is independent of dt")
for ax in axes:
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(here, "dilatation.png"), dpi=120)
