#!/usr/bin/env bash
# Paramagnetic chains in a rotating field (doc/sdpd.md, Paramagnetic
# bodies): chains of N = 2, 3, 4 and 6 touching disks (radius 3, 2D
# SDPD, eta = 1, no noise, contacts without friction) in a field rotating
# at w = 0.02, its strength B0 set for Mason numbers Mn = 72 mu0 eta w /
# (Delta_chi B0)^2 = 0.1 to 12.8. Each run lasts half a turn of the field (t
# = 157) in a box twice the chain's length (its periodic images stay a
# chain length away). It reports whether the chain broke (a gap above the
# bond gap 0.5; a chain in more than one piece at the start or the end of
# the last quarter of the run has broken) and when, and the lag of the chain
# behind the field over that quarter; a chain follows the field if it
# stayed whole with a lag between 0 and 45 degrees (the rigid rod's
# largest). bodies.py bisects the critical Mason number of chains up to 20.
# The free-draining rigid chain (3D beads) predicts sin 2 alpha = Mn N (N^2
# - 1) / (6 S_N) and breakup above Mn_c = 6 S_N / (N (N^2 - 1)).
# Writes chains.csv and chains.png here (the figure also into doc/figures/).
# Usage: [THREADS=2] bash benchmarks/paramagnetic_chains/run.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
echo "beads,mason_number,field,broke,follows,first_break_time,clusters_start,clusters_end,lag_angle,lag_angle_error,largest_centre_angle,free_draining_sin_2alpha,free_draining_critical_mason,run_time_s" > "$here/chains.csv"
for n in 2 3 4 6; do
  for mn in 0.1 0.2 0.4 0.8 1.6 3.2 6.4 12.8; do
    read -r box bodies field sn <<< "$(python3 - "$n" "$mn" <<'PY'
import math, sys
n, mn = int(sys.argv[1]), float(sys.argv[2])
length = 6.2 * (n - 1) + 6
box = max(36, int(math.ceil(2 * length)))
x0 = 0.5 * box - 3.1 * (n - 1)
bodies = "; ".join(f"{x0 + 6.2 * k:.4f}, {0.5 * box:.1f}, 3" for k in range(n))
field = math.sqrt(72 * 1.0 * 0.02 / mn)
sn = sum((n - k) / k**3 for k in range(1, n))
print(box, bodies.replace(" ", "_"), f"{field:.6f}", f"{sn:.6f}")
PY
)"
    name=n${n}_mn${mn}
    cat > "$work/$name.prm" <<PRM
include $top/prm/sdpd_magnetic_chain.prm
subsection particles
  set box          = $box, $box
  set rigid bodies = ${bodies//_/ }
  set threads      = ${THREADS:-2}
end
subsection magnetic
  set field = $field
end
subsection time stepping
  set steps = 15700
end
subsection sampling
  set start    = 11775
  set interval = 50
end
subsection output
  set directory = $work/$name
end
PRM
    "$exe" "$work/$name.prm"
    python3 - "$work/$name/summary.json" "$n" "$mn" "$field" "$sn" >> "$here/chains.csv" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))["measures"]
n, mn, field, sn = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
# broken: in more than one piece at the start of the window (a break before
# it, which first_break_time does not see) or at its end
broke = m["clusters_start"] != 1 or m["clusters_end"] != 1
prediction = mn * n * (n * n - 1) / (6 * sn)
lag = m.get('lag_angle', float('nan'))
follows = (not broke) and 0 < lag < math.pi / 4
print(f"{n},{mn:g},{field:.6g},{int(broke)},{int(follows)},{m.get('first_break_time', -1):g},"
      f"{m['clusters_start']:g},{m['clusters_end']:g},{m.get('lag_angle', float('nan')):.6g},"
      f"{m.get('lag_angle_error', float('nan')):.3g},{m.get('largest_centre_angle', float('nan')):.5g},"
      f"{prediction:.5g},{6 * sn / (n * (n * n - 1)):.5g},{m['run_time_s']:.1f}")
PY
    tail -1 "$here/chains.csv"
  done
done
"$python" "$here/plot.py" "$here" "$top/doc/figures/paramagnetic_chains.png"
