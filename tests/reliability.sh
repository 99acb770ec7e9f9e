#!/usr/bin/env bash
# The reliability cases of the issue "nothing a user had is lost, no wrong
# result is reported as success": each ran silently wrong, crashed, hung or
# lost files before. Usage: reliability.sh EXE SRC [MPIRUN]
set -u
exe=$1
src=$2
mpirun=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
passed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failures=$((failures + 1)); }

continuum() { # name extra-lines: the slow chute with its output into out_NAME
  printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set directory = %s/out_%s\n  set progress = false\nend\n%b\n' \
    "$src" "$work" "$1" "$2" > "$1.prm"
}
particles() { # name extra-lines: a short SDPD box
  printf 'include %s/prm/sdpd_equilibrium.prm\nsubsection output\n  set directory = %s/out_%s\nend\nsubsection time stepping\n  set steps = 20\nend\nsubsection sampling\n  set start = 0\n  set interval = 5\nend\nsubsection particles\n  set threads = 1\nend\n%b\n' \
    "$src" "$work" "$1" "$2" > "$1.prm"
}
refused() { # name pattern: exit 2, the message has the pattern, no output folder
  local out code
  out=$(timeout 120 "$exe" "$1.prm" 2>&1)
  code=$?
  if [ $code -ne 2 ]; then bad "$1: exit $code, expected 2: $(tail -c 400 <<<"$out")"; return; fi
  if ! grep -q -- "$2" <<<"$out"; then bad "$1: message lacks '$2': $out"; return; fi
  if grep -q "Stacktrace" <<<"$out"; then bad "$1: stack trace in the message"; return; fi
  if [ -e "out_$1" ]; then bad "$1: output folder created"; return; fi
  ok "$1: $out"
}

# --- silent wrong results, now refused by name
sub() { printf 'subsection %s\n  set %s = %s\nend' "$1" "$2" "$3"; }
fric() { printf 'subsection material\n subsection frictional\n  set %s = %s\n end\nend' "$1" "$2"; }
for v in inf infinity 1e400 1,5 abc ''; do
  continuum "mu_$(echo "$v" | tr -c 'a-z0-9\n' '_')" "$(fric 'friction coefficient' "$v")"
  refused "mu_$(echo "$v" | tr -c 'a-z0-9\n' '_')" "material/frictional/friction coefficient"
done
continuum delta_inf "$(fric delta inf)"; refused delta_inf "material/frictional/delta"
continuum chi_min_inf "$(fric 'chi min' inf)"; refused chi_min_inf "material/frictional/chi min"
continuum chi_max_inf "$(fric 'chi max' inf)"; refused chi_max_inf "material/frictional/chi max"
particles box_overflow "$(sub particles box '65536, 65537')"; refused box_overflow "particles/max particles"
particles box_text "$(sub particles box '16abc, 16')"; refused box_text "particles/box"
particles sampling_long "$(sub sampling interval 100)"; refused sampling_long "sampling/interval"
particles body_larger_than_box "$(sub particles 'rigid bodies' '16, 16, 20')"
refused body_larger_than_box "particles/rigid bodies"
printf 'include %s/prm/sdpd_sphere_in_shear_3d.prm\nsubsection output\n  set directory = %s/out_body_3d\nend\nsubsection particles\n  set rigid bodies = 8, 8, 8, 9\nend\n' "$src" "$work" > body_3d.prm
refused body_3d "particles/rigid bodies"
particles body_crossing_wall "$(printf 'subsection particles\n  set walls = true\n  set rigid bodies = 16, 2, 4\nend')"
refused body_crossing_wall "clear of the walls"
continuum periodic_self "$(sub 'boundary conditions' periodic 0:0:x)"; refused periodic_self "two different boundary ids"
continuum periodic_unmatched "$(sub 'boundary conditions' periodic 0:1:y)"; refused periodic_unmatched "faces match one to one"
continuum constant_text "$(sub loads 'function constants' 'g=1, theta_deg=25deg, pi=3.141592653589793')"
refused constant_text "loads/function constants (theta_deg)"
continuum constant_nan "$(sub loads 'function constants' 'g=nan, theta_deg=25, pi=3.141592653589793')"
refused constant_nan "loads/function constants (g)"
continuum profile_text "$(sub output profile '0.03125,0 : 0.03125,1 : 41abc')"; refused profile_text "output/profile"
continuum profile_outside "$(sub output profile '5,0 : 5,1 : 41')"; refused profile_outside "points inside the mesh"
continuum profile_nan "$(sub output profile 'nan,0 : 0.03,1 : 41')"; refused profile_nan "output/profile"
continuum name_control "$(printf 'subsection scene\n  set name = a\001b\nend')"; refused name_control "scene/name"

