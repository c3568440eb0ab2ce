"""The PPE rows of the pressure stage (pmps.stages.pressure.ppe_rows) against a dense
numpy twin of -<lap> (eq. 5) on jittered lattices, with ghosts, dummies and Dirichlet rows."""

import numpy as np
import pytest

from pmps import kernels, operators
from pmps.stages.pressure import ppe_rows
from test_operators import (KERNELS, L0, RE_LAP, RE_N, nlist, pair_vectors,
                            w_np, neighbours_np)


def ppe_dense_np(x, nrows, unknown, in_lap, re, kernel, coef, diag_extra):
    """Dense A = -<lap> over the unknowns, indexed by the unknown numbers, and sum_j w_ij per row."""
    _, r = pair_vectors(x)
    nu = int(unknown.max()) + 1
    A = np.zeros((nu, nu))
    sums = {}
    for i in range(nrows):
        if unknown[i] < 0:
            continue
        w = w_np(r[i], re, kernel)
        w[i] = 0.0
        w[~in_lap] = 0.0
        A[unknown[i], unknown[i]] = coef * w.sum() + diag_extra[i]
        for j in np.flatnonzero((w > 0) & (unknown >= 0)):
            A[unknown[i], unknown[j]] = -coef * w[j]
        sums[i] = w.sum()
    return A, sums


# ---------------------------------------------------------------------------
# ppe_rows
# ---------------------------------------------------------------------------
def ppe_setup(x, seed):
    """unknown: a shuffled numbering of all points but one Dirichlet point (-1)."""
    rng = np.random.default_rng(seed)
    n = len(x)
    fixed = 17
    unknown = np.full(n, -1, dtype=np.int64)
    free = np.flatnonzero(np.arange(n) != fixed)
    unknown[free] = rng.permutation(len(free))
    return unknown, fixed, rng


def ppe_rows_at(x, ptr, idx, nrows, unknown, dirichlet, in_lap, re, kernel, coef, diag_extra,
                dirichlet_diag):
    """ppe_rows with the pair weights at positions x (as the stepper has them)."""
    _, _, w = operators.densities(x, ptr, idx, nrows, min(re, RE_N), re, kernel)
    return ppe_rows(w, ptr, idx, nrows, unknown, dirichlet, in_lap, coef, diag_extra,
                              dirichlet_diag)


def NO_DIRICHLET(n):
    return np.zeros(n, dtype=np.bool_)


def csr_to_dense(x, unknown, nrows, ptr, cols, vals):
    nu = int(unknown.max()) + 1
    A = np.zeros((nu, nu))
    rows_i = np.flatnonzero(unknown[:nrows] >= 0)
    assert len(ptr) == len(rows_i) + 1
    for r, i in enumerate(rows_i):
        c = cols[ptr[r]:ptr[r + 1]]
        # strictly ascending: no column twice, and sorted as PETSc's zero-copy matrix needs
        # (the unknown numbers here are a random permutation, so the lists are not)
        assert (np.diff(c) > 0).all(), c
        A[unknown[i], c] += vals[ptr[r]:ptr[r + 1]]
    return A, rows_i


@pytest.mark.parametrize("kernel", KERNELS)
def test_ppe_rows_symmetric_and_dominant(x2, kernel):
    unknown, fixed, rng = ppe_setup(x2, 4)
    n = len(x2)
    in_lap = np.ones(n, dtype=np.bool_)
    _, n0_lap, lam = kernels.lattice_constants(2, L0, RE_N, RE_LAP, kernel)
    coef = 4.0 / (lam * n0_lap)
    diag_extra = rng.uniform(0.0, 10.0, n)
    ptr, idx = nlist(x2, n, RE_LAP)
    ptr_a, cols, vals, diag_w = ppe_rows_at(x2, ptr, idx, n, unknown, NO_DIRICHLET(n),
                                                   in_lap, RE_LAP, kernel, coef, diag_extra, 1.0)
    A, rows_i = csr_to_dense(x2, unknown, n, ptr_a, cols, vals)
    want, sums = ppe_dense_np(x2, n, unknown, in_lap, RE_LAP, kernel, coef, diag_extra)
    scale = np.abs(want).max()
    np.testing.assert_allclose(A, want, rtol=1e-12, atol=1e-13 * scale)
    # the global columns are the unknown numbers of i and of its unknown neighbours
    for r, i in enumerate(rows_i):
        expect = {int(unknown[i])} | {int(unknown[j]) for j in neighbours_np(x2, n, RE_LAP)[i]
                                      if unknown[j] >= 0}
        assert set(cols[ptr_a[r]:ptr_a[r + 1]].tolist()) == expect
    # diag = coef sum_j w_ij + diag_extra; diag_w = sum_j w_ij
    np.testing.assert_allclose(diag_w, [sums[i] for i in rows_i], rtol=1e-12)
    np.testing.assert_allclose(np.diag(A)[unknown[rows_i]], coef * diag_w + diag_extra[rows_i],
                               rtol=1e-12)
    # symmetric, diagonally dominant; rows next to the Dirichlet point strictly
    np.testing.assert_allclose(A, A.T, rtol=0, atol=1e-13 * scale)
    rowsum = A.sum(axis=1)
    assert (rowsum >= -1e-12 * scale).all()
    _, r = pair_vectors(x2)
    near = [unknown[i] for i in range(n) if i != fixed and r[i, fixed] < RE_LAP]
    extra = {unknown[i]: diag_extra[i] for i in range(n) if i != fixed}
    for u in near:
        assert rowsum[u] > extra[u] + 1e-9 * scale
    # with a Dirichlet point in a connected cloud the matrix is positive definite
    assert np.linalg.eigvalsh(A).min() > 0


