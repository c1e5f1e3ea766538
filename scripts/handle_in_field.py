#!/usr/bin/env python3
"""How often the mug's handle is in the Hang Mug field, by where the handle points.

    for k in SEEDS; do gendp viz field-episode --config configs/hang_mug.yaml \\
        --episode data/hang_mug/episode_$k.hdf5 --out FIELDS/episode_$k; done
    gendp collect --task hang_mug --split train --episodes N --seed-start 0 --no-images \\
        --traces N --out TRACES
    scripts/handle_in_field.py FIELDS TRACES [--threshold 0.5] [--min-points 5]

FIELDS/episode_<seed>/field.npy is the (3 + 3, 4000) field of the episode's first frame
(`gendp viz field-episode` writes it; channel 0 of the three mug parts is the handle,
configs/refs/hang_mug_twin_parts.npy). TRACES holds the oracle's traces of the same seeds
(`gendp collect --traces`: the mug's pose at step 0; a demonstration episode_<k> is seed k).
Per seed: the field's object points (not the gripper's) away from the tree (13 cm of its axis)
whose handle channel exceeds --threshold, and the handle's direction on the table (the mug's
+x, sim_bullet/mug_model.h) against the direction from the mug to the middle of the camera
rig (sim_bullet/camera_rig.h: all four cameras stand on the +x side of the workspace). Prints
in 45-degree bins how many first frames have at least --min-points such points: where the
handle is hidden, the field cannot tell the mug's yaw. The bins are against the default
("front") rig's direction whatever rig the fields were rendered with (`gendp collect
--camera-rig`), so two rigs' counts compare bin by bin.
"""
import argparse
import math
import os
import struct
import sys

# The trace reader, the tree's place and a body axis's direction on the table, as the release
# analysis has them (run from scripts/, so its folder is on the path).
from hang_mug_releases import HOLDER_XY, axis_yaw, read_trace

# Mean of the four cameras' xy (CameraRigConfig: target (0, 0.1), radius 0.7, azimuth +-55).
RIG_XY = (0.7 * math.cos(math.radians(55.0)), 0.1)
OBJECT_POINTS = 3600  # N_total 4000 - N_gripper 400 (spec section 1.11)


def read_npy_f32(path):
    b = open(path, "rb").read()
    if b[:6] != b"\x93NUMPY":
        sys.exit(f"{path}: not a .npy file")
    header_len = struct.unpack("<H", b[8:10])[0]
    header = b[10:10 + header_len].decode()
    if "'<f4'" not in header:
        sys.exit(f"{path}: expected float32")
    data = b[10 + header_len:]
    return struct.unpack(f"<{len(data) // 4}f", data)


def handle_points(path, threshold):
    v = read_npy_f32(path)
    n = len(v) // 6
    x, y, handle = v[0:n], v[n:2 * n], v[3 * n:4 * n]
    return sum(1 for i in range(min(n, OBJECT_POINTS))
               if math.hypot(x[i] - HOLDER_XY[0], y[i] - HOLDER_XY[1]) >= 0.13
               and handle[i] > threshold)


def mug_at_start(trace):
    r = read_trace(trace)[0]
    return r["object_x"], r["object_y"], axis_yaw(r, "object", (1.0, 0.0, 0.0))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fields")
    ap.add_argument("traces")
    ap.add_argument("--threshold", type=float, default=0.5)
    ap.add_argument("--min-points", type=int, default=5)
    a = ap.parse_args()
    bins = {}
    for name in sorted(os.listdir(a.fields)):
        field = os.path.join(a.fields, name, "field.npy")
        trace = os.path.join(a.traces, "traces", name + ".csv")
        if not (os.path.exists(field) and os.path.exists(trace)):
            continue
        mx, my, handle_yaw = mug_at_start(trace)
        to_rig = math.atan2(RIG_XY[1] - my, RIG_XY[0] - mx)
        rel = math.degrees(math.remainder(handle_yaw - to_rig, 2 * math.pi))
        b = min(int((rel + 180.0) // 45.0), 7)
        bins.setdefault(b, []).append(handle_points(field, a.threshold))
    if not bins:
        sys.exit(f"{a.fields}, {a.traces}: no seed with both a field and a trace")
    total = sum(len(v) for v in bins.values())
    seen = sum(1 for v in bins.values() for c in v if c >= a.min_points)
    print(f"{total} first frames, {seen} with >= {a.min_points} points of handle channel > "
          f"{a.threshold}")
    print("| handle direction against the cameras' | frames | with the handle | median points |")
    print("|---|---|---|---|")
    for b in sorted(bins):
        v = sorted(bins[b])
        print(f"| {b * 45 - 180} to {b * 45 - 135} deg | {len(v)} | "
              f"{sum(1 for c in v if c >= a.min_points)} | {v[len(v) // 2]} |")


if __name__ == "__main__":
    main()
