"""Particle regularisation, a change of position after the correction (method.md section
5, cause 2): scheme.regularisation."""
from .registry import register


@register("regularisation", "none")
class NoRegularisation:
    doc = "particles move with their velocity"


@register("regularisation", "xsph")
class XSPH:
    doc = ("particles move with u_i + xsph_epsilon sum_j (u_j - u_i) w_ij / n0 over fluid "
           "neighbours (Monaghan & Kos 1999), the velocity itself unchanged")


@register("regularisation", "shifting")
class Shifting:
    doc = ("interior (non-surface) fluid particles move by -shifting_coefficient l0^2 grad C, "
           "grad C_i = d/n0 sum_j r_ij/|r_ij|^2 w_ij (Xu et al. 2009 in MPS form)")
