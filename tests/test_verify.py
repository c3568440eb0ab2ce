"""Verification against exact solutions (cases/verify): the exact solutions against the
shipped tables, the features they need (periodic axes, the PPE's null space, linear and
vortex initial velocities, moving walls), and a coarse, fast run of each case."""
import numpy as np
import pytest

from pmps import analysis, geometry
from pmps.case import CaseError, from_dict, load
from pmps.initial import initial_particles, initial_velocity
from pmps.integrator import Stepper
from pmps.parallel import Distributor
from pmps.references import DATA, read_csv
from pmps.run import Run

from helpers import ROOT

VERIFY = ROOT / "cases" / "verify"


# -- the exact solutions against the tables ------------------------------------
@pytest.mark.parametrize("flow", ["poiseuille", "couette"])
def test_startup_series_reproduce_the_tables(flow):
    cols = range(7)
    y, *u = read_csv(f"{DATA}/morris_1997_{flow}_startup_analytic.csv", tuple(cols))
    exact = (lambda y, t: analysis.poiseuille_exact(y, t, 2e-4, 1e-6, 1e-3)) \
        if flow == "poiseuille" else (lambda y, t: analysis.couette_exact(y, t, 1.25e-5, 1e-6, 1e-3))
    for k, t in enumerate(analysis.STARTUP_TIMES):
        np.testing.assert_allclose(exact(y, t), u[k], atol=2e-3 * np.abs(u[k]).max())
    # the last column is the steady profile
    np.testing.assert_allclose(exact(y, 1e3), u[-1], atol=1e-9 * np.abs(u[-1]).max() + 1e-20)


def test_drop_ode_reproduces_the_table():
    tau, a, b, alpha, p0 = read_csv(f"{DATA}/monaghan_1994_elliptical_drop_analytic.csv",
                                    (0, 1, 2, 3, 4))
    for k in (4, 10, 15, 20):
        got = analysis.elliptical_drop_exact(tau[k])
        np.testing.assert_allclose(got, (a[k], b[k], alpha[k], p0[k]), rtol=2e-5)


def test_observed_order_is_the_slope():
    assert analysis.observed_order([0.1, 0.05, 0.025], [4.0, 1.0, 0.25]) == pytest.approx(2.0)


def test_second_moments_give_an_ellipse_semi_axes():
    case = from_dict(drop_case(l0=0.02, radii=[1.5, 0.6]))
    x = geometry.generate(case)[0]
    a, b = analysis.drop_semi_axes(x, 0.02)
    assert a == pytest.approx(1.5, rel=4e-3) and b == pytest.approx(0.6, rel=4e-3)


# -- case files -------------------------------------------------------------------
def drop_case(l0=0.05, radii=(1.0, 1.0), **fluid):
    return {"name": "elliptical_drop", "domain": {"lower": [-2.5, -1.5], "upper": [2.5, 1.5]},
            "particles": {"l0": l0},
            "fluid": [dict({"type": "ellipse", "centre": [0.0, 0.0], "radii": list(radii)},
                           **fluid)],
            "physics": {"viscosity": 0.0, "gravity": [0.0, 0.0]},
            "time": {"end": 0.0076}, "output": {"interval": 0.0019, "progress": 0}}


def periodic_box(l0=0.1, n=12, **extra):
    raw = {"name": "box", "domain": {"lower": [0.0, 0.0], "upper": [n * l0, n * l0],
                                     "periodic": [True, True]},
           "particles": {"l0": l0},
           "fluid": [{"lower": [0.0, 0.0], "upper": [n * l0, n * l0]}],
           "physics": {"viscosity": 0.0, "gravity": [0.0, 0.0]},
           "scheme": {"surface_rule": "none"},
           "time": {"end": 0.1}, "output": {"interval": 0.1, "progress": 0}}
    raw.update(extra)
    return raw


