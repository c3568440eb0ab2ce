"""Walls that touch or overlap form one solid (issue 16): the surface the fluid sees is
the union's, so a wall particle whose stretch of surface is covered by another wall (a
block's base on the floor, the floor under it) stands for no surface at all.

Each wall's surface is sampled finely; a sample is covered when the point just in front
of it (on its fluid side) lies inside another wall's solid.  A wall or dummy particle is
covered when the nearest uncovered sample of any wall is more than l0/2 further from it
than its own wall's surface: the rows behind a covered stretch are buried in the union,
while the particles where two exposed surfaces meet (the union's corner, l0/sqrt(2) from
it at a right angle) stay, so the fluid sees one continuous row.  The same samples give
each wall particle the stretch of surface it stands for (the wall loads).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .shapes import distance_to_segments

# surface samples per l0 (the uncovered surface is located to l0/(2 SAMPLES))
SAMPLES = 20


def uncovered_samples(lines, i, l0):
    """The samples of wall i's surface that no other wall covers: points (M, 2), their
    lengths (M,) and the unit normals into the solid (M, 2).  The samples are the
    midpoints of equal sub-intervals of each segment, at most l0/SAMPLES long."""
    a, b = lines[i].segments()
    nout = lines[i].outward_normals()
    length = np.linalg.norm(b - a, axis=1)
    n = np.maximum(1, np.ceil(length / (l0 / SAMPLES)).astype(int))
    k = np.repeat(np.arange(len(a)), n)
    t = (np.concatenate([np.arange(m) for m in n]) + 0.5) / n[k]
    s, ds, nk = a[k] + t[:, None] * (b - a)[k], (length / n)[k], nout[k]
    probe = s - 1e-3 * l0 * nk                 # just in front of the surface
    free = np.ones(len(s), bool)
    for j, other in enumerate(lines):
        if j != i:
            free &= ~other.in_solid(probe)
    return s[free], ds[free], nk[free]


def covered(x, owner, lines, l0):
    """Mask of the solid particles x (N, 2) of walls ``owner`` (N,) whose surface another
    wall covers: nearest uncovered surface more than l0/2 further than their own."""
    bad = np.zeros(len(x), bool)
    if len(lines) < 2 or len(x) == 0:
        return bad
    exposed = np.vstack([uncovered_samples(lines, i, l0)[0] for i in range(len(lines))])
    if len(exposed) == 0:
        return ~bad
    d_exposed = cKDTree(exposed).query(x)[0]
    d_own = np.empty(len(x))
    for i, line in enumerate(lines):
        m = owner == i
        if m.any():
            d_own[m] = distance_to_segments(x[m], *line.segments())[0]
    return d_exposed > d_own + 0.5 * l0


def surface_shares(lines, l0, x, owner, box=None):
    """The stretch of surface each wall particle stands for, as the loads on it need:
    per particle x (N, 2) of wall ``owner`` (N,), A (N, 2) = the sum of length times the
    unit normal into the solid over the uncovered surface of its wall nearer to it than
    to the wall's other particles, and B (N,) = the sum of length times s x n (s the
    surface point: the moment about the origin).  Pressure P on the particle loads the
    wall with P A, of moment P (B - c x A) about c.  ``box`` (lower, upper): only the
    surface inside it counts."""
    A, B = np.zeros((len(x), 2)), np.zeros(len(x))
    for i in range(len(lines)):
        mine = np.flatnonzero(owner == i)
        if len(mine) == 0:
            continue
        s, ds, n = uncovered_samples(lines, i, l0)
        if box is not None:
            inside = ((s >= np.asarray(box[0])) & (s <= np.asarray(box[1]))).all(axis=1)
            s, ds, n = s[inside], ds[inside], n[inside]
        if len(s) == 0:
            continue
        near = mine[cKDTree(x[mine]).query(s)[1]]
        np.add.at(A, near, ds[:, None] * n)
        np.add.at(B, near, ds * (s[:, 0] * n[:, 1] - s[:, 1] * n[:, 0]))
    return A, B


def face_samples(lines, l0, point, face):
    """A sensor's face: (wall index, sample points (M, 2), lengths (M,)) of the uncovered
    surface within face/2 of ``point``, on the wall whose uncovered surface is nearest to
    it.  ValueError when that surface is more than l0/2 from the point (not on a wall)."""
    point = np.asarray(point, float)
    best = None
    for i in range(len(lines)):
        s, ds, _ = uncovered_samples(lines, i, l0)
        if len(s) == 0:
            continue
        d = np.linalg.norm(s - point, axis=1)
        if best is None or d.min() < best[0]:
            best = (d.min(), i, s, ds, d)
    if best is None or best[0] > 0.5 * l0 + l0 / SAMPLES:
        far = "there is none" if best is None else f"the nearest is {best[0]:.4g} m away"
        raise ValueError(f"within l0/2 = {0.5 * l0:.4g} m of a wall surface: {far}")
    _, i, s, ds, d = best
    inside = d <= 0.5 * face
    if not inside.any():          # a face shorter than a sample: the nearest sample
        inside = d == d.min()
    return i, s[inside], ds[inside]


def face_shares(lines, l0, x, owner, point, face):
    """The length (N,) of a sensor's face (:func:`face_samples`) each wall particle x (N, 2)
    of wall ``owner`` (N,) stands for: each sample goes to its wall's nearest particle, as
    in :func:`surface_shares`.  The face reads sum L P / sum L."""
    i, s, ds = face_samples(lines, l0, point, face)
    L = np.zeros(len(x))
    mine = np.flatnonzero(owner == i)
    if len(mine):
        np.add.at(L, mine[cKDTree(x[mine]).query(s)[1]], ds)
    return L
