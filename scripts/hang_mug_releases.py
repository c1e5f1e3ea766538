#!/usr/bin/env python3
"""Where the Hang Mug policy lets go of the mug, from an evaluation's traces.

    gendp eval --policy policies/hang_mug.safetensors --split train --episodes 50 \\
        --seed-start 100000 --threads 1 --traces 50 --out OUT
    scripts/hang_mug_releases.py OUT [--episodes] [--oracle ORACLE_OUT] [--grips 55,90]

Per traced episode: the lift (the mug 3 cm above where it started), the release (the gripper
width 5 mm above its smallest in the five steps after the lift), and whether the mug was in
the success criterion's box at the release (height in (0.1, 0.3) m, within 0.1 m in xy of the
holder at the tree's origin, sim_bullet/task_hang_mug.h). Prints the counts (the releases
outside the box split at 0.2 m from the tree in xy: let go on the way, or at the tree), the spread
(interquartile range) of the TCP position at the releases in the box, and for those that ended
hanging and those that fell the median height of the mug's base and of the TCP above it, and
how the mug was turned: the angle between the handle axis (mug y, MugKeyFrames::handle_axis:
the direction a branch passes through the handle) and the branch, both projected on the table
and taken as lines (0-90 degrees; the oracle hangs the mug at ~0), at the release and at the
lift, and the grip at the lift (the TCP's x against the mug's x, 0-90 degrees: the oracle's
grasp modes give 90 and 55; also against the mug's x before the grasp, the aim: a wrist blind
to the mug's yaw lands a median 15 degrees from the nearest of them, half within 15; --grips
90 for demonstrations made with gendp collect --grasp-mode 0, one grip: blind, a median 45). --episodes adds one line per traced episode (lift and release steps, the distance from the tree). --oracle ORACLE_OUT (gendp collect --traces on
the same seeds) compares the wrist: the TCP's yaw at the lift against the oracle's on the same
seed, as lines (-90-90 degrees), summarised as the mean of cos(2 x difference) (1: the same
yaw on every seed; ~0: unrelated) and how many are within 20 degrees (unrelated: ~22 %). The orientation columns
came with the traces of twin revision 4's code after a94c0ed; older traces print positions only.
"""
import csv
import glob
import math
import os
import statistics
import sys

HOLDER_XY = (0.05, 0.22)  # HangMugTask::kTreeX, kTreeY
# The branch leaves the trunk along the tree's +x, rising 25 degrees (MugTreeParams); the tree
# stands at yaw pi (kTreeYaw), so on the table the branch runs along the world x axis.
BRANCH_YAW = math.pi


# Outside-box releases farther than this from the holder in xy were let go on the way to the
# tree (the mug dropped at or after the grasp), not at it.
FAR_FROM_TREE_M = 0.2


def rotate(q, v):
    """v turned by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz,
            v[2] + w * tz + x * ty - y * tx)


def quat(r, prefix):
    return tuple(r[f"{prefix}_q{c}"] for c in "xyzw")


def line_angle(a, b):
    """Angle in degrees between two lines of the given directions (radians), 0-90."""
    d = math.degrees(a - b) % 180.0
    return min(d, 180.0 - d)


def axis_yaw(r, prefix, axis):
    """Direction on the table (radians) of the body's axis (a unit vector in its frame)."""
    v = rotate(quat(r, prefix), axis)
    return math.atan2(v[1], v[0])


def handle_vs_branch(r):
    return line_angle(axis_yaw(r, "object", (0.0, 1.0, 0.0)), BRANCH_YAW)


def grip_angle(r):
    """How the fingers hold the mug: the angle (0-90 degrees, as lines) between the TCP's x and
    the mug's x (from the mug's axis towards the handle), both projected on the table. The
    oracle's grasp modes give 90 (the rim opposite the handle, mode 0) and 55 (35 degrees to
    either side, modes 1 and 2)."""
    return line_angle(axis_yaw(r, "tcp", (1.0, 0.0, 0.0)), axis_yaw(r, "object", (1.0, 0.0, 0.0)))


def quartiles(v):
    q = statistics.quantiles(v, n=4)
    return q[0], q[2]


