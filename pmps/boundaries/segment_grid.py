"""Static wall segments binned on a grid of square cells, so the per-step wall checks (the
penetration count, the reflection of crossing paths) test a handful of segments per
particle instead of every segment of a dense curve (a WES crest is about 900).

Both queries return exactly what the all-pairs loops return, bit for bit: a cell lists,
in ascending order, every segment that can be the nearest to some point of the cell, or
every segment whose bounding box touches it; points outside the grid fall back to all
segments.
"""
from __future__ import annotations

import math

import numba
import numpy as np

# cells per grid at most (the set-up tests every cell against every segment once)
MAX_CELLS = 1 << 18


class SegmentGrid:
    """Segments a[k]-b[k] (K, 2), binned on cells of side ``h`` over the box ``lower`` ..
    ``upper`` (widened to hold every segment)."""

    def __init__(self, a, b, h, lower=None, upper=None):
        self.a = np.ascontiguousarray(a, dtype=np.float64).reshape(-1, 2)
        self.b = np.ascontiguousarray(b, dtype=np.float64).reshape(-1, 2)
        ends = np.vstack([self.a, self.b]) if len(self.a) else np.zeros((1, 2))
        lo, hi = ends.min(axis=0), ends.max(axis=0)
        if lower is not None:
            lo, hi = np.minimum(lo, lower), np.maximum(hi, upper)
        span = np.maximum(hi - lo, 1e-12)
        h = max(float(h), math.sqrt(span[0] * span[1] / MAX_CELLS), 1e-12)
        self.shape = tuple(int(v) for v in np.maximum(np.ceil(span / h), 1))
        self.lo, self.h = np.ascontiguousarray(lo, dtype=np.float64), h
        nx, ny = self.shape
        self._near = _nearest_candidates(self.a, self.b, self.lo, h, nx, ny)
        self._touch = _touching(self.a, self.b, self.lo, h, nx, ny)

    def nearest(self, x):
        """Distance of each point (N, 2) to the nearest segment and that segment's index
        (the first of equals), as :func:`pmps.boundaries.shapes.distance_to_segments`."""
        x = np.ascontiguousarray(x, dtype=np.float64).reshape(-1, 2)
        if len(self.a) == 0:
            return np.full(len(x), np.inf), np.zeros(len(x), dtype=np.int64)
        return _nearest(x, self.a, self.b, self.lo, self.h, *self.shape, *self._near)

    def touching(self):
        """(lower corner, cell side, (nx, ny), ptr, ids): per cell, the segments whose
        bounding box touches it (ascending), for path queries in numba kernels."""
        return self.lo, self.h, self.shape, *self._touch


