"""The tables and figures of benchmarks/calibration/run.sh: calibration.csv
and calibration.png (the particle states, the fitted mu(I) and phi(I), the
continuum cell on every state), prediction.csv and prediction.png (the
particle chute against the continuum chute of the calibrated law)."""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

results, here = sys.argv[1], sys.argv[2]
systems = (("calibration_2d", "2D disks (prm/calibrate_grains.prm)", "tab:blue"),
           ("calibration_chute_grains", "3D spheres of the chute (prm/calibrate_chute_grains.prm)",
            "tab:red"))

# calibration.csv and calibration.png
rows_out = []
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for name, label, colour in systems:
    folder = os.path.join(results, name)
    if not os.path.exists(os.path.join(folder, "summary.json")):
        continue
    s = json.load(open(os.path.join(folder, "summary.json")))
    m = s["measures"]
    rows = list(csv.DictReader(open(os.path.join(folder, "calibration.csv"))))
    for r in rows:
        rows_out.append([name] + [r[k] for k in r])
    header = list(rows[0].keys())
    I = [float(r["inertial_number"]) for r in rows]
    grid = [10 ** (math.log10(0.01) + k * (math.log10(0.6) - math.log10(0.01)) / 100)
            for k in range(101)]
    mu = lambda i: m["mu_s"] + (m["mu_2"] - m["mu_s"]) * i / (i + m["I_0"])
    alpha = m.get("dilatancy_exponent", 1.)  # 1: the linear form
    phi = lambda i: m["phi_max"] - (m["phi_max"] - m["phi_min"]) * i ** alpha
    for ax, key, curve in ((axes[0], "stress_ratio", mu), (axes[1], "solid_fraction", phi)):
        ax.errorbar(I, [float(r[key]) for r in rows],
                    yerr=[float(r[key + "_error"]) for r in rows], fmt="o", color=colour,
                    capsize=3, label=label + ": particles")
        ax.plot(grid, [curve(i) for i in grid], "-", color=colour, lw=1, label="fit")
        ax.plot(I, [float(r["continuum_" + key]) for r in rows], "x", color="k", ms=7,
                label="continuum cell, calibrated law" if colour == "tab:red" else None)
