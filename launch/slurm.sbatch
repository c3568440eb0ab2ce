#!/bin/bash
# SLURM batch template for pmps: the same case file as on a laptop, more ranks.
# Copy, edit the #SBATCH lines for your cluster, then:  sbatch launch/slurm.sbatch cases/dam_break.yaml
#
#SBATCH --job-name=pmps
#SBATCH --nodes=1
#SBATCH --ntasks=16              # MPI ranks: one per core; pmps cuts the domain into 16 slabs
#SBATCH --cpus-per-task=1        # pmps ranks are single-threaded
#SBATCH --time=02:00:00
#SBATCH --output=pmps-%j.log
set -euo pipefail
CASE="${1:-cases/hydrostatic.yaml}"
shift || true
cd "${SLURM_SUBMIT_DIR:-.}"
# On a Debian machine launch/setup installs everything; on a cluster, load modules that
# give PETSc (with hypre), petsc4py, mpi4py, parallel h5py, numba instead, e.g.
#   module load petsc/3.18 py-petsc4py py-mpi4py py-h5py-mpi py-numba
[ -x .venv/bin/python ] || launch/setup
. launch/env.sh
# Output goes to runs/<case>-<jobid>; probes.csv and summary.json are written as it runs.
# A job that hit its time limit goes on from its last frame in a new job:
#   sbatch launch/slurm.sbatch cases/dam_break.yaml --out runs/dam_break-1234 --restart
out="runs/$(basename "$CASE" .yaml)-${SLURM_JOB_ID:-local}"
srun .venv/bin/python -m pmps "$CASE" --out "$out" "$@"
