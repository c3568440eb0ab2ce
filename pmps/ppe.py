"""The pressure Poisson equation's linear solve: the only module that touches PETSc.

Each rank hands in the CSR rows of its own unknowns (global column numbers); they form
one distributed AIJ matrix, solved by a KSP whose options live under a prefix
(``ppe_`` by default).  Defaults are put into the PETSc options database only where the
user has not given that option, so the command line always wins (Firedrake style); the
preconditioner follows the system's size unless a pc_type is given (``SMALL_SYSTEM``):

    mpirun -n 2 python -m pmps case.yaml -ppe_ksp_type gmres -ppe_pc_type gamg -ppe_ksp_monitor
"""
from __future__ import annotations

import sys

import numpy as np

# The measurements behind these defaults: docs/usage.md ('PETSc options') and
# docs/performance.md.
DEFAULTS = {
    "ksp_type": "cg",
    # tighter tolerances change no still-tank or dam-break figure beyond its scatter
    "ksp_rtol": 1.0e-6,
    "ksp_max_it": 1000,
    # used when the preconditioner is BoomerAMG: a strength threshold and interpolation
    # truncation for the PPE's wide stencil (about 30 neighbours within re_lap)
    "pc_hypre_type": "boomeramg",
    "pc_hypre_boomeramg_strong_threshold": 0.5,
    "pc_hypre_boomeramg_truncfactor": 0.3,
    # used when the preconditioner is block Jacobi
    "sub_pc_type": "icc",
}

# Without a -<prefix>pc_type the preconditioner follows the system's size: below
# SMALL_SYSTEM rows, block Jacobi with ICC(0) per rank (set-up nearly free, iterations
# growing with the size); from there, BoomerAMG (iterations flat, set-up costly).
SMALL_SYSTEM = 8000


def init_petsc(argv):
    """Initialise petsc4py with the PETSc options of the command line (call once, first).
    Without petsc4py: SystemExit with one line saying what is missing."""
    _find_petsc4py()
    try:
        import petsc4py
    except ImportError:
        import os
        where = os.environ.get("PETSC_DIR") or "no /usr/lib/petscdir/petsc*/*-real, PETSC_DIR unset"
        raise SystemExit(f"pmps: petsc4py not found ({where}): install python3-petsc4py "
                         "(launch/setup does) or set PETSC_DIR to a PETSc with petsc4py") from None
    petsc4py.init([sys.argv[0]] + list(argv))


def _find_petsc4py():
    """Debian's petsc4py lives under $PETSC_DIR (its .pth file adds it to sys.path at start
    only when PETSC_DIR is set or petsc-dev is installed): without PETSC_DIR, use the
    system's real-scalar PETSc, so the venv's python runs pmps without launch/env.sh."""
    import glob
    import importlib.util
    import os
    if importlib.util.find_spec("petsc4py") is not None:
        return
    if "PETSC_DIR" not in os.environ:
        # the newest real-scalar PETSc installed (launch/env.sh searches the same way)
        found = sorted(glob.glob("/usr/lib/petscdir/petsc*/*-real"), key=_version_key)
        if not found:
            return
        os.environ["PETSC_DIR"] = found[-1]
    path = os.path.join(os.environ["PETSC_DIR"], "lib", "python3", "dist-packages")
    if os.path.isdir(path) and path not in sys.path:
        sys.path.append(path)


def put_defaults(prefix, options=None):
    """Put DEFAULTS and the case's ``options`` under ``prefix`` into the options database
    where the command line gave none; True when the size is to decide the preconditioner
    (no pc_type given).  The database is read with getAll, which (unlike hasName) does not
    mark an option used, so check_options can still tell which ones PETSc used."""
    from petsc4py import PETSc
    opts = PETSc.Options()
    have = opts.getAll()
    merged = dict(DEFAULTS)
    merged.update(options or {})
    auto_pc = prefix + "pc_type" not in have and "pc_type" not in merged
    for k, v in merged.items():
        if prefix + k not in have:
            opts.setValue(prefix + k, _opt(v))
    return auto_pc


def command_line_options(argv):
    """(name without its dash, value or None) of each PETSc option in ``argv``: a name is a
    dash and a letter or '_'; the word after it, unless itself a name, is its value.  A word
    that is neither (before any name) raises ValueError naming it."""
    out = []
    for w in argv:
        if len(w) > 1 and w[0] == "-" and (w[1].isalpha() or w[1] == "_"):
            out.append([w[1:], None])
        elif out and out[-1][1] is None:
            out[-1][1] = w
        else:
            raise ValueError(w)
    return [tuple(o) for o in out]


