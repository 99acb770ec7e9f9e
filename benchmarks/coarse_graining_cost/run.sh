#!/usr/bin/env bash
# The cost of coarse-graining a calibration's SDPD states through the
# homogenization interface (doc/coupling.md, The states through the
# homogenization interface): the short eta_r(phi) job of
# tests/calibration/calibrate_suspension_short.prm (three 2D suspension
# boxes at phi = 0.1, 0.3, 0.45) with every sample coarse-grained
# (coarse-graining interval = 1) and with none (0), one process each, one
# after the other, on the binary MICROPOLAR (default build/micropolar) and,
# if MICROPOLAR_BEFORE names one, on that binary too (the line kernel by
# 6-point Gauss quadrature on three parts per piece, before commit aa2e10e,
# against its closed form). Writes cost.csv (wall and user CPU seconds;
# the coarse-graining's cost is the difference of the two intervals) and
# cost.png beside this script. About 8 minutes with both binaries.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
echo "binary,coarse_graining_interval,wall_s,user_s" > "$here/cost.csv"
for label in after before; do
  if [ "$label" = after ]; then binary=$exe; else binary=${MICROPOLAR_BEFORE:-}; fi
  [ -n "$binary" ] || continue
  for interval in 1 0; do
    cat > "$work/job_$interval.prm" <<PRM
include $top/tests/calibration/calibrate_suspension_short.prm
subsection calibration
  set particle scene  = $top/tests/calibration/suspension_shear_short.prm
  set continuum scene = $top/prm/suspension_couette.prm
  set coarse-graining interval = $interval
end
subsection output
  set directory = $work/out_${label}_$interval
  set progress  = false
end
PRM
    start=$(date +%s.%N)
    /usr/bin/time -f "%U" -o "$work/user.txt" "$binary" "$work/job_$interval.prm" > "$work/log_${label}_$interval.txt" 2>&1
    end=$(date +%s.%N)
    echo "$label,$interval,$("$python" -c "print(round($end - $start, 2))"),$(cat "$work/user.txt")" >> "$here/cost.csv"
  done
done
"$python" "$here/plot.py"
