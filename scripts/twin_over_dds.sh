#!/usr/bin/env bash
# Twin-in-the-loop over Cyclone DDS against the in-process evaluation (issue 9):
# `gendp twin-node` and `gendp deploy` run as two processes on loopback (their own domain),
# on the same seeds as `gendp eval` of the same policy file; writes results/dds/<name>.md
# with both per-seed outcomes and the agreement.
#
#   scripts/twin_over_dds.sh [POLICY] [SPLIT] [SEED] [EPISODES]
#   default: policies/hang_mug.safetensors test 200000 10
# Environment: GENDP (default build/bin/gendp), DOMAIN (DDS domain id, default 91).
set -euo pipefail
cd "$(dirname "$0")/.."
GENDP=${GENDP:-build/bin/gendp}
POLICY=${1:-policies/hang_mug.safetensors}
SPLIT=${2:-test}
SEED=${3:-200000}
EPISODES=${4:-10}
DOMAIN=${DOMAIN:-91}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
name=$(basename "$POLICY" .safetensors)_${SPLIT}_${SEED}_${EPISODES}
out=results/dds
work=$(mktemp -d)
trap 'kill "$deploy_pid" 2>/dev/null || true; rm -rf "$work"' EXIT
mkdir -p "$out"
# The task and the twin camera rig are the ones the policy was trained with (its metadata:
# the task config, and gendp.camera_rig when the demonstrations' rig was recorded).
read -r task rig < <(python3 -c '
import json, struct, sys
f = open(sys.argv[1], "rb"); n = struct.unpack("<Q", f.read(8))[0]
meta = json.loads(f.read(n))["__metadata__"]
cfg = meta["gendp.task_config"]
task = next(l.split(":", 1)[1].strip() for l in cfg.splitlines() if l.startswith("task:"))
print(task, meta.get("gendp.camera_rig", "front"))
' "$POLICY")

t0=$SECONDS
"$GENDP" deploy --policy "$POLICY" --domain "$DOMAIN" --loopback --threads 1 --seed "$SEED" \
  --seconds 3600 > "$work/deploy.log" 2>&1 &
deploy_pid=$!
"$GENDP" twin-node --task "$task" --split "$SPLIT" --seed "$SEED" --episodes "$EPISODES" \
  --camera-rig "$rig" --domain "$DOMAIN" --loopback | tee "$work/twin.log"
kill -INT "$deploy_pid"
wait "$deploy_pid" || true
dds_s=$((SECONDS - t0))
t0=$SECONDS
"$GENDP" eval --policy "$POLICY" --split "$SPLIT" --episodes "$EPISODES" --seed-start "$SEED" \
  --videos 0 --threads 1 --out "$work/eval" | tail -n 1
eval_s=$((SECONDS - t0))

python3 - "$work" "$out/$name.md" "$POLICY" "$SPLIT" "$dds_s" "$eval_s" <<'EOF'
import json, re, sys
work, md, policy, split, dds_s, eval_s = sys.argv[1:]
twin = {}
for line in open(f"{work}/twin.log"):
    m = re.match(r"twin-node episode seed (\d+): (SUCCESS|failure) after (\d+) steps; executed (\d+), held (\d+)", line)
    if m:
        twin[int(m[1])] = (m[2] == "SUCCESS", int(m[4]), int(m[5]))
ev = json.load(open(f"{work}/eval/eval.json"))
deploy = [l.strip() for l in open(f"{work}/deploy.log") if l.startswith("deploy finished")]
rows, agree = [], 0
for r in ev["runs"]:
    t = twin.get(r["seed"])
    same = t is not None and t[0] == r["success"]
    agree += same
    rows.append(f"| {r['seed']} | {r['instance']} | {'success' if r['success'] else 'failure'} | "
                + (f"{'success' if t[0] else 'failure'} | {t[1]} / {t[2]}" if t else "missing | -")
                + f" | {'yes' if same else 'no'} |")
n = len(ev["runs"])
s_eval = sum(r["success"] for r in ev["runs"])
s_dds = sum(t[0] for t in twin.values())
with open(md, "w") as f:
    f.write(f"# Twin over DDS vs in-process eval: `{policy}`, {split} instances\n\n")
    f.write(f"Backbone **{ev['backbone']}**. Command: `scripts/twin_over_dds.sh {policy} {split} "
            f"{ev['seed_start']} {n}` (gendp twin-node + gendp deploy as two processes, loopback).\n\n")
    f.write(f"- in-process `gendp eval`: **{s_eval} / {n}** ({eval_s} s)\n")
    f.write(f"- over DDS (twin-node + deploy): **{s_dds} / {len(twin)}** ({dds_s} s)\n")
    f.write(f"- same outcome per seed: {agree} / {n}\n")
    if deploy:
        f.write(f"- deploy: {deploy[-1]}\n")
    f.write("\n| seed | instance | eval | over DDS | executed / held steps | same |\n|---|---|---|---|---|---|\n")
    f.write("\n".join(rows) + "\n")
print(open(md).read())
EOF
