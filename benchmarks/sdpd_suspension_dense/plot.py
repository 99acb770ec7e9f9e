"""The final particles of the dense suspension coloured by body, and the
relative viscosity against the lubrication cut-off gap (dense.csv)."""
import csv
import sys
import xml.etree.ElementTree as ElementTree

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

vtu, table, png = sys.argv[1:4]
arrays = {}
for a in ElementTree.parse(vtu).getroot().iter("DataArray"):
    arrays[a.get("Name") or "points"] = [float(v) for v in a.text.split()]
points, body = arrays["points"], arrays["body"]
x, y = points[0::3], points[1::3]
rows = list(csv.DictReader(open(table)))

fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4.2))
fluid = [i for i, b in enumerate(body) if b < 0]
solid = [i for i, b in enumerate(body) if b >= 0]
left.scatter([x[i] for i in fluid], [y[i] for i in fluid], s=1.5, c="0.8", lw=0)
left.scatter([x[i] for i in solid], [y[i] for i in solid], s=3, c=[body[i] for i in solid],
             cmap="tab20", lw=0)
left.set_aspect("equal")
left.set_title("phi = 0.40, lubrication h_c = 1, t = 100", fontsize=9)
left.set_xlabel("x")
left.set_ylabel("y")

on = [r for r in rows if r["case"].startswith("on")]
cut = [float(r["case"].split("_")[1]) for r in on]
right.plot(cut, [float(r["relative_viscosity"]) for r in on], "o-", label="lubrication on")
off = [r for r in rows if r["case"] == "off"][0]
right.axhline(float(off["relative_viscosity"]), color="C3", ls="--",
              label="off (overlaps in %d steps)" % int(float(off["overlapping_steps"])))
phi = float(off["solid_fraction"])
right.axhline(1 + 2 * phi, color="k", ls=":", label="dilute limit 1 + 2 phi")
right.set_xlabel("lubrication cut-off gap h_c (lattice spacings)")
right.set_ylabel("relative viscosity")
right.legend(fontsize=8)
fig.tight_layout()
fig.savefig(png, dpi=110)
