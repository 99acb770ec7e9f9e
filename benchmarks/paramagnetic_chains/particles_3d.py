"""The chain of six paramagnetic single particles in 3D SDPD
(particles_3d.prm: Mn = 0.09, half a turn) in cubes of 14 and 20
spacings, both at once: the mean lag over the second quarter turn with its
block error, whether the chain is whole, the run time. Writes
particles_3d.csv. Usage: python3 particles_3d.py EXE OUTDIR WORKDIR"""
import concurrent.futures as futures
import csv, json, os, subprocess, sys, time

exe, out, work = sys.argv[1], sys.argv[2], sys.argv[3]
base = os.path.join(os.path.dirname(os.path.abspath(__file__)), "particles_3d.prm")


def run(box):
    c = box / 2 + 0.5
    points = "; ".join(f"{c - 3 + k:.1f}, {c:.1f}, {c:.1f}" for k in range(6))
    path = f"{work}/box{box}.prm"
    open(path, "w").write(f"""include {base}
subsection particles
  set box = {box}, {box}, {box}
end
subsection magnetic
  set particles = {points}
end
subsection output
  set directory = {work}/box{box}
end
""")
    start = time.time()
    subprocess.run([exe, path], check=True, stdout=subprocess.DEVNULL)
    m = json.load(open(f"{work}/box{box}/summary.json"))["measures"]
    return [box, box**3, m["mason_number"], f"{m['lag_angle']:.6g}", f"{m['lag_angle_error']:.3g}",
            int(m["clusters_end"]), f"{time.time() - start:.0f}"]


with futures.ProcessPoolExecutor(max_workers=2) as pool:
    rows = list(pool.map(run, [14, 20]))
with open(os.path.join(out, "particles_3d.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["box", "particles", "mason_number", "lag_angle", "lag_angle_error",
                "clusters_end", "run_time_s"])
    w.writerows(rows)
for r in rows:
    print(r, flush=True)