particles particle_name_control "$(printf 'subsection scene\n  set name = a\001b\nend')"; refused particle_name_control "scene/name"
# a name that is not UTF-8 still gives a valid summary.json
particles name_latin1 "$(printf 'subsection scene\n  set name = caf\351\nend')"
"$exe" name_latin1.prm > /dev/null 2>&1; code=$?
if [ $code -eq 0 ] && python3 -c "import json,sys; json.load(open(sys.argv[1]))" out_name_latin1/summary.json; then ok "non-UTF-8 name: valid summary.json"
else bad "non-UTF-8 name: exit $code"; fi

# a convergence study outside the asymptotic range says so
printf 'include %s/prm/micropolar_poiseuille.prm\nsubsection output\n  set directory = %s/out_not_asymptotic\n  set progress = false\nend\nsubsection material\n  set grain radius = 1e3\nend\n' "$src" "$work" > not_asymptotic.prm
"$exe" not_asymptotic.prm > not_asymptotic.log 2>&1; code=$?
if grep -q "not in the asymptotic range" out_not_asymptotic/summary.json && grep -q "_in_asymptotic_range\": 0" out_not_asymptotic/summary.json; then ok "grain radius 1e3: not in the asymptotic range (exit $code)"
else bad "grain radius 1e3: exit $code $(grep -A3 warnings out_not_asymptotic/summary.json)"; fi

# ... and one in it does not, also where the exact field vanishes (the
# Poiseuille pressure, whose error is at round-off)
printf 'include %s/prm/micropolar_poiseuille.prm\nsubsection output\n  set directory = %s/out_asymptotic\n  set progress = false\nend\nsubsection verification\n  set convergence cycles = 4\nend\n' "$src" "$work" > asymptotic.prm
"$exe" asymptotic.prm > asymptotic.log 2>&1; code=$?
if [ $code -eq 0 ] && ! grep -q "asymptotic range" asymptotic.log && ! grep -q '_in_asymptotic_range": 0' out_asymptotic/summary.json; then ok "Poiseuille study: in the asymptotic range, no warning"
else bad "Poiseuille study warns: exit $code $(grep warning asymptotic.log)"; fi

# parameter files that are not scenes
mkdir folder
printf '# only a comment\n\n' > comments.prm
: > empty.prm
printf 'include folder\n' > include_folder.prm
for f in folder empty.prm comments.prm /dev/null include_folder.prm; do
  out=$("$exe" "$f" 2>&1); code=$?
  if [ $code -eq 2 ] && grep -q "parameter file" <<<"$out" && [ ! -e output ]; then ok "file $f: $out"
  else bad "file $f: exit $code, $out"; fi
done

# messages of the parser name the user's file and line
printf 'include %s/prm/chute_slow.prm\nsubsection bogus\n  set a = 1\nend\n' "$src" > unknown_subsection.prm
out=$("$exe" unknown_subsection.prm 2>&1)
if grep -q "line 2 of $work/unknown_subsection.prm" <<<"$out" && ! grep -q "input string" <<<"$out"; then ok "unknown subsection: $out"; else bad "unknown subsection: $out"; fi
printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set progress = false\n' "$src" > missing_end.prm
out=$("$exe" missing_end.prm 2>&1)
if grep -q "missing_end.prm, line 2" <<<"$out" && ! grep -q "input string" <<<"$out"; then ok "missing end: $out"; else bad "missing end: $out"; fi

# an included scene finds its mesh relative to itself
mkdir elsewhere
printf 'include %s/prm/poiseuille_gmsh.prm\nsubsection output\n  set directory = %s/out_gmsh\nend\n' "$src" "$work" > elsewhere/gmsh.prm
out=$("$exe" --check elsewhere/gmsh.prm 2>&1); code=$?
if [ $code -eq 0 ]; then ok "included mesh path"; else bad "included mesh path: $out"; fi

