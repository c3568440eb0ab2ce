"""Reading a case: YAML, ``--set`` overrides, validation against the declaration in
:mod:`.schema` into a :class:`~.schema.Case`, and the case-file reference."""
from __future__ import annotations

import copy
import re

import yaml

from . import rules
from .keys import REQUIRED, CaseError, Key, check_leaf, declared, type_name
from .presets import PRESETS, preset_values
from .schema import Case, Scheme


def _check_presets():
    """A preset names declared keys whose default is None (else it would never apply)."""
    sections = {name: spec.cls for name, spec in declared(Case) if not isinstance(spec, Key)}
    for p, given in PRESETS.items():
        for name, values in given.items():
            keys = dict(declared(sections[name]))
            for k in values:
                assert keys[k].default is None, f"preset {p}: {name}.{k} has a default"


_check_presets()


# ---------------------------------------------------------------------------
# Validation.
# ---------------------------------------------------------------------------
def _mapping(path, name, cls, raw, dim, preset):
    """One mapping of section ``name`` validated: every key, defaults, preset values."""
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise CaseError(f"{path}: expected a mapping of keys, got {raw!r}")
    keys = dict(declared(cls))
    for k in raw:
        if k not in keys:
            raise CaseError(f"{path}.{k}: unknown key (expected one of: " + ", ".join(keys) + ")")
    out = {}
    for k, key in keys.items():
        if k in raw and raw[k] is not None:
            out[k] = check_leaf(f"{path}.{k}", key.type, raw[k], dim)
        elif key.default is REQUIRED:
            raise CaseError(f"{path}.{k}: missing (required: {key.text})")
        else:
            out[k] = copy.deepcopy(key.default)
    for k, v in PRESETS.get(preset, {}).get(name, {}).items():
        if out[k] is None:
            out[k] = copy.deepcopy(v)
    for k, key in keys.items():
        if key.check is not None and out[k] is not None:
            expected = key.check(out[k])
            if expected:
                raise CaseError(f"{path}.{k}: {expected}, got {out[k]}")
    return out


def _section(name, spec, value, dim, preset):
    if spec.many:
        if value is None:
            value = []
        if not isinstance(value, list):
            raise CaseError(f"{name}: expected a list of mappings, got {value!r}")
        return [_mapping(f"{name}[{i}]", name, spec.cls, item, dim, preset)
                for i, item in enumerate(value)]
    return _mapping(name, name, spec.cls, value, dim, preset)


def _preset(raw):
    """The preset the case asks for, looked at before validation so that its values can
    fill any section; None when scheme.preset is bad (its section reports it)."""
    scheme = raw.get("scheme")
    given = scheme.get("preset") if isinstance(scheme, dict) else None
    if given is None:
        given = dict(declared(Scheme))["preset"].default
    return given if isinstance(given, str) and given in PRESETS else None


def build(raw, source_file=None) -> Case:
    """Validate a case-file mapping (already read and overridden) into a Case."""
    if not isinstance(raw, dict):
        raise CaseError(f"case file: expected a mapping of sections at the top, got {type(raw).__name__}")
    top = dict(declared(Case))
    for k in raw:
        if k not in top:
            raise CaseError(f"{k}: unknown key (expected one of: " + ", ".join(top) + ")")
    preset = _preset(raw)
    # _source_file: the case file; rules resolve the paths it names against its directory
    c, dim = {"_source_file": source_file}, None
    for name, spec in top.items():
        if isinstance(spec, Key):   # a top-level key given as null is not left out
            if name not in raw and spec.default is REQUIRED:
                raise CaseError(f"{name}: missing (required: {spec.text})")
            c[name] = check_leaf(name, spec.type, raw.get(name, spec.default), None)
        else:
            c[name] = _section(name, spec, raw.get(name), dim, preset)
        if name in rules.RULES:
            rules.RULES[name](c)
        dim = rules.dimension(c)
    rules.finish(c)
    values = {}
    for name, spec in top.items():
        if isinstance(spec, Key):
            values[name] = c[name]
        elif spec.many:
            values[name] = tuple(spec.cls(**item) for item in c[name])
        else:
            values[name] = spec.cls(**c[name])
    return Case(**values, source_file=source_file)


# ---------------------------------------------------------------------------
# Loading and overrides.
# ---------------------------------------------------------------------------
class _DuplicateKey(Exception):
    def __init__(self, key, line, first):
        super().__init__(f"line {line}: duplicate key {key!r} (first given on line {first})")


