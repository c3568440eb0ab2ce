"""scheme.wall_pressure = extrapolated: the active, free wall particles take the fluid
pressure carried to them hydrostatically (Adami et al. 2012) instead of their own PPE
row's value; the wall rows stay in the PPE."""
from __future__ import annotations

import numba
import numpy as np

from ..kernels import dist2, weight
from ..particles import is_wall_row


class ExtrapolatedWallPressure:
    def __init__(self, setup):
        c = setup.c
        self.c = c

    def after_solve(self, st):
        c = self.c
        (p,) = st.exchange(st.p)
        rows = is_wall_row(st.parts.kind) & ~st.surface
        st.p = wall_extrapolation(st.x, p, st.near.ptr, st.near.idx, st.n, rows, st.fluid,
                                  c.re_n, c.kernel, c.rho, c.gravity)


@numba.njit(cache=True)
def wall_extrapolation(x, p, indptr, indices, nrows, rows, fluid, re, kernel, rho, g):
    """Adami et al. (2012) wall pressure: for rows with rows[i],
    P_i = sum_j (P_j + rho g.(x_i - x_j)) w_ij / sum_j w_ij over the fluid neighbours j
    within re (the fluid pressure carried hydrostatically to the wall particle); other rows
    and rows without a fluid neighbour keep p[i]."""
    dim = x.shape[1]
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
            for a in range(dim):
                h += g[a] * (x[i, a] - x[j, a])
            sw += w
            swp += w * (p[j] + rho * h)
        if sw > 0.0:
            out[i] = swp / sw
    return out
