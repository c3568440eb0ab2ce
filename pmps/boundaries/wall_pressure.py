"""scheme.wall_pressure: how the wall particles' pressure is found.

- extrapolated: the active, free wall particles take the fluid pressure carried to them
  hydrostatically (Adami et al. 2012) instead of their own PPE row's value; the wall rows
  stay in the PPE.
- dynamic: the same with each fluid neighbour's acceleration of the last step, the
  momentum equation's pressure gradient rho (g - a): on a curved wall it carries the
  centripetal drop of the pressure towards the wall (:class:`DynamicWallPressure`).
- corners: every wall row solves its own PPE row, except that the row of a concave
  corner's wall particle (one that stands for no stretch of the union's surface) asks
  for hydrostatics instead of the step source (:class:`ConcaveCorners`).
"""
from __future__ import annotations

import numba
import numpy as np

from ..kernels import dist2, weight
from ..particles import is_wall_row, moves
from .shapes import wall_polyline
from .solids import surface_shares


class ExtrapolatedWallPressure:
    # no acceleration: P_j carried with rho g alone
    NO_ACCEL = np.zeros((0, 0)), np.zeros(0, dtype=bool)

    def __init__(self, setup):
        c = setup.c
        self.c = c

    def after_solve(self, st):
        c = self.c
        (p,) = st.exchange(st.p)
        rows = is_wall_row(st.parts.kind) & ~st.surface
        water = moves(st.kind) & st.in_ppe          # the fluid and the first inflow row
        accel, accelerated = self.accelerations(st)
        st.p = wall_extrapolation(st.x, p, st.near.ptr, st.near.idx, st.n, rows, water,
                                  c.re_n, c.kernel, c.rho, c.gravity, accel, accelerated)

    def accelerations(self, st):
        """(a (N, d), mask (N,)) of the local particles (ghosts too) whose acceleration
        enters the extrapolation; empty arrays: none does."""
        return self.NO_ACCEL


class DynamicWallPressure(ExtrapolatedWallPressure):
    """P_j carried with rho (g - a_j), a_j the fluid particle's acceleration over the
    last step (Particles.accel, kept in frames for a restart): a fluid particle that
    follows a curved wall is accelerated towards it, so the wall reads less than the
    hydrostatic extrapolation (the spillway's crest: docs/validation.md)."""

    def accelerations(self, st):
        # a free-surface particle's P is held at 0, so nothing in the PPE answers the
        # suction its own acceleration would put on the wall: it carries g alone
        a, free = st.exchange(st.parts.accel, st.surface)
        return a, ~free

    def after_move(self, st, x, u):
        # runs after the reflection (the last after_move hook but the inlets')
        parts = st.parts
        f = parts.fluid
        parts.accel[f] = (u[f] - parts.u[f]) / st.dt


@numba.njit(cache=True)
def wall_extrapolation(x, p, indptr, indices, nrows, rows, fluid, re, kernel, rho, g,
                       accel, accelerated):
    """Adami et al. (2012) wall pressure: for rows with rows[i],
    P_i = sum_j (P_j + rho (g - a_j).(x_i - x_j)) w_ij / sum_j w_ij over the fluid
    neighbours j within re (the fluid pressure carried to the wall particle with the
    momentum equation's grad P = rho (g - a)); a_j = accel[j] where accelerated[j], else 0
    (empty arrays: 0 for all, the hydrostatic carry).  Other rows and rows without a
    fluid neighbour keep p[i]."""
    dim = x.shape[1]
    with_accel = accel.shape[0] > 0
    out = p[:nrows].copy()
    for i in range(nrows):
        if not rows[i]:
            continue
        sw = 0.0
        swp = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if not fluid[j]:
                continue
            r2 = dist2(x, i, j)
            w = weight(np.sqrt(r2), re, kernel)
            if w == 0.0:
                continue
            h = 0.0
            if with_accel and accelerated[j]:
                for a in range(dim):
                    h += (g[a] - accel[j, a]) * (x[i, a] - x[j, a])
            else:
                for a in range(dim):
                    h += g[a] * (x[i, a] - x[j, a])
            sw += w
            swp += w * (p[j] + rho * h)
        if sw > 0.0:
            out[i] = swp / sw
    return out


