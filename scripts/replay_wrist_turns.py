#!/usr/bin/env python3
"""Does the policy turn the wrist the way the demonstration does, chunk by chunk?

    gendp replay --policy P --data DIR --episodes 16 --stride 8 --csv REPLAY.csv
    scripts/replay_wrist_turns.py REPLAY.csv [--frames 0 8 16 24 32] [--row 7]

REPLAY.csv comes from `gendp replay --csv` (--stride 8, so that chunks start at the frames
asked for). For each chunk start t in --frames: the wrist's yaw (the TCP's x on the table,
taken as a line, as the symmetric gripper makes a yaw and its half-turn one grasp) of the
chunk's row --row against the demonstration's at the same frame, over all replayed episodes:
mean cos(2 x difference) (1: the same on every episode; ~0: unrelated) and how many are
within 20 degrees (unrelated: ~22 %), and the median of the demonstration's turn since frame
0 (how far the wrist has turned by then). Early chunks see the gripper still at its start
pose: there the turn must come from the scene (the mug's handle). Later ones see a wrist
already turned by the demonstrator, which a policy can keep without reading the scene.
"""
import argparse
import csv
import math
import statistics


def tcp_x_yaw(roll_deg, pitch_deg, yaw_deg):
    """Direction on the table of the TCP's x for Euler xyz angles (R = Rz Ry Rx,
    core/rotation_repr.h), in degrees."""
    r, p, y = (math.radians(a) for a in (roll_deg, pitch_deg, yaw_deg))
    # First column of Rz(y) Ry(p) Rx(r): (cos y cos p, sin y cos p, -sin p).
    return math.degrees(math.atan2(math.sin(y) * math.cos(p), math.cos(y) * math.cos(p)))


def as_line(d):
    """A difference of directions in degrees as lines, in [-90, 90)."""
    return (d + 90.0) % 180.0 - 90.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--frames", type=int, nargs="+", default=[0, 8, 16, 24, 32])
    ap.add_argument("--row", type=int, default=7)
    a = ap.parse_args()
    rows = {}
    for r in csv.DictReader(open(a.csv)):
        rows[(int(r["episode"]), int(r["frame"]), int(r["row"]))] = r
    episodes = sorted({k[0] for k in rows})
    print(f"{a.csv}: {len(episodes)} episodes, row {a.row} of the chunks starting at each frame")
    print("| chunk at frame | episodes | demo turned since frame 0 (median) | "
          "mean cos 2 x (policy - demo) | within 20 deg |")
    print("|---|---|---|---|---|")
    for t in a.frames:
        diffs, turns = [], []
        for e in episodes:
            start, r = rows.get((e, 0, 0)), rows.get((e, t, a.row))
            if start is None or r is None:
                continue
            demo = tcp_x_yaw(*(float(r[f"demo_{k}_deg"]) for k in ("roll", "pitch", "yaw")))
            home = tcp_x_yaw(*(float(start[f"demo_{k}_deg"]) for k in ("roll", "pitch", "yaw")))
            pol = tcp_x_yaw(*(float(r[f"{k}_deg"]) for k in ("roll", "pitch", "yaw")))
            diffs.append(as_line(pol - demo))
            turns.append(abs(as_line(demo - home)))
        if not diffs:
            continue
        c = sum(math.cos(math.radians(2 * d)) for d in diffs) / len(diffs)
        print(f"| {t} | {len(diffs)} | {statistics.median(turns):.0f} deg | {c:.2f} | "
              f"{sum(1 for d in diffs if abs(d) < 20)} / {len(diffs)} |")


if __name__ == "__main__":
    main()
