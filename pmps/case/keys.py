"""The pieces a case-file key is declared with: :func:`key` and :func:`section` (fields of
the frozen section dataclasses), the leaf types, their validation and their names in the
reference.

A key's metadata (type, default, doc, unit, check) lives on its dataclass field, so the
dataclass is the only declaration of the key: validation, defaults, ``to_dict`` and the
reference all read :func:`dataclasses.fields`.
"""
from __future__ import annotations

import dataclasses
import inspect
import math
import re
from dataclasses import dataclass
from typing import Any, Callable

from ..stages import registry


class CaseError(ValueError):
    """A case file (or an override) that does not satisfy the schema."""


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()   # the default of a key a case file must give


# ---------------------------------------------------------------------------
# Leaf types.  Plain ones are names: 'float', 'float+' (> 0), 'float0+' (>= 0), 'fraction'
# (0 < x <= 1), 'int+', 'int0+', 'bool', 'str', 'name' (a plain name: a file name and a CSV
# column), 'vector' (d numbers), 'points' (a list of vectors), 'pair' (two numbers), 'path'
# (the pieces of a path wall, :mod:`.pieces`), 'map' (str -> scalar), 'flags' (d booleans),
# 'matrix' (d rows of d numbers).  Choices are Choice
# (fixed values) or Stage (the names registered in a stage family, looked up when a case is
# validated).
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Choice:
    options: tuple

    def values(self) -> tuple:
        return self.options


@dataclass(frozen=True)
class Stage:
    """A choice among the classes registered in ``family`` (pmps.stages.registry)."""
    family: str

    def values(self) -> tuple:
        return registry.names(self.family)


def choice(*options) -> Choice:
    return Choice(tuple(options))


TYPE_NAMES = {"float+": "number > 0", "float0+": "number >= 0", "fraction": "number in (0,1]",
              "int+": "integer >= 1", "int0+": "integer >= 0", "vector": "list of d numbers",
              "points": "list of points", "pair": "two numbers", "path": "list of pieces",
              "map": "mapping", "name": "plain name", "flags": "list of d booleans",
              "matrix": "d x d numbers"}


def type_name(typ) -> str:
    """How the reference names a type."""
    if isinstance(typ, (Choice, Stage)):
        return " / ".join(typ.values())
    return TYPE_NAMES.get(typ, typ)


# ---------------------------------------------------------------------------
# The declaration helpers.
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Key:
    """One case-file key.  ``unit`` is SI (or 'l0': in units of the particle spacing);
    ``check(value)`` returns None or what was expected ('expected a number below 0.5')."""
    type: Any
    default: Any
    doc: str
    unit: str | None = None
    check: Callable | None = None

    @property
    def text(self) -> str:
        """The doc as the reference and error messages show it: the unit at the end of
        its first sentence, and a stage choice's registered names with their docs."""
        doc = self.doc
        if self.unit:
            doc = _with_unit(doc, self.unit)
        if isinstance(self.type, Stage):
            doc += " " + "; ".join(f"{n}: {d}" if d else n
                                   for n, d in registry.docs(self.type.family).items()) + "."
        return doc


@dataclass(frozen=True)
class Section:
    """A section of the case file: one mapping, or a list of them (``many``)."""
    cls: type
    many: bool = False

    @property
    def doc(self) -> str:
        return " ".join(inspect.getdoc(self.cls).split())


def key(type, default=REQUIRED, doc="", unit=None, check=None):
    """A dataclass field that declares a case-file key."""
    return dataclasses.field(metadata={"key": Key(type, default, doc, unit, check)})


def section(cls, many=False):
    """A dataclass field that holds a section (a dataclass of keys)."""
    return dataclasses.field(metadata={"section": Section(cls, many)})


def declared(cls):
    """(name, Key or Section) of each declared field of ``cls``, in declaration order."""
    for f in dataclasses.fields(cls):
        spec = f.metadata.get("key") or f.metadata.get("section")
        if spec is not None:
            yield f.name, spec


def leaves(cls, prefix=""):
    """(dotted name, Key) of every key under ``cls`` ('name', 'domain.lower', ...)."""
    for name, spec in declared(cls):
        if isinstance(spec, Key):
            yield prefix + name, spec
        else:
            yield from leaves(spec.cls, f"{prefix}{name}.")


def below(limit):
    """A check: the value is below ``limit``."""
    return lambda v: None if v < limit else f"expected a number below {limit}"


