#!/usr/bin/env bash
# Checkpoint and restart: a run killed with SIGKILL after a checkpoint and
# resumed with --resume ends identical to the uninterrupted run (the same
# bytes of statistics.csv, samples.csv and VTU, the same summary measures);
# SIGTERM writes a checkpoint and summary status "interrupted" with exit 4;
# a resume with a changed physical parameter is refused by name.
# Usage: kill_resume.sh EXE SRC RANKS MPIRUN
set -u
exe=$1
src=$2
ranks=$3
mpirun=$4
compare=$(dirname "$exe")/tests/compare_summary
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# one rank runs the executable itself (a signal reaches it as sent); more
# run under mpirun, which forwards SIGTERM and SIGINT as SIGTERM and ends
# with its own non-zero code
if [ "$ranks" -eq 1 ]; then launch=("$exe"); else launch=("$mpirun" --oversubscribe -np "$ranks" "$exe"); fi
interrupt_code_ok() { if [ "$ranks" -eq 1 ]; then [ "$1" -eq 4 ]; else [ "$1" -ne 0 ]; fi; }
failures=0
passed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failures=$((failures + 1)); }
timing="wall_time_s run_time_s particle_steps_per_second grain_steps_per_second peak_memory_mb resumed_at_step setup_time_s assembly_time_s solve_time_s output_time_s"

# kill NAME SIGNAL [CHECKPOINT]: starts NAME.prm, waits for its first
# checkpoint file, sends SIGNAL
kill_after_checkpoint() {
  "${launch[@]}" "$1.prm" > "$1.log" 2>&1 &
  local pid=$! waited=0 file=${3:-out_$1/.micropolar-run/checkpoint/state.bin}
  # up to 10 minutes (a loaded machine is slow), while the run is alive
  while [ ! -f "$file" ] && [ $waited -lt 6000 ] && kill -0 $pid 2> /dev/null; do
    sleep 0.1; waited=$((waited + 1))
  done
  sleep 0.5
  if [ "$2" = KILL ]; then pkill -KILL -f "micropolar $1.prm"; kill -KILL $pid 2> /dev/null
  else kill -"$2" $pid; fi
  wait $pid
  return $?
}

same_results() { # name files...: the resumed run against the uninterrupted one
  local name=$1; shift
  for f in "$@"; do
    if ! cmp -s "out_full_$name/$f" "out_$name/$f"; then bad "$name: $f differs"; return; fi
  done
  local report
  if ! report=$("$compare" "out_full_$name/summary.json" "out_$name/summary.json" 0 0 $timing); then
    bad "$name: summary differs: $report"; return
  fi
  ok "$name: resumed run identical ($*, summary: $(tail -1 <<<"$report"))"
}

# --- continuum: the slow chute in BDF2, 250 steps, a checkpoint every 25
for name in chute full_chute; do
  printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set directory = out_%s\n  set vtu interval = 50\nend\nsubsection time stepping\n  set scheme = bdf2\n  set time step = 0.02\nend\nsubsection checkpoint\n  set interval steps = 25\nend\n' \
    "$src" "$name" > "$name.prm"
done
"${launch[@]}" full_chute.prm > full_chute.log 2>&1 || bad "chute: uninterrupted run failed"
kill_after_checkpoint chute KILL
if [ -f out_chute/summary.json ]; then bad "chute: the killed run left a summary in the output folder"; fi
"${launch[@]}" --resume chute.prm > resume_chute.log 2>&1; code=$?
if [ $code -ne 0 ] || ! grep -q "resuming at step" resume_chute.log; then bad "chute: resume exit $code: $(tail -3 resume_chute.log)"
else
  # statistics.csv without its wall-time column
  for d in out_chute out_full_chute; do cut -d, -f1-6,8- $d/statistics.csv > $d/statistics_no_time.csv; done
  same_results chute statistics_no_time.csv solution_0002.0.vtu solution.pvd profile_0003.csv
fi

