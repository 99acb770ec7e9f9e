#!/usr/bin/env bash
# Suspensions in a shear-thinning matrix (doc/sdpd.md, Shear-thinning
# matrix): the 2D suspension of prm/sdpd_suspension_shear_2d.prm (disks of
# radius 3, lubrication with the matrix at the gap's shear rate,
# frictional contacts) without noise, at shear rate 0.1, in a Carreau
# matrix (eta0 = 5, n = 0.4, eta_inf = 0) of time constants lambda = 3, 10,
# 30 and 100 (Carreau numbers lambda gamma_dot = 0.3 to 10) and in the
# Newtonian matrix, at solid fractions 0 (the matrix alone), 0.2, 0.3 and
# 0.4; strain 10, sampled from strain 2 (8 blocks). The Carreau number is
# varied through lambda at one shear rate, so the particle Reynolds number
# rho gamma_dot a^2 / eta0 = 0.18 stays the same.
# Writes thinning.csv and thinning.png here (and the figure into
# doc/figures/). Usage: bash benchmarks/sdpd_shear_thinning/run.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
echo "solid_fraction,time_constant,carreau_number,viscosity_ratio,viscosity_ratio_error,lubrication_part,contact_part,matrix_ratio_at_rate,fluid_shear_rate_over_imposed,fluid_viscosity_over_eta0,run_time_s" > "$here/thinning.csv"
for phi in 0 0.2 0.3 0.4; do
  for lambda in 0 3 10 30 100; do
    name=phi${phi}_lambda${lambda}
    if [ "$lambda" = 0 ]; then model=newtonian; tc=1; else model=carreau; tc=$lambda; fi
    cat > "$work/$name.prm" <<PRM
include $top/prm/sdpd_suspension_shear_2d.prm
subsection particles
  set temperature         = 0
  set rigid body fraction = $phi
end
subsection matrix
  set viscosity model          = $model
  set time constant            = $tc
  set exponent                 = 0.4
  set infinite-shear viscosity = 0
end
subsection output
  set directory = $work/$name
end
PRM
    "$exe" "$work/$name.prm"
    python3 - "$work/$name/summary.json" "$phi" "$lambda" >> "$here/thinning.csv" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["measures"]
phi, lam = float(sys.argv[2]), float(sys.argv[3])
g = lambda k, default=0.0: m.get(k, default)
print(f"{phi:g},{lam:g},{lam * 0.1:g},{m['shear_viscosity_ratio']:.6g},{g('shear_viscosity_ratio_block_error'):.3g},"
      f"{g('lubrication_viscosity_ratio'):.4g},{g('contact_viscosity_ratio'):.4g},"
      f"{g('matrix_viscosity_ratio_at_shear_rate', 1.0):.6g},{g('mean_local_shear_rate', 0.1) / 0.1:.4g},"
      f"{g('mean_local_viscosity', 5.0) / 5.0:.4g},{m['run_time_s']:.1f}")
PY
    tail -1 "$here/thinning.csv"
  done
done
"$python" "$here/plot.py" "$here" "$top/doc/figures/sdpd_shear_thinning.png"
