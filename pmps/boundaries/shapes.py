"""Wall geometry: each wall of a case as a 2D polyline of its physical surface, the rows
of particles behind it, and distances to it.

A wall type of the case file (``walls[k].type``) is a function in :data:`SHAPES` that turns
the wall's entry into a :class:`Polyline` oriented with the fluid on the left.  Curved
walls (arcs, the WES crest, CSV profiles: :mod:`.curves`) are dense chains of short
segments; a vertex where the chain turns by more than :data:`CORNER` is a corner, and the
particle rows are placed by arc length along the smooth runs between corners.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np

from ..case import CaseError
from . import curves
from .segment_grid import point_segment_distance

# a vertex where the wall turns by more than this is a corner: the rows keep a particle on
# it; gentler turns (the samples of a curve) are passed through by arc length
CORNER = math.radians(15.0)


@dataclass(frozen=True)
class Polyline:
    """A wall surface: vertices (M, 2), closed or open, fluid on the left of travel."""
    points: np.ndarray
    closed: bool

    def segments(self):
        p = self.points
        q = np.vstack([p, p[:1]]) if self.closed else p
        return q[:-1], q[1:]

    @cached_property
    def corners(self):
        """Per vertex: True where the line turns by more than CORNER (an open line's two
        ends count as corners)."""
        a, b = self.segments()
        t = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
        before = np.roll(t, 1, axis=0)               # the segment ending at each vertex
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", before, t), -1.0, 1.0))
        if not self.closed:
            turn = np.append(turn, np.pi)             # the last point
            turn[0] = np.pi
        return turn > CORNER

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

    def in_solid(self, x):
        """True for the points (N, 2) inside the wall's solid: a closed line's dry side; an
        open line's dry side at its nearest segment, except where the nearest point is one
        of its free ends (beyond an end the side is undefined: not solid)."""
        if self.closed:
            return self.dry_closed(x)
        a, b = self.segments()
        _, seg = distance_to_segments(x, a, b)
        t = b[seg] - a[seg]
        s = np.einsum("ij,ij->i", x - a[seg], t) / np.einsum("ij,ij->i", t, t)
        end = ((seg == 0) & (s <= 1e-9)) | ((seg == len(a) - 1) & (s >= 1 - 1e-9))
        side = np.einsum("ij,ij->i", x - a[seg], self.outward_normals()[seg])
        return (side > 0) & ~end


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


def _arc(w) -> Polyline:
    c = np.asarray(w.centre, float)
    a0, a1 = (math.radians(a) for a in w.angles)
    start = c + w.radius * np.array([math.cos(a0), math.sin(a0)])
    pts = np.vstack([start, curves.arc_points(start, c, a1 - a0)])
    return _oriented(pts, w.fluid_side, closed=abs(abs(a1 - a0) - 2 * math.pi) < 1e-9)


def _path(w) -> Polyline:
    pts = curves.path_points(w.start, w.path)      # (csv files are absolute once loaded)
    closed = len(pts) > 2 and np.linalg.norm(pts[-1] - pts[0]) < 1e-12
    return _oriented(pts, w.fluid_side, closed)


def _oriented(pts, fluid_side, closed):
    if closed and np.linalg.norm(pts[0] - pts[-1]) < 1e-12:
        pts = pts[:-1]
    if fluid_side == "right":
        pts = pts[::-1].copy()
    return Polyline(np.ascontiguousarray(pts), closed)


# walls[k].type -> the wall's surface
SHAPES = {"rectangle": _rectangle, "polyline": _polyline, "arc": _arc, "path": _path}


def wall_polyline(w) -> Polyline:
    """The wall surface of a case's wall entry, oriented with the fluid on the left."""
    return SHAPES[w.type](w)


def offset_polyline(line: Polyline, s: float) -> Polyline:
    """The polyline moved a distance s away from the fluid, with mitred joints.  Where
    the offset is on the inside of a turn, the short segments a mitre overruns (the
    samples of a curve just after a corner) would run backwards: they are cut out and
    their neighbours joined where they meet."""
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
    a, b = line.segments()
    return _untangled(out, b - a, line.closed)


