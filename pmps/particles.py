"""Particle kinds and the structure-of-arrays container held by each rank.

A rank's arrays hold its owned particles first (rows 0..n_owned-1) and then the ghost
(halo) copies of neighbours owned by other ranks.  Positions and velocities are (N, d).
"""
from dataclasses import dataclass, field

import numpy as np

FLUID = 0
WALL = 1
DUMMY = 2
KIND_NAMES = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}


@dataclass
class Particles:
    """Owned particles of one rank (ghosts live in the step's local arrays)."""
    x: np.ndarray        # (N, d) position [m]
    u: np.ndarray        # (N, d) velocity [m/s]
    p: np.ndarray        # (N,) pressure [Pa]
    kind: np.ndarray     # (N,) int8: FLUID, WALL, DUMMY
    gid: np.ndarray      # (N,) int64 global id, unique over all ranks, fixed for a particle's life
    surface: np.ndarray = field(default=None)  # (N,) bool, free-surface (Dirichlet) flag of the last step
    wall: np.ndarray = field(default=None)     # (N,) int32 index of the case's wall entry, -1 for fluid

    def __post_init__(self):
        if self.surface is None:
            self.surface = np.zeros(len(self.p), dtype=bool)
        if self.wall is None:
            self.wall = np.full(len(self.p), -1, dtype=np.int32)

    @property
    def n(self):
        return len(self.p)

    @property
    def dim(self):
        return self.x.shape[1]

    def select(self, mask):
        return Particles(self.x[mask], self.u[mask], self.p[mask], self.kind[mask],
                         self.gid[mask], self.surface[mask], self.wall[mask])

    # columns of the packed float64 form used to move particles between ranks
    def pack(self, idx=None):
        idx = slice(None) if idx is None else idx
        return np.column_stack([self.x[idx], self.u[idx], self.p[idx], self.kind[idx],
                                self.gid[idx], self.surface[idx], self.wall[idx]]).astype(np.float64)

    @staticmethod
    def unpack(buf, dim):
        buf = buf.reshape(-1, 2 * dim + 5)
        return Particles(np.ascontiguousarray(buf[:, :dim]),
                         np.ascontiguousarray(buf[:, dim:2 * dim]),
                         buf[:, 2 * dim].copy(),
                         buf[:, 2 * dim + 1].astype(np.int8),
                         buf[:, 2 * dim + 2].astype(np.int64),
                         buf[:, 2 * dim + 3].astype(bool),
                         buf[:, 2 * dim + 4].astype(np.int32))

    @staticmethod
    def concat(parts, dim):
        if not parts:
            return Particles(np.zeros((0, dim)), np.zeros((0, dim)), np.zeros(0),
                             np.zeros(0, np.int8), np.zeros(0, np.int64))
        return Particles(*(np.concatenate([getattr(p, f) for p in parts])
                           for f in ("x", "u", "p", "kind", "gid", "surface", "wall")))
