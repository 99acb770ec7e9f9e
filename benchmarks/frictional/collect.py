#!/usr/bin/env python3
"""Collects the summaries of benchmarks/frictional/run.sh into CSV files:
collect.py RESULTS_DIR CSV_DIR."""
import csv
import json
import math
import pathlib
import re
import sys

results, target = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
tan_star = lambda mu: 3 * math.sqrt(10) / 10 * mu


def summaries(folder):
    for path in sorted((results / folder).glob("*/summary.json")):
        yield path.parent, json.loads(path.read_text())


def theta_of(run_dir):
    text = (run_dir / "parameters_used.prm").read_text()
    return float(re.search(r"theta_deg=([0-9.eE+-]+)", text).group(1))


def predicted(theta_deg, mu=0.7):
    t = math.radians(theta_deg)
    return math.cos(t) * (math.tan(t) - tan_star(mu))


def write(name, header, rows):
    with open(target / name, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def param(run_dir, entry):
    text = (run_dir / "parameters_used.prm").read_text()
    return re.search(r"set %s\s*=\s*(\S+)" % re.escape(entry), text).group(1)


rows = []
for d, s in summaries("repose"):
    m = s["measures"]
    mu = float(d.name.split("_mu")[1])
    rows.append([mu, m.get("critical_angle_deg", "nan"), m.get("theory_angle_deg", "nan"),
                 m.get("critical_angle_error_deg", "nan"), m.get("trials", "nan"),
                 m.get("slab_acceleration_ratio", "nan"), s["wall_time_s"], s["status"]])
write("critical_angle.csv", ["mu", "critical_angle_deg", "theory_angle_deg", "error_deg", "trials",
                             "slab_acceleration_ratio", "wall_time_s", "status"], sorted(rows))

rows = []
for d, s in summaries("accel"):
    m, th = s["measures"], theta_of(d)
    rows.append([th, m["slab_acceleration"], predicted(th), m["slab_acceleration"] / predicted(th),
                 s["wall_time_s"], s["status"]])
write("acceleration.csv", ["theta_deg", "slab_acceleration", "predicted_eq33", "ratio",
                           "wall_time_s", "status"], sorted(rows))

rows = []
for d, s in summaries("newton"):
    m = s["measures"]
    case, r, delta = re.match(r"(\w+)_r(\d)_d(.+)", d.name).groups()
    per_step = [int(line.split(",")[4]) for line in (d / "statistics.csv").read_text().splitlines()[1:]]
    rows.append([case, int(r), s.get("n_cells", 0), float(delta), m["steps"], m["nonlinear_iterations"],
                 m["nonlinear_iterations"] / max(m["steps"], 1), max(per_step) if per_step else 0,
                 m["step_cuts"], s["status"]])
write("newton.csv", ["case", "refinements", "cells", "delta", "steps", "nonlinear_iterations",
                     "iterations_per_step", "max_iterations_per_step", "step_cuts", "status"],
      sorted(rows))

rows = []
for d, s in summaries("work"):
    m = s["measures"]
    k, r, delta = re.match(r"work_k(\d)_r(\d)_d(.+)", d.name).groups()
    ok = s["status"] == "success"
    error = abs(m["slab_acceleration"] / predicted(theta_of(d)) - 1) if ok else float("nan")
    rows.append(["slab_acceleration", int(k), int(r), float(delta), s.get("n_dofs", 0), error,
                 s["wall_time_s"], s["status"]])
for d, s in summaries("repose_work"):
    m = s["measures"]
    r, delta = re.match(r"repose_r(\d)_d(.+)", d.name).groups()
    ok = s["status"] == "success"
    error = abs(m["critical_angle_error_deg"]) if ok else float("nan")
    rows.append(["critical_angle_deg", 1, int(r), float(delta), s.get("n_dofs", 0), error,
                 s["wall_time_s"], s["status"]])
write("work_precision.csv", ["measure", "pressure_degree", "refinements", "delta", "n_dofs", "error",
                             "wall_time_s", "status"], rows)

rows = []
for d, s in summaries("basal"):
    a = float(d.name.split("_a")[1])
    profile = sorted(d.glob("profile_*.csv"))[-1]
    lines = profile.read_text().splitlines()[1:]
    names = lines[0].split(",")
    for line in lines[1:]:
        v = dict(zip(names, map(float, line.split(","))))
        half = v["spin"] + v["relative_spin"]
        rows.append([a, v["y"], v["velocity_x"], v["spin"], half, v["relative_spin"]])
write("basal_profiles.csv", ["grain_radius", "y", "velocity_x", "spin", "half_vorticity",
                             "relative_spin"], rows)
