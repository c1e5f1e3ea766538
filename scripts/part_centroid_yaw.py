#!/usr/bin/env python3
"""Does the field's handle channel give the mug's yaw? The part centroids' answer.

    gendp train --config configs/hang_mug.yaml --data DEMOS ...   # fills cache/fields
    scripts/part_centroid_yaw.py cache/fields TRACES [--floor 0.5] [--episodes 120]
    # or first frames from `gendp viz field-episode --config configs/hang_mug.yaml
    #   --episode DEMOS/episode_<seed>.hdf5 --out VIZ/episode_<seed>` (e.g. test mugs):
    scripts/part_centroid_yaw.py VIZ TRACES --viz [--floor 0.4]

On each cached demonstration's first frame, per mug channel (handle, body, rim: the field's
three), the centroid the encoder's part_centroids computes (core/policy_config.h): the mean xy
of the object points (the first 3600 of 4000) weighted by max(channel - floor, 0). The
direction from the body's centroid to the handle's is compared with the mug's yaw at step 0 of
TRACES/episode_<k>.csv (`gendp collect --traces`; the handle points along the mug's +x).
Prints the error's median, 80th percentile and maximum, how many are within 15 degrees, and
the channels' total weights W of the first episodes. Entries with 3 channels are skipped;
--episodes bounds the cache files read, in file-name order. With --viz the first argument holds
episode_<seed>/field.npy folders (float32 (6, 4000), the frame viz field-episode builds).
"""
import argparse
import glob
import math
import os
import sys

from handle_in_field import read_npy_f32
from hang_mug_releases import read_trace
from sa1_centres import OBJECT_POINTS, first_frame


def viz_frame(folder):
    """The (6, 4000) float32 field.npy that `gendp viz field-episode` writes, as channel rows."""
    v = read_npy_f32(os.path.join(folder, "field.npy"))
    if len(v) != 6 * 4000:
        sys.exit(f"{folder}/field.npy: expected float32 (6, 4000), got {len(v)} values")
    return [v[k * 4000:(k + 1) * 4000] for k in range(6)]


def centroid(ch, channel, floor):
    w_sum = sx = sy = 0.0
    for i in range(OBJECT_POINTS):
        w = max(0.0, ch[channel][i] - floor)
        w_sum += w
        sx += w * ch[0][i]
        sy += w * ch[1][i]
    return (sx / w_sum, sy / w_sum, w_sum) if w_sum > 0 else (0.0, 0.0, 0.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cache")
    ap.add_argument("traces")
    ap.add_argument("--floor", type=float, default=0.5)
    ap.add_argument("--episodes", type=int, default=120)
    ap.add_argument("--viz", action="store_true",
                    help="the first argument holds viz field-episode folders episode_<seed>")
    a = ap.parse_args()
    errors, weights = [], []
    pattern = "episode_*" if a.viz else "episode_*.safetensors"
    paths = sorted(glob.glob(os.path.join(a.cache, pattern)))
    if a.viz:
        paths = [p for p in paths if os.path.isdir(p)]
    for path in paths[: a.episodes]:
        ch = viz_frame(path) if a.viz else first_frame(path)
        name = os.path.basename(path).split("-")[0]
        trace = os.path.join(a.traces, name + ".csv")
        if ch is None or not os.path.exists(trace):
            continue
        r0 = read_trace(trace)[0]
        yaw = 2 * math.atan2(r0["object_qz"], r0["object_qw"])  # the mug stands upright
        handle, body, rim = (centroid(ch, c, a.floor) for c in (3, 4, 5))
        seen = math.atan2(handle[1] - body[1], handle[0] - body[0])
        errors.append(abs(math.degrees((seen - yaw + math.pi) % (2 * math.pi) - math.pi)))
        weights.append(f"{name} {handle[2]:.1f} / {body[2]:.1f} / {rim[2]:.1f}")
    if not errors:
        sys.exit(f"{a.cache}: no 6-channel cache entries with traces in {a.traces}")
    e = sorted(errors)
    print(f"{len(e)} first frames, floor {a.floor}: body-to-handle direction against the mug's "
          f"yaw: median {e[len(e) // 2]:.1f} deg, 80th percentile {e[int(0.8 * len(e))]:.1f}, "
          f"max {e[-1]:.1f}; within 15 deg: {sum(x < 15 for x in e)} / {len(e)}")
    print("errors in file order: " + " ".join(f"{x:.0f}" for x in errors))
    print("total weight W handle / body / rim, first episodes: " + "; ".join(weights[:8]))


if __name__ == "__main__":
    main()
