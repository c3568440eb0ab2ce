"""Rules across keys: derived defaults (gravity, dummy_rows, max_speed, probe radius,
band_axis, parallel.axis) and checks one key alone cannot make (shapes, boxes inside the
domain, unique column names).

The loader validates the sections in declaration order and, after each, runs its rule
on ``c``: the validated sections so far (and ``_source_file``, the case file), as mappings
(lists of mappings for fluid, walls, probes, monitors) the rule may fill in.  :func:`finish` runs after the last section.
"""
from __future__ import annotations

import math
import os
import re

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
    if domain["periodic"] is None:
        domain["periodic"] = (False,) * dim
    elif len(domain["periodic"]) != dim:
        raise CaseError(f"domain.periodic: expected a list of {dim} true/false (the dimension "
                        f"of domain), got {list(domain['periodic'])}")


def _type_keys(path, entry, table):
    """An entry whose ``type`` picks its shape keys (``table``: type -> the keys it
    needs): those given, every other type's left out."""
    need = table[entry["type"]]
    for k in need:
        if entry[k] is None:
            raise CaseError(f"{path}.{k}: missing (required for type {entry['type']})")
    for k in sorted({k for keys in table.values() for k in keys} - set(need)):
        if entry[k] is not None:
            raise CaseError(f"{path}.{k}: not used by type {entry['type']}")


# fluid[k].type -> the keys it needs; the other shape keys must be left out
FLUID_KEYS = {"box": ("lower", "upper"), "polygon": ("points",), "ellipse": ("centre", "radii")}


@rule("fluid")
def _fluid(c):
    if not c["fluid"]:
        raise CaseError("fluid: expected at least one region of fluid")
    for i, b in enumerate(c["fluid"]):
        path = f"fluid[{i}]"
        _type_keys(path, b, FLUID_KEYS)
        if b["type"] == "box" and not all(u > l for l, u in zip(b["lower"], b["upper"])):
            raise CaseError(f"{path}.upper: expected every component above {path}.lower")
        if b["type"] == "polygon" and len(b["points"]) < 3:
            raise CaseError(f"{path}.points: expected at least three vertices")
        if b["type"] == "ellipse" and not all(r > 0 for r in b["radii"]):
            raise CaseError(f"{path}.radii: expected positive semi-axes, got {list(b['radii'])}")
        if b["velocity_origin"] is None and b["velocity_gradient"] is not None:
            lo, hi = fluid_bounds(b)
            b["velocity_origin"] = (tuple(b["centre"]) if b["type"] == "ellipse" else
                                    tuple(0.5 * (a + z) for a, z in zip(lo, hi)))
        elif b["velocity_origin"] is not None and b["velocity_gradient"] is None:
            raise CaseError(f"{path}.velocity_origin: not used without velocity_gradient")
        if b["taylor_green"] is not None and (b["type"] != "box" or dimension(c) != 2):
            raise CaseError(f"{path}.taylor_green: expected a 2D box region")


def fluid_bounds(b):
    """The bounding box (lower, upper) of a fluid region (a validated mapping or section)."""
    get = b.get if isinstance(b, dict) else (lambda k: getattr(b, k))
    if get("type") == "box":
        return tuple(get("lower")), tuple(get("upper"))
    if get("type") == "polygon":
        pts = get("points")
        return tuple(map(min, zip(*pts))), tuple(map(max, zip(*pts)))
    c, r = get("centre"), get("radii")
    return tuple(a - b for a, b in zip(c, r)), tuple(a + b for a, b in zip(c, r))


# walls[k].type -> the keys it needs; the other geometry keys must be left out
WALL_KEYS = {"rectangle": ("lower", "upper"), "polyline": ("points",),
             "arc": ("centre", "radius", "angles"), "path": ("start", "path")}


@rule("walls")
def _walls(c):
    dim = dimension(c)
    for i, w in enumerate(c["walls"]):
        path = f"walls[{i}]"
        if dim != 2:
            raise CaseError(f"{path}: walls are two-dimensional for now (domain has {dim} axes)")
        _type_keys(path, w, WALL_KEYS)
        if w["type"] == "rectangle":
            if not all(u > l for l, u in zip(w["lower"], w["upper"])):
                raise CaseError(f"{path}.upper: expected every component above {path}.lower")
        elif w["type"] == "polyline":
            pts = w["points"]
            for k in range(len(pts) - 1):
                if all(abs(a - b) < 1e-12 for a, b in zip(pts[k], pts[k + 1])):
                    raise CaseError(f"{path}.points[{k + 1}]: repeats the point before it")
        elif w["type"] == "arc":
            a0, a1 = w["angles"]
            if not 0.0 < abs(a1 - a0) <= 360.0:
                raise CaseError(f"{path}.angles: expected two angles 0 to 360 degrees apart, "
                                f"got {list(w['angles'])}")
        else:
            source = c.get("_source_file")
            base = os.path.dirname(os.path.abspath(source)) if source else None
            w["path"] = tuple(_resolved(piece, f"{path}.path[{k}]", base)
                              for k, piece in enumerate(w["path"]))


