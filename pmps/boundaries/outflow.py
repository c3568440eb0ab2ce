"""Outflow (method.md section 4, "Outflow"; docs/boundaries.md): a fluid particle that has
crossed an outlet line (and is still in the domain: beyond it the domain box counts it) is
removed and counted; its id is never reused.

The optional buffer: the fluid within ``buffer`` l0 before the line are Dirichlet rows of
the PPE at the hydrostatic pressure P = rho |g| (eta - z), and they keep the velocity they
entered it with (at the line their neighbourhood is one-sided, and the gradient there
would pull them out faster than the flow arrives).  eta is ``level`` when given: a
tailwater, the downstream control a subcritical channel needs; otherwise the local free
surface, l0/2 above the highest fluid particle within l0 horizontally (where the fluid's
own pressure extrapolates to 0), a zero-gradient outlet whose level may drift (measured:
docs/boundaries.md).  Without a buffer the fluid at the line has no neighbours beyond it,
becomes a free-surface (P = 0) particle and the water drains out as over a free overfall.
"""
from __future__ import annotations

import numpy as np

from .openings import OpenLine


class Outlet:
    def __init__(self, setup, entry):
        case, c = setup.case, setup.c
        self.name, self.dist = entry.name, setup.dist
        self.key = f"outlet {entry.name}"
        self.line = OpenLine(entry)
        self.lower = np.array(case.domain.lower, dtype=float)
        self.upper = np.array(case.domain.upper, dtype=float)
        self.l0, self.rho = c.l0, c.rho
        g = np.asarray(c.gravity, dtype=float)
        self.g = float(np.linalg.norm(g))
        self.up = -g / self.g if self.g > 0 else np.array([0.0, 1.0])
        self.across = np.array([self.up[1], -self.up[0]])   # horizontal
        self.buffer = entry.buffer * c.l0
        self.level = entry.level
        self.removed = 0     # over all ranks since t = 0

    def remove(self, parts, t):
        """The owned fluid particles beyond the line, within its length (collective)."""
        along, s = self.line.coords(parts.x)
        inside = ((parts.x >= self.lower) & (parts.x <= self.upper)).all(axis=1)
        out = parts.fluid & inside & self.line.within(along) & (s < 0.0)
        n = self.dist.sum(int(out.sum()))
        if not n:
            return None
        self.removed += n
        return out

    def counts(self):
        return {("removed", self.name): self.removed}

    def state(self):
        return {self.key: {"removed": self.removed}}

    def resume(self, removed, saved):
        mine = (saved or {}).get(self.key)
        self.removed = int(mine["removed"]) if mine else 0

    def summary(self, dist):
        return {"outlets": {self.name: {"removed": self.removed}}}


class BufferedOutlet(Outlet):
    """An outlet with a buffer band (outlets[k].buffer > 0): the buffer's hydrostatic
    Dirichlet rows, and its particles' velocities held."""

    def after_move(self, st, x, u):
        """The buffer's particles keep the velocity they came in with: the pressure gradient
        of a one-sided neighbourhood at the line (and gravity, which the hydrostatic
        pressure there balances) would pull them out faster than the flow arrives."""
        p = st.parts
        along, s = self.line.coords(p.x)
        rows = p.fluid & self.line.within(along) & (s >= 0.0) & (s < self.buffer)
        u[rows] = p.u[rows]
        x[rows] = p.x[rows] + st.dt * p.u[rows]

    def surface(self, st, flags):
        """The buffer's fluid rows become Dirichlet rows at the hydrostatic pressure
        (st.p_fixed, set on every rank so that the pressure stage exchanges it)."""
        if st.p_fixed is None:
            st.p_fixed = np.zeros(st.n)
        along, s = self.line.coords(st.x)
        near = st.fluid & self.line.within(along) & (s > -self.l0) & (s < self.buffer + 2 * self.l0)
        rows = np.flatnonzero(near[:st.n] & (s[:st.n] >= 0.0) & (s[:st.n] < self.buffer))
        if len(rows):
            z = st.x @ self.up
            if self.level is not None:
                eta = self.level
            else:
                cand = np.flatnonzero(near)
                h = st.x @ self.across
                column = np.abs(h[rows][:, None] - h[cand][None, :]) < self.l0
                # the surface l0/2 above the top particle's centre, where the fluid's own
                # pressure extrapolates to 0 (and where the elevation gauge puts it)
                eta = np.where(column, z[cand][None, :], -np.inf).max(axis=1) + 0.5 * self.l0
            st.p_fixed[rows] = self.rho * self.g * np.maximum(eta - z[rows], 0.0)
            flags = flags.copy()
            flags[rows] = True
        return flags
