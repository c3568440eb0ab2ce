"""``pmps CASE --restart``: a run goes on from the last frame of its run directory.

The frame holds the whole state the step needs (positions, velocities, pressures, the
free-surface flags; walls come from the case), so a run stopped at a frame and restarted
follows the run that never stopped: the same frames, steps and probe rows, positions
equal up to the PPE's tolerance (rtol 1e-6: measured 3e-10 m after 40 steps of the 8 mm
dam break).
"""
import json

import numpy as np

from pmps.io.hdf5 import read_frames

from helpers import ROOT, pmps_cli as _pmps

DAM = ROOT / "cases" / "dam_break.yaml"
SHORT = ("--set", "output.interval=0.02", "--quiet")


def _by_id(frame, key):
    return frame[key][np.argsort(frame["id"])]


def _stopped_and_straight(tmp_path, stop, end, keys=SHORT):
    """(run dir stopped at ``stop`` and restarted to ``end``, run dir straight to ``end``)
    of the 8 mm dam break with ``keys``."""
    a, b = tmp_path / "stopped", tmp_path / "straight"
    assert _pmps(DAM, "--out", a, "--set", f"time.end={stop}", *keys).returncode == 0
    r = _pmps(DAM, "--out", a, "--set", f"time.end={end}", "--restart", *keys)
    assert r.returncode == 0, r.stderr
    assert _pmps(DAM, "--out", b, "--set", f"time.end={end}", *keys).returncode == 0
    return a, b


def test_a_restarted_run_follows_the_run_that_never_stopped(tmp_path):
    a, b = _stopped_and_straight(tmp_path, 0.06, 0.1)
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    assert [f["time"] for f in fa] == [f["time"] for f in fb] and len(fa) == 6
    assert [f["step"] for f in fa] == [f["step"] for f in fb]
    for x, y in zip(fa, fb):
        assert np.array_equal(np.sort(x["id"]), np.sort(y["id"]))
        assert np.abs(_by_id(x, "position") - _by_id(y, "position")).max() < 1e-7
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["restarted_from"]["step"] == 60 and sb["restarted_from"] is None
    assert sa["steps"] == sb["steps"] and sa["particles_initial"] == sb["particles_initial"]
    pa, pb = (np.genfromtxt(d / "probes.csv", delimiter=",", names=True) for d in (a, b))
    assert np.array_equal(pa["time"], pb["time"])          # no row lost, none twice
    assert np.allclose(pa["front"], pb["front"], rtol=0, atol=1e-7)


def test_a_run_that_blew_up_goes_on_from_its_last_frame(tmp_path):
    """A run that stopped between frames (here a speed limit of 0.5 m/s, crossed at
    t = 0.024 s, after the frame at 0.02 s): the probe rows it wrote after its last frame
    go, the restarted run writes them again, once: its rows are those of the run that
    never stopped."""
    a, b = tmp_path / "crashed", tmp_path / "straight"
    r = _pmps(DAM, "--out", a, "--set", "time.end=0.05", "--set", "time.max_speed=0.5", *SHORT)
    assert r.returncode == 1 and "max_speed" in r.stderr
    last = read_frames(a / "state.h5")[-1]["time"]
    assert last > 0.0
    rows = np.genfromtxt(a / "probes.csv", delimiter=",", names=True)["time"]
    assert rows[-1] > last + 1e-6                  # rows after the last frame
    r = _pmps(DAM, "--out", a, "--set", "time.end=0.05", "--restart", *SHORT)
    assert r.returncode == 0, r.stderr
    assert _pmps(DAM, "--out", b, "--set", "time.end=0.05", *SHORT).returncode == 0
    ta, tb = (np.genfromtxt(d / "probes.csv", delimiter=",", names=True)["time"] for d in (a, b))
    assert np.array_equal(ta, tb)
    assert json.loads((a / "summary.json").read_text())["status"] == "finished"
    # a finished run (its final state is a frame): nothing to do, nothing touched
    before = (a / "summary.json").read_text()
    r = _pmps(DAM, "--out", a, "--set", "time.end=0.05", "--restart", *SHORT)
    assert r.returncode == 0 and "nothing to do" in r.stdout
    assert (a / "summary.json").read_text() == before