def _resolved(piece, where, base_dir):
    """A csv piece with its file made absolute (relative to the case file) and readable,
    so the run directory's case.yaml runs from anywhere."""
    if "csv" not in piece:
        return piece
    spec = dict(piece["csv"])
    file = os.path.expanduser(spec["file"])
    if not os.path.isabs(file):
        file = os.path.join(base_dir or ".", file)
    file = os.path.abspath(file)
    if not os.path.isfile(file) or not os.access(file, os.R_OK):
        raise CaseError(f"{where}.csv.file: cannot read {spec['file']!r} (looked for {file})")
    spec["file"] = file
    return {"csv": spec}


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
    if scheme["compressibility_memory"] is not None and scheme["compressibility"] == 0.0:
        raise CaseError("scheme.compressibility_memory: acts on the compressibility term; "
                        "expected scheme.compressibility above 0 (or leave it out)")


@rule("time")
def _time(c):
    time, domain = c["time"], c["domain"]
    if time["dt_min"] > time["dt_max"]:
        raise CaseError("time.dt_min: expected no more than time.dt_max")
    if time["max_speed"] is None:
        size = max(u - l for l, u in zip(domain["lower"], domain["upper"]))
        g = math.sqrt(sum(x * x for x in c["physics"]["gravity"])) or 9.81
        time["max_speed"] = 100.0 * math.sqrt(g * size)
    if time["settle"]:
        for k, f in enumerate(c.get("fluid", ())):
            for name in ("velocity", "velocity_gradient", "taylor_green"):
                if f.get(name) is not None:
                    raise CaseError(f"time.settle: expected fluid at rest, fluid[{k}].{name} "
                                    "is given")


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
        if p["face"] is not None and dimension(c) != 2:
            raise CaseError(f"probes[{i}].face: sensor faces are two-dimensional for now")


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
            _reference(c, f"monitors[{i}]", m)
        else:
            for k in ("reference_time", "reference_value"):
                if m[k] is not None:
                    raise CaseError(f"monitors[{i}].{k}: not used without a reference")


def _reference(c, where, m):
    """A shipped reference file, or the case's own CSV (relative to the case file), read
    now so that a bad one is a case error; its path is kept absolute (case.yaml in the run
    directory names the same file)."""
    import os
    from ..references import REFERENCES, read_csv
    if m["scale"] is None:
        raise CaseError(f"{where}.scale: missing (needed with reference)")
    if m["reference"] in REFERENCES:
        for k in ("reference_time", "reference_value"):
            if m[k] is not None:
                raise CaseError(f"{where}.{k}: not used with a shipped reference (its "
                                "conventions are known)")
        return
    source = c.get("_source_file")
    base = os.path.dirname(os.path.abspath(source)) if source else os.getcwd()
    path = os.path.normpath(os.path.join(base, os.path.expanduser(m["reference"])))
    if not os.path.isfile(path):
        raise CaseError(f"{where}.reference: expected one of " + ", ".join(REFERENCES)
                        + f" or a CSV file (relative to the case file), got "
                        f"{m['reference']!r} (no file {path})")
    for k in ("reference_time", "reference_value"):
        if m[k] is None:
            raise CaseError(f"{where}.{k}: missing (needed with a reference file of your own)")
    try:
        read_csv(path)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise CaseError(f"{where}.reference: {m['reference']}: "
                        f"{getattr(e, 'strerror', None) or e}") from None
    m["reference"] = path


# PETSc viewer types that write files (or open sockets, windows) even without a file name
_FILE_VIEWERS = {"binary", "hdf5", "vtk", "vtu", "socket", "draw", "matlab", "mathematica",
                 "saws", "glvis", "adios", "exodusii", "cgns", "pvtu"}


def viewer_with_file(value):
    """Whether an option value is a PETSc viewer spec (type:file:format:mode) that names a
    file, or a viewer type writing one of its own: a case file may not make PETSc write
    outside the run directory (the command line may: the user typed it)."""
    if not isinstance(value, str):
        return False
    parts = value.strip().split(":")
    if len(parts) > 1 and parts[1].strip():
        return True
    return parts[0].strip().lower() in _FILE_VIEWERS


