#!/usr/bin/env python3
"""Where the point encoder's first set abstraction looks, on the Hang Mug field's first frames.

    gendp train --config configs/hang_mug.yaml --data DEMOS ...   # fills cache/fields
    scripts/sa1_centres.py cache/fields TRACES [--npoint 128] [--episodes 12]

The SA1 centres are farthest point sampling over the frame's 4000 points, starting at index 0,
ties to the lowest index (kernels/farthest_point_sampling.h; here in float64). Each centre is
counted as the gripper's (the last 400 points, spec section 1.11), the tree's (within 13 cm
of its axis on the table), the handle's (handle channel, the first of the three mug parts,
above 0.5), the mug's (within 9 cm of where the mug stands at step 0 in TRACES/episode_<k>.csv,
`gendp collect --traces`), or other. Reads the training's field cache
(<episode>-<key>.safetensors, tensor "fields" (T, 6, 4000)); entries with 3 channels (xyz
only) are skipped; --episodes takes that many episodes in file-name order.
"""
import argparse
import glob
import json
import math
import os
import struct
import sys

from hang_mug_releases import HOLDER_XY, read_trace

OBJECT_POINTS = 3600  # N_total 4000 - N_gripper 400


def first_frame(path):
    """Channels of frame 0 of the cache entry's "fields" (None for an xyz-only entry)."""
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        t = header["fields"]
        if t["dtype"] != "F32" or t["shape"][1] != 6:
            return None
        _, c, points = t["shape"]
        f.seek(8 + n + t["data_offsets"][0])
        v = struct.unpack(f"<{c * points}f", f.read(c * points * 4))
    return [v[k * points:(k + 1) * points] for k in range(c)]


def fps(xs, ys, zs, k):
    d = [math.inf] * len(xs)
    picked, cur = [0], 0
    for _ in range(k - 1):
        cx, cy, cz = xs[cur], ys[cur], zs[cur]
        best, cur = -1.0, 0
        for i in range(len(xs)):
            dd = (xs[i] - cx) ** 2 + (ys[i] - cy) ** 2 + (zs[i] - cz) ** 2
            if dd < d[i]:
                d[i] = dd
            if d[i] > best:
                best, cur = d[i], i
        picked.append(cur)
    return picked


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cache")
    ap.add_argument("traces")
    ap.add_argument("--npoint", type=int, default=128)
    ap.add_argument("--episodes", type=int, default=12)
    a = ap.parse_args()
    kinds = ("gripper", "tree", "handle", "mug", "other")
    total = dict.fromkeys(kinds, 0)
    done = 0
    for path in sorted(glob.glob(os.path.join(a.cache, "episode_*.safetensors"))):
        if done == a.episodes:
            break
        ch = first_frame(path)
        name = os.path.basename(path).split("-")[0]
        trace = os.path.join(a.traces, name + ".csv")
        if ch is None or not os.path.exists(trace):
            continue
        r0 = read_trace(trace)[0]
        counts = dict.fromkeys(kinds, 0)
        for i in fps(ch[0], ch[1], ch[2], a.npoint):
            x, y = ch[0][i], ch[1][i]
            if i >= OBJECT_POINTS:
                kind = "gripper"
            elif math.hypot(x - HOLDER_XY[0], y - HOLDER_XY[1]) < 0.13:
                kind = "tree"
            elif ch[3][i] > 0.5:
                kind = "handle"
            elif math.hypot(x - r0["object_x"], y - r0["object_y"]) < 0.09:
                kind = "mug"
            else:
                kind = "other"
            counts[kind] += 1
        print(name + ": " + ", ".join(f"{k} {counts[k]}" for k in kinds))
        for k in kinds:
            total[k] += counts[k]
        done += 1
    if not done:
        sys.exit(f"{a.cache}: no 6-channel cache entries with traces in {a.traces}")
    print(f"{done} first frames, {a.npoint} centres each; mean per frame: " +
          ", ".join(f"{k} {total[k] / done:.1f}" for k in kinds))


if __name__ == "__main__":
    main()
