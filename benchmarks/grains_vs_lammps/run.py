"""Runs the grain chute of run.sh in micropolar and in LAMMPS; writes throughput.csv."""
import csv
import json
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from child_memory import peak_rss_mb  # noqa: E402

exe, top, out, here = sys.argv[1:5]
steps = 5000
angle = 24.0
# this VM's speed drifts by up to 1.4 times between runs: every run is
# repeated, the two codes interleaved, and the fastest of each is reported
repeats = int(os.environ.get("REPEATS", "3"))
rows = []
every_run = []


def micropolar_prm(count, threads, directory, initial_state):
    """The chute of run.sh for this module: count grains on threads."""
    length = (count // 20) ** 0.5 * 1.001
    return f"""include {top}/prm/grains_chute.prm
subsection grains
  set count = {count}
  set polydispersity = 0
  set initial packing = lattice
  set threads = {threads}
end
subsection contact
  set tangential stiffness =
  set tangential damping =
end
subsection chute
  set angle = {angle}
  set length = {length}
  set width = {length}
end
subsection time stepping
  set steps = {steps}
end
subsection sampling
  set start = {steps // 2}
  set interval = 50
  set blocks = 2
end
subsection output
  set directory = {directory}
  set snapshot interval = 0
  set progress = false
  set initial state file = {'true' if initial_state else 'false'}
end
"""


def lammps_input(data):
    """The same chute for LAMMPS, from this module's placement in data."""
    return f"""units lj
atom_style sphere
dimension 3
boundary p fm p
newton off
comm_modify vel yes
read_data {data}
group flow type 1
group base type 2
pair_style gran/hooke/history 2e5 NULL 50 NULL 0.5 1
pair_coeff * *
neighbor 0.2 bin
neigh_modify delay 0 every 1 check yes exclude type 2 2
timestep 1e-4
fix integrate flow nve/sphere
fix weight flow gravity 1.0 vector {math.sin(math.radians(angle))} {-math.cos(math.radians(angle))} 0
fix floor flow wall/gran hooke/history 2e5 NULL 50 NULL 0.5 1 yplane 0 NULL
thermo 1000
run {steps}
"""


def run_size(side, repeat):
    count = side * side * 20
    for threads in (1, 2):
        name = "micropolar_n%d_t%d_r%d" % (count, threads, repeat)
        directory = os.path.join(out, name)
        prm = os.path.join(out, name + ".prm")
        with open(prm, "w") as f:
            f.write(micropolar_prm(count, threads, directory, threads == 1 and repeat == 0))
        memory = peak_rss_mb([exe, prm], os.path.join(out, name + ".log"))
        s = json.load(open(os.path.join(directory, "summary.json")))
        m = s["measures"]
        atoms = s["n_grains"]
        every_run.append(["micropolar", count, atoms, threads, steps, m["run_time_s"],
                          atoms * steps / m["run_time_s"], memory, m["neighbour_list_builds"],
                          repeat])
        print(every_run[-1], flush=True)

    # LAMMPS on the same placement, one core
    data = os.path.join(out, "micropolar_n%d_t1_r0" % count, "initial_state.data")
    lammps = os.path.join(out, "lammps_n%d.in" % count)
    with open(lammps, "w") as f:
        f.write(lammps_input(data))
    log = os.path.join(out, "lammps_n%d_r%d.log" % (count, repeat))
    memory = peak_rss_mb(["lmp", "-in", lammps, "-log", "none", "-echo", "none"], log)
    text = open(log).read()
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", text)
    builds = re.search(r"Neighbor list builds = (\d+)", text)
    seconds, atoms = float(loop.group(1)), int(loop.group(3))
    every_run.append(["lammps", count, atoms, 1, steps, seconds, atoms * steps / seconds, memory,
                      int(builds.group(1)) if builds else -1, repeat])
    print(every_run[-1], flush=True)


def instructions(count):
    """Instructions of the time loop of both codes on the same grains
    (callgrind: this module's GranularSystem::step, LAMMPS's Verlet::run),
    a count the VM's drift in speed does not change; writes instructions.csv."""
    directory = os.path.join(out, "instructions_micropolar")
    prm = os.path.join(out, "instructions_micropolar.prm")
    with open(prm, "w") as f:
        f.write(micropolar_prm(count, 1, directory, True))
    # this module runs first: its run writes the placement LAMMPS reads
    lammps = os.path.join(out, "instructions_lammps.in")
    with open(lammps, "w") as f:
        f.write(lammps_input(os.path.join(directory, "initial_state.data")))
    rows = []
    for code, toggle, command in (
            ("micropolar", "micropolar::particles::GranularSystem<3>::step(bool)", [exe, prm]),
            ("lammps", "LAMMPS_NS::Verlet::run(int)",
             ["lmp", "-in", lammps, "-log", "none", "-echo", "none"])):
        log = os.path.join(out, "instructions_%s.log" % code)
        with open(log, "w") as f:
            subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=" + toggle,
                            "--callgrind-out-file=" + os.path.join(out, code + ".callgrind")]
                           + command, stdout=f, stderr=subprocess.STDOUT, check=True)
        collected = int(re.search(r"Collected : (\d+)", open(log).read()).group(1))
        atoms = json.load(open(os.path.join(directory, "summary.json")))["n_grains"]
        rows.append([code, count, atoms, steps, collected, collected / (atoms * steps)])
        print(rows[-1], flush=True)
    with open(os.path.join(here, "instructions.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["code", "grains", "atoms", "steps", "instructions_in_time_loop",
                    "instructions_per_grain_step"])
        w.writerows(rows)


if os.environ.get("INSTRUCTIONS"):
    instructions(2000)
    sys.exit(0)
for side in (10, 32, 100):
    for repeat in range(repeats):
        run_size(side, repeat)
# the fastest run of each code, size and thread count
for key in sorted({(r[0], r[1], r[3]) for r in every_run}, key=lambda k: (k[1], k[0] != "micropolar", k[2])):
    runs = [r for r in every_run if (r[0], r[1], r[3]) == key]
    best = min(runs, key=lambda r: r[5])
    rows.append(best[:9] + [len(runs), max(r[5] for r in runs)])
with open(os.path.join(here, "throughput_runs.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["code", "grains", "atoms", "threads", "steps", "seconds", "atom_steps_per_second",
                "peak_memory_mb", "neighbour_list_builds", "repeat"])
    w.writerows(every_run)

with open(os.path.join(here, "throughput.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["code", "grains", "atoms", "threads", "steps", "seconds", "atom_steps_per_second",
                "peak_memory_mb", "neighbour_list_builds", "runs", "slowest_seconds"])
    w.writerows(rows)
subprocess.run([sys.executable, os.path.join(here, "plot.py"), here], check=True)
subprocess.run(["cp", os.path.join(here, "throughput.png"),
                os.path.join(top, "doc", "figures", "grains_vs_lammps.png")], check=True)
