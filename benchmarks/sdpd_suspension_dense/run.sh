#!/usr/bin/env bash
# The dense suspension of disks (prm/sdpd_suspension_dense.prm, phi = 0.40)
# with the lubrication correction off and on at cut-off gaps 1 (the scene),
# 2 and 3: relative viscosity, normal stress difference, smallest gap,
# overlapping steps, mean body spin and run time, two cases at a time on
# one thread each. Writes dense.csv and dense.png (the final particles of
# the scene coloured by body, and eta_r against the cut-off) beside this
# script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
case_prm() { # name enabled cutoff
  cat > "$out/$1.prm" <<PRM
include $top/prm/sdpd_suspension_dense.prm
subsection particles
  set threads = 1
end
subsection lubrication
  set enabled    = $2
  set cutoff gap = $3
end
subsection output
  set directory         = $out/$1
  set snapshot interval = 10000
end
PRM
}
case_prm off false 1
case_prm on_1 true 1
case_prm on_2 true 2
case_prm on_3 true 3
"$exe" "$out/off.prm" & "$exe" "$out/on_1.prm"; wait
"$exe" "$out/on_2.prm" & "$exe" "$out/on_3.prm"; wait
"$python" - "$out" "$here/dense.csv" <<'PY'
import json, pathlib, sys
rows = []
for name in ["off", "on_1", "on_2", "on_3"]:
    d = json.loads((pathlib.Path(sys.argv[1]) / name / "summary.json").read_text())
    m = d["measures"]
    eta_gamma = m["shear_viscosity"] / m["shear_viscosity_ratio"] * m["shear_rate"]  # input eta
    rows.append((name, m["solid_fraction"], m["shear_viscosity_ratio"],
                 m["first_normal_stress_difference"] / eta_gamma, m["smallest_gap"],
                 m["overlapping_steps"], m["mean_body_spin_over_half_vorticity"], m["run_time_s"]))
with open(sys.argv[2], "w") as f:
    f.write("case,solid_fraction,relative_viscosity,n1_over_eta_shear_rate,smallest_gap,"
            "overlapping_steps,mean_body_spin_over_half_vorticity,run_time_s\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
PY
"$python" "$here/plot.py" "$out/on_1/particles_0000.vtu" "$here/dense.csv" "$here/dense.png"
cat "$here/dense.csv"
