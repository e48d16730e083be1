#!/usr/bin/env bash
# An edhdp sweep as a Slurm job array: each array element runs one shard of the sweep.
#
#   sbatch --array=1-N [sbatch options] scripts/slurm/sweep.sbatch OUT_DIR [SWEEP ARGUMENTS...]
#
# Element I of the array runs
#
#   edhdp sweep SWEEP ARGUMENTS... --shard I/N --out OUT_DIR/shard-I.json \
#       --threads $SLURM_CPUS_PER_TASK --resume
#
# and, once every element has finished, `edhdp merge OUT_DIR/shard-*.json --out sweep.json`
# joins the shards into the file an unsharded `edhdp sweep` with the same arguments writes
# (the same bits in every deterministic field; merge refuses a missing or unfinished shard,
# naming it). Arguments:
#
#   OUT_DIR            the folder of the shard files (created; relative to the submit folder)
#   SWEEP ARGUMENTS    `edhdp sweep`'s own (e.g. --plant linear --seeds 100); not --shard,
#                      --out or --threads, which this script sets
#
# Environment (sbatch passes the submitting shell's environment to the job):
#
#   EDHDP         the edhdp binary [default: edhdp on PATH]
#   EDHDP_SHARDS  N, the number of shards [default: SLURM_ARRAY_TASK_COUNT]; set it when
#                 resubmitting some elements only, e.g. after element 2 of 4 failed:
#                 EDHDP_SHARDS=4 sbatch --array=2 scripts/slurm/sweep.sbatch OUT_DIR ARGS...
#                 (the rerun resumes the element's checkpoint: the cells it had finished)
#
# Threads: --threads is SLURM_CPUS_PER_TASK (sbatch --cpus-per-task, default 1). The results
# do not depend on the number of threads or of shards. On a real cluster add a partition and a
# time limit: sbatch -p PARTITION --time=1:00:00 --cpus-per-task=8 --array=1-16 ...
#
#SBATCH --job-name=edhdp-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=edhdp-sweep-%A_%a.out
set -euo pipefail

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "sweep.sbatch: not an array element: submit it with sbatch --array=1-N" >&2
    exit 2
fi
if [ $# -lt 1 ]; then
    echo "usage: sbatch --array=1-N sweep.sbatch OUT_DIR [SWEEP ARGUMENTS...]" >&2
    exit 2
fi
out_dir=$1
shift
index=$SLURM_ARRAY_TASK_ID
count=${EDHDP_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?}}
if [ "$index" -lt 1 ] || [ "$index" -gt "$count" ]; then
    echo "sweep.sbatch: array element $index is not in 1..$count (shards are numbered from 1;" \
        "when resubmitting some elements only, set EDHDP_SHARDS to the number of shards)" >&2
    exit 2
fi
mkdir -p "$out_dir"
echo "edhdp sweep shard $index/$count on $(hostname -s), ${SLURM_CPUS_PER_TASK:-1} thread(s)"
exec "${EDHDP:-edhdp}" sweep "$@" \
    --shard "$index/$count" \
    --out "$out_dir/shard-$index.json" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --resume
