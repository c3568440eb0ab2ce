# Sourced by the launch scripts: the environment pmps runs in.
# PETSC_DIR lets Debian's petsc4py find PETSc without petsc-dev.
export PETSC_DIR="${PETSC_DIR:-/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real}"
# OpenMPI refuses to run as root unless told it may (containers, CI).
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
# One thread per rank: numba and BLAS must not oversubscribe the cores MPI already uses.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" NUMBA_NUM_THREADS="${NUMBA_NUM_THREADS:-1}"
# Quiet OpenMPI's warnings about missing high-speed fabrics on laptops.
export OMPI_MCA_btl_vader_single_copy_mechanism="${OMPI_MCA_btl_vader_single_copy_mechanism:-none}"
