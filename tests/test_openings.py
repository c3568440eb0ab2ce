"""Inlets, outlets and gauges, serially (docs/boundaries.md): the case keys and their
errors, the inflow lattice and its profile, the buffer's Dirichlet right-hand side against
its numpy twin, the flux and elevation gauges against a uniform flow, a short channel run
(rows made and turned into fluid, fresh ids, the outlet's removals) and a restart that
continues the inflow exactly."""
import copy
import json

import numpy as np
import pytest

from helpers import ROOT, SerialDist, pmps_cli
from pmps import geometry
from pmps.boundaries.openings import InletRows
from pmps.case import CaseError, from_dict, load
from pmps.io.hdf5 import read_frames
from pmps.monitors import monitor_values
from pmps.particles import FLUID, INFLOW, INFLOW_BACK, KIND_NAMES, WALL, Particles, is_inflow
from pmps.stages.pressure import dirichlet_rhs


CHANNEL = ROOT / "cases" / "channel.yaml"
L0 = 0.005


def channel(**edits):
    """cases/channel.yaml as a dict, with ``section=value`` replacements."""
    import yaml
    raw = yaml.safe_load(CHANNEL.read_text())
    raw["output"]["progress"] = 0
    raw.update(copy.deepcopy(edits))
    return raw


# ---------------------------------------------------------------------------
# case keys and errors
# ---------------------------------------------------------------------------
def test_channel_case_defaults():
    case = from_dict(channel())
    (inlet,), (outlet,) = case.inlets, case.outlets
    assert inlet.name == "in" and inlet.rows == 4        # ceil(re_lap = 3.1)
    assert outlet.buffer == 4.0
    x, kind, _ = geometry.generate(case)
    # 10 columns (0.05 m at 5 mm) times 4 rows, behind x = 0 at -l0/2, ..., -7l0/2
    assert (kind == INFLOW).sum() == 10 and (kind == INFLOW_BACK).sum() == 30
    xi = x[is_inflow(kind)]
    assert np.allclose(np.unique(np.round(xi[:, 0], 9)), -L0 * (np.arange(4)[::-1] + 0.5))
    assert np.allclose(np.unique(np.round(xi[:, 1], 9)), L0 * (np.arange(10) + 0.5))
    assert np.allclose(x[kind == INFLOW, 0], -L0 / 2)
    assert KIND_NAMES[INFLOW] == "inflow"


def _inlet(**kw):
    d = {"name": "in", "points": [[0.0, 0.05], [0.0, 0.0]], "velocity": 0.1}
    d.update(kw)
    return d


BAD = [
    # the inlet 5 cm upstream of the water: nothing in front of it
    ("inlet-not-touching-fluid", dict(inlets=[_inlet(points=[[-0.0, 0.1], [-0.0, 0.06]])]),
     "inlets[0]: does not touch the fluid"),
    # drawn the other way round: the fluid on its right, the rows would go into the water
    ("inlet-facing-away", dict(inlets=[_inlet(fluid_side="right")]), "inlets[0]"),
    ("inlet-outside-domain", dict(inlets=[_inlet(points=[[0.0, 0.05], [0.0, -0.05]])]),
     "inlets[0].points[1]"),
    # the inflow rows (4 l0 = 2 cm behind the line) do not fit in a domain 1 cm behind it
    ("inlet-rows-outside-domain", dict(domain={"lower": [-0.01, -0.03], "upper": [0.44, 0.12]},
                                       walls=[{"type": "polyline",
                                               "points": [[-0.005, 0.0], [0.43, 0.0]]}]),
     "inlets[0]: its inflow rows reach outside the domain"),
    ("outlet-inside-wall", dict(outlets=[{"name": "out", "points": [[0.4, -0.012], [0.4, -0.002]]}]),
     "outlets[0]: lies in walls[0]"),
    ("outlet-too-short", dict(outlets=[{"name": "out", "points": [[0.4, 0.0], [0.4, 0.001]]}]),
     "outlets[0].points"),
    ("names-not-unique", dict(outlets=[{"name": "in", "points": [[0.4, 0.0], [0.4, 0.1]]}],
                              monitors=[]),
     "outlets[0].name"),
    ("monitor-of-unknown-inlet", dict(monitors=[{"name": "c", "type": "created", "of": "x"}]),
     "monitors[0].of"),
    ("flux-without-line", dict(monitors=[{"name": "q", "type": "flux"}]), "monitors[0].line"),
    ("key-of-another-type", dict(monitors=[{"name": "h", "type": "elevation", "at": 0.1,
                                            "line": [[0, 0], [0, 1]]}]), "monitors[0].line"),
    ("method-of-another-type", dict(monitors=[{"name": "q", "type": "flux", "method": "piezometric",
                                               "line": [[0, 0], [0, 1]]}]), "monitors[0].method"),
    ("below-without-piezometric", dict(monitors=[{"name": "h", "type": "elevation", "at": 0.1,
                                                  "below": 2.0}]), "monitors[0].below"),
    ("piezometric-without-gravity", dict(physics={"gravity": [0.0, 0.0]},
                                         monitors=[{"name": "h", "type": "elevation", "at": 0.1,
                                                    "method": "piezometric"}]),
     "monitors[0].method"),
]


