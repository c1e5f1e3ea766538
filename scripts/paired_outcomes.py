#!/usr/bin/env python3
"""Paired comparison of evaluations on the same seeds (e.g. one policy, two samplers).

    scripts/paired_outcomes.py BEFORE/eval.json AFTER/eval.json [BEFORE2 AFTER2 ...]

Per pair: successes before and after, and the seeds whose outcome differs (discordant pairs:
failure -> success, success -> failure). Over all pairs: the two-sided exact sign test
(McNemar's exact test) on the pooled discordant pairs, i.e. the probability of a split at least
this uneven if the change made no difference.
"""
import json
import sys
from math import comb


def runs(path):
    with open(path) as f:
        d = json.load(f)
    return d, {r["seed"]: bool(r["success"]) for r in d["runs"]}


def sign_test(k, n):
    """Two-sided exact binomial test, p = 0.5, k successes of n."""
    if n == 0:
        return 1.0
    tail = sum(comb(n, i) for i in range(0, min(k, n - k) + 1)) / 2**n
    return min(1.0, 2 * tail)


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.exit(__doc__)
    up = down = 0
    print("| before | after | seeds | successes before | after | fail -> success | success -> fail |")
    print("|---|---|---|---|---|---|---|")
    for a, b in zip(argv[0::2], argv[1::2]):
        da, ra = runs(a)
        db, rb = runs(b)
        if set(ra) != set(rb):
            sys.exit(f"{a} and {b} ran different seeds")
        u = sum(1 for s in ra if not ra[s] and rb[s])
        d = sum(1 for s in ra if ra[s] and not rb[s])
        up, down = up + u, down + d
        print(f"| {a} ({da['sampler']}) | {b} ({db['sampler']}) | {len(ra)} | "
              f"{sum(ra.values())} | {sum(rb.values())} | {u} | {d} |")
    print(f"\npooled: {up} fail -> success, {down} success -> fail; "
          f"two-sided exact sign test p = {sign_test(up, up + down):.2g}")


if __name__ == "__main__":
    main(sys.argv[1:])
