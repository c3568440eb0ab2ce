"""Free-surface rules for the fluid (method.md section 4): scheme.surface_rule.  A rule
gives the Dirichlet (P = 0) flags of every owned row; the wall model then decides its wall
rows (pmps.boundaries.walls)."""
import numpy as np

from .. import operators as ops
from .registry import register


class _Rule:
    """A rule's ``flags(st)``; with scheme.surface_asymmetry also every fluid row whose
    neighbourhood within re_lap is lopsided (operators.asymmetry), which a lattice
    strained by the flow or compressed under the surface does not hide as it hides a
    density deficit."""

    def __init__(self, setup):
        self.s, self.c = setup.scheme, setup.c

    def __call__(self, st):
        free = self.flags(st)
        if self.s.surface_asymmetry is not None:
            c = self.c
            a = ops.asymmetry(st.x, st.wide.ptr, st.wide.idx, st.n, st.in_ppe, c.re_lap,
                              c.kernel)
            free = free | (st.fluid_owned & (a > self.s.surface_asymmetry))
        return free


@register("surface_rule", "single")
class Single(_Rule):
    doc = "n* < surface_beta n0 (eq. 24)"

    def flags(self, st):
        return st.n_star < self.s.surface_beta * self.c.n0


@register("surface_rule", "two_radius")
class TwoRadius(_Rule):
    doc = "n*(re_n) < surface_beta n0 and n*(re_lap) < surface_beta2 n0_lap (eq. 26)"

    def flags(self, st):
        s, c = self.s, self.c
        return (st.n_star < s.surface_beta * c.n0) & (st.n_lap < s.surface_beta2 * c.n0_lap)


@register("surface_rule", "divergence")
class Divergence(_Rule):
    doc = "div r = d n*(re_lap)/n0_lap < surface_divergence (Lee et al. 2008)"

    def flags(self, st):
        c = self.c
        return c.dim * st.n_lap / c.n0_lap < self.s.surface_divergence


@register("surface_rule", "none")
class NoSurface(_Rule):
    doc = ("no fluid particle is a free-surface particle (a closed or periodic flow with "
           "no free surface: the PPE then has no P = 0 row and is solved up to a constant)")

    def __call__(self, st):
        return np.zeros(st.n, dtype=bool)

    flags = __call__