@pytest.mark.parametrize("edits,needle", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_open_boundaries_are_case_errors(edits, needle):
    with pytest.raises(CaseError, match=None) as e:
        geometry.generate(from_dict(channel(**edits)))
    assert needle in str(e.value), str(e.value)


def test_the_command_line_says_one_line_and_exits_2(tmp_path):
    import yaml
    for name, edits, needle in [b for b in BAD if b[0] in ("inlet-not-touching-fluid",
                                                           "outlet-inside-wall",
                                                           "inlet-rows-outside-domain")]:
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(channel(**edits)))
        r = pmps_cli(path, "--out", tmp_path / name)
        lines = r.stderr.splitlines()
        assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr
        assert not (tmp_path / name).exists()


# ---------------------------------------------------------------------------
# the inflow lattice
# ---------------------------------------------------------------------------
def test_a_power_profile_keeps_the_discharge_and_grows_from_the_bed():
    raw = channel(inlets=[_inlet(profile="power", exponent=1 / 7)])
    rows = InletRows(from_dict(raw).inlets[0], L0, (0.0, -9.81))
    assert np.isclose(rows.speed.mean(), 0.1, rtol=1e-12)
    # the line runs down from the surface: the bed is at its end, the column nearest it
    # (centre 2.5 mm up of 50 mm) at (1/20)^(1/7) of the top's speed (47.5 mm up)
    assert np.argmin(rows.speed) == rows.ncol - 1
    assert np.isclose(rows.speed[-1] / rows.speed[0], (2.5 / 47.5) ** (1 / 7))


def test_rows_are_placed_back_from_their_positions():
    rows = InletRows(from_dict(channel()).inlets[0], L0, (0.0, -9.81))
    travel = np.linspace(0.0, 0.9 * L0, rows.ncol)
    cols, r = np.meshgrid(np.arange(rows.ncol), np.arange(-1, rows.rows), indexing="ij")
    x = rows.positions(cols.ravel(), r.ravel(), travel)
    got_c, got_r = rows.place(x, travel)
    assert np.array_equal(got_c, cols.ravel()) and np.array_equal(got_r, r.ravel())
    assert rows.mine(x).all()


# ---------------------------------------------------------------------------
# the buffer's Dirichlet values in the PPE
# ---------------------------------------------------------------------------
def test_dirichlet_rhs_against_its_numpy_twin():
    rng = np.random.default_rng(3)
    n, nloc = 12, 15
    ptr = np.concatenate([[0], np.cumsum(rng.integers(1, 6, n))]).astype(np.int64)
    idx = rng.integers(0, nloc, ptr[-1]).astype(np.int64)
    w = rng.uniform(0, 1, ptr[-1])
    w[::5] = 0.0
    unknown = np.arange(nloc, dtype=np.int64)
    unknown[3] = -1
    dirichlet = rng.uniform(size=nloc) < 0.4
    in_lap = rng.uniform(size=nloc) < 0.8
    fixed = rng.uniform(0, 500, nloc)
    got = dirichlet_rhs(w, ptr, idx, n, unknown, dirichlet, in_lap, fixed, 2.0, 7.0)
    want = np.zeros(n)
    for i in range(n):
        if unknown[i] < 0:
            continue
        if dirichlet[i]:
            want[i] = 7.0 * fixed[i]
            continue
        for q in range(ptr[i], ptr[i + 1]):
            j = idx[q]
            if dirichlet[j] and in_lap[j]:
                want[i] += 2.0 * w[q] * fixed[j]
    assert np.allclose(got, want, rtol=1e-14)


