"""Case files: the declaration of every key, its validation, and the frozen dataclasses a
run is built from.

Each key is declared once, as a field of its section's dataclass in :mod:`.schema` (type,
default, unit, doc); :func:`load` validates a file against it and :func:`reference`
prints the documentation (``python -m pmps keys``).  All quantities are SI.

A bad case raises :class:`CaseError` whose message names the key (``time.end``,
``walls[1].points``) and what was expected; the command line prints it on one line and
exits with status 2 before anything is written.
"""
from .keys import REQUIRED, CaseError, Key, Section, declared, leaves
from .load import apply_override, build, from_dict, load, parse_override, reference
from .presets import PRESETS
from .schema import (Case, Domain, Fluid, Inlet, Monitor, Outlet, Output, Parallel,
                     Particles, Physics, Probe, Scheme, Solver, Time, Wall)

__all__ = ["Case", "CaseError", "load", "from_dict", "reference", "parse_override",
           "apply_override", "build", "declared", "leaves", "Key", "Section", "REQUIRED",
           "PRESETS", "Domain", "Particles", "Fluid", "Wall", "Physics", "Scheme", "Time",
           "Output", "Probe", "Monitor", "Solver", "Parallel", "Inlet", "Outlet"]
