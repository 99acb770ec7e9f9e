"""Figures and tables of benchmarks/suspension_calibration/run.sh.

python3 plot.py RESULTS_FOLDER OUTPUT_FOLDER
- suspension_calibration.png: the particles' relative viscosity against the
  solid fraction (ensemble standard errors), the fitted eta_r(phi), the
  continuum cells, and the parts lubrication and contacts carry;
- suspension_film.png: the film's velocity profile, particles (the
  channel's halves folded, mean of the placements) against the continuum
  prediction and the Nusselt film of the same viscosity;
- prediction.csv: mean velocities and run times.
"""
import csv
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

results, target = sys.argv[1], sys.argv[2]


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def measures(folder):
    return json.load(open(os.path.join(folder, "summary.json")))


# the calibration
calibration = measures(os.path.join(results, "calibration"))
m = calibration["measures"]
phi_m, n = m["maximum_solid_fraction"], m["viscosity_exponent"]
states = rows(os.path.join(results, "calibration", "calibration.csv"))
phi = [float(r["solid_fraction"]) for r in states]
eta = [float(r["relative_viscosity"]) for r in states]
err = [float(r["relative_viscosity_error"]) for r in states]
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
grid = [0.005 * k for k in range(0, int(0.98 * phi_m / 0.005))]
ax[0].plot(grid, [(1 - p / phi_m) ** -n for p in grid], "k-",
           label="fit (1 - phi/%.3f)^-%.2f" % (phi_m, n))
ax[0].errorbar(phi, eta, yerr=err, fmt="o", capsize=3, label="SDPD disks (4 placements)")
ax[0].plot(phi, [float(r["continuum_relative_viscosity"]) for r in states], "x", ms=9,
           label="continuum cell, calibrated law")
ax[0].plot(grid, [1 + 2 * p for p in grid], ":", color="gray", label="1 + 2 phi (dilute disks)")
ax[0].set_xlabel("solid fraction phi")
ax[0].set_ylabel("relative viscosity eta_r")
ax[0].set_ylim(1, max(eta) * 1.5)
ax[0].legend(fontsize=8)
ax[0].set_title("eta_r(phi) from simple shear (chi^2/dof %.2f)"
                % m["chi_squared_per_degree_of_freedom"])
for key, label in (("fluid_part", "fluid"), ("lubrication_part", "lubrication"),
                   ("contact_part", "contacts")):
    ax[1].plot(phi, [float(r[key]) for r in states], "o-", label=label)
ax[1].set_xlabel("solid fraction phi")
ax[1].set_ylabel("part of eta_r")
ax[1].legend(fontsize=8)
ax[1].set_title("what carries the shear stress")
fig.tight_layout()
fig.savefig(os.path.join(target, "suspension_calibration.png"), dpi=110)

# the film: particles (channel folded at its mid-plane) against the continuum
channel = measures(os.path.join(results, "channel"))
fluid = measures(os.path.join(results, "channel_fluid"))
cm = channel["measures"]
profiles = sorted(glob.glob(os.path.join(results, "channel", "state_*", "profile.csv")))
data = [rows(p) for p in profiles]
ys = [float(r["y"]) for r in data[0]]
L = 48.0
u = [sum(float(d[k]["velocity_x"]) for d in data) / len(data) for k in range(len(ys))]
bodies = [sum(float(d[k]["body_samples"]) for d in data) for k in range(len(ys))]
half = len(ys) // 2
film_y = ys[:half]
film_u = [0.5 * (u[k] + u[len(ys) - 1 - k]) for k in range(half)]
film_b = [bodies[k] + bodies[len(ys) - 1 - k] for k in range(half)]
g, h, eta_f = 0.04, 24.0, 5.0
phi_channel = cm["solid_fraction"]
eta_r = (1 - phi_channel / phi_m) ** -n
nusselt = [g / (eta_f * eta_r) * (h * y - 0.5 * y * y) for y in film_y]
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
ax[0].plot(film_u, film_y, "o", ms=4, label="SDPD suspension (%d placements)" % len(data))
table = [["case", "solid_fraction", "mean_velocity", "mean_velocity_standard_error",
          "relative_to_particles", "wall_time_s"]]
part_time = channel.get("wall_time_s", 0.0)
table.append(["particles", phi_channel, cm["mean_flow_velocity"],
              cm["mean_flow_velocity_standard_error"], 1.0, part_time])
for f in sorted(glob.glob(os.path.join(results, "film", "film_*", "summary.json")),
                key=lambda p: int(p.split("film_")[-1].split("/")[0])):
    s = json.load(open(f))
    cells = f.split("film_")[-1].split("/")[0]
    v = s["measures"]["slab_mean_velocity"]
    table.append(["continuum_%s_cells" % cells, phi_channel, v, 0.0,
                  v / cm["mean_flow_velocity"], s["wall_time_s"]])
    if cells == "48":
        prof = rows(glob.glob(os.path.join(os.path.dirname(f), "profile_*.csv"))[-1])
        ax[0].plot([float(r["velocity_x"]) for r in prof], [float(r["y"]) for r in prof], "-",
                   label="continuum, calibrated eta_r(%.3f) = %.2f" % (phi_channel, eta_r))
v_n = g * h * h / (3 * eta_f * eta_r)
table.append(["nusselt", phi_channel, v_n, 0.0, v_n / cm["mean_flow_velocity"], 0.0])
fm = fluid["measures"]
v_f = g * h * h / (3 * eta_f)
table.append(["fluid_particles", 0.0, fm["mean_flow_velocity"],
              fm["mean_flow_velocity_standard_error"], fm["mean_flow_velocity"] / v_f,
              fluid.get("wall_time_s", 0.0)])
table.append(["fluid_exact", 0.0, v_f, 0.0, 1.0, 0.0])
ax[0].plot(nusselt, film_y, "k:", label="Nusselt film, same viscosity")
ax[0].set_xlabel("velocity along the slope")
ax[0].set_ylabel("height above the base y")
ax[0].legend(fontsize=8)
ax[0].set_title("film h = 24 on an incline, g sin theta = 0.04")
ax[1].plot(film_b, film_y, "s-")
ax[1].set_xlabel("disk centres per bin (all samples)")
ax[1].set_ylabel("y")
ax[1].set_title("where the disks are")
fig.tight_layout()
fig.savefig(os.path.join(target, "suspension_film.png"), dpi=110)
with open(os.path.join(target, "prediction.csv"), "w") as f:
    csv.writer(f).writerows(table)
for row in table:
    print(row)
