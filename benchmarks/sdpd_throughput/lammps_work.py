"""SDPD throughput of this module and of LAMMPS on identical work (lammps_work.sh).

Both codes run the same 3D periodic box: a simple cubic lattice of spacing 1,
mass 1, thermal velocities at k_B T = 1, Lucy kernel of support h, Tait
equation of state (exponent 7, c0 10, rho0 1), eta 1, dt 0.01, a neighbour
skin of 0.3 rebuilt when a particle has moved half of it, one core, the same
steps. LAMMPS runs pair style sdpd/taitwater/isothermal with fix sph (the
density integrated by continuity); this module its summation density. Every
case is run REPEATS times, the two codes interleaved, and the fastest of each
is kept in lammps_work.csv (every run in lammps_work_runs.csv).
"""
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from child_memory import peak_rss_mb  # noqa: E402

exe, lmp, top, out, here = sys.argv[1:6]
repeats = int(os.environ.get("REPEATS", "3"))
sides = [int(s) for s in os.environ.get("SIDES", "22 46 100").split()]


def steps_of(h, n):
    """About 3e6 particle-steps at h = 2 and 1.5e6 at h = 3, at least 10 steps."""
    return max(10, (3000000 if h == 2 else 1500000) // n)


def run_micropolar(h, side, skin, name):
    n = side ** 3
    steps = steps_of(h, n)
    prm = os.path.join(out, name + ".prm")
    with open(prm, "w") as f:
        f.write(f"""include {top}/prm/sdpd_equilibrium.prm
set dimension = 3
subsection particles
  set box = {side}, {side}, {side}
  set cutoff = {h}
  set threads = 1
  set equation of state = tait
  set sound speed = 10
  set neighbour skin = {skin}
end
subsection time stepping
  set steps = {steps}
end
subsection sampling
  set start = 0
  set interval = {steps}
end
subsection output
  set directory = {out}/{name}
  set progress = false
end
""")
    memory = peak_rss_mb([exe, prm], os.path.join(out, name + ".log"))
    d = json.load(open(os.path.join(out, name, "summary.json")))
    m = d["measures"]
    return dict(code="micropolar", h=h, skin=skin, particles=int(d["n_particles"]),
                neighbours=m["mean_neighbours_end"], steps=int(m["steps"]),
                list_builds=int(m["neighbour_list_builds"]), seconds=m["run_time_s"],
                peak_memory_mb=memory)


def run_lammps(h, side, skin, name, seed):
    n = side ** 3
    steps = steps_of(h, n)
    script = os.path.join(out, name + ".in")
    # one check per step, rebuilt when a particle has moved half the skin
    # (LAMMPS's rule, and this module's)
    every = "neigh_modify delay 0 every 1 check yes" if skin > 0 else "neigh_modify delay 0 every 1 check no"
    with open(script, "w") as f:
        f.write(f"""units lj
dimension 3
boundary p p p
atom_style sph
lattice sc 1.0
region box block 0 {side} 0 {side} 0 {side}
create_box 1 box
create_atoms 1 box
mass 1 1.0
set group all sph/rho 1.0
velocity all create 1.0 {seed} dist gaussian mom yes
pair_style sdpd/taitwater/isothermal 1.0 1.0 {seed}
pair_coeff * * 1.0 10.0 {h}
fix integrate all sph
neighbor {skin} bin
{every}
timestep 0.01
thermo {steps}
run {steps}
""")
    log = os.path.join(out, name + ".log")
    memory = peak_rss_mb([lmp, "-in", script, "-log", "none", "-echo", "none"], log)
    text = open(log).read()
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", text)
    neighbours = re.search(r"Ave neighs/atom = ([0-9.eE+-]+)", text)
    builds = re.search(r"Neighbor list builds = (\d+)", text)
    if not (loop and neighbours and builds):
        sys.exit(f"LAMMPS run {name} did not finish: see {log}")
    # LAMMPS's list is a half list (each pair once): a particle has twice
    # the listed pairs as neighbours within cut-off + skin
    return dict(code="lammps", h=h, skin=skin, particles=int(loop.group(3)),
                neighbours=2 * float(neighbours.group(1)), steps=int(loop.group(2)),
                list_builds=int(builds.group(1)), seconds=float(loop.group(1)),
                peak_memory_mb=memory)


keys = ["code", "h", "skin", "particles", "neighbours", "steps", "list_builds", "seconds",
        "particle_steps_per_second", "peak_memory_mb"]
runs = []
for repeat in range(1, repeats + 1):
    for h in (2, 3):
        for side in sides:
            for run in (run_micropolar(h, side, 0.3, f"micropolar_h{h}_n{side}_r{repeat}"),
                        run_lammps(h, side, 0.3, f"lammps_h{h}_n{side}_r{repeat}", 4711 + repeat)):
                run["particle_steps_per_second"] = run["particles"] * run["steps"] / run["seconds"]
                run["repeat"] = repeat
                runs.append(run)
                print(f"{run['code']:10s} h = {h} {run['particles']:8d} particles: "
                      f"{run['particle_steps_per_second']:.3g} particle-steps/s", flush=True)

with open(os.path.join(here, "lammps_work_runs.csv"), "w") as f:
    f.write(",".join(keys + ["repeat"]) + "\n")
    for r in runs:
        f.write(",".join(str(r[k]) for k in keys + ["repeat"]) + "\n")
best = {}
for r in runs:
    key = (r["code"], r["h"], r["particles"])
    if key not in best or r["particle_steps_per_second"] > best[key]["particle_steps_per_second"]:
        best[key] = r
with open(os.path.join(here, "lammps_work.csv"), "w") as f:
    f.write(",".join(keys + ["runs", "slowest_seconds"]) + "\n")
    for key in sorted(best):
        same = [r["seconds"] for r in runs if (r["code"], r["h"], r["particles"]) == key]
        f.write(",".join(str(best[key][k]) for k in keys) + f",{len(same)},{max(same)}\n")
