"""Collects the summaries of run.sh into layer.csv, relaxation.csv and stiffness.csv."""
import csv
import glob
import json
import os
import sys

results, here = sys.argv[1], sys.argv[2]


def summaries(folder):
    for path in sorted(glob.glob(os.path.join(results, folder, "*", "summary.json"))):
        with open(path) as f:
            yield os.path.basename(os.path.dirname(path)), json.load(f)


def write(name, header, rows):
    with open(os.path.join(here, name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


rows = []
for name, s in summaries("layer"):
    _, solver, degree, refinement = name.split("_")
    m = s["measures"]
    rows.append([solver, degree[1:], refinement[1:], s["n_dofs"], m["mesh_size"],
                 m["fluctuation_energy_l2_relative_error"], s["wall_time_s"],
                 m["solve_time_s"], m["max_linear_iterations_per_step"]])
rows.sort(key=lambda r: (r[0], int(r[1]), int(r[2])))
write("layer.csv", ["solver", "degree", "refinements", "unknowns", "h", "relative_l2_error",
                    "wall_time_s", "solve_time_s", "linear_iterations"], rows)

rows = []
for name, s in summaries("relaxation"):
    _, scheme, k = name.split("_")
    m = s["measures"]
    rows.append([scheme, k, m["final_time"] / m["steps"], m["steps"],
                 m["fluctuation_energy_l2_relative_error"], s["wall_time_s"]])
rows.sort(key=lambda r: (r[0], int(r[1])))
write("relaxation.csv", ["scheme", "halvings", "dt", "steps", "relative_l2_error", "wall_time_s"], rows)

rows = []
equilibrium = 3 / 100 * 1 * 0.1**2 * 10**2
for name, s in summaries("stiffness"):
    m = s["measures"]
    rows.append([m["relaxation_rate_times_time_step"], s["status"], m["steps"], m["step_cuts"],
                 m["linear_iterations"], abs(m["mean_fluctuation_energy"] - equilibrium) / equilibrium,
                 m["minimum_fluctuation_energy"]])
rows.sort(key=lambda r: r[0])
write("stiffness.csv", ["lambda_dt", "status", "steps", "step_cuts", "linear_iterations",
                        "relative_deviation_from_equilibrium", "minimum_energy"], rows)
