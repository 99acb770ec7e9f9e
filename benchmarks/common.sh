# Shared helpers of the benchmark scripts (sourced).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
exe=${MICROPOLAR:-$top/build/micropolar}
if [ ! -x "$exe" ]; then
  echo "build micropolar first (scripts/setup.sh run), or set MICROPOLAR=path" >&2
  exit 2
fi
# Debian's python3 (python3-matplotlib), not a python3 earlier on PATH
python=/usr/bin/python3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# work_dir: a fresh temporary folder in $work, removed when the script exits
work_dir() {
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
}

# scene NAME BASE_PRM OUTPUT_DIR [extra prm lines]: writes NAME.prm that
# includes BASE_PRM and overrides entries, then runs it.
scene() {
  local name=$1 base=$2 out=$3
  shift 3
  mkdir -p "$out"
  {
    echo "include $base"
    printf '%s\n' "$@"
    printf 'subsection output\n  set directory = %s\n  set vtu = false\n  set progress = false\nend\n' "$out/$name"
  } > "$out/$name.prm"
  "$exe" "$out/$name.prm"
}

# calibration_job NAME FILE CONTINUUM OUTPUT_DIR [extra prm lines]: runs the
# calibration prm/FILE on 2 ranks into OUTPUT_DIR/NAME, its particle scene
# (the file's own) and the continuum scene prm/CONTINUUM given by absolute
# path; the log in OUTPUT_DIR/NAME.log. With CALIBRATION_RESUME=1 in the
# environment the job continues from the states in OUTPUT_DIR/NAME.
calibration_job() {
  local name=$1 file=$2 continuum=$3 out=$4
  cat > "$out/$name.prm" <<PRM
include $top/prm/$file
subsection calibration
  set particle scene  = $top/prm/$(grep "particle scene" "$top/prm/$file" | sed 's/.*= *//')
  set continuum scene = $top/prm/$continuum
end
subsection output
  set directory = $out/$name
end
${5:-}
PRM
  # CALIBRATION_RESUME=1: continue the job in OUTPUT_DIR/NAME (its states done are read back)
  mpirun -np 2 "$exe" ${CALIBRATION_RESUME:+--resume} "$out/$name.prm" > "$out/$name.log"
}

# tutorial_source STEP: the path of deal.II's tutorial STEP.cc of the
# installed version (libdeal.ii-doc is installed first if it is missing).
tutorial_source() {
  local file=/usr/share/doc/libdeal.ii-doc/examples/$1/$1.cc
  if [ ! -f "$file" ]; then
    { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libdeal.ii-doc; } >&2
  fi
  echo "$file"
}

# build_tutorial STEP DIR: builds the (patched) DIR/STEP.cc in DIR/build,
# Release, with a minimal CMakeLists.txt.
build_tutorial() {
  local step=$1 dir=$2
  cat > "$dir/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.13.4)
find_package(deal.II 9.4 REQUIRED)
deal_ii_initialize_cached_variables()
project(${step//-/} CXX)
add_executable($step $step.cc)
deal_ii_setup_target($step)
CMAKE
  cmake -S "$dir" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$dir/build" -j 2 > /dev/null
}

# sdpd_scene NAME OUTPUT_DIR DIM BOX CUTOFF STEPS THREADS [entries of
# 'particles']: prm/sdpd_equilibrium.prm with these entries, sampled once at
# the end of STEPS steps, run into OUTPUT_DIR/NAME (its log hidden).
sdpd_scene() {
  local name=$1 out=$2 dim=$3 box=$4 cutoff=$5 steps=$6 threads=$7
  shift 7
  {
    echo "include $top/prm/sdpd_equilibrium.prm"
    echo "set dimension = $dim"
    printf 'subsection particles\n  set box = %s\n  set cutoff = %s\n  set threads = %s\n' \
      "$box" "$cutoff" "$threads"
    for entry in "$@"; do echo "  $entry"; done
    echo "end"
    printf 'subsection time stepping\n  set steps = %s\nend\n' "$steps"
    printf 'subsection sampling\n  set start = 0\n  set interval = %s\nend\n' "$steps"
    printf 'subsection output\n  set directory = %s\n  set progress = false\nend\n' "$out/$name"
  } > "$out/$name.prm"
  "$exe" "$out/$name.prm" > /dev/null
}
