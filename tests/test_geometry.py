"""Initial particles (pmps.geometry.generate): fluid lattice, wall row, dummy rows.

Case coordinates are physical surfaces: fluid sits at cell centres (l0/2 inside the
surface), the wall row l0/2 behind it, dummy rows at further steps of l0.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from pmps.boundaries import shapes
from pmps.boundaries.penetration import WallLines
from pmps.boundaries.reflection import WallSurfaces
from pmps import geometry
from pmps.case import CaseError, from_dict, load
from pmps.particles import DUMMY, FLUID, WALL

ROOT = Path(__file__).resolve().parents[1]
L0 = 0.01


def generate(case):
    out = geometry.generate(case)
    return out[0], out[1]          # (x, kind); later versions may return more


def tank(walls, width=0.2, depth=0.1, fluid=None, domain=None, dummy_rows=None):
    raw = {
        "name": "geo",
        "domain": domain or {"lower": [-0.06, -0.06], "upper": [width + 0.06, depth + 0.2]},
        "particles": {"l0": L0},
        "fluid": fluid or [{"lower": [0.0, 0.0], "upper": [width, depth]}],
        "walls": walls,
        "scheme": {"kernel": "mps", "wall_model": "dummy", "re_lap": 4.0},
        "time": {"end": 0.1},
    }
    if dummy_rows is not None:
        raw["scheme"]["dummy_rows"] = dummy_rows
    return raw


def sorted_particles(x, kind):
    """Rows (x, y, kind) rounded to 1e-9 m and sorted, for set-like comparison."""
    a = np.column_stack([np.round(x, 9), kind])
    return a[np.lexsort(a.T[::-1])]


def spacing_along(x):
    """Distances between consecutive particles of a row, in generation order."""
    return np.linalg.norm(np.diff(x, axis=0), axis=1)


# ---------------------------------------------------------------------------
# The hydrostatic case: 0.6 x 0.3 m of water in an open tank, l0 = 0.01 m, dummy walls.
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def hydro():
    # pinned to the dummy wall model (3 dummy rows), whatever the file's scheme preset
    case = load(ROOT / "cases" / "hydrostatic.yaml", ["scheme.wall_model=dummy"])
    x, kind = generate(case)
    return case, x, kind


def test_hydrostatic_fluid_lattice(hydro):
    case, x, kind = hydro
    assert case.l0 == L0
    xf = x[kind == FLUID]
    assert len(xf) == 1800                             # 60 columns x 30 rows
    cols = np.unique(np.round(xf[:, 0], 9))
    rows = np.unique(np.round(xf[:, 1], 9))
    np.testing.assert_allclose(cols, 0.005 + 0.01 * np.arange(60), atol=1e-12)
    np.testing.assert_allclose(rows, 0.005 + 0.01 * np.arange(30), atol=1e-12)
    # every (column, row) pair once
    assert len(np.unique(np.round(xf, 9), axis=0)) == 1800
    # every fluid particle inside the tank (surfaces x = 0, x = 0.6, y = 0; water to 0.3)
    assert (xf[:, 0] > 0).all() and (xf[:, 0] < 0.6).all()
    assert (xf[:, 1] > 0).all() and (xf[:, 1] < 0.3).all()
    # the outer fluid rows are l0/2 from the wall surfaces
    assert xf[:, 0].min() == pytest.approx(0.5 * L0, abs=1e-12)
    assert 0.6 - xf[:, 0].max() == pytest.approx(0.5 * L0, abs=1e-12)
    assert xf[:, 1].min() == pytest.approx(0.5 * L0, abs=1e-12)
    # fluid first, then walls, then dummies
    assert (np.diff(kind) >= 0).all()


def _offset(x, width=0.6):
    """How far outside the open tank [0, width] x [0, inf) a point is (per side, max)."""
    return np.maximum.reduce([-x[:, 0], -x[:, 1], x[:, 0] - width])


def test_hydrostatic_wall_and_dummy_rows(hydro):
    case, x, kind = hydro
    assert case.scheme.dummy_rows == 3
    xw, xd = x[kind == WALL], x[kind == DUMMY]
    # the wall row l0/2 behind the surface, everywhere (corners included)
    np.testing.assert_allclose(_offset(xw), 0.5 * L0, atol=1e-12)
    # dummies at 1.5, 2.5, 3.5 l0, each row present
    off = _offset(xd) / L0
    levels = np.round(off - 0.5).astype(int)
    np.testing.assert_allclose(off, levels + 0.5, atol=1e-9)
    assert set(levels.tolist()) == {1, 2, 3}
    # each row is one unbroken chain up the left wall, along the floor, up the right
    # wall towards the top of the tank (y = 0.4): on the side walls in exact steps of l0
    # from the corner (so the rows stay on the fluid lattice), spacing within 5% of l0
    for k, xs in [(0, xw)] + [(m, xd[levels == m]) for m in (1, 2, 3)]:
        s = (k + 0.5) * L0
        gaps = spacing_along(xs)
        assert gaps.min() > 0.95 * L0 and gaps.max() < 1.05 * L0, (k, gaps.min(), gaps.max())
        top = -s + np.floor((0.4 + s) / L0 + 1e-6) * L0     # last whole step of l0 below 0.4
        assert xs[:, 1].max() == pytest.approx(top, abs=1e-12)
        assert xs[:, 1].min() == pytest.approx(-s, abs=1e-12)
        assert xs[:, 0].min() == pytest.approx(-s, abs=1e-12)
        assert xs[:, 0].max() == pytest.approx(0.6 + s, abs=1e-12)
        length = 2 * (0.4 + s) + 0.6 + 2 * s         # path length of the row
        assert abs(len(xs) - (length / L0 + 1)) <= 2


def test_hydrostatic_spacing(hydro):
    _, x, kind = hydro
    d, _ = cKDTree(x).query(x, k=2)
    assert d[:, 1].min() > 0.9 * L0                  # no two particles closer than 0.9 l0
    # the first fluid row is l0 from the wall row (l0/2 in front + l0/2 behind the surface)
    xf, xw = x[kind == FLUID], x[kind == WALL]
    dfw, _ = cKDTree(xw).query(xf)
    assert dfw.min() == pytest.approx(L0, rel=1e-9)
    # all particles inside the domain
    assert (x >= np.array([-0.06, -0.06])).all() and (x <= np.array([0.66, 0.5])).all()


# ---------------------------------------------------------------------------
# Polylines against rectangles
# ---------------------------------------------------------------------------
OPEN_RECT = [{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.2, 0.15], "open_top": True}]
OPEN_LINE = [[0.0, 0.15], [0.0, 0.0], [0.2, 0.0], [0.2, 0.15]]   # fluid on the left of travel
CLOSED_RECT = [{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.2, 0.15]}]
CLOSED_LINE = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.15], [0.0, 0.15], [0.0, 0.0]]   # anticlockwise


@pytest.mark.parametrize("rect,line", [(OPEN_RECT, OPEN_LINE), (CLOSED_RECT, CLOSED_LINE)],
                         ids=["open", "closed"])
def test_polyline_left_and_right_equal_rectangle(rect, line):
    want = sorted_particles(*generate(from_dict(tank(rect))))
    left = tank([{"type": "polyline", "points": line, "fluid_side": "left"}])
    right = tank([{"type": "polyline", "points": line[::-1], "fluid_side": "right"}])
    for raw in (left, right):
        got = sorted_particles(*generate(from_dict(raw)))
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, atol=1e-9)
    # and the particles are really there: 20 x 10 fluid, walls, dummies
    assert np.bincount(want[:, 2].astype(int)).tolist()[0] == 200
    assert (want[:, 2] == WALL).sum() > 0 and (want[:, 2] == DUMMY).sum() > 0


def test_polyline_with_fluid_on_the_wrong_side():
    raw = tank([{"type": "polyline", "points": OPEN_LINE, "fluid_side": "right"}])
    with pytest.raises(CaseError, match=r"walls\[0\]"):
        generate(from_dict(raw))


def test_closed_rectangle_adds_the_lid():
    xo, ko = generate(from_dict(tank(OPEN_RECT)))
    xc, kc = generate(from_dict(tank(CLOSED_RECT)))
    lid = xc[(kc == WALL) & np.isclose(xc[:, 1], 0.15 + 0.5 * L0)]
    assert len(lid) >= 20                               # a wall row along the lid
    assert (kc == WALL).sum() > (ko == WALL).sum()
    assert ((ko == WALL) & (xo[:, 1] > 0.15)).sum() == 0


@pytest.mark.parametrize("side", ["left", "right"])
def test_closed_polyline_obstacle(side):
    """A closed polyline with the fluid outside (an obstacle, here just above the water) is
    accepted, its wall row lies inside it, and the wall-line check calls its inside dry;
    the same block travelled the other way (fluid inside) is a container the water is not
    in."""
    block = [[0.08, 0.11], [0.08, 0.14], [0.12, 0.14], [0.12, 0.11], [0.08, 0.11]]  # clockwise
    pts = block if side == "left" else block[::-1]
    walls = [OPEN_RECT[0], {"type": "polyline", "points": pts, "fluid_side": side}]
    # the wall row only: 3 dummy rows would need a block 7 l0 across (next test)
    case = from_dict(tank(walls, dummy_rows=0))
    x, kind = generate(case)
    inner = (x[:, 0] > 0.08) & (x[:, 0] < 0.12) & (x[:, 1] > 0.11) & (x[:, 1] < 0.14)
    assert (kind[inner] == WALL).sum() >= 6 and ((kind == FLUID) & inner).sum() == 0
    lines = WallLines(case)
    assert lines.behind(np.array([[0.10, 0.125], [0.10, 0.10], [0.05, 0.125]])).tolist() == \
        [True, False, False]
    other = "right" if side == "left" else "left"
    walls[1] = {"type": "polyline", "points": pts, "fluid_side": other}
    with pytest.raises(CaseError, match=r"fluid\[0\]: lies behind walls\[1\]"):
        generate(from_dict(tank(walls, dummy_rows=0)))


@pytest.mark.parametrize("width, dummy_rows, message", [
    (0.008, 0, r"walls\[1\]: too thin near .*wall particle row lies 0.005 m .*refine particles.l0"),
    (0.04, 3, r"walls\[1\]: too thin near .*dummy rows reach .*scheme.dummy_rows"),
])
def test_obstacle_too_thin_for_its_particle_rows(width, dummy_rows, message):
    """Rows of particles l0/2 (and for dummies further) inside a closed obstacle turn
    inside out when it is thinner than twice their depth: the inward offset of the 0.03 m
    block by 3.5 l0 reaches past its top and bottom into the water.  An error, not a
    silently inverted row."""
    x0 = 0.08
    block = [[x0, 0.11], [x0, 0.14], [x0 + width, 0.14], [x0 + width, 0.11], [x0, 0.11]]
    walls = [OPEN_RECT[0], {"type": "polyline", "points": block}]
    with pytest.raises(CaseError, match=message):
        generate(from_dict(tank(walls, dummy_rows=dummy_rows)))


# ---------------------------------------------------------------------------
# A 45-degree slope
# ---------------------------------------------------------------------------
def test_sloped_polyline_wall_spacing():
    # left wall, floor, then a 45-degree slope from (0.2, 0) up to (0.5, 0.3)
    pts = [[0.0, 0.3], [0.0, 0.0], [0.2, 0.0], [0.5, 0.3]]
    raw = tank([{"type": "polyline", "points": pts}], fluid=[{"lower": [0, 0], "upper": [0.2, 0.1]}],
               domain={"lower": [-0.06, -0.06], "upper": [0.56, 0.36]})
    case = from_dict(raw)
    x, kind = generate(case)
    assert (kind == FLUID).sum() == 200
    xw = x[kind == WALL]
    gaps = spacing_along(xw)                       # one chain, in order along the wall
    assert gaps.min() > 0.9 * L0 and gaps.max() < 1.1 * L0, (gaps.min(), gaps.max())
    # the row follows the slope l0/2 behind it: x - y = 0.2 + (l0/2) sqrt2 on the slope part
    slope = xw[(xw[:, 1] > 0.02) & (xw[:, 0] > 0.2)]
    # 0.3 sqrt2 m / l0 = 42 steps of l0 from the joint, less those within 0.02 m of the floor
    assert len(slope) >= 38
    np.testing.assert_allclose(slope[:, 0] - slope[:, 1], 0.2 + 0.5 * L0 * np.sqrt(2), atol=1e-9)
    # nothing closer than 0.9 l0, dummies included, and no particle of any kind on the wet side
    d, _ = cKDTree(x).query(x, k=2)
    assert d[:, 1].min() > 0.9 * L0
    line = shapes.wall_polyline(case.walls[0])
    dist, _ = shapes.distance_to_segments(x[kind != FLUID], *line.segments())
    assert dist.min() >= 0.5 * L0 * (1 - 1e-9)


def _fluid_density_ratio(raw):
    """n/n0 (mps kernel, re_n = 2.1 l0) of every fluid particle at t = 0, and x."""
    from pmps import kernels, neighbours, operators
    x, kind = generate(from_dict(raw))
    re = 2.1 * L0
    ptr, idx = neighbours.neighbour_lists(x, len(x), re, x.min(axis=0))
    n = operators.number_density(x, ptr, idx, len(x), re, kernels.MPS)
    n0, _, _ = kernels.lattice_constants(2, L0, re, 4.0 * L0, kernels.MPS)
    f = kind == FLUID
    return x[f], n[f] / n0


def test_closed_box_walls_complete_the_lattice():
    # fluid filling a closed box sees a full lattice neighbourhood everywhere (wall and
    # dummy rows continue the fluid lattice), so n = n0 for every fluid particle
    raw = tank([{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.2, 0.1]}])
    xf, ratio = _fluid_density_ratio(raw)
    np.testing.assert_allclose(ratio, 1.0, atol=1e-9)


def test_open_tank_floor_row_has_full_density():
    xf, ratio = _fluid_density_ratio(tank(OPEN_RECT))
    floor = (xf[:, 1] < L0) & (xf[:, 0] > 3 * L0) & (xf[:, 0] < 0.2 - 3 * L0)
    assert floor.sum() == 14
    np.testing.assert_allclose(ratio[floor], 1.0, atol=1e-9)


# Regression: side walls of open tanks used to be spread over round(L/l0) intervals,
# off the fluid lattice (n/n0 = 0.993-1.010 beside them); now they step by exactly l0.
def test_open_tank_side_column_has_full_density():
    xf, ratio = _fluid_density_ratio(tank(OPEN_RECT))
    side = (xf[:, 0] < L0) & (xf[:, 1] > 3 * L0) & (xf[:, 1] < 0.1 - 3 * L0)
    assert side.sum() == 4
    np.testing.assert_allclose(ratio[side], 1.0, atol=1e-9)


# ---------------------------------------------------------------------------
# The domain
# ---------------------------------------------------------------------------
def test_domain_too_tight_for_dummy_rows():
    dom = {"lower": [-0.02, -0.02], "upper": [0.22, 0.3]}
    # 3 dummy rows reach 3.5 l0 = 0.035 m behind the wall: outside
    with pytest.raises(CaseError, match=r"^domain: a dummy particle"):
        generate(from_dict(tank(OPEN_RECT, domain=dom)))
    # one dummy row reaches 0.015 m: fits
    x, kind = generate(from_dict(tank(OPEN_RECT, domain=dom, dummy_rows=1)))
    assert x[:, 0].min() == pytest.approx(-0.015, abs=1e-12)
    assert (kind == DUMMY).sum() > 0


def test_domain_too_tight_for_the_wall_row():
    dom = {"lower": [-0.004, -0.004], "upper": [0.204, 0.3]}
    with pytest.raises(CaseError, match=r"^domain: a wall particle"):
        generate(from_dict(tank(OPEN_RECT, domain=dom, dummy_rows=0)))


def test_fluid_outside_domain_is_a_case_error():
    raw = tank(OPEN_RECT, fluid=[{"lower": [0.0, 0.0], "upper": [0.2, 0.5]}])
    with pytest.raises(CaseError, match=r"^fluid\[0\]"):
        from_dict(raw)


def test_fluid_blocks_overlapping_each_other():
    raw = tank(OPEN_RECT, fluid=[{"lower": [0.0, 0.0], "upper": [0.1, 0.1]},
                                 {"lower": [0.05, 0.0], "upper": [0.2, 0.1]}])
    with pytest.raises(CaseError, match=r"^fluid\[1\]: overlaps another fluid block"):
        generate(from_dict(raw))
    # touching blocks are fine and give the same lattice as one block
    two = tank(OPEN_RECT, fluid=[{"lower": [0.0, 0.0], "upper": [0.1, 0.1]},
                                 {"lower": [0.1, 0.0], "upper": [0.2, 0.1]}])
    np.testing.assert_allclose(sorted_particles(*generate(from_dict(two))),
                               sorted_particles(*generate(from_dict(tank(OPEN_RECT)))), atol=1e-9)


def test_fluid_block_not_a_whole_number_of_l0_is_filled_from_its_lower_corner():
    # 0.095 m = 9.5 l0: floor(9.5) = 9 rows from the floor, none past the upper face
    raw = tank(OPEN_RECT, fluid=[{"lower": [0.0, 0.0], "upper": [0.2, 0.095]}])
    x, kind = generate(from_dict(raw))
    y = np.unique(np.round(x[kind == FLUID][:, 1], 9))
    np.testing.assert_allclose(y, (np.arange(9) + 0.5) * L0, atol=1e-9)
    # a block thinner than l0 holds nothing: that is an error
    thin = tank(OPEN_RECT, fluid=[{"lower": [0.0, 0.0], "upper": [0.2, 0.005]}])
    with pytest.raises(CaseError, match=r"^fluid\[0\]: block side"):
        generate(from_dict(thin))


def test_distance_to_segments_matches_brute_force():
    """The numba kernel against a dense numpy twin: sampled points along each segment."""
    rng = np.random.default_rng(3)
    a = rng.uniform(-1, 1, (4, 2))
    b = rng.uniform(-1, 1, (4, 2))
    x = rng.uniform(-1.5, 1.5, (300, 2))
    d, k = shapes.distance_to_segments(x, a, b)
    s = np.linspace(0.0, 1.0, 20001)
    pts = a[:, None, :] + s[None, :, None] * (b - a)[:, None, :]          # (4, 20001, 2)
    dd = np.linalg.norm(x[:, None, None, :] - pts[None], axis=-1).min(axis=2)  # (300, 4)
    np.testing.assert_allclose(d, dd.min(axis=1), atol=1e-4)
    np.testing.assert_array_equal(k, dd.argmin(axis=1))


# ---------------------------------------------------------------------------
# WallSurfaces.reflect (scheme.wall_reflection)
# ---------------------------------------------------------------------------
def test_reflect_puts_crossed_particles_back_and_leaves_the_rest():
    # open tank: left wall x = 0 (top y = 0.2), floor y = 0, right wall x = 0.2
    case = from_dict(tank([{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.2, 0.2],
                            "open_top": True}]))
    walls = WallSurfaces(case)
    x0 = np.array([[0.10, 0.001],    # crosses the floor, ends 0.2 l0 behind it: put back
                   [0.10, 0.004],    # crosses it by 1.4 l0 in one step: put back too
                   [0.002, 0.199],   # over the left wall's free top end: spilling, left alone
                   [0.05, 0.05],     # in the water
                   [0.199, 0.05],    # 0.3 l0 behind the right wall, already moving back in
                   [0.002, 0.001],   # through the bottom-left corner: both walls
                   [0.10, 0.001],    # not a row (wall particle): left alone
                   [-0.003, 0.1]])   # outside the tank (spilled), moving on: left alone
    x = np.array([[0.10, -0.002], [0.10, -0.010], [-0.001, 0.203], [0.05, 0.04],
                  [0.203, 0.05], [-0.002, -0.002], [0.10, -0.002], [-0.004, 0.09]])
    u = np.array([[0.3, -1.0], [0.0, -1.0], [-1.0, 0.0], [0.0, -1.0], [-0.5, 0.2],
                  [-1.0, -1.0], [0.0, -1.0], [-0.1, -1.0]])
    rows = np.array([True] * 6 + [False, True])
    x1, u1 = x.copy(), u.copy()
    n = walls.reflect(x0, x1, u1, rows)
    assert n == 5                                 # the corner path is mirrored twice
    np.testing.assert_allclose(x1[0], [0.10, 0.002], atol=1e-15)
    np.testing.assert_allclose(u1[0], [0.3, 0.0], atol=1e-15)       # into-wall part removed
    np.testing.assert_allclose(x1[1], [0.10, 0.010], atol=1e-15)
    np.testing.assert_allclose(x1[4], [0.197, 0.05], atol=1e-15)
    np.testing.assert_allclose(u1[4], [-0.5, 0.2], atol=1e-15)      # already moving away: kept
    np.testing.assert_allclose(x1[5], [0.002, 0.002], atol=1e-15)
    np.testing.assert_allclose(u1[5], [0.0, 0.0], atol=1e-15)
    for i in (2, 3, 6, 7):
        assert (x1[i] == x[i]).all() and (u1[i] == u[i]).all()


def test_reflect_around_a_closed_obstacle():
    # a square block [0.08, 0.12]^2 in the water, fluid outside (polyline, fluid on the left
    # when travelling clockwise)
    block = {"type": "polyline", "points": [[0.08, 0.08], [0.08, 0.12], [0.12, 0.12],
                                            [0.12, 0.08], [0.08, 0.08]]}
    raw = tank([{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.2, 0.2],
                 "open_top": True}, block],
               fluid=[{"lower": [0.0, 0.0], "upper": [0.2, 0.06]}])
    walls = WallSurfaces(from_dict(raw))
    x0 = np.array([[0.1, 0.124], [0.1, 0.121], [0.1, 0.1]])
    x = np.array([[0.1, 0.122], [0.1, 0.118], [0.1, 0.099]])   # stays out, goes in, inside
    u = np.array([[0.0, -1.0], [0.0, -1.0], [0.0, -1.0]])
    n = walls.reflect(x0, x, u, np.ones(3, bool))
    assert n == 1
    np.testing.assert_allclose(x[1], [0.1, 0.122], atol=1e-15)
    np.testing.assert_allclose(u[1], [0.0, 0.0], atol=1e-15)
    assert (x[0] == [0.1, 0.122]).all() and (x[2] == [0.1, 0.099]).all()
