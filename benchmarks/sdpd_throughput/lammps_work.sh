#!/usr/bin/env bash
# SDPD throughput of this module and of LAMMPS side by side, on identical
# work, in one sitting: a 3D periodic box, simple cubic lattice of spacing
# 1, mass 1, thermal velocities at k_B T = 1, Lucy kernel of support h = 2
# and h = 3, Tait equation of state (exponent 7, c0 10, rho0 1), eta 1, dt
# 0.01, skin 0.3, 22^3, 46^3 and 100^3 particles, the same steps, one core
# each. LAMMPS runs sdpd/taitwater/isothermal with fix sph. Every case
# REPEATS times (default 3), the codes interleaved, the fastest of each
# kept (this VM's speed drifts by up to 2x between runs). Writes
# lammps_work.csv, lammps_work_runs.csv and lammps_work.png beside this
# script (about 30 minutes, plus about 15 for LAMMPS's build the first time).
#
# Debian's lammps binary package is built without the DPD-SMOOTH package
# of sdpd/taitwater/isothermal, so LAMMPS is built here from Debian's own
# source package of that binary (apt-get source lammps, the same version
# 20220106), serial, Release (-O3, as this module's particle library), with
# the packages SPH and DPD-SMOOTH only, into build/lammps_sdpd (LAMMPS_SDPD
# names another binary). apt-get source needs the archive's source index:
# a deb-src entry is added for it when apt has none.
#
# --tables-only: lammps_work.png from the lammps_work.csv already there.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
lmp=${LAMMPS_SDPD:-$top/build/lammps_sdpd/lmp}

build_lammps_sdpd() {
  local dir=$top/build/lammps_sdpd
  mkdir -p "$dir"
  if ! (cd "$dir" && apt-get source --download-only lammps > /dev/null 2>&1); then
    if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d; then
      cat > /etc/apt/sources.list.d/debian-sources.sources <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
    fi
    apt-get update > /dev/null
    (cd "$dir" && apt-get source --download-only lammps > /dev/null)
  fi
  rm -rf "$dir/source" && mkdir -p "$dir/source"
  tar xJf "$dir"/lammps_*.orig.tar.xz -C "$dir/source" --strip-components=1
  cmake -S "$dir/source/cmake" -B "$dir/cmake_build" -DCMAKE_BUILD_TYPE=Release \
    -DBUILD_MPI=no -DBUILD_OMP=no -DPKG_SPH=on -DPKG_DPD-SMOOTH=on -DWITH_JPEG=no \
    -DWITH_PNG=no -DWITH_FFMPEG=no -DWITH_GZIP=no -DFFT=KISS > "$dir/cmake.log"
  cmake --build "$dir/cmake_build" -j 2 > "$dir/build.log"
  cp "$dir/cmake_build/lmp" "$lmp"
}

if [ "${1:-}" != "--tables-only" ]; then
  if [ ! -x "$lmp" ]; then
    echo "building LAMMPS with DPD-SMOOTH from Debian's source package into $top/build/lammps_sdpd" >&2
    build_lammps_sdpd
  fi
  "$lmp" -h | grep -q "sdpd/taitwater/isothermal" || {
    echo "$lmp has no pair style sdpd/taitwater/isothermal" >&2
    exit 2
  }
  out=$here/results_lammps_work
  rm -rf "$out"
  mkdir -p "$out"
  "$python" "$here/lammps_work.py" "$exe" "$lmp" "$top" "$out" "$here"
fi
"$python" - "$here/lammps_work.csv" "$here/lammps_work.png" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
for h, colour in (("2", "C0"), ("3", "C1")):
    for code, style in (("micropolar", "o-"), ("lammps", "s--")):
        sel = sorted((r for r in rows if r["h"] == h and r["code"] == code), key=lambda r: int(r["particles"]))
        n = [int(r["particles"]) for r in sel]
        label = ("this module" if code == "micropolar" else "LAMMPS sdpd/taitwater/isothermal") + \
            f", h = {h} ({float(sel[0]['neighbours']):.0f} " + \
            ("neighbours within h)" if code == "micropolar" else "listed within h + skin)")
        ax.loglog(n, [float(r["particle_steps_per_second"]) for r in sel], style, color=colour, label=label)
        bx.loglog(n, [float(r["peak_memory_mb"]) for r in sel], style, color=colour, label=label)
ax.set_xlabel("particles")
ax.set_ylabel("particle-steps per second, one core")
ax.set_ylim(3e4, 2e6)
ax.legend(fontsize=7, loc="upper left")
ax.grid(alpha=0.3, which="both")
bx.set_xlabel("particles")
bx.set_ylabel("peak resident memory [MB]")
bx.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
PY
echo "wrote $here/lammps_work.csv and lammps_work.png"
