"""Initial particles: fluid regions on a lattice of spacing l0, wall rows and dummy rows.

Coordinates in a case file are physical surfaces.  A fluid region is filled with
particles at cell centres (l0/2 inside the faces of a box; a polygon or an ellipse keeps
the cells of its bounding box's lattice whose centres lie inside it).  A wall's particle row lies l0/2
behind its surface (on the side away from the fluid), so the first fluid row is one
l0 from the wall row; the dummy rows follow at further steps of l0.  Walls are 2D
polylines (a rectangle is a closed one); the particle arrays are (N, d).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .boundaries import openings, solids
from .boundaries.shapes import (Polyline, check_curve, check_row, distance_to_segments,
                                fmt, offset_polyline, outside_closed, points_along,
                                wall_polyline)
from .case import CaseError
from .case.rules import fluid_bounds
from .particles import DUMMY, FLUID, WALL
from .stages.registry import get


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


def fluid_region(b, l0) -> np.ndarray:
    """The lattice points of a fluid region (a case's fluid entry)."""
    lower, upper = fluid_bounds(b)
    x = fluid_block(lower, upper, l0)
    if b.type == "polygon":
        # inside, and not on an edge (a lattice point on it belongs to neither side)
        poly = Polyline(np.array(b.points, float), True)
        on_edge = distance_to_segments(x, *poly.segments())[0] < 1e-9 * l0
        x = x[~outside_closed(x, poly) & ~on_edge]
    elif b.type == "ellipse":
        x = x[(((x - np.array(b.centre)) / np.array(b.radii)) ** 2).sum(axis=1) <= 1.0]
    if len(x) == 0:
        raise ValueError("holds no lattice point (smaller than l0?)")
    return x


class Generated(tuple):
    """What :func:`generate` returns: the tuple (x, kind, wall), with ``region`` (N,): the
    fluid entry each particle was filled from (-1 for the others)."""

    def __new__(cls, x, kind, wall, region):
        out = super().__new__(cls, (x, kind, wall))
        out.region = region
        return out


def _dedupe(x, l0, keep_first=0, domain=None):
    """Drop points closer than 0.5 l0 to an earlier point (the first keep_first are kept);
    with ``domain`` distances wrap across its periodic axes (a wall row's end point on
    the upper face is its first point's image)."""
    if len(x) == 0:
        return np.ones(0, bool)
    box = None
    if domain is not None and any(domain.periodic):
        lo, hi = np.array(domain.lower), np.array(domain.upper)
        per = np.array(domain.periodic)
        # a non-periodic axis gets a box far longer than the points' spread
        box = np.where(per, hi - lo, 10.0 * (hi - lo) + 10.0 * l0)
        x = np.where(per, np.mod(x - lo, box), x - lo + 4.0 * (hi - lo) + 4.0 * l0)
        x = np.minimum(x, np.nextafter(box, 0))
    tree = cKDTree(x, boxsize=box)
    keep = np.ones(len(x), bool)
    for i, j in sorted(tree.query_pairs(0.5 * l0)):
        if keep[i] and j >= keep_first:
            keep[j] = False
    return keep


def generate(case):
    """All initial particles of a case: (x (N, d), kind (N,), wall (N,)), fluid first, then
    walls, then dummies; ``wall`` is the index of the case's wall entry (-1 for fluid).

    Raises CaseError when fluid blocks overlap each other or a wall, or particles fall
    outside the domain.  The initial particles' global ids are their rows here.
    """
    l0 = case.l0
    fluid = []
    for i, b in enumerate(case.fluid):
        try:
            fluid.append(fluid_region(b, l0))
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
                        f"{fmt(xf[j])}")
    lines = [wall_polyline(w) for w in case.walls]
    for i, line in enumerate(lines):
        check_curve(line, i, l0)
    xf, owner = _fit_walls(case, xf, owner, lines)
    for k, pr in enumerate(case.probes):
        if pr.face is not None:    # a sensor's face lies on a wall's surface
            try:
                solids.face_samples(lines, l0, pr.position, pr.face)
            except ValueError as e:
                raise CaseError(f"probes[{k}].position: expected a point on a wall for a "
                                f"probe with a face, {e}") from None
    _check_wall_velocity(case, lines)
    nrows = 1 + get("wall_model", case.scheme.wall_model).dummy_rows(case.scheme)
    rows = [[] for _ in range(nrows)]
    tags = [[] for _ in range(nrows)]
    for i, line in enumerate(lines):
        for k in range(nrows):
            row = offset_polyline(line, (0.5 + k) * l0)
            check_row(line, row, i, (0.5 + k) * l0, dummy=k > 0)
            pts = points_along(row, l0)
            rows[k].append(pts)
            tags[k].append(np.full(len(pts), i))
    empty = np.zeros((0, 2))
    xw = np.vstack(rows[0]) if lines else empty
    xd = np.vstack([p for r in rows[1:] for p in r]) if lines and nrows > 1 else empty
    tw = np.concatenate(tags[0]) if lines else np.zeros(0)
    td = np.concatenate([t for r in tags[1:] for t in r]) if lines and nrows > 1 else np.zeros(0)
    # walls that touch form one solid: a wall particle whose surface another wall covers
    # is buried in it, a dummy where the model has dummy rows, else not made
    cov = solids.covered(xw, tw, lines, l0)
    if cov.any():
        if nrows > 1:
            xd, td = np.vstack([xw[cov], xd]), np.concatenate([tw[cov], td])
        xw, tw = xw[~cov], tw[~cov]
    xs = np.vstack([xf, xw, xd])
    kind = np.concatenate([np.full(len(xf), FLUID), np.full(len(xw), WALL),
                           np.full(len(xd), DUMMY)]).astype(np.int8)
    wall = np.concatenate([np.full(len(xf), -1), tw, td]).astype(np.int32)
    region = np.concatenate([owner, np.full(len(xs) - len(xf), -1)]).astype(np.int32)
    keep = _dedupe(xs, l0, keep_first=len(xf), domain=case.domain)
    xs, kind, wall, region = xs[keep], kind[keep], wall[keep], region[keep]
    lo, hi = np.array(case.domain.lower), np.array(case.domain.upper)
    out = ((xs < lo) | (xs > hi)).any(axis=1)
    if out.any():
        j = int(np.argmax(out))
        raise CaseError(f"domain: a {('fluid', 'wall', 'dummy')[kind[j]]} particle at "
                        f"{fmt(xs[j])} falls outside the domain (leave "
                        f"{(case.scheme.dummy_rows + 1) * l0:.4g} m behind each wall)")
    # the inlets' inflow rows (after the rest: the ids of the others do not change)
    x, kind, wall = openings.initial_particles(case, np.ascontiguousarray(xs), kind, wall)
    return Generated(x, kind, wall, np.concatenate([region, np.full(len(x) - len(xs), -1)]))