def lift_index(rows):
    z0 = rows[0]["object_z"]
    return next((i for i, r in enumerate(rows) if r["object_z"] > z0 + 0.03), None)


def read_trace(path):
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(path))]


def compare_wrists(out, oracle):
    """The policy's TCP yaw at the lift against the oracle's on the same seeds (as lines)."""
    diffs = []
    for f in sorted(glob.glob(f"{out}/traces/*.csv")):
        o = os.path.join(oracle, "traces", os.path.basename(f))
        if not os.path.exists(o):
            continue
        p_rows, o_rows = read_trace(f), read_trace(o)
        lp, lo = lift_index(p_rows), lift_index(o_rows)
        if lp is None or lo is None or "tcp_qw" not in p_rows[0]:
            continue
        x = (1.0, 0.0, 0.0)
        d = math.degrees(axis_yaw(p_rows[lp], "tcp", x) - axis_yaw(o_rows[lo], "tcp", x))
        d = (d + 90.0) % 180.0 - 90.0
        diffs.append(d)
    if not diffs:
        sys.exit(f"{out}, {oracle}: no seeds lifted in both with orientation columns")
    c = sum(math.cos(math.radians(2 * d)) for d in diffs) / len(diffs)
    print(f"  wrist at the lift against the oracle's ({oracle}, {len(diffs)} seeds lifted in "
          f"both): mean cos(2 x difference) {c:.2f}, {sum(1 for d in diffs if abs(d) < 20)} "
          f"within 20 deg")


