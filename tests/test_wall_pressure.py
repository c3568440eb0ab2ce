"""scheme.wall_pressure = extrapolated and dynamic: the Adami et al. (2012) kernel
(pmps.boundaries.wall_pressure.wall_extrapolation) against its twin, on hydrostatics and
with each fluid particle's own pressure gradient."""

import numpy as np
import pytest

from pmps.boundaries.wall_pressure import wall_extrapolation
from test_operators import (KERNELS, RE_LAP, RE_N, nlist, pair_vectors,
                            w_np)


@pytest.mark.parametrize("kernel", KERNELS)
def test_wall_extrapolation_matches_twin_and_is_exact_for_hydrostatics(x2, kernel):
    # Adami et al. (2012), with the fluid's acceleration a_f (dynamic):
    # P_w = sum_f (P_f + rho (g - a_f).(x_w - x_f)) w / sum_f w over the fluid
    rng = np.random.default_rng(13)
    n = len(x2)
    fluid = rng.random(n) > 0.3
    rows = ~fluid
    g = np.array([0.0, -9.81])
    ptr, idx = nlist(x2, n, RE_LAP)
    p = rng.uniform(0.0, 1000.0, n)
    # dynamic: each particle's acceleration, except where it is masked out
    accel = rng.normal(0.0, 3.0, (n, 2))
    use = rng.random(n) > 0.3
    a_used = np.where(use[:, None], accel, 0.0)
    none = (np.zeros((0, 0)), np.zeros(0, dtype=bool))
    for args, a_want in ((none, np.zeros((n, 2))), ((accel, use), a_used)):
        out = wall_extrapolation(x2, p, ptr, idx, n, rows, fluid, RE_N, kernel, 1000.0, g,
                                 *args)
        _, r = pair_vectors(x2)
        for i in range(n):
            nb = fluid & (r[i] < RE_N) & (np.arange(n) != i)
            w = w_np(r[i], RE_N, kernel) * nb
            if not rows[i] or w.sum() == 0:
                assert out[i] == p[i]
                continue
            h = ((x2[i] - x2) * (g - a_want)).sum(axis=1)
            want = (w * (p + 1000.0 * h)).sum() / w.sum()
            assert out[i] == pytest.approx(want, rel=1e-12)
    # a hydrostatic fluid field is carried to the wall rows exactly
    ph = 1000.0 * 9.81 * (0.3 - x2[:, 1])
    out = wall_extrapolation(x2, np.where(fluid, ph, 0.0), ptr, idx, n, rows, fluid,
                             RE_N, kernel, 1000.0, g, *none)
    has = np.array([(fluid & (r[i] < RE_N) & (np.arange(n) != i)).any() for i in range(n)])
    np.testing.assert_allclose(out[rows & has], ph[rows & has], rtol=1e-12)
    # and so is the pressure of water accelerated uniformly by a, grad P = rho (g - a)
    a = np.array([2.0, -1.0])
    pl = 1000.0 * (x2 @ (g - a))
    out = wall_extrapolation(x2, np.where(fluid, pl, 0.0), ptr, idx, n, rows, fluid,
                             RE_N, kernel, 1000.0, g, np.tile(a, (n, 1)), np.ones(n, bool))
    np.testing.assert_allclose(out[rows & has], pl[rows & has], rtol=1e-9, atol=1e-9)


# ---------------------------------------------------------------------------
# scheme.wall_pressure = corners: the concave corners' hydrostatic rows
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kernel", KERNELS)
def test_hydrostatic_rhs_matches_twin_and_balances_the_rows_on_hydrostatics(x2, kernel):
    from pmps import operators
    from pmps.boundaries.wall_pressure import hydrostatic_rhs
    rng = np.random.default_rng(7)
    n = len(x2)
    rows = rng.random(n) > 0.5
    in_lap = rng.random(n) > 0.2          # some neighbours (dummies) not in the Laplacian
    g, rho, coef = np.array([0.0, -9.81]), 1000.0, 0.7
    ptr, idx = nlist(x2, n, RE_LAP)
    _, _, w = operators.densities(x2, ptr, idx, n, RE_N, RE_LAP, kernel)
    b = hydrostatic_rhs(x2, w, ptr, idx, n, rows, in_lap, coef, rho, g)
    _, r = pair_vectors(x2)
    ph = rho * 9.81 * (0.3 - x2[:, 1]) + 123.0      # any constant
    for i in range(n):
        wi = w_np(r[i], RE_LAP, kernel) * in_lap
        wi[i] = 0.0
        if not rows[i]:
            assert b[i] == 0.0
            continue
        want = coef * rho * (wi * ((x2[i] - x2) @ g)).sum()
        assert b[i] == pytest.approx(want, rel=1e-12, abs=1e-9)
        # the row -<lap P>_i = coef sum_j w_ij (P_i - P_j) holds for hydrostatic P
        assert coef * (wi * (ph[i] - ph)).sum() == pytest.approx(b[i], rel=1e-9, abs=1e-6)


