#!/usr/bin/env bash
# Long chains of paramagnetic rigid disks in 2D SDPD in a rotating field
# (doc/sdpd.md, Paramagnetic bodies): the critical Mason number of chains of
# N = 3 to 20 disks by bisection, and their lag below it (bodies.py); then
# the chain of ten at the two Mason numbers that bracket its Mn_c in three
# boxes, and the chain of 14 breaking. Writes bodies_critical.csv,
# bodies_lag.csv, bodies_box.csv, bodies_breakup.csv and
# bodies.png here (the figure also into doc/figures/paramagnetic_bodies.png).
# About 48 minutes on two cores for the bisection, 14 more for the boxes
# and 7 for the breakup.
# Usage: [VISCOUS=1] bash benchmarks/paramagnetic_chains/run_bodies.sh [EXE]
# the executable: the first argument, else $MICROPOLAR, else build/micropolar
MICROPOLAR=${1:-${MICROPOLAR:-}} source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
work_dir
cd "$here"
"$python" bodies.py "$exe" "$here" "$work"
"$python" bodies.py "$exe" "$here" "$work" box
# the chain of 14 breaking, sampled from the start (bodies_breakup.csv)
"$python" bodies.py "$exe" "$here" "$work" breakup
# with VISCOUS=1: N = 6, 10 and 20 again at eta = 10 (a tenth of the
# chains' Reynolds number; bodies_viscous.csv, about 55 minutes more)
if [ "${VISCOUS:-0}" = 1 ]; then "$python" bodies.py "$exe" "$here" "$work" viscous; fi
"$python" plot_bodies.py "$here" "$top/doc/figures/paramagnetic_bodies.png"
