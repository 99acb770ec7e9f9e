#!/usr/bin/env bash
# Non-isothermal SDPD: error against run time (doc/sdpd_thermal.md).
# - the decay rate of a temperature mode against the heat equation's, for
#   box lengths (wavelengths) 32, 64, 128 and 256 spacings (k h = 0.59 ..
#   0.074), each one e-fold of the mode;
# - steady conduction between walls (prm/sdpd_thermal_conduction.prm):
#   the profile against the linear one.
# Writes mode.csv, conduction_profile.csv and sdpd_thermal.png here (and
# the figure into doc/figures/). Usage: bash benchmarks/sdpd_thermal/run.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
echo "length,k_h,particles,steps,decay_rate,expected_rate,relative_error,run_time_s" > "$here/mode.csv"
for length in 32 64 128 256; do
  # one e-fold: t = C d L^2 / (4 pi^2 kappa) with C = 10, kappa = 40, d ~ 1
  steps=$(python3 -c "import math; print(int(round(10 * $length**2 / (4 * math.pi**2 * 40) / 0.02)))")
  cat > "$work/mode_$length.prm" <<PRM
include $top/prm/sdpd_thermal_mode.prm
subsection particles
  set box = $length, 10
end
subsection time stepping
  set steps = $steps
end
subsection output
  set directory = $work/mode_$length
end
PRM
  "$exe" "$work/mode_$length.prm"
  python3 - "$work/mode_$length/summary.json" "$length" "$steps" >> "$here/mode.csv" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))["measures"]
length, steps = float(sys.argv[2]), int(sys.argv[3])
print(f"{length:g},{2 * math.pi / length * 3:.4f},{int(length * 10)},{steps},{m['mode_decay_rate']:.8g},"
      f"{m['expected_mode_decay_rate']:.8g},{m['mode_decay_rate_relative_error']:.4e},{m['run_time_s']:.3f}")
PY
done
cat > "$work/conduction.prm" <<PRM
include $top/prm/sdpd_thermal_conduction.prm
subsection output
  set directory = $work/conduction
end
PRM
"$exe" "$work/conduction.prm"
cp "$work/conduction/profile.csv" "$here/conduction_profile.csv"
python3 - "$work/conduction/summary.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["measures"]
print(f"conduction: kappa {m['measured_conductivity']:.6g} (error {m['conductivity_relative_error']:.3e}), "
      f"run time {m['run_time_s']:.2f} s")
PY
cat "$here/mode.csv"
"$python" "$here/plot.py" "$here" "$top/doc/figures/sdpd_thermal.png"