class ConcaveCorners:
    """The concave corners' wall particles and their PPE rows (scheme.wall_pressure =
    corners).

    A wall particle where two exposed surfaces meet at a concave corner (the tank's
    bottom corners, a block's feet on the floor) stands for no stretch of surface
    (:func:`pmps.boundaries.solids.surface_shares` gives it none).  Its fluid lies in one
    quadrant, so the step source alpha (n* - n^t) that lifts a flat wall's particle to the
    pressure of the surface in front of it is a fraction of a flat wall's there (the
    settling water approaches it obliquely, from one side), and the particle read
    2.6-2.8 % below rho g (depth) in still water.  Its row asks instead for the pressure
    its Laplacian neighbours carry to it hydrostatically (:func:`hydrostatic_rhs`); the
    matrix is unchanged (still symmetric).  The walls do not move (a wall's velocity lies
    along it), so g is the only acceleration.
    """

    def __init__(self, setup):
        self.case, self.c, self.dist = setup.case, setup.c, setup.dist
        self.gids = None       # sorted global ids of the corner particles (every rank)

    def mask(self, parts):
        """Owned particles that are concave-corner wall particles (collective the first
        time: rank 0 gathers the wall rows, finds them and broadcasts their ids)."""
        rows = is_wall_row(parts.kind)
        if self.gids is None:
            got = self.dist.gather((parts.x[rows], parts.gid[rows], parts.wall[rows]))
            table = None
            if got is not None:
                x = np.concatenate([g[0] for g in got]).reshape(-1, self.case.dim)
                gid = np.concatenate([g[1] for g in got])
                wall = np.concatenate([g[2] for g in got])
                table = np.sort(gid[corner_particles(self.case, x, wall)])
            self.gids = self.dist.bcast(table)
        return rows & np.isin(parts.gid, self.gids)

    def source(self, st, rhs):
        """(hook) rhs with the corner rows' entries replaced by their hydrostatic
        right-hand side."""
        rows = self.mask(st.parts)
        if not rows.any():
            return rhs
        c = self.c
        b = hydrostatic_rhs(st.x, st.w_lap, st.wide.ptr, st.wide.idx, st.n, rows, st.in_ppe,
                            c.lap_coef, c.rho, c.gravity)
        return np.where(rows, b, rhs)


def corner_particles(case, x, wall):
    """Mask of the wall particles x (N, 2) of walls ``wall`` (N,) that stand for no
    stretch of the union's uncovered surface: the concave corners' particles (2D)."""
    if len(x) == 0:
        return np.zeros(len(x), bool)
    A, _ = surface_shares([wall_polyline(w) for w in case.walls], case.l0, x, wall)
    return ~(np.abs(A) > 0).any(axis=1)


@numba.njit(cache=True)
def hydrostatic_rhs(x, w_pair, indptr, indices, nrows, rows, in_lap, coef, rho, g):
    """The right-hand side that makes row i of the PPE (-<lap P>_i = b_i, the rows of
    :func:`pmps.stages.pressure.ppe_rows`) hold for hydrostatic pressure,
    P_i - P_j = rho g.(x_i - x_j):  b_i = coef rho sum_j w_ij g.(x_i - x_j) over its
    Laplacian neighbours j (``w_pair`` the pair weights of the CSR, ``in_lap`` who takes
    part).  Solved with the others, P_i is then the weighted mean of its neighbours'
    P_j + rho g.(x_i - x_j).  Rows without ``rows[i]`` get 0."""
    dim = x.shape[1]
    b = np.zeros(nrows)
    for i in range(nrows):
        if not rows[i]:
            continue
        acc = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            w = w_pair[q]
            if w == 0.0 or not in_lap[j]:
                continue
            h = 0.0
            for a in range(dim):
                h += g[a] * (x[i, a] - x[j, a])
            acc += w * h
        b[i] = coef * rho * acc
    return b
