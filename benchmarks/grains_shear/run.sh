#!/usr/bin/env bash
# The rheology of the dry-grain simple shear (prm/grains_shear.prm and
# grains_shear_3d.prm) against the inertial number: I = 0.02 to 0.4 at the
# stiffness level k_n/(p d) = 1e4, and I = 0.1 at 1e5 (the stiffer contacts
# with the time step over sqrt(10) and the damping times sqrt(10): the same
# restitution). Each run shears to the same strain (12), sampled over the
# second half. Writes rheology.csv beside this script and rheology.png
# (plot.py), also copied to doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
# DIMENSIONS="3" reruns only the 3D cases and keeps the others
dimensions=${DIMENSIONS:-2 3}
[ -z "${DIMENSIONS:-}" ] && rm -rf "$out"
mkdir -p "$out"
run() { # dim I stiffness
  local dim=$1 I=$2 k=$3 base=grains_shear.prm
  [ "$dim" = 3 ] && base=grains_shear_3d.prm
  local scale dt damping steps
  scale=$("$python" -c "print(($k / 1e4) ** 0.5)")
  dt=$("$python" -c "print((3e-4 if $dim == 2 else 2e-4) / $scale)")
  damping=$("$python" -c "print((20 if $dim == 2 else 30) * $scale)")
  # strain 12 = gamma_dot t = I (p/rho_s)^(1/2)/d steps dt, d = p = rho_s = 1
  steps=$("$python" -c "print(int(round(12 / ($I * $dt))))")
  local name="d${dim}_I${I}_k$k"
  cat > "$out/$name.prm" <<PRM
include $top/prm/$base
subsection shear
  set inertial number = $I
end
subsection contact
  set normal stiffness = $k
  set normal damping = $damping
end
subsection time stepping
  set time step = $dt
  set steps = $steps
end
subsection sampling
  set start = $((steps / 2))
  set interval = $((steps / 4000))
end
subsection output
  set directory = $out/$name
  set snapshot interval = 0
  set progress = false
end
PRM
  "$exe" "$out/$name.prm" > /dev/null
}
for dim in $dimensions; do
  for I in 0.02 0.05 0.1 0.2 0.4; do run $dim $I 10000; done
  run $dim 0.1 100000
done
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    name = os.path.basename(os.path.dirname(path))
    dim, I, k = name.split("_")
    s = json.load(open(path))
    m = s["measures"]
    rows.append([int(dim[1:]), float(I[1:]), float(k[1:]), s["n_grains"],
                 m["inertial_number"], m["stress_ratio"], m["stress_ratio_standard_error"],
                 m["solid_fraction"], m["solid_fraction_standard_error"],
                 m["spin_over_half_vorticity"], m["spin_over_half_vorticity_standard_error"],
                 m["granular_temperature"], m["coordination_number"],
                 m["first_normal_stress_difference"],
                 m.get("second_normal_stress_difference", 0.),
                 m["largest_overlap_over_run"], m["steps"], s["wall_time_s"]])
rows.sort(key=lambda r: (r[0], r[2], r[1]))
with open(os.path.join(here, "rheology.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["dimension", "inertial_number_imposed", "stiffness_level", "grains",
                "inertial_number", "stress_ratio", "stress_ratio_standard_error",
                "solid_fraction", "solid_fraction_standard_error", "spin_over_half_vorticity",
                "spin_over_half_vorticity_standard_error", "granular_temperature",
                "coordination_number", "first_normal_stress_difference",
                "second_normal_stress_difference", "largest_overlap", "steps", "wall_time_s"])
    w.writerows(rows)
PY
"$python" "$here/plot.py" "$here"
cp "$here/rheology.png" "$top/doc/figures/grains_rheology.png"
