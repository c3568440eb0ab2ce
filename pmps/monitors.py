"""Monitors: scalar observables of the particles, written beside the probes.

Declared in the case file (``monitors:``) so that a surge front or a residual column
height is configuration, not code.  (The wall-penetration count is a boundary check:
pmps.boundaries.penetration.)
"""
from __future__ import annotations

import numpy as np


def monitor_values(case, parts, n_star, n0, dist, surface=None):
    """Values of the case's monitors for the owned particles (collective).  ``n_star``:
    the last step's n* of the owned rows (before the first step: n^0); ``surface``: the
    free-surface flags that go with it (default parts.surface)."""
    surface = parts.surface if surface is None else surface
    out = []
    fluid = parts.fluid
    for m in case.monitors:
        if m.type == "extent":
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
