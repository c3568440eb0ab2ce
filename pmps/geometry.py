"""Initial particles: fluid blocks on a lattice of spacing l0, wall rows and dummy rows.

Coordinates in a case file are physical surfaces.  A fluid block is filled with
particles at cell centres (l0/2 inside its faces).  A wall's particle row lies l0/2
behind its surface (on the side away from the fluid), so the first fluid row is one
l0 from the wall row; the dummy rows follow at further steps of l0.  Walls are 2D
polylines (a rectangle is a closed one); the particle arrays are (N, d).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
from scipy.spatial import cKDTree

from .case import Case, CaseError
from .particles import DUMMY, FLUID, WALL


@dataclass(frozen=True)
class Polyline:
    """A wall surface: vertices (M, 2), closed or open, fluid on the left of travel."""
    points: np.ndarray
    closed: bool

    def segments(self):
        p = self.points
        q = np.vstack([p, p[:1]]) if self.closed else p
        return q[:-1], q[1:]

    def outward_normals(self):
        a, b = self.segments()
        t = b - a
        t /= np.linalg.norm(t, axis=1)[:, None]
        return np.column_stack([t[:, 1], -t[:, 0]])  # right of travel = away from fluid

    @cached_property
    def fluid_inside(self):
        """Closed lines: the fluid is inside (a container, travelled counter-clockwise) or
        outside (an obstacle, clockwise); computed once (the wall check asks every step)."""
        a, b = self.segments()
        return float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])) > 0.0

    def dry_closed(self, x):
        """Closed lines: True for the points (N, 2) on the dry side (even-odd rule)."""
        out = outside_closed(x, self)
        return out if self.fluid_inside else ~out


def wall_polyline(w) -> Polyline:
    """The wall surface of a case's wall entry, oriented with the fluid on the left."""
    if w.type == "rectangle":
        (x0, y0), (x1, y1) = w.lower, w.upper
        if w.open_top:
            return Polyline(np.array([[x0, y1], [x0, y0], [x1, y0], [x1, y1]], float), False)
        return Polyline(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float), True)
    pts = np.array(w.points, float)
    closed = len(pts) > 2 and np.allclose(pts[0], pts[-1])
    if closed:
        pts = pts[:-1]
    if w.fluid_side == "right":
        pts = pts[::-1].copy()
    return Polyline(pts, closed)


def offset_polyline(line: Polyline, s: float) -> Polyline:
    """The polyline moved a distance s away from the fluid, with mitred joints."""
    p = line.points
    nrm = line.outward_normals()
    nseg = len(nrm)
    out = np.empty_like(p)
    for v in range(len(p)):
        before = (v - 1) % nseg if (line.closed or v > 0) else None
        after = v if (line.closed or v < nseg) else None
        if before is None:
            m = nrm[after]
        elif after is None:
            m = nrm[before]
        else:
            n1, n2 = nrm[before], nrm[after]
            m = (n1 + n2) / (1.0 + float(n1 @ n2))
        out[v] = p[v] + s * m
    return Polyline(out, line.closed)


def points_along(line: Polyline, l0: float) -> np.ndarray:
    """Points along every segment, segment ends included once.

    A segment between two joints gets round(L/l0) equal intervals (close to l0).  A
    segment that ends free (an open polyline's first or last) gets exact steps of l0
    from its joint, so the rows of a tank's side wall stay on the fluid lattice; it
    stops at the last step that fits before the free end.
    """
    a, b = line.segments()
    nseg = len(a)
    pts = []
    for k, (pa, pb) in enumerate(zip(a, b)):
        length = float(np.linalg.norm(pb - pa))
        free_start = (not line.closed) and k == 0
        free_end = (not line.closed) and k == nseg - 1
        if free_start and not free_end:
            # measure from the joint at pb back towards the free end pa
            n = int(np.floor(length / l0 + 1e-6))
            t = 1.0 - np.arange(n, 0, -1) * l0 / length     # excludes the joint itself
            t = t[t >= -1e-9]
        elif free_end:
            n = int(np.floor(length / l0 + 1e-6))
            t = np.arange(n + 1) * l0 / length              # from the joint (or first point)
        else:
            n = max(1, int(round(length / l0)))
            t = np.arange(n) / n
        pts.append(pa[None, :] + t[:, None] * (pb - pa)[None, :])
    return np.vstack(pts)


