#!/usr/bin/env python3
"""same_runs.py A/eval.json B/eval.json: per-seed outcome and object numbers, bit for bit."""
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
keys = ["success", "outcome", "steps", "first_success_step", "object_final_rise_m",
        "object_max_rise_m", "object_xy", "object_yaw", "left_table", "instance"]
ra = {r["seed"]: r for r in a["runs"]}
rb = {r["seed"]: r for r in b["runs"]}
diff = [s for s in ra if s in rb and any(ra[s].get(k) != rb[s].get(k) for k in keys)]
print(f"{len(set(ra) & set(rb))} common seeds, {len(diff)} differ in {keys}; successes "
      f"{a['successes']} (revision {a.get('twin_revision', 1)}) vs {b['successes']} "
      f"(revision {b.get('twin_revision', 1)})")
for s in diff:
    print(s, {k: (ra[s].get(k), rb[s].get(k)) for k in keys if ra[s].get(k) != rb[s].get(k)})
