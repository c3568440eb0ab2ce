"""Probes with a sensor's face (probes[*].face): the mean wall pressure over the face, on
cases/dam_impact.yaml's far-wall probes and a still tank's floor; and
pmps.analysis.impact_figures on synthetic histories."""
import numpy as np
import pytest
import yaml

from helpers import ROOT, SerialDist, pmps_cli, small_tank
from pmps import geometry
from pmps.analysis import impact_figures, read_probes
from pmps.boundaries.shapes import wall_polyline
from pmps.boundaries.solids import face_shares
from pmps.case import CaseError, load
from pmps.io.hdf5 import read_frames
from pmps.monitors import face_sums
from pmps.particles import WALL, Particles

IMPACT = ROOT / "cases" / "dam_impact.yaml"



def _walls(case):
    x, kind, wall = geometry.generate(case)[:3]
    return x, kind, wall


@pytest.mark.parametrize("l0", [0.004, 0.002])
def test_face_shares_cover_the_face_on_the_far_wall(l0):
    """Each 6 mm face is 6 mm of the far wall (x = 0.584), shared among the wall particles
    whose stretch of surface it overlaps; none stands for more than its own l0."""
    case = load(IMPACT, [f"particles.l0={l0}"])
    x, kind, wall = _walls(case)
    w = kind == WALL
    lines = [wall_polyline(v) for v in case.walls]
    for pr in case.probes:
        L = face_shares(lines, l0, x[w], wall[w], pr.position, pr.face)
        got = x[w][L > 0]
        assert L.sum() == pytest.approx(0.006, rel=1e-9), pr.name
        assert np.all(L <= l0 * (1 + 1e-9)), pr.name
        assert np.allclose(got[:, 0], 0.584 + l0 / 2), pr.name       # the far wall's row
        # the particles whose stretch [y - l0/2, y + l0/2] overlaps the face
        y0, y1 = pr.position[1] - 0.003, pr.position[1] + 0.003
        overlap = np.clip(np.minimum(got[:, 1] + l0 / 2, y1)
                          - np.maximum(got[:, 1] - l0 / 2, y0), 0, None)
        assert L[L > 0] == pytest.approx(overlap, abs=1e-9), pr.name


def test_face_probe_reads_the_face_mean():
    """Pressure c on the far wall's particles above 4 mm, 0 below: the 3 mm probe's face
    (0 to 6 mm) at l0 = 4 mm is 4 mm at 0 and 2 mm at c, so it reads c/3; the others c."""
    case = load(IMPACT)
    x, kind, wall = _walls(case)
    c = 1234.0
    p = np.where((kind == WALL) & (x[:, 1] > 0.004), c, 0.0)
    parts = Particles(x, np.zeros_like(x), p, kind, np.arange(len(x)), wall=wall)
    got = {pr.name: np.divide(*face_sums(case, k, parts, SerialDist()))
           for k, pr in enumerate(case.probes)}
    assert got["P3"] == pytest.approx(c / 3, rel=1e-9)
    for n in ("P15", "P30", "P80"):
        assert got[n] == pytest.approx(c, rel=1e-9)


def test_face_probe_off_the_wall_is_a_case_error():
    with pytest.raises(CaseError, match=r"probes\[0\]\.position: expected a point on a wall"):
        geometry.generate(load(IMPACT, ["probes.0.position=[0.57, 0.003]"]))


def test_face_probe_in_a_run_is_the_floor_mean_of_the_last_frame(tmp_path):
    """A still tank's floor probe with a 5 cm face: its last probes.csv row is the floor
    particles' pressures of the last frame, each weighted by the overlap of its l0 stretch
    with the face, and near rho g (H + l0/2) (the floor row, 0.105 m deep) at 0.01 s."""
    d = small_tank(end=0.01, preset="improved")
    d["probes"] = [{"name": "A", "position": [0.1, 0.0], "face": 0.05}]
    path = tmp_path / "tank.yaml"
    path.write_text(yaml.safe_dump(d))
    out = tmp_path / "run"
    r = pmps_cli(path, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    f = read_frames(out / "state.h5")[-1]
    x, p = f["position"], f["pressure"]
    floor = (f["kind"] == WALL) & (x[:, 1] < 0) & (x[:, 0] > 0) & (x[:, 0] < 0.2)
    l0 = 0.01
    w = np.clip(np.minimum(x[floor, 0] + l0 / 2, 0.125)
                - np.maximum(x[floor, 0] - l0 / 2, 0.075), 0, None)
    want = float(w @ p[floor] / w.sum())
    pr = read_probes(out)
    assert pr["time"][-1] == pytest.approx(f["time"])
    assert pr["A"][-1] == pytest.approx(want, rel=1e-8)          # 9 digits in the CSV
    assert pr["A"][-1] == pytest.approx(1000 * 9.81 * 0.105, rel=0.06)   # the floor row's depth


def test_impact_figures_of_a_smooth_and_a_spiky_impact():
    """A smooth impact: a 10 ms rise to 1000 then a decay to a 200 plateau, sampled every
    0.5 ms; the same with one sample tripled at the peak."""
    t = np.arange(0.0, 0.5, 5e-4)
    rise = np.clip((t - 0.1) / 0.01, 0, 1)
    v = 1000 * rise * np.exp(-np.clip(t - 0.11, 0, None) / 0.02) + 200 * rise
    figs = impact_figures(t, v, (0.09, 0.2), (0.3, 0.4))
    assert figs["peak"] == pytest.approx(1200, rel=1e-3)
    assert figs["t_peak"] == pytest.approx(0.11, abs=1e-3)
    # 90 % of 1200 at t = 0.1 + 0.009 (1080 of 1200 on the rise to 0.11; the decay starts there)
    assert figs["t_rise"] == pytest.approx(0.109, abs=6e-4)
    assert figs["jump"] == pytest.approx(60 / 1200, rel=0.02)       # 60 Pa per sample
    assert figs["plateau"] == pytest.approx(200, rel=1e-3)
    # the integral: 10 ms rising to 1200 (6), 1000 * 0.02 * (1 - e^-4.5) of decay, 200 * 0.09
    want = 0.5 * 0.01 * 1200 + 1000 * 0.02 * (1 - np.exp(-4.5)) + 200 * 0.09
    assert figs["impulse"] == pytest.approx(want, rel=1e-3)
    assert figs["noise"] < 0.02 * 1200
    k = int(np.argmin(np.abs(t - 0.11)))
    spiky = v.copy()
    spiky[k] *= 3
    s = impact_figures(t, spiky, (0.09, 0.2), (0.3, 0.4))
    assert s["peak"] == pytest.approx(3 * v[k])
    assert s["t_rise"] == pytest.approx(t[k])     # nothing else reaches 90 % of the spike
    assert s["jump"] == pytest.approx((3 * v[k] - v[k - 1]) / (3 * v[k]), rel=1e-9)
    assert s["peak_smooth"] < 0.6 * s["peak"] and s["noise"] > 10 * figs["noise"]
    # a negative load (a moment of the other sign) keeps its sign
    n = impact_figures(t, -v, (0.09, 0.2))
    assert n["peak"] == pytest.approx(-1200, rel=1e-3) and np.isnan(n["plateau"])
