"""Neighbour search: cell linked lists (numba), giving a CSR list reused by every operator.

The cells are anchored at a fixed global origin (the domain's lower corner), so every
rank bins a particle into the same cell; within a cell particles keep their local order.
"""
import itertools

import numba
import numpy as np

from .kernels import dist2


def _half_stencil(dim):
    """The neighbour-cell offsets after (0, ..., 0) in lexicographic order: half of them."""
    return np.array([s for s in itertools.product((-1, 0, 1), repeat=dim) if s > (0,) * dim],
                    dtype=np.int64)


_STENCILS = {2: _half_stencil(2), 3: _half_stencil(3)}


@numba.njit(cache=True)
def _bin(x, origin, cell):
    n, dim = x.shape
    c = np.empty((n, dim), dtype=np.int64)
    for i in range(n):
        for a in range(dim):
            c[i, a] = int(np.floor((x[i, a] - origin[a]) / cell))
    return c


@numba.njit(cache=True, inline="always")
def _enter_pairs(x, i, order, lo, hi, gi, nrows, r2max, r2in, rows, cols, flag, e):
    """Measure i against the points order[lo:hi]; enter each pair within r2max in both
    directions at e (written, then kept when inside: branch-free); returns the new e.
    Ghost-ghost pairs (gi and j >= nrows) are skipped."""
    for q in range(lo, hi):
        j = order[q]
        if gi and j >= nrows:
            continue
        r2 = dist2(x, i, j)
        rows[e] = i
        cols[e] = j
        rows[e + 1] = j
        cols[e + 1] = i
        f = r2 < r2in
        flag[e] = f
        flag[e + 1] = f
        e += 2 * (r2 < r2max)
    return e


@numba.njit(cache=True)
def _search(x, nrows, c, cmin, shape, half, radius, inner):
    """CSR neighbours of rows 0..nrows-1 among all points of x (j != i, |x_j - x_i| < radius),
    and in the same sweep the sub-list of those closer than ``inner``.

    Each pair of points is measured once (the own cell, then the forward ``half`` of the
    stencil) and entered in both rows; rows of points beyond nrows (ghosts) are not
    kept, and ghost-ghost pairs not measured.  A row lists its neighbours in the order of
    the cell sort (cell, then index inside the cell), as a sweep of the full stencil from
    each row would: ascending indices for points in :func:`cell_order`.
    """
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
    # linear offsets of the forward half stencil (the grid has an empty border cell on
    # every side, so an offset from an occupied cell never wraps into another row)
    nh = half.shape[0]
    off = np.empty(nh, dtype=np.int64)
    for s in range(nh):
        k = 0
        for a in range(dim):
            k = k * shape[a] + half[s, a]
        off[s] = k
    # room: every pair checked, twice (one entry per direction)
    room = 0
    for k in range(ncell):
        m = start[k + 1] - start[k]
        if m == 0:
            continue
        tot = m * (m - 1) // 2
        for s in range(nh):
            kk = k + off[s]
            if 0 <= kk < ncell:
                tot += m * (start[kk + 1] - start[kk])
        room += tot
    rows = np.empty(2 * room, dtype=np.int64)
    cols = np.empty(2 * room, dtype=np.int64)
    flag = np.empty(2 * room, dtype=np.bool_)
    r2max = radius * radius
    r2in = inner * inner
    e = 0
    # one sweep: each directed entry (row, col, inner?) written, kept when inside (branch-free)
    for k in range(ncell):
        for p in range(start[k], start[k + 1]):
            i = order[p]
            gi = i >= nrows
            # later particles of the same cell, then the forward cells
            e = _enter_pairs(x, i, order, p + 1, start[k + 1], gi, nrows, r2max, r2in,
                             rows, cols, flag, e)
            for s in range(nh):
                kk = k + off[s]
                if 0 <= kk < ncell:
                    e = _enter_pairs(x, i, order, start[kk], start[kk + 1], gi, nrows, r2max,
                                     r2in, rows, cols, flag, e)
    # stable counting sort of the entries by row: a row gets its partners found before
    # it in the sweep, then those found from it, both in sweep order
    counts = np.zeros(nrows + 1, dtype=np.int64)
    counts2 = np.zeros(nrows + 1, dtype=np.int64)
    for t in range(e):
        rw = rows[t]
        if rw < nrows:
            counts[rw + 1] += 1
            counts2[rw + 1] += flag[t]
    for i in range(nrows):
        counts[i + 1] += counts[i]
        counts2[i + 1] += counts2[i]
    indices = np.empty(counts[nrows], dtype=np.int64)
    indices2 = np.empty(counts2[nrows], dtype=np.int64)
    f1 = counts[:-1].copy()
    f2 = counts2[:-1].copy()
    for t in range(e):
        rw = rows[t]
        if rw < nrows:
            indices[f1[rw]] = cols[t]
            f1[rw] += 1
            if flag[t]:
                indices2[f2[rw]] = cols[t]
                f2[rw] += 1
    return counts, indices, counts2, indices2