def _with_unit(doc, unit):
    """Insert the unit where the first sentence (or clause) ends, outside parentheses."""
    mark = ", in units of l0" if unit == "l0" else f" [{unit}]"
    depth = 0
    for i, ch in enumerate(doc):
        depth += (ch == "(") - (ch == ")")
        if depth == 0 and ch in ".;" and (i + 1 == len(doc) or doc[i + 1] == " "):
            return doc[:i] + mark + doc[i:]
    return doc + mark


# ---------------------------------------------------------------------------
# Validation of one leaf.
# ---------------------------------------------------------------------------
def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


# A plain name: used as a directory name (runs/<name>) and a probes.csv column, so no path
# separators, '..', commas, spaces or control characters.
_PLAIN = re.compile(r"[^\W][\w.+-]{0,99}", re.ASCII)
PLAIN_NAME = ("a plain name: up to 100 ASCII letters, digits, '_', '-', '+', '.' (starting with a "
              "letter, digit or '_', no '..')")


def is_plain_name(v):
    return isinstance(v, str) and _PLAIN.fullmatch(v) is not None and ".." not in v


def check_leaf(path, typ, v, dim):
    """The value ``v`` of key ``path`` as the case holds it (floats, tuples), or CaseError."""
    def fail(expected):
        raise CaseError(f"{path}: expected {expected}, got {v!r}")

    if isinstance(typ, (Choice, Stage)):
        options = typ.values()
        if v not in options:
            fail("one of " + ", ".join(options))
        return v
    if typ == "str":
        if not isinstance(v, str) or not v:
            fail("a non-empty string")
        return v
    if typ == "name":
        if not is_plain_name(v):
            fail(PLAIN_NAME)
        return v
    if typ == "bool":
        if not isinstance(v, bool):
            fail("true or false")
        return v
    if typ in ("float", "float+", "float0+", "fraction"):
        if isinstance(v, str):   # YAML 1.1 reads 1e-3 (no dot) as a string
            try:
                v = float(v)
            except ValueError:
                fail("a number")
        if not _is_number(v):
            fail("a number")
        v = float(v)
        if typ == "float+" and not v > 0:
            fail("a positive number")
        if typ == "float0+" and not v >= 0:
            fail("a number >= 0")
        if typ == "fraction" and not 0 < v <= 1:
            fail("a number in (0, 1]")
        return v
    if typ in ("int+", "int0+"):
        if not isinstance(v, int) or isinstance(v, bool):
            fail("a whole number")
        if typ == "int+" and v < 1:
            fail("a whole number >= 1")
        if typ == "int0+" and v < 0:
            fail("a whole number >= 0")
        return v
    if typ == "vector":
        if not isinstance(v, (list, tuple)) or not all(_is_number(c) for c in v):
            fail("a list of numbers")
        if dim is not None and len(v) != dim:
            fail(f"a list of {dim} numbers (the dimension of domain)")
        return tuple(float(c) for c in v)
    if typ == "flags":
        if not isinstance(v, (list, tuple)) or not all(isinstance(c, bool) for c in v):
            fail("a list of true/false")
        if dim is not None and len(v) != dim:
            fail(f"a list of {dim} true/false (the dimension of domain)")
        return tuple(v)
    if typ == "matrix":
        if not isinstance(v, (list, tuple)) or (dim is not None and len(v) != dim):
            fail(f"a list of {dim} rows" if dim else "a list of rows")
        return tuple(check_leaf(f"{path}[{k}]", "vector", r, dim) for k, r in enumerate(v))
    if typ == "pair":
        if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(_is_number(c) for c in v):
            fail("two numbers")
        return tuple(float(c) for c in v)
    if typ == "path":
        from .pieces import check_path
        return check_path(path, v, dim, check_leaf)
    if typ == "points":
        if not isinstance(v, (list, tuple)) or len(v) < 2:
            fail("a list of at least two points")
        return tuple(check_leaf(f"{path}[{k}]", "vector", p, dim) for k, p in enumerate(v))
    if typ == "map":
        if not isinstance(v, dict):
            fail("a mapping")
        for k, x in v.items():
            if not isinstance(k, str) or not (isinstance(x, (str, int, float, bool)) or x is None):
                raise CaseError(f"{path}.{k}: expected a scalar PETSc option value, got {x!r}")
        return dict(v)
    raise AssertionError(typ)


def plain(obj):
    """A section (or the case) as case-file data: dataclasses to mappings, tuples to lists."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {name: plain(getattr(obj, name)) for name, _ in declared(type(obj))}
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    return obj