# ---------------------------------------------------------------------------
# kernels (2D coordinates spelled out; the set-up ones run once per run)
# ---------------------------------------------------------------------------
@numba.njit(cache=True, inline="always")
def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance of (px, py) to the segment a-b, in the arithmetic of every caller (the
    nearest-segment queries must agree bit for bit)."""
    tx, ty = bx - ax, by - ay
    tt = tx * tx + ty * ty
    qx, qy = px - ax, py - ay
    s = min(max((qx * tx + qy * ty) / tt, 0.0), 1.0)
    ex, ey = qx - s * tx, qy - s * ty
    return np.sqrt(ex * ex + ey * ey)


@numba.njit(cache=True)
def _segment_box_distance(ax, ay, bx, by, x0, y0, x1, y1):
    # 0 where the segment meets the box (Liang-Barsky clip); else the disjoint convex
    # pair's distance, reached at an end of the segment or a corner of the box
    t0, t1 = 0.0, 1.0
    dx, dy = bx - ax, by - ay
    meets = True
    for p, q in ((-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)):
        if p == 0.0:
            if q < 0.0:
                meets = False
        else:
            r = q / p
            if p < 0.0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
    if meets and t0 <= t1:
        return 0.0
    best = np.inf
    for px, py in ((ax, ay), (bx, by)):
        ex = max(x0 - px, 0.0, px - x1)
        ey = max(y0 - py, 0.0, py - y1)
        best = min(best, np.sqrt(ex * ex + ey * ey))
    for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):
        best = min(best, point_segment_distance(cx, cy, ax, ay, bx, by))
    return best


@numba.njit(cache=True)
def _nearest_candidates(a, b, lo, h, nx, ny):
    # cell C with centre c and half-diagonal r: a point p of C has its nearest segment
    # within d(c, s*) + r (s* nearest to c), so only segments that come that close to C
    # can be nearest to any of its points
    k_all = a.shape[0]
    ptr = np.zeros(nx * ny + 1, dtype=np.int64)
    ids = np.empty(max(16, 4 * nx * ny), dtype=np.int64)
    r = 0.5 * h * np.sqrt(2.0)
    n = 0
    for j in range(ny):
        for i in range(nx):
            x0, y0 = lo[0] + i * h, lo[1] + j * h
            cx, cy = x0 + 0.5 * h, y0 + 0.5 * h
            d0 = np.inf
            for k in range(k_all):
                d0 = min(d0, point_segment_distance(cx, cy, a[k, 0], a[k, 1], b[k, 0], b[k, 1]))
            bound = (d0 + r) * (1.0 + 1e-9) + 1e-12 * h
            for k in range(k_all):
                if _segment_box_distance(a[k, 0], a[k, 1], b[k, 0], b[k, 1],
                                         x0, y0, x0 + h, y0 + h) <= bound:
                    if n == ids.shape[0]:
                        grown = np.empty(2 * n, dtype=np.int64)
                        grown[:n] = ids
                        ids = grown
                    ids[n] = k
                    n += 1
            ptr[j * nx + i + 1] = n
    return ptr, ids[:n].copy()


@numba.njit(cache=True)
def _touching(a, b, lo, h, nx, ny):
    # each segment in every cell its bounding box (widened by a rounding margin) touches
    k_all = a.shape[0]
    eps = 1e-9 * h
    count = np.zeros(nx * ny + 1, dtype=np.int64)
    for rep in range(2):
        if rep == 1:
            for c in range(nx * ny):
                count[c + 1] += count[c]
            ids = np.empty(count[nx * ny], dtype=np.int64)
            fill = count[:-1].copy()
        for k in range(k_all):
            i0 = max(int(np.floor((min(a[k, 0], b[k, 0]) - eps - lo[0]) / h)), 0)
            i1 = min(int(np.floor((max(a[k, 0], b[k, 0]) + eps - lo[0]) / h)), nx - 1)
            j0 = max(int(np.floor((min(a[k, 1], b[k, 1]) - eps - lo[1]) / h)), 0)
            j1 = min(int(np.floor((max(a[k, 1], b[k, 1]) + eps - lo[1]) / h)), ny - 1)
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    if rep == 0:
                        count[j * nx + i + 1] += 1
                    else:
                        ids[fill[j * nx + i]] = k
                        fill[j * nx + i] += 1
    return count, ids


@numba.njit(cache=True)
def _nearest(x, a, b, lo, h, nx, ny, ptr, ids):
    n = x.shape[0]
    best = np.full(n, np.inf)
    arg = np.zeros(n, dtype=np.int64)
    for p in range(n):
        px, py = x[p, 0], x[p, 1]
        fi, fj = np.floor((px - lo[0]) / h), np.floor((py - lo[1]) / h)
        inside = 0.0 <= fi < nx and 0.0 <= fj < ny
        if inside:
            c = int(fj) * nx + int(fi)
            lo_k, hi_k = ptr[c], ptr[c + 1]
        else:
            lo_k, hi_k = 0, a.shape[0]
        for q in range(lo_k, hi_k):
            k = ids[q] if inside else q
            d = point_segment_distance(px, py, a[k, 0], a[k, 1], b[k, 0], b[k, 1])
            if d < best[p]:
                best[p] = d
                arg[p] = k
    return best, arg
