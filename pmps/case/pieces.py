"""The pieces of a ``path`` wall (``walls[k].path``): their keys, validation and reference
text.  The geometry they describe is built by :mod:`pmps.boundaries.curves`."""
from __future__ import annotations

from .keys import CaseError

# piece -> {key: (type, default or REQUIRED marker None, doc)}; 'line' is a bare point
PIECES = {
    "arc": {
        "centre": ("vector", None, "centre of the circle [m] (with sweep)"),
        "sweep": ("float", None, "angle swept from the current point, counter-clockwise "
                  "positive [degrees]"),
        "through": ("vector", None, "a point the arc passes through [m] (with to)"),
        "to": ("vector", None, "where the arc ends [m] (with through)"),
    },
    "wes_crest": {
        "apex": ("vector", None, "the crest's apex [m]"),
        "design_head": ("float+", None, "design head Hd [m]"),
        "chute_angle": ("float+", 60.0, "slope of the chute below horizontal [degrees]"),
        "chute_to": ("float", None, "elevation where the chute ends [m]"),
    },
    "csv": {
        "file": ("str", None, "CSV file of points x, y [m], relative to the case file "
                 "('#' lines and a header row skipped)"),
        "scale": ("float+", 1.0, "factor on the file's coordinates"),
        "offset": ("vector", (0.0, 0.0), "added to the scaled coordinates [m]"),
    },
}

DOC = ("Pieces of the wall after `start`, in order, each a mapping with one key: "
       "`line: [x, y]`, a straight segment to a point; `arc: {centre, sweep}` or "
       "`arc: {through, to}`, a circular arc from the current point; `wes_crest: {apex, "
       "design_head, chute_angle (default 60), chute_to}`, the USACE-WES ogee crest for flow "
       "in +x: a vertical upstream face from the current point up to the crest's upstream "
       "arcs (radii 0.5 and 0.2 Hd), the profile x^1.85 = 2 Hd^0.85 y, and a tangent chute "
       "at chute_angle down to the elevation chute_to; `csv: {file, scale (1), offset "
       "([0, 0])}`, the points of a CSV file, resampled by arc length like any curve. A "
       "piece that does not start at the current point is joined to it by a straight "
       "segment; a path that ends at its start is closed.")


def check_path(path, v, dim, check_leaf):
    """The pieces ``v`` of key ``path`` validated (tuple of {name: value}), or CaseError."""
    if not isinstance(v, (list, tuple)) or not v:
        raise CaseError(f"{path}: expected a list of pieces (line, arc, wes_crest, csv), "
                        f"got {v!r}")
    out = []
    for i, piece in enumerate(v):
        where = f"{path}[{i}]"
        if not isinstance(piece, dict) or len(piece) != 1:
            raise CaseError(f"{where}: expected a mapping with one key (line, arc, "
                            f"wes_crest or csv), got {piece!r}")
        (name, spec), = piece.items()
        if name == "line":
            out.append({"line": check_leaf(f"{where}.line", "vector", spec, dim)})
            continue
        if name not in PIECES:
            raise CaseError(f"{where}: unknown piece {name!r} (expected line, arc, "
                            "wes_crest or csv)")
        keys = PIECES[name]
        if not isinstance(spec, dict):
            raise CaseError(f"{where}.{name}: expected a mapping of "
                            + ", ".join(keys) + f", got {spec!r}")
        for k in spec:
            if k not in keys:
                raise CaseError(f"{where}.{name}.{k}: unknown key (expected one of: "
                                + ", ".join(keys) + ")")
        vals = {}
        for k, (typ, default, _) in keys.items():
            if k in spec and spec[k] is not None:
                vals[k] = check_leaf(f"{where}.{name}.{k}", typ, spec[k], dim)
            elif default is not None:
                vals[k] = default
        need = {"arc": (("centre", "sweep"), ("through", "to"))}.get(name)
        if need:
            forms = [f for f in need if all(k in vals for k in f)]
            if len(forms) != 1 or len(vals) != 2:
                raise CaseError(f"{where}.arc: expected either centre and sweep, or "
                                f"through and to, got {sorted(spec)}")
        else:
            missing = [k for k, (_, d, _) in keys.items() if d is None and k not in vals]
            if missing:
                raise CaseError(f"{where}.{name}.{missing[0]}: missing (required: "
                                f"{keys[missing[0]][2]})")
        if name == "wes_crest" and not 0.0 < vals["chute_angle"] < 90.0:
            raise CaseError(f"{where}.wes_crest.chute_angle: expected an angle between 0 "
                            f"and 90 degrees, got {vals['chute_angle']}")
        if name == "arc" and "sweep" in vals and not 0.0 < abs(vals["sweep"]) <= 360.0:
            raise CaseError(f"{where}.arc.sweep: expected a non-zero angle of at most 360 "
                            f"degrees, got {vals['sweep']}")
        out.append({name: vals})
    return tuple(out)
