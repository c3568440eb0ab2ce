"""Rules across keys: derived defaults (gravity, dummy_rows, max_speed, probe radius,
band_axis, parallel.axis) and checks one key alone cannot make (shapes, boxes inside the
domain, unique column names).

The loader validates the sections in declaration order and, after each, runs its rule
on ``c``: the validated sections so far, as mappings (lists of mappings for fluid, walls,
probes, monitors) the rule may fill in.  :func:`finish` runs after the last section.
"""
from __future__ import annotations

import math

from .keys import CaseError

RULES = {}


def rule(section):
    """Register ``fn(c)`` as the rule run after ``section`` is validated."""
    def add(fn):
        RULES[section] = fn
        return fn
    return add


def dimension(c):
    """The space dimension once domain is validated, else None."""
    return len(c["domain"]["lower"]) if "domain" in c else None


@rule("domain")
def _domain(c):
    domain = c["domain"]
    dim = len(domain["lower"])
    if dim not in (2, 3) or len(domain["upper"]) != dim:
        raise CaseError("domain: expected lower and upper of equal length 2 or 3, got "
                        f"{list(domain['lower'])} and {list(domain['upper'])}")
    if not all(u > l for l, u in zip(domain["lower"], domain["upper"])):
        raise CaseError("domain.upper: expected every component above domain.lower")


@rule("fluid")
def _fluid(c):
    if not c["fluid"]:
        raise CaseError("fluid: expected at least one block of fluid")
    for i, b in enumerate(c["fluid"]):
        if not all(u > l for l, u in zip(b["lower"], b["upper"])):
            raise CaseError(f"fluid[{i}].upper: expected every component above fluid[{i}].lower")


@rule("walls")
def _walls(c):
    dim = dimension(c)
    for i, w in enumerate(c["walls"]):
        path = f"walls[{i}]"
        if dim != 2:
            raise CaseError(f"{path}: walls are two-dimensional for now (domain has {dim} axes)")
        if w["type"] == "rectangle":
            for k in ("lower", "upper"):
                if w[k] is None:
                    raise CaseError(f"{path}.{k}: missing (required for type rectangle)")
            if w["points"] is not None:
                raise CaseError(f"{path}.points: not used by type rectangle")
            if not all(u > l for l, u in zip(w["lower"], w["upper"])):
                raise CaseError(f"{path}.upper: expected every component above {path}.lower")
        else:
            if w["points"] is None:
                raise CaseError(f"{path}.points: missing (required for type polyline)")
            for k in ("lower", "upper"):
                if w[k] is not None:
                    raise CaseError(f"{path}.{k}: not used by type polyline")
            pts = w["points"]
            for k in range(len(pts) - 1):
                if all(abs(a - b) < 1e-12 for a, b in zip(pts[k], pts[k + 1])):
                    raise CaseError(f"{path}.points[{k + 1}]: repeats the point before it")


def _opening(c, section, prefix):
    """inlets and outlets: 2D, a segment of two distinct points inside the domain, at least
    l0 long; names (default <prefix><k>) unique over both sections."""
    dim = dimension(c)
    taken = [b["name"] for b in c.get("inlets", ())] if section == "outlets" else []
    for i, b in enumerate(c[section]):
        path = f"{section}[{i}]"
        if dim != 2:
            raise CaseError(f"{path}: inlets and outlets are two-dimensional for now (domain "
                            f"has {dim} axes)")
        if b["name"] is None:
            b["name"] = f"{prefix}{i}"
        if b["name"] in taken or b["name"] == "domain":
            raise CaseError(f"{path}.name: expected a name unique among inlets and outlets "
                            f"(not 'domain'), got {b['name']!r}")
        taken.append(b["name"])
        pts = b["points"]
        if len(pts) != 2:
            raise CaseError(f"{path}.points: expected the two ends of a line, got {len(pts)} "
                            "points")
        length = math.dist(pts[0], pts[1])
        if length < c["particles"]["l0"] * (1 - 1e-9):
            raise CaseError(f"{path}.points: expected a line at least l0 = "
                            f"{c['particles']['l0']} m long, got {length:.4g} m")
        for k, p in enumerate(pts):
            if not inside(p, c["domain"]):
                raise CaseError(f"{path}.points[{k}]: {list(p)} is outside the domain")


@rule("inlets")
def _inlets(c):
    _opening(c, "inlets", "inlet")


def _inlet_rows(c):
    # (after the scheme: its re_lap) enough rows to fill re_lap behind the line
    for b in c["inlets"]:
        if b["rows"] is None:
            b["rows"] = max(1, math.ceil(c["scheme"]["re_lap"] - 1e-9))


@rule("outlets")
def _outlets(c):
    _opening(c, "outlets", "outlet")


@rule("physics")
def _physics(c):
    if c["physics"]["gravity"] is None:
        c["physics"]["gravity"] = tuple([0.0] * (dimension(c) - 1) + [-9.81])


@rule("scheme")
def _scheme(c):
    scheme = c["scheme"]
    if scheme["re_lap"] < 1.0 or scheme["re_n"] < 1.0:
        raise CaseError("scheme.re_n/re_lap: expected radii of at least 1 (units of l0)")
    if scheme["dummy_rows"] is None:     # enough rows to fill re_lap
        scheme["dummy_rows"] = max(1, math.ceil(scheme["re_lap"] - 1e-9) - 1)
    if scheme["wall_model"] == "single_layer":
        scheme["dummy_rows"] = 0


