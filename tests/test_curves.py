"""Curved walls (pmps.boundaries.curves, shapes): arcs, the WES crest against its
reference coordinates, CSV curves, and particle rows placed by arc length."""
import math

import numpy as np
import pytest

from pmps import geometry
from pmps.boundaries import curves, shapes
from pmps.case import CaseError, from_dict
from pmps.particles import FLUID, WALL

from helpers import ROOT

DATA = ROOT / "pmps" / "data"
# the arc samples' chord error on the row's radius 0.305 m (1 degree between samples)
CHORD = 0.305 * (1 - math.cos(math.radians(0.5))) + 1e-9


def test_arc_points_lie_on_the_circle_and_end_where_asked():
    c = np.array([0.3, 0.3])
    p = curves.arc_points([0.0, 0.3], c, math.pi)           # lower half, counter-clockwise
    np.testing.assert_allclose(np.linalg.norm(p - c, axis=1), 0.3, atol=1e-14)
    np.testing.assert_allclose(p[-1], [0.6, 0.3], atol=1e-14)
    assert p[len(p) // 2, 1] < 0.01                          # passes the bottom
    step = np.degrees(np.diff(np.arctan2(p[:, 1] - 0.3, p[:, 0] - 0.3)))
    assert np.abs(step).max() <= 1.0 + 1e-9


def test_arc_through_three_points():
    centre, sweep = curves.arc_through([1.0, 0.0], [0.0, 1.0], [-1.0, 0.0])
    np.testing.assert_allclose(centre, [0.0, 0.0], atol=1e-14)
    assert sweep == pytest.approx(math.pi)
    centre, sweep = curves.arc_through([-1.0, 0.0], [0.0, 1.0], [1.0, 0.0])
    assert sweep == pytest.approx(-math.pi)                  # clockwise over the top
    assert curves.arc_through([0, 0], [1, 1], [2, 2]) is None


def read_reference():
    rows = [ln.split(",") for ln in (DATA / "usace_wes_crest_geometry_vertical_face.csv")
            .read_text().splitlines() if ln and not ln.startswith("#")][1:]
    return np.array([[float(r[4]), float(r[5])] for r in rows]), [r[0] for r in rows]


def test_wes_crest_matches_the_reference_coordinates():
    """Every tabulated point of the USACE-WES crest (Hd = 0.0508 m) lies on the generated
    chain to 2e-6 m (the table's rounding), and the chain's ends are the face top and the
    tangent point's chute."""
    ref, segment = read_reference()
    hd = 0.0508
    pts = curves.wes_points([0.0, 0.0], hd, math.radians(60), ref[-1, 1])
    a, b = pts[:-1], pts[1:]
    d, _ = shapes.distance_to_segments(ref, a, b)
    print(f"\nWES crest: largest distance of the {len(ref)} reference points to the "
          f"generated surface {d.max():.2e} m")
    assert d.max() < 2e-6
    np.testing.assert_allclose(pts[0], ref[0], atol=2e-6)           # top of the face
    np.testing.assert_allclose(pts[-1], ref[-1], atol=2e-6)         # the chute's end
    assert curves.wes_tangent_x(hd, math.radians(60)) / hd == pytest.approx(2.09167, abs=2e-5)


def test_read_curve_skips_comments_and_header(tmp_path):
    f = tmp_path / "c.csv"
    f.write_text("# a profile\nx,y\n0,0\n0.1,0.05\n0.2,0.1\n")
    np.testing.assert_allclose(curves.read_curve(f), [[0, 0], [0.1, 0.05], [0.2, 0.1]])
    f.write_text("x,y\n0,0\n0.1,abc\n")
    with pytest.raises(ValueError, match="line 3"):
        curves.read_curve(f)


def tank_case(walls, fluid, l0=0.01, **extra):
    raw = {"name": "curved", "domain": {"lower": [-0.1, -0.1], "upper": [0.8, 0.8]},
           "particles": {"l0": l0}, "fluid": fluid, "walls": walls, "time": {"end": 0.1}}
    raw.update(extra)
    return from_dict(raw)


U_WALL = {"type": "path", "start": [0.0, 0.6],
          "path": [{"line": [0.0, 0.3]}, {"arc": {"centre": [0.3, 0.3], "sweep": 180}},
                   {"line": [0.6, 0.6]}]}
U_FLUID = [{"lower": [0.0, 0.0], "upper": [0.6, 0.45], "fit_walls": True}]


def test_u_tank_row_is_evenly_spaced_round_the_arc():
    """The whole U (side, arc, side: tangent joints, no corner) is one run: consecutive
    wall particles l0 apart to 1e-4 l0, the arc's row l0/2 behind its surface, every
    fluid particle at least l0/2 inside the water."""
    case = tank_case([U_WALL], U_FLUID)
    x, kind, _ = geometry.generate(case)
    xw = x[kind == WALL]
    gaps = np.linalg.norm(np.diff(xw, axis=0), axis=1)
    assert np.abs(gaps / 0.01 - 1).max() < 1e-4
    low = xw[:, 1] < 0.3
    np.testing.assert_allclose(np.linalg.norm(xw[low] - 0.3, axis=1), 0.305, atol=CHORD)
    xf = x[kind == FLUID]
    r = np.linalg.norm(xf - 0.3, axis=1)
    assert (r[xf[:, 1] < 0.3] <= 0.295 + 1e-9).all()
    assert (xf[:, 0] >= 0.005 - 1e-12).all() and (xf[:, 0] <= 0.595 + 1e-12).all()


def test_arc_wall_type_is_the_same_circle():
    a = tank_case([{"type": "arc", "centre": [0.3, 0.3], "radius": 0.3,
                    "angles": [180, 360]}],
                  [{"lower": [0.0, 0.0], "upper": [0.6, 0.25], "fit_walls": True}])
    x, kind, _ = geometry.generate(a)
    xw = x[kind == WALL]
    np.testing.assert_allclose(np.linalg.norm(xw - 0.3, axis=1), 0.305, atol=CHORD)
    assert len(xw) == int(np.floor(math.pi * 0.305 / 0.01 + 1e-6)) + 1


def test_polyline_arc_of_short_segments_is_spaced_by_arc_length():
    """A 40-segment polyline arc at 10 mm (segments 0.6 l0 long, 4.5 degree turns) gets
    particles l0 apart along it, not one per vertex."""
    ang = np.radians(np.linspace(180, 360, 41))
    pts = np.column_stack([0.3 + 0.3 * np.cos(ang), 0.3 + 0.3 * np.sin(ang)])
    case = tank_case([{"type": "polyline", "points": pts.tolist()}],
                     [{"lower": [0.0, 0.0], "upper": [0.6, 0.25], "fit_walls": True}])
    x, kind, _ = geometry.generate(case)
    gaps = np.linalg.norm(np.diff(x[kind == WALL], axis=0), axis=1)
    assert gaps.min() > 0.0099 and gaps.max() < 0.01001


def test_csv_curve_is_read_relative_to_the_case_file(tmp_path):
    ang = np.radians(np.linspace(180, 360, 200))
    np.savetxt(tmp_path / "floor.csv", np.column_stack([0.3 + 0.3 * np.cos(ang),
                                                        0.3 + 0.3 * np.sin(ang)]),
               delimiter=",", header="x,y", comments="")
    import yaml
    raw = {"name": "csv", "domain": {"lower": [-0.1, -0.1], "upper": [0.8, 0.8]},
           "particles": {"l0": 0.01}, "fluid": U_FLUID, "time": {"end": 0.1},
           "walls": [{"type": "path", "start": [0.0, 0.6],
                      "path": [{"csv": {"file": "floor.csv"}}, {"line": [0.6, 0.6]}]}]}
    (tmp_path / "case.yaml").write_text(yaml.safe_dump(raw))
    from pmps.case import load
    case = load(tmp_path / "case.yaml")
    assert case.walls[0].path[0]["csv"]["file"] == str(tmp_path / "floor.csv")
    x, kind, _ = geometry.generate(case)
    xw = x[kind == WALL]
    low = xw[:, 1] < 0.29
    np.testing.assert_allclose(np.linalg.norm(xw[low] - 0.3, axis=1), 0.305, atol=2e-5)
    raw["walls"][0]["path"][0]["csv"]["file"] = "missing.csv"
    (tmp_path / "case.yaml").write_text(yaml.safe_dump(raw))
    with pytest.raises(CaseError, match=r"walls\[0\]\.path\[0\]\.csv\.file"):
        load(tmp_path / "case.yaml")


@pytest.mark.parametrize("walls, message", [
    # a figure eight: the profile crosses itself
    ([{"type": "polyline", "points": [[0, 0], [0.6, 0.4], [0.6, 0.0], [0.0, 0.4]]}],
     "crosses itself"),
    # an arc of radius 5 mm at l0 = 10 mm
    ([{"type": "path", "start": [0.0, 0.3],
       "path": [{"line": [0.2, 0.3]}, {"arc": {"centre": [0.2, 0.295], "sweep": -90}},
                {"line": [0.205, 0.0]}]}], "tighter than l0"),
    ([{"type": "arc", "centre": [0.3, 0.3], "radius": 0.3, "angles": [10, 10]}],
     r"walls\[0\]\.angles"),
    ([{"type": "path", "start": [0, 0], "path": [{"arc": {"centre": [0.3, 0.3]}}]}],
     r"walls\[0\]\.path\[0\]\.arc"),
    ([{"type": "path", "start": [0, 0], "path": [{"spline": [1, 2]}]}], "unknown piece"),
    ([{"type": "path", "start": [0, 0], "path": [{"wes_crest": {"apex": [0.3, 0.2]}}]}],
     r"design_head: missing"),
    ([{"type": "arc", "centre": [0.3, 0.3], "radius": 0.3, "angles": [180, 360],
       "points": [[0, 0], [1, 1]]}], r"walls\[0\]\.points: not used by type arc"),
])
def test_bad_curves_are_case_errors(walls, message):
    with pytest.raises(CaseError, match=message):
        case = tank_case(walls, [{"lower": [0.25, 0.1], "upper": [0.35, 0.2]}])
        geometry.generate(case)


def test_fluid_shapes_and_fit_walls():
    """A polygon and an ellipse keep the lattice points inside them; a block over a closed
    obstacle is refused unless fit_walls, which leaves the obstacle (and l0/2 round it)
    dry."""
    tri = tank_case([], [{"type": "polygon", "points": [[0, 0], [0.4, 0], [0, 0.4]]}])
    x, kind, _ = geometry.generate(tri)
    assert (x.sum(axis=1) < 0.4 - 1e-9).all() and len(x) == 39 * 40 // 2
    ell = tank_case([], [{"type": "ellipse", "centre": [0.3, 0.3], "radii": [0.2, 0.1]}])
    x, _, _ = geometry.generate(ell)
    assert ((((x - 0.3) / [0.2, 0.1]) ** 2).sum(axis=1) <= 1).all()
    assert len(x) == pytest.approx(math.pi * 0.2 * 0.1 / 1e-4, rel=0.03)
    box = [{"type": "rectangle", "lower": [0, 0], "upper": [0.6, 0.6], "open_top": True}]
    obstacle = {"type": "polyline", "fluid_side": "right",
                "points": [[0.2, 0.2], [0.4, 0.2], [0.4, 0.3], [0.2, 0.3], [0.2, 0.2]]}
    water = {"lower": [0, 0], "upper": [0.6, 0.4]}
    with pytest.raises(CaseError, match=r"fit_walls"):
        geometry.generate(tank_case(box + [obstacle], [water]))
    x, kind, _ = geometry.generate(tank_case(box + [obstacle], [dict(water, fit_walls=True)]))
    xf = x[kind == FLUID]
    inside = ((xf > [0.195, 0.195]) & (xf < [0.405, 0.305])).all(axis=1)
    assert not inside.any()
    assert len(xf) == 60 * 40 - 20 * 10          # the 20 x 10 cells inside the block
