#!/usr/bin/env bash
# The frictional chute (model.md 4.2), measured against its exact results
# and against run time. Writes beside this script:
#   critical_angle.csv   critical angle of the angle-of-repose job against mu
#   acceleration.csv     slab acceleration against theta (sheared start)
#   newton.csv           Newton iterations per step against delta and mesh
#   work_precision.csv   error of the slab acceleration and of the critical
#                        angle against wall time (mesh, degree, delta)
#   basal_profiles.csv   velocity and spin across the basal layer, two a
# and the PNG plots (plot.py), also copied to doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
flowing=$top/prm/chute_flowing.prm
slow=$top/prm/chute_slow.prm
repose=$top/prm/angle_of_repose.prm
frictional() { printf 'subsection material\n  set grain radius = %s\n  subsection frictional\n    set friction coefficient = %s\n    set delta = %s\n  end\nend\n' "$@"; }
angle() { printf 'subsection loads\n  set function constants = g=1, theta_deg=%s, pi=3.141592653589793\nend\n' "$1"; }
mesh() { printf 'subsection geometry\n  set global refinements = %s\nend\nsubsection discretization\n  set pressure degree = %s\nend\n' "$1" "$2"; }
# a run that stops on a numerical failure (exit 3) is recorded with its status
run() { scene "$@" > /dev/null || [ $? -eq 3 ]; }
steps() { printf 'subsection time stepping\n  set time step = %s\n  set end time = %s\nend\n' "$1" "$2"; }

# 1. critical angle against mu
for mu in 0.2 0.3 0.4 0.5 0.6 0.7 0.8 1.0 1.2 1.5 2.0; do
  run repose_mu$mu "$repose" "$out/repose" "$(frictional 0.01 $mu 1e-3)" \
    "subsection angle of repose" "  set sweep = 5 : 75 : 2" "  set tolerance = 0.01" "end"
done

# 2. slab acceleration against theta, sheared start
for offset in 0.5 1 2 3 5 7 10; do
  th=$("$python" -c "import math; print(math.degrees(math.atan(0.7*3*math.sqrt(10)/10)) + $offset)")
  run accel_$offset "$flowing" "$out/accel" "$(angle $th)"
done

# 3. Newton iterations per step against delta and mesh: the sheared flowing
#    layer (bdf2, dt 0.05), the same layer released from rest (a plug whose
#    shear rate is of order delta) and the creeping layer from rest (bdf1,
#    dt 0.5)
for r in 0 1 2 3; do
  for d in 1e-2 1e-3 1e-4 1e-5 1e-6; do
    run flow_r${r}_d$d "$flowing" "$out/newton" "$(frictional 0.01 0.7 $d)" "$(mesh $r 1)"
    run plug_r${r}_d$d "$flowing" "$out/newton" "$(frictional 0.01 0.7 $d)" "$(mesh $r 1)" \
      "subsection initial state" "  set velocity = 0; 0" "  set spin = 0" "end"
    run creep_r${r}_d$d "$slow" "$out/newton" "$(frictional 0.01 0.7 $d)" "$(mesh $r 1)"
  done
done

# 4. work-precision: slab acceleration (a/h = 0.0025, where the couple-stress
#    share is below 1e-5) over mesh x degree x delta, dt tied to delta;
#    critical angle over mesh x delta
for k in 1 2; do
  for r in 0 1 2 3; do
    for pair in "1e-2 0.1" "1e-3 0.05" "1e-4 0.025"; do
      set -- $pair
      run work_k${k}_r${r}_d$1 "$flowing" "$out/work" "$(frictional 0.0025 0.7 $1)" \
        "$(mesh $r $k)" "$(steps $2 1)"
    done
  done
done
for r in 0 1 2; do
  for d in 1e-2 1e-3 1e-4; do
    run repose_r${r}_d$d "$repose" "$out/repose_work" "$(frictional 0.01 0.7 $d)" "$(mesh $r 1)" \
      "subsection angle of repose" "  set sweep = 30 : 37 : 1" "  set tolerance = 0.005" "end"
  done
done

# 5. basal profiles for two grain radii (creep at 30 deg, 64 cells)
for a in 0.01 0.02; do
  run basal_a$a "$slow" "$out/basal" "$(frictional $a 0.7 1e-3)" "$(angle 30)" "$(mesh 2 1)" \
    "$(steps 1 20)" "subsection output" "  set profile = 0.03125,0 : 0.03125,1 : 1001" "end"
done

"$python" "$here/collect.py" "$out" "$here"
"$python" "$here/plot.py" "$here" "$top/doc/figures"
echo "wrote the CSV and PNG files of $here and doc/figures"
