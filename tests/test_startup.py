"""How a run starts (docs/schemes.md "Settling", docs/boundaries.md "Inlets"): an inlet's
ramp from rest (its speed, its travel, the keys' errors, a restart in the middle of the
ramp that goes on exactly) and time.settle (the water at rest settles into the scheme's
hydrostatic state before t = 0, so the step+relax source's overshoot is gone)."""
import json

import numpy as np
import pytest

from helpers import ROOT, pmps_cli, small_tank
from pmps.boundaries.openings import InletRows
from pmps.case import CaseError, from_dict
from pmps.io.hdf5 import read_frames
from pmps.particles import is_inflow

from test_openings import L0, _inlet, channel, stopped_and_straight


def test_a_ramp_starts_from_rest_and_its_travel_is_the_integral_of_its_speed():
    rows = InletRows(from_dict(channel(inlets=[_inlet(ramp=0.2)])).inlets[0], L0, (0, -9.81))
    assert rows.factor(0.0) == 0.0 and rows.factor(0.1) == pytest.approx(0.5)
    assert rows.factor(0.2) == 1.0 and rows.factor(5.0) == 1.0
    # unequal steps across the ramp's end: the distance is the integral T/2 + (t - T)
    dts = np.r_[np.full(70, 1.3e-3), np.full(200, 0.9e-3)]
    t, total = 0.0, 0.0
    for dt in dts:
        total += rows.advance(t, dt)
        t += dt
    assert total == pytest.approx(0.1 + (t - 0.2), rel=1e-12)
    # no ramp: the step's dt itself (the travel of a shipped case is unchanged, bitwise)
    plain = InletRows(from_dict(channel()).inlets[0], L0, (0, -9.81))
    assert plain.advance(0.0, 1.3e-3) == 1.3e-3 and plain.factor(0.0) == 1.0


@pytest.mark.parametrize("edits,needle", [
    (dict(inlets=[_inlet(ramp=-0.1)]), "inlets[0].ramp"),
    (dict(time={"end": 0.1, "settle": -1}), "time.settle"),
    (dict(time={"end": 0.1, "settle": 2.5}), "time.settle"),
    # the channel's water flows from the start: it cannot settle at rest
    (dict(time={"end": 0.1, "settle": 10}), "time.settle: expected fluid at rest"),
])
def test_bad_start_keys_are_case_errors(edits, needle):
    with pytest.raises(CaseError) as e:
        from_dict(channel(**edits))
    assert needle in str(e.value), str(e.value)


def test_a_restart_within_the_ramp_continues_the_inflow_exactly(tmp_path):
    """A ramp of 0.2 s, stopped at 0.1 s and restarted to 0.3 s: the same frames, ids,
    kinds, inlet state and counts as the run that did not stop; the rows made follow
    the ramped travel U (t - T/2) = 0.02 m at 0.3 s, 4 rows of 10 columns (6 without)."""
    a, b = stopped_and_straight(tmp_path, 0.1, 0.3, "--set", "inlets.0.ramp=0.2")
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    assert [f["time"] for f in fa] == [f["time"] for f in fb]
    for x, y in zip(fa, fb):
        ox, oy = np.argsort(x["id"]), np.argsort(y["id"])
        assert np.array_equal(x["id"][ox], y["id"][oy]), x["time"]
        assert np.array_equal(x["kind"][ox], y["kind"][oy])
        assert np.abs(x["position"][ox] - y["position"][oy]).max() < 1e-7
        assert np.allclose(x["boundaries"]["inlet in"]["travel"],
                           y["boundaries"]["inlet in"]["travel"], rtol=0, atol=1e-12)
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["inlets"] == sb["inlets"] and sa["particles_final"] == sb["particles_final"]
    made = sb["inlets"]["in"]["created"]
    assert made in (30, 40)                                # (a row may wrap a step late)
    travel = np.array(fb[-1]["boundaries"]["inlet in"]["travel"])
    assert np.allclose(made / 10 * L0 + travel, 0.02, rtol=0, atol=1e-6), (made, travel)
    # the inflow rows at rest at t = 0, at half the speed at 0.1 s
    for f, share in ((fb[0], 0.0), (fb[2], 0.5)):
        u = f["velocity"][is_inflow(f["kind"])]
        assert np.allclose(u[:, 0], 0.1 * share, rtol=0, atol=1e-12), f["time"]


