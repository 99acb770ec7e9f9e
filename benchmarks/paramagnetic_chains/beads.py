"""Paramagnetic beads in a rotating field, Stokesian dynamics (doc/sdpd.md,
Paramagnetic beads in a Stokes fluid): the critical Mason number of chains
of N = 2 to 20 beads (bisection), the lag in the rigid-rod regime against
the rigid chain's, and the fragments of a chain of 40 beads against Mn
(N* ~ Mn^(-1/2)); free draining and with the Rotne-Prager-Yamakawa
hydrodynamic interactions. Beads of radius 1 in the plane z = 0 (3D
hydrodynamics), eta = 1, B0 = 1, contacts of stiffness 50, dt = 0.09.
Usage: python3 beads.py EXE OUTDIR WORKDIR"""
import json, math, os, subprocess, sys, time

exe, out, work = sys.argv[1], sys.argv[2], sys.argv[3]
base = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "prm",
                    "beads_chain_rotating.prm")
MOBILITIES = {"free draining": "free_draining", "rotne prager": "rotne_prager"}


def run(n, mason, mobility, turns, name, sample_from=0.75):
    w = mason / 72.0
    steps = int(math.ceil(turns * 2 * math.pi / w / 0.09))
    prm = f"""include {base}
subsection beads
  set count = {n}
end
subsection fluid
  set mobility = {mobility}
end
subsection magnetic
  set angular frequency = {w:.12g}
end
subsection time stepping
  set steps = {steps}
end
subsection sampling
  set start    = {int(steps * sample_from)}
  set interval = {max(1, steps // 2000)}
end
subsection output
  set directory         = {work}/{name}
  set snapshot interval = 0
end
"""
    path = f"{work}/{name}.prm"
    open(path, "w").write(prm)
    subprocess.run([exe, path], check=True, stdout=subprocess.DEVNULL)
    return json.load(open(f"{work}/{name}/summary.json"))["measures"]


# 1. the critical Mason number: bisection (in log Mn) between a Mn at which
# the chain follows the field for two turns (whole, steady lag below 45
# degrees) and one at which it does not
rows = []
for mobility, key in MOBILITIES.items():
    for n in [2, 3, 4, 5, 6, 8, 10, 12, 16, 20]:
        start = time.time()
        probe = run(n, 1e-3, mobility, 0.01, "probe")
        rigid = probe[f"{key}_critical_mason_number"]  # at the bond length of 1e-3
        low, high = 0.3 * rigid, 3.0 * rigid
        assert run(n, low, mobility, 2, "b")["follows_field"] == 1.0
        assert run(n, high, mobility, 2, "b")["follows_field"] == 0.0
        for _ in range(8):
            mid = math.sqrt(low * high)
            if run(n, mid, mobility, 2, "b")["follows_field"] == 1.0:
                low = mid
            else:
                high = mid
        # the rigid-rod regime: the lag at a tenth of the rigid critical Mn
        small = run(n, 0.1 * rigid, mobility, 0.5, "s", 0.5)
        ratio = small["sin_twice_lag"] / small[f"{key}_sin_twice_lag"]
        larger = run(n, 0.3 * rigid, mobility, 0.5, "s", 0.5)
        ratio3 = larger["sin_twice_lag"] / larger[f"{key}_sin_twice_lag"]
        below = run(n, low, mobility, 2, "c")
        rows.append(dict(mobility=key, beads=n, rigid_critical_mason=rigid,
                         critical_mason_low=low, critical_mason_high=high,
                         lag_ratio_at_tenth=ratio, lag_ratio_at_three_tenths=ratio3,
                         lag_at_critical=below["lag_angle"],
                         centre_angle_at_critical=below["centre_angle"],
                         run_time_s=time.time() - start))
        print(rows[-1], flush=True)
with open(f"{out}/beads_critical.csv", "w") as f:
    f.write(",".join(rows[0].keys()) + "\n")
    for r in rows:
        f.write(",".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in r.values()) + "\n")

# 2. a chain of 40 beads breaks into fragments: the largest and the
# weight-average fragment after three turns, against Mn, and the bond order
# <cos 2 (theta_bond - theta_B)> at the end (near 1: chains along the
# field; near 0: clusters that no longer follow it)
frows = []
for mobility, key in MOBILITIES.items():
    for mason in [0.003, 0.006, 0.012, 0.025, 0.05, 0.1, 0.2, 0.4]:
        start = time.time()
        m = run(40, mason, mobility, 3, "f", 0.9)
        sizes = open(f"{work}/f/chain_lengths.csv").read().strip().split("\n")[-1].split(",")[1:]
        counts = [int(float(c)) for c in sizes]
        largest = max(k + 1 for k, c in enumerate(counts) if c > 0)
        frows.append(dict(mobility=key, mason_number=mason, largest_fragment=largest,
                          weight_average_fragment=m["weight_average_cluster_size_end"],
                          fragments=m["clusters_end"], bond_order_end=m["bond_order_end"],
                          run_time_s=time.time() - start))
        print(frows[-1], flush=True)
with open(f"{out}/beads_fragments.csv", "w") as f:
    f.write(",".join(frows[0].keys()) + "\n")
    for r in frows:
        f.write(",".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in r.values()) + "\n")
