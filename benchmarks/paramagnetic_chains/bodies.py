"""Long chains of paramagnetic rigid bodies in a rotating field (doc/sdpd.md,
Paramagnetic bodies): for N = 3 to 20 touching disks of radius 3 in a 2D
SDPD fluid (prm/sdpd_magnetic_chain.prm: eta = 1, no noise, lubrication and
contacts without friction), centres 6.2 apart along x, the field turning at
w = 0.02 for half a turn, the critical Mason number Mn_c by bisection in
log Mn (B0 = sqrt(72 eta w / Mn)), with the criterion of particles.py: a chain
follows when it is whole at the end and its largest lag over the second
quarter turn stays below 45 degrees. The box is the chain's length L =
6.2 (N - 1) + 6 plus 36 spacings (six radii between the chain's ends and
its images when it lies along x). Runs two scenes at a time, one thread
each; the longest chains first.

With a fourth argument 'viscous': the bisection for N = 6, 10 and 20 at
eta = 10 (B0 scaled to keep Mn), a tenth of the chains' Reynolds number
(bodies_viscous.csv, bodies_viscous_lag.csv).

With a fourth argument 'breakup': the chain of 14 at the smallest Mn
that it does not follow (from bodies_critical.csv), sampled from the
start: its chains.csv as bodies_breakup.csv.

With a fourth argument 'box': the chain of ten at the two Mason numbers
that bracket its Mn_c (from bodies_critical.csv) in boxes of L + 36, 2 L
and 2.5 L, to show that the breakdown is not the box's.

Writes bodies_critical.csv and bodies_lag.csv (or bodies_box.csv) into
OUTDIR. Usage: python3 bodies.py EXE OUTDIR WORKDIR [viscous | breakup | box]"""
import concurrent.futures as futures
import csv, functools, math, os, shutil, sys

from particles import STEPS, W, critical, follows, run_half_turn

exe, out, work = sys.argv[1], sys.argv[2], sys.argv[3]
base = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "prm",
                    "sdpd_magnetic_chain.prm")
RADIUS, PITCH = 3.0, 6.2


def chain_length(n):
    return PITCH * (n - 1) + 2 * RADIUS


def default_box(n):
    return int(math.ceil(chain_length(n))) + 36


def reynolds_number(n, viscosity):
    """The chain's Reynolds number w L^2 / (2 nu): its tip speed w L / 2 times L over nu."""
    return W * chain_length(n) ** 2 / (2 * viscosity)


