#!/usr/bin/env bash
# Paramagnetic beads in a rotating field by Stokesian dynamics (doc/sdpd.md,
# Paramagnetic beads in a Stokes fluid): the critical Mason number of
# chains of N = 2 to 20 beads by bisection, the lag in the rigid-rod regime
# against the rigid chain's, and the fragments of a 40-bead chain against
# Mn; free draining and with Rotne-Prager-Yamakawa hydrodynamic
# interactions (beads.py). Writes beads_critical.csv, beads_fragments.csv
# and beads.png here (the figure also into doc/figures/paramagnetic_beads.png).
# Usage: bash benchmarks/paramagnetic_chains/run_beads.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
"$python" "$here/beads.py" "$exe" "$here" "$work"
"$python" "$here/plot_beads.py" "$here" "$top/doc/figures/paramagnetic_beads.png"
