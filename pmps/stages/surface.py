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


def unit_normals(st, c, rows):
    """The free-surface normal of the rows ``rows``: the unit vector of the concentration
    gradient over re_n (walls included), pointing into the water; zero where that gradient
    is (a particle with no neighbour), and ``ok`` marks the rows that have one."""
    g = ops.concentration_gradient(st.x, st.near.ptr, st.near.idx, st.n, st.in_ppe, c.re_n,
                                   c.kernel, c.n0, rows)
    size = np.sqrt((g ** 2).sum(axis=1))
    ok = rows & (size > 0.0)
    n = np.zeros_like(g)
    n[ok] = g[ok] / size[ok, None]
    return n, ok


def normal_derivatives(st, c, p, rows):
    """dP/dn of the rows ``rows`` along their unit normals (operators.normal_derivative over
    re_n), ``p`` the pressure of every local particle, ghosts included; and the normals."""
    n, ok = unit_normals(st, c, rows)
    dn = ops.normal_derivative(st.x, p, st.near.ptr, st.near.idx, st.n, st.in_ppe, c.re_n,
                               c.kernel, n, ok)
    return dn, n, ok


def depth_pressure(st, c, surface, depth):
    """scheme.surface_depth: the Dirichlet value of each free-surface fluid row, the pressure
    ``depth`` [m] under a free surface that lies that far outside it, depth max(dP/dn, 0)
    with dP/dn from the last step's pressure at the current positions (0 on the first
    step, and on rows that are not free-surface fluid rows)."""
    rows = st.fluid_owned & surface
    (p_old,) = st.exchange(st.parts.p)
    dn, _, _ = normal_derivatives(st, c, p_old, rows)
    return np.where(rows, depth * np.maximum(dn, 0.0), 0.0)
