"""pmps.boundaries.segment_grid: the binned wall segments answer exactly as the all-pairs
loops do (nearest segment, first crossing of a path), on a dense curve where ties and
near-ties are common."""
from pathlib import Path

import numpy as np

from pmps.boundaries import reflection
from pmps.boundaries.segment_grid import SegmentGrid
from pmps.boundaries.shapes import distance_to_segments, offset_polyline, wall_polyline
from pmps.case import load

ROOT = Path(__file__).resolve().parents[1]


def spillway():
    return load(ROOT / "cases" / "spillway.yaml")


def test_nearest_is_the_all_pairs_answer_bit_for_bit():
    case = spillway()
    rng = np.random.default_rng(0)
    line = offset_polyline(wall_polyline(case.walls[0]), 0.5 * case.l0)
    a, b = line.segments()
    grid = SegmentGrid(a, b, 2.0 * case.l0, case.domain.lower, case.domain.upper)
    assert grid.shape[0] * grid.shape[1] > 100          # a real grid, not one cell
    lo, hi = np.array(case.domain.lower) - 0.1, np.array(case.domain.upper) + 0.1
    x = np.vstack([lo + rng.random((20000, 2)) * (hi - lo),          # some outside the grid
                   a, b, 0.5 * (a + b),                               # exact ties at vertices
                   a + 1e-4 * rng.standard_normal(a.shape)])
    d0, k0 = distance_to_segments(x, a, b)
    d1, k1 = grid.nearest(x)
    assert (d1 == d0).all() and (k1 == k0).all()
    d, k = SegmentGrid(np.zeros((0, 2)), np.zeros((0, 2)), 0.01).nearest(x[:3])
    assert np.isinf(d).all() and len(k) == 3


def test_reflection_through_the_grid_is_the_all_segments_answer():
    case = spillway()
    walls = reflection.WallSurfaces(case)
    one_cell = SegmentGrid(walls.a, walls.b, 1e3)       # every segment tested, ascending
    assert one_cell.shape == (1, 1)
    rng = np.random.default_rng(1)
    n = 20000
    x0 = walls.a[rng.integers(len(walls.a), size=n)] + 0.7 * case.l0 * rng.standard_normal((n, 2))
    step = case.l0 * rng.standard_normal((n, 2))
    step[-200:] *= 30                                    # long paths: many cells
    x, u = x0 + step, rng.standard_normal((n, 2))
    rows = np.ones(n, bool)
    got_x, got_u = x.copy(), u.copy()
    mirrors = walls.reflect(x0, got_x, got_u, rows)
    walls.grid = one_cell
    want_x, want_u = x.copy(), u.copy()
    assert walls.reflect(x0, want_x, want_u, rows) == mirrors > 1000
    assert (got_x == want_x).all() and (got_u == want_u).all()