def run_bodies(n, mason, name, box=None, viscosity=1.0, start=STEPS // 2):
    """One half turn of a chain of n disks at Mn in a square box, in a fluid
    of this viscosity (eta, and nu: the density is 1), sampled from step
    start (by default over the second quarter turn)."""
    box = box or default_box(n)
    x0 = 0.5 * box - 0.5 * PITCH * (n - 1)
    bodies = "; ".join(f"{x0 + PITCH * k:.4f}, {0.5 * box:.4f}, {RADIUS:g}" for k in range(n))
    field = math.sqrt(72.0 * viscosity * W / mason)
    return run_half_turn(base, f"""subsection particles
  set box          = {box}, {box}
  set rigid bodies = {bodies}
  set threads      = 1
  set viscosity    = {viscosity:g}
end
subsection magnetic
  set field = {field:.12g}
end
""", name, start)


def lag_row(n, box, mason, m, seconds=None):
    """n, box, Mn, follows, lag, its error, largest lag, centre angle, clusters, first break."""
    value = lambda key, fmt=".6g": "" if m is None or key not in m else format(m[key], fmt)
    row = [n, box, f"{mason:.6g}", int(follows(m)), value("lag_angle"), value("lag_angle_error", ".3g"),
           value("largest_lag_angle"), value("centre_angle"), value("clusters_end", ".0f"),
           value("first_break_time", ".4g")]
    return row + ([f"{seconds:.1f}"] if seconds is not None else [])


LAG_HEADER = ["bodies", "box", "mason_number", "follows", "lag_angle", "lag_angle_error",
              "largest_lag_angle", "centre_angle", "clusters_end", "first_break_time"]


def box_case(args):
    n, box, mason = args
    m, seconds = run_bodies(n, mason, f"n{n}_box{box}_mn{mason:.5g}", box)
    return lag_row(n, box, mason, m, seconds)


CRITICAL_HEADER = ["bodies", "box", "particles", "viscosity", "reynolds_number", "follows_up_to",
                   "slips_from", "critical_mason_number", "run_time_s"]


def write_bisection(results, viscosity, critical_name, lag_name):
    """The brackets of Mn_c (critical_name) and every run's lag (lag_name) in OUTDIR."""
    with open(os.path.join(out, critical_name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CRITICAL_HEADER)
        for n, low, high, seconds, _ in sorted(results):
            box = default_box(n)
            w.writerow([n, box, box * box, f"{viscosity:g}", f"{reynolds_number(n, viscosity):.4g}",
                        f"{low:.6g}", f"{high:.6g}", f"{math.sqrt(low * high):.6g}", f"{seconds:.1f}"])
            print(f"eta = {viscosity:g}, N = {n}: Mn_c in [{low:.4g}, {high:.4g}] ({seconds:.0f} s)",
                  flush=True)
    with open(os.path.join(out, lag_name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(LAG_HEADER)
        for n, *_, rows in sorted(results):
            for r in sorted(rows, key=lambda r: r[1]):
                w.writerow(lag_row(n, default_box(n), r[1], r[6]))


def main():
    if len(sys.argv) > 4 and sys.argv[4] == "breakup":
        # the chain of 14 just above its Mn_c, sampled from the start
        n = 14
        row = next(r for r in csv.DictReader(open(os.path.join(out, "bodies_critical.csv")))
                   if int(r["bodies"]) == n)
        mason = float(row["slips_from"])
        m, seconds = run_bodies(n, mason, "breakup", start=0)
        shutil.copy(os.path.join(work, "breakup", "chains.csv"), os.path.join(out, "bodies_breakup.csv"))
        print(f"N = {n}, Mn = {mason:.6g}: first break at t = {m['first_break_time']:g}, largest "
              f"centre angle {m['largest_centre_angle']:.4g} rad ({seconds:.0f} s)", flush=True)
        return
    if len(sys.argv) > 4 and sys.argv[4] == "viscous":
        # the same bisection at eta = 10: the chains' Reynolds number a tenth
        sizes = [20, 10, 6]
        with futures.ProcessPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(functools.partial(
                critical, runner=functools.partial(run_bodies, viscosity=10.0), steps=5,
                strict=False), sizes))
        write_bisection(results, 10.0, "bodies_viscous.csv", "bodies_viscous_lag.csv")
        return
    if len(sys.argv) > 4 and sys.argv[4] == "box":
        n = 10
        row = next(r for r in csv.DictReader(open(os.path.join(out, "bodies_critical.csv")))
                   if int(r["bodies"]) == n)
        length = chain_length(n)
        boxes = [default_box(n), int(math.ceil(2 * length)), int(math.ceil(2.5 * length))]
        cases = [(n, box, float(row[key])) for box in boxes for key in ("follows_up_to", "slips_from")]
        with futures.ProcessPoolExecutor(max_workers=2) as pool:
            rows = list(pool.map(box_case, sorted(cases, key=lambda c: -c[1])))
        with open(os.path.join(out, "bodies_box.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(LAG_HEADER + ["run_time_s"])
            for r in sorted(rows, key=lambda r: (r[1], float(r[2]))):
                w.writerow(r)
                print(",".join(map(str, r)), flush=True)
        return

    sizes = [20, 14, 10, 6, 4, 3]
    with futures.ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(functools.partial(critical, runner=run_bodies, steps=5), sizes))
    write_bisection(results, 1.0, "bodies_critical.csv", "bodies_lag.csv")


if __name__ == "__main__":
    main()