@rule("solver")
def _solver(c):
    solver = c["solver"]
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*_", solver["prefix"]):
        raise CaseError("solver.prefix: expected letters, digits and '_', ending in '_' "
                        f"(e.g. ppe_), got {solver['prefix']!r}")
    for k, v in solver["options"].items():
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_]*", k):
            raise CaseError(f"solver.options.{k}: expected a PETSc option name without its "
                            "prefix and dash (letters, digits, '_'), e.g. ksp_rtol")
        if viewer_with_file(v):
            raise CaseError(f"solver.options.{k}: a viewer writing a file ({v!r}) is not "
                            "allowed in a case file; give it on the command line "
                            f"(-{solver['prefix']}{k} {v})")


def _gauge(c, i, m, dim):
    """The keys of the gauge monitors (elevation, flux, created, removed)."""
    path = f"monitors[{i}]"
    if m["gap"] is None:
        m["gap"] = 2.0 if m["type"] == "elevation" else 0.0
    need = {"elevation": "at", "flux": "line", "created": "of", "removed": "of",
            "force": "wall"}.get(m["type"])
    for k in ("at", "line", "of", "wall"):
        if m[k] is not None and k != need:
            raise CaseError(f"{path}.{k}: not used by type {m['type']}")
    for k in ("moment", "box"):
        if m[k] is not None and m["type"] != "force":
            raise CaseError(f"{path}.{k}: not used by type {m['type']}")
    if m["type"] != "elevation" and m["method"] != "top":
        raise CaseError(f"{path}.method: not used by type {m['type']}")
    if m["method"] == "piezometric":
        g = c["physics"]["gravity"]
        if g is not None and not any(g):
            raise CaseError(f"{path}.method: piezometric reads z + P/(rho g), and "
                            "physics.gravity is zero")
        m["below"] = 4.0 if m["below"] is None else m["below"]
    elif m["below"] is not None:
        raise CaseError(f"{path}.below: only used by type elevation with method piezometric")
    if m["box"] is not None and (len(m["box"]) != 2 or
                                 any(lo >= hi for lo, hi in zip(*m["box"]))):
        raise CaseError(f"{path}.box: expected two points, the lower and upper corners")
    if need is None:
        return
    if dim != 2:
        raise CaseError(f"{path}.type: {m['type']} monitors are two-dimensional for now")
    if m[need] is None:
        raise CaseError(f"{path}.{need}: missing (required for type {m['type']})")
    if need == "line" and (len(m["line"]) != 2 or math.dist(*m["line"]) == 0.0):
        raise CaseError(f"{path}.line: expected two distinct points")
    if need == "wall" and m["wall"] >= len(c["walls"]):
        raise CaseError(f"{path}.wall: expected the index of a wall (below "
                        f"{len(c['walls'])}), got {m['wall']}")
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
    _periodic(c)
    for i, b in enumerate(c["fluid"]):
        lo, hi = fluid_bounds(b)
        if not (inside(lo, c["domain"]) and inside(hi, c["domain"])):
            raise CaseError(f"fluid[{i}]: region {list(lo)}..{list(hi)} extends outside "
                            "the domain")


def inside(p, box, tol=1e-12):
    """Whether point ``p`` lies in ``box`` (a mapping or a dataclass with lower, upper)."""
    lo, hi = (box["lower"], box["upper"]) if isinstance(box, dict) else (box.lower, box.upper)
    return all(l - tol <= x <= h + tol for x, l, h in zip(p, lo, hi))


def _periodic(c):
    """A periodic axis: a whole number of l0 long, long enough that a particle's halo
    (re_max plus the step's margin) does not reach its own image, and no openings."""
    domain, l0, s = c["domain"], c["particles"]["l0"], c["scheme"]
    if not any(domain["periodic"]):
        return
    if c["inlets"] or c["outlets"]:
        raise CaseError("domain.periodic: not with inlets or outlets")
    reach = (max(s["re_n"], s["re_lap"]) + max(1.0, 2.0 * c["time"]["courant"] + 0.3)) * l0
    for a, on in enumerate(domain["periodic"]):
        if not on:
            continue
        length = domain["upper"][a] - domain["lower"][a]
        if abs(length / l0 - round(length / l0)) > 1e-6:
            raise CaseError(f"domain.periodic: axis {a} is {length:.6g} m long, expected a "
                            f"whole number of l0 = {l0} m")
        if length <= 2.0 * reach:
            raise CaseError(f"domain.periodic: axis {a} is {length:.6g} m long, expected more "
                            f"than {2.0 * reach:.4g} m (twice the halo's reach)")