@pytest.mark.parametrize("edit, message", [
    (lambda r: r["domain"].update(periodic=[True]), "domain.periodic: expected a list of 2"),
    (lambda r: r["domain"].update(periodic=[1, 0]), "domain.periodic: expected a list of true/false"),
    (lambda r: r["domain"].update(upper=[1.25, 1.2]), "axis 0 is 1.25 m long, expected a whole number of l0"),
    (lambda r: r.update(particles={"l0": 0.2}), "expected more than"),
    (lambda r: r["fluid"][0].update(velocity_origin=[0.0, 0.0]), "fluid[0].velocity_origin: not used without"),
    (lambda r: r["fluid"][0].update(velocity_gradient=[[1.0, 0.0]]), "fluid[0].velocity_gradient: expected a list of 2 rows"),
    (lambda r: r["fluid"][0].update(velocity_gradient=[[1.0, 0.0], [0.0]]), "fluid[0].velocity_gradient[1]: expected a list of 2 numbers"),
])
def test_periodic_and_velocity_field_keys_are_checked(edit, message):
    raw = periodic_box(fluid=[{"lower": [0.0, 0.0], "upper": [1.2, 1.2]}])
    edit(raw)
    with pytest.raises(CaseError, match=message.replace("[", r"\[").replace("(", r"\(")):
        from_dict(raw)


def test_a_moving_wall_moves_along_itself():
    raw = load(VERIFY / "couette.yaml").to_dict()
    raw["walls"][1]["velocity"] = [1e-5, 1e-6]
    with pytest.raises(CaseError, match=r"walls\[1\].velocity: expected a velocity along the wall"):
        geometry.generate(from_dict(raw))


# -- initial velocities --------------------------------------------------------
def test_linear_velocity_on_each_region_own_particles():
    """Two discs whose bounding boxes overlap get each its own field (not by box)."""
    G = [[1.0, 2.0], [3.0, -1.0]]
    raw = drop_case(l0=0.05)
    raw["fluid"] = [
        {"type": "ellipse", "centre": [-0.4, -0.4], "radii": [0.45, 0.45], "velocity": [1.0, 0.0]},
        {"type": "ellipse", "centre": [0.3, 0.3], "radii": [0.45, 0.45],
         "velocity": [0.0, 2.0], "velocity_gradient": G}]
    case = from_dict(raw)
    assert case.fluid[1].velocity_origin == (0.3, 0.3)      # the centre by default
    gen = geometry.generate(case)
    x, kind = gen[0], gen[1]
    u = initial_velocity(case, x, kind, gen.region)
    first = gen.region == 0
    assert first.any() and (gen.region == 1).any()
    np.testing.assert_allclose(u[first], [[1.0, 0.0]] * int(first.sum()))
    want = np.array([0.0, 2.0]) + (x[~first] - [0.3, 0.3]) @ np.array(G).T
    np.testing.assert_allclose(u[~first], want)
    # by bounding box (the fallback) the second disc's box would take particles of the first
    by_box = initial_velocity(case, x, kind)
    assert not np.allclose(by_box[first], u[first])


def test_taylor_green_and_wall_velocities_at_t0():
    case = load(VERIFY / "taylor_green.yaml", ["particles.l0=0.05"])
    dist = Distributor()
    p = initial_particles(case, dist)
    k = 2 * np.pi
    np.testing.assert_allclose(p.u[:, 0], -np.cos(k * p.x[:, 0]) * np.sin(k * p.x[:, 1]))
    np.testing.assert_allclose(p.u[:, 1], np.sin(k * p.x[:, 0]) * np.cos(k * p.x[:, 1]))
    case = load(VERIFY / "couette.yaml")
    p = initial_particles(case, dist)
    top = p.solid & (p.wall == 1)
    assert top.sum() > 0
    np.testing.assert_allclose(p.u[top], [[1.25e-5, 0.0]] * int(top.sum()))
    np.testing.assert_allclose(p.u[~top], 0.0)


# -- periodic axes -------------------------------------------------------------------
def test_a_periodic_lattice_has_the_ideal_neighbourhood_everywhere():
    """Every particle of a fully periodic box sees the images across both faces: n = n0."""
    case = from_dict(periodic_box())
    dist = Distributor()
    st = Stepper(case, dist, initial_particles(case, dist))
    n, surface = st.densities_now()
    np.testing.assert_allclose(n, st.c.n0, rtol=1e-12)
    assert not surface.any()


def test_a_wall_row_across_a_periodic_axis_has_no_double_at_the_face():
    case = load(VERIFY / "couette.yaml")
    x, kind, wall = geometry.generate(case)
    rows = x[(kind == 1) & (wall == 0)]
    assert len(rows) == 20 and rows[:, 0].min() == pytest.approx(0.0) and rows[:, 0].max() < 1e-3


