#!/usr/bin/env bash
# Paramagnetic beads in a rotating field by Stokesian dynamics (doc/sdpd.md,
# Paramagnetic beads in a Stokes fluid): the critical Mason number of
# chains of N = 2 to 20 beads by bisection, the lag in the rigid-rod regime
# against the rigid chain's, and the fragments of a 40-bead chain against
# Mn; free draining and with Rotne-Prager-Yamakawa hydrodynamic
# interactions (beads.py). Writes beads_critical.csv, beads_fragments.csv
# and beads.png here (the figure also into doc/figures/paramagnetic_beads.png).
# Usage: bash benchmarks/paramagnetic_chains/run_beads.sh [EXE]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
exe=${1:-$src/build/micropolar}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/beads.py" "$exe" "$here" "$work"
/usr/bin/python3 "$here/plot_beads.py" "$here" "$src/doc/figures/paramagnetic_beads.png"
