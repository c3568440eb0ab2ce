"""The particles a run starts from: the case's geometry at t = 0, or a frame of a run
directory (``--restart``), checked against that geometry.

A frame holds every particle's state; the fixed particles (wall and dummy rows) must be
where the case puts them, so a frame is matched to the case by position, not by id: ids
are only unique labels, and particles may have been created or removed before the frame.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .case.rules import fluid_bounds
from .particles import KIND_NAMES, Particles, acceleration_width, is_fluid, is_inflow, is_solid


class RestartError(ValueError):
    """The run directory holds no state this case can go on from."""


def initial_particles(case, dist, frame=None, generated=None) -> Particles:
    """This rank's slab of the case's particles (generated identically on every rank; ids
    are their rows), or with ``frame`` (pmps.io.hdf5.read_last_frame) of the frame's
    particles in the state it holds.  ``generated``: geometry.generate(case), if the
    caller has it already.  Sets the distributor's first cuts."""
    if generated is None:
        from .geometry import generate
        generated = generate(case)
    x, kind, wall = generated
    width = acceleration_width(case.scheme.wall_pressure, case.dim)
    if frame is None:
        gid = np.arange(len(x), dtype=np.int64)
        u = initial_velocity(case, x, kind, getattr(generated, "region", None), wall)
        p, surface = np.zeros(len(x)), np.zeros(len(x), bool)
        p_slow, accel = np.zeros(len(x)), np.zeros((len(x), width))
        wet = np.full(len(x), np.nan)
    else:
        wall = frame_walls(case, frame, x, kind, wall)
        gid, kind = frame["id"].astype(np.int64), frame["kind"].astype(np.int8)
        x, u, p = frame["position"], frame["velocity"], frame["pressure"]
        surface = frame["surface"].astype(bool)
        p_slow = frame.get("pressure_slow", np.zeros(len(x)))
        accel = frame.get("acceleration")
        accel = np.zeros((len(x), width)) if accel is None else accel
        wet = frame.get("surface_weight")
        wet = np.full(len(x), np.nan) if wet is None else wet
    dist.cuts = _initial_cuts(x, dist)
    mine = dist.owner(x) == dist.rank
    return Particles(x[mine].copy(), u[mine].copy(), p[mine].copy(), kind[mine], gid[mine],
                     surface[mine].copy(), wall[mine], p_slow[mine].copy(), accel[mine].copy(),
                     wet[mine].copy())


def initial_velocity(case, x, kind, region=None, wall=None):
    """Velocities at t = 0: on the particles of fluid region k (``region``, from
    geometry.generate) fluid[k].velocity, plus velocity_gradient (x - velocity_origin)
    when given, and the taylor_green vortex; the inlets' speeds on their inflow rows; a moving wall's velocity on its
    particles (``wall``: their wall entry); rest elsewhere.  Without ``region``, a
    region's particles are the fluid inside its bounding box (l0/2 beyond it)."""
    u = np.zeros_like(x)
    fluid = is_fluid(kind)
    for k, b in enumerate(case.fluid):
        if b.velocity is None and b.velocity_gradient is None and b.taylor_green is None:
            continue
        if region is not None:
            sel = fluid & (region == k)
        else:
            lo, hi = (np.array(c) + s * 0.5 * case.l0 for c, s in zip(fluid_bounds(b), (-1, 1)))
            sel = fluid & ((x >= lo) & (x <= hi)).all(axis=1)
        u[sel] = 0.0 if b.velocity is None else b.velocity
        if b.velocity_gradient is not None:
            G, x0 = np.array(b.velocity_gradient), np.array(b.velocity_origin)
            u[sel] += (x[sel] - x0) @ G.T
        if b.taylor_green is not None:
            k = 2.0 * np.pi / (b.upper[0] - b.lower[0])
            xs, ys = (x[sel] - np.array(b.lower)).T
            U = b.taylor_green
            u[sel] += np.column_stack([-U * np.cos(k * xs) * np.sin(k * ys),
                                       U * np.sin(k * xs) * np.cos(k * ys)])
    if wall is not None:
        for i, w in enumerate(case.walls):
            if w.velocity is not None:
                u[is_solid(kind) & (wall == i)] = w.velocity
    if case.inlets:
        from .boundaries.openings import InletRows
        for inlet in case.inlets:
            rows = InletRows(inlet, case.l0, case.physics.gravity)
            mine = np.flatnonzero(is_inflow(kind) & rows.mine(x))
            col, _ = rows.place(x[mine], np.zeros(rows.ncol))
            u[mine] = rows.velocities(col, rows.factor(0.0))   # at rest with a ramp
    return u


def next_free_id(frame, n_generated):
    """The first global id not yet used: after the case's initial particles, or the one a
    frame records (frames written before it did: after its largest id)."""
    if frame is None:
        return n_generated
    if frame["next_id"] is not None:
        return frame["next_id"]
    return max(n_generated, int(frame["id"].max(initial=-1)) + 1)


def frame_walls(case, frame, x, kind, wall):
    """The wall index of every particle of a frame, after checking that the frame fits the
    case: its dimension, unique ids, known kinds, and its fixed particles exactly the
    case's (the same kinds at the same positions, to 1e-9 l0).  RestartError otherwise."""
    pos, fkind, gid = frame["position"], frame["kind"], frame["id"]
    if pos.shape[1:] != (case.dim,):
        raise RestartError(f"the saved state is {pos.shape[1]}-dimensional, the case "
                           f"{case.dim}-dimensional")
    if len(np.unique(gid)) != len(gid):
        raise RestartError("the saved particle ids are not unique (not a pmps frame?)")
    if len(fkind) and not np.isin(fkind, list(KIND_NAMES)).all():
        raise RestartError("the saved particle kinds are not pmps's (not a pmps frame?)")
    saved, mine = is_solid(fkind), is_solid(kind)
    moved = RestartError("the saved wall particles are not where this case puts them "
                         "(changed walls or particles.l0?)")
    if saved.sum() != mine.sum():
        raise moved
    out = np.full(len(gid), -1, dtype=np.int32)
    if saved.any():
        d, j = cKDTree(x[mine]).query(pos[saved])
        if (d > 1e-9 * case.l0).any() or len(np.unique(j)) != len(j) \
                or (kind[mine][j] != fkind[saved]).any():
            raise moved
        out[saved] = wall[mine][j]
    return out


def _initial_cuts(x, dist):
    if dist.size == 1:
        return dist.cuts
    c = np.sort(x[:, dist.axis])
    k = (len(c) * np.arange(1, dist.size)) // dist.size
    inner = 0.5 * (c[k - 1] + c[k])
    return np.concatenate([[-np.inf], inner, [np.inf]])