# ---------------------------------------------------------------------------
# gauges against a uniform flow
# ---------------------------------------------------------------------------
def _uniform_flow(shift, u=0.1, depth=0.05, length=0.2):
    """A lattice of fluid 0.05 m deep moving at u along x, shifted by ``shift`` along x,
    over a wall row at y = -l0/2."""
    xs = np.arange(int(length / L0)) * L0 + 0.5 * L0 + shift
    ys = (np.arange(int(depth / L0)) + 0.5) * L0
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    xf = np.column_stack([gx.ravel(), gy.ravel()])
    xw = np.column_stack([xs, np.full(len(xs), -0.5 * L0)])
    x = np.vstack([xf, xw])
    kind = np.r_[np.full(len(xf), FLUID), np.full(len(xw), WALL)].astype(np.int8)
    vel = np.where((kind == FLUID)[:, None], [u, 0.0], 0.0)
    return Particles(x, vel, np.zeros(len(x)), kind, np.arange(len(x)))


@pytest.mark.parametrize("shift", [0.0, 0.0013, 0.0031])
def test_flux_and_elevation_gauges_read_a_uniform_flow(shift):
    raw = channel(monitors=[
        {"name": "q", "type": "flux", "line": [[0.1, 0.1], [0.1, 0.0]]},
        {"name": "q_back", "type": "flux", "line": [[0.1, 0.0], [0.1, 0.1]], "band": 3.0},
        {"name": "h", "type": "elevation", "at": 0.1},
        {"name": "head", "type": "elevation", "at": 0.1, "origin": 0.03},
        {"name": "made", "type": "created", "of": "in"},
        {"name": "gone", "type": "removed", "of": "out"}])
    case = from_dict(raw)
    parts = _uniform_flow(shift)
    q, q_back, h, head, made, gone = monitor_values(
        case, parts, None, 1.0, SerialDist(),
        counts={("created", "in"): 7, ("removed", "out"): 5})
    assert np.isclose(q, 0.1 * 0.05, rtol=1e-12)          # u h, whatever the phase
    assert np.isclose(q_back, -0.1 * 0.05, rtol=1e-12)    # drawn the other way
    assert np.isclose(h, 0.05, rtol=1e-12) and np.isclose(head, 0.02, rtol=1e-9)
    assert (made, gone) == (7, 5)


def test_elevation_ignores_a_droplet_above_the_water():
    case = from_dict(channel(monitors=[{"name": "h", "type": "elevation", "at": 0.1}]))
    p = _uniform_flow(0.0)
    drop = Particles(np.array([[0.1, 0.09]]), np.zeros((1, 2)), np.zeros(1),
                     np.array([FLUID], np.int8), np.array([10 ** 6]))
    both = Particles.concat([p, drop], 2)
    (h,) = monitor_values(case, both, None, 1.0, SerialDist(), {})
    assert np.isclose(h, 0.05)


def test_piezometric_elevation_reads_the_pressure_not_a_raised_crest():
    """Hydrostatic pressure for a surface at 0.05 m under a top row with one particle
    lifted by 0.6 l0: the top method reads the lifted crest, the piezometric one the
    surface its pressure stands for (and nan before any pressure was solved)."""
    case = from_dict(channel(monitors=[
        {"name": "top", "type": "elevation", "at": 0.1},
        {"name": "piezo", "type": "elevation", "at": 0.1, "method": "piezometric",
         "origin": 0.03}]))
    parts = _uniform_flow(0.0)
    (nan_top, nan_piezo) = monitor_values(case, parts, None, 1.0, SerialDist(), {})
    assert np.isclose(nan_top, 0.05) and np.isnan(nan_piezo)
    f = parts.fluid
    parts.p[f] = 1000.0 * 9.81 * (0.05 - parts.x[f, 1])
    lifted = np.flatnonzero(f & np.isclose(parts.x[:, 0], 0.1 - L0 / 2)
                            & np.isclose(parts.x[:, 1], 0.05 - L0 / 2))
    parts.x[lifted, 1] += 0.6 * L0
    top, piezo = monitor_values(case, parts, None, 1.0, SerialDist(), {})
    assert np.isclose(top, 0.05 + 0.6 * L0)
    assert np.isclose(piezo, 0.02, rtol=1e-9)


# ---------------------------------------------------------------------------
# a short channel run and its restart
# ---------------------------------------------------------------------------
SHORT = ("--quiet", "--set", "output.interval=0.05", "--set", "output.probe_interval=0.01")