def test_particles_crossing_a_periodic_face_come_back_and_stay_counted():
    """A uniform stream through a periodic box: every particle is still there, inside the
    box, after crossing the faces; the PPE without P = 0 rows is solved up to a constant
    (no pinned particle: the mean pressure is 0)."""
    raw = periodic_box(l0=0.1, n=12)
    raw["fluid"][0]["velocity"] = [3.0, 1.0]
    raw["time"] = {"end": 0.2, "courant": 0.5}
    case = from_dict(raw)
    dist = Distributor()
    parts = initial_particles(case, dist)
    st = Stepper(case, dist, parts)
    n0, ids0 = parts.n, np.sort(parts.gid)
    while st.t < 0.2 - 1e-9:
        st.step(until=[0.2])
    p = st.parts
    assert p.n == n0 and (np.sort(p.gid) == ids0).all()
    assert (p.x >= 0).all() and (p.x < 1.2).all()
    # a uniform stream stays one: no pressure and no change of velocity
    np.testing.assert_allclose(p.u, [[3.0, 1.0]] * n0, atol=1e-9)
    assert abs(p.p.mean()) < 1e-6 * 1000 * 3.0 ** 2
    assert st.boundaries.counts()[("removed", "domain")] == 0


# -- the cases, coarse and short (seconds each) ---------------------------------
def run_case(tmp_path, name, *overrides):
    case = load(VERIFY / f"{name}.yaml", ["output.progress=0", *overrides])
    Run(case, str(tmp_path / name), Distributor(), quiet=True).run()
    return analysis.verification_figures(str(tmp_path / name))


def test_couette_coarse(tmp_path):
    f = run_case(tmp_path, "couette", "particles.l0=1e-4", "time.end=0.1125")
    # measured 0.70 %, 0.41 %, 0.22 % of V0 (l0 = L/10)
    assert max(f["errors"].values()) < 0.01
    assert f["errors"][0.1125] < 0.004


def test_poiseuille_coarse(tmp_path):
    f = run_case(tmp_path, "poiseuille", "particles.l0=1e-4", "time.end=0.1125")
    # measured 0.56 %, 0.69 %, 0.95 % of u_max (l0 = L/10)
    assert max(f["errors"].values()) < 0.015


def test_elliptical_drop_coarse(tmp_path):
    """The shipped case (divergence source, consistent gradient) at l0 = R/20 to its end,
    tau = 0.76; the density sources miss it by 30 % (docs/verification.md)."""
    run_case(tmp_path, "elliptical_drop", "particles.l0=0.05", "output.interval=0.0019")
    run = str(tmp_path / "elliptical_drop")
    early = analysis.elliptical_drop_figures(run, 1.0, 100.0, 0.05, t=0.0019)
    end = analysis.elliptical_drop_figures(run, 1.0, 100.0, 0.05)
    assert end["time"] == pytest.approx(0.0076)
    # measured at tau = 0.19: a +0.46 %, b +0.67 %, a b +1.13 %; at the end +0.27, +1.57,
    # +1.85 %, the centre pressure -17 % (at l0 = R/80: -0.01, +0.39, +0.38 %, -6 %)
    assert abs(early["a_error"]) < 0.01 and abs(early["b_error"]) < 0.01
    assert abs(early["ab_error"]) < 0.015
    assert abs(end["a_error"]) < 0.01
    assert abs(end["b_error"]) < 0.025 and abs(end["ab_error"]) < 0.025
    assert abs(end["p0_error"]) < 0.3


def test_taylor_green_coarse(tmp_path):
    """No free surface, periodic in both axes: the PPE solved up to a constant.  The
    shipped case at l0 = L/20 over one decay time: the kinetic energy's decay rate within
    the issue's 5 % of 4 nu k^2 (measured -0.40 %, the end value +0.9 %; the improved
    preset's density source is 78 % fast at this l0, docs/verification.md)."""
    f = run_case(tmp_path, "taylor_green", "particles.l0=0.05")
    print(f)
    assert f["time"] == pytest.approx(1.27)
    assert abs(f["rate_error"]) < 0.05
    assert abs(f["ke_end_error"]) < 0.05
    p = analysis.read_frames(str(tmp_path / "taylor_green" / "state.h5"))[-1]["pressure"]
    assert abs(p.mean()) < 1e-6 * np.abs(p).max()
