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
