"""The explicit prediction (method.md eqs. 19-21): u* = u^n + dt (nu <lap u^n> + g) on the
fluid, r* = r^n + dt u*; inflow rows keep their prescribed velocity, fixed particles
keep theirs (0, or a moving wall's, walls[k].velocity) and do not move.  No viscous term
when nu = 0."""
import numpy as np

from .. import operators as ops


class Prediction:
    def __init__(self, setup):
        self.c = setup.c
        self.viscous = setup.c.nu > 0.0

    def __call__(self, st):
        c, p, dt = self.c, st.parts, st.dt
        acc = np.broadcast_to(c.gravity, (st.n, c.dim)).copy()
        if self.viscous:
            acc += c.nu * ops.laplacian_vector(st.x, st.u, st.wide.ptr, st.wide.idx, st.n,
                                               st.fluid_owned, c.re_lap, c.kernel, c.lap_coef)
        u = np.where(st.fluid_owned[:, None], p.u + dt * acc, p.u)
        return u, p.x + dt * np.where(p.moves[:, None], u, 0.0)
