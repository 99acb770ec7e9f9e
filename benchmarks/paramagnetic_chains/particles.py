"""Chains of paramagnetic single SDPD particles in a rotating field
(doc/sdpd.md, Paramagnetic single particles): for N = 4 to 20 particles of
radius 0.5 touching along x in a 2D SDPD fluid (prm/sdpd_magnetic_particles.prm:
eta = 1, no noise), the field turning at w = 0.02 for half a turn, the
critical Mason number Mn_c by bisection in log Mn (B0 = sqrt(72 w / Mn)):
a chain follows when it is whole at the end and its largest lag behind
the field over the second quarter turn stays below 45 degrees (the
magnetic torque's largest); otherwise it has broken (clusters_end > 1) or
slipped behind the field. Then the lag against Mn below Mn_c for every N. Box 24 or 2 N +
12 spacings, whichever is larger. Runs two scenes at a time, one thread
each. With a fourth argument 'box': Mn_c of the chain of six in boxes of
24, 32, 48 and 64 spacings instead (particles_box.csv). Usage: python3
particles.py EXE OUTDIR WORKDIR [box]"""
import concurrent.futures as futures
import csv, json, math, os, subprocess, sys, time

exe, out, work = sys.argv[1], sys.argv[2], sys.argv[3]
base = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "prm",
                    "sdpd_magnetic_particles.prm")
W = 0.02
STEPS = 15700  # half a turn at dt 0.01


def run(n, mason, name, box=None):
    """One half turn of a chain of n at Mn in a square box (default: 24 or 2 n + 12)."""
    box = box or max(24, 2 * n + 12)
    y = box / 2 + 0.5
    x0 = box / 2 - n / 2 + 0.5
    points = "; ".join(f"{x0 + k:.1f}, {y:.1f}" for k in range(n))
    field = math.sqrt(72.0 * W / mason)
    return run_half_turn(base, f"""subsection particles
  set box = {box}, {box}
end
subsection magnetic
  set field             = {field:.12g}
  set angular frequency = {W}
  set particles         = {points}
end
""", name)


def run_half_turn(scene, sections, name, start=STEPS // 2):
    """Runs WORK/name.prm: the scene file, these sections, and half a turn of
    the field sampled from step start (by default over its second quarter);
    (measures or None, seconds)."""
    prm = f"""include {scene}
{sections}subsection time stepping
  set steps = {STEPS}
end
subsection sampling
  set start    = {start}
  set interval = 50
end
subsection output
  set directory         = {work}/{name}
  set snapshot interval = 0
end
"""
    path = f"{work}/{name}.prm"
    open(path, "w").write(prm)
    start = time.time()
    code = subprocess.run([exe, path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    seconds = time.time() - start
    if code != 0:
        return None, seconds
    return json.load(open(f"{work}/{name}/summary.json"))["measures"], seconds


def follows(m):
    return m is not None and m["clusters_end"] == 1.0 and m["largest_lag_angle"] < 0.25 * math.pi


def critical(n, box=None, runner=run, steps=6, strict=True):
    """Bisection of Mn_c for a chain of n (runner(n, Mn, name, box) runs one
    half turn); returns (n, low, high, seconds, rows). If [0.05, 6.4] does
    not bracket Mn_c, it stops (strict) or returns low = high = nan."""
    low, high = 0.05, 6.4
    rows, seconds = [], 0.0
    tag = f"n{n}" + (f"_box{box}" if box else "")

    def measure(mason, name):
        """Runs the chain at Mn, records its row; whether it follows."""
        nonlocal seconds
        m, s = runner(n, mason, f"{tag}_{name}", box)
        seconds += s
        rows.append([n, mason, m and m["lag_angle"], m and m["largest_lag_angle"],
                     m and m["clusters_end"], follows(m), m])
        return follows(m)

    for k, mason in enumerate([low, high]):
        if measure(mason, f"b{k}") != (k == 0):
            assert not strict, f"N = {n}: the bracket [{low}, {high}] does not hold Mn_c"
            return n, math.nan, math.nan, seconds, rows
    for k in range(steps):
        mason = math.sqrt(low * high)
        if measure(mason, str(k)):
            low = mason
        else:
            high = mason
    return n, low, high, seconds, rows


def critical_in_box(box):
    return critical(6, box)


def main():
    if len(sys.argv) > 4 and sys.argv[4] == "box":
        # Mn_c of the chain of six in boxes of 24 to 64 spacings
        boxes = [24, 32, 48, 64]
        with futures.ProcessPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(critical_in_box, boxes))
        with open(os.path.join(out, "particles_box.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["box", "particles", "follows_up_to", "slips_from", "critical_mason_number",
                        "lag_at_follows_up_to", "lag_at_smallest_mason", "run_time_s"])
            for box, (n, low, high, seconds, rows) in zip(boxes, results):
                # the mean lag (second quarter turn) at the largest Mn that follows and at Mn = 0.05
                at = {r[1]: r[2] for r in rows}
                w.writerow([box, n, f"{low:.6g}", f"{high:.6g}", f"{math.sqrt(low * high):.6g}",
                            f"{at[low]:.6g}", f"{at[0.05]:.6g}", f"{seconds:.1f}"])
                print(f"box {box}: Mn_c of N = 6 in [{low:.4g}, {high:.4g}] ({seconds:.0f} s)",
                      flush=True)
        return

    sizes = [4, 6, 8, 10, 14, 20]
    with futures.ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(critical, sizes))
    with open(os.path.join(out, "particles_critical.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["particles", "follows_up_to", "slips_from", "critical_mason_number", "run_time_s"])
        for n, low, high, seconds, _ in results:
            w.writerow([n, f"{low:.6g}", f"{high:.6g}", f"{math.sqrt(low * high):.6g}", f"{seconds:.1f}"])
            print(f"N = {n}: Mn_c in [{low:.4g}, {high:.4g}] ({seconds:.0f} s)", flush=True)
    with open(os.path.join(out, "particles_lag.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["particles", "mason_number", "lag_angle", "largest_lag_angle", "clusters_end",
                    "follows"])
        for *_, rows in results:
            for r in sorted(rows, key=lambda r: r[1]):
                w.writerow([r[0], f"{r[1]:.6g}", "" if r[2] is None else f"{r[2]:.6g}",
                            "" if r[3] is None else f"{r[3]:.6g}",
                            "" if r[4] is None else int(r[4]), int(r[5])])


if __name__ == "__main__":
    main()
