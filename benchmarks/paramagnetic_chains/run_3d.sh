#!/usr/bin/env bash
# A chain of three spheres in 3D SDPD in a rotating field (sdpd_chain_3d.prm:
# radius 3, eta = 1, Mn = 0.1, half a turn) against the rigid chain of the
# same beads in a Stokes fluid, free draining and with Rotne-Prager-Yamakawa
# interactions (the bead module's rigid-chain estimate at the SDPD chain's
# spacing; doc/sdpd.md, Paramagnetic beads in a Stokes fluid). Appends a
# row to sdpd_chain_3d.csv here: box, lag with its block error, sin 2 alpha
# and the two estimates, run time.
# Usage: bash benchmarks/paramagnetic_chains/run_3d.sh [EXE] [BOX] [OUTPUT]
# (BOX: the periodic box's side, 32 by default; OUTPUT: the folder of a
# finished SDPD run of that box to compare instead of running it, about 30
# min on one core)
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
box=${2:-32}
work_dir
out=${3:-}
if [ -z "$out" ]; then
  out=$work/sdpd
  half=$(python3 -c "print($box / 2)")
  cat > "$work/sdpd.prm" <<PRM
include $here/sdpd_chain_3d.prm
subsection particles
  set box          = $box, $box, $box
  set rigid bodies = $(python3 -c "print(f'{$half - 6.2}, $half, $half, 3; $half, $half, $half, 3; {$half + 6.2}, $half, $half, 3')")
end
subsection output
  set directory = $out
end
PRM
  "$exe" "$work/sdpd.prm"
fi
# the rigid chain of three beads of radius 3 at the same Mason number
for mobility in "free draining" "rotne prager"; do
  cat > "$work/rigid.prm" <<PRM
include $here/../../prm/beads_chain_rotating.prm
subsection beads
  set count  = 3
  set radius = 3
end
subsection fluid
  set mobility = $mobility
end
subsection contact
  set stiffness = 1000
end
subsection magnetic
  set field             = 3.795
  set angular frequency = 0.02
end
subsection time stepping
  set time step = 0.01
  set steps     = 2
end
subsection sampling
  set start    = 0
  set interval = 1
end
subsection output
  set directory         = $work/rigid_${mobility// /_}
  set snapshot interval = 0
end
PRM
  "$exe" "$work/rigid.prm" > /dev/null
done
[ -f "$here/sdpd_chain_3d.csv" ] || echo "box,mason_number,lag_angle,lag_angle_error,centre_angle,sin_twice_lag,rigid_spacing,free_draining_sin_twice_lag,rotne_prager_sin_twice_lag,run_time_s" > "$here/sdpd_chain_3d.csv"
python3 - "$out/summary.json" "$work" "$box" >> "$here/sdpd_chain_3d.csv" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))["measures"]
work, box = sys.argv[2], sys.argv[3]
# the rigid chains at the spacing 2a = 6 (the SDPD spheres touch: smallest gap -0.015)
fd = json.load(open(f"{work}/rigid_free_draining/summary.json"))["measures"]
rp = json.load(open(f"{work}/rigid_rotne_prager/summary.json"))["measures"]
print(f"{box},{m['mason_number']:.5g},{m['lag_angle']:.5g},{m['lag_angle_error']:.2g},{m['centre_angle']:.5g},"
      f"{math.sin(2 * m['lag_angle']):.5g},{fd['rigid_chain_spacing']:.5g},{fd['free_draining_sin_twice_lag']:.5g},"
      f"{rp['rotne_prager_sin_twice_lag']:.5g},{m['run_time_s']:.0f}")
PY
tail -1 "$here/sdpd_chain_3d.csv"
