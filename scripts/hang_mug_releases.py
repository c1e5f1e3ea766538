#!/usr/bin/env python3
"""Where the Hang Mug policy lets go of the mug, from an evaluation's traces.

    gendp eval --policy policies/hang_mug.safetensors --split train --episodes 50 \\
        --seed-start 100000 --threads 1 --traces 50 --out OUT
    scripts/hang_mug_releases.py OUT

Per traced episode: the lift (the mug 3 cm above where it started), the release (the gripper
width 5 mm above its smallest in the five steps after the lift), and whether the mug was in
the success criterion's box at the release (height in (0.1, 0.3) m, within 0.1 m in xy of the
holder at the tree's origin, sim_bullet/task_hang_mug.h). Prints the counts, the spread
(interquartile range) of the TCP position at the releases in the box, and for those that ended
hanging and those that fell the median height of the mug's base and of the TCP above it.
"""
import csv
import glob
import statistics
import sys

HOLDER_XY = (0.05, 0.22)  # HangMugTask::kTreeX, kTreeY


def quartiles(v):
    q = statistics.quantiles(v, n=4)
    return q[0], q[2]


def main(out):
    files = sorted(glob.glob(f"{out}/traces/*.csv"))
    if not files:
        sys.exit(f"{out}/traces: no traces (run gendp eval with --traces N)")
    lifted = released = 0
    in_box = []  # (tcp x, y, z, succeeded at the end)
    for f in files:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(f))]
        z0 = rows[0]["object_z"]
        lift = next((i for i, r in enumerate(rows) if r["object_z"] > z0 + 0.03), None)
        if lift is None:
            continue
        lifted += 1
        closed = min(r["gripper_width"] for r in rows[lift:lift + 5])
        rel = next((i for i in range(lift, len(rows))
                    if rows[i]["gripper_width"] > closed + 0.005), None)
        if rel is None:
            continue
        released += 1
        r = rows[rel]
        d = ((r["object_x"] - HOLDER_XY[0]) ** 2 + (r["object_y"] - HOLDER_XY[1]) ** 2) ** 0.5
        if 0.1 < r["object_z"] < 0.3 and d < 0.1:
            in_box.append((r["tcp_x"], r["tcp_y"], r["tcp_z"], rows[-1]["success"] > 0,
                           r["object_z"], r["tcp_z"] - r["object_z"]))
    print(f"{len(files)} traced episodes: {lifted} lifted the mug, {released} opened the gripper "
          f"after lifting it, {len(in_box)} of those with the mug in the criterion's box, "
          f"{sum(1 for b in in_box if b[3])} of which ended in success")
    if len(in_box) >= 2:
        for k, axis in enumerate("xyz"):
            lo, hi = quartiles([b[k] for b in in_box])
            print(f"  TCP {axis} at those releases: interquartile range {100 * (hi - lo):.1f} cm")
    # Heights at the release, split by the end: a mug whose handle rests on the branch is held
    # up by it (lowered further, it turns about the branch, so its base rises towards the
    # TCP); one whose handle missed the branch goes down past it upright in the fingers.
    for label, ok in (("ended hanging", True), ("fell", False)):
        sel = [b for b in in_box if b[3] == ok]
        if sel:
            print(f"  in-box releases that {label} ({len(sel)}): median mug base height "
                  f"{100 * statistics.median(b[4] for b in sel):.1f} cm, median TCP height above "
                  f"the base {100 * statistics.median(b[5] for b in sel):.1f} cm")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
