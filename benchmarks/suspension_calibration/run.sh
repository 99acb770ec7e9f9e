#!/usr/bin/env bash
# Particle-to-continuum calibration of a dense suspension and its
# prediction of a film on an incline (issue 13, doc/coupling.md):
# 1. the calibration job prm/calibrate_suspension.prm (2D frictional disks
#    with lubrication in SDPD, six solid fractions, four placements each)
#    on 2 ranks; its calibrated.prm becomes prm/calibrated/suspension_2d.prm;
# 2. the particle film: prm/sdpd_suspension_channel.prm (the channel of
#    width 2h whose lower half is the film), four placements on 2 ranks,
#    and the same channel without disks against the exact Poiseuille flow
#    (the check of the particles' channel itself);
# 3. the continuum prediction prm/calibrated_suspension_film.prm at the
#    particles' measured solid fraction, on 24, 48 and 96 cells;
# 4. calibration.csv, prediction.csv and the figures (plot.py, copied to
#    doc/figures).
# STAGES (default "1 2 3 4") runs a part, keeping the others' results.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
stages=${STAGES:-1 2 3 4}
mkdir -p "$out"
has() { [[ " $stages " == *" $1 "* ]]; }

if has 1; then
  rm -rf "$out/calibration"
  calibration_job calibration calibrate_suspension.prm suspension_couette.prm "$out"
  sed -e 's|^#   calibration file: .*|#   calibration file: prm/calibrate_suspension.prm (benchmarks/suspension_calibration/run.sh, '"$(date +%F)"')|' \
      -e 's|^\(#   particle scene:   \)'"$top"'/|\1|' \
    "$out/calibration/calibrated.prm" > "$top/prm/calibrated/suspension_2d.prm"
  cp "$out/calibration/calibration.csv" "$here/calibration.csv"
fi

channel() { # name fraction states
  cat > "$out/$1.prm" <<PRM
include $top/prm/sdpd_suspension_channel.prm
subsection particles
  set rigid body fraction = $2
  set states              = $3
  set threads             = 1
end
subsection output
  set directory = $out/$1
end
PRM
  mpirun -np 2 "$exe" "$out/$1.prm" > "$out/$1.log"
}
if has 2; then
  rm -rf "$out/channel" "$out/channel_fluid"
  channel channel 0.3 4
  channel channel_fluid 0 2
fi

if has 3; then
  rm -rf "$out/film"
  phi=$("$python" -c "import json; print(json.load(open('$out/channel/summary.json'))['measures']['solid_fraction'])")
  for cells in 24 48 96; do
    scene "film_$cells" "$top/prm/calibrated_suspension_film.prm" "$out/film" \
      "subsection geometry" "  set generator arguments = 1,$cells : 0,0 : 0.5,24 : true" "end" \
      "subsection material" "  subsection suspension" "    set solid fraction = $phi" "  end" "end" \
      "subsection output" "  set profile = 0.25,0 : 0.25,24 : 97" "end" > /dev/null
  done
fi

if has 4; then
  "$python" "$here/plot.py" "$out" "$here"
  cp "$here/suspension_calibration.png" "$top/doc/figures/suspension_calibration.png"
  cp "$here/suspension_film.png" "$top/doc/figures/suspension_film.png"
fi
