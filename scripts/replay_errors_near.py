#!/usr/bin/env python3
"""Signed open-loop error of the first executed row near a place, per demonstration.

    scripts/replay_errors_near.py REPLAY.csv [--min-demo-y 0.12] [--modes 3]

REPLAY.csv comes from `gendp replay --csv`. Rows with the demonstrated y above --min-demo-y
(Hang Mug: the tree stands at y = 0.22 m, the mugs start at y < -0.08 m) are the carry onto
the branch and the release. Per episode: mean and standard deviation of the policy's minus
the demonstrated x / y / z in mm, and the grasp mode (episode index = seed, mode = seed % modes,
as `gendp collect` draws it). A mean far from zero that depends on the mode would be the policy
mixing grasp modes; a spread with means near zero is plain imprecision.
"""
import argparse
import csv
import statistics as st


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--min-demo-y", type=float, default=0.12)
    ap.add_argument("--modes", type=int, default=3)
    a = ap.parse_args()
    by = {}
    for r in csv.DictReader(open(a.csv)):
        if r["row"] != "0" or float(r["demo_y"]) < a.min_demo_y:
            continue
        d = [1000 * (float(r[k]) - float(r["demo_" + k])) for k in ("x", "y", "z")]
        by.setdefault(int(r["episode"]), []).append(d)
    print(f"| episode | mode | rows | dx mean | dx sd | dy mean | dy sd | dz mean | dz sd |")
    print("|---|---|---|---|---|---|---|---|---|")
    alls = []
    for e, v in sorted(by.items()):
        alls += v
        cols = list(zip(*v))
        stats = " | ".join(f"{st.mean(c):.1f} | {st.pstdev(c):.1f}" for c in cols)
        print(f"| {e} | {e % a.modes} | {len(v)} | {stats} |")
    if alls:
        cols = list(zip(*alls))
        stats = " | ".join(f"{st.mean(c):.1f} | {st.pstdev(c):.1f}" for c in cols)
        print(f"| all | - | {len(alls)} | {stats} |")


if __name__ == "__main__":
    main()
