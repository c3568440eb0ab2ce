"""Open boundaries' geometry: the line of an inlet or an outlet, the inflow rows a case
starts with, and the checks that need the case's particles (an inlet must touch the
fluid, its rows fit in the domain, an outlet must not lie in a wall).

A line runs from its first point to its second; ``fluid_side`` says on which side of that
direction the fluid lies.  Coordinates along it: ``along`` from the first point, ``s``
along the normal into the fluid (s > 0: the fluid side).
"""
from __future__ import annotations

import numpy as np

from ..case import CaseError
from ..particles import INFLOW, INFLOW_BACK, is_fluid
from .shapes import distance_to_segments, fmt, wall_polyline


class OpenLine:
    """An inlet's or an outlet's line: first point a, unit tangent t, unit normal n into
    the fluid, length L."""

    def __init__(self, entry):
        a, b = (np.array(p, dtype=float) for p in entry.points)
        self.a, self.length = a, float(np.linalg.norm(b - a))
        self.t = (b - a) / self.length
        left = np.array([-self.t[1], self.t[0]])
        self.n = left if entry.fluid_side == "left" else -left

    def coords(self, x):
        """(along, s) of points (N, 2): distance from the first point along the line and
        signed distance from it towards the fluid."""
        r = x - self.a
        return r @ self.t, r @ self.n

    def within(self, along):
        """Points whose projection falls on the line."""
        return (along >= 0.0) & (along <= self.length)


class InletRows:
    """The lattice of an inlet's inflow particles: floor(L/l0) columns at start + (j + 1/2)
    l0 along the line, each with its speed (the profile) and the distance travelled since
    its last row was made; row k of column j lies at s = travel_j - (k + 1/2) l0.  The
    columns are laid from the line's lower end (along gravity), as the fluid's lattice is
    from its floor, so a line that is not a whole number of l0 leaves its remainder at the
    top, by the free surface, not in a strip between the rows and the bed."""

    def __init__(self, inlet, l0, gravity):
        self.line = OpenLine(inlet)
        self.l0, self.rows = l0, int(inlet.rows)
        self.ncol = int(np.floor(self.line.length / l0 + 1e-6))
        rest = self.line.length - self.ncol * l0
        self.start = rest if rest > 1e-9 * l0 and _lower_end(self.line, gravity) == 1 else 0.0
        self.along = self.start + (np.arange(self.ncol) + 0.5) * l0
        self.speed = column_speeds(inlet, self.along, self.line, gravity)
        self.ramp = float(inlet.ramp)

    def factor(self, t):
        """The share of the full speed at time t: (1 - cos(pi t / ramp)) / 2 over the ramp
        (a start from rest without a jump in velocity or acceleration's sign), then 1."""
        if self.ramp <= 0.0 or t >= self.ramp:
            return 1.0
        return 0.5 * (1.0 - np.cos(np.pi * max(t, 0.0) / self.ramp))

    def advance(self, t, dt):
        """The distance per unit of full speed travelled from t to t + dt (dt itself when
        there is no ramp): the integral of ``factor``, so the rows keep to the ramp
        whatever the steps."""
        if self.ramp <= 0.0 or t >= self.ramp:
            return dt
        return self._integral(t + dt) - self._integral(t)

    def _integral(self, t):
        T = self.ramp
        if t >= T:
            return 0.5 * T + (t - T)
        return 0.5 * t - 0.5 * T / np.pi * np.sin(np.pi * t / T)

    def positions(self, cols, rows, travel):
        """Positions (N, 2) of rows ``rows`` of columns ``cols`` at the given travel."""
        line = self.line
        s = travel[cols] - (np.asarray(rows) + 0.5) * self.l0
        return line.a + np.outer(self.along[cols], line.t) + np.outer(s, line.n)

    def velocities(self, cols, factor=1.0):
        """The columns' velocities, at ``factor`` of their full speed (the ramp)."""
        speed = self.speed[cols] if factor == 1.0 else factor * self.speed[cols]
        return np.outer(speed, self.line.n)

    def initial(self):
        """Every row of every column at travel 0: (positions, kinds)."""
        cols, rows = np.meshgrid(np.arange(self.ncol), np.arange(self.rows), indexing="ij")
        cols, rows = cols.ravel(), rows.ravel()
        x = self.positions(cols, rows, np.zeros(self.ncol))
        return x, np.where(rows == 0, INFLOW, INFLOW_BACK).astype(np.int8)

    def mine(self, x):
        """Which of the points (N, 2) are this inlet's inflow particles (by position: on
        the columns, from a row behind the last to one l0 in front of the line)."""
        along, s = self.line.coords(x)
        return (self.on_columns(along)
                & (s > -(self.rows + 1) * self.l0) & (s < 1.5 * self.l0))

    def on_columns(self, along):
        """Points whose projection falls on the columns' span of the line."""
        return (along >= self.start) & (along <= self.start + self.ncol * self.l0)

    def place(self, x, travel):
        """(column, row) of inflow points (N, 2) from their positions at ``travel``: row
        -1 has passed the line by l0/2 and becomes fluid."""
        along, s = self.line.coords(x)
        col = np.clip(np.floor((along - self.start) / self.l0).astype(np.int64), 0, self.ncol - 1)
        row = np.rint((travel[col] - s) / self.l0 - 0.5).astype(np.int64)
        return col, row