# Options PETSc reads only when it finalizes (so still unused when check_options looks)
_READ_AT_FINALIZE = {"options_left", "options_view"}


class OptionError(ValueError):
    """A PETSc option PETSc refuses, or does not use in this run; the message names it."""


def check_options(comm, solvers, given, case_options=(), hints=None):
    """Set up each of ``solvers`` ((prefix, options of the case, what) of the KSPs a run
    will build) from the options database on a tiny matrix, before a run writes anything:
    OptionError names the option (and its value) PETSc refuses, or one of ``given`` (the
    command line's (name, value)) or ``case_options`` ((name with prefix, value, case key))
    that PETSc did not use: misspelt, or not an option of the chosen KSP and PC.
    ``hints``: {prefix: a note added when an unused option has that prefix}.
    Collective on ``comm``; the probes' output (-ksp_monitor, -ksp_view, ...) is dropped."""
    probes = []
    for prefix, options, what in solvers:
        auto = put_defaults(prefix, options)
        # with no pc_type the run's size picks one of these: either may read the options
        probes += [(prefix, pc, what) for pc in (("bjacobi", "hypre") if auto else (None,))]
    failed = _probe_all(comm, probes)
    if failed is not None:
        raise OptionError(_culprit(comm, probes, failed, given, case_options))
    lib = _libpetsc()
    import ctypes
    flag = ctypes.c_int(0)
    for name, value, where in ([(n, v, None) for n, v in given] + list(case_options)):
        lib.PetscOptionsUsed(None, name.encode(), ctypes.byref(flag))
        if flag.value or name in _READ_AT_FINALIZE:
            continue
        shown = f"-{name}" + ("" if value is None else f" {value}")
        head = f"{where}: {shown}" if where else shown
        hint = ""
        if name in ("out", "set", "restart", "quiet", "debug", "max_particles"):
            hint = f" (pmps's own option is --{name.replace('_', '-')})"
        for p, note in (hints or {}).items():
            if name.startswith(p):
                hint = f" ({note})"
        raise OptionError(f"{head}: not an option PETSc uses in this run (set up: "
                          + ", ".join(f"{w} solver -{p}" for p, _, w in solvers)
                          + "): misspelt, or not one of the chosen KSP and PC types" + hint)


def _probe_all(comm, probes):
    """The PETSc error (code, message) of the first probe that fails, else None.  The
    probes are a log stage of their own, so -log_view's main stage is the run's alone."""
    from petsc4py import PETSc
    stage = PETSc.Log.Stage("pmps option check")
    stage.push()
    try:
        for prefix, pc, _ in probes:
            err = _probe(comm, prefix, pc)
            if err is not None:
                return err
        return None
    finally:
        stage.pop()


def _probe(comm, prefix, pc_type):
    """One KSP under ``prefix`` set from the options and run on a small SPD matrix (a 1D
    Laplacian, 8 rows per rank), its output to /dev/null; (code, message) of a PETSc
    error, else None.  Not converging is no error here."""
    from petsc4py import PETSc
    n = 8
    start = n * comm.rank
    N = n * comm.size
    rows = np.arange(start, start + n)
    cols = np.stack([rows - 1, rows, rows + 1], axis=1)
    vals = np.tile([-1.0, 2.0, -1.0], (n, 1))
    keep = (cols >= 0) & (cols < N)
    ptr = np.concatenate([[0], np.cumsum(keep.sum(axis=1))])
    A = PETSc.Mat().createAIJ(size=((n, N), (n, N)), csr=(
        ptr.astype(PETSc.IntType), cols[keep].astype(PETSc.IntType),
        vals[keep].astype(PETSc.ScalarType)), comm=comm)
    ksp = PETSc.KSP().create(comm=comm)
    b, x = A.createVecLeft(), A.createVecRight()
    b.set(1.0)
    try:
        with _quiet():
            ksp.setOptionsPrefix(prefix)
            ksp.setOperators(A)
            if pc_type:
                ksp.getPC().setType(pc_type)
            ksp.setFromOptions()
            ksp.solve(b, x)
    except PETSc.Error as e:
        tb = [ln for ln in (getattr(e, "_traceback_", None) or []) if ") at " not in ln]
        if e.ierr != 91:      # PETSC_ERR_NOT_CONVERGED (-ksp_error_if_not_converged)
            return e.ierr, (" ".join(tb[-1].split()) if tb else "")
    finally:
        ksp.destroy(); A.destroy(); b.destroy(); x.destroy()
    return None