def test_the_channel_makes_rows_removes_with_fresh_ids_and_keeps_its_volume(tmp_path):
    """300 steps (0.6 s) of cases/channel.yaml: the start-up, when the water settles
    under gravity and the outlet lags (measured over 0.5-1.5 s: removed/made 0.925), so
    the balance is asked loosely here; docs/boundaries.md has the settled figures."""
    from pmps.analysis import mass_balance
    out = tmp_path / "run"
    r = pmps_cli(CHANNEL, "--out", out, "--set", "time.end=0.6", *SHORT)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    frames = read_frames(out / "state.h5")
    n0 = sum(s["particles_initial"].values())
    made = s["inlets"]["in"]["created"]
    # 0.6 s at 0.1 m/s is 12 l0 of travel: 12 rows of 10 columns (the last one may fall
    # a step after t = 0.6 by round-off in the travelled distance)
    assert made in (110, 120) and s["inlets"]["in"]["became_fluid"] == made
    assert s["particles_final"]["inflow"] == 10 and s["particles_final"]["inflow_back"] == 30
    last = frames[-1]
    ids = last["id"]
    assert len(np.unique(ids)) == len(ids)
    assert np.array_equal(np.sort(ids[ids >= n0]), n0 + np.arange(made))   # fresh, in turn
    removed = s["outlets"]["out"]["removed"]
    assert len(ids) + removed == n0 + made         # every id is in the frame or was removed
    assert last["boundaries"]["inlet in"]["created"] == made
    assert last["boundaries"]["outlet out"]["removed"] == removed
    # nothing leaves but through the outlet; nothing passes the bed
    assert s["particles_left_domain"] == 0 and s["inlets"]["in"]["backflow_removed"] == 0
    assert s["wall_penetration"]["max_count"] == 0
    pr = np.genfromtxt(out / "probes.csv", delimiter=",", names=True)
    assert pr["created"][-1] == made and pr["removed"][-1] == removed and pr["lost"][-1] == 0
    # the volume stays within 2 % of the initial 800 particles at every frame
    fluid = np.array([(f["kind"] == FLUID).sum() for f in frames])
    assert np.abs(fluid / 800.0 - 1.0).max() < 0.02, fluid
    m = mass_balance(out, (0.1, 0.6), L0)
    assert abs(m["q_in"] / 0.005 - 1.0) < 0.01, m          # the inlet's gauge reads U h
    assert abs(m["q_out"] / m["q_in"] - 1.0) < 0.1, m
    assert abs(m["q_removed"] / m["q_created"] - 1.0) < 0.1, m


def test_an_inlet_lays_its_columns_from_the_bed_and_removes_backflow_along_its_length():
    """A line 0.0523 m long, drawn down to the bed, holds 10 columns of 5 mm: they are laid
    from its lower end, in line with the water's rows (l0/2, 3 l0/2, ... above the bed),
    leaving the 2.3 mm remainder at the top (laid from the first point they had stood
    0.8 mm off the spillway's reservoir rows, over a strip by the bed along which backflow
    slid out of the domain). Fluid behind the line anywhere along it is backflow, the
    remainder included; fluid in front of the line, past its ends or not fluid stays."""
    from types import SimpleNamespace
    from pmps.boundaries.inflow import Inlet
    case = from_dict(channel(inlets=[_inlet(points=[[0.0, 0.0523], [0.0, 0.0]])]))
    inlet = Inlet(SimpleNamespace(case=case, dist=SerialDist()), case.inlets[0])
    rows = inlet.rows
    assert rows.ncol == 10
    x0, _ = rows.initial()
    assert np.allclose(np.unique(np.round(x0[:, 1], 9)), L0 * (np.arange(10) + 0.5))
    assert np.array_equal(rows.place(x0, inlet.travel)[0], np.repeat(np.arange(10), 4))
    # drawn up from the bed the same columns come first to last from the bed
    up = InletRows(from_dict(channel(inlets=[_inlet(points=[[0.0, 0.0], [0.0, 0.0523]],
                                                    fluid_side="right")])).inlets[0], L0,
                   (0.0, -9.81))
    assert up.start == 0.0 and np.allclose(up.along, L0 * (np.arange(10) + 0.5))
    x = np.array([[-0.001, 0.051],      # behind, in the remainder above the top column
                  [-0.001, 0.03],       # behind, among the rows
                  [0.001, 0.001],       # in front of the line
                  [-0.001, 0.06],       # behind, but above the line's top end
                  [-0.001, 0.002]])     # behind, a wall particle
    kind = np.array([FLUID, FLUID, FLUID, FLUID, WALL], np.int8)
    parts = Particles(x, np.zeros_like(x), np.zeros(5), kind, np.arange(5))
    assert inlet.remove(parts, 0.0).tolist() == [True, True, False, False, False]
    assert inlet.backflow == 2


