#!/usr/bin/env bash
# micropolar's classical Stokes limit against deal.II's step-22 tutorial
# (2D, Q2-Q1, global refinement, the same unknown counts), one process,
# side by side in one run. step-22 is built at run time from Debian's
# libdeal.ii-doc examples (installed if missing), patched only to refine
# globally, run one cycle and time setup + assembly + solve; no tutorial
# code is kept. Writes stokes_vs_step22.csv and .png beside this script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out/step-22"

source_file=$(tutorial_source step-22)
sed -e 's|triangulation.refine_global(4 - dim);|triangulation.refine_global(std::atoi(std::getenv("STEP22_REFINEMENTS")));|' \
    -e 's|refinement_cycle < 6;|refinement_cycle < 1;|' \
    -e 's|^        setup_dofs();|        const auto step22_start = std::chrono::steady_clock::now();\n        setup_dofs();|' \
    -e 's|^        solve();|        solve();\n        std::cout << "\\nSTEP22 " << dof_handler.n_dofs() << " " << std::chrono::duration<double>(std::chrono::steady_clock::now() - step22_start).count() << std::endl;|' \
    -e 's|^        output_results(refinement_cycle);||' \
    -e '1i #include <chrono>\n#include <cstdlib>' \
    "$source_file" > "$out/step-22/step-22.cc"
build_tutorial step-22 "$out/step-22"

echo "code,refinements,n_dofs,setup_assembly_solve_s,linear_iterations" > "$here/stokes_vs_step22.csv"
for r in ${REFINEMENTS:-6 7}; do
  line=$(cd "$out/step-22" && STEP22_REFINEMENTS=$r ./build/step-22 | grep '^STEP22')
  set -- $line
  echo "step-22,$r,$2,$3," >> "$here/stokes_vs_step22.csv"
  scene micropolar_r$r "$here/stokes.prm" "$out" "subsection geometry" "  set global refinements = $r" "end" > /dev/null
  "$python" - "$out/micropolar_r$r/summary.json" "$r" >> "$here/stokes_vs_step22.csv" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
m = d["measures"]
t = m["setup_time_s"] + m["assembly_time_s"] + m["solve_time_s"]
print(f"micropolar,{sys.argv[2]},{int(d['n_dofs'])},{t},{m['linear_iterations']}")
PY
done
cat "$here/stokes_vs_step22.csv"
"$python" "$here/plot.py" "$here/stokes_vs_step22.csv" "$here/stokes_vs_step22.png"
