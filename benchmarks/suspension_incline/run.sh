#!/usr/bin/env bash
# The suspension on an incline predicted with the calibrated mu(J) (issue
# 13, doc/coupling.md, "Prediction: a sediment on an incline"):
# 1. the particles: prm/sdpd_suspension_incline.prm (3D frictional spheres
#    three times as dense as the fluid, settled on a rough base under clear
#    fluid, g = 0.05 at 30 degrees), placements (seeds) 1 and 2, one after
#    the other on 2 threads each; with REUSE=1 a seed whose summary.json
#    exists is kept;
# 2. the continuum: prm/calibrated_suspension_incline.prm with the law of
#    prm/calibrated/suspension_pressure_3d.prm, its base pressure the
#    spheres' buoyant weight per unit area from the particles' inventory
#    (the integral of their solid-fraction profile, mean of the seeds), on
#    42, 84 and 168 cells, and on 84 with the base plane at y = 5 instead of
#    the rough base's tops at 6 (how much the choice of the no-slip plane
#    weighs);
# 3. profiles.csv, prediction.csv and incline.png (plot.py, copied to
#    doc/figures/suspension_incline.png).
# STAGES (default "1 2 3") runs a part, keeping the others' results.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
stages=${STAGES:-1 2 3}
seeds=${SEEDS:-1 2}
mkdir -p "$out"
has() { [[ " $stages " == *" $1 "* ]]; }

if has 1; then
  for seed in $seeds; do
    if [ "${REUSE:-0}" = 1 ] && [ -f "$out/seed_$seed/summary.json" ]; then
      continue
    fi
    rm -rf "$out/seed_$seed"
    cat > "$out/seed_$seed.prm" <<PRM
include $top/prm/sdpd_suspension_incline.prm
subsection particles
  set seed    = $seed
  set threads = 2
end
subsection output
  set directory = $out/seed_$seed
end
PRM
    "$exe" "$out/seed_$seed.prm" > "$out/seed_$seed.log"
  done
fi

if has 2; then
  rm -rf "$out/continuum"
  # the buoyant weight per unit area: (rho_p/rho_f - 1) rho_f |g_y| times
  # the spheres' volume per unit area, the sum of the solid-fraction profile
  # over its bins (one lattice spacing each); the density ratio and g_y are
  # read from each run's parameters_used.prm
  base_pressure=$("$python" - "$out" $seeds <<'PY'
import csv, re, sys
out, seeds = sys.argv[1], sys.argv[2:]
def entry(text, name):
    return float(re.search(r"set " + name + r"\s*=\s*([^#\s]+)", text).group(1))
total = 0.
for seed in seeds:
    used = open(f"{out}/seed_{seed}/parameters_used.prm").read()
    weight = (entry(used, "rigid body density") - 1.) * entry(used, "density") * abs(entry(used, "body force y"))
    rows = [r for r in csv.reader(open(f"{out}/seed_{seed}/profile.csv")) if not r[0].startswith('#')]
    column = rows[0].index('solid_fraction')
    total += weight * sum(float(r[column]) for r in rows[1:]) / len(seeds)
print(repr(total))
PY
)
  echo "base pressure from the particles' inventory: $base_pressure"
  continuum() { # name base cells
    scene "$1" "$top/prm/calibrated_suspension_incline.prm" "$out/continuum" \
      "subsection geometry" "  set generator arguments = 1,$3 : 0,$2 : 0.5,48 : true" "end" \
      "subsection boundary conditions" "  set pressure level = $base_pressure" "end" \
      "subsection loads" "  set function constants = g=0.05, theta=0.5235987755982988, base_pressure=$base_pressure" "end" \
      "subsection output" "  set profile = 0.25,$2 : 0.25,48 : 169" "end" > /dev/null
  }
  for cells in 42 84 168; do
    continuum "cells_$cells" 6 "$cells"
  done
  continuum base_5 5 86
fi

if has 3; then
  "$python" "$here/plot.py" "$out" "$here" $seeds
  cp "$here/incline.png" "$top/doc/figures/suspension_incline.png"
fi
