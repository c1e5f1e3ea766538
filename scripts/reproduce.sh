#!/usr/bin/env bash
# The whole twin experiment of issue 8 (the seed's Table 2), end to end, resumable:
#   demonstrations -> fields (cached) -> training of Ours and Ours w/o semantics -> closed-loop
#   evaluation on seen (train) and unseen (test) instances -> results/eval/TABLE.md + README.
# Every stage skips work that is already done (episodes present, run folders with a
# policy.safetensors, eval folders with an eval.json) and training resumes from its last
# checkpoint, so an interrupted run is continued by running this again.
#
#   scripts/reproduce.sh                      # everything (hours on 2 cores)
#   TASKS=insert_pencil scripts/reproduce.sh  # one task
# Environment: GENDP (binary, default build/bin/gendp), EPISODES_EVAL (default 50),
# THREADS (libtorch threads for training, default 2), STEPS (optimiser steps, default 10000:
# the task configs keep 3000, the budget of the 60-minute training target, but the committed
# policies use 10000: Insert Pencil open-loop chunk error 31 mm at 3000, 20 mm at 10000),
# OMP_WAIT_POLICY (default passive: a
# spinning OpenMP team collapses when the machine runs anything else).
# SAMPLER (default "ddpm 100"): the sampler written into the evaluated F16 files (gendp bundle
# --set): DDPM with 100 steps is the authors' sampler in simulation (spec §5); the task configs
# keep DDIM-16 for the validation during training and for the robot's latency budget. Same
# weights and seeds, all eight table evaluations: DDIM-16 -> DDPM-100 turned 60 seeds from
# failure to success and 32 the other way (results/experiments/sampler_ddim16_vs_ddpm100/).
# Seeds: demonstrations 0.. (gendp collect keeps the successful ones), seen-instance eval
# 100000.., unseen-instance eval 200000.. (disjoint from the demonstrations).
set -euo pipefail
cd "$(dirname "$0")/.."
GENDP=${GENDP:-build/bin/gendp}
TASKS=${TASKS:-"hang_mug insert_pencil"}
EPISODES_EVAL=${EPISODES_EVAL:-50}
THREADS=${THREADS:-2}
STEPS=${STEPS:-10000}
read -r SAMPLER_KIND SAMPLER_STEPS <<< "${SAMPLER:-ddpm 100}"
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
declare -A DEMOS=([hang_mug]=200 [insert_pencil]=100)   # spec §7 / Table 1
# Hang Mug's cameras see the handle from every side (--camera-rig around: with the default
# front rig a handle turned away is hidden; results/experiments/hang_mug_camera_rig). The rig
# goes into each file's provenance and the policy file; eval renders with it.
declare -A RIG=([hang_mug]=around [insert_pencil]=front)
# Hang Mug's oracle grips the rim opposite the handle on every seed (--grasp-mode 0; the
# default draws one of three grips per seed): one grip per mug pose is what the policy can
# learn from 200 demonstrations (80 % / 80 % against 68 % / 58 % with three,
# results/experiments/hang_mug_part_direction/).
declare -A GRASP=([hang_mug]="--grasp-mode 0" [insert_pencil]="")
# Hang Mug's demonstrations and evaluations draw the mug's yaw from the task's default, the
# authors' 90-degree window (sim_bullet/task_hang_mug.h); the folder name says so, so that
# full-circle demonstrations from before 2026-12-24 are not picked up.
declare -A DATA=([hang_mug]=data/hang_mug_window [insert_pencil]=data/insert_pencil)

stamp() { date -u +%FT%TZ; }
timed() {  # timed <label> <command...>: runs it and appends the wall time to the stage log
  local label=$1 t0=$SECONDS
  shift
  "$@"
  echo "$(stamp) $label: ${*:2} ... $((SECONDS - t0)) s" >> results/eval/stage_times.log
}
mkdir -p results/eval data runs

for task in $TASKS; do
  want=${DEMOS[$task]}
  data=${DATA[$task]}
  have=$(ls "$data"/episode_*.hdf5 2>/dev/null | wc -l || true)
  if [ "$have" -lt "$want" ]; then
    # The oracle succeeds ~95-100 %: collect a margin of seeds, keep the first $want files.
    timed collect "$GENDP" collect --task "$task" --split train --episodes $((want + want / 10 + 5)) \
      --seed-start 0 --camera-rig "${RIG[$task]}" ${GRASP[$task]} --out "$data"
  fi
  # Exactly the first $want successful seeds form the dataset.
  mkdir -p "${data}_demos"
  ls -v "$data" | grep '^episode_.*\.hdf5$' | head -n "$want" | while read -r f; do
    ln -sf "$(realpath "$data/$f")" "${data}_demos/$f"
  done
  for variant in "" _no_semantics; do
    run=runs/$task$variant
    if [ ! -f "$run/policy.safetensors" ]; then
      resume=""
      [ -d "$run/checkpoints" ] && [ -n "$(ls "$run/checkpoints" 2>/dev/null)" ] && resume=--resume
      timed train "$GENDP" train --config "configs/$task$variant.yaml" --data "${data}_demos" \
        --out "$run" --set train.threads="$THREADS" --set train.steps="$STEPS" $resume
    fi
    # The F16 file is what the table evaluates, so every number is a bundled file's; Ours is
    # committed (policies/<task>.safetensors), the ablation's stays in its run folder.
    bundled=policies/$task.safetensors
    [ -n "$variant" ] && bundled=$run/policy_f16.safetensors
    [ -f "$bundled" ] || "$GENDP" bundle --policy "$run/policy.safetensors" --out "$bundled" \
      --set policy.diffusion.sampler="$SAMPLER_KIND" \
      --set policy.diffusion.num_inference_steps="$SAMPLER_STEPS"
    for split in train test; do
      out=results/eval/$task${variant}_$split
      seed=$([ "$split" = train ] && echo 100000 || echo 200000)
      if [ ! -f "$out/eval.json" ]; then
        timed eval "$GENDP" eval --policy "$bundled" --split "$split" --threads 1 \
          --episodes "$EPISODES_EVAL" --seed-start "$seed" --videos 1 --out "$out"
      fi
    done
  done
done
python3 scripts/results_table.py results/eval README.md