def main(out, per_episode, oracle_grips=(55.0, 90.0)):
    files = sorted(glob.glob(f"{out}/traces/*.csv"))
    if not files:
        sys.exit(f"{out}/traces: no traces (run gendp eval with --traces N)")
    lifted = released = 0
    in_box = []  # (tcp x, y, z, succeeded at the end)
    outside = []  # (xy distance from the holder, succeeded at the end) of releases outside it
    grips = []  # (grip angle at the lift, succeeded at the end) of every lifted mug
    for f in files:
        rows = read_trace(f)
        turned = "object_qw" in rows[0]
        name = os.path.basename(f)[len("episode_"):-len(".csv")]
        lift = lift_index(rows)
        if lift is None:
            continue
        lifted += 1
        if turned:
            x = (1.0, 0.0, 0.0)
            aim = line_angle(axis_yaw(rows[lift], "tcp", x), axis_yaw(rows[0], "object", x))
            grips.append((grip_angle(rows[lift]), rows[-1]["success"] > 0, aim))
        closed = min(r["gripper_width"] for r in rows[lift:lift + 5])
        rel = next((i for i in range(lift, len(rows))
                    if rows[i]["gripper_width"] > closed + 0.005), None)
        if rel is None:
            if per_episode:
                grip = f"; grip {grip_angle(rows[lift]):.0f} deg" if turned else ""
                print(f"  {name}: {'hung' if rows[-1]['success'] > 0 else 'fell'}, "
                      f"never opened after the lift{grip}")
            continue
        released += 1
        # The release row is the first with the fingers open; the turn is read one step before.
        r, held = rows[rel], rows[max(rel - 1, lift)]
        d = ((r["object_x"] - HOLDER_XY[0]) ** 2 + (r["object_y"] - HOLDER_XY[1]) ** 2) ** 0.5
        box = 0.1 < r["object_z"] < 0.3 and d < 0.1
        ok = rows[-1]["success"] > 0
        turn = (handle_vs_branch(held), handle_vs_branch(rows[lift]),
                grip_angle(rows[lift])) if turned else None
        if box:
            in_box.append((r["tcp_x"], r["tcp_y"], r["tcp_z"], ok, r["object_z"],
                           r["tcp_z"] - r["object_z"], turn))
        else:
            outside.append((d, ok))
        if per_episode:
            line = (f"  {name}: {'hung' if ok else 'fell'}, released at step {rel + 1} "
                    f"(lifted at {lift + 1}) {'in' if box else 'outside'} the box, "
                    f"{d:.2f} m from the tree in xy")
            if turn:
                line += (f"; handle {turn[0]:.0f} deg off the branch at the release, "
                         f"{turn[1]:.0f} at the lift; grip {turn[2]:.0f} deg")
            print(line)
    print(f"{len(files)} traced episodes: {lifted} lifted the mug, {released} opened the gripper "
          f"after lifting it, {len(in_box)} of those with the mug in the criterion's box, "
          f"{sum(1 for b in in_box if b[3])} of which ended in success")
    far = [o for o in outside if o[0] > FAR_FROM_TREE_M]
    near = [o for o in outside if o[0] <= FAR_FROM_TREE_M]
    print(f"  releases outside the box: {len(far)} more than {FAR_FROM_TREE_M:.1f} m from the "
          f"tree in xy (let go on the way), {sum(1 for o in far if o[1])} of which ended in "
          f"success; {len(near)} within it, {sum(1 for o in near if o[1])} of which ended in success")
    if grips:
        # Within 10 degrees of one of the oracle's grips (55, 90), or not; and under 40 (the
        # jaw line within 50 degrees of the handle's direction, which no oracle grip is).
        def nearest(a):
            return min(abs(a - g) for g in oracle_grips)
        names = " or ".join(f"{g:g}" for g in oracle_grips)
        for label, test in ((f"like the oracle's ({names} +- 10 deg)", lambda a: nearest(a) <= 10),
                            ("other", lambda a: nearest(a) > 10),
                            ("under 40 deg", lambda a: a < 40)):
            sel = [g for g in grips if test(g[0])]
            print(f"  grips at the lift {label}: {len(sel)}, {sum(1 for g in sel if g[1])} of "
                  f"them ended hanging")
        # How near the oracle's grips, against grips that ignore the mug's yaw (uniform over
        # 0-90 degrees: for 55 and 90 a median 15 deg, half within 15; for 90 alone a median
        # 45, a sixth within 15; computed below for any --grips).
        # The aim: the same angle against the mug's x where it stood before the grasp (the
        # squeeze can turn the mug in the fingers, so the grip above is what holds it, the aim
        # what the wrist went for).
        # a blind wrist: the same distances for grips uniform over 0-90 degrees
        grid = sorted(nearest(a / 100.0) for a in range(9001))
        blind = (f"median {statistics.median(grid):.0f}, "
                 f"{sum(1 for d in grid if d <= 15) / len(grid):.0%} within 15")
        for label, k in (("grips at the lift", 0), ("aim at the lift (against the mug at the start)", 2)):
            near = sorted(nearest(g[k]) for g in grips)
            print(f"  {label}, distance to the nearest oracle grip ({names}): median "
                  f"{statistics.median(near):.1f} deg, {sum(1 for d in near if d <= 15)} of "
                  f"{len(near)} within 15 deg (blind to the yaw: {blind})")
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
            turns = [b[6] for b in sel if b[6]]
            if turns:
                print(f"    handle axis off the branch: median {statistics.median(t[0] for t in turns):.0f} "
                      f"deg at the release (max {max(t[0] for t in turns):.0f}), "
                      f"{statistics.median(t[1] for t in turns):.0f} at the lift")


if __name__ == "__main__":
    argv = sys.argv[1:]
    oracle_dir = None
    if "--oracle" in argv:
        k = argv.index("--oracle")
        if k + 1 >= len(argv):
            sys.exit(__doc__)
        oracle_dir = argv[k + 1]
        del argv[k:k + 2]
    grips = (55.0, 90.0)
    if "--grips" in argv:
        k = argv.index("--grips")
        if k + 1 >= len(argv):
            sys.exit(__doc__)
        try:
            grips = tuple(float(g) for g in argv[k + 1].split(","))
        except ValueError:
            sys.exit(f"--grips {argv[k + 1]}: expected degrees separated by commas, e.g. 55,90")
        del argv[k:k + 2]
    args = [a for a in argv if a != "--episodes"]
    if len(args) != 1:
        sys.exit(__doc__)
    main(args[0], "--episodes" in argv, grips)
    if oracle_dir:
        compare_wrists(args[0], oracle_dir)
