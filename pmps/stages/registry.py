"""Registries of the step's stages: one per family, filled by the classes that register
themselves under the name a case file gives (``scheme.source: step+relax``, ...).

The case schema validates a choice against these names and the case-file reference lists
each name with its class's ``doc``, so a new variant is one class in one place::

    from pmps.stages.registry import register

    @register("source", "toy")
    class Toy:
        doc = "what it does, in one line (shown by python -m pmps keys)"
        ...

Each family's built-in classes live in one module, imported on first use.
"""
from __future__ import annotations

import importlib

# the module whose classes fill each family, and the case key that chooses from it
FAMILIES = {
    "source": "pmps.stages.sources",
    "surface_rule": "pmps.stages.surface",
    "gradient": "pmps.stages.gradients",
    "regularisation": "pmps.stages.regularisation",
    "wall_model": "pmps.boundaries.walls",
}
_REGISTRY: dict[str, dict[str, type]] = {family: {} for family in FAMILIES}


def register(family: str, name: str):
    """Class decorator: make ``cls`` the variant ``name`` of ``family``."""
    if family not in _REGISTRY:
        raise KeyError(f"no stage family {family!r} (families: {', '.join(FAMILIES)})")

    def add(cls):
        have = _REGISTRY[family].get(name)
        if have is not None and have is not cls:
            raise ValueError(f"{family} {name!r} is registered already ({have.__qualname__})")
        cls.name = name
        _REGISTRY[family][name] = cls
        return cls
    return add


def unregister(family: str, name: str) -> None:
    """Remove a variant (tests that register a toy one)."""
    _REGISTRY[family].pop(name, None)


def _filled(family: str) -> dict[str, type]:
    importlib.import_module(FAMILIES[family])
    return _REGISTRY[family]


def names(family: str) -> tuple[str, ...]:
    """The names a case may choose for ``family``, in registration order."""
    return tuple(_filled(family))


def get(family: str, name: str) -> type:
    """The class registered as ``name`` in ``family`` (KeyError if none)."""
    return _filled(family)[name]


def docs(family: str) -> dict[str, str]:
    """name -> one-line description, for the case-file reference."""
    return {n: getattr(c, "doc", "") for n, c in _filled(family).items()}
