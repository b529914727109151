#!/usr/bin/env bash
# One shard of `wrt experiment` per task of a Slurm job array (docs/experiment.md#shards). All
# tasks write into one folder; merge it once the array has finished:
#
#   wrt tables --object pitcher                 # once, into a cache every node reads (--cache)
#   mkdir -p experiment-shards
#   sbatch --array=1-8 launch-scripts/slurm-experiment.sbatch
#   wrt experiment merge experiment-shards --out experiment-out
#
# The array must count from 1 in steps of 1 (task K of N runs `--shard K/N`). Settings come from
# the environment (sbatch passes it on): OBJECT, TRIALS (per cell, over all shards), SEED, OUT,
# WRT (the binary). launch-scripts/smoke runs this file for K = 1..3 with SLURM_ARRAY_TASK_ID
# and SLURM_ARRAY_TASK_COUNT set by hand, so the command below is the one CI checks.
#SBATCH --job-name=wrt-experiment
#SBATCH --cpus-per-task=4
#SBATCH --output=experiment-shards/slurm-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?not set: submit with sbatch --array=1-N}"
: "${SLURM_ARRAY_TASK_COUNT:?not set: submit with sbatch --array=1-N}"
# rayon would otherwise start a thread per core of the node, not per core of the allocation
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
"${WRT:-wrt}" experiment --object "${OBJECT:-pitcher}" --trials "${TRIALS:-1000}" \
    --seed "${SEED:-1}" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
    --out "${OUT:-experiment-shards}"