# SIGTERM: checkpoint, status interrupted, exit 4; a changed parameter is refused
printf 'include %s/prm/chute_slow.prm\nsubsection output\n  set directory = out_term\nend\nsubsection time stepping\n  set scheme = bdf2\n  set time step = 0.002\nend\nsubsection checkpoint\n  set interval steps = 50\nend\n' "$src" > term.prm
kill_after_checkpoint term TERM; code=$?
if interrupt_code_ok $code && grep -q '"status": "interrupted"' out_term/.micropolar-run/summary.json; then ok "chute SIGTERM: exit $code, status interrupted"
else bad "chute SIGTERM: exit $code $(tail -2 term.log)"; fi
printf 'include term.prm\nsubsection material\n  set density = 2\nend\n' > term_changed.prm
sed -i 's|out_term|out_term|' term_changed.prm
out=$("${launch[@]}" --resume term_changed.prm 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "material/density" <<<"$out" && [ -d out_term/.micropolar-run/checkpoint ]; then ok "chute resume with a changed density refused: $(grep -m1 density <<<"$out")"
else bad "chute changed parameter: exit $code $out"; fi

# killed_and_resumed NAME BASE SETTINGS FILES...: NAME.prm (BASE.prm with
# an output folder and SETTINGS) and full_NAME.prm run; NAME is killed with
# SIGKILL after a checkpoint, resumed, and its FILES and summary compared
# with the uninterrupted run's
killed_and_resumed() {
  local name=$1 base=$2 settings=$3; shift 3
  for run in "$name" "full_$name"; do
    printf 'include %s/prm/%s.prm\nsubsection output\n  set directory = out_%s\n  set progress = false\nend\n%b' \
      "$src" "$base" "$run" "$settings" > "$run.prm"
  done
  "${launch[@]}" "full_$name.prm" > "full_$name.log" 2>&1 || bad "$name: uninterrupted run failed"
  kill_after_checkpoint "$name" KILL
  "${launch[@]}" --resume "$name.prm" > "resume_$name.log" 2>&1; local code=$?
  if [ $code -ne 0 ]; then bad "$name: resume exit $code: $(tail -3 "resume_$name.log")"
  elif ! grep -q '"resumed_at_step"' "out_$name/summary.json"; then
    bad "$name: the resumed run started from step 1, not from its checkpoint"
  else same_results "$name" "$@"; fi
}

# --- particles: a suspension (rigid disks, lubrication), 4000 steps, a checkpoint every 1500
killed_and_resumed suspension sdpd_suspension \
  'subsection output\n  set snapshot interval = 1000\nend\nsubsection particles\n  set threads = 1\nend\nsubsection time stepping\n  set steps = 4000\nend\nsubsection sampling\n  set start = 1000\nend\nsubsection checkpoint\n  set interval steps = 1500\nend\n' \
  samples.csv profile.csv particles_0003.vtu particles.pvd

# --- particles: a dense suspension with frictional contacts (disks placed
# at random, half the area, no lubrication: they touch), 3000 steps, a
# checkpoint every 1000
killed_and_resumed frictional sdpd_suspension_dense \
  'subsection particles\n  set rigid bodies =\n  set rigid body fraction = 0.5\n  set rigid body radius = 4\n  set threads = 1\nend\nsubsection lubrication\n  set enabled = false\nend\nsubsection contact\n  set enabled = true\n  set normal stiffness = 2e4\n  set normal damping = 20\n  set steps per contact = 10\nend\nsubsection time stepping\n  set steps = 3000\nend\nsubsection sampling\n  set start = 500\nend\nsubsection checkpoint\n  set interval steps = 1000\nend\n' \
  samples.csv profile.csv

# --- particles: the suspension between rough planes (their frozen spheres'
# positions and contact histories, the barostat) in 2D, 3000 steps, a
# checkpoint every 1000
killed_and_resumed rough_planes sdpd_suspension_pressure_rough \
  'set dimension = 2\nsubsection particles\n  set box = 36, 46\n  set threads = 1\nend\nsubsection time stepping\n  set time step = 0.01\n  set steps = 3000\nend\nsubsection sampling\n  set start = 500\nend\nsubsection checkpoint\n  set interval steps = 1000\nend\n' \
  samples.csv profile.csv

# --- grains: the 2D shear of 200 disks, 200000 steps, a checkpoint every 20000
killed_and_resumed grains grains_shear \
  'subsection output\n  set snapshot interval = 50000\nend\nsubsection grains\n  set count = 200\n  set threads = 1\nend\nsubsection checkpoint\n  set interval steps = 20000\nend\n' \
  samples.csv profile.csv particles_0003.vtu particles.pvd

# --- particles: a chain of paramagnetic disks in a rotating field, 6000 steps, a checkpoint every 2000
killed_and_resumed magnetic sdpd_magnetic_chain \
  'subsection particles\n  set threads = 1\nend\nsubsection time stepping\n  set steps = 6000\nend\nsubsection sampling\n  set start = 1000\nend\nsubsection checkpoint\n  set interval steps = 2000\nend\n' \
  samples.csv chains.csv

# --- particles: a chain of paramagnetic single particles in a rotating field, a checkpoint every 2000
killed_and_resumed magnetic_particles sdpd_magnetic_particles \
  'subsection output\n  set snapshot interval = 2000\nend\nsubsection checkpoint\n  set interval steps = 2000\nend\n' \
  samples.csv chains.csv chain_lengths.csv particles_0002.vtu particles.pvd

# --- thermal particles: the equilibrium gas with noise, 20000 steps, a checkpoint every 2000
killed_and_resumed thermal sdpd_thermal_equilibrium \
  'subsection particles\n  set threads = 1\nend\nsubsection time stepping\n  set steps = 20000\nend\nsubsection output\n  set snapshot interval = 5000\nend\nsubsection checkpoint\n  set interval steps = 2000\nend\n' \
  samples.csv profile.csv particles_0003.vtu particles.pvd

# --- magnetic beads: forty beads chaining up in 3D, 100000 steps, a checkpoint every 10000
killed_and_resumed beads beads_chaining \
  'subsection checkpoint\n  set interval steps = 10000\nend\n' \
  chains.csv chain_lengths.csv particles_0003.vtu particles.pvd

# several states (spread over the ranks): the states that had ended are
# kept, the others continue from their checkpoints
for name in states full_states; do
  printf 'include %s/prm/sdpd_equilibrium.prm\nsubsection output\n  set directory = out_%s\n  set progress = false\nend\nsubsection particles\n  set states = 2\n  set threads = 1\nend\nsubsection time stepping\n  set steps = 3000\nend\nsubsection checkpoint\n  set interval steps = 1000\nend\n' \
    "$src" "$name" > "$name.prm"
done
"${launch[@]}" full_states.prm > full_states.log 2>&1 || bad "states: uninterrupted run failed"
kill_after_checkpoint states KILL out_states/.micropolar-run/state_0000/checkpoint/state.bin
"${launch[@]}" --resume states.prm > resume_states.log 2>&1; code=$?
if [ $code -ne 0 ]; then bad "states: resume exit $code: $(tail -3 resume_states.log)"
else same_results states state_0000/samples.csv state_0001/samples.csv state_0001/profile.csv; fi

printf 'include %s/prm/sdpd_equilibrium.prm\nsubsection output\n  set directory = out_sdpd_term\nend\nsubsection time stepping\n  set steps = 400000\nend\nsubsection checkpoint\n  set interval steps = 200\nend\n' "$src" > sdpd_term.prm
kill_after_checkpoint sdpd_term INT; code=$?
if interrupt_code_ok $code && grep -q '"status": "interrupted"' out_sdpd_term/.micropolar-run/summary.json; then ok "particles SIGINT: exit $code, status interrupted"
else bad "particles SIGINT: exit $code $(tail -2 sdpd_term.log)"; fi
printf 'include sdpd_term.prm\nsubsection particles\n  set viscosity = 2\nend\n' > sdpd_changed.prm
out=$("${launch[@]}" --resume sdpd_changed.prm 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "particles/viscosity" <<<"$out"; then ok "particles resume with a changed viscosity refused"
else bad "particles changed parameter: exit $code $out"; fi

echo "$passed passed, $failures failed ($ranks ranks)"
[ "$failures" -eq 0 ]
