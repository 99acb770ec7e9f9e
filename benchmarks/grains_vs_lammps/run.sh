#!/usr/bin/env bash
# The same grains run by this module and by LAMMPS (Debian's lammps
# package, pair style gran/hooke/history), one core each, in one sitting:
# a periodic chute at 24 deg of monodisperse spheres (d = 1, m = 1) on a
# rough base of frozen spheres, started from the same placement (this
# module writes it as initial_state.data and LAMMPS reads it): the linear
# spring-dashpot with history of model.md 7, k_n = 2e5 m g/d, gamma_n = 50
# sqrt(g/d), k_t = 2/7 k_n, gamma_t = gamma_n/2, mu_p = 0.5, the same flat
# frictional wall under the base, dt = 1e-4 sqrt(d/g), the same skin (0.2
# d, rebuilt when a grain has moved half of it), the same steps. Sizes:
# 20 layers of 10^2, 32^2 and 100^2 grains on the lattice start (2.0e3,
# 2.0e4, 2.0e5 grains, plus the base). Writes throughput.csv and
# throughput.png beside this script (plot.py), also copied to doc/figures.
# Every run is made REPEATS times (default 3), the codes interleaved, and
# the fastest of each is in throughput.csv (all of them in
# throughput_runs.csv). Takes about 17 minutes.
# INSTRUCTIONS=1 instead counts the instructions of both codes' time loops
# on the 2,064 grains under callgrind (valgrind), a figure the VM's drift in
# speed does not change, into instructions.csv (about 2 minutes).
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v lmp > /dev/null || { [ -n "${INSTRUCTIONS:-}" ] && ! command -v valgrind > /dev/null; }; then
  apt-get update > /dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends lammps valgrind > /dev/null
fi
out=$here/results
rm -rf "$out"
mkdir -p "$out"
exec "$python" "$here/run.py" "$exe" "$top" "$out" "$here"