@pytest.mark.parametrize("kernel", KERNELS)
def test_ppe_rows_ghosts_dummies_and_fixed(x2, kernel):
    # rows 0..44 owned, 45..59 ghosts (with their own unknown numbers); some points are
    # dummies (not in the Laplacian, unknown -1), some surface (in it, unknown -1)
    n, nrows = len(x2), 45
    rng = np.random.default_rng(5)
    in_lap = rng.random(n) > 0.2
    fixed = (rng.random(n) < 0.15) | ~in_lap
    unknown = np.full(n, -1, dtype=np.int64)
    unknown[~fixed] = rng.permutation(int((~fixed).sum()))
    diag_extra = np.zeros(n)
    ptr, idx = nlist(x2, nrows, RE_LAP)
    ptr_a, cols, vals, diag_w = ppe_rows_at(x2, ptr, idx, nrows, unknown,
                                                   NO_DIRICHLET(n), in_lap, RE_LAP, kernel,
                                                   2.0e3, diag_extra, 1.0)
    A, rows_i = csr_to_dense(x2, unknown, nrows, ptr_a, cols, vals)
    want, sums = ppe_dense_np(x2, nrows, unknown, in_lap, RE_LAP, kernel, 2.0e3, diag_extra)
    np.testing.assert_allclose(A, want, rtol=1e-12, atol=1e-13 * np.abs(want).max())
    np.testing.assert_allclose(diag_w, [sums[i] for i in rows_i], rtol=1e-12)
    assert ptr_a.dtype == np.int32 and cols.dtype == np.int32
    assert len(cols) == ptr_a[-1] == len(vals)
    # every column is an unknown number (never a local index of a fixed/dummy point)
    assert set(cols.tolist()) <= set(unknown[unknown >= 0].tolist())


def test_ppe_rows_isolated_row():
    # a particle with no neighbour: one entry, diagonal diag_extra only, diag_w = 0
    x = np.array([[0.0, 0.0], [1.0, 1.0]])
    unknown = np.array([0, 1])
    ptr, idx = nlist(x, 2, RE_LAP)
    p, c, v, dw = ppe_rows_at(x, ptr, idx, 2, unknown, NO_DIRICHLET(2),
                                     np.ones(2, np.bool_), RE_LAP, 0, 5.0, np.array([3.0, 4.0]), 1.0)
    assert p.tolist() == [0, 1, 2] and c.tolist() == [0, 1]
    assert v.tolist() == [3.0, 4.0] and dw.tolist() == [0.0, 0.0]


@pytest.mark.parametrize("kernel", KERNELS)
def test_ppe_rows_dirichlet_rows_equal_fixed_unknowns(x2, kernel):
    # Dirichlet rows (identity times dirichlet_diag) keep one row per particle; on the
    # free rows the system equals the one with those particles left out (unknown -1)
    n, nrows = len(x2), 50
    rng = np.random.default_rng(6)
    in_lap = np.ones(n, dtype=np.bool_)
    dirichlet = rng.random(n) < 0.2
    unknown = rng.permutation(n).astype(np.int64)
    diag_extra = rng.uniform(0.0, 5.0, n)
    ptr, idx = nlist(x2, nrows, RE_LAP)
    pa, ca, va, dwa = ppe_rows_at(x2, ptr, idx, nrows, unknown, dirichlet, in_lap,
                                         RE_LAP, kernel, 2.0e3, diag_extra, 7.5)
    A, rows_i = csr_to_dense(x2, unknown, nrows, pa, ca, va)
    free = np.full(n, -1, dtype=np.int64)
    free[~dirichlet] = unknown[~dirichlet]
    pb, cb, vb, dwb = ppe_rows_at(x2, ptr, idx, nrows, free, NO_DIRICHLET(n), in_lap,
                                         RE_LAP, kernel, 2.0e3, diag_extra, 7.5)
    B = np.zeros_like(A)
    rows_b = np.flatnonzero(free[:nrows] >= 0)
    for r, i in enumerate(rows_b):
        B[free[i], cb[pb[r]:pb[r + 1]]] += vb[pb[r]:pb[r + 1]]
    np.testing.assert_array_equal(A[np.ix_(free[rows_b], free[rows_b])],
                                  B[np.ix_(free[rows_b], free[rows_b])])
    for r, i in enumerate(rows_i):
        if dirichlet[i]:
            assert ca[pa[r]:pa[r + 1]].tolist() == [unknown[i]] and va[pa[r]] == 7.5
            assert dwa[r] == 0.0
        else:     # no free row couples to a Dirichlet column
            assert not set(ca[pa[r]:pa[r + 1]].tolist()) & set(unknown[dirichlet].tolist())
