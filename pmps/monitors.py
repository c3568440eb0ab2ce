"""Monitors: scalar observables of the particles, written beside the probes.

Declared in the case file (``monitors:``) so that a surge front or a residual column
height is configuration, not code.  (The wall-penetration count is a boundary check:
pmps.boundaries.penetration.)
"""
from __future__ import annotations

import numpy as np

from .boundaries.shapes import wall_polyline
from .boundaries.solids import face_shares, surface_shares
from .particles import is_wall_row


def monitor_values(case, parts, n_star, n0, dist, surface=None, counts=None):
    """Values of the case's monitors for the owned particles (collective).  ``n_star``:
    the last step's n* of the owned rows (before the first step: n^0); ``surface``: the
    free-surface flags that go with it (default parts.surface); ``counts``: the
    boundaries' running counts, {("created" | "removed", name): n}."""
    surface = parts.surface if surface is None else surface
    out = []
    fluid = parts.fluid
    for m in case.monitors:
        if m.type in GAUGES:
            out.append(GAUGES[m.type](case, m, parts, dist, counts or {}))
        elif m.type == "extent":
            band = fluid & (np.abs(parts.x[:, m.band_axis] - m.band_from) <= m.band * case.l0)
            if m.gap > 0:
                # connected to the origin: the band's coordinates from every rank (a few
                # hundred numbers at most), walked on rank 0
                along = dist.gather(parts.x[band, m.axis])
                v = dist.bcast(connected_extent(np.concatenate(along), m.origin, m.gap * case.l0)
                               if along is not None else None)
            else:
                local = parts.x[band, m.axis].max() if band.any() else -np.inf
                v = dist.max(local)
            if np.isfinite(v):
                v = v - m.origin + (0.5 * case.l0 if m.particle_radius else 0.0)
            else:
                v = float("nan")
            out.append(v)
        elif m.type == "kinetic_energy":
            e = 0.5 * case.physics.density * case.l0 ** case.dim * float((parts.u[fluid] ** 2).sum())
            out.append(dist.sum(e))
        elif n_star is None:   # no densities given: nothing to report
            out.append(float("nan"))
        else:  # density: mean n*/n0 over interior (non-surface) fluid particles
            interior = fluid & ~surface
            s = dist.sum(np.array([n_star[interior].sum() / n0, float(interior.sum())]))
            out.append(s[0] / s[1] if s[1] else float("nan"))
    return out


def connected_extent(values, origin, gap):
    """The largest of ``values`` (coordinates along an axis) reachable from ``origin``
    upwards in steps of at most ``gap``; -inf when none lies within gap of origin.  A
    splash droplet beyond an empty stretch longer than ``gap`` does not count."""
    v = np.sort(np.asarray(values, dtype=float))
    v = v[v >= origin - gap]
    if len(v) == 0 or v[0] > origin + gap:
        return -np.inf
    broken = np.flatnonzero(np.diff(v) > gap)
    return float(v[broken[0]] if len(broken) else v[-1])


# -- gauges (docs/boundaries.md) -------------------------------------------------
def elevation(case, m, parts, dist, counts):
    """The free surface at x = m.at [m], minus m.origin; nan when the band is dry.  method
    top: the highest fluid particle within m.band l0 of it reached from the band's lowest
    (the bed) in steps of at most m.gap l0, plus l0/2 (the half-height a particle stands
    for); piezometric: the mean of z + P/(rho g) over the band's fluid particles more than
    m.below l0 under that top (nan while their pressure is still all zero: before the
    first solve)."""
    up = case.dim - 1
    band = parts.fluid & (np.abs(parts.x[:, 0] - m.at) <= m.band * case.l0)
    # one gather: the heights, and the pressures where the method reads them
    cols = [parts.x[band, up]] + ([parts.p[band]] if m.method == "piezometric" else [])
    got = dist.gather(np.column_stack(cols))
    level = None
    if got is not None:
        got = np.concatenate(got)
        if len(got):
            z = got[:, 0]
            top = (connected_extent(z, z.min(), m.gap * case.l0) if m.gap > 0 else z.max())
            level = top + 0.5 * case.l0
            if m.method == "piezometric":
                deep = z < top - m.below * case.l0
                p = got[deep, 1]
                g = float(np.linalg.norm(case.physics.gravity))
                level = (float(np.mean(z[deep] + p / (case.physics.density * g)))
                         if np.any(p != 0.0) else None)
    level = dist.bcast(level)
    return float("nan") if level is None else level - m.origin


