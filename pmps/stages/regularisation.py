"""Particle regularisation: a change of position after the correction (method.md section
5, cause 2), scheme.regularisation.  A stage returns the owned rows' displacement [m]; a
variant that does nothing (none, or a zero coefficient) builds no stage."""
import numpy as np

from .. import operators as ops
from .registry import register


@register("regularisation", "none")
class NoRegularisation:
    doc = "particles move with their velocity"

    @classmethod
    def build(cls, setup):
        return None


@register("regularisation", "xsph")
class XSPH:
    doc = ("particles move with u_i + xsph_epsilon sum_j (u_j - u_i) w_ij / n0 over fluid "
           "neighbours (Monaghan & Kos 1999), the velocity itself unchanged")

    @classmethod
    def build(cls, setup):
        return cls(setup) if setup.scheme.xsph_epsilon > 0 else None

    def __init__(self, setup):
        self.epsilon, self.c = setup.scheme.xsph_epsilon, setup.c

    def __call__(self, st, u):
        c = self.c
        (u_local,) = st.exchange(u)
        return st.dt * self.epsilon * ops.smoothing(
            st.x, u_local, st.near.ptr, st.near.idx, st.n, st.fluid, c.re_n, c.kernel, c.n0,
            st.fluid_owned)


@register("regularisation", "shifting")
class Shifting:
    doc = ("interior (non-surface) fluid particles move by -shifting_coefficient l0^2 grad C, "
           "grad C_i = d/n0 sum_j r_ij/|r_ij|^2 w_ij (Xu et al. 2009 in MPS form)")

    @classmethod
    def build(cls, setup):
        return cls(setup) if setup.scheme.shifting_coefficient > 0 else None

    def __init__(self, setup):
        self.s, self.c = setup.scheme, setup.c

    def __call__(self, st, u):
        s, c = self.s, self.c
        rows = st.fluid_owned & ~st.surface
        if not s.shifting_near_surface:
            (free,) = st.exchange(st.surface)
            rows &= ~ops.any_neighbour(st.x, st.near.ptr, st.near.idx, st.n,
                                       free & st.fluid, c.re_n)
        grad_c = ops.concentration_gradient(st.x, st.near.ptr, st.near.idx, st.n, st.in_ppe,
                                            c.re_n, c.kernel, c.n0, rows)
        dr = -s.shifting_coefficient * c.l0 ** 2 * grad_c
        if s.shifting_max > 0:
            cap = s.shifting_max * c.l0
            size = np.sqrt((dr ** 2).sum(axis=1))
            dr *= np.minimum(1.0, cap / np.maximum(size, 1e-300))[:, None]
        return dr
