#!/usr/bin/env bash
# Particle-to-continuum calibration and prediction (issue 13):
# 1. the calibration jobs prm/calibrate_grains.prm (2D disks) and
#    prm/calibrate_chute_grains.prm (the spheres of prm/grains_chute.prm),
#    on 2 ranks; the second's calibrated.prm becomes
#    prm/calibrated/chute_grains.prm (with its provenance);
# 2. the particle chute prm/grains_chute.prm at 21, 24 and 27 deg;
# 3. the continuum prediction prm/calibrated_chute.prm at the same angles
#    (depth h = M / (rho_s phi(I_theta)) from the calibrated constants), and
#    at 24 deg on 24, 48, 96 and 192 cells (mesh convergence);
# 4. calibration.csv, prediction.csv, mesh.csv, perturbed.csv, and
#    calibration.png, prediction.png (plot.py, copied to doc/figures);
# 5. (before 4) the disturbed strip of perturbed_chute.prm;
# 6. prm/calibrate_grains.prm with the power form of phi(I)
#    (calibration/dilatancy form = power), calibration_2d_power;
# 7. (before 4) the prediction's standard error from the calibration: the
#    continuum chutes of stage 3 with the law displaced along the principal
#    axes of the friction constants' covariance (displaced_laws.py).
# STAGES (default "1 2 3 5 7 4") runs a part, keeping the others' results.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
stages=${STAGES:-1 2 3 5 7 4}
mkdir -p "$out"
has() { [[ " $stages " == *" $1 "* ]]; }

calibrate() { calibration_job "$1" "$2" inertial_couette.prm "$out" "${3:-}"; } # name file [extra lines]
if has 1; then
  rm -rf "$out/calibration_2d" "$out/calibration_chute_grains"
  calibrate calibration_2d calibrate_grains.prm
  calibrate calibration_chute_grains calibrate_chute_grains.prm
  sed -e 's|^#   calibration file: .*|#   calibration file: prm/calibrate_chute_grains.prm (benchmarks/calibration/run.sh, '"$(date +%F)"')|' \
    -e "s|$top/||g" \
    "$out/calibration_chute_grains/calibrated.prm" > "$top/prm/calibrated/chute_grains.prm"
fi

grain_chute() { # angle
  cat > "$out/grains_chute_$1.prm" <<PRM
include $top/prm/grains_chute.prm
subsection chute
  set angle = $1
end
subsection output
  set directory = $out/grains_chute_$1
  set progress = false
  set snapshot interval = 0
end
PRM
  "$exe" "$out/grains_chute_$1.prm" > "$out/grains_chute_$1.log"
}
if has 2; then
  rm -rf "$out"/grains_chute_*
  (grain_chute 21; grain_chute 24) &
  grain_chute 27
  wait
fi

continuum_chute() { # angle cells [law file] [folder] [name prefix]
  local depth width law=${3:-$top/prm/calibrated/chute_grains.prm}
  depth=$("$python" - "$law" "$1" <<'PY'
import math, re, sys
text = open(sys.argv[1]).read()
get = lambda key: float(re.search("set " + key + r"\s*=\s*(\S+)", text).group(1))
alpha = float((re.search(r"set dilatancy exponent\s*=\s*(\S+)", text) or [0, 1])[1])
mu_s, mu_2, I_0 = get("static friction"), get("limiting friction"), get("reference inertial number")
phi_max, phi_min = get("solid fraction at rest"), get("solid fraction at unit inertial number")
t = math.tan(float(sys.argv[2]) * math.pi / 180)
I = I_0 * (t - mu_s) / (mu_2 - t) if t > mu_s else 0.
phi = phi_max - (phi_max - phi_min) * min(I, 1.) ** alpha
# 1000 spheres of m = d^3, d uniform in 0.9..1.1 (<d^3> = 1.01), on 10 x 10
print("%.6f" % (1000 * 1.01 / 100 / (6 / math.pi * phi)))
PY
)
  width=$("$python" -c "print('%.8f' % ($depth / $2))")
  scene "${5:-}chute_$1_$2" "$top/prm/calibrated_chute.prm" "${4:-$out/continuum}" \
    "include $law" \
    "subsection geometry" "  set generator arguments = 1,$2 : 0,0 : $width,$depth : true" "end" \
    "subsection loads" "  set function constants = g=1, theta_deg=$1, pi=3.141592653589793, h=$depth" "end" \
    "subsection output" "  set profile = $("$python" -c "print($width / 2)"),0 : $("$python" -c "print($width / 2)"),$depth : 97" "end" \
    > /dev/null
}
if has 3; then
  rm -rf "$out/continuum"
  for angle in 21 24 27; do continuum_chute $angle 48; done
  for cells in 24 96 192; do continuum_chute 24 $cells; done