def _max_ratios(run):
    """The largest pressure of each frame / rho g (H + l0/2), by frame time."""
    ref = 1000.0 * 9.81 * (0.1 + 0.01 / 2)      # the wall row l0/2 under the floor
    return {round(f["time"], 6): float(f["pressure"].max() / ref)
            for f in read_frames(run / "state.h5")}


def test_settling_starts_the_tank_at_the_schemes_hydrostatic_level(tmp_path):
    """A tank 0.1 m deep at l0 = 1 cm, the improved scheme, to 0.1 s: from the lattice the
    largest pressure overshoots its later level (its mean over 0.05-0.1 s; 0.95 rho g
    (H + l0/2) at this resolution) by about 10 % at 0.01 s; settled for 30 steps it is
    within 2 % of that level at t = 0, 0.01 and 0.02 s, the water at rest at t = 0, and
    the run's step count and tallies start at 0."""
    import yaml
    raw = small_tank(preset="improved", end=0.1)
    raw["output"]["interval"] = 0.01
    runs = {}
    for settle in (0, 30):
        raw["time"]["settle"] = settle
        path = tmp_path / f"s{settle}.yaml"
        path.write_text(yaml.safe_dump(raw))
        out = tmp_path / f"s{settle}"
        r = pmps_cli(path, "--out", out, "--quiet")
        assert r.returncode == 0, r.stderr
        runs[settle] = _max_ratios(out)
    plain, settled = runs[0], runs[30]
    level = np.mean([v for t, v in plain.items() if t >= 0.05])
    start = [settled[t] / level for t in (0.0, 0.01, 0.02)]
    print(f"\nlater level {level:.3f}; at 0.01 s: lattice {plain[0.01] / level:.3f}, "
          f"settled at 0, 0.01, 0.02 s {np.round(start, 3)}")
    assert plain[0.0] == 0.0 and plain[0.01] / level > 1.05
    assert max(abs(v - 1.0) for v in start) < 0.02
    first = read_frames(tmp_path / "s30" / "state.h5")[0]
    assert first["step"] == 0 and np.abs(first["velocity"]).max() == 0.0
    s = json.loads((tmp_path / "s30" / "summary.json").read_text())
    assert s["settle"]["steps"] == 30
    assert s["steps"] == len(s["ppe_iterations"]["per_step"]) == 100


def test_the_shipped_spillway_starts_at_the_still_reservoirs_pressure(tmp_path):
    """cases/spillway.yaml as shipped (its settling and inflow ramp), at the quick 5 mm on
    one rank, to t = 0.01 s: the largest pressure anywhere within 2 % of the still
    reservoir's rho g (H + l0/2), H = 0.2508 m (issue 14; with 40 settling steps and a
    0.1 s ramp it was 1.023, the wall at the inlet's foot carrying the ramp's pressure)."""
    out = tmp_path / "start"
    r = pmps_cli(ROOT / "cases" / "spillway.yaml", "--out", out, "--quiet",
                 "--set", "particles.l0=0.005", "--set", "time.end=0.01",
                 "--set", "output.interval=0.01")
    assert r.returncode == 0, r.stderr
    last = read_frames(out / "state.h5")[-1]
    assert last["time"] == pytest.approx(0.01)
    ratio = last["pressure"].max() / (1000.0 * 9.81 * (0.2508 + 0.005 / 2))
    print(f"\nspillway at 0.01 s: largest pressure / rho g (H + l0/2) = {ratio:.4f}")
    assert abs(ratio - 1.0) < 0.02
