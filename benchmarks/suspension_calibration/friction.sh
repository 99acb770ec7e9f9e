#!/usr/bin/env bash
# The mu(J) calibration of a dense suspension (issue 13, doc/coupling.md):
# prm/calibrate_suspension_friction.prm (the 3D frictional spheres of
# prm/sdpd_suspension_frictional.prm at phi = 0.3 to 0.5, one placement
# each, imposed solid fraction) on 2 ranks with one thread per state. Its
# calibrated.prm becomes prm/calibrated/suspension_friction_3d.prm, its
# calibration.csv friction.csv beside this script, and calibration.png
# doc/figures/suspension_friction_calibration.png.
set -e
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
mkdir -p "$out"
rm -rf "$out/friction"
# one thread per state: the two ranks run two states side by side
cat > "$out/friction_particles.prm" <<PRM
include $top/prm/sdpd_suspension_frictional.prm
subsection particles
  set threads = 1
end
PRM
start=$(date +%s)
calibration_job friction calibrate_suspension_friction.prm viscous_couette.prm "$out" \
  $'subsection calibration\n  set particle scene = '"$out"$'/friction_particles.prm\nend'
echo "wall time: $(( $(date +%s) - start )) s" | tee "$out/friction_wall_time.txt"
sed -e 's|^#   calibration file: .*|#   calibration file: prm/calibrate_suspension_friction.prm (benchmarks/suspension_calibration/friction.sh, '"$(date +%F)"')|' \
    -e 's|^\(#   particle scene:   \).*\(friction_particles.prm\)|\1prm/sdpd_suspension_frictional.prm with one thread|' \
  "$out/friction/calibrated.prm" > "$top/prm/calibrated/suspension_friction_3d.prm"
cp "$out/friction/calibration.csv" "$here/friction.csv"
cp "$out/friction/calibration.png" "$top/doc/figures/suspension_friction_calibration.png"
"$python" "$here/friction_plot.py"
