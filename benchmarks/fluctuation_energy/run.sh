#!/usr/bin/env bash
# The fluctuation-energy equation (model.md 4.6, 4.7): error against wall
# time. Writes beside this script:
#   layer.csv        steady conduction layer: degree 1..3, refinements 0..5
#                    (error, unknowns, wall time, linear solver)
#   relaxation.csv   relaxation at rate lambda: BDF1/BDF2, dt halved 6 times
#   stiffness.csv    lambda dt from 1e-2 to 1e8: steps, cuts, deviation from
#                    local equilibrium
# and work_precision.png (plot.py), also copied to doc/figures.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
layer=$top/prm/fluctuation_energy_layer.prm
relaxation=$top/prm/fluctuation_energy_relaxation.prm

for solver in direct fgmres; do
  for degree in 1 2 3; do
    for r in 0 1 2 3 4 5; do
      scene layer_${solver}_q${degree}_r$r "$layer" "$out/layer" \
        "subsection fluctuation energy" "  set degree = $degree" "end" \
        "subsection geometry" "  set global refinements = $r" "end" \
        "subsection linear solver" "  set type = $solver" "  set tolerance = 1e-12" "end" > /dev/null
    done
  done
done
for scheme in bdf1 bdf2; do
  for k in 0 1 2 3 4 5 6; do
    dt=$("$python" -c "print(0.2 / 2**$k)")
    scene relaxation_${scheme}_$k "$relaxation" "$out/relaxation" \
      "subsection time stepping" "  set scheme = $scheme" "  set time step = $dt" "end" > /dev/null
  done
done
for lambda_dt in 1e-2 1 1e2 1e4 1e6 1e8; do
  lambda=$("$python" -c "print($lambda_dt / 0.05)")
  scene stiff_$lambda_dt "$relaxation" "$out/stiffness" \
    "subsection fluctuation energy" "  set relaxation rate = $lambda" "end" \
    "subsection loads" "  set function constants = gamma=10, a=0.1, Te=1, e0=0.1, lambda=$lambda" "end" \
    "subsection time stepping" "  set end time = 0.5" "end" > /dev/null
done
"$python" "$here/collect.py" "$out" "$here"
"$python" "$here/plot.py" "$here"
cp "$here/work_precision.png" "$top/doc/figures/fluctuation_energy_work_precision.png"
