"""The wall-reflection safeguard (scheme.wall_reflection, 2D): a fluid particle whose path
over a step crossed a wall surface from its fluid side is mirrored back through it."""
from __future__ import annotations

import numba
import numpy as np

from .segment_grid import SegmentGrid
from .shapes import wall_polyline


class WallSurfaces:
    """Every wall surface of a case as one list of segments, for :meth:`reflect`."""

    def __init__(self, case):
        # (the case rejects a polyline point that repeats the one before it: no segment
        # has zero length)
        a, b, nout = [], [], []
        for w in case.walls:
            line = wall_polyline(w)
            sa, sb = line.segments()
            a.append(sa)
            b.append(sb)
            nout.append(line.outward_normals())
        cat = (lambda v: np.ascontiguousarray(np.concatenate(v)) if v else np.zeros((0, 2)))
        self.a, self.b, self.nout = cat(a), cat(b), cat(nout)
        self.grid = SegmentGrid(self.a, self.b, 2.0 * case.l0, case.domain.lower,
                                case.domain.upper)

    def reflect(self, x0, x, u, rows):
        """Put back the points (rows) whose straight path x0 -> x over the step crossed a
        wall surface from its fluid side: the end point is mirrored through the surface
        and loses its velocity into the wall (after a mirror the rest of the path is
        checked again, for corners).  Paths that pass a free end of an open wall (water
        spilling over its top) or start on the dry side are left alone.  The path decides,
        not a depth: a particle is put back however far it went in one step.  In place;
        returns the count of mirrors."""
        if len(self.a) == 0:
            return 0
        idx = np.flatnonzero(rows)
        if len(idx) == 0:
            return 0
        lo, h, (nx, ny), ptr, ids = self.grid.touching()
        return _reflect_paths(np.ascontiguousarray(x0, dtype=np.float64), x, u, idx,
                              self.a, self.b, self.nout, lo, h, nx, ny, ptr, ids)


class Reflection:
    """The boundary that mirrors crossing fluid particles back after the move."""

    def __init__(self, setup):
        self.surfaces = WallSurfaces(setup.case)
        self.count = 0      # mirrors on this rank

    def after_move(self, st, x, u):
        self.count += self.surfaces.reflect(st.parts.x, x, u, st.fluid[:st.n])

    def summary(self, dist):
        return {"wall_reflections": dist.sum(int(self.count))}


@numba.njit(cache=True, inline="always")
def _crossing(k, px, py, ex, ey, a, b, nout):
    # where along the path p -> e it crosses segment k from the fluid side (2.0: it does not)
    nx, ny = nout[k, 0], nout[k, 1]
    s0 = (px - a[k, 0]) * nx + (py - a[k, 1]) * ny     # > 0: dry side
    s1 = (ex - a[k, 0]) * nx + (ey - a[k, 1]) * ny
    if s0 > 0.0 or s1 <= 0.0:
        return 2.0
    t = s0 / (s0 - s1)                                 # crossing along the path
    cx, cy = px + t * (ex - px), py + t * (ey - py)
    tx, ty = b[k, 0] - a[k, 0], b[k, 1] - a[k, 1]
    f = ((cx - a[k, 0]) * tx + (cy - a[k, 1]) * ty) / (tx * tx + ty * ty)
    if f < 0.0 or f > 1.0:
        return 2.0
    return t


@numba.njit(cache=True)
def _reflect_paths(x0, x, u, idx, a, b, nout, lo, h, nx, ny, ptr, ids):
    # 2D scalars; the segments tested are those binned in the cells the path's bounding
    # box covers (all of them for a long path); the first crossing along the path wins,
    # the lowest index among equals (x, u changed in place)
    count = 0
    eps = 1e-9 * h
    for q in range(idx.shape[0]):
        i = idx[q]
        px, py = x0[i, 0], x0[i, 1]
        last = -1
        for _bounce in range(4):
            ex, ey = x[i, 0], x[i, 1]
            first, tau = -1, 2.0
            i0 = max(int(np.floor((min(px, ex) - eps - lo[0]) / h)), 0)
            i1 = min(int(np.floor((max(px, ex) + eps - lo[0]) / h)), nx - 1)
            j0 = max(int(np.floor((min(py, ey) - eps - lo[1]) / h)), 0)
            j1 = min(int(np.floor((max(py, ey) + eps - lo[1]) / h)), ny - 1)
            if (i1 - i0 + 1) * (j1 - j0 + 1) > 16:
                for k in range(a.shape[0]):
                    if k != last:
                        t = _crossing(k, px, py, ex, ey, a, b, nout)
                        if t < tau:
                            first, tau = k, t
            else:
                for j in range(j0, j1 + 1):
                    for c in range(j * nx + i0, j * nx + i1 + 1):
                        for m in range(ptr[c], ptr[c + 1]):
                            k = ids[m]
                            if k != last:
                                t = _crossing(k, px, py, ex, ey, a, b, nout)
                                if t < tau or (t == tau and t < 2.0 and k < first):
                                    first, tau = k, t
            if first < 0:
                break
            nx_, ny_ = nout[first, 0], nout[first, 1]
            s1 = (ex - a[first, 0]) * nx_ + (ey - a[first, 1]) * ny_
            px, py = px + tau * (ex - px), py + tau * (ey - py)    # on the surface
            x[i, 0] = ex - 2.0 * s1 * nx_
            x[i, 1] = ey - 2.0 * s1 * ny_
            un = u[i, 0] * nx_ + u[i, 1] * ny_
            if un > 0.0:
                u[i, 0] -= un * nx_
                u[i, 1] -= un * ny_
            last = first
            count += 1
    return count
