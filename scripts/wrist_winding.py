#!/usr/bin/env python3
"""How far the wrist winds in a gendp eval (or collect --traces) folder, and whether the arm
was stuck for it.

  scripts/wrist_winding.py EVAL_DIR [--limit-deg 200] [--episodes]

Per traced episode: the TCP's yaw (the direction of its x on the table) unwrapped step by step
from the first row, so a wrist turned 190 degrees one way reads -190, not 170. The oracle turns
the wrist to the grasp and back by the shorter way and never needs more than 180 degrees from
the start; a winding past --limit-deg is a turn the long way round. With the episode's
ik_misses from eval.json (controller ticks whose IK did not converge: the arm at a joint limit
cannot follow the target) this separates "the wrist wound itself into a limit" from other
failures. Rows: the episode, the mug's yaw at the start, the unwrapped TCP yaw at the lift
(object 3 cm up) and its extreme over the episode, the IK misses, the outcome.
"""
import argparse
import glob
import json
import math
import os
import sys

# The trace reader, the lift and a body axis's direction on the table, as the release analysis
# has them (run as a script, its folder is on the path).
from hang_mug_releases import axis_yaw, lift_index, read_trace


def yaw_of_x(row, prefix):
    """Direction on the table (degrees) of the body's x axis."""
    return math.degrees(axis_yaw(row, prefix, (1.0, 0.0, 0.0)))


def unwrapped_tcp_yaw(rows):
    out, prev, acc = [], None, 0.0
    for r in rows:
        y = yaw_of_x(r, "tcp")
        acc = y if prev is None else acc + (y - prev + 180.0) % 360.0 - 180.0
        prev = y
        out.append(acc)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--limit-deg", type=float, default=200.0)
    ap.add_argument("--episodes", action="store_true", help="one line per episode")
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.dir, "traces", "*.csv")))
    if not files:
        sys.exit(f"{a.dir}/traces: no traces (gendp eval --traces N)")
    runs = {}
    ej = os.path.join(a.dir, "eval.json")
    if os.path.exists(ej):
        runs = {r["seed"]: r for r in json.load(open(ej))["runs"]}
    wound = []  # (wound past the limit, success, ik misses)
    bands = {}  # 30-degree band of the mug's starting yaw -> [episodes, successes]
    for f in files:
        rows = read_trace(f)
        if "tcp_qw" not in rows[0]:
            sys.exit(f"{f}: no orientation columns (traces before d018bef)")
        seed = int(os.path.basename(f)[len("episode_"):-len(".csv")])
        yaw = unwrapped_tcp_yaw(rows)
        extreme = max(yaw, key=abs)
        lift = lift_index(rows)
        run = runs.get(seed, {})
        ok = rows[-1]["success"] > 0
        misses = run.get("ik_misses", -1)
        wound.append((abs(extreme) > a.limit_deg, ok, misses))
        mug = yaw_of_x(rows[0], "object")
        band = bands.setdefault(int((mug + 180.0) // 30.0) * 30 - 180, [0, 0])
        band[0] += 1
        band[1] += ok
        if a.episodes:
            at_lift = f"{yaw[lift]:6.0f}" if lift is not None else "     -"
            ik = f"{misses:5d}" if misses >= 0 else "    -"  # no eval.json (collect --traces)
            print(f"  {seed}: mug {mug:5.0f} deg, TCP yaw at the lift {at_lift}, extreme "
                  f"{extreme:6.0f}, IK misses {ik}, "
                  f"{'success' if ok else run.get('outcome', 'failure')}")
    n = len(wound)
    past = [w for w in wound if w[0]]
    print(f"{n} traced episodes: the wrist wound past {a.limit_deg:g} deg from its start in "
          f"{len(past)}, {sum(1 for w in past if w[1])} of them succeeded; failures "
          f"{sum(1 for w in wound if not w[1])}, {sum(1 for w in past if not w[1])} of them wound")
    print("  successes by the mug's yaw at the start: " + ", ".join(
        f"[{b}, {b + 30}) {v[1]}/{v[0]}" for b, v in sorted(bands.items())))
    if runs:
        stuck = [w for w in wound if w[2] > 100]
        print(f"  episodes with over 100 IK misses: {len(stuck)}, {sum(1 for w in stuck if w[0])} "
              f"of them wound, {sum(1 for w in stuck if w[1])} succeeded")


if __name__ == "__main__":
    main()