def _check_wall_velocity(case, lines):
    """A moving wall's velocity lies along every segment of it (its particles stay put)."""
    for i, (w, line) in enumerate(zip(case.walls, lines)):
        if w.velocity is None:
            continue
        v = np.array(w.velocity)
        normal = np.abs(line.outward_normals() @ v)
        if (normal > 1e-9 * max(np.linalg.norm(v), 1e-300)).any():
            raise CaseError(f"walls[{i}].velocity: expected a velocity along the wall "
                            f"(its particles do not move), got {list(w.velocity)}, "
                            f"{normal.max():.3g} m/s across a segment")


def _fit_walls(case, xf, owner, lines):
    """The fluid points without those behind a wall or closer than l0/2 to its surface in
    the regions with fit_walls; in the others such a point is a case error."""
    l0 = case.l0
    fit = np.array([b.fit_walls for b in case.fluid])[owner]
    drop = np.zeros(len(xf), bool)
    for i, line in enumerate(lines):
        a, b = line.segments()
        d, seg = distance_to_segments(xf, a, b)
        near = d < (0.5 - case.particles.jitter) * l0 * (1 - 1e-6)
        # fluid on the wall's fluid side: (x - a) . outward normal < 0 at the nearest segment
        if line.closed:
            wrong = line.dry_closed(xf)
        else:
            wrong = np.einsum("ij,ij->i", xf - a[seg], line.outward_normals()[seg]) > 0
        bad = near & ~fit
        if bad.any():
            j = int(np.argmax(bad))
            raise CaseError(f"fluid[{owner[j]}]: overlaps walls[{i}]: a fluid particle at "
                            f"{fmt(xf[j])} is {d[j]:.4g} m from the wall surface "
                            f"(needs at least l0/2 = {0.5 * l0:.4g} m; or set "
                            f"fluid[{owner[j]}].fit_walls)")
        bad = wrong & ~fit
        if bad.any():
            j = int(np.argmax(bad))
            raise CaseError(f"fluid[{owner[j]}]: lies behind walls[{i}] (fluid particle at "
                            f"{fmt(xf[j])} is on the dry side of the wall surface; or set "
                            f"fluid[{owner[j]}].fit_walls)")
        drop |= near | wrong
    for k in np.unique(owner):
        if (owner == k).any() and (drop[owner == k]).all():
            raise CaseError(f"fluid[{k}]: every lattice point lies behind or within l0/2 "
                            "of a wall")
    return xf[~drop], owner[~drop]
