#!/usr/bin/env python3
"""results/eval/<task><variant>_<split>/eval.json -> results/eval/TABLE.md, and the same
table into README.md between the markers <!-- results-table:begin --> / end.

Every number comes from an eval.json written by `gendp eval` (scripts/reproduce.sh runs them);
the paper's row is the seed's Table 2 as quoted in ../shared/spec/gendp-reference.md §7.
"""
import json
import math
import os
import sys

TASKS = [("hang_mug", "Hang Mug"), ("insert_pencil", "Insert Pencil")]
VARIANTS = [("", "Ours (xyz + semantics)"), ("_no_semantics", "Ours w/o semantics (xyz)")]
PAPER = [("Paper: Ours", "95 %", "80 %", "95 %", "90 %"),
         ("Paper: Ours w/o semantics", "65 %", "85 %", "40 %", "40 %")]


def revision(r):
    """The twin revision an eval.json was measured on (sim_bullet/twin_revision.h; files
    written before gendp eval recorded it are revision 1)."""
    return r.get("twin_revision", 1)


def cell(r):
    if r is None:
        return "not run"
    lo, hi = r["wilson95"]
    return (f"{100 * r['success_rate']:.0f} % ({r['successes']}/{r['episodes']}; "
            f"95 % CI {100 * lo:.0f}-{100 * hi:.0f})")


def load_all(folder):
    out = {}
    for suffix, _ in VARIANTS:
        for task, _ in TASKS:
            for split in ("train", "test"):
                path = os.path.join(folder, f"{task}{suffix}_{split}", "eval.json")
                if os.path.exists(path):
                    with open(path) as f:
                        out[f"{task}{suffix}_{split}"] = json.load(f)
    return out


def wilson(s, n, z=1.959964):
    if n == 0:
        return 0.0, 0.0
    p = s / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def any_step_cell(r):
    """The criterion held at some step of the episode (how the authors' code scores: the
    maximum of the per-step reward, GenDP's MultiStepWrapper), from the per-run first success."""
    runs = r.get("runs", []) if r else []
    if not runs or not all("first_success_step" in x for x in runs):
        return "-"
    ever = sum(x["first_success_step"] >= 0 for x in runs)
    lo, hi = wilson(ever, len(runs))
    return f"{100 * ever / len(runs):.0f} % ({ever}/{len(runs)}; 95 % CI {100 * lo:.0f}-{100 * hi:.0f})"


HEADER = ["| policy | Hang Mug seen | Hang Mug unseen | Insert Pencil seen | Insert Pencil unseen |",
          "|---|---|---|---|---|"]


