#!/usr/bin/env bash
# Chains of paramagnetic single SDPD particles in a rotating field (doc/sdpd.md,
# Paramagnetic single particles): the critical Mason number of chains of N =
# 4 to 20 particles by bisection, and their lag below it (particles.py).
# Writes particles_critical.csv, particles_lag.csv and particles.png here
# (the figure also into doc/figures/paramagnetic_particles.png). About 8
# minutes on two cores; the box series (particles_box.csv) and the 3D chain
# (particles_3d.csv) about 15 more.
# Usage: bash benchmarks/paramagnetic_chains/run_particles.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
"$python" "$here/particles.py" "$exe" "$here" "$work"
"$python" "$here/plot_particles.py" "$here" "$top/doc/figures/paramagnetic_particles.png"
# the chain of six in 2D boxes of 24 to 64 spacings, and in 3D cubes of 14 and 20
"$python" "$here/particles.py" "$exe" "$here" "$work" box
"$python" "$here/particles_3d.py" "$exe" "$here" "$work"