@rule("time")
def _time(c):
    time, domain = c["time"], c["domain"]
    if time["dt_min"] > time["dt_max"]:
        raise CaseError("time.dt_min: expected no more than time.dt_max")
    if time["max_speed"] is None:
        size = max(u - l for l, u in zip(domain["lower"], domain["upper"]))
        g = math.sqrt(sum(x * x for x in c["physics"]["gravity"])) or 9.81
        time["max_speed"] = 100.0 * math.sqrt(g * size)


def _column_names(c, upto):
    """The probes.csv columns taken so far (probe names, then monitor names)."""
    return [p["name"] for p in c.get("probes", ())] + [m["name"] for m in upto]


def _column_name(where, name, taken):
    # probes.csv columns: probe and monitor names, unique, no commas
    if name in taken or name == "time" or "," in name:
        raise CaseError(f"{where}.name: expected a name unique among probes and monitors, "
                        f"without commas (not 'time'), got {name!r}")


@rule("probes")
def _probes(c):
    for i, p in enumerate(c["probes"]):
        _column_name(f"probes[{i}]", p["name"], [q["name"] for q in c["probes"][:i]])
        if p["radius"] is None:
            p["radius"] = c["scheme"]["re_n"]
        if not inside(p["position"], c["domain"]):
            raise CaseError(f"probes[{i}].position: {list(p['position'])} is outside the domain")


@rule("monitors")
def _monitors(c):
    dim = dimension(c)
    monitors = c["monitors"]
    for i, m in enumerate(monitors):
        _column_name(f"monitors[{i}]", m["name"], _column_names(c, monitors[:i]))
        if m["band_axis"] is None:
            m["band_axis"] = dim - 1 if m["axis"] == 0 else 0
        _gauge(c, i, m, dim)
        for k in ("axis", "band_axis"):
            if m[k] >= dim:
                raise CaseError(f"monitors[{i}].{k}: expected an axis below {dim}, got {m[k]}")
        if m["reference"] is not None:
            from ..references import REFERENCES
            if m["reference"] not in REFERENCES:
                raise CaseError(f"monitors[{i}].reference: expected one of "
                                + ", ".join(REFERENCES) + f", got {m['reference']!r}")
            if m["scale"] is None:
                raise CaseError(f"monitors[{i}].scale: missing (needed with reference)")


def _gauge(c, i, m, dim):
    """The keys of the gauge monitors (elevation, flux, created, removed)."""
    path = f"monitors[{i}]"
    if m["gap"] is None:
        m["gap"] = 2.0 if m["type"] == "elevation" else 0.0
    need = {"elevation": "at", "flux": "line", "created": "of", "removed": "of"}.get(m["type"])
    for k in ("at", "line", "of"):
        if m[k] is not None and k != need:
            raise CaseError(f"{path}.{k}: not used by type {m['type']}")
    if need is None:
        return
    if dim != 2:
        raise CaseError(f"{path}.type: {m['type']} monitors are two-dimensional for now")
    if m[need] is None:
        raise CaseError(f"{path}.{need}: missing (required for type {m['type']})")
    if need == "line" and (len(m["line"]) != 2 or math.dist(*m["line"]) == 0.0):
        raise CaseError(f"{path}.line: expected two distinct points")
    if need == "of":
        names = [b["name"] for b in c["inlets" if m["type"] == "created" else "outlets"]]
        if m["type"] == "removed":
            names.append("domain")
        if m["of"] not in names:
            what = "an inlet" if m["type"] == "created" else "an outlet (or domain)"
            raise CaseError(f"{path}.of: expected the name of {what}: one of "
                            + (", ".join(names) or "(none in this case)")
                            + f", got {m['of']!r}")


@rule("parallel")
def _parallel(c):
    par, domain, dim = c["parallel"], c["domain"], dimension(c)
    if par["axis"] is None:   # the longest axis across gravity, else the longest
        ext = [u - l for l, u in zip(domain["lower"], domain["upper"])]
        g = [abs(x) for x in c["physics"]["gravity"]]
        across = [a for a in range(dim) if g[a] == 0.0] if max(g) > 0 else []
        par["axis"] = int(max(across or range(dim), key=lambda a: ext[a]))
    if par["axis"] >= dim:
        raise CaseError(f"parallel.axis: expected an axis below {dim}, got {par['axis']}")


def finish(c):
    """The rules run once every section is validated."""
    _inlet_rows(c)
    for i, b in enumerate(c["fluid"]):
        if not (inside(b["lower"], c["domain"]) and inside(b["upper"], c["domain"])):
            raise CaseError(f"fluid[{i}]: block {list(b['lower'])}..{list(b['upper'])} "
                            "extends outside the domain")


def inside(p, box, tol=1e-12):
    """Whether point ``p`` lies in ``box`` (a mapping or a dataclass with lower, upper)."""
    lo, hi = (box["lower"], box["upper"]) if isinstance(box, dict) else (box.lower, box.upper)
    return all(l - tol <= x <= h + tol for x, l, h in zip(p, lo, hi))
