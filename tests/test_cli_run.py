"""The command line end to end: a short run writes every file, `plot` turns it into PNGs,
and a run that blows up stops with status 1, one line, and its files kept."""
import json

import numpy as np
import pytest

from helpers import ROOT, pmps_cli as _pmps


def test_run_then_plot(tmp_path):
    out = tmp_path / "run"
    r = _pmps(ROOT / "cases" / "dam_break.yaml", "--out", out, "--set", "time.end=0.03",
              "--set", "output.interval=0.01", "--quiet")
    assert r.returncode == 0, r.stderr
    for f in ("state.h5", "state.xdmf", "probes.csv", "summary.json", "case.yaml"):
        assert (out / f).is_file(), f
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "finished" and s["steps"] > 0
    r = _pmps("check", out / "case.yaml")          # the case as run is a case file
    assert r.returncode == 0 and "is valid" in r.stdout, r.stderr
    header = (out / "probes.csv").read_text().splitlines()[0].split(",")
    assert header == ["time", "B", "C", "front", "height", "density"]
    front = np.genfromtxt(out / "probes.csv", delimiter=",", names=True)["front"]
    assert abs(front[0] - 0.144) < 1e-9      # last of 18 columns at 0.140 m, plus l0/2
    r = _pmps("plot", out, "--times", "0.0,0.03")
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert "probes.png" in pngs and "front.png" in pngs and "height.png" in pngs
    assert sum(n.startswith("snapshot_") for n in pngs) == 2
    assert "noise_run.png" in pngs                   # the probes' histories and noise
    assert not any(n.startswith(("surface_", "wall_pressure_")) for n in pngs)
    for n in pngs:
        assert (out / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_reference_plots_span_the_reference_data(tmp_path, monkeypatch):
    """A run longer than the reference data (the dam break to 2.5 s, T = 29; Martin &
    Moyce's front ends at T = 3.4): the front plot's time axis ends just past the data's
    last point, and the run's curve with it."""
    import yaml
    from pmps import plot
    from pmps.case import load
    from pmps.references import REFERENCES
    run = tmp_path / "run"
    run.mkdir()
    case = load(ROOT / "cases" / "dam_break.yaml").to_dict()
    (run / "case.yaml").write_text(yaml.safe_dump(case, sort_keys=False))
    t = np.linspace(0.0, 2.5, 251)
    cols = {"front": np.minimum(0.146 + 1.5 * t, 0.584), "height": 0.292 * np.exp(-t)}
    (run / "probes.csv").write_text("time,front,height\n" + "".join(
        f"{a:.9g},{b:.9g},{c:.9g}\n" for a, b, c in zip(t, cols["front"], cols["height"])))
    seen = {}

    def keep(fig, out, name):
        ax = fig.axes[0]
        seen[name] = (ax.get_xlim(), max(float(np.max(ln.get_xdata())) for ln in ax.lines[:1]))
        return name
    monkeypatch.setattr(plot, "_save", keep)
    plot.plot_references([str(run)], str(tmp_path))
    for m in ("front", "height"):
        end = float(max(REFERENCES[[x for x in case["monitors"] if x["name"] == m][0]
                                   ["reference"]].load()[0]))
        (left, right), shown = seen[f"{m}.png"]
        assert left == 0.0 and right == pytest.approx(1.02 * end), m
        assert shown <= right, m


def test_curved_wall_run_plots_its_surface_and_wall_pressure(tmp_path):
    """A case with a curved wall (the U-tank at 20 mm, a few steps) gets the surface and
    wall-pressure plots; a case without curved walls does not (above)."""
    out = tmp_path / "u"
    r = _pmps(ROOT / "cases" / "u_tank.yaml", "--out", out, "--set", "time.end=0.02",
              "--set", "output.interval=0.01", "--set", "particles.l0=0.02", "--quiet")
    assert r.returncode == 0, r.stderr
    r = _pmps("plot", out, "--times", "0.02")
    assert r.returncode == 0, r.stderr
    for n in ("surface_u.png", "wall_pressure_u.png"):
        assert (out / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", n


def test_plot_of_a_non_run_directory_is_an_error(tmp_path):
    r = _pmps("plot", tmp_path)
    assert r.returncode == 2 and "not a run directory" in r.stdout


def test_blow_up_stops_with_status_1_and_keeps_the_files(tmp_path):
    out = tmp_path / "run"
    # a 1 cm/s speed limit is crossed within the first steps of the collapse
    r = _pmps(ROOT / "cases" / "dam_break.yaml", "--out", out, "--set", "time.max_speed=0.01",
              "--quiet")
    assert r.returncode == 1
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert lines[0].startswith("pmps: run stopped:") and "max_speed" in lines[0]
    # the case turns both safeguards on: no hint; with them off the message names them
    assert "safeguards" not in r.stderr
    assert "Traceback" not in r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"].startswith("failed at t =")
    assert (out / "state.h5").is_file() and (out / "probes.csv").stat().st_size > 0


def test_blow_up_names_the_safeguards_left_off(tmp_path):
    r = _pmps(ROOT / "cases" / "dam_break.yaml", "--out", tmp_path / "run", "--set",
              "time.max_speed=0.01", "--set", "scheme.collision=false", "--quiet")
    assert r.returncode == 1
    assert "needs the safeguards scheme.collision: true, off in this run" in r.stderr


def test_progress_rate_and_eta_count_from_the_first_step(capsys):
    """The first step includes numba's compilation on a first run: its line gives no rate
    or ETA, and later lines measure from its end."""
    from types import SimpleNamespace
    from pmps.run import Run
    st = SimpleNamespace(t=0.001, dt=1e-3, step_count=1, ppe_iterations=[24])
    run = SimpleNamespace(stepper=st, case=SimpleNamespace(time=SimpleNamespace(end=1.0)))
    ref = (100.0, 0.001, 1)                       # wall time, t, steps at the first step's end
    Run._progress(run, 100.0, ref)
    first = capsys.readouterr().out
    assert "first step" in first and "ETA" not in first
    st.t, st.step_count = 0.201, 201              # 200 steps, 0.2 s simulated in 2 s of wall
    Run._progress(run, 102.0, ref)
    line = capsys.readouterr().out
    assert "100.0 steps/s" in line and "ETA 8 s" in line    # 0.799 s left at 0.1 s per s
