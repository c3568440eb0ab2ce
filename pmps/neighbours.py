"""Neighbour search: cell linked lists (numba), giving a CSR list reused by every operator.

The cells are anchored at a fixed global origin (the domain's lower corner), so every
rank bins a particle into the same cell; within a cell particles keep their local order.
"""
import itertools

import numba
import numpy as np


def _stencil(dim):
    return np.array(list(itertools.product((-1, 0, 1), repeat=dim)), dtype=np.int64)


_STENCILS = {2: _stencil(2), 3: _stencil(3)}


@numba.njit(cache=True)
def _bin(x, origin, cell):
    n, dim = x.shape
    c = np.empty((n, dim), dtype=np.int64)
    for i in range(n):
        for a in range(dim):
            c[i, a] = int(np.floor((x[i, a] - origin[a]) / cell))
    return c


@numba.njit(cache=True)
def _search(x, nrows, c, cmin, shape, stencil, radius, inner):
    """CSR neighbours of rows 0..nrows-1 among all points of x (j != i, |x_j - x_i| < radius),
    and in the same sweep the sub-list of those closer than ``inner``."""
    n, dim = x.shape
    ncell = 1
    for a in range(dim):
        ncell *= shape[a]
    lin = np.empty(n, dtype=np.int64)
    for i in range(n):
        k = 0
        for a in range(dim):
            k = k * shape[a] + (c[i, a] - cmin[a])
        lin[i] = k
    # counting sort by cell (stable: local order kept inside a cell)
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        start[lin[i] + 1] += 1
    for k in range(ncell):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[lin[i]]] = i
        fill[lin[i]] += 1
    r2max = radius * radius
    nst = stencil.shape[0]
    cc = np.empty(dim, dtype=np.int64)
    cells = np.empty((nrows, nst), dtype=np.int64)   # stencil cells of each row, -1 outside
    cap = np.zeros(nrows + 1, dtype=np.int64)
    for i in range(nrows):
        for s in range(nst):
            inside = True
            k = 0
            for a in range(dim):
                cc[a] = c[i, a] - cmin[a] + stencil[s, a]
                if cc[a] < 0 or cc[a] >= shape[a]:
                    inside = False
                k = k * shape[a] + cc[a]
            if inside:
                cells[i, s] = k
                cap[i + 1] += start[k + 1] - start[k]
            else:
                cells[i, s] = -1
    for i in range(nrows):
        cap[i + 1] += cap[i]
    # one distance sweep into room for every candidate, then compact
    r2in = inner * inner
    tmp = np.empty(cap[nrows], dtype=np.int64)
    tmp2 = np.empty(cap[nrows], dtype=np.int64)
    counts = np.zeros(nrows + 1, dtype=np.int64)
    counts2 = np.zeros(nrows + 1, dtype=np.int64)
    for i in range(nrows):
        m = cap[i]
        m2 = cap[i]
        for s in range(nst):
            k = cells[i, s]
            if k < 0:
                continue
            for q in range(start[k], start[k + 1]):
                j = order[q]
                r2 = 0.0
                for a in range(dim):
                    d = x[j, a] - x[i, a]
                    r2 += d * d
                if r2 < r2max and j != i:
                    tmp[m] = j
                    m += 1
                    if r2 < r2in:
                        tmp2[m2] = j
                        m2 += 1
        counts[i + 1] = counts[i] + (m - cap[i])
        counts2[i + 1] = counts2[i] + (m2 - cap[i])
    indices = np.empty(counts[nrows], dtype=np.int64)
    indices2 = np.empty(counts2[nrows], dtype=np.int64)
    for i in range(nrows):
        indices[counts[i]:counts[i + 1]] = tmp[cap[i]:cap[i] + counts[i + 1] - counts[i]]
        indices2[counts2[i]:counts2[i + 1]] = tmp2[cap[i]:cap[i] + counts2[i + 1] - counts2[i]]
    return counts, indices, counts2, indices2


def neighbour_lists(x, nrows, radius, origin, inner=None):
    """Neighbours within ``radius`` [m] of the first ``nrows`` points of ``x`` (N, d).

    Returns (indptr, indices): the neighbours of row i are indices[indptr[i]:indptr[i+1]],
    any of the N points except i itself.  ``origin`` anchors the cell grid (cell = radius).
    With ``inner`` [m] it returns ((indptr, indices), (indptr_in, indices_in)), the second
    the sub-list closer than ``inner`` in the same order, found in the same sweep.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    dim = x.shape[1]
    if x.shape[0] == 0:
        empty = (np.zeros(nrows + 1, dtype=np.int64), np.zeros(0, dtype=np.int64))
        return empty if inner is None else (empty, empty)
    c = _bin(x, np.asarray(origin, dtype=np.float64), float(radius))
    cmin = c.min(axis=0) - 1
    shape = c.max(axis=0) - cmin + 2
    r_in = float(radius if inner is None else inner)
    ptr, idx, ptr2, idx2 = _search(x, int(nrows), c, cmin, shape, _STENCILS[dim], float(radius), r_in)
    return (ptr, idx) if inner is None else ((ptr, idx), (ptr2, idx2))