@numba.njit(cache=True)
def _filter(x, nrows, indptr, indices, radius, inner):
    """The sub-lists of a candidate CSR list closer than ``radius`` and ``inner`` at the
    positions x (candidate order kept)."""
    r2max = radius * radius
    r2in = inner * inner
    counts = np.zeros(nrows + 1, dtype=np.int64)
    counts2 = np.zeros(nrows + 1, dtype=np.int64)
    tmp = np.empty(indptr[nrows], dtype=np.int64)
    tmp2 = np.empty(indptr[nrows], dtype=np.int64)
    m = 0
    m2 = 0
    for i in range(nrows):
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j)
            tmp[m] = j                # branch-free, as in _search
            m += r2 < r2max
            tmp2[m2] = j
            m2 += r2 < r2in
        counts[i + 1] = m
        counts2[i + 1] = m2
    return counts, tmp[:m], counts2, tmp2[:m2]


def filter_lists(x, nrows, candidates, radius, inner):
    """From a candidate list (indptr, indices) of the first ``nrows`` points, built with a
    larger radius, the lists within ``radius`` and ``inner`` [m] at the positions ``x``:
    ((indptr, indices), (indptr_in, indices_in)).  Exact as long as no pair has closed in
    by more than the candidate radius' excess since the candidates were found."""
    ptr, idx, ptr2, idx2 = _filter(np.ascontiguousarray(x, dtype=np.float64), int(nrows),
                                   candidates[0], candidates[1], float(radius), float(inner))
    return (ptr, idx), (ptr2, idx2)


class VerletLists:
    """Neighbour lists of one step from a single cell search (a Verlet list with a skin).

    Every operator skips neighbours beyond its own radius, so a list may hold more
    pairs than needed, never fewer.  The candidates are searched once, at the step's
    first positions ``x``, within ``radius + skin`` (and, from the same sweep, the exact
    list within ``inner``): they serve as they are at those positions, and the exact lists
    at later positions of the same particles are filtered from them while every local
    particle (owned and ghost) has moved less than skin/2 since; otherwise a fresh search
    runs.  Each rank decides alone: it holds every position that enters its own rows.
    """

    def __init__(self, x, nrows, radius, inner, skin, origin):
        self.x0 = np.array(x, dtype=np.float64)
        self.nrows = int(nrows)
        self.radius, self.inner, self.skin = float(radius), float(inner), float(skin)
        self.origin = origin
        # the same sweep gives the exact inner list at x (for n^t)
        self.candidates, self.inner_at_start = neighbour_lists(self.x0, nrows, radius + skin,
                                                               origin, inner=inner)
        self.fresh_searches = 0

    def at(self, x):
        """((indptr, indices), (indptr_in, indices_in)): the pairs within radius and inner
        at positions x (same particles)."""
        moved = max_displacement(x, self.x0)
        if 2.0 * moved < self.skin:
            return filter_lists(x, self.nrows, self.candidates, self.radius, self.inner)
        self.fresh_searches += 1
        return neighbour_lists(x, self.nrows, self.radius, self.origin, inner=self.inner)


def cell_order(x, origin, cell):
    """The permutation that orders the points x (N, d) by the cell grid of
    :func:`neighbour_lists` (cells of size ``cell`` [m] from ``origin``, first axis most
    significant; stable inside a cell).  For points in this order the neighbour lists come
    out in ascending index order, and every operator walks memory forwards."""
    c = np.floor((np.asarray(x) - np.asarray(origin)) / float(cell)).astype(np.int64)
    return np.lexsort(c.T[::-1]) if len(c) else np.zeros(0, dtype=np.int64)


def max_displacement(x, x0):
    """Largest |x - x0| over the rows [m] (0 for no rows)."""
    return float(np.sqrt(((x - x0) ** 2).sum(axis=1).max())) if len(x) else 0.0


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
