"""The pressure Poisson equation's linear solve: the only module that touches PETSc.

Each rank hands in the CSR rows of its own unknowns (global column numbers); they form
one distributed AIJ matrix, solved by a KSP whose options live under a prefix
(``ppe_`` by default).  Defaults are put into the PETSc options database only where the
user has not given that option, so the command line always wins (Firedrake style):

    mpirun -n 2 python -m pmps case.yaml -ppe_ksp_type gmres -ppe_pc_type gamg -ppe_ksp_monitor
"""
from __future__ import annotations

import sys

import numpy as np

DEFAULTS = {
    "ksp_type": "cg",
    "pc_type": "hypre",
    "pc_hypre_type": "boomeramg",
    "ksp_rtol": 1.0e-8,
    "ksp_max_it": 1000,
}


def init_petsc(argv):
    """Initialise petsc4py with the PETSc options of the command line (call once, first)."""
    import petsc4py
    petsc4py.init([sys.argv[0]] + list(argv))


class SolverError(RuntimeError):
    """The KSP did not converge; the message carries PETSc's reason."""


class PressureSolver:
    """A KSP for the PPE rows of all ranks.  ``solve`` is collective."""

    def __init__(self, comm, prefix="ppe_", options=None):
        from petsc4py import PETSc
        self.PETSc = PETSc
        self.comm = comm
        self.prefix = prefix
        opts = PETSc.Options()
        merged = dict(DEFAULTS)
        merged.update(options or {})
        for k, v in merged.items():
            if not opts.hasName(prefix + k):
                opts.setValue(prefix + k, _opt(v))
        self._reasons = {getattr(PETSc.KSP.ConvergedReason, n): n
                         for n in dir(PETSc.KSP.ConvergedReason) if n.isupper()}
        self.ksp = None
        self._size = None

    def matrix(self, n_local, indptr, cols, vals):
        """The assembled distributed matrix of this rank's rows (n_local of them)."""
        PETSc = self.PETSc
        A = PETSc.Mat().createAIJ(
            size=((n_local, PETSc.DETERMINE), (n_local, PETSc.DETERMINE)),
            csr=(indptr.astype(PETSc.IntType), cols.astype(PETSc.IntType),
                 vals.astype(PETSc.ScalarType)),
            comm=self.comm)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        A.assemble()
        return A

    def solve(self, n_local, indptr, cols, vals, rhs, guess=None):
        """Solve A p = rhs; returns (p local part, iterations).  Raises SolverError."""
        PETSc = self.PETSc
        A = self.matrix(n_local, indptr, cols, vals)
        N = A.getSize()[0]
        if N == 0:
            A.destroy()
            return np.zeros(0), 0
        b = A.createVecLeft()
        b.array[:] = rhs
        x = A.createVecRight()
        if guess is not None:
            x.array[:] = guess
        # A new matrix size every step: a fresh KSP keeps hypre's set-up honest.
        ksp = PETSc.KSP().create(comm=self.comm)
        ksp.setOptionsPrefix(self.prefix)
        ksp.setOperators(A)
        ksp.setFromOptions()
        if guess is not None:
            ksp.setInitialGuessNonzero(True)
        ksp.solve(b, x)
        reason = ksp.getConvergedReason()
        its = ksp.getIterationNumber()
        out = x.array.copy()
        ksp.destroy(); A.destroy(); b.destroy(); x.destroy()
        if reason < 0:
            raise SolverError(f"pressure solve did not converge: {self._reasons.get(reason, reason)} "
                              f"after {its} iterations ({N} unknowns); try -{self.prefix}ksp_monitor "
                              f"or another -{self.prefix}pc_type")
        return out, its


def _opt(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return "" if v is None else str(v)
