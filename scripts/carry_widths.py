#!/usr/bin/env python3
"""How wide the gripper holds the object while carrying it, per episode outcome.

    python3 scripts/carry_widths.py DIR [DIR ...]

DIR: a gendp eval folder (eval.json + traces/, gendp eval --traces N). For each traced episode
whose object rose more than 5 cm above its start: the median gripper opening over those steps
(object inside the twin's table bounds). The twin's pencils are 7-9.6 mm thick, so a pencil held
square between the pads reads ~4-10 mm; much more means it is held askew, turned from the
fingers (tests/sim/oracle_test.cpp, Oracle.InsertPencilOpeningAgainstGraspErrors).
"""
import csv
import json
import os
import statistics
import sys

RISE_M = 0.05
ASKEW_M = 0.015


def carried_width(path):
    rows = list(csv.DictReader(open(path)))
    if not rows:
        return None
    z0 = float(rows[0]["object_z"])
    w = [float(r["gripper_width"]) for r in rows
         if z0 + RISE_M < float(r["object_z"]) < 10.0]
    return statistics.median(w) if w else None


def main(dirs):
    for d in dirs:
        runs = json.load(open(os.path.join(d, "eval.json")))["runs"]
        by = {True: [], False: []}
        never = {True: 0, False: 0}
        for r in runs:
            if not r["trace"]:
                continue
            w = carried_width(r["trace"])
            if w is None:
                never[r["success"]] += 1
            else:
                by[r["success"]].append(w * 1000.0)
        print(f"## {d}\n")
        print("| outcome | carried | median opening (mm) | held askew (> 15 mm) | openings (mm) |")
        print("|---|---|---|---|---|")
        for ok in (True, False):
            ws = sorted(by[ok])
            med = f"{statistics.median(ws):.1f}" if ws else "-"
            askew = sum(w > ASKEW_M * 1000.0 for w in ws)
            shown = " ".join(f"{w:.1f}" for w in ws) if not ok else "-"
            print(f"| {'success' if ok else 'failure'} | {len(ws)} (+{never[ok]} never carried) "
                  f"| {med} | {askew} | {shown} |")
        print()


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