def flux(case, m, parts, dist, counts):
    """The volume flux per metre of width through m.line, positive towards its left:
    l0^2 sum u.n / (2 band l0) over the moving particles (fluid and inflow rows) within
    m.band l0 of the line and over its length [m^2/s] (each particle carries l0^2)."""
    a, b = (np.array(p, dtype=float) for p in m.line)
    length = float(np.linalg.norm(b - a))
    t = (b - a) / length
    n = np.array([-t[1], t[0]])
    r = parts.x - a
    along, s = r @ t, r @ n
    half = m.band * case.l0
    band = parts.moves & (np.abs(s) <= half) & (along >= 0) & (along <= length)
    return dist.sum(float((parts.u[band] @ n).sum())) * case.l0 ** 2 / (2.0 * half)


def running_count(case, m, parts, dist, counts):
    """Particles created by the inlet, or removed by the outlet (or the domain box),
    m.of, since t = 0."""
    return float(counts.get((m.type, m.of), 0))


def force(case, m, parts, dist, counts):
    """The load of the fluid on wall m.wall: sum over its wall particles of P A (A: the
    stretch of surface each stands for along the normal into the solid,
    :func:`pmps.boundaries.solids.surface_shares`), the component along m.axis [N/m], or
    with m.moment its moment about that point [N m/m] (collective)."""
    gid, A, B = _shares(case, m, parts, dist)
    own = is_wall_row(parts.kind) & (parts.wall == m.wall)
    k = np.searchsorted(gid, parts.gid[own])
    p = parts.p[own]
    if m.moment is None:
        v = float(p @ A[k, m.axis])
    else:
        cx, cy = m.moment
        v = float(p @ (B[k] - (cx * A[k, 1] - cy * A[k, 0])))
    return dist.sum(v)


# per monitor name (and ("face", k) per face probe k): the case, and the sorted
# wall-particle global ids with their surface shares (wall particles are never created,
# removed or moved: one table serves every step)
_SHARES = {}


def _shares(case, m, parts, dist):
    """The wall particles' surface shares for monitor m (gid sorted, A, B) over all ranks
    (collective on the first call for a case)."""
    def build(x, gid, wall, lines):
        return (gid, *surface_shares(lines, case.l0, x, wall, m.box))
    return _wall_table(m.name, case, parts, dist, build)


def face_sums(case, k, parts, dist):
    """(sum L_j P_j, sum L_j) over this rank's wall particles j for probe k, which has a
    face: L_j the stretch of the face that particle j stands for
    (:func:`pmps.boundaries.solids.face_shares`); the sums over all ranks give the face's
    mean pressure (collective on the first call for a case, as the table is made)."""
    pr = case.probes[k]

    def build(x, gid, wall, lines):
        L = face_shares(lines, case.l0, x, wall, pr.position, pr.face)
        return gid[L > 0], L[L > 0]
    gid, L = _wall_table(("face", k), case, parts, dist, build)
    own = is_wall_row(parts.kind)
    g = parts.gid[own]
    at = np.minimum(np.searchsorted(gid, g), max(len(gid) - 1, 0))
    hit = gid[at] == g if len(gid) else np.zeros(len(g), bool)
    w = L[at[hit]]
    return float(w @ parts.p[own][hit]), float(w.sum())


def _wall_table(key, case, parts, dist, build):
    """A table over every rank's wall particles, made once per case and key: rank 0
    gathers them (x, gid, wall; sorted by gid) and calls build(x, gid, wall, lines), the
    result is broadcast (collective on the first call)."""
    have = _SHARES.get(key)
    if have is not None and have[0] is case:
        return have[1]
    rows = is_wall_row(parts.kind)
    got = dist.gather((parts.x[rows], parts.gid[rows], parts.wall[rows]))
    table = None
    if got is not None:
        x = np.concatenate([g[0] for g in got]).reshape(-1, case.dim)
        gid = np.concatenate([g[1] for g in got])
        wall = np.concatenate([g[2] for g in got])
        order = np.argsort(gid)
        table = build(x[order], gid[order], wall[order],
                      [wall_polyline(w) for w in case.walls])
    table = dist.bcast(table)
    _SHARES[key] = (case, table)
    return table


GAUGES = {"elevation": elevation, "flux": flux, "created": running_count,
          "removed": running_count, "force": force}