def _untangled(q, along, closed):
    """The chain q without the runs of segments that point against the surface's
    direction ``along`` (one per segment), each run replaced by the meeting point of the
    segments on either side.  Runs at an open end, or over half the chain (a solid too
    thin for the offset), are left for :func:`check_row` to report."""
    while True:
        seg = (np.vstack([q, q[:1]]) if closed else q)
        seg = seg[1:] - seg[:-1]
        back = np.einsum("ij,ij->i", seg, along) <= 0.0
        m = len(seg)
        if not back.any() or back.sum() > m // 2:
            break
        if closed:
            # start the chain where two forward segments meet, so no run wraps round
            ok = np.flatnonzero(~back & ~np.roll(back, 1))
            if len(ok) == 0:
                break
            q, along, back, seg = (np.roll(v, -ok[0], axis=0) for v in (q, along, back, seg))
        k0 = int(np.argmax(back))
        k1 = k0
        while k1 + 1 < m and back[k1 + 1]:
            k1 += 1
        if k0 == 0 or k1 == m - 1:           # at an open end
            break
        meet = _meet(q[k0 - 1], seg[k0 - 1], q[k1 + 1], seg[k1 + 1])
        q = np.vstack([q[:k0], meet[None, :], q[k1 + 2:]])
        along = np.delete(along, np.arange(k0, k1 + 1), axis=0)
    return Polyline(q, closed)


def _meet(p, d, q, e):
    """Where the line p + t d meets the line q + u e (the midpoint when parallel)."""
    den = d[0] * e[1] - d[1] * e[0]
    if abs(den) < 1e-14 * float(np.linalg.norm(d) * np.linalg.norm(e)):
        return 0.5 * (p + d + q)
    t = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / den
    return p + t * d


def points_along(line: Polyline, l0: float) -> np.ndarray:
    """Points along the line at spacing close to l0, placed by arc length along each run
    of segments between two corners (:attr:`Polyline.corners`), corners included once.

    A run between two corners gets round(L/l0) equal intervals.  A run that ends free (an
    open line's first or last) gets exact steps of l0 from its corner, so the rows of a
    tank's side wall stay on the fluid lattice; it stops at the last step that fits
    before the free end.  A closed line without corners (a circle) is one run.
    """
    pts = []
    for run, free_start, free_end in _runs(line):
        seg = np.linalg.norm(np.diff(run, axis=0), axis=1)
        length = float(seg.sum())
        if free_start and not free_end:
            # measure from the corner at the run's end back towards the free end
            n = int(np.floor(length / l0 + 1e-6))
            t = 1.0 - np.arange(n, 0, -1) * l0 / length     # excludes the corner itself
            t = t[t >= -1e-9]
        elif free_end:
            n = int(np.floor(length / l0 + 1e-6))
            t = np.arange(n + 1) * l0 / length              # from the corner (or first point)
        else:
            n = max(1, int(round(length / l0)))
            t = np.arange(n) / n
        pts.append(_at_fraction(run, seg, t))
    return np.vstack(pts)


def _runs(line: Polyline):
    """(vertices (k, 2), free start, free end) of each run between corners, in order."""
    p, corner = line.points, line.corners
    if line.closed:
        idx = np.flatnonzero(corner)
        if len(idx) == 0:
            yield np.vstack([p, p[:1]]), False, False
            return
        q = np.vstack([p[idx[0]:], p[:idx[0] + 1]])       # from the first corner round
        cut = np.append(idx - idx[0], len(p))
        for i0, i1 in zip(cut[:-1], cut[1:]):
            yield q[i0:i1 + 1], False, False
        return
    cut = np.flatnonzero(corner)                         # includes both ends
    for k, (i0, i1) in enumerate(zip(cut[:-1], cut[1:])):
        yield p[i0:i1 + 1], k == 0, k == len(cut) - 2


