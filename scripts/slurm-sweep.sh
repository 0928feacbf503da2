#!/usr/bin/env bash
# A robustness map too big for one machine, as a Slurm job array: each array task runs one
# shard of the study into its own part, and a last job merges the parts into the report
# `auvlab sweep … --out robustness.csv` would write on one machine, byte for byte.
#
#   sbatch scripts/slurm-sweep.sh                 # 8 shards (the --array line below)
#   sbatch --dependency=afterok:JOBID --wrap \
#     'auvlab merge part-*.jsonl --out robustness.csv'
#
# A task that is killed (time limit, preemption) or requeued keeps every run it finished:
# `--resume` continues its part, so resubmitting the array (or `scontrol requeue`) only runs
# what is missing. Progress lines go to the task's standard error (slurm-JOBID_TASK.out
# unless --error says otherwise), every AUVLAB_PROGRESS_SECS seconds.
#
#SBATCH --job-name=auvlab-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --requeue
set -euo pipefail

N=8 # must match --array=1-N
export AUVLAB_PROGRESS_SECS=${AUVLAB_PROGRESS_SECS:-60}
auvlab sweep --config my.json --x delay=0:2:101 --y lambda=0.1:3:100 \
  --shard "$SLURM_ARRAY_TASK_ID/$N" --out "part-$SLURM_ARRAY_TASK_ID.jsonl" --resume \
  --threads "${SLURM_CPUS_PER_TASK:-1}"
