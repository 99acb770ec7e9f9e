#!/usr/bin/env bash
# micropolar's classical Stokes limit against deal.II's step-56 tutorial
# (3D, Q2-Q1, geometric multigrid on the velocity block, the unit cube
# with step-56's exact solution), the same meshes and unknown counts, one
# process each, side by side in one run. step-56 is built at run time from
# Debian's libdeal.ii-doc examples (installed if missing), patched only to
# set the refinement, run one cycle, time setup + assembly + multigrid
# assembly + solve and skip the VTK output; no tutorial code is kept. Both
# report their L2 errors against the exact solution, so the work is shown
# to be the same problem. Writes stokes_vs_step56.csv and .png beside this
# script. REFINEMENTS (default "3 4 5") chooses the meshes.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out/step-56"

source_file=$(tutorial_source step-56)
sed -e 's|triangulation.refine_global(6 - dim);|triangulation.refine_global(std::atoi(std::getenv("STEP56_REFINEMENTS")));|' \
    -e 's|refinement_cycle < 3;|refinement_cycle < 1;|' \
    -e 's|^        setup_dofs();|        const auto step56_start = std::chrono::steady_clock::now();\n        setup_dofs();|' \
    -e 's|^        solve();|        solve();\n        std::cout << "\\nSTEP56 " << dof_handler.n_dofs() << " " << std::chrono::duration<double>(std::chrono::steady_clock::now() - step56_start).count() << std::endl;|' \
    -e 's|^        output_results(refinement_cycle);||' \
    -e '1i #include <chrono>\n#include <cstdlib>' \
    "$source_file" > "$out/step-56/step-56.cc"
build_tutorial step-56 "$out/step-56"

# one thread each: deal.II (TBB) and Trilinos alike
export DEAL_II_NUM_THREADS=1 OMP_NUM_THREADS=1
csv=$here/stokes_vs_step56.csv
echo "code,refinements,n_dofs,setup_assembly_solve_s,linear_iterations,velocity_l2_error,pressure_l2_error" > "$csv"
for r in ${REFINEMENTS:-3 4 5}; do
  log=$out/step-56/log_r$r.txt
  (cd "$out/step-56" && STEP56_REFINEMENTS=$r ./build/step-56 > "$log")
  set -- $(grep '^STEP56' "$log")
  iterations=$(sed -n 's/.*Number of FGMRES iterations: *\([0-9]*\).*/\1/p' "$log")
  velocity=$(sed -n 's/.*Velocity L2 Error: *//p' "$log")
  pressure=$(sed -n 's/.*Pressure L2 Error: *//p' "$log")
  echo "step-56,$r,$2,$3,$iterations,$velocity,$pressure" >> "$csv"
  scene micropolar_r$r "$here/stokes.prm" "$out" "subsection geometry" "  set global refinements = $r" "end" > "$out/micropolar_r$r.log"
  "$python" - "$out/micropolar_r$r/summary.json" "$r" >> "$csv" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
m = d["measures"]
t = m["setup_time_s"] + m["assembly_time_s"] + m["solve_time_s"]
print(f"micropolar,{sys.argv[2]},{int(d['n_dofs'])},{t},{int(m['linear_iterations'])},"
      f"{m['velocity_l2_error']},{m['pressure_l2_error']}")
PY
done
cat "$csv"
"$python" "$here/plot.py" "$csv" "$here/stokes_vs_step56.png"
