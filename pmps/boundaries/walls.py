"""Wall models: how wall particles enter the PPE (method.md section 4): scheme.wall_model.

A wall model says how many dummy rows the geometry puts behind each wall row and, as a
boundary hook, which wall particles are Dirichlet (P = 0) rows of the step.
"""
from __future__ import annotations

import numpy as np

from .. import operators as ops
from ..particles import is_wall_row, moves
from ..stages.registry import register


@register("wall_model", "dummy")
class Dummy:
    doc = ("one wall row in the PPE plus scheme.dummy_rows rows of dummy particles behind it "
           "that only add number density; wall particles take the fluid's surface rule")

    @staticmethod
    def dummy_rows(scheme):
        return scheme.dummy_rows

    def __init__(self, setup):
        pass


@register("wall_model", "single_layer")
class SingleLayer:
    doc = ("one row, no dummies (eqs. 27-29): a wall particle with no fluid within re_n is "
           "inactive (P = 0), an active one is a surface particle when n* < walls[k].beta n0 "
           "(where scheme.wall_surface says)")

    @staticmethod
    def dummy_rows(scheme):
        return 0

    def __init__(self, setup):
        self.c = setup.c
        self.beta = np.array([w.beta for w in setup.case.walls] or [0.5])
        self.near_surface = setup.scheme.wall_surface == "near_surface"

    def surface(self, st, flags):
        """eq. 28: a wall particle with no fluid within re_n is inactive (out of the PPE,
        P = 0); eq. 29: an active one is a surface particle below beta_wall n0 (with
        wall_surface near_surface only where a free-surface fluid particle is within re_n:
        a covered corner, whose n* is low for geometric reasons, stays in the PPE)."""
        c, n, near = self.c, st.n, st.near
        # water that moves activates a wall particle: the fluid and the inflow rows
        active = ops.any_neighbour(st.x, near.ptr, near.idx, n, moves(st.kind), c.re_n)
        beta = self.beta[np.maximum(st.parts.wall, 0)]
        thin = st.n_star < beta * c.n0
        if self.near_surface:
            (free,) = st.exchange(flags & st.fluid_owned)
            thin &= ops.any_neighbour(st.x, near.ptr, near.idx, n, free, c.re_n)
        return np.where(is_wall_row(st.parts.kind), ~active | thin, flags)