def test_a_frame_cut_short_is_skipped_and_replaced(tmp_path):
    """A run killed while writing a frame leaves a group without its time and step (they
    are written last): the restart goes on from the frame before and overwrites it."""
    import h5py
    a = tmp_path / "run"
    assert _pmps(DAM, "--out", a, "--set", "time.end=0.04", *SHORT).returncode == 0
    with h5py.File(a / "state.h5", "r+") as f:
        names = sorted(f["frames"])
        assert len(names) == 3
        g = f["frames"][names[-1]]
        del g.attrs["time"], g.attrs["step"]                  # frame at 0.04 cut short
    assert [f["time"] for f in read_frames(a / "state.h5")][-1] < 0.03
    r = _pmps(DAM, "--out", a, "--set", "time.end=0.06", "--restart", *SHORT)
    assert r.returncode == 0, r.stderr
    frames = read_frames(a / "state.h5")
    assert [f["step"] for f in frames] == [0, 20, 40, 60]
    assert json.loads((a / "summary.json").read_text())["restarted_from"]["step"] == 20


def test_restart_refuses_a_directory_it_cannot_go_on_from(tmp_path):
    r = _pmps(DAM, "--out", tmp_path / "empty", "--restart", *SHORT)
    assert r.returncode == 2 and "cannot restart" in r.stderr and "state.h5" in r.stderr
    a = tmp_path / "run"
    assert _pmps(DAM, "--out", a, "--set", "time.end=0.02", *SHORT).returncode == 0
    r = _pmps(DAM, "--out", a, "--restart", "--set", "particles.l0=0.01", *SHORT)
    assert r.returncode == 2 and "cannot restart" in r.stderr and "particles.l0" in r.stderr
    r = _pmps(DAM, "--out", a, "--restart", "--set", "probes=[]", *SHORT)
    assert r.returncode == 2 and "probes.csv has the columns" in r.stderr
    # nothing was touched: the run still goes on
    assert _pmps(DAM, "--out", a, "--restart", "--set", "time.end=0.03", *SHORT).returncode == 0


def test_a_frame_is_matched_to_the_case_by_position_not_by_id():
    """The restart check: ids are labels (particles may be born and removed before the
    frame), so the fixed particles are matched to the case's by position; their wall index
    comes from the case."""
    import pytest
    from pmps import geometry
    from pmps.case import from_dict
    from pmps.initial import RestartError, frame_walls
    from pmps.particles import FLUID
    from helpers import small_tank
    case = from_dict(small_tank())
    x, kind, wall = geometry.generate(case)
    rng = np.random.default_rng(5)
    order = rng.permutation(len(x))
    order = order[order != int(np.flatnonzero(kind == FLUID)[7])]     # one fluid particle gone
    frame = {"position": x[order], "kind": kind[order], "id": 1000 + 3 * order}
    assert np.array_equal(frame_walls(case, frame, x, kind, wall), wall[order])
    shifted = dict(frame, position=frame["position"] + np.where(kind[order] != FLUID, 1e-6, 0)[:, None])
    with pytest.raises(RestartError, match="not where this case puts them"):
        frame_walls(case, shifted, x, kind, wall)
    solid = np.flatnonzero(kind[order] != FLUID)
    fewer = {k: v[np.arange(len(order)) != solid[0]] for k, v in frame.items()}
    with pytest.raises(RestartError, match="not where this case puts them"):
        frame_walls(case, fewer, x, kind, wall)
    twice = dict(frame, id=np.zeros(len(order), np.int64))
    with pytest.raises(RestartError, match="not unique"):
        frame_walls(case, twice, x, kind, wall)
    flat = dict(frame, position=np.zeros((len(order), 3)))
    with pytest.raises(RestartError, match="3-dimensional"):
        frame_walls(case, flat, x, kind, wall)


