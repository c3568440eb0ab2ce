"""Rank-count invariance: the same case on 1, 2 and 3 ranks gives the same particles.

Run as ``mpirun -n 2 python -m pytest -m mpi tests/parallel`` (and -n 3 --oversubscribe);
at one rank they skip themselves (they would compare a run with itself).  Rank 0 also
runs the case alone on MPI.COMM_SELF as the one-rank reference; results are compared by
global particle id.  Every rank asserts the same broadcast verdict, so a failure never
hangs.

Tolerances: positions before the pressure solve agree to round-off; pressures agree to
the KSP tolerance (here rtol 1e-12), so after 20 steps we ask positions to 1e-9 m and
pressures to 1e-6 rho g H.
"""
import numpy as np
import pytest
from mpi4py import MPI

from pmps.case import from_dict
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.parallel import Distributor

from helpers import small_tank

pytestmark = pytest.mark.mpi
STEPS = 20


@pytest.fixture(scope="module", autouse=True)
def several_ranks(comm):
    if comm.size == 1:
        pytest.skip("compares a run on several ranks with one rank")


@pytest.fixture(scope="module", autouse=True)
def tight_balance_solve():
    """The balanced gradient's own solve (options -bal_*) to the same tight tolerance."""
    from petsc4py import PETSc
    opts = PETSc.Options()
    before = opts.getString("bal_ksp_rtol") if opts.hasName("bal_ksp_rtol") else None
    opts.setValue("bal_ksp_rtol", 1e-12)
    yield
    if before is None:
        opts.delValue("bal_ksp_rtol")
    else:
        opts.setValue("bal_ksp_rtol", before)


def make(case, comm):
    dist = Distributor(comm, axis=case.parallel.axis)
    return Stepper(case, dist, initial_particles(case, dist))


def gathered(st, comm):
    p = st.parts
    parts = comm.gather((p.gid, p.x, p.p, p.kind), root=0)
    if comm.rank != 0:
        return None
    gid = np.concatenate([a[0] for a in parts])
    o = np.argsort(gid)
    return (gid[o], np.concatenate([a[1] for a in parts])[o],
            np.concatenate([a[2] for a in parts])[o], np.concatenate([a[3] for a in parts])[o])


def system_by_gid(st, comm):
    """The last PPE as {(row gid, col gid): value} and {row gid: rhs}, on rank 0."""
    s = st.state.system
    rows_gid = st.state.parts.gid[s.rows]
    allrows = comm.gather(rows_gid, root=0)
    local = (rows_gid, s.ptr, s.cols, s.vals, s.rhs)
    parts = comm.gather(local, root=0)
    if comm.rank != 0:
        return None
    gid_of_unknown = np.concatenate(allrows)
    A, b = {}, {}
    for rows, ptr, cols, vals, rhs in parts:
        for k, g in enumerate(rows):
            b[int(g)] = rhs[k]
            for q in range(ptr[k], ptr[k + 1]):
                A[(int(g), int(gid_of_unknown[cols[q]]))] = vals[q]
    return A, b


def verdict(comm, ok, msg):
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg


@pytest.fixture(scope="module")
def case():
    raw = small_tank(width=0.3, depth=0.15)
    raw["solver"] = {"prefix": "inv_", "options": {"ksp_rtol": 1e-12}}
    return from_dict(raw)


@pytest.fixture(scope="module")
def balanced_case():
    # the improved scheme with the balanced gradient: its second (graph-Laplacian) solve
    # and the lam / P_hat ghosts must not depend on the split either
    raw = small_tank(width=0.3, depth=0.15, preset="improved", gradient="balanced")
    raw["solver"] = {"prefix": "inv_", "options": {"ksp_rtol": 1e-12}}
    return from_dict(raw)


@pytest.mark.parametrize("which", ["original", "balanced"])
def test_rank_invariance_after_20_steps(which, case, balanced_case, comm):
    case = case if which == "original" else balanced_case
    st = make(case, comm)
    for _ in range(STEPS):
        st.step()
    mine = gathered(st, comm)
    ok, msg = True, ""
    if comm.rank == 0:
        ref = make(case, MPI.COMM_SELF)
        for _ in range(STEPS):
            ref.step()
        r = gathered(ref, MPI.COMM_SELF)
        gid, x, p, kind = mine
        rhogh = 1000 * 9.81 * 0.15
        if len(gid) != len(r[0]) or len(np.unique(gid)) != len(gid):
            ok, msg = False, f"{len(gid)} particles ({len(np.unique(gid))} unique) vs {len(r[0])} on one rank"
        elif not np.array_equal(gid, r[0]) or not np.array_equal(kind, r[3]):
            ok, msg = False, "the sets of particle ids or kinds differ from the one-rank run"
        else:
            dx = np.abs(x - r[1]).max()
            dp = np.abs(p - r[2]).max() / rhogh
            print(f"\n{comm.size} ranks vs 1 after {STEPS} steps: max |dx| = {dx:.2e} m, "
                  f"max |dp| = {dp:.2e} rho g H")
            ok = dx < 1e-9 and dp < 1e-6
            msg = f"max |dx| = {dx:.3g} m (tol 1e-9), max |dp| = {dp:.3g} rho g H (tol 1e-6)"
    verdict(comm, ok, msg)


def test_ppe_matrix_matches_one_rank(case, comm):
    st = make(case, comm)
    st.step()
    mine = system_by_gid(st, comm)
    ok, msg = True, ""
    if comm.rank == 0:
        ref = make(case, MPI.COMM_SELF)
        ref.step()
        A1, b1 = system_by_gid(ref, MPI.COMM_SELF)
        A, b = mine
        scale = max(abs(v) for v in A1.values())
        if set(A) != set(A1) or set(b) != set(b1):
            ok, msg = False, (f"sparsity differs: {len(A)} entries vs {len(A1)} on one rank, "
                              f"{len(b)} rows vs {len(b1)}")
        else:
            da = max(abs(A[k] - A1[k]) for k in A1) / scale
            db = max(abs(b[k] - b1[k]) for k in b1) / max(abs(v) for v in b1.values())
            sym = max(abs(A[(i, j)] - A[(j, i)]) for (i, j) in A) / scale
            print(f"\nPPE on {comm.size} ranks: {len(b)} rows, {len(A)} entries; "
                  f"max rel. difference from one rank: matrix {da:.1e}, rhs {db:.1e}; asymmetry {sym:.1e}")
            ok = da < 1e-12 and db < 1e-12 and sym < 1e-12
            msg = f"matrix differs by {da:.3g}, rhs by {db:.3g}, asymmetry {sym:.3g}"
    verdict(comm, ok, msg)