def distance_to_segments(x: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance of each point (N, 2) to the nearest segment a[k]-b[k], and that segment's
    index (the first of equals)."""
    if np.shape(x)[1:] != (2,):
        raise ValueError("distance_to_segments: points and walls are 2D")
    return _distance_to_segments(np.ascontiguousarray(x, dtype=np.float64),
                                 np.ascontiguousarray(a, dtype=np.float64),
                                 np.ascontiguousarray(b, dtype=np.float64))


@numba.njit(cache=True)
def _distance_to_segments(x, a, b):
    # one pass over the points (the wall check runs every step: numpy's temporaries per
    # segment cost 0.5 ms a step at 1.5k particles); walls are 2D polylines, so the
    # coordinates are spelled out (a loop over an unknown dimension is not unrolled)
    n = x.shape[0]
    best = np.full(n, np.inf)
    arg = np.zeros(n, dtype=np.int64)
    for k in range(a.shape[0]):
        ax, ay = a[k, 0], a[k, 1]
        tx, ty = b[k, 0] - ax, b[k, 1] - ay
        tt = tx * tx + ty * ty
        for i in range(n):
            px, py = x[i, 0] - ax, x[i, 1] - ay
            s = min(max((px * tx + py * ty) / tt, 0.0), 1.0)
            ex, ey = px - s * tx, py - s * ty
            d = np.sqrt(ex * ex + ey * ey)
            if d < best[i]:
                best[i] = d
                arg[i] = k
    return best, arg


class WallSurfaces:
    """Every wall surface of a case as one list of segments, for :meth:`reflect`."""

    def __init__(self, case: Case):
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
        return _reflect_paths(np.ascontiguousarray(x0, dtype=np.float64), x, u, idx,
                              self.a, self.b, self.nout)


@numba.njit(cache=True)
def _reflect_paths(x0, x, u, idx, a, b, nout):
    # 2D scalars, one pass over the points and the segments (x, u changed in place)
    count = 0
    for q in range(idx.shape[0]):
        i = idx[q]
        px, py = x0[i, 0], x0[i, 1]
        last = -1
        for _bounce in range(4):
            ex, ey = x[i, 0], x[i, 1]
            first, tau = -1, 2.0
            for k in range(a.shape[0]):
                if k == last:
                    continue
                nx, ny = nout[k, 0], nout[k, 1]
                s0 = (px - a[k, 0]) * nx + (py - a[k, 1]) * ny     # > 0: dry side
                s1 = (ex - a[k, 0]) * nx + (ey - a[k, 1]) * ny
                if s0 > 0.0 or s1 <= 0.0:
                    continue
                t = s0 / (s0 - s1)                                 # crossing along the path
                cx, cy = px + t * (ex - px), py + t * (ey - py)
                tx, ty = b[k, 0] - a[k, 0], b[k, 1] - a[k, 1]
                f = ((cx - a[k, 0]) * tx + (cy - a[k, 1]) * ty) / (tx * tx + ty * ty)
                if f < 0.0 or f > 1.0 or t >= tau:
                    continue
                first, tau = k, t
            if first < 0:
                break
            nx, ny = nout[first, 0], nout[first, 1]
            s1 = (ex - a[first, 0]) * nx + (ey - a[first, 1]) * ny
            px, py = px + tau * (ex - px), py + tau * (ey - py)    # on the surface
            x[i, 0] = ex - 2.0 * s1 * nx
            x[i, 1] = ey - 2.0 * s1 * ny
            un = u[i, 0] * nx + u[i, 1] * ny
            if un > 0.0:
                u[i, 0] -= un * nx
                u[i, 1] -= un * ny
            last = first
            count += 1
    return count


def fluid_block(lower, upper, l0) -> np.ndarray:
    """Lattice points at cell centres of spacing l0 in the box lower..upper, from its lower
    corner: floor(L/l0) points along a side of length L."""
    axes = []
    for lo, hi in zip(lower, upper):
        n = int(np.floor((hi - lo) / l0 + 1e-6))
        if n < 1:
            raise ValueError(f"block side {hi - lo:.4g} m is shorter than l0 = {l0} m")
        axes.append(lo + (np.arange(n) + 0.5) * l0)
    grids = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([g.ravel() for g in grids])


def _dedupe(x, l0, keep_first=0):
    """Drop points closer than 0.5 l0 to an earlier point (the first keep_first are kept)."""
    if len(x) == 0:
        return np.ones(0, bool)
    tree = cKDTree(x)
    keep = np.ones(len(x), bool)
    for i, j in sorted(tree.query_pairs(0.5 * l0)):
        if keep[i] and j >= keep_first:
            keep[j] = False
    return keep


def generate(case: Case):
    """All initial particles of a case: (x (N, d), kind (N,), wall (N,)), fluid first, then
    walls, then dummies; ``wall`` is the index of the case's wall entry (-1 for fluid).

    Raises CaseError when fluid blocks overlap each other or a wall, or particles fall
    outside the domain.  The global id of a particle is its row here.
    """
    l0 = case.l0
    fluid = []
    for i, b in enumerate(case.fluid):
        try:
            fluid.append(fluid_block(b.lower, b.upper, l0))
        except ValueError as e:
            raise CaseError(f"fluid[{i}]: {e}") from None
    xf = np.vstack(fluid)
    owner = np.concatenate([np.full(len(f), i) for i, f in enumerate(fluid)])
    if case.particles.jitter > 0:
        rng = np.random.default_rng(case.particles.seed)
        xf = xf + rng.uniform(-case.particles.jitter, case.particles.jitter, xf.shape) * l0
    keep = _dedupe(xf, l0 * (1 - 2 * case.particles.jitter))
    if not keep.all():
        j = int(np.argmin(keep))
        raise CaseError(f"fluid[{owner[j]}]: overlaps another fluid block near "
                        f"{_fmt(xf[j])}")
    lines = [wall_polyline(w) for w in case.walls]
    for i, line in enumerate(lines):
        a, b = line.segments()
        d, seg = distance_to_segments(xf, a, b)
        bad = d < (0.5 - case.particles.jitter) * l0 * (1 - 1e-6)
        if bad.any():
            j = int(np.argmax(bad))
            raise CaseError(f"fluid[{owner[j]}]: overlaps walls[{i}]: a fluid particle at "
                            f"{_fmt(xf[j])} is {d[j]:.4g} m from the wall surface "
                            f"(needs at least l0/2 = {0.5 * l0:.4g} m)")
        # fluid on the wall's fluid side: (x - a) . outward normal < 0 at the nearest segment
        side = np.einsum("ij,ij->i", xf - a[seg], line.outward_normals()[seg])
        wrong = side > 0
        if line.closed:
            wrong = line.dry_closed(xf)
        if wrong.any():
            j = int(np.argmax(wrong))
            raise CaseError(f"fluid[{owner[j]}]: lies behind walls[{i}] (fluid particle at "
                            f"{_fmt(xf[j])} is on the dry side of the wall surface)")
    nrows = 1 + (case.scheme.dummy_rows if case.scheme.wall_model == "dummy" else 0)
    rows = [[] for _ in range(nrows)]
    tags = [[] for _ in range(nrows)]
    for i, line in enumerate(lines):
        for k in range(nrows):
            row = offset_polyline(line, (0.5 + k) * l0)
            _check_offset(line, row, i, (0.5 + k) * l0, dummy=k > 0)
            pts = points_along(row, l0)
            rows[k].append(pts)
            tags[k].append(np.full(len(pts), i))
    empty = np.zeros((0, 2))
    xw = np.vstack(rows[0]) if lines else empty
    xd = np.vstack([p for r in rows[1:] for p in r]) if lines and nrows > 1 else empty
    tw = np.concatenate(tags[0]) if lines else np.zeros(0)
    td = np.concatenate([t for r in tags[1:] for t in r]) if lines and nrows > 1 else np.zeros(0)
    xs = np.vstack([xf, xw, xd])
    kind = np.concatenate([np.full(len(xf), FLUID), np.full(len(xw), WALL),
                           np.full(len(xd), DUMMY)]).astype(np.int8)
    wall = np.concatenate([np.full(len(xf), -1), tw, td]).astype(np.int32)
    keep = _dedupe(xs, l0, keep_first=len(xf))
    xs, kind, wall = xs[keep], kind[keep], wall[keep]
    lo, hi = np.array(case.domain.lower), np.array(case.domain.upper)
    out = ((xs < lo) | (xs > hi)).any(axis=1)
    if out.any():
        j = int(np.argmax(out))
        raise CaseError(f"domain: a {('fluid', 'wall', 'dummy')[kind[j]]} particle at "
                        f"{_fmt(xs[j])} falls outside the domain (leave "
                        f"{(case.scheme.dummy_rows + 1) * l0:.4g} m behind each wall)")
    return np.ascontiguousarray(xs), kind, wall


def _check_offset(line, row, i, s, dummy):
    """A row of particles s behind the wall surface exists only where the solid is more
    than 2 s across: the offset turns a segment back on itself (a closed obstacle thinner
    than that, a notch narrower) and would put particles on the fluid side."""
    a, b = line.segments()
    ra, rb = row.segments()
    back = np.einsum("ij,ij->i", rb - ra, b - a) <= 0.0
    if back.any():
        k = int(np.argmax(back))
        what = ("its dummy rows reach" if dummy else "its wall particle row lies")
        fix = ("use fewer scheme.dummy_rows or the single-layer wall model" if dummy
               else "refine particles.l0")
        raise CaseError(f"walls[{i}]: too thin near {_fmt(0.5 * (a[k] + b[k]))}: {what} "
                        f"{s:.4g} m behind the surface, so the solid must be more than "
                        f"{2 * s:.4g} m across there; make it wider or {fix}")


def outside_closed(x, line):
    """Even-odd rule: True for points outside the closed polyline."""
    p = line.points
    inside = np.zeros(len(x), bool)
    q = np.vstack([p, p[:1]])
    for a, b in zip(q[:-1], q[1:]):
        cross = (a[1] > x[:, 1]) != (b[1] > x[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = a[0] + (x[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        inside ^= cross & (x[:, 0] < xint)
    return ~inside


def _fmt(p):
    return "(" + ", ".join(f"{c:.4g}" for c in p) + ")"
