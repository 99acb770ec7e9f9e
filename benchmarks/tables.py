#!/usr/bin/env python3
"""Collects the convergence tables of every summary.json below a folder into
one CSV on standard output: scene, case, k, then the table's columns."""
import json
import pathlib
import sys

root = pathlib.Path(sys.argv[1])
columns = None
for summary in sorted(root.glob("*/summary.json")):
    data = json.loads(summary.read_text())
    case = summary.parent.name
    k = case.rsplit("_k", 1)[-1] if "_k" in case else ""
    rows = data.get("convergence", [])
    if not rows:
        rows = [dict(data["measures"], n_dofs=data.get("n_dofs", 0), wall_time_s=data["wall_time_s"])]
    for row in rows:
        if columns is None:
            columns = sorted(row)
            print(",".join(["scene", "case", "k"] + columns))
        print(",".join([data["scene"], case, k] + [repr(row.get(c, float("nan"))) for c in columns]))
