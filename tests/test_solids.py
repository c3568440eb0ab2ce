"""Walls that touch form one solid (pmps.boundaries.solids, issue 16) and the wall loads
(the force monitor), on cases/block_tank.yaml: a closed block 0.1 x 0.1 m standing on the
floor of the 0.6 m still tank, l0 = 10 mm.

Without the union, the block's base row and the floor's row under it stay: buried in solid,
more than 2 l0 from any fluid.  With it, every wall particle has fluid within sqrt(2) l0 (a
row l0, a concave corner's particle l0 sqrt 2), and the wall particles around the fluid
particle at the block's foot are the mirror image of those at the tank's own corner.
"""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from helpers import ROOT, SerialDist
from pmps import geometry
from pmps.boundaries.shapes import wall_polyline
from pmps.boundaries.solids import covered, surface_shares
from pmps.case import load
from pmps.monitors import monitor_values
from pmps.particles import DUMMY, FLUID, WALL, Particles

L0 = 0.01
RHO_G = 1000.0 * 9.81
CASE = ROOT / "cases" / "block_tank.yaml"


def block_tank(*over):
    return load(CASE, ["output.progress=0", *over])


def gen(case):
    x, kind, wall = geometry.generate(case)[:3]
    return x, kind, wall


def fluid_distance(x, kind):
    """Distance of each wall particle under the water (0.3 m) to the nearest fluid one."""
    w = (kind == WALL) & (x[:, 1] < 0.3)
    return cKDTree(x[kind == FLUID]).query(x[w])[0], x[w]


@pytest.mark.parametrize("preset, open_top", [("improved", True), ("original", True),
                                              ("improved", False)])
def test_no_wall_particle_is_buried_where_the_block_stands(preset, open_top):
    """On an open tank's floor (an open wall) or a closed box's (a closed container)."""
    x, kind, wall = gen(block_tank(f"scheme.preset={preset}", f"walls.0.open_top={open_top}"))
    d, w = fluid_distance(x, kind)
    assert d.max() <= np.sqrt(2) * L0 * (1 + 1e-9), w[np.argmax(d)]
    w = x[kind == WALL]
    under = (w[:, 0] > 0.26) & (w[:, 0] < 0.34) & (np.abs(w[:, 1]) < 0.01)
    assert not under.any()                     # no base row, no floor row under the block
    # the rows where the two surfaces meet stay: the floor's row up to the foot, the
    # block's side row down to its base corner
    for p in ([0.245, -0.005], [0.255, -0.005], [0.255, 0.005], [0.345, -0.005],
              [0.345, 0.005]):
        assert np.linalg.norm(w - p, axis=1).min() < 1e-9, p
    if preset == "original":
        # with dummy rows the buried wall particles stay as dummies (solid, out of the PPE)
        dm = x[kind == DUMMY]
        assert np.linalg.norm(dm - [0.295, 0.005], axis=1).min() < 1e-9
        assert np.linalg.norm(dm - [0.295, -0.005], axis=1).min() < 1e-9


def test_the_block_foot_is_the_mirror_of_the_tank_corner():
    x, kind, _ = gen(block_tank())
    w = x[kind == WALL]
    r = 3.1 * L0

    def around(p, mirror):
        d = w - p
        d = d[np.linalg.norm(d, axis=1) < r]
        d[:, 0] *= mirror
        return sorted(map(tuple, np.round(d / L0, 6)))

    assert around([0.005, 0.005], 1) == around([0.245, 0.005], -1)
    assert around([0.595, 0.005], 1) == around([0.355, 0.005], -1)


def test_a_block_sunk_into_the_floor_leaves_no_particle_in_the_floor():
    case = block_tank("walls.1.points=[[0.25,-0.03],[0.35,-0.03],[0.35,0.1],[0.25,0.1],"
                      "[0.25,-0.03]]")
    x, kind, wall = gen(case)
    d, w = fluid_distance(x, kind)
    assert d.max() <= np.sqrt(2) * L0 * (1 + 1e-9), w[np.argmax(d)]
    block = x[(kind == WALL) & (wall == 1)]
    assert block[:, 1].min() > -L0 / 2         # none of its row left in the floor


