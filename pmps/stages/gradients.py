"""Pressure gradients at r* (method.md section 5, cause 3): scheme.gradient."""
from .registry import register


@register("gradient", "original")
class Original:
    doc = "eq. 4, (P_j - P_hat_i) with P_hat_i the minimum over i and its neighbours"


@register("gradient", "corrected")
class Corrected:
    doc = ("eq. 4 times the inverse of the correction matrix C_i = d/n0 sum_j w_ij r_ij "
           "r_ij^T/|r_ij|^2 (Khayyer & Gotoh 2011), exact for a linear field on any "
           "arrangement; eq. 4 where det C_i < gradient_min_det")


@register("gradient", "balanced")
class Balanced:
    doc = ("momentum-conserving: the pair form (P_i + P_j) on pair vectors corrected to sum "
           "to zero on every solved fluid row (a graph-Laplacian solve, options -bal_*), plus "
           "gradient_stabiliser times eq. 12; exact on the perfect lattice")