def _lower_end(line, gravity):
    """0 if the line's first point is its lower end along gravity (or no end is lower),
    1 if the second is."""
    g = np.asarray(gravity, dtype=float)
    up = -g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.zeros(2)
    return 0 if line.t @ up >= 0 else 1


def column_speeds(inlet, along, line, gravity):
    """Speed of each column: the inlet's velocity, or a power law in the height z above
    the line's lower end (along gravity), scaled so that the columns' mean is the velocity."""
    if inlet.profile == "uniform":
        return np.full(len(along), inlet.velocity)
    z = along if _lower_end(line, gravity) == 0 else line.length - along
    f = (z / line.length) ** inlet.exponent
    return inlet.velocity * f / f.mean()


def initial_particles(case, x, kind, wall):
    """The case's particles plus the inflow rows of its inlets (appended, so the other
    particles keep their ids), after the checks of the inlets and outlets against them.
    CaseError: an inlet that touches no fluid, has fluid behind it or whose rows leave
    the domain; an outlet in a wall."""
    if not case.inlets and not case.outlets:
        return x, kind, wall
    l0 = case.l0
    fluid = x[is_fluid(kind)]
    lines = [wall_polyline(w) for w in case.walls]
    add_x, add_k = [x], [kind]
    for i, inlet in enumerate(case.inlets):
        rows = InletRows(inlet, l0, case.physics.gravity)
        along, s = rows.line.coords(fluid)
        on = rows.on_columns(along)
        if not (on & (s > 0) & (s < l0)).any():
            raise CaseError(f"inlets[{i}]: does not touch the fluid (no fluid particle within "
                            f"l0 in front of the line on its fluid_side, {inlet.fluid_side})")
        behind = on & (s <= 0) & (s > -(inlet.rows + 0.5) * l0)
        if behind.any():
            raise CaseError(f"inlets[{i}]: fluid lies behind the line, where the inflow rows "
                            f"go (a fluid particle at {fmt(fluid[np.argmax(behind)])})")
        xi, ki = rows.initial()
        lo, hi = np.array(case.domain.lower), np.array(case.domain.upper)
        out = ((xi < lo) | (xi > hi)).any(axis=1)
        if out.any():
            raise CaseError(f"inlets[{i}]: its inflow rows reach outside the domain (a "
                            f"particle at {fmt(xi[np.argmax(out)])}; they take "
                            f"{inlet.rows} l0 behind the line)")
        add_x.append(xi)
        add_k.append(ki)
    for i, outlet in enumerate(case.outlets):
        line = OpenLine(outlet)
        mid = line.a + 0.5 * line.length * line.t
        j = in_wall(mid, lines, l0)
        if j is not None:
            raise CaseError(f"outlets[{i}]: lies in walls[{j}] (its midpoint {fmt(mid)} is "
                            "on or behind the wall surface)")
    n_new = sum(len(k) for k in add_k[1:])
    return (np.ascontiguousarray(np.vstack(add_x)), np.concatenate(add_k).astype(np.int8),
            np.concatenate([wall, np.full(n_new, -1, dtype=wall.dtype)]))


def in_wall(p, lines, l0):
    """The index of a wall whose surface ``p`` lies on (within l0/2) or behind (its dry
    side: inside an obstacle, outside a container, within 2 l0 behind an open wall),
    else None."""
    x = np.asarray(p, dtype=float)[None, :]
    for j, line in enumerate(lines):
        a, b = line.segments()
        d, seg = distance_to_segments(x, a, b)
        if d[0] < 0.5 * l0:
            return j
        if line.closed:
            if line.dry_closed(x)[0]:
                return j
        elif (x[0] - a[seg[0]]) @ line.outward_normals()[seg[0]] > 0 and d[0] < 2 * l0:
            return j
    return None