def stopped_and_straight(tmp_path, stop, end, *extra):
    """The channel run to ``end`` twice: stopped at ``stop`` and restarted, and straight
    through (each must finish); their run directories."""
    a, b = tmp_path / "stopped", tmp_path / "straight"
    assert pmps_cli(CHANNEL, "--out", a, "--set", f"time.end={stop}", *SHORT, *extra).returncode == 0
    r = pmps_cli(CHANNEL, "--out", a, "--set", f"time.end={end}", "--restart", *SHORT, *extra)
    assert r.returncode == 0, r.stderr
    assert pmps_cli(CHANNEL, "--out", b, "--set", f"time.end={end}", *SHORT, *extra).returncode == 0
    return a, b


def test_a_restart_continues_the_inflow_exactly(tmp_path):
    a, b = stopped_and_straight(tmp_path, 0.1, 0.15)
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    assert [f["time"] for f in fa] == [f["time"] for f in fb]
    for x, y in zip(fa, fb):
        assert np.array_equal(np.sort(x["id"]), np.sort(y["id"])), x["time"]
        assert x["boundaries"] == y["boundaries"] or np.allclose(
            x["boundaries"]["inlet in"]["travel"], y["boundaries"]["inlet in"]["travel"],
            rtol=0, atol=1e-12)
        ox, oy = np.argsort(x["id"]), np.argsort(y["id"])
        assert np.array_equal(x["kind"][ox], y["kind"][oy])
        assert np.abs(x["position"][ox] - y["position"][oy]).max() < 1e-7
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    for k in ("inlets", "outlets", "particles_final", "particles_left_domain"):
        assert sa[k] == sb[k], k
    pa, pb = (np.genfromtxt(d / "probes.csv", delimiter=",", names=True) for d in (a, b))
    assert np.array_equal(pa["created"], pb["created"])
    assert np.array_equal(pa["removed"], pb["removed"])


def test_a_case_without_open_boundaries_builds_none():
    from pmps.boundaries import hooks
    from pmps.stages.setup import Constants, Setup
    case = load(ROOT / "cases" / "hydrostatic.yaml")
    built = hooks.build(Setup(case, Constants.from_case(case), SerialDist(), None))
    names = {type(o).__name__ for o in built.objects}
    assert not names & {"Inlet", "Outlet", "BufferedOutlet"}
    x, kind, _ = geometry.generate(case)
    assert not is_inflow(kind).any()


def test_a_restart_with_a_varying_time_step_continues_the_inflow(tmp_path):
    """Courant 0.02 makes dt follow the fastest particle (about 0.8 ms, varying): the
    columns' travel is summed over unequal steps, and the restarted run still makes the
    same particles with the same ids (its frames after the restart fall at other times,
    so the final frames are compared)."""
    a, b = stopped_and_straight(tmp_path, 0.05, 0.12, "--set", "time.courant=0.02")
    fb = read_frames(b / "state.h5")
    dts = [(g["time"] - f["time"]) / (g["step"] - f["step"]) for f, g in zip(fb, fb[1:])]
    assert max(dts) > 1.01 * min(dts), dts                 # the time step did vary
    x, y = read_frames(a / "state.h5")[-1], fb[-1]
    assert x["step"] == y["step"] and abs(x["time"] - y["time"]) < 1e-12
    ox, oy = np.argsort(x["id"]), np.argsort(y["id"])
    assert np.array_equal(x["id"][ox], y["id"][oy]) and np.array_equal(x["kind"][ox], y["kind"][oy])
    assert np.abs(x["position"][ox] - y["position"][oy]).max() < 1e-7
    assert x["boundaries"]["inlet in"]["created"] == y["boundaries"]["inlet in"]["created"] > 0
    assert np.allclose(x["boundaries"]["inlet in"]["travel"], y["boundaries"]["inlet in"]["travel"],
                       rtol=0, atol=1e-12)
