#!/usr/bin/env bash
# A Monte Carlo study as a Slurm array job: each task runs its shard of the study and
# writes OUT/shard-IIIII-of-KKKKK.parquet; `spinsat montecarlo merge OUT` joins them.
# spinsat takes its shard from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT.
#
#   sbatch --array=0-63 --export=ALL,CASE=unfold-te0.01,RUNS=100000,SEED=1,OUT=$PWD/mc \
#          deploy/slurm/montecarlo.sbatch
#   # when every task is done (or chain it: sbatch --dependency=afterok:JOBID …):
#   spinsat montecarlo merge "$OUT"
#
# Every run is independent and draws only from (SEED, run index): the same study on 4
# tasks or on 64 gives the same merged table, byte for byte.
#SBATCH --job-name=spinsat-mc
#SBATCH --cpus-per-task=1
#SBATCH --mem=500M
#SBATCH --time=01:00:00
set -euo pipefail
: "${CASE:?set CASE, e.g. unfold-te0.01}"
: "${RUNS:?set RUNS, the number of runs of the whole study}"
: "${OUT:?set OUT, the output folder every task shares}"
SEED="${SEED:-1}"
SPINSAT="${SPINSAT:-spinsat}"
# One thread per task: Slurm gives each task its CPUs; rayon uses them.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
exec "$SPINSAT" montecarlo --case "$CASE" --runs "$RUNS" --seed "$SEED" --out "$OUT" ${SPINSAT_ARGS:-}
