"""Particle kinds and the structure-of-arrays container held by each rank.

A rank's arrays hold its owned particles; the step adds the ghost (halo) copies of
neighbours owned by other ranks after them (:class:`pmps.state.LocalState`).  Positions
and velocities are (N, d).  What a kind does is a property of the kind, looked up in the
tables below, so code asks ``parts.fluid`` or ``in_ppe(kind)`` and never compares codes.
"""
from dataclasses import dataclass, field

import numpy as np

FLUID = 0
WALL = 1
DUMMY = 2
INFLOW = 3        # the inflow row next to the fluid (pmps.boundaries.inflow): in the PPE
INFLOW_BACK = 4   # the inflow rows behind it: number density only, like dummy rows
KIND_NAMES = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy", INFLOW: "inflow",
              INFLOW_BACK: "inflow_back"}

# per kind code: fluid (the momentum equation moves it); moves at all (fluid, and the
# inflow rows at their prescribed velocity; the rest are fixed solids: wall rows, dummy
# rows); takes part in the Laplacian and has a PPE row (dummy rows and the inflow rows
# behind the first only add number density); a wall row; an inflow row
_FLUID = np.array([True, False, False, False, False])
_MOVES = np.array([True, False, False, True, True])
_IN_PPE = np.array([True, True, False, True, False])
_WALL_ROW = np.array([False, True, False, False, False])
_INFLOW = np.array([False, False, False, True, True])


def is_fluid(kind):
    """Mask of the fluid particles among kind codes (any shape)."""
    return _FLUID[kind]


def moves(kind):
    """Mask of the particles that move: fluid and inflow rows (prescribed velocity)."""
    return _MOVES[kind]


def is_inflow(kind):
    """Mask of the inflow particles (every row behind an inlet)."""
    return _INFLOW[kind]


def is_solid(kind):
    """Mask of the fixed solid particles (wall and dummy rows): the wall-like ones."""
    return ~_MOVES[kind]


def in_ppe(kind):
    """Mask of the particles in the Laplacian and the PPE (fluid, wall rows, the first
    inflow row)."""
    return _IN_PPE[kind]


def is_wall_row(kind):
    """Mask of the wall particles proper (the row in the PPE, not the dummy rows)."""
    return _WALL_ROW[kind]


@dataclass
class Particles:
    """Owned particles of one rank."""
    x: np.ndarray        # (N, d) position [m]
    u: np.ndarray        # (N, d) velocity [m/s]
    p: np.ndarray        # (N,) pressure [Pa]
    kind: np.ndarray     # (N,) int8: FLUID, WALL, DUMMY, INFLOW, INFLOW_BACK
    gid: np.ndarray      # (N,) int64 global id, unique over all ranks, never reused
    surface: np.ndarray = field(default=None)  # (N,) bool, free-surface (Dirichlet) flag of the last step
    wall: np.ndarray = field(default=None)     # (N,) int32 index of the case's wall entry, -1 for fluid
    p_slow: np.ndarray = field(default=None)   # (N,) running mean of p (scheme.compressibility_memory) [Pa]
    # (N, d) acceleration over the last step [m/s^2] where scheme.wall_pressure dynamic
    # reads it (acceleration_width), else (N, 0): not carried
    accel: np.ndarray = field(default=None)
    # (N,) weight of the particle's PPE row against P = 0 (scheme.surface_ramp): 1 in the
    # PPE, 0 at P = 0; NaN: none yet (it takes its flag's)
    wet: np.ndarray = field(default=None)

    FIELDS = ("x", "u", "p", "kind", "gid", "surface", "wall", "p_slow", "accel", "wet")

    def __post_init__(self):
        if self.surface is None:
            self.surface = np.zeros(len(self.p), dtype=bool)
        if self.wall is None:
            self.wall = np.full(len(self.p), -1, dtype=np.int32)
        if self.p_slow is None:
            self.p_slow = np.zeros(len(self.p))
        if self.accel is None:
            self.accel = np.zeros((len(self.p), 0))
        if self.wet is None:
            self.wet = np.full(len(self.p), np.nan)

    @property
    def n(self):
        return len(self.p)

    @property
    def dim(self):
        return self.x.shape[1]

    @property
    def fluid(self):
        return is_fluid(self.kind)

    @property
    def moves(self):
        return moves(self.kind)

    @property
    def solid(self):
        return is_solid(self.kind)

    @property
    def in_ppe(self):
        return in_ppe(self.kind)

    def select(self, mask):
        return Particles(*(getattr(self, f)[mask] for f in self.FIELDS))

    # columns of the packed float64 form used to move particles between ranks
    def pack(self, idx=None):
        idx = slice(None) if idx is None else idx
        return np.column_stack([self.x[idx], self.u[idx], self.p[idx], self.kind[idx],
                                self.gid[idx], self.surface[idx], self.wall[idx],
                                self.p_slow[idx], self.wet[idx],
                                self.accel[idx]]).astype(np.float64)

    @staticmethod
    def unpack(buf, dim, accel_width):
        buf = buf.reshape(-1, 2 * dim + 7 + accel_width)
        return Particles(np.ascontiguousarray(buf[:, :dim]),
                         np.ascontiguousarray(buf[:, dim:2 * dim]),
                         buf[:, 2 * dim].copy(),
                         buf[:, 2 * dim + 1].astype(np.int8),
                         buf[:, 2 * dim + 2].astype(np.int64),
                         buf[:, 2 * dim + 3].astype(bool),
                         buf[:, 2 * dim + 4].astype(np.int32),
                         buf[:, 2 * dim + 5].copy(),
                         np.ascontiguousarray(buf[:, 2 * dim + 7:]),
                         buf[:, 2 * dim + 6].copy())

    @staticmethod
    def concat(parts, dim):
        if not parts:
            return Particles(np.zeros((0, dim)), np.zeros((0, dim)), np.zeros(0),
                             np.zeros(0, np.int8), np.zeros(0, np.int64))
        # particles made without an acceleration (an inlet's) start from none
        width = max(p.accel.shape[1] for p in parts)
        cols = {f: [getattr(p, f) for p in parts] for f in Particles.FIELDS}
        cols["accel"] = [a if a.shape[1] == width else np.zeros((len(a), width))
                         for a in cols["accel"]]
        return Particles(*(np.concatenate(cols[f]) for f in Particles.FIELDS))


def acceleration_width(wall_pressure, dim):
    """Columns of Particles.accel a run carries: d where ``wall_pressure`` (the case's
    scheme.wall_pressure) reads the fluid's acceleration (dynamic), else none."""
    return dim if wall_pressure == "dynamic" else 0
