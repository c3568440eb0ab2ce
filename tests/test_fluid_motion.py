"""pmps.analysis.fluid_motion: the still-water figures (kinetic energy, RMS and largest
speed, particle-scale jitter) of every frame, on frames made by hand."""
import numpy as np
import pytest

from pmps import analysis
from pmps.particles import FLUID, WALL


def frame(t, x, u, kind):
    return {"time": t, "position": np.asarray(x, float), "velocity": np.asarray(u, float),
            "kind": np.asarray(kind, np.int8)}


def test_fluid_motion_by_hand(monkeypatch):
    # two cells of 0.1 m: the left one's particles move together (coherent), the right
    # one's in opposite directions (jitter); the wall particle's velocity is ignored
    x = [[0.05, 0.05], [0.06, 0.05], [0.15, 0.05], [0.16, 0.05], [0.0, 0.0]]
    u = [[0.1, 0.0], [0.1, 0.0], [0.0, 0.2], [0.0, -0.2], [5.0, 5.0]]
    kind = [FLUID] * 4 + [WALL]
    frames = [frame(0.0, x, np.zeros((5, 2)), kind), frame(0.5, x, u, kind)]
    monkeypatch.setattr(analysis, "read_frames", lambda path: frames)
    m = analysis.fluid_motion("run", l0=0.01, rho=1000.0, cell=0.1)
    assert m["time"].tolist() == [0.0, 0.5]
    s2 = np.array([0.01, 0.01, 0.04, 0.04])
    assert m["kinetic_energy"][1] == pytest.approx(0.5 * 1000 * 1e-4 * s2.sum())
    assert m["rms_speed"][1] == pytest.approx(np.sqrt(s2.mean()))
    assert m["max_speed"][1] == pytest.approx(0.2)
    assert m["jitter"][1] == pytest.approx(np.sqrt(0.08 / 4))       # the right cell's
    assert m["coherent"][1] == pytest.approx(np.sqrt(0.02 / 4))     # the left cell's
    assert m["kinetic_energy"][0] == 0 and m["jitter"][0] == 0
    assert "jitter" not in analysis.fluid_motion("run", l0=0.01)


def test_speed_map_by_hand(monkeypatch):
    # cells of 0.1 m from (0, 0): two particles in cell (0, 0), one in (1, 0), one in
    # (1, 1); frame t = 0 is left out by t_from, the wall particle is ignored
    x = [[0.05, 0.05], [0.06, 0.02], [0.15, 0.05], [0.12, 0.18], [0.0, 0.0]]
    u = [[0.3, 0.0], [0.0, 0.4], [0.0, 0.2], [0.1, 0.0], [5.0, 5.0]]
    kind = [FLUID] * 4 + [WALL]
    frames = [frame(0.0, x, np.full((5, 2), 9.0), kind), frame(1.0, x, u, kind),
              frame(2.0, x, np.zeros((5, 2)), kind)]
    monkeypatch.setattr(analysis, "read_frames", lambda path: frames)
    m = analysis.speed_map("run", cell=0.1, t_from=0.5, lower=[0.0, 0.0])
    assert m["rms"].shape == (2, 2) and m["samples"].tolist() == [[4, 0], [2, 2]]
    assert m["rms"][0, 0] == pytest.approx(np.sqrt((0.09 + 0.16) / 4))
    assert m["rms"][1, 0] == pytest.approx(np.sqrt(0.04 / 2))
    assert m["rms"][1, 1] == pytest.approx(np.sqrt(0.01 / 2))
    assert np.isnan(m["rms"][0, 1])
    # default origin: the lowest fluid coordinate (0.05, 0.02)
    assert analysis.speed_map("run", cell=0.1, t_from=0.5)["lower"].tolist() == [0.05, 0.02]
    with pytest.raises(ValueError, match="no frame"):
        analysis.speed_map("run", cell=0.1, t_from=5.0)
