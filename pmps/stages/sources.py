"""PPE source terms b of -<lap P> = b (method.md section 3): scheme.source."""
from .registry import register


@register("source", "original")
class Original:
    doc = "relaxation (n* - n0) (eq. 11)"


@register("source", "step")
class Step:
    doc = "relaxation (n* - n^t) (eq. 27, the paper's single-layer source)"


@register("source", "step+relax")
class StepRelax:
    doc = "alpha (n* - n^t) + gamma (n^t - n0) on fluid, alpha (n* - n^t) on walls"


@register("source", "mixed")
class Mixed:
    doc = "-dt n0 div u* + gamma (n^t - n0) on fluid (Tanaka & Masunaga, eq. 18)"


@register("source", "div+relax")
class DivRelax:
    doc = "alpha (-dt n0 div u*) + gamma (n^t - n0) on fluid, alpha (-dt n0 div u*) on walls"
