#!/usr/bin/env bash
# The mu(J) calibration of a dense suspension at imposed particle pressure
# (issue 13, doc/coupling.md): prm/calibrate_suspension_pressure.prm (the 3D
# frictional spheres of prm/sdpd_suspension_pressure_rough.prm sheared
# between rough permeable planes at Pi = 0.6 to 19.2, one placement each,
# the full mu_1, mu_2, J_0 contact friction fitted) on 2 ranks with one
# thread per state (the four states of Pi = 0.6 to 4.8 took 5242 s, those of
# 9.6 and 19.2 627 and 425 s on one rank; CALIBRATION_RESUME=1 reuses
# the states of results/pressure). Its calibrated.prm
# becomes prm/calibrated/suspension_pressure_3d.prm, its calibration.csv
# pressure.csv beside this script, its calibration.png
# doc/figures/suspension_pressure_calibration.png, and pressure_plot.py
# draws both mu(J) calibrations (imposed pressure and imposed fraction,
# friction.csv) against Boyer et al. 2011 (pressure.png, also
# doc/figures/suspension_pressure_friction.png).
set -e
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
mkdir -p "$out"
# CALIBRATION_RESUME=1 keeps the states of an earlier run (the ones whose
# imposed Pi and seed match are read back, the others run)
[ -n "${CALIBRATION_RESUME:-}" ] || rm -rf "$out/pressure"
# one thread per state: the two ranks run two states side by side
cat > "$out/pressure_particles.prm" <<PRM
include $top/prm/sdpd_suspension_pressure_rough.prm
subsection particles
  set threads = 1
end
PRM
start=$(date +%s)
calibration_job pressure calibrate_suspension_pressure.prm viscous_couette.prm "$out" \
  $'subsection calibration\n  set particle scene = '"$out"$'/pressure_particles.prm\nend'
echo "wall time: $(( $(date +%s) - start )) s" | tee "$out/pressure_wall_time.txt"
sed -e 's|^#   calibration file: .*|#   calibration file: prm/calibrate_suspension_pressure.prm (benchmarks/suspension_calibration/pressure.sh, '"$(date +%F)"')|' \
    -e 's|^\(#   particle scene:   \).*\(pressure_particles.prm\)|\1prm/sdpd_suspension_pressure_rough.prm with one thread|' \
  "$out/pressure/calibrated.prm" > "$top/prm/calibrated/suspension_pressure_3d.prm"
cp "$out/pressure/calibration.csv" "$here/pressure.csv"
cp "$out/pressure/calibration.png" "$top/doc/figures/suspension_pressure_calibration.png"
"$python" "$here/pressure_plot.py"
