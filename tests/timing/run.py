#!/usr/bin/env python3
"""Runs every <build>/timing/*_timing program under callgrind and reports instructions per
frame: median, min, max and spread. Fails if a program's declared spread limit is exceeded.
Usage: run.py BUILD_TIMING_DIR OUT_DIR [program-args...]"""
import glob, os, re, shlex, statistics, subprocess, sys, tempfile

def frame_counts(outdir, prog):
    counts = []
    for f in sorted(glob.glob(os.path.join(outdir, "callgrind.out.*")),
                    key=lambda p: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", p)]):
        label, total = None, None
        with open(f) as fh:
            for line in fh:
                if line.startswith("desc: Trigger: Client Request: "):
                    label = line.split("Client Request: ", 1)[1].strip()
                elif line.startswith("summary:") or line.startswith("totals:"):
                    total = int(line.split()[1])
        if label is not None and total is not None:
            counts.append((label, total))
    return counts

def main():
    bindir, out = sys.argv[1], sys.argv[2]
    extra = sys.argv[3:]
    os.makedirs(out, exist_ok=True)
    progs = sorted(glob.glob(os.path.join(bindir, "*_timing")))
    if not progs:
        print("no timing programs in", bindir); return 1
    failed = False
    for prog in progs:
        name = os.path.basename(prog)
        with tempfile.TemporaryDirectory() as tmp:
            cmd = ["valgrind", "--tool=callgrind", "--dump-instr=no", "--collect-atstart=yes",
                   f"--callgrind-out-file={tmp}/callgrind.out.%p", prog] + extra
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                print(r.stdout, r.stderr); print(f"{name}: exit {r.returncode}"); return 1
            m = re.search(r"timing-spread-limit-percent (\S+)", r.stdout)
            limit = float(m.group(1)) if m else -1.0
            counts = frame_counts(tmp, prog)
        if not counts:
            print(f"{name}: no frames dumped"); return 1
        values = [c for _, c in counts]
        med = statistics.median(values)
        spread = 100.0 * (max(values) - min(values)) / med
        ok = limit < 0 or spread <= limit
        failed |= not ok
        lines = [f"# {name}: instructions per frame (callgrind)", "",
                 f"command: `{' '.join(shlex.quote(c) for c in cmd[:4] + [prog] + extra)}`", "",
                 f"frames: {len(values)}  median: {med:.0f}  min: {min(values)}  max: {max(values)}"
                 f"  spread (max-min)/median: {spread:.3f} %  limit: "
                 + (f"{limit:.3f} %" if limit >= 0 else "report only")
                 + ("" if ok else "  **EXCEEDED**"), "", "| frame | instructions |", "|---|---|"]
        lines += [f"| {l} | {c} |" for l, c in counts]
        with open(os.path.join(out, name + ".md"), "w") as fh:
            fh.write("\n".join(lines) + "\n")
        print(lines[4])
        print(f"{name}: {'ok' if ok else 'FAILED'} -> {os.path.join(out, name + '.md')}")
    return 1 if failed else 0

if __name__ == "__main__":
    sys.exit(main())
