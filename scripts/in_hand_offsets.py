#!/usr/bin/env python3
"""Where the mug sits in the hand: a policy's grasps against the oracle's on the same seeds.

    python3 scripts/in_hand_offsets.py EVAL_JSON POLICY_TRACES ORACLE_TRACES [--verbose]

EVAL_JSON: a gendp eval report (its runs give the seeds and the policy's outcome);
POLICY_TRACES / ORACLE_TRACES: folders of episode_<seed>.csv (gendp eval --traces,
gendp collect --no-images --traces). Over the first 20 steps with the object > 5 cm above its
start and the gripper narrower than 4 cm, the median TCP-to-object offset (height, horizontal
distance) per run; printed: how far the policy's differ from the oracle's, split by the
policy's outcome. Runs where either never carried that way are counted apart.
"""
import csv
import json
import statistics as st
import sys


def carried_offset(path):
    rows = list(csv.DictReader(open(path)))
    z0 = float(rows[0]["object_z"])
    carry = [r for r in rows
             if float(r["object_z"]) > z0 + 0.05 and float(r["gripper_width"]) < 0.04][:20]
    if not carry:
        return None
    f = lambda r, k: float(r[k])
    dz = st.median(f(r, "tcp_z") - f(r, "object_z") for r in carry)
    dxy = st.median(((f(r, "tcp_x") - f(r, "object_x")) ** 2 +
                     (f(r, "tcp_y") - f(r, "object_y")) ** 2) ** 0.5 for r in carry)
    return dz, dxy


def quartiles(v):
    v = sorted(v)
    return v[len(v) // 4], st.median(v), v[(3 * len(v)) // 4]


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    report = json.load(open(sys.argv[1]))
    verbose = "--verbose" in sys.argv
    by_outcome = {True: [], False: []}
    skipped = 0
    for run in report["runs"]:
        seed = run["seed"]
        p = carried_offset(f"{sys.argv[2]}/episode_{seed}.csv")
        o = carried_offset(f"{sys.argv[3]}/episode_{seed}.csv")
        if p is None or o is None:
            skipped += 1
            continue
        d = (abs(p[0] - o[0]) * 1000, abs(p[1] - o[1]) * 1000)
        by_outcome[run["success"]].append(d)
        if verbose:
            print(f"{seed} {run['instance']} {'success' if run['success'] else 'failure'}: "
                  f"policy {p[0]*100:.2f} / {p[1]*100:.2f} cm, oracle {o[0]*100:.2f} / "
                  f"{o[1]*100:.2f} cm (height / horizontal)")
    for ok in (True, False):
        v = by_outcome[ok]
        if not v:
            continue
        h = quartiles([x[0] for x in v])
        r = quartiles([x[1] for x in v])
        print(f"policy {'successes' if ok else 'failures '} ({len(v)}): |policy - oracle| height "
              f"offset median {h[1]:.1f} mm (IQR {h[0]:.1f}-{h[2]:.1f}), horizontal median "
              f"{r[1]:.1f} mm (IQR {r[0]:.1f}-{r[2]:.1f})")
    print(f"{skipped} run(s) without such a carry in one of the two (not counted)")


if __name__ == "__main__":
    main()