def test_the_next_id_comes_from_the_frame_or_after_every_id_seen():
    from pmps.initial import next_free_id
    assert next_free_id(None, 10) == 10
    assert next_free_id({"next_id": 25, "id": np.arange(8)}, 10) == 25
    # a frame written before frames recorded next_id: after the case's ids and the frame's
    assert next_free_id({"next_id": None, "id": np.array([0, 3, 14])}, 10) == 15
    assert next_free_id({"next_id": None, "id": np.array([0, 3])}, 10) == 10


def test_a_restart_carries_the_running_mean_of_the_pressure(tmp_path):
    """scheme.compressibility_memory keeps a running mean of P per particle: the frames
    hold it (pressure_slow) and a restart goes on from it, following the straight run."""
    keys = ("--set", "scheme.compressibility=1e-6", "--set",
            "scheme.compressibility_memory=0.1") + SHORT
    a, b = _stopped_and_straight(tmp_path, 0.04, 0.08, keys)
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    assert np.all(fa[0]["pressure_slow"] == 0.0)    # P = 0 everywhere at t = 0
    for x, y in zip(fa[1:], fb[1:]):
        slow = _by_id(y, "pressure_slow")
        assert slow.max() > 100.0                   # it follows the building pressure
        assert np.abs(_by_id(x, "pressure_slow") - slow).max() < 1e-3 * slow.max()
        assert np.abs(_by_id(x, "position") - _by_id(y, "position")).max() < 1e-7
    # without the keys (the dam break's case file sets them) the frames leave it out
    c = tmp_path / "plain"
    plain = ("--set", "scheme.compressibility=0", "--set", "scheme.compressibility_memory=null")
    assert _pmps(DAM, "--out", c, "--set", "time.end=0.02", *plain, *SHORT).returncode == 0
    assert read_frames(c / "state.h5")[-1]["pressure_slow"] is None


def test_a_restart_carries_the_acceleration_the_wall_pressure_uses(tmp_path):
    """scheme.wall_pressure dynamic carries each fluid particle's acceleration of the last
    step to the wall: the frames hold it and a restart goes on from it."""
    keys = ("--set", "scheme.wall_pressure=dynamic") + SHORT
    a, b = _stopped_and_straight(tmp_path, 0.04, 0.08, keys)
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    for x, y in zip(fa[1:], fb[1:]):
        acc = _by_id(y, "acceleration")
        assert np.abs(acc).max() > 1.0              # the falling column's
        assert np.abs(_by_id(x, "acceleration") - acc).max() < 1e-4 * np.abs(acc).max()
        assert np.abs(_by_id(x, "position") - _by_id(y, "position")).max() < 1e-7
    assert read_frames(tmp_path / "straight" / "state.h5")[0]["acceleration"] is not None


def test_a_restart_carries_the_ppe_rows_weights_of_the_surface_ramp(tmp_path):
    """scheme.surface_ramp gives every PPE row a weight between P = 0 and its Laplacian:
    the frames hold it (surface_weight), rows on their way part-way, and a restart goes on
    from it, following the straight run; without the key the frames leave it out."""
    keys = ("--set", "scheme.surface_ramp=4") + SHORT
    a, b = _stopped_and_straight(tmp_path, 0.04, 0.08, keys)
    fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
    on_way = 0
    for x, y in zip(fa[1:], fb[1:]):
        w = _by_id(y, "surface_weight")
        assert np.all((w >= 0.0) & (w <= 1.0))
        on_way += int(((w > 0.0) & (w < 1.0)).sum())
        assert np.array_equal(_by_id(x, "surface_weight"), w)
        assert np.abs(_by_id(x, "position") - _by_id(y, "position")).max() < 1e-7
    assert on_way > 0
    c = tmp_path / "plain"
    assert _pmps(DAM, "--out", c, "--set", "time.end=0.02", *SHORT).returncode == 0
    assert read_frames(c / "state.h5")[-1]["surface_weight"] is None