fi

# 5. the disturbed strip (perturbed_chute.prm) at 24 and 30 deg, with and
#    without the rotational coupling, on 16 x 8, 32 x 16 and 64 x 32 cells
perturbed() { # angle coupling nx ny
  local values
  values=$("$python" - "$top/prm/calibrated/chute_grains.prm" "$1" <<'PY'
import math, re, sys
text = open(sys.argv[1]).read()
get = lambda key: float(re.search("set " + key + r"\s*=\s*(\S+)", text).group(1))
alpha = float((re.search(r"set dilatancy exponent\s*=\s*(\S+)", text) or [0, 1])[1])
mu_s, mu_2, I_0 = get("static friction"), get("limiting friction"), get("reference inertial number")
phi_max, phi_min = get("solid fraction at rest"), get("solid fraction at unit inertial number")
theta = float(sys.argv[2]) * math.pi / 180
I = I_0 * (math.tan(theta) - mu_s) / (mu_2 - math.tan(theta))
phi = phi_max - (phi_max - phi_min) * I ** alpha
h = 1000 * 1.01 / 100 / (6 / math.pi * phi)
print("%.6f %.6f %.6f" % (h, 2 * h, 2. / 3. * I * math.sqrt(phi * math.cos(theta))))
PY
)
  read -r depth length speed <<< "$values"
  scene "a$1_c$2_$3x$4" "$here/perturbed_chute.prm" "$out/perturbed" \
    "subsection geometry" "  set generator arguments = $3,$4 : 0,0 : $length,$depth : true" "end" \
    "subsection loads" "  set function constants = g=1, theta_deg=$1, pi=3.141592653589793, h=$depth, L=$length, eps=1e-3, U=$speed" "end" \
    "subsection material" "  set rotational coupling factor = $2" "end" > /dev/null
}
if has 5; then
  rm -rf "$out/perturbed"
  for angle in 24 30; do
    for mesh in "16 8" "32 16" "64 32"; do
      perturbed $angle 1 $mesh &
      perturbed $angle 0 $mesh
      wait
    done
  done
fi

if has 6; then
  rm -rf "$out/calibration_2d_power"
  calibrate calibration_2d_power calibrate_grains.prm \
    $'subsection calibration\n  set dilatancy form = power\nend' 
  cp "$out/calibration_2d_power/calibration.csv" "$here/calibration_2d_power.csv"
fi

# 7. the prediction's uncertainty from the calibration: the continuum chute
#    at each angle with the law displaced by one standard deviation along
#    each principal axis of the covariance of mu_s, mu_2, I_0
#    (displaced_laws.py; plot.py combines them by the delta method)
if has 7; then
  rm -rf "$out/uncertainty"
  "$python" "$here/displaced_laws.py" "$out/calibration_chute_grains/summary.json" \
    "$top/prm/calibrated/chute_grains.prm" "$out/uncertainty/laws"
  for angle in 21 24 27; do
    for law in "$out"/uncertainty/laws/law_*_plus.prm; do
      continuum_chute $angle 48 "$law" "$out/uncertainty" "$(basename "$law" .prm)_" &
      continuum_chute $angle 48 "${law/plus/minus}" "$out/uncertainty" "$(basename "${law/plus/minus}" .prm)_"
      wait
    done
  done
fi

if has 4; then
  "$python" "$here/plot.py" "$out" "$here"
  cp "$here/calibration.png" "$top/doc/figures/calibration.png"
  cp "$here/prediction.png" "$top/doc/figures/calibrated_chute.png"
fi
