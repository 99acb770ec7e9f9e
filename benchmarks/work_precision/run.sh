#!/usr/bin/env bash
# Error against wall time: refinement x degree sweep of the micropolar
# Poiseuille flow and the 2D manufactured solution. Writes
# work_precision.csv and work_precision.png beside this script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
for k in 1 2 3; do
  cycles=$((7 - k))
  scene poiseuille_k$k "$top/prm/micropolar_poiseuille.prm" "$out" \
    "subsection discretization" "  set pressure degree = $k" "end" \
    "subsection verification" "  set convergence cycles = $cycles" "end"
  scene manufactured_k$k "$top/prm/manufactured_2d.prm" "$out" \
    "subsection discretization" "  set pressure degree = $k" "end" \
    "subsection verification" "  set convergence cycles = $cycles" "end"
done
"$python" "$here/../tables.py" "$out" > "$here/work_precision.csv"
"$python" "$here/plot.py" "$here/work_precision.csv" "$here/work_precision.png"
echo "wrote $here/work_precision.csv and work_precision.png"
