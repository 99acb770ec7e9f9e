"""The sediment on an incline: particles against the continuum prediction
(run.sh stage 3). Usage: plot.py RESULTS OUT SEED...

Writes OUT/profiles.csv (the particles' velocity and solid fraction across
y, mean of the seeds, and the continuum's on 168 cells), OUT/prediction.csv
(one row per case: the mean velocity over the flowing depth 6 < y < 48, the
largest velocity and its height, the sediment's top, where the solid
fraction falls through half its bulk value, the bulk solid fraction over 8 <
y < 24, the wall time) and OUT/incline.png."""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

results, out, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
top_wall, base = 48.0, 6.0


def rows_of(path):
    rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
    return [dict(zip(rows[0], map(float, r))) for r in rows[1:]]


def measures(profile_y, velocity, fraction, low):
    """Mean velocity over low < y < 48, the largest one and where, the top
    of the sediment and its bulk solid fraction."""
    inside = [(y, u, f) for y, u, f in zip(profile_y, velocity, fraction) if low < y < top_wall]
    mean = sum(u for _, u, _ in inside) / len(inside)
    peak_y, peak = max(((y, u) for y, u, _ in inside), key=lambda p: p[1])
    bulk_values = [f for y, _, f in inside if 8.0 < y < 24.0]
    bulk = sum(bulk_values) / len(bulk_values)
    top = next(y for y, _, f in inside if y > 12.0 and f < 0.5 * bulk)
    return mean, peak, peak_y, top, bulk


# the particles: the bins of one lattice spacing, mean of the seeds
particles = []
for seed in seeds:
    rows = rows_of(f"{results}/seed_{seed}/profile.csv")
    summary = json.load(open(f"{results}/seed_{seed}/summary.json"))
    particles.append((rows, summary))
y_p = [r["y"] for r in particles[0][0]]
u_seeds = [[r["velocity_x"] for r in rows] for rows, _ in particles]
f_seeds = [[r["solid_fraction"] for r in rows] for rows, _ in particles]
u_p = [sum(c) / len(c) for c in zip(*u_seeds)]
f_p = [sum(c) / len(c) for c in zip(*f_seeds)]
per_seed = [measures(y_p, u, f, base) for u, f in zip(u_seeds, f_seeds)]
mean_p = measures(y_p, u_p, f_p, base)
# the standard error of the mean of the seeds (their spread)
n = len(per_seed)
spread = [
    (sum((s[k] - sum(t[k] for t in per_seed) / n) ** 2 for s in per_seed) / max(n - 1, 1) / n)
    ** 0.5
    for k in range(5)
]


def continuum(name):
    rows = rows_of(f"{results}/continuum/{name}/profile_0000.csv")
    summary = json.load(open(f"{results}/continuum/{name}/summary.json"))
    y = [r["y"] for r in rows]
    u = [r["velocity_x"] for r in rows]
    f = [(r["density"] - 1.0) / 2.0 for r in rows]  # rho_f + 2 phi
    low = y[0]
    m = list(measures(y, u, f, low - 1e-9))
    m[0] = summary["measures"]["slab_mean_velocity"]  # the mesh's exact mean over the depth
    return y, u, f, m, summary


cases = {name: continuum(name) for name in ("cells_42", "cells_84", "cells_168", "base_5")}

with open(f"{out}/prediction.csv", "w") as table:
    table.write(
        "case,mean_velocity,mean_velocity_error,max_velocity,max_velocity_height,"
        "sediment_top,bulk_solid_fraction,wall_time_s\n"
    )
    wall = sum(s["wall_time_s"] for _, s in particles)
    table.write(
        f"particles ({n} placements),{mean_p[0]:.5g},{spread[0]:.2g},{mean_p[1]:.5g},"
        f"{mean_p[2]:.4g},{mean_p[3]:.4g},{mean_p[4]:.4g},{wall:.4g}\n"
    )
    for name, (_, _, _, m, s) in cases.items():
        table.write(
            f"continuum {name},{m[0]:.5g},,{m[1]:.5g},{m[2]:.4g},{m[3]:.4g},{m[4]:.4g},"
            f"{s['wall_time_s']:.3g}\n"
        )

y_c, u_c, f_c, _, _ = cases["cells_168"]
with open(f"{out}/profiles.csv", "w") as table:
    table.write("source,y,velocity_x,solid_fraction\n")
    for y, u, f in zip(y_p, u_p, f_p):
        table.write(f"particles,{y:.4g},{u:.6g},{f:.5g}\n")
    for y, u, f in zip(y_c, u_c, f_c):
        table.write(f"continuum,{y:.6g},{u:.6g},{f:.5g}\n")

figure, (left, right) = plt.subplots(1, 2, figsize=(9, 4.5), sharey=True)
for k, (u, f) in enumerate(zip(u_seeds, f_seeds)):
    label = "particles, one placement each" if k == 0 else None
    left.plot(u, y_p, ".", color="0.6", label=label)
    right.plot(f, y_p, ".", color="0.6", label=label)
left.plot(u_p, y_p, "o", color="C0", ms=3, label=f"particles, mean of {n}")
right.plot(f_p, y_p, "o", color="C0", ms=3, label=f"particles, mean of {n}")
left.plot(u_c, y_c, "-", color="C3", label="continuum, calibrated mu(J), base at y = 6")
right.plot(f_c, y_c, "-", color="C3", label="continuum phi(J)")
y5, u5, f5, _, _ = cases["base_5"]
left.plot(u5, y5, "--", color="C1", label="continuum, base at y = 5")
for axis in (left, right):
    axis.axhline(base, color="k", lw=0.5)
    axis.axhspan(0, base, color="0.9")
left.set_xlabel("velocity along the slope")
left.set_ylabel("height y (rough base's tops at 6)")
right.set_xlabel("solid fraction")
left.legend(fontsize=7, loc="upper left")
right.legend(fontsize=7, loc="upper right")
figure.suptitle("dense spheres on an incline (30 degrees) under clear fluid: SDPD and the calibrated continuum")
figure.tight_layout()
figure.savefig(f"{out}/incline.png", dpi=110)
print(open(f"{out}/prediction.csv").read())
