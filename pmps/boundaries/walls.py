"""Wall models: how wall particles enter the PPE (method.md section 4): scheme.wall_model."""
from ..stages.registry import register


@register("wall_model", "dummy")
class Dummy:
    doc = ("one wall row in the PPE plus scheme.dummy_rows rows of dummy particles behind it "
           "that only add number density")


@register("wall_model", "single_layer")
class SingleLayer:
    doc = ("one row, no dummies (eqs. 27-29): a wall particle with no fluid within re_n is "
           "inactive (P = 0), an active one is a surface particle when n* < walls[k].beta n0 "
           "(scheme.wall_surface)")
