#!/usr/bin/env bash
# The executable on bad input: exit code 2, a message that names the
# parameter or file, and no output folder created. Usage: bad_input.sh EXE SRC
set -u
exe=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passed=0

scene() { # name extra-lines
  cat > "$work/$1.prm" <<PRM
include $src/prm/micropolar_poiseuille.prm
subsection output
  set directory = $work/out_$1
end
$2
PRM
}

expect_failure() { # name expected-code pattern
  local out code
  out=$("$exe" "$work/$1.prm" 2>&1)
  code=$?
  if [ "$code" -ne "$2" ]; then
    echo "FAIL $1: exit code $code, expected $2: $out"; failures=$((failures + 1)); return
  fi
  if ! grep -q -- "$3" <<<"$out"; then
    echo "FAIL $1: message does not contain '$3': $out"; failures=$((failures + 1)); return
  fi
  if [ -e "$work/out_$1" ]; then
    echo "FAIL $1: output folder was created"; failures=$((failures + 1)); return
  fi
  echo "ok   $1: $out"
  passed=$((passed + 1))
}

scene unknown_parameter $'subsection material\n  set grain radiuss = 1\nend'
expect_failure unknown_parameter 2 "grain radiuss"
scene negative_radius $'subsection material\n  set grain radius = -0.1\nend'
expect_failure negative_radius 2 "material/grain radius"
scene zero_degree $'subsection discretization\n  set pressure degree = 0\nend'
expect_failure zero_degree 2 "discretization/pressure degree"
scene unknown_law $'subsection material\n  set law = bingham\nend'
expect_failure unknown_law 2 "allowed: newtonian"
scene collisional_without_density $'subsection material\n  set law = collisional\nend'
expect_failure collisional_without_density 2 "momentum balance of the fast regime"
scene unknown_boundary $'subsection boundary conditions\n  set spin = 2: glued\nend'
expect_failure unknown_boundary 2 "no-spin, prescribed, exact, couple-traction-free"
scene missing_mesh $'subsection geometry\n  set mesh source = gmsh\n  set mesh file = missing.msh\nend'
expect_failure missing_mesh 2 "missing.msh"
printf '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n' > "$work/broken.msh"
scene broken_mesh $'subsection geometry\n  set mesh source = gmsh\n  set mesh file = broken.msh\nend'
expect_failure broken_mesh 2 "broken.msh"

out=$("$exe" "$work/no_such_file.prm" 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "no_such_file.prm" <<<"$out"; then passed=$((passed + 1)); echo "ok   missing_file: $out"
else failures=$((failures + 1)); echo "FAIL missing_file: $code $out"; fi

out=$("$exe" --help 2>&1); code=$?
if [ $code -eq 0 ] && grep -q "usage" <<<"$out"; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --help"; fi
out=$("$exe" --print-parameters 2>&1); code=$?
if [ $code -eq 0 ] && grep -q "grain radius" <<<"$out" && grep -q "set grain radius *= 0.1" <<<"$out"; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --print-parameters"; fi
out=$("$exe" --bogus 2>&1); code=$?
if [ $code -eq 2 ]; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --bogus: $code"; fi

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
