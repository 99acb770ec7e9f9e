#!/usr/bin/env bash
# The relative viscosity and the normal stress differences of the 3D
# suspension of prm/sdpd_suspension_frictional.prm against the solid
# fraction: spheres of radius 3 spacings at nominal fractions 0.1 to 0.5
# with frictional contacts (mu_p = 0.5), with frictionless contacts
# (mu_p = 0) at 0.3 to 0.5, without contacts (lubrication only, the
# model before contacts) at 0.3 and 0.4, and at 0.4 with 4 and 16 times
# the contact stiffness. Each run is the scene's (strain
# 15, sampled from strain 3, errors from 8 block means); one placement
# per fraction (seed 1). Writes rheology.csv beside this script and
# rheology.png (plot.py), also copied to doc/figures. Its runs took 96
# minutes here on 2 cores, beside other work (wall_time_s in the CSV).
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
[ -z "${ONLY_CSV:-}" ] && rm -rf "$out"
mkdir -p "$out"
run() { # label fraction friction contacts [extra prm lines]
  local name="$1_phi$2"
  cat > "$out/$name.prm" <<PRM
include $top/prm/sdpd_suspension_frictional.prm
subsection particles
  set rigid body fraction = $2
end
subsection contact
  set enabled  = $4
  set friction = $3
end
subsection output
  set directory = $out/$name
  set progress = false
end
${5:-}
PRM
  "$exe" "$out/$name.prm" > "$out/$name.log" || echo "$name failed (see $out/$name.log)"
}
# ONLY_CSV=1 rebuilds the CSV and the figure from the results in place
if [ -z "${ONLY_CSV:-}" ]; then
  for phi in 0.1 0.2 0.3 0.4 0.5; do run frictional $phi 0.5 true; done
  for phi in 0.3 0.4 0.5; do run frictionless $phi 0 true; done
  for phi in 0.3 0.4; do run lubrication_only $phi 0.5 false; done
  # 4 and 16 times the stiffness at 0.4 (the step divided and the damping
  # multiplied by the square root of the factor: the same restitution, 12
  # steps per contact): the rheology must not depend on k_n once it is
  # stiff enough
  run stiffer 0.4 0.5 true $'subsection contact\n  set normal stiffness = 4e4\n  set normal damping = 20\nend\nsubsection time stepping\n  set time step = 0.01\n  set steps = 15000\nend\nsubsection sampling\n  set start = 3000\n  set interval = 10\nend'
  run stiffest 0.4 0.5 true $'subsection contact\n  set normal stiffness = 1.6e5\n  set normal damping = 40\nend\nsubsection time stepping\n  set time step = 0.005\n  set steps = 30000\nend\nsubsection sampling\n  set start = 6000\n  set interval = 20\nend'
fi
"$python" - "$out" "$here" <<'PY'
import csv, glob, json, os, sys
results, here = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(results, "*", "summary.json"))):
    label, phi = os.path.basename(os.path.dirname(path)).rsplit("_phi", 1)
    s = json.load(open(path))
    if s.get("status") != "success":
        continue
    m = s["measures"]
    rows.append([label, float(phi), m["solid_fraction"], m["shear_viscosity_ratio"],
                 m["shear_viscosity_ratio_block_error"],
                 m["first_normal_stress_difference"],
                 m["first_normal_stress_difference_block_error"],
                 m["second_normal_stress_difference"],
                 m["second_normal_stress_difference_block_error"],
                 m["lubrication_viscosity_ratio"], m.get("contact_viscosity_ratio", 0.),
                 m.get("contacts_per_body", 0.), m.get("sliding_contact_fraction", 0.),
                 m.get("largest_overlap_over_run", 0.), m["smallest_gap"],
                 m["mean_body_spin_over_half_vorticity"], m["steps"], s["wall_time_s"]])
rows.sort(key=lambda r: (r[0], r[1]))
with open(os.path.join(here, "rheology.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["case", "nominal_fraction", "solid_fraction", "relative_viscosity",
                "relative_viscosity_error", "first_normal_stress_difference",
                "first_normal_stress_difference_error", "second_normal_stress_difference",
                "second_normal_stress_difference_error", "lubrication_viscosity_ratio",
                "contact_viscosity_ratio", "contacts_per_body", "sliding_contact_fraction",
                "largest_overlap", "smallest_gap", "body_spin_over_half_vorticity", "steps",
                "wall_time_s"])
    w.writerows(rows)
PY
"$python" "$here/plot.py" "$here"
cp "$here/rheology.png" "$top/doc/figures/sdpd_suspension_rheology.png"
