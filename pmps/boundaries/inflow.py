"""Inflow (method.md section 4, "Inflow"; docs/boundaries.md): the rows of inflow particles
behind an inlet line move into the fluid at their prescribed velocity.

Each column of the inlet's lattice tracks the distance it has travelled since its last
row was made (the time step varies, so the distance, not a step count, decides).  When a
column has travelled l0 its front row, l0/2 past the line, becomes fluid, the next row
takes its place in the PPE and a new row is made at the back.  The travelled distances
are the same on every rank (they depend on dt only), so every rank knows which columns
make a row; each rank makes the new particles whose position it owns, and the step gives
them fresh global ids.  With a ``ramp`` the speed starts from rest and a step's travel is
its integral over the step (openings.InletRows.factor, advance: the step's time alone
decides it, so a restart needs nothing more); the rows and the new particles follow the
ramped displacement.  While the run settles (time.settle, before t = 0) the rows stand
still.  The inlet's state goes into every frame (``state``) and comes back on a restart
(``resume``).
"""
from __future__ import annotations

import numpy as np

from ..particles import FLUID, INFLOW, INFLOW_BACK, Particles, is_inflow
from .openings import InletRows


class Inlet:
    def __init__(self, setup, entry):
        case = setup.case
        self.name, self.dist = entry.name, setup.dist
        self.key = f"inlet {entry.name}"
        self.rows = InletRows(entry, case.l0, case.physics.gravity)
        self.lower = np.array(case.domain.lower, dtype=float)
        self.upper = np.array(case.domain.upper, dtype=float)
        self.travel = np.zeros(self.rows.ncol)   # per column, since its last row [m]
        self.wrapped = np.zeros(0, dtype=np.int64)   # columns that made a row this step
        self.created = 0      # new particles, over all ranks since t = 0
        self.converted = 0    # inflow particles that became fluid
        self.backflow = 0     # fluid particles removed behind the line
        self.share = self.rows.factor(0.0)   # of the full speed, at the end of this step

    def after_move(self, st, x, u):
        """Advance the columns by this step's dt; the owned inflow particles to their exact
        places and velocities, each with the kind of its row (a front row that has passed
        the line by l0/2 becomes fluid)."""
        r = self.rows
        if st.settling:       # the rows stay where they are, at rest
            self._place(st, x, u, 0.0)
            self.wrapped = np.zeros(0, dtype=np.int64)
            return
        self.travel += r.speed * r.advance(st.t, st.dt)
        self.share = r.factor(st.t + st.dt)
        # (a tolerance: a column that reaches l0 exactly on an output time, as a steady
        # inflow does every l0/U, wraps on it however its sum of steps was rounded)
        wrapped = self.travel >= r.l0 * (1.0 - 1e-9)
        self.travel[wrapped] -= r.l0
        self.wrapped = np.flatnonzero(wrapped)
        self.converted += len(self.wrapped)
        self._place(st, x, u, self.share)

    def _place(self, st, x, u, share):
        r = self.rows
        kind = st.parts.kind
        idx = np.flatnonzero(is_inflow(kind) & r.mine(x))
        if len(idx):
            col, row = r.place(x[idx], self.travel)
            # snapped to the lattice: the rows never drift from the travelled distance
            x[idx] = r.positions(col, row, self.travel)
            u[idx] = r.velocities(col, share)
            kind[idx] = np.where(row < 0, FLUID, np.where(row == 0, INFLOW, INFLOW_BACK))

    def create(self, st):
        """The new back row of the columns that moved on this step (this rank's part)."""
        cols = self.wrapped
        if not len(cols):
            return None
        r = self.rows
        x = r.positions(cols, np.full(len(cols), r.rows - 1), self.travel)
        self.created += len(cols)
        keep = self.dist.owner(x) == self.dist.rank
        n = int(keep.sum())
        return Particles(x[keep], r.velocities(cols[keep], self.share), np.zeros(n),
                         np.full(n, INFLOW if r.rows == 1 else INFLOW_BACK, np.int8),
                         np.zeros(n, np.int64))

    def remove(self, parts, t):
        """Fluid that went back behind the line anywhere along it (collective): among the
        inflow rows, or in the remainder of a line that is not a whole number of l0 long
        (at its top end: InletRows lays the columns from the lower one)."""
        along, s = self.rows.line.coords(parts.x)
        inside = ((parts.x >= self.lower) & (parts.x <= self.upper)).all(axis=1)
        back = parts.fluid & inside & self.rows.line.within(along) & (s < 0.0)
        n = self.dist.sum(int(back.sum()))
        if not n:
            return None
        self.backflow += n
        return back

    def counts(self):
        return {("created", self.name): self.created}

    def state(self):
        return {self.key: {"travel": self.travel.tolist(), "created": self.created,
                           "converted": self.converted, "backflow": self.backflow}}

    def resume(self, removed, saved):
        from ..initial import RestartError
        mine = (saved or {}).get(self.key)
        if mine is None or len(mine["travel"]) != self.rows.ncol:
            raise RestartError(f"the frame holds no state of inlet {self.name!r} (its rows' "
                               "travel): not a frame of this case")
        self.travel = np.array(mine["travel"], dtype=float)
        self.created, self.converted = int(mine["created"]), int(mine["converted"])
        self.backflow = int(mine["backflow"])

    def summary(self, dist):
        return {"inlets": {self.name: {"created": self.created, "became_fluid": self.converted,
                                       "backflow_removed": self.backflow}}}
