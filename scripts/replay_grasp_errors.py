#!/usr/bin/env python3
"""Open loop at the grasp: where the policy puts the hand for the demonstrated grasp step.

    scripts/replay_grasp_errors.py REPLAY.csv [--first-frames 60] [--ahead 3]

REPLAY.csv comes from `gendp replay --stride 1 --csv` (row r of frame f is the policy's action
for step f + r, next to the demonstrated one). The grasp step g of an episode is the frame of
lowest demonstrated z among its first --first-frames frames (Insert Pencil: the hand at the
pencil). For the chunks predicted 0..--ahead steps before g (frame g - k, row k), the policy's
minus the demonstrated horizontal TCP position, split across and along the pencil: across is
the demonstrated TCP's y axis, the fingers' closing axis (for a top-down grasp, roll 180°,
static-xyz Euler: (sin yaw, -cos yaw)). The open fingers are 30 mm apart and a pencil 7-9.6 mm
thick: beyond ~11 mm across, a fingertip comes down on the pencil.
"""
import argparse
import csv
import math
import statistics


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--first-frames", type=int, default=60)
    ap.add_argument("--ahead", type=int, default=3)
    a = ap.parse_args()
    by = {}
    for r in csv.DictReader(open(a.csv)):
        by.setdefault(int(r["episode"]), {})[(int(r["frame"]), int(r["row"]))] = r
    print("| episode | grasp step | across (mm), predicted k = 0..%d steps ahead | along (mm) |" % a.ahead)
    print("|---|---|---|---|")
    everything = []
    for ep, d in sorted(by.items()):
        row0 = sorted(f for f, row in d if row == 0)[: a.first_frames]
        if not row0:
            continue
        g = min(row0, key=lambda f: float(d[(f, 0)]["demo_z"]))
        across, along = [], []
        for k in range(a.ahead + 1):
            r = d.get((g - k, k))
            if r is None:
                continue
            yaw = math.radians(float(r["demo_yaw_deg"]))
            ex = float(r["x"]) - float(r["demo_x"])
            ey = float(r["y"]) - float(r["demo_y"])
            across.append(1000 * (ex * math.sin(yaw) - ey * math.cos(yaw)))
            along.append(1000 * (ex * math.cos(yaw) + ey * math.sin(yaw)))
        everything += [abs(v) for v in across]
        print("| %d | %d | %s | %s |" % (ep, g, " ".join("%+.0f" % v for v in across),
                                        " ".join("%+.0f" % v for v in along)))
    if everything:
        print("\n|across|: median %.1f mm, %d of %d beyond 11 mm" % (
            statistics.median(everything), sum(v > 11 for v in everything), len(everything)))


if __name__ == "__main__":
    main()
