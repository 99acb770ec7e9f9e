#!/usr/bin/env bash
# Chains of paramagnetic single SDPD particles in a rotating field (doc/sdpd.md,
# Paramagnetic single particles): the critical Mason number of chains of N =
# 4 to 20 particles by bisection, and their lag below it (particles.py).
# Writes particles_critical.csv, particles_lag.csv and particles.png here
# (the figure also into doc/figures/paramagnetic_particles.png). About 8
# minutes on two cores; the box series (particles_box.csv) and the 3D chain
# (particles_3d.csv) about 15 more.
# Usage: bash benchmarks/paramagnetic_chains/run_particles.sh [EXE]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
exe=${1:-$src/build/micropolar}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/particles.py" "$exe" "$here" "$work"
/usr/bin/python3 "$here/plot_particles.py" "$here" "$src/doc/figures/paramagnetic_particles.png"
# the chain of six in 2D boxes of 24 to 64 spacings, and in 3D cubes of 14 and 20
/usr/bin/python3 "$here/particles.py" "$exe" "$here" "$work" box
/usr/bin/python3 "$here/particles_3d.py" "$exe" "$here" "$work"
