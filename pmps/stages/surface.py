"""Free-surface rules for fluid particles (method.md section 4): scheme.surface_rule."""
from .registry import register


@register("surface_rule", "single")
class Single:
    doc = "n* < surface_beta n0 (eq. 24)"


@register("surface_rule", "two_radius")
class TwoRadius:
    doc = "n*(re_n) < surface_beta n0 and n*(re_lap) < surface_beta2 n0_lap (eq. 26)"


@register("surface_rule", "divergence")
class Divergence:
    doc = "div r = d n*(re_lap)/n0_lap < surface_divergence (Lee et al. 2008)"
