#!/usr/bin/env bash
# The equilibrium temperature error of SDPD against the time step
# (prm/sdpd_equilibrium.prm: 2D, 32 x 32 particles, Lucy, 24 neighbours,
# c = 10, eta = 1, k_B T = 1; the same physical time t = 40 for every dt).
# Writes temperature_dt.csv beside this script.
source "$(dirname "$0")/../common.sh"
here=$(cd "$(dirname "$0")" && pwd)
out=$here/results
rm -rf "$out"
mkdir -p "$out"
for dt in 0.0025 0.005 0.01 0.02 0.04 0.06; do
  steps=$("$python" -c "print(round(40 / $dt))")
  start=$("$python" -c "print(round(5 / $dt))")
  interval=$("$python" -c "print(max(1, round(0.05 / $dt)))")
  cat > "$out/dt_$dt.prm" <<PRM
include $top/prm/sdpd_equilibrium.prm
subsection time stepping
  set time step = $dt
  set steps     = $steps
end
subsection sampling
  set start    = $start
  set interval = $interval
end
subsection output
  set directory = $out/dt_$dt
end
PRM
  "$exe" "$out/dt_$dt.prm" || true
done
"$python" - "$out" "$here/temperature_dt.csv" <<'PY'
import json, pathlib, sys
rows = []
for s in pathlib.Path(sys.argv[1]).glob("*/summary.json"):
    d = json.loads(s.read_text()); m = d["measures"]
    if d["status"] != "success":
        rows.append((float(s.parent.name[3:]), "nan", "nan", d["status"], "nan"))
        continue
    rows.append((m["time_step"], m["temperature_ratio_x"], m["temperature_ratio_y"], d["status"], m["run_time_s"]))
rows.sort()
with open(sys.argv[2], "w") as f:
    f.write("time_step,temperature_ratio_x,temperature_ratio_y,status,run_time_s\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
PY
cat "$here/temperature_dt.csv"
