#!/bin/bash
# popsynth SPH worker job array: giant impacts handed to SPH by formation runs (table
# `impacts`). Each task runs one SPH job at a time on all the CPUs Slurm gives it (the SPH
# engine is thread-parallel), so ask for CPUs per task, not tasks. Submit with (README.md):
#   POPSYNTH_DB=postgres://popsynth@dbhost/popsynth sbatch --array=1-8 --cpus-per-task=16 deploy/slurm/sph-worker.sbatch
# Memory: a few kB per particle, plus 0.6 kB per particle for each checkpoint in flight; add
# --mem-per-cpu where the site requires it.
#SBATCH --job-name=popsynth-sph
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
# TERM 300 s before the limit: an SPH slice (one step, or one body's relaxation) must end
# before the worker can checkpoint, and relaxing a large body takes minutes.
#SBATCH --signal=B:TERM@300
#SBATCH --output=popsynth-sph-%A_%a.out
set -euo pipefail

: "${POPSYNTH_DB:?set POPSYNTH_DB to the PostgreSQL URL (exported to the job by sbatch)}"
export HDF5_USE_FILE_LOCKING=FALSE
# One SPH job per task, threaded over the task's CPUs.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"

worker="${POPSYNTH_WORKER:-popsynth-worker}"
task="${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-local}}_${SLURM_ARRAY_TASK_ID:-0}"

exec "$worker" \
    --db "$POPSYNTH_DB" \
    --kinds sph \
    --concurrency 1 \
    --lease "${POPSYNTH_SPH_LEASE:-600s}" \
    --checkpoint-every "${POPSYNTH_SPH_CHECKPOINT_EVERY:-600s}" \
    --idle-exit "${POPSYNTH_IDLE_EXIT:-300s}" \
    --worker-id "slurm-sph-${task}-$(hostname -s)" \
    ${POPSYNTH_WORKER_ARGS:-}