class CaseLoader(yaml.SafeLoader):
    """YAML as a case file is read: numbers in the forms users write (YAML 1.1 reads
    ``6e-1`` and ``1E5``, with no dot, as strings) and duplicate keys refused (the last
    would silently win)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                k = self.construct_object(key_node, deep=True)
                line = key_node.start_mark.line + 1
                try:
                    if k in seen:
                        raise _DuplicateKey(k, line, seen[k])
                    seen[k] = line
                except TypeError:   # an unhashable key: SafeLoader reports it
                    pass
        return super().construct_mapping(node, deep)


# YAML 1.2's floats: an exponent needs no dot (1e-3, 6E5, -1.0e12), plus YAML 1.1's forms
CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)
                  |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+))$""", re.X),
    list("-+0123456789."))


def read_yaml(stream):
    """A YAML document read with :class:`CaseLoader`."""
    return yaml.load(stream, Loader=CaseLoader)


def parse_override(text: str):
    """``'time.end=0.5'`` -> (['time', 'end'], 0.5); list indices are numbers: ``fluid.0.upper``."""
    if "=" not in text:
        raise CaseError(f"--set {text}: expected KEY=VALUE, e.g. time.end=0.5")
    key, value = text.split("=", 1)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise CaseError(f"--set {text}: empty key")
    if not value.strip():
        raise CaseError(f"--set {text}: expected a value after '='")
    try:
        val = read_yaml(value)
    except yaml.YAMLError:
        raise CaseError(f"--set {text}: value is not valid YAML") from None
    except _DuplicateKey as e:
        raise CaseError(f"--set {text}: {e}") from None
    return parts, val


def apply_override(raw: dict, parts, value):
    """Set ``value`` at the key path ``parts`` of the raw case mapping (in place)."""
    node = raw
    for depth, p in enumerate(parts[:-1]):
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not p.isdigit() or int(p) >= len(node):
                raise CaseError(f"--set {'.'.join(parts)}: {where} is not an index of the list")
            node = node[int(p)]
        else:
            if p not in node or node[p] is None:
                node[p] = {}
            node = node[p]
        if not isinstance(node, (dict, list)):
            raise CaseError(f"--set {'.'.join(parts)}: {where} is not a section")
    last = parts[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise CaseError(f"--set {'.'.join(parts)}: {last} is not an index of the list")
        node[int(last)] = value
    else:
        node[last] = value


def load(path, overrides=()) -> Case:
    """Read, override and validate a case file.  Raises CaseError on any problem."""
    try:
        with open(path, encoding="utf-8") as f:
            raw = read_yaml(f)
    except OSError as e:
        raise CaseError(f"{path}: cannot read ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise CaseError(f"{path}: not a UTF-8 text file (byte {e.start})") from None
    except _DuplicateKey as e:
        raise CaseError(f"{path}: {e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark else ""
        raise CaseError(f"{path}:{where} is not valid YAML ({getattr(e, 'problem', e)})") from None
    if raw is None:
        raw = {}
    for text in overrides:
        parts, value = parse_override(text)
        if not isinstance(raw, dict):
            break
        apply_override(raw, parts, value)
    return build(raw, source_file=str(path))


def from_dict(raw: dict) -> Case:
    """Validate a case given as a Python mapping (tests, benchmarks)."""
    return build(copy.deepcopy(raw))


# ---------------------------------------------------------------------------
# The reference.
# ---------------------------------------------------------------------------
def _default(section, name, key):
    if key.default is REQUIRED:
        return "required"
    given = preset_values(section, name)
    if given:
        return ", ".join(f"`{v}` ({p})" for p, v in given.items())
    return f"`{key.default}`"


def reference() -> str:
    """The case-file reference as Markdown, generated from the declaration (``python -m
    pmps keys``).  docs/cases.md carries a copy between the markers ``<!-- keys -->``."""
    lines = []
    for name, spec in declared(Case):
        if isinstance(spec, Key):
            lines += [f"**`{name}`** ({type_name(spec.type)}, default "
                      f"{_default('', name, spec)}): {spec.text}", ""]
            continue
        lines += [f"**`{name}`**{' (a list of these)' if spec.many else ''}: {spec.doc}", "",
                  "| key | type | default | meaning |", "|---|---|---|---|"]
        for k, key in declared(spec.cls):
            # a | in the text (|r_ij|) would end the table's cell
            lines.append(f"| `{name}.{k}` | {type_name(key.type)} | {_default(name, k, key)} "
                         f"| {key.text.replace('|', chr(92) + '|')} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
