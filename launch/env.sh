# Sourced by the launch scripts: the environment pmps runs in.
# PETSC_DIR lets Debian's petsc4py find PETSc without petsc-dev: the newest real-scalar
# PETSc installed (Debian 12: 3.18, Ubuntu 24.04: 3.19, Debian 13: 3.22; the same search
# as pmps/ppe.py's when PETSC_DIR is unset).
if [ -z "${PETSC_DIR:-}" ]; then
  PETSC_DIR="$(printf '%s\n' /usr/lib/petscdir/petsc*/*-real | sort -V | tail -n 1)"
  if [ -d "$PETSC_DIR" ]; then
    export PETSC_DIR
  else
    unset PETSC_DIR
    echo "pmps: no PETSc found (no /usr/lib/petscdir/petsc*/*-real, PETSC_DIR unset): install python3-petsc4py (launch/setup does) or set PETSC_DIR" >&2
  fi
fi
# OpenMPI refuses to run as root unless told it may (containers, CI).
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
# One thread per rank: numba and BLAS must not oversubscribe the cores MPI already uses.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" NUMBA_NUM_THREADS="${NUMBA_NUM_THREADS:-1}"
# Quiet OpenMPI's warnings about missing high-speed fabrics on laptops.
export OMPI_MCA_btl_vader_single_copy_mechanism="${OMPI_MCA_btl_vader_single_copy_mechanism:-none}"
# One line per error: no mpirun boilerplate after a rank's non-zero exit or MPI_Abort
# (pmps prints the reason itself); a rank killed by a signal then shows only in mpirun's
# exit status (137: SIGKILL, e.g. out of memory).  OMPI_MCA_orte_execute_quiet=0 brings
# mpirun's messages back.
export OMPI_MCA_orte_execute_quiet="${OMPI_MCA_orte_execute_quiet:-1}"
