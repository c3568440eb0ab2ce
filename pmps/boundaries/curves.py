"""Curved wall surfaces as dense point chains: circular arcs, the USACE-WES ogee crest and
curves read from CSV files, and the ``path`` wall that chains them with straight lines.

Each piece returns the points it adds after the path's current point (the current point
itself excluded).  Curves are sampled finely (at most 1 degree of turn, or Hd/400 along
the WES profile), far below any particle spacing: the particle rows are placed along
them by arc length (:func:`pmps.boundaries.shapes.points_along`), and the wall checks use
the chain as it is.
"""
from __future__ import annotations

import csv
import math
import os

import numpy as np

MAX_TURN = math.radians(1.0)     # largest turn between two samples of an arc


def arc_points(start, centre, sweep):
    """Points of the arc about ``centre`` from ``start`` (excluded) over ``sweep`` radians
    (positive counter-clockwise), the end included."""
    start, centre = np.asarray(start, float), np.asarray(centre, float)
    r = float(np.linalg.norm(start - centre))
    a0 = math.atan2(start[1] - centre[1], start[0] - centre[0])
    n = max(2, int(math.ceil(abs(sweep) / MAX_TURN)))
    a = a0 + sweep * np.arange(1, n + 1) / n
    return centre + r * np.column_stack([np.cos(a), np.sin(a)])


def arc_through(start, through, end):
    """(centre, sweep) of the circle from ``start`` through ``through`` to ``end``; None
    when the three points are on one line."""
    p1, p2, p3 = (np.asarray(p, float) for p in (start, through, end))
    d = 2.0 * ((p1[0] - p3[0]) * (p2[1] - p3[1]) - (p2[0] - p3[0]) * (p1[1] - p3[1]))
    if abs(d) < 1e-14 * max(1.0, float(np.abs([p1, p2, p3]).max()) ** 2):
        return None
    s1, s2, s3 = (float(p @ p) for p in (p1, p2, p3))
    cx = ((s1 - s3) * (p2[1] - p3[1]) - (s2 - s3) * (p1[1] - p3[1])) / d
    cy = ((p1[0] - p3[0]) * (s2 - s3) - (p2[0] - p3[0]) * (s1 - s3)) / d
    c = np.array([cx, cy])
    ang = [math.atan2(p[1] - cy, p[0] - cx) for p in (p1, p2, p3)]
    ccw = (ang[2] - ang[0]) % (2 * math.pi)           # sweep to the end, counter-clockwise
    via = (ang[1] - ang[0]) % (2 * math.pi)
    return c, (ccw if via < ccw else ccw - 2 * math.pi)


# The WES crest with a vertical upstream face, in units of Hd about the apex (x downstream,
# z up): radius 0.2 arc from the face's top to x = -0.175, radius 0.5 arc to the apex
# (USACE HDC 111-1; the reference file usace_wes_crest_geometry_vertical_face.csv).
WES_FACE_X = -0.282
WES_R2_CENTRE = (-0.105, -0.21898)
WES_JOIN = (-0.175, -0.03163)


def wes_face_top(hd):
    """The top of the vertical upstream face relative to the apex [m]: where the crest's
    upstream arcs begin."""
    c = np.array(WES_R2_CENTRE)
    z = c[1] + math.sqrt(0.2 ** 2 - (WES_FACE_X - c[0]) ** 2)
    return np.array([WES_FACE_X, z]) * hd


def wes_tangent_x(hd, angle):
    """x (from the apex) where the profile x^1.85 = 2 Hd^0.85 y has the slope of a chute
    ``angle`` radians below horizontal."""
    return hd * (2.0 * math.tan(angle) / 1.85) ** (1.0 / 0.85)


def wes_points(apex, hd, angle, chute_to):
    """The crest from the top of its upstream face (included: the path joins it with a
    straight segment, the face) over both arcs, the profile x^1.85 = 2 Hd^0.85 y down to
    its tangent point with a chute ``angle`` radians below horizontal, and that chute down
    to the elevation ``chute_to`` [m]; flow in +x."""
    apex = np.asarray(apex, float)
    top = wes_face_top(hd)
    pts = [top[None, :]]
    c2 = np.array(WES_R2_CENTRE) * hd
    join = np.array(WES_JOIN) * hd
    # the radius-0.2 arc (clockwise) to the join, then the radius-0.5 arc about (0, -0.5 Hd)
    a_top = math.atan2(top[1] - c2[1], top[0] - c2[0])
    a_join = math.atan2(join[1] - c2[1], join[0] - c2[0])
    pts.append(arc_points(top, c2, a_join - a_top))
    c1 = np.array([0.0, -0.5 * hd])
    a_j1 = math.atan2(join[1] - c1[1], join[0] - c1[0])
    pts.append(arc_points(pts[-1][-1], c1, math.pi / 2 - a_j1))
    xt = wes_tangent_x(hd, angle)
    x = np.linspace(0.0, xt, max(3, int(math.ceil(400 * xt / hd))) + 1)[1:]
    pts.append(np.column_stack([x, -x ** 1.85 / (2.0 * hd ** 0.85)]))
    zt = pts[-1][-1, 1]
    drop = zt - (chute_to - apex[1])
    if drop > 1e-12:
        pts.append(np.array([[xt + drop / math.tan(angle), zt - drop]]))
    return apex + np.vstack(pts)


def read_curve(path):
    """The points (M, 2) of a CSV file: rows of two numbers (x, y) [m]; lines starting
    with '#' and a header row of names are skipped.  ValueError names a bad row."""
    rows = []
    with open(path, newline="") as f:
        for k, row in enumerate(csv.reader(f), start=1):
            if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                continue
            try:
                vals = [float(v) for v in row[:2]]
            except ValueError:
                if not rows:
                    continue       # a header row
                raise ValueError(f"line {k}: expected two numbers x, y, got {row!r}") from None
            if len(vals) != 2 or not all(math.isfinite(v) for v in vals):
                raise ValueError(f"line {k}: expected two numbers x, y, got {row!r}")
            rows.append(vals)
    if len(rows) < 2:
        raise ValueError("expected at least two points")
    return np.array(rows)


def path_points(start, pieces, base_dir="."):
    """The vertices of a ``path`` wall: ``start`` then each piece's points (a piece is a
    mapping with one key: line, arc, wes_crest or csv; see the case reference)."""
    pts = [np.asarray(start, float)[None, :]]
    for piece in pieces:
        (kind, spec), = piece.items()
        cur = pts[-1][-1]
        if kind == "line":
            pts.append(np.asarray(spec, float)[None, :])
        elif kind == "arc":
            if "through" in spec:
                centre, sweep = arc_through(cur, spec["through"], spec["to"])
            else:
                centre, sweep = np.asarray(spec["centre"], float), math.radians(spec["sweep"])
            pts.append(arc_points(cur, centre, sweep))
        elif kind == "wes_crest":
            pts.append(wes_points(spec["apex"], spec["design_head"],
                                  math.radians(spec["chute_angle"]), spec["chute_to"]))
        elif kind == "csv":
            file = spec["file"]
            q = read_curve(file if os.path.isabs(file) else os.path.join(base_dir, file))
            pts.append(q * spec["scale"] + np.asarray(spec["offset"], float))
        else:
            raise AssertionError(kind)
    p = np.vstack(pts)
    # a piece that starts where the last one ended repeats that point
    keep = np.ones(len(p), bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12
    return p[keep]