def _at_fraction(run, seg, t):
    """Points at fractions t of the run's arc length (a single segment: pa + t (pb - pa))."""
    if len(seg) == 1:
        return run[0][None, :] + t[:, None] * (run[1] - run[0])[None, :]
    cum = np.concatenate([[0.0], np.cumsum(seg)]) / seg.sum()
    k = np.clip(np.searchsorted(cum, t, side="right") - 1, 0, len(seg) - 1)
    local = (t - cum[k]) / (cum[k + 1] - cum[k])
    return run[k] + local[:, None] * (run[k + 1] - run[k])


def check_row(line: Polyline, row: Polyline, i, s, dummy):
    """A row of particles s behind the wall surface exists only where the solid is more
    than 2 s across: the offset turns a segment back on itself (a closed obstacle thinner
    than that, a notch narrower) and would put particles on the fluid side.  Checked on
    the row: every vertex at least s from the surface, every segment running with the
    surface segment nearest to it."""
    a, b = line.segments()
    ra, rb = row.segments()
    d, _ = distance_to_segments(row.points, a, b)
    _, near = distance_to_segments(0.5 * (ra + rb), a, b)
    back = np.einsum("ij,ij->i", rb - ra, (b - a)[near]) <= 0.0
    close = d < s * (1 - 1e-6)
    if back.any() or close.any():
        where = ra[int(np.argmax(back))] if back.any() else row.points[int(np.argmax(close))]
        what = ("its dummy rows reach" if dummy else "its wall particle row lies")
        fix = ("use fewer scheme.dummy_rows or the single-layer wall model" if dummy
               else "refine particles.l0")
        raise CaseError(f"walls[{i}]: too thin near {fmt(where)}: {what} "
                        f"{s:.4g} m behind the surface, so the solid must be more than "
                        f"{2 * s:.4g} m across there; make it wider or {fix}")


def check_curve(line: Polyline, i, l0):
    """A wall the particle rows can follow: it does not cross itself, and between corners
    it bends no tighter than a radius of l0 (spacing l0 along a tighter curve cannot
    represent it)."""
    a, b = line.segments()
    m = len(a)
    for k in range(m - 2):
        # segments after k and not adjacent to it (a closed line's last touches its first)
        js = np.arange(k + 2, m - 1 if (line.closed and k == 0) else m)
        if len(js) and _crossing(a[k], b[k], a[js], b[js]).any():
            j = int(js[np.argmax(_crossing(a[k], b[k], a[js], b[js]))])
            raise CaseError(f"walls[{i}]: the wall crosses itself near {fmt(a[k])} and "
                            f"{fmt(a[j])}")
    seg = np.linalg.norm(b - a, axis=1)
    t = (b - a) / seg[:, None]
    # at vertex v, between the segments v - 1 and v (an open line's ends have no turn)
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", np.roll(t, 1, axis=0), t), -1.0, 1.0))
    span = 0.5 * (np.roll(seg, 1) + seg)
    corner = line.corners[:m]
    if not line.closed:
        turn[0] = 0.0
    radius = np.where(~corner & (turn > 1e-9), span / np.maximum(turn, 1e-300), np.inf)
    if (radius < l0).any():
        k = int(np.argmin(radius))
        raise CaseError(f"walls[{i}]: bends with a radius of {radius[k]:.3g} m near "
                        f"{fmt(line.points[k])}, tighter than l0 = {l0:.4g} m can follow: "
                        "refine particles.l0, or make the bend a corner (a turn of more than "
                        "15 degrees at one vertex)")


def _crossing(p, q, a, b):
    """Whether segment p-q properly crosses each segment a[j]-b[j] (touching ends do not
    count)."""
    def orient(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - \
               (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])
    d1, d2 = orient(a, b, p), orient(a, b, q)
    d3, d4 = orient(p, q, a), orient(p, q, b)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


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
    # one pass over the points, 2D coordinates spelled out; the arithmetic is the segment
    # grid's, so the per-step queries there agree with this one bit for bit
    n = x.shape[0]
    best = np.full(n, np.inf)
    arg = np.zeros(n, dtype=np.int64)
    for k in range(a.shape[0]):
        for i in range(n):
            d = point_segment_distance(x[i, 0], x[i, 1], a[k, 0], a[k, 1], b[k, 0], b[k, 1])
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
