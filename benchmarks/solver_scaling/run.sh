#!/usr/bin/env bash
# Solver cost against problem size: the steady 2D micropolar Newtonian
# problem (manufactured solution, Q2-Q2-Q1, spin on) from about 2e4 to
# 1.3e6 unknowns with FGMRES + block preconditioner (AMG on velocity-spin,
# viscosity-scaled pressure mass matrix). One process. Writes
# solver_scaling.csv and solver_scaling.png beside this script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
for r in ${REFINEMENTS:-3 4 5 6}; do
  scene size_r$r "$here/scaling.prm" "$out" \
    "subsection geometry" "  set global refinements = $r" "end"
done
"$python" "$here/../tables.py" "$out" > "$here/solver_scaling.csv"
"$python" "$here/plot.py" "$here/solver_scaling.csv" "$here/solver_scaling.png"
echo "wrote $here/solver_scaling.csv and solver_scaling.png"
