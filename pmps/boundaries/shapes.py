"""Wall geometry: each wall of a case as a 2D polyline of its physical surface, the rows
of particles behind it, and distances to it.

A wall type of the case file (``walls[k].type``) is a function in :data:`SHAPES` that turns
the wall's entry into a :class:`Polyline` oriented with the fluid on the left; arcs,
profiles and triangulated surfaces will be more entries there.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np

from ..case import CaseError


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


def _rectangle(w) -> Polyline:
    (x0, y0), (x1, y1) = w.lower, w.upper
    if w.open_top:
        return Polyline(np.array([[x0, y1], [x0, y0], [x1, y0], [x1, y1]], float), False)
    return Polyline(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float), True)


def _polyline(w) -> Polyline:
    pts = np.array(w.points, float)
    closed = len(pts) > 2 and np.allclose(pts[0], pts[-1])
    if closed:
        pts = pts[:-1]
    if w.fluid_side == "right":
        pts = pts[::-1].copy()
    return Polyline(pts, closed)


# walls[k].type -> the wall's surface
SHAPES = {"rectangle": _rectangle, "polyline": _polyline}


def wall_polyline(w) -> Polyline:
    """The wall surface of a case's wall entry, oriented with the fluid on the left."""
    return SHAPES[w.type](w)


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


def check_row(line: Polyline, row: Polyline, i, s, dummy):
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
        raise CaseError(f"walls[{i}]: too thin near {fmt(0.5 * (a[k] + b[k]))}: {what} "
                        f"{s:.4g} m behind the surface, so the solid must be more than "
                        f"{2 * s:.4g} m across there; make it wider or {fix}")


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
    # one pass over the points, 2D coordinates spelled out (the wall check runs every step)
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


def fmt(p):
    """A point as '(x, y)' for messages."""
    return "(" + ", ".join(f"{c:.4g}" for c in p) + ")"
