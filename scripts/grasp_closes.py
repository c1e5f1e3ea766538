#!/usr/bin/env python3
"""Every time the gripper closes near the object: did the pads catch it, and at what height.

    python3 scripts/grasp_closes.py DIR [DIR ...]

DIR: a gendp eval folder (eval.json + traces/, gendp eval --traces N) or a gendp collect
--traces folder (traces/ only, the oracle's runs). A close is a traced step whose opening fell
by more than 5 mm from more than 20 mm; it counts when the TCP was at most 30 mm above the
object's centre the step before. Missed: the opening under 4 mm within the next two steps (no
object between the pads; the twin's pencils are 7-9.6 mm thick). Lifted: the object 3 cm above
its start within 10 steps. Height: TCP minus the object's centre the step before the close
(the Panda's fingertips end 9 mm below the TCP). Stopped: the TCP moved under 3 mm in z over
the closing step. Across: at the first close, if the object still lies within 3 mm of its start
(eval folders only: eval.json gives its start yaw, the pencil's body x), the TCP's horizontal
distance from the object's centre across that axis (the traces hold no per-step orientation, so
a first close on a pencil already pushed about is left out).
"""
import csv
import glob
import json
import math
import os
import statistics
import sys
from collections import Counter

NEAR_M = 0.03
MISSED_M = 0.004
LIFT_M = 0.03
HIGH_M = 0.0105  # fingertips more than 1.5 mm above the centre: on the pencil's upper half


def closes(path):
    rows = list(csv.DictReader(open(path)))
    f = lambda r, k: float(r[k])  # noqa: E731
    z0, x0, y0 = f(rows[0], "object_z"), f(rows[0], "object_x"), f(rows[0], "object_y")
    for i in range(1, len(rows) - 2):
        w0, w = f(rows[i - 1], "gripper_width"), f(rows[i], "gripper_width")
        if not (w0 > 0.02 and w0 - w > 0.005):
            continue
        height = f(rows[i - 1], "tcp_z") - f(rows[i - 1], "object_z")
        if height > NEAR_M:
            continue
        missed = min(f(r, "gripper_width") for r in rows[i + 1 : i + 3]) < MISSED_M
        lifted = any(f(r, "object_z") > z0 + LIFT_M for r in rows[i : i + 10])
        # stopped: the TCP moved under 3 mm in z over the step into the close (the hand had
        # reached the height it was sent to, rather than closing on the way down or up)
        stopped = abs(f(rows[i], "tcp_z") - f(rows[i - 1], "tcp_z")) < 0.003
        # the TCP's horizontal offset from the object's centre, and whether the object still
        # lies where it started (then its start yaw still gives the pencil's axis)
        off = (f(rows[i - 1], "tcp_x") - f(rows[i - 1], "object_x"),
               f(rows[i - 1], "tcp_y") - f(rows[i - 1], "object_y"))
        unmoved = math.hypot(f(rows[i - 1], "object_x") - x0, f(rows[i - 1], "object_y") - y0) < 0.003
        yield int(rows[i]["step"]), height, missed, lifted, stopped, off if unmoved else None, w0


def episodes(d):
    ev = os.path.join(d, "eval.json")
    if os.path.exists(ev):
        for run in json.load(open(ev))["runs"]:
            p = os.path.join(d, "traces", "episode_%d.csv" % run["seed"])
            if os.path.exists(p):
                yield run["seed"], run["success"], run["object_yaw"], p
    else:  # oracle traces: judged by the collector, every written run counted a success
        for p in sorted(glob.glob(os.path.join(d, "traces", "episode_*.csv"))):
            yield int(p.rsplit("_", 1)[1].split(".")[0]), None, None, p


def height_class(h):
    return " above 10.5 mm" if h > HIGH_M else " at or below 10.5 mm"


def mm(v):
    return "%.1f" % (1000 * statistics.median(v)) if v else "-"


def main(argv):
    if not argv:
        sys.exit(__doc__)
    for d in argv:
        kinds, heights, per_ep, stops = Counter(), {}, Counter(), Counter()
        first_heights, first_openings = [], []
        n_eps = 0
        across = {}
        for seed, success, yaw, path in episodes(d):
            n_eps += 1
            cs = list(closes(path))
            if cs:
                first_heights.append(cs[0][1])
                first_openings.append(cs[0][6])
            if cs and yaw is not None and cs[0][5] is not None:
                # the pencil lies along its body x, turned by its yaw
                (dx, dy), c = cs[0][5], cs[0]
                k = ("missed" if c[2] else "caught") + height_class(c[1])
                across.setdefault(k, []).append(abs(-dx * math.sin(yaw) + dy * math.cos(yaw)))
            per_ep[("success" if success else "failure") if success is not None else "run",
                   len(cs)] += 1
            for _, h, missed, lifted, stopped, _, _ in cs:
                k = "missed" if missed else ("caught, lifted" if lifted else "caught, not lifted")
                if missed:
                    k += height_class(h)
                kinds[k] += 1
                stops[k] += stopped
                heights.setdefault(k, []).append(h)
        print("## %s (%d episodes)\n" % (d, n_eps))
        print("| close near the object | count | TCP stopped | median height TCP - object centre (mm) |")
        print("|---|---|---|---|")
        for k in ("missed above 10.5 mm", "missed at or below 10.5 mm", "caught, lifted",
                  "caught, not lifted"):
            print("| %s | %d | %d | %s |" % (k, kinds[k], stops[k], mm(heights.get(k, []))))
        print("\nFirst close: median height %s mm, %d of %d above 10.5 mm.\n" % (
            mm(first_heights), sum(h > HIGH_M for h in first_heights), len(first_heights)))
        if across:
            print("First close, the pencil where it started: the TCP's distance across the pencil's")
            # a fingertip lands on a pencil once the offset passes about half the opening
            print("axis (median opening before the first close %s mm; a finger lands on the pencil"
                  % mm(first_openings))
            print("once the offset passes about half the opening less the pencil's half-width):\n")
            print("| first close | count | median | interquartile range (mm) |")
            print("|---|---|---|---|")
            for k, v in sorted(across.items()):
                q = statistics.quantiles(v, n=4) if len(v) > 1 else [v[0]] * 3
                print("| %s | %d | %.1f | %.1f-%.1f |" % (k, len(v), 1000 * statistics.median(v),
                                                      1000 * q[0], 1000 * q[2]))
            print()
        by = {}
        for (outcome, n), c in per_ep.items():
            by.setdefault(outcome, []).extend([n] * c)
        for outcome, ns in sorted(by.items()):
            print("- %s: %d episodes, closes near the object per episode median %d, max %d" % (
                outcome, len(ns), statistics.median(ns), max(ns)))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