for ax, title in zip(axes, ("stress ratio mu_eff = sigma_xy / P_yy",
                            "solid fraction phi")):
    ax.set_xscale("log")
    ax.set_xlabel("inertial number I")
    ax.set_title(title)
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(here, "calibration.png"), dpi=120)
if rows_out:
    with open(os.path.join(here, "calibration.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["system"] + header)
        w.writerows(rows_out)

# prediction.csv and prediction.png
def last_profile(folder):
    files = sorted(glob.glob(os.path.join(folder, "profile_*.csv")))
    return list(csv.DictReader(l for l in open(files[-1]) if not l.startswith("#")))

pred = []
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
colours = {"21": "tab:green", "24": "tab:orange", "27": "tab:purple"}
for angle in ("21", "24", "27"):
    particle = os.path.join(results, "grains_chute_" + angle)
    continuum = os.path.join(results, "continuum", "chute_%s_48" % angle)
    if not (os.path.exists(os.path.join(particle, "summary.json"))
            and os.path.exists(os.path.join(continuum, "summary.json"))):
        continue
    ps = json.load(open(os.path.join(particle, "summary.json")))
    cs = json.load(open(os.path.join(continuum, "summary.json")))
    pm, cm = ps["measures"], cs["measures"]
    base = pm.get("base_top", 1.0)
    prof = list(csv.DictReader(l for l in open(os.path.join(particle, "profile.csv"))
                               if not l.startswith("#")))
    prof = [r for r in prof if float(r["grains"]) > 0.5]
    cprof = last_profile(continuum)
    rho_s = 6 / math.pi
    # the continuum's spin over half the vorticity at mid-depth
    k = len(cprof) // 2
    du = (float(cprof[k + 1]["velocity_x"]) - float(cprof[k - 1]["velocity_x"])) / (
        float(cprof[k + 1]["y"]) - float(cprof[k - 1]["y"]))
    spin_ratio = float(cprof[k]["spin"]) / (-0.5 * du) if du != 0 else float("nan")
    # the prediction's standard error from the calibration (stage 7): the
    # chute with the law displaced by one standard deviation along each
    # principal axis of the friction constants' covariance
    spread, axes_found = 0., 0
    for axis in range(3):
        runs = [os.path.join(results, "uncertainty", "law_%d_%s_chute_%s_48" % (axis, sign, angle),
                             "summary.json") for sign in ("plus", "minus")]
        if all(os.path.exists(r) for r in runs):
            u = [json.load(open(r))["measures"]["slab_mean_velocity"] for r in runs]
            spread += ((u[0] - u[1]) / 2) ** 2
            axes_found += 1
    prediction_error = math.sqrt(spread) if axes_found == 3 else float("nan")
    pred.append([angle, ps.get("state", ""), pm["mean_velocity"],
                 pm.get("mean_velocity_standard_error", float("nan")), cm["slab_mean_velocity"],
                 prediction_error,
                 pm.get("bulk_solid_fraction", float("nan")), cm["mean_density"] / rho_s,
                 pm.get("bulk_spin_over_half_vorticity", float("nan")), spin_ratio,
                 ps["wall_time_s"], cs["wall_time_s"]])
    c = colours[angle]
    axes[0].plot([float(r["velocity_x"]) for r in prof], [float(r["y"]) - base for r in prof],
                 "o", color=c, ms=3, label=angle + " deg: particles")
    axes[0].plot([float(r["velocity_x"]) for r in cprof], [float(r["y"]) for r in cprof], "-",
                 color=c, label=angle + " deg: continuum, calibrated mu(I)")
    axes[1].plot([float(r["solid_fraction"]) for r in prof], [float(r["y"]) - base for r in prof],
                 "o", color=c, ms=3)
    axes[1].plot([float(r["density"]) / rho_s for r in cprof], [float(r["y"]) for r in cprof],
                 "-", color=c)
axes[0].set_xlabel("velocity u / sqrt(g d)")
axes[1].set_xlabel("solid fraction")
for ax in axes:
    ax.set_ylabel("height above the base / d")
    ax.grid(alpha=0.3)
axes[1].set_xlim(0.3, 0.7)
axes[0].legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(here, "prediction.png"), dpi=120)
with open(os.path.join(here, "prediction.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["angle_deg", "particle_state", "particle_mean_velocity",
                "particle_mean_velocity_standard_error", "continuum_mean_velocity",
                "continuum_mean_velocity_standard_error_from_the_calibration",
                "particle_bulk_solid_fraction", "continuum_mean_solid_fraction",
                "particle_bulk_spin_over_half_vorticity", "continuum_spin_over_half_vorticity",
                "particle_wall_time_s", "continuum_wall_time_s"])
    w.writerows(pred)
# the mesh study at 24 deg
with open(os.path.join(here, "mesh.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["cells", "continuum_mean_velocity", "continuum_mean_solid_fraction", "wall_time_s"])
    for cells in (24, 48, 96, 192):
        path = os.path.join(results, "continuum", "chute_24_%d" % cells, "summary.json")
        if os.path.exists(path):
            s = json.load(open(path))
            w.writerow([cells, s["measures"]["slab_mean_velocity"],
                        s["measures"]["mean_density"] / (6 / math.pi), s["wall_time_s"]])

# the disturbed strip: max |v_y| / max |v| every 2.5 time units
with open(os.path.join(here, "perturbed.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["angle_deg", "rotational_coupling", "mesh", "time", "normal_velocity_ratio",
                "wall_time_s"])
    for path in sorted(glob.glob(os.path.join(results, "perturbed", "a*_c*_*", "statistics.csv"))):
        angle, coupling, mesh = os.path.basename(os.path.dirname(path)).split("_")
        rows = list(csv.DictReader(open(path)))
        for r in rows[::25] + [rows[-1]]:
            w.writerow([angle[1:], coupling[1:], mesh, r["time"], r["normal_velocity_ratio"],
                        rows[-1]["wall_time_s"]])
