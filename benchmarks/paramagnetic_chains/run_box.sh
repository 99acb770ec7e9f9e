#!/usr/bin/env bash
# Box-size dependence of the 2D SDPD lag (doc/sdpd.md, Paramagnetic
# bodies): the chain of four disks of prm/sdpd_magnetic_chain.prm at Mn =
# 0.4 (B0 = 1.897, w = 0.02; it follows the field) in periodic boxes of 50,
# 70, 100 and 140 spacings, half a turn each, one thread. Writes box.csv
# here: box, particles, the lag over the last three quarters with its
# block error, the angle at the centre, run time.
# Usage: bash benchmarks/paramagnetic_chains/run_box.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
echo "box,particles,mason_number,lag_angle,lag_angle_error,centre_angle,run_time_s" > "$here/box.csv"
for box in 50 70 100 140; do
  bodies=$(python3 -c "h = $box / 2; print('; '.join(f'{h - 9.3 + 6.2 * k:.4f}, {h:.1f}, 3' for k in range(4)))")
  cat > "$work/box$box.prm" <<PRM
include $top/prm/sdpd_magnetic_chain.prm
subsection particles
  set box          = $box, $box
  set rigid bodies = $bodies
  set threads      = 1
end
subsection magnetic
  set field = 1.897367
end
subsection output
  set directory = $work/box$box
end
PRM
  "$exe" "$work/box$box.prm"
  python3 - "$work/box$box/summary.json" "$box" >> "$here/box.csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
m = s["measures"]
print(f"{sys.argv[2]},{s['n_particles']},{m['mason_number']:.4g},{m['lag_angle']:.5g},{m['lag_angle_error']:.2g},"
      f"{m['centre_angle']:.5g},{m['run_time_s']:.1f}")
PY
  tail -1 "$here/box.csv"
done