def _culprit(comm, probes, failed, given, case_options):
    """The message naming the option whose value made a probe fail: the options the user
    gave are taken out of the database and put back one by one until a probe fails."""
    from petsc4py import PETSc
    opts = PETSc.Options()
    have = opts.getAll()
    cands = [(n, v, None) for n, v in given] + list(case_options)
    cands = [c for c in cands if c[0] in have]
    for name, _, _ in cands:
        opts.delValue("-" + name)
    for name, value, where in cands:
        opts.setValue("-" + name, "" if value is None else str(value))
        err = _probe_all(comm, probes)
        if err is not None:
            shown = f"-{name}" + ("" if value is None else f" {value}")
            head = f"{where}: {shown}" if where else shown
            return f"{head}: PETSc refused it ({err[1] or 'error code %d' % err[0]})"
    code, msg = failed
    return f"PETSc cannot set up the solvers from these options ({msg or 'error code %d' % code})"


class _quiet:
    """Send this process's stdout and stderr (file descriptors 1 and 2, where PETSc
    prints) to /dev/null for the block."""

    def __enter__(self):
        import os
        sys.stdout.flush(); sys.stderr.flush()
        self.saved = [os.dup(1), os.dup(2)]
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1); os.dup2(null, 2)
        os.close(null)

    def __exit__(self, *exc):
        import ctypes
        import os
        ctypes.CDLL(None).fflush(None)     # what C stdio still buffers goes to /dev/null
        sys.stdout.flush(); sys.stderr.flush()
        for fd, saved in zip((1, 2), self.saved):
            os.dup2(saved, fd)
            os.close(saved)
        return False


def _libpetsc():
    """libpetsc through petsc4py's extension module (ctypes: PetscOptionsUsed is not in
    petsc4py)."""
    import ctypes
    from petsc4py import PETSc
    lib = ctypes.CDLL(PETSc.__file__)
    lib.PetscOptionsUsed.argtypes = [ctypes.c_void_p, ctypes.c_char_p,
                                     ctypes.POINTER(ctypes.c_int)]
    return lib


def _version_key(path):
    """petsc3.9 < petsc3.18 < petsc3.22 (the numbers in the path, compared as numbers)."""
    import re
    return [int(n) for n in re.findall(r"\d+", path.split("/")[-2])], path


class SolverError(RuntimeError):
    """The KSP did not converge; the message carries PETSc's reason."""