def main(folder, readme):
    rows, backbones, latency, walls, reached, any_rows = [], set(), [], [], [], []
    evals = load_all(folder)
    newest = max((revision(r) for r in evals.values()), default=1)
    older = set()  # revisions of cells measured on an older twin than the newest
    fixtures = set()  # (split, fixture); eval.json files before --fixture swapped it on test
    yaws = {}  # task -> the object yaw ranges its cells were measured on
    for suffix, label in VARIANTS:
        cells, any_cells = [], []
        for task, _ in TASKS:
            for split in ("train", "test"):
                r = evals.get(f"{task}{suffix}_{split}")
                text = cell(r)
                mark = ""
                if r and revision(r) < newest:
                    older.add(revision(r))
                    mark = " †"
                cells.append(text + mark)
                any_cells.append(any_step_cell(r) + (mark if r else ""))
                if r:
                    backbones.add(r["backbone"])
                    fixtures.add((split, r.get("fixture", split)))
                    # eval.json files before gendp eval --object-yaw drew from the full circle.
                    yaws.setdefault(task, set()).add(r.get("object_yaw_range", "[-180, 180) deg"))
                    lat = r["latency"]
                    latency.append((f"{task}{suffix}_{split}", lat["fields_per_frame"]["p50_ms"],
                                    lat["policy_step"]["p50_ms"], lat["policy_step"]["p99_ms"],
                                    r["threads"]))
                    walls.append((f"{task}{suffix}_{split}", r["wall_s"], r["episodes"]))
                    runs = r.get("runs", [])
                    if runs and all("first_success_step" in x for x in runs):
                        ever = sum(x["first_success_step"] >= 0 for x in runs)
                        oc = r.get("outcomes")  # older eval.json files have no breakdown
                        get = (lambda k: str(oc.get(k, 0))) if oc is not None else (lambda k: "-")
                        reached.append((f"{task}{suffix}_{split}", r.get("sampler", "-"),
                                        len(runs), r["successes"], ever - r["successes"],
                                        get("lifted_never_met"), get("never_lifted"),
                                        str(r["left_table"]) if "left_table" in r else "-",
                                        str(r.get("successes_held_at_end", "-"))))
        rows.append((label, *cells))
        any_rows.append((label, *any_cells))
    out = list(HEADER)
    out += ["| " + " | ".join(r) + " |" for r in rows]
    out += ["| " + " | ".join(r) + " |" for r in PAPER]
    out.append("")
    if all(f == "train" for _, f in fixtures):
        fixture_text = ("both splits use the train fixture, as in the paper (one mug tree, one "
                        "sharpener; `gendp eval --fixture test` swaps in the held-out ones)")
    else:
        fixture_text = "fixtures per split: " + ", ".join(
            f"{s} instances with the {f} fixture" for s, f in sorted(fixtures))
    out.append("Seen = train instances, seeds 100000+; unseen = test instances, seeds 200000+ "
               "(demonstrations: seeds from 0); " + fixture_text + ". Backbone: "
               + (", ".join(sorted(backbones)) if backbones else "-")
               + ". Object yaw at reset: "
               + "; ".join(f"{name} {' and '.join(sorted(yaws[task]))}"
                           for task, name in TASKS if task in yaws)
               + " (`gendp eval --object-yaw`; Hang Mug's default is the authors' 90-degree window)"
               + ". Twin results are simulated; the paper's rows are the authors' SAPIEN numbers.")
    if older:
        out.append("")
        out.append(f"† Measured on an older twin (revision {', '.join(map(str, sorted(older)))}; "
                   f"the other cells: revision {newest}, sim_bullet/twin_revision.h says what "
                   "changed): not comparable seed for seed.")
    out += ["", "Scored the way the authors' code scores (the criterion held at any step of the 400, "
            "the best step's reward; the paper's text and spec §7 say the final state, as the table "
            "above), the same episodes:", ""] + HEADER
    out += ["| " + " | ".join(r) + " |" for r in any_rows]
    if latency:
        out += ["", "| evaluation | fields p50 ms | policy step p50 ms | p99 ms | threads | wall s / episodes |",
                "|---|---|---|---|---|---|"]
        for (name, f, p50, p99, th), (_, wall, n) in zip(latency, walls):
            out.append(f"| {name} | {f:.1f} | {p50:.1f} | {p99:.1f} | {th} | {wall:.0f} / {n} |")
    if reached:
        # What happened in each episode (gendp eval's outcome, from the object's traced height
        # and the criterion per step; "-": an eval.json written before the breakdown existed).
        # "still in the hand": successes whose object the hand held at the end (the criterion
        # is where the object is, so a mug held in the box meets it without being hung; Insert
        # Pencil's oracle holds the pencil in the sharpener to the end, so there all are).
        out += ["", "| evaluation | sampler | episodes | success | of them, object still in the hand "
                "| criterion met, lost by the end | lifted, criterion never met | never lifted "
                "| object left the table |",
                "|---|---|---|---|---|---|---|---|---|"]
        for name, sampler, n, ok, lost, lifted, never, left, held in reached:
            out.append(f"| {name} | {sampler} | {n} | {ok} | {held} | {lost} | {lifted} | {never} "
                       f"| {left} |")
        out += ["", "\"Object still in the hand\": the grasp was still engaged after the last step "
                "(`successes_held_at_end`; \"-\": an eval.json written before it was counted). The "
                "criterion is where the object is, so it counts a held object. Hang Mug's oracle lets "
                "go of the mug, so a held mug is beside the branch, not hung on it. Insert Pencil's "
                "oracle holds the pencil in the sharpener to the end, so there every success is held."]
    table = "\n".join(out) + "\n"
    with open(os.path.join(folder, "TABLE.md"), "w") as f:
        f.write("# Twin success rates (generated by scripts/results_table.py)\n\n" + table)
    if readme and os.path.exists(readme):
        text = open(readme).read()
        b, e = "<!-- results-table:begin -->", "<!-- results-table:end -->"
        if b in text and e in text:
            head, rest = text.split(b, 1)
            _, tail = rest.split(e, 1)
            with open(readme, "w") as f:
                f.write(head + b + "\n" + table + e + tail)
    print(table)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/eval",
         sys.argv[2] if len(sys.argv) > 2 else "")
