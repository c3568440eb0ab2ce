"""The time loop lands on time.end and on the output times (frames, probe rows).

step_towards is the rule (pure); the runs check that a run whose dt_max does not divide
its end or its output interval ends at time.end and writes frames at k * interval (the
last step before each is shortened), that no step is a sliver, and that a run whose steps
divide its times takes the same steps as before (dt itself, every step).
"""
import json

import numpy as np
import pytest

from helpers import small_tank
from pmps.case import from_dict
from pmps.integrator import EVEN_STEPS, step_towards
from pmps.io.hdf5 import read_frames
from pmps.run import Run

TOL = 1e-9


def test_a_step_that_would_pass_the_target_lands_on_it():
    assert step_towards(0.009, 0.003, (0.01,), TOL) == (pytest.approx(0.001), 0.01)
    # far short of the target, a whole number of steps from it, or on it within the
    # tolerance: dt itself, untouched
    assert step_towards(0.0, 0.003, (0.1,), TOL) == (0.003, None)
    assert step_towards(0.0, 0.001, (0.01,), TOL) == (0.001, None)
    assert step_towards(0.007 + 1e-17, 0.003, (0.01,), TOL) == (0.003, None)
    # within EVEN_STEPS steps: the stretch in equal steps (4 of 2.5 ms, not 3 ms and 1 ms)
    assert step_towards(0.0, 0.003, (0.01,), TOL) == (pytest.approx(0.0025), None)
    # a full step would leave a sliver (< dt/2): two halves instead
    step, land = step_towards(0.0, 0.003, (0.004,), TOL)
    assert step == pytest.approx(0.002) and land is None
    assert step_towards(step, 0.003, (0.004,), TOL) == (pytest.approx(0.002), 0.004)
    # the nearest of several; one within dt/2 after it is aimed at instead
    assert step_towards(0.0, 0.003, (0.02, 0.001, 0.01), TOL) == (0.001, 0.001)
    assert step_towards(0.0, 0.003, (0.002, 0.0025), TOL) == (0.0025, 0.0025)
    # targets behind (or at) t are done
    assert step_towards(0.01, 0.003, (0.01,), TOL) == (0.003, None)


def test_the_steps_before_a_target_are_equal_and_close_to_dt():
    dt, target = 0.003, 0.1
    for t0 in np.linspace(0.0, 0.099, 37):
        t, steps = t0, []
        while t < target - TOL:                 # within TOL of it counts as on it
            step, land = step_towards(t, dt, (target,), TOL)
            steps.append(step)
            t = land if land is not None else t + step
        assert t == pytest.approx(target, abs=TOL) and max(steps) <= dt
        cut = [s for s in steps if s != dt]
        assert len(cut) <= EVEN_STEPS and np.ptp(cut or [0.0]) < 1e-15
        # approached from afar, no step is under (1 - 1/EVEN_STEPS) dt; a stretch r0 that
        # starts nearer gets steps of at least r0 / (r0/dt + 1)
        r0 = target - t0
        least = (1 - 1 / EVEN_STEPS) * dt if r0 > EVEN_STEPS * dt else r0 / (r0 / dt + 1)
        assert min(steps) >= least - 1e-15


def _run(tmp_path, name, **keys):
    raw = small_tank(l0=0.02, width=0.2, depth=0.1, preset="improved")
    for k, v in keys.items():
        section, key = k.split("__")
        raw[section][key] = v
    run = Run(from_dict(raw), str(tmp_path / name), quiet=True).run()
    frames = read_frames(tmp_path / name / "state.h5")
    summary = json.loads((tmp_path / name / "summary.json").read_text())
    rows = np.genfromtxt(tmp_path / name / "probes.csv", delimiter=",", names=True)["time"]
    return run, frames, summary, rows


def test_a_run_ends_on_time_end_and_writes_frames_on_their_times(tmp_path):
    # dt_max 3 ms divides neither the end (10 ms: was 12 ms) nor the interval (4 ms)
    run, frames, summary, rows = _run(tmp_path, "a", time__end=0.01, time__dt_max=0.003,
                                      output__interval=0.004, output__probe_interval=0.002)
    assert summary["time"] == 0.01 and summary["status"] == "finished"
    assert [f["time"] for f in frames] == pytest.approx([0.0, 0.004, 0.008, 0.01], abs=1e-15)
    assert rows == pytest.approx([0.0, 0.002, 0.004, 0.006, 0.008, 0.01], abs=1e-15)
    assert summary["steps"] == 5    # one step of 2 ms to each output time


def test_a_run_whose_steps_divide_its_times_keeps_its_steps(tmp_path):
    """dt_max 1 ms, frames every 5 ms, end 20 ms: 20 steps of dt_max, as before."""
    run, frames, summary, rows = _run(tmp_path, "b", time__end=0.02, output__interval=0.005)
    assert summary["steps"] == 20 and [f["step"] for f in frames] == [0, 5, 10, 15, 20]
    assert np.allclose(np.diff(rows), 0.001, rtol=0, atol=1e-15)