def test_walls_apart_are_untouched():
    """A block clear of the floor keeps every particle of both rows."""
    case = block_tank("walls.1.points=[[0.25,0.05],[0.35,0.05],[0.35,0.15],[0.25,0.15],"
                      "[0.25,0.05]]")
    x, kind, wall = gen(case)
    lines = [wall_polyline(w) for w in case.walls]
    solid = kind == WALL
    assert not covered(x[solid], wall[solid], lines, L0).any()
    assert (wall[solid] == 1).sum() == 36



def test_force_monitors_sum_hydrostatic_wall_pressure():
    """Hydrostatic pressure rho g (H - y) put on the wall particles (H = 0.3 m): the left
    wall's load is rho g H^2 / 2, its moment about its foot rho g H^3 / 6 (to the midpoint
    rule), the floor's the pressure at its row times the 0.5 m it shows, the block's the
    pressure at its top row times its 0.1 m top, with no net sideways load."""
    case = block_tank()
    x, kind, wall = gen(case)
    p = np.where(kind == WALL, RHO_G * np.maximum(0.3 - x[:, 1], 0.0), 0.0)
    parts = Particles(x, np.zeros_like(x), p, kind, np.arange(len(p)), wall=wall)
    got = dict(zip([m.name for m in case.monitors],
                   monitor_values(case, parts, None, 1.0, SerialDist())))
    assert got["left_Fx"] == pytest.approx(-RHO_G * 0.3 ** 2 / 2, rel=1e-9)
    assert got["left_M0"] == pytest.approx(RHO_G * 0.3 ** 3 / 6, rel=1e-3)
    assert got["floor_Fy"] == pytest.approx(-RHO_G * 0.305 * 0.5, rel=1e-9)
    assert got["block_Fy"] == pytest.approx(-RHO_G * 0.205 * 0.1, rel=1e-9)
    assert got["block_Fx"] == pytest.approx(0.0, abs=1e-9)
    # about the block's left foot: the top's load acts 0.05 m to its right
    assert got["block_M"] == pytest.approx(-RHO_G * 0.205 * 0.1 * 0.05, rel=1e-9)


def test_surface_shares_add_up_to_the_uncovered_surface():
    case = block_tank()
    x, kind, wall = gen(case)
    lines = [wall_polyline(w) for w in case.walls]
    m = kind == WALL
    A, _ = surface_shares(lines, L0, x[m], wall[m])
    tank, block = A[wall[m] == 0].sum(axis=0), A[wall[m] == 1].sum(axis=0)
    # the tank: its two sides cancel, its floor shows 0.5 m (0.1 m under the block)
    assert tank == pytest.approx([0.0, -0.5], abs=1e-12)
    # the block: its sides cancel, its top 0.1 m (the base is on the floor)
    assert block == pytest.approx([0.0, -0.1], abs=1e-12)
    # a straight row: each particle stands for l0
    side = m.copy()
    side[m] = (wall[m] == 0) & (x[m][:, 0] < 0) & (x[m][:, 1] > 0) & (x[m][:, 1] < 0.39)
    assert np.abs(A[side[m]][:, 0]) == pytest.approx(np.full(side.sum(), L0), rel=1e-9)


@pytest.mark.parametrize("monitor, message", [
    ({"name": "F", "type": "force", "wall": 2}, "monitors[0].wall: expected the index of a wall"),
    ({"name": "F", "type": "force"}, "monitors[0].wall: missing"),
    ({"name": "F", "type": "extent", "moment": [0, 0]}, "monitors[0].moment: not used by"),
    ({"name": "F", "type": "force", "wall": 0, "box": [[0, 0], [0, 1]]},
     "monitors[0].box: expected two points"),
    ({"name": "F", "type": "flux", "line": [[0, 0], [0, 1]], "wall": 0},
     "monitors[0].wall: not used by type flux"),
])
def test_force_monitor_keys(monitor, message):
    from pmps.case import CaseError
    with pytest.raises(CaseError, match=message.replace("[", r"\[").replace("]", r"\]")):
        block_tank(f"monitors=[{monitor}]")
