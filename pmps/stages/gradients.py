"""Pressure gradients <grad P> at r* for the fluid rows (method.md section 5, cause 3):
scheme.gradient.  Retired: eq. 12 as printed (``cmps``: no force on a linear field) and
the plain pair form (``symmetric``: off by 2 P_i on a disordered arrangement); their
kernel, :func:`pmps.operators.gradient_cmps`, stays for shifting and the balanced form."""
import numpy as np

from .. import operators as ops
from ..ppe import PressureSolver
from .pressure import ppe_rows
from .registry import register
from .surface import normal_derivatives, unit_normals


class _Gradient:
    def __init__(self, setup):
        self.s, self.c = setup.scheme, setup.c

    def pressure(self, st):
        return st.local_pressure()


@register("gradient", "original")
class Original(_Gradient):
    doc = "eq. 4, (P_j - P_hat_i) with P_hat_i the minimum over i and its neighbours"

    def __call__(self, st):
        c, p = self.c, self.pressure(st)
        return ops.gradient_original(st.x, p, st.near.ptr, st.near.idx, st.n, st.in_ppe,
                                     c.re_n, c.kernel, c.n0, st.fluid_owned)


@register("gradient", "corrected")
class Corrected(_Gradient):
    doc = ("eq. 4 times the inverse of the correction matrix C_i = d/n0 sum_j w_ij r_ij "
           "r_ij^T/|r_ij|^2 (Khayyer & Gotoh 2011), exact for a linear field on any "
           "arrangement; eq. 4 where det C_i < gradient_min_det")
    own = False      # P_hat_i, the minimum, in the pairs' differences

    def __call__(self, st):
        c, p = self.c, self.pressure(st)
        return ops.gradient_corrected(st.x, p, st.near.ptr, st.near.idx, st.n, st.in_ppe,
                                      c.re_n, c.kernel, c.n0, st.fluid_owned,
                                      self.s.gradient_min_det, own=self.own)


@register("gradient", "consistent")
class Consistent(Corrected):
    doc = ("C_i^-1 d/n0 sum_j (P_j - P_i) r_ij/|r_ij|^2 w_ij: the corrected gradient with the "
           "particle's own P_i for the minimum, exact for a linear field on any arrangement "
           "with no repulsion of its own (for a smooth pressure: the div+relax source); eq. 4 "
           "where det C_i < gradient_min_det")
    own = True


@register("gradient", "balanced")
class Balanced(_Gradient):
    doc = ("momentum-conserving: the pair form (P_i + P_j) on pair vectors corrected to sum "
           "to zero on every solved fluid row (a graph-Laplacian solve, options -bal_*), plus "
           "gradient_stabiliser times eq. 12; exact on the perfect lattice")

    prefix, options = "bal_", {"ksp_rtol": 1.0e-4}   # the correction needs no more than 4 digits

    def __init__(self, setup):
        super().__init__(setup)
        self.timers = setup.timers
        self.solver = PressureSolver(setup.dist.comm_for_petsc(), self.prefix, self.options,
                                     what="balanced-gradient")
        self.iterations = []

    def __call__(self, st):
        """lam (one vector per particle) solves the graph Laplacian of the PPE's pairs,
        sum_j w_lap,ij (lam_j - lam_i) = -b_i with b_i = sum_j r_ij/|r_ij|^2 w_ij, on the
        solved fluid rows, lam = 0 on walls and the free surface: there the corrected pair
        vectors sum to zero, so the pair form's 2 P_i b_i error is gone while every pair
        term stays antisymmetric (operators.gradient_balanced)."""
        c, s, sy = self.c, self.s, st.system
        p = self.pressure(st)
        near = st.near
        b = ops.concentration_gradient(st.x, near.ptr, near.idx, st.n, st.in_ppe, c.re_n,
                                       c.kernel, c.n0, st.fluid_owned) * (c.n0 / c.dim)
        pmin = ops.local_minimum(st.x, p, near.ptr, near.idx, st.n, st.in_ppe, c.re_n)
        with self.timers.phase("assembly"):
            # the PPE's rows; walls and the surface are Dirichlet rows (lam = 0)
            ptr, cols, vals, _ = ppe_rows(st.w_lap, st.wide.ptr, st.wide.idx, st.n, sy.unknown,
                                          sy.dirichlet | ~st.fluid, st.in_ppe, 1.0,
                                          np.zeros(st.n), c.n0_lap)
        solved = st.fluid_owned & ~st.surface
        rhs = np.where(solved[:, None], b, 0.0)[sy.rows]
        with self.timers.phase("solve"):
            sol, its = self.solver.solve(int(sy.rows.sum()), ptr, cols, vals, rhs,
                                         same_layout=False)
        self.iterations.append(its)
        lam = np.zeros((st.n, c.dim))
        lam[sy.rows] = sol
        lam[~solved] = 0.0
        lam, pmin = st.exchange(lam, pmin)
        return ops.gradient_balanced(st.x, p, pmin, lam, near.ptr, near.idx, st.wide.ptr,
                                     st.wide.idx, st.n, st.in_ppe, c.re_n, c.re_lap, c.kernel,
                                     c.n0, st.fluid_owned, s.gradient_stabiliser)


class SurfaceNormal:
    """scheme.surface_gradient normal and normal_fit: a free-surface fluid row's pressure
    gradient along its normal alone (surface.unit_normals).  On a free surface P = 0, so its
    gradient there has no tangential part; the central repulsion eq. 4 puts on a surface
    particle resting on the row below would otherwise push it sideways (docs/validation.md,
    "Still tank").  normal keeps the normal component of the gradient key's value; normal_fit
    takes dP/dn by least squares along the normal (operators.normal_derivative), exact for
    the linear field under a flat surface, where eq. 4 over the half neighbourhood gives
    about half of it."""

    @classmethod
    def build(cls, setup):
        return None if setup.scheme.surface_gradient == "full" else cls(setup)

    def __init__(self, setup):
        self.c = setup.c
        self.fit = setup.scheme.surface_gradient == "normal_fit"

    def __call__(self, st, g):
        c = self.c
        rows = st.fluid_owned & st.surface
        if not self.fit:
            n, _ = unit_normals(st, c, rows)
            return ops.normal_part(g, n, rows)
        dn, n, ok = normal_derivatives(st, c, st.local_pressure(), rows)
        out = g.copy()
        out[ok] = dn[ok, None] * n[ok]
        return out