# --- crashes and runaway resources, now refused before anything runs
particles tait_huge "$(printf 'subsection particles\n  set equation of state = tait\n  set tait exponent = 1e6\nend')"
refused tait_huge "particles/tait exponent"
printf 'include %s/prm/angle_of_repose.prm\nsubsection output\n  set directory = %s/out_sweep\nend\nsubsection angle of repose\n  set sweep = 20 : 40 : 1e-9\nend\n' "$src" "$work" > sweep_tiny.prm
refused sweep_tiny "angle of repose/sweep"
printf 'include %s/prm/angle_of_repose.prm\nsubsection output\n  set directory = %s/out_tolerance\nend\nsubsection angle of repose\n  set tolerance = 1e-300\nend\n' "$src" "$work" > tolerance_tiny.prm
refused tolerance_tiny "angle of repose/tolerance"
continuum refinements "$(sub geometry 'global refinements' 12)"; refused refinements "max unknowns"
continuum repetitions "$(sub geometry 'generator arguments' '100000,100000 : 0,0 : 0.0625,1 : true')"
refused repetitions "max unknowns"
continuum tiny_step "$(sub 'time stepping' 'time step' 1e-12)"; refused tiny_step "time stepping/max steps"
continuum many_files "$(printf 'subsection time stepping\n  set time step = 1e-4\n  set max steps = 100000\nend')"
refused many_files "output/max output files"
# a limit is a default, not a wall: the explicit entry lifts it
continuum tiny_step_allowed "$(printf 'subsection time stepping\n  set time step = 1e-3\nend\nsubsection output\n  set vtu interval = 0\nend')"
out=$("$exe" --check tiny_step_allowed.prm 2>&1); code=$?
if [ $code -eq 0 ]; then ok "5000 steps within the default limit"; else bad "within limits: $out"; fi
particles force_limit "$(printf 'subsection particles\n  set body force = 1e4\nend\nsubsection time stepping\n  set time step = 0.01\nend')"
out=$("$exe" --check force_limit.prm 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "force limit" <<<"$out"; then ok "force limit at --check: $out"; else bad "force limit at --check: $code $out"; fi
refused force_limit "force limit"

# steady solve above the angle of repose: a clear failure, no diverged values
continuum steady_above "$(printf 'subsection time stepping\n  set scheme = steady\nend\nsubsection loads\n  set function constants = g=1, theta_deg=45, pi=3.141592653589793\nend')"
out=$(timeout 300 "$exe" steady_above.prm 2>&1); code=$?
if [ $code -eq 3 ] && grep -q '"status": "failed"' out_steady_above/summary.json && ! grep -q '"kinetic_energy"' out_steady_above/summary.json && ! grep -q "Stacktrace" <<<"$out"; then ok "steady above repose: $(tail -1 <<<"$out")"
else bad "steady above repose: $code $(tail -c 400 <<<"$out")"; fi

# kT = 0: no relative momentum from a zero thermal scale
particles no_noise "$(sub particles temperature 0)"
"$exe" no_noise.prm > /dev/null 2>&1; code=$?
if [ $code -eq 0 ] && ! grep -q max_momentum_relative out_no_noise/summary.json && grep -q '"max_momentum"' out_no_noise/summary.json; then ok "kT = 0"; else bad "kT = 0: $code"; fi

# --- nothing a user had is lost
mkdir mine
for f in solution_notes.txt solutions.xlsx profile_picture.png; do echo "the user's $f" > "mine/$f"; done
printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set directory = .\n  set progress = false\nend\n' "$src" > mine/scene.prm
(cd mine && "$exe" scene.prm > /dev/null 2>&1); code=$?
if [ $code -eq 0 ] && grep -q "the user's solution_notes.txt" mine/solution_notes.txt && grep -q "the user's solutions.xlsx" mine/solutions.xlsx &&
   grep -q "the user's profile_picture.png" mine/profile_picture.png && [ -f mine/summary.json ] && [ -f mine/scene.prm ]; then ok "directory = . keeps the user's files"
else bad "directory = .: $code $(ls mine)"; fi
(cd mine && "$exe" scene.prm > /dev/null 2>&1)
if grep -q "the user's solutions.xlsx" mine/solutions.xlsx && [ -f mine/scene.prm ] && [ -f mine/solution.pvd ]; then ok "a second run replaces only its own files"; else bad "second run: $(ls mine)"; fi
mkdir theirs; echo '{"mine": 1}' > theirs/summary.json
printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set directory = %s/theirs\nend\n' "$src" "$work" > theirs.prm
out=$("$exe" theirs.prm 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "summary.json" <<<"$out" && grep -q '"mine": 1' theirs/summary.json; then ok "a user's summary.json is not overwritten: $out"; else bad "user's summary.json: $code $out"; fi

# a failed run keeps the earlier good result
continuum keep "$(sub output 'vtu interval' 0)"
"$exe" keep.prm > /dev/null 2>&1
cp out_keep/summary.json good.json
printf 'include keep.prm\nsubsection loads\n  set body force = g*sin(theta_deg*pi/180)/(x-x); 0\nend\n' > keep_fail.prm
"$exe" keep_fail.prm > fail.log 2>&1; code=$?
if [ $code -eq 3 ] && cmp -s good.json out_keep/summary.json && grep -q '"status": "failed"' out_keep/.micropolar-run/summary.json && grep -q "earlier run" fail.log; then ok "a failed run keeps the earlier result"
else bad "failed run over a good one: $code $(cat fail.log | tail -2)"; fi
# a run into a folder it cannot write to is refused before the first step
echo "a file" > a_file
printf 'include %s/prm/sdpd_equilibrium.prm\nsubsection output\n  set directory = %s/a_file/out\nend\n' "$src" "$work" > under_file.prm
refused under_file "output/directory"
# disk full, as a file-size limit of 8 MB (MPI's start-up needs that much): a
# snapshot of a million particles does not fit. Exit 1 naming the file, no
# stack trace, no partial file, the earlier result of the folder kept
big() { # name: 1024 x 1024 particles, 2 steps, a snapshot a step
  printf 'include %s/prm/sdpd_equilibrium.prm\nsubsection output\n  set directory = %s/out_disk\n  set snapshot interval = %s\nend\nsubsection particles\n  set box = %s\nend\nsubsection time stepping\n  set steps = 2\nend\nsubsection sampling\n  set start = 0\n  set interval = 1\nend\n' \
    "$src" "$work" "$2" "$3" > "$1.prm"
}
big disk_small 1 "32, 32"
big disk_big 1 "1024, 1024"
"$exe" disk_small.prm > /dev/null 2>&1
cp out_disk/summary.json good_disk.json
out=$(bash -c "trap '' XFSZ; ulimit -f 8192; exec '$exe' disk_big.prm" 2>&1); code=$?
if [ $code -eq 1 ] && grep -q "cannot write .*particles_0000.vtu" <<<"$out" && ! grep -q Stacktrace <<<"$out" &&
   cmp -s good_disk.json out_disk/summary.json && [ -z "$(find out_disk -name '*.partial')" ]; then ok "disk full: $(head -1 <<<"$out")"
else bad "disk full: $code $out $(find out_disk)"; fi

# --- every error path ends every rank
if [ -n "$mpirun" ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  for scene in under_file; do
    out=$(timeout 120 $mpirun --oversubscribe -np 2 "$exe" "$scene.prm" 2>&1); code=$?
    if [ $code -eq 2 ]; then ok "np 2 $scene: exit $code"; else bad "np 2 $scene: exit $code (124 = hang) $out"; fi
  done
  big np2_disk 1 "1024, 1024"
  out=$(timeout 300 $mpirun --oversubscribe -np 2 bash -c "trap '' XFSZ; ulimit -f 8192; exec '$exe' np2_disk.prm" 2>&1); code=$?
  if [ $code -eq 1 ] && grep -q "cannot write" <<<"$out"; then ok "np 2 disk full: every rank ends with exit 1"; else bad "np 2 disk full: exit $code (124 = hang) $(tail -c 300 <<<"$out")"; fi
fi

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
