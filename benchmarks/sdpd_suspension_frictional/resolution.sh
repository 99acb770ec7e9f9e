#!/usr/bin/env bash
# The dense suspension of prm/sdpd_suspension_frictional.prm at twice the
# resolution: spheres of radius 6 lattice spacings in a 36^3 box (46,656
# particles) at phi = 0.4, with the particle Reynolds number (eta 20), the
# Mach number (sound speed 20), the contact time (k_n 8e4 for 8 times the
# mass: 51 steps per contact at dt 0.005) and the gap bounds over the
# radius (minimum gap 0.02) of the radius-3 scene; strain 15 sampled from
# strain 3. dt 0.005 is below the viscous limit 0.019: dt 0.01 blew up
# at step 40 (a particle moving more than a cut-off per step). Writes
# resolution.csv beside this script (one row: the run's eta_r, N1, N2,
# particle pressure, J, mu with block errors). Took 116 min here on 2
# threads, beside other runs.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
mkdir -p "$out"
cat > "$out/resolution.prm" <<PRM
include $top/prm/sdpd_suspension_frictional.prm
subsection particles
  set box = 36, 36, 36
  set rigid body radius = 6
  set rigid body fraction = 0.4
  set viscosity = 20
  set sound speed = 20
end
subsection lubrication
  set minimum gap = 0.02
end
subsection contact
  set normal stiffness = 8e4
end
subsection time stepping
  set time step = 0.005
  set steps = 30000
end
subsection sampling
  set start = 6000
  set interval = 20
end
subsection output
  set directory = $out/resolution
end
PRM
[ -z "${ONLY_CSV:-}" ] && "$exe" "$out/resolution.prm" > "$out/resolution.log"
"$python" - "$out/resolution/summary.json" "$here/resolution.csv" <<'PY'
import csv, json, sys
m = json.load(open(sys.argv[1]))["measures"]
names = ["solid_fraction", "shear_viscosity_ratio", "shear_viscosity_ratio_block_error",
         "first_normal_stress_difference", "first_normal_stress_difference_block_error",
         "second_normal_stress_difference", "second_normal_stress_difference_block_error",
         "contact_viscosity_ratio", "lubrication_viscosity_ratio", "particle_pressure",
         "particle_pressure_block_error", "viscous_number", "viscous_number_block_error",
         "macroscopic_friction", "macroscopic_friction_block_error", "contacts_per_body",
         "largest_overlap_over_run", "run_time_s"]
with open(sys.argv[2], "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["rigid_body_radius"] + names)
    w.writerow([6] + [m[k] for k in names])
PY