@pytest.mark.parametrize("name, want", [
    ("block_tank", [(-0.005, -0.005), (0.255, -0.005), (0.345, -0.005), (0.605, -0.005)]),
    ("hydrostatic", [(-0.005, -0.005), (0.605, -0.005)]),
    ("u_tank", [])])
def test_concave_corner_particles_are_those_that_stand_for_no_surface(name, want):
    from helpers import ROOT
    from pmps import geometry
    from pmps.boundaries.wall_pressure import corner_particles
    from pmps.case import load
    from pmps.particles import WALL
    case = load(ROOT / "cases" / f"{name}.yaml", [])
    x, kind, wall = geometry.generate(case)[:3]
    w = kind == WALL
    got = x[w][corner_particles(case, x[w], wall[w])]
    assert len(got) == len(want)
    for p in want:
        assert np.linalg.norm(got - p, axis=1).min() < 1e-9, p


def test_corners_change_only_the_corner_rows_source(comm):
    """One step of the small improved tank with wall_pressure corners and ppe: the same PPE
    matrix, the same right-hand side except at the tank's two bottom corners' rows, whose
    entries are hydrostatic_rhs's (positive: the corner lies below its neighbours)."""
    from helpers import small_tank
    from pmps.boundaries.wall_pressure import hydrostatic_rhs
    from pmps.case import from_dict
    from pmps.initial import initial_particles
    from pmps.integrator import Stepper
    from pmps.parallel import Distributor
    if comm.size > 1:
        pytest.skip("one rank")
    runs = {}
    for wp in ("corners", "ppe"):
        case = from_dict(small_tank(preset="improved", wall_pressure=wp))
        dist = Distributor(comm, axis=case.parallel.axis)
        s = Stepper(case, dist, initial_particles(case, dist))
        s.step()
        runs[wp] = s
    a, b = runs["corners"].state, runs["ppe"].state
    sa, sb = a.system, b.system
    assert np.array_equal(sa.cols, sb.cols) and np.array_equal(sa.vals, sb.vals)
    x = a.parts.x[sa.rows]
    corner = ((np.abs(x[:, 1] + 0.005) < 1e-9)
              & ((np.abs(x[:, 0] + 0.005) < 1e-9) | (np.abs(x[:, 0] - 0.205) < 1e-9)))
    assert corner.sum() == 2
    assert np.array_equal(sa.rhs[~corner], sb.rhs[~corner])
    assert (sa.rhs[corner] > 0).all() and not np.allclose(sa.rhs[corner], sb.rhs[corner])
    c = runs["corners"].c
    rows = np.zeros(a.n, bool)
    rows[np.flatnonzero(sa.rows)[corner]] = True
    want = hydrostatic_rhs(a.x, a.w_lap, a.wide.ptr, a.wide.idx, a.n, rows, a.in_ppe,
                           c.lap_coef, c.rho, c.gravity)
    np.testing.assert_array_equal(sa.rhs[corner], want[rows])


def test_dynamic_wall_pressure_takes_no_acceleration_from_free_surface_particles():
    """wall_pressure dynamic: every particle's acceleration enters the extrapolation
    except the free-surface particles', whose P is held at 0 (their suction on the wall
    would go unanswered)."""
    from types import SimpleNamespace
    from pmps.boundaries.wall_pressure import DynamicWallPressure
    accel = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    st = SimpleNamespace(parts=SimpleNamespace(accel=accel),
                         surface=np.array([False, True, False]),
                         exchange=lambda *a: a)
    a, used = DynamicWallPressure.accelerations(None, st)
    assert a is accel and used.tolist() == [True, False, True]
