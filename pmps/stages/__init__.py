"""The stages of one MPS step, one module per family (method.md section 6).

Each family is a registry (:mod:`pmps.stages.registry`): the case names a variant, the
step factory (:func:`pmps.integrator.build_stages`) builds that one object, and a case
that does not use a stage builds none.
"""
from .registry import get, names, register

__all__ = ["get", "names", "register"]