class PressureSolver:
    """A KSP for the PPE rows of all ranks.  ``solve`` is collective.

    With ``reuse`` = k > 1 the KSP and its preconditioner (the BoomerAMG hierarchy, an
    incomplete factorisation, ...) are kept for up to k solves while the caller says the
    rows are those of the previous solve (``same_layout``): each solve uses the new matrix, preconditioned by the one of up to
    k - 1 steps before (the PPE changes little in one step).  k = 1 builds a fresh KSP
    for every solve.
    """

    def __init__(self, comm, prefix="ppe_", options=None, reuse=1, what="pressure"):
        from petsc4py import PETSc
        self.PETSc = PETSc
        self.what = what           # named in error messages
        self.comm = comm
        self.prefix = prefix
        self.reuse = max(1, int(reuse))
        self.auto_pc = put_defaults(prefix, options)
        self._reasons = {getattr(PETSc.KSP.ConvergedReason, n): n
                         for n in dir(PETSc.KSP.ConvergedReason) if n.isupper()}
        self.ksp = None
        self._age = 0
        self.setups = 0            # preconditioners built

    def matrix(self, n_local, indptr, cols, vals):
        """The assembled distributed matrix of this rank's rows (n_local of them; the
        columns of each row ascending)."""
        PETSc = self.PETSc
        size = ((n_local, PETSc.DETERMINE), (n_local, PETSc.DETERMINE))
        csr = (indptr.astype(PETSc.IntType, copy=False), cols.astype(PETSc.IntType, copy=False),
               vals.astype(PETSc.ScalarType, copy=False))
        if self.comm.size == 1:
            # one rank: PETSc uses the arrays as they are (the Mat keeps them alive), no
            # copy into its own format
            A = PETSc.Mat().createAIJWithArrays(size, csr, comm=self.comm)
        else:
            A = PETSc.Mat().createAIJ(size=size, csr=csr, comm=self.comm)
        # both constructors assemble the matrix
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return A

    def _ksp_for(self, A, N, same_layout):
        """The KSP for this solve: the kept one (preconditioner reused) or a new one."""
        PETSc = self.PETSc
        if self.ksp is not None and same_layout and self._age < self.reuse:
            self.ksp.setOperators(A)
            self.ksp.getPC().setReusePreconditioner(True)
            self._age += 1
            return self.ksp
        self.close()
        ksp = PETSc.KSP().create(comm=self.comm)
        ksp.setOptionsPrefix(self.prefix)
        ksp.setOperators(A)
        if self.auto_pc:
            ksp.getPC().setType("bjacobi" if N < SMALL_SYSTEM else "hypre")
        ksp.setFromOptions()
        self.ksp, self._age = ksp, 1
        self.setups += 1
        return ksp

    def solve(self, n_local, indptr, cols, vals, rhs, guess=None, same_layout=False,
              constant_null=False):
        """Solve A p = rhs; returns (p local part, iterations).  Raises SolverError.

        ``rhs`` (n_local,) or (n_local, k): k right-hand sides share one matrix and one
        preconditioner set-up (p has the same shape; iterations are the sum).
        ``same_layout``: every rank has the same rows as at the previous solve (decided
        collectively by the caller); only then may the preconditioner be reused.
        ``constant_null``: A's rows sum to zero (no Dirichlet row): the constants are its
        null space, the right-hand side's component along them is removed and the
        solution returned is the one of zero sum.
        """
        PETSc = self.PETSc
        rhs = np.asarray(rhs)
        columns = rhs.reshape(len(rhs), -1)
        guesses = None if guess is None else np.asarray(guess).reshape(len(rhs), -1)
        A = self.matrix(n_local, indptr, cols, vals)
        N = A.getSize()[0]
        if N == 0:
            A.destroy()
            return np.zeros(rhs.shape), 0
        null = None
        if constant_null:
            null = PETSc.NullSpace().create(constant=True, comm=self.comm)
            A.setNullSpace(null)
        b = A.createVecLeft()
        x = A.createVecRight()
        out = np.empty(columns.shape)
        its = 0
        for k in range(columns.shape[1]):
            b.array[:] = columns[:, k]
            if null is not None:
                null.remove(b)
            try:
                if k == 0:
                    ksp = self._ksp_for(A, N, same_layout)
                ksp.setInitialGuessNonzero(guesses is not None)
                if guesses is not None:
                    x.array[:] = guesses[:, k]
                ksp.solve(b, x)
            except PETSc.Error as e:
                # raised on every rank of the KSP's communicator (PETSc errors in KSPSolve
                # are collective for the set-up and the iteration)
                self.close()
                A.destroy(); b.destroy(); x.destroy()
                raise SolverError(f"{self.what} solve failed in PETSc (error code {e.ierr}) "
                                  f"with {N} unknowns; try another -{self.prefix}pc_type or "
                                  f"-{self.prefix}ksp_type") from None
            reason = ksp.getConvergedReason()
            its_k = ksp.getIterationNumber()
            its += its_k
            if null is not None:
                null.remove(x)
            out[:, k] = x.array
            if reason < 0:
                self.close()
                A.destroy(); b.destroy(); x.destroy()
                raise SolverError(f"{self.what} solve did not converge: "
                                  f"{self._reasons.get(reason, reason)} after {its_k} "
                                  f"iterations ({N} unknowns); try -{self.prefix}ksp_monitor "
                                  f"or another -{self.prefix}pc_type")
        if self.reuse == 1:
            self.close()
        A.destroy(); b.destroy(); x.destroy()
        if null is not None:
            null.destroy()
        return out.reshape(rhs.shape), its

    def close(self):
        """Destroy the kept KSP (if any)."""
        if self.ksp is not None:
            self.ksp.destroy()
        self.ksp, self._age = None, 0


def _opt(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return "" if v is None else str(v)
