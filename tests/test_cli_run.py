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


def test_verification_run_plots_against_its_exact_solution(tmp_path):
    """A cases/verify run (the drop, coarse, no probe rows) gets verify_<run>.png, and its
    snapshots, a few milliseconds apart, get names of their own."""
    out = tmp_path / "drop"
    r = _pmps(ROOT / "cases" / "verify" / "elliptical_drop.yaml", "--out", out, "--set",
              "particles.l0=0.1", "--quiet")
    assert r.returncode == 0, r.stderr
    r = _pmps("plot", out)
    assert r.returncode == 0, r.stderr
    assert (out / "verify_drop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(list(out.glob("snapshot_drop_t*.png"))) == 4


def test_frames_store_each_particles_wall_and_older_files_still_plot(tmp_path, monkeypatch):
    """The U-tank at 20 mm: every frame's /wall is the walls entry the case's geometry
    gives each fixed particle (-1 for the fluid); the wall-pressure plot drawn from it
    equals the one drawn for a file without it (an older file: by the geometry), and such
    a file restarts, its new frames with /wall."""
    import h5py
    from pmps import plot
    from pmps.case import load
    from pmps.geometry import generate
    from pmps.initial import frame_walls
    from pmps.io.hdf5 import read_frames
    from pmps.particles import is_solid
    out = tmp_path / "u"
    r = _pmps(ROOT / "cases" / "u_tank.yaml", "--out", out, "--set", "time.end=0.02",
              "--set", "output.interval=0.01", "--set", "particles.l0=0.02", "--quiet")
    assert r.returncode == 0, r.stderr
    case = load(out / "case.yaml")
    x, kind, wall = generate(case)
    frames = read_frames(out / "state.h5")
    assert len(frames) == 3
    for f in frames:
        assert f["wall"].dtype == np.int32
        expect = frame_walls(case, f, x, kind, wall)
        assert np.array_equal(f["wall"], expect)
        assert (f["wall"][is_solid(f["kind"])] >= 0).all() and (f["wall"][~is_solid(f["kind"])] == -1).all()
        assert len(set(f["wall"][is_solid(f["kind"])])) == len(case.walls)

    def drawn():
        seen = {}
        monkeypatch.setattr(plot, "_save", lambda fig, o, name: seen.setdefault(name, fig))
        plot.plot_wall_pressure(str(out), str(tmp_path))
        fig = seen["wall_pressure_u.png"]
        _keys_clear_of_the_data(fig)
        return [(ln.get_xdata().copy(), ln.get_ydata().copy()) for ax in fig.axes
                for ln in ax.lines]
    stored = drawn()
    with h5py.File(out / "state.h5", "r+") as h:
        for g in h["frames"].values():
            del g["wall"]                          # as written before it was stored
    assert all(f["wall"] is None for f in read_frames(out / "state.h5"))
    regenerated = drawn()
    assert len(stored) == len(regenerated) >= 2
    for (xa, ya), (xb, yb) in zip(stored, regenerated):
        assert np.array_equal(xa, xb) and np.array_equal(ya, yb)
    r = _pmps(ROOT / "cases" / "u_tank.yaml", "--out", out, "--set", "time.end=0.03",
              "--set", "output.interval=0.01", "--set", "particles.l0=0.02", "--quiet",
              "--restart")
    assert r.returncode == 0, r.stderr
    frames = read_frames(out / "state.h5")
    assert [f["wall"] is None for f in frames] == [True, True, True, False]
    assert np.array_equal(frames[-1]["wall"], frame_walls(case, frames[-1], x, kind, wall))
    r = _pmps("plot", out, "--times", "0.03")
    assert r.returncode == 0, r.stderr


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


def _keys_clear_of_the_data(fig):
    """Every legend of a drawn figure lies outside every axes' data area (it covers no
    particle or curve) and inside the saved area."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    boxes = [ax.get_window_extent(r) for ax in fig.axes if ax.get_label() != "<colorbar>"]
    legends = [lg for ax in fig.axes for lg in [ax.get_legend()] if lg is not None]
    assert legends
    for lg in legends:
        b = lg.get_window_extent(r)
        assert not any(b.overlaps(a) for a in boxes), [t.get_text() for t in lg.get_texts()]
    return legends


def test_snapshots_draw_the_inflow_rows_apart_from_the_walls(tmp_path, monkeypatch):
    """The channel (an inlet, a few steps): the inflow row in the PPE is drawn coloured by
    its pressure on the fluid's scale, the rows behind it in their own colour, neither
    among the grey walls, and the key names all four kinds outside the particles."""
    from matplotlib.colors import to_rgba
    from pmps import plot
    from pmps.io.hdf5 import read_frames
    from pmps.particles import INFLOW, INFLOW_BACK, is_fluid, is_inflow
    out = tmp_path / "ch"
    r = _pmps(ROOT / "cases" / "channel.yaml", "--out", out, "--set", "time.end=0.01",
              "--set", "output.interval=0.01", "--quiet")
    assert r.returncode == 0, r.stderr
    f = read_frames(out / "state.h5")[-1]
    k = f["kind"]
    assert (k == INFLOW).sum() > 0 and (k == INFLOW_BACK).sum() > 0
    seen = {}

    def keep(fig, out_, name):
        seen[name] = fig
        return name
    monkeypatch.setattr(plot, "_save", keep)
    plot.plot_snapshots(str(out), str(tmp_path), [0.01])
    fig = seen["snapshot_ch_t0.01.png"]
    ax = fig.axes[0]
    by_count = {}
    for c in ax.collections:
        by_count.setdefault(len(c.get_offsets()), []).append(c)
    walls = ~is_fluid(k) & ~is_inflow(k)
    (grey,) = by_count[int(walls.sum())]
    assert np.allclose(grey.get_facecolor()[0], to_rgba("0.6"))
    scale = 1000.0 * 9.81 * 0.05                       # rho g H of the 5 cm channel
    (front,) = by_count[int((k == INFLOW).sum())]
    assert np.allclose(np.asarray(front.get_array()), f["pressure"][k == INFLOW] / scale)
    assert front.norm.vmin == 0 and front.norm.vmax == 1
    (back,) = by_count[int((k == INFLOW_BACK).sum())]
    assert np.allclose(back.get_facecolor()[0], to_rgba(plot.INFLOW_BACK_COLOUR))
    (lg,) = _keys_clear_of_the_data(fig)
    texts = " | ".join(t.get_text() for t in lg.get_texts())
    for word in ("fluid", "inflow row, in the PPE", "inflow rows behind", "walls"):
        assert word in texts, texts


def test_probe_history_axes_name_quantity_and_unit(tmp_path, monkeypatch):
    """probes.png: each axis names its column, what it measures and its unit (a flux in
    m^2/s, a count in particles, a probe in Pa), the case is named, and the key sits
    clear of the panels and of the title."""
    import yaml
    from pmps import plot
    from pmps.case import load
    run = tmp_path / "run"
    run.mkdir()
    case = load(ROOT / "cases" / "channel.yaml").to_dict()
    (run / "case.yaml").write_text(yaml.safe_dump(case, sort_keys=False))
    cols = ["p_bed"] + [m["name"] for m in case["monitors"]]
    t = np.linspace(0.0, 0.1, 11)
    (run / "probes.csv").write_text("time," + ",".join(cols) + "\n" + "".join(
        f"{a:.6g}," + ",".join(f"{1 + a + i:.6g}" for i in range(len(cols))) + "\n" for a in t))
    seen = {}
    monkeypatch.setattr(plot, "_save", lambda fig, o, name: seen.setdefault(name, fig))
    plot.plot_histories([str(run)], str(tmp_path))
    fig = seen["probes.png"]
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["p_bed: pressure [Pa]", "q_in: flux [m^2/s]", "q_out: flux [m^2/s]",
                      "h_mid: surface elevation [m]", "created: created [particles]",
                      "removed: removed [particles]", "lost: removed [particles]"]
    title = fig.axes[0].title
    assert "channel" in title.get_text()
    (key,) = _keys_clear_of_the_data(fig)
    r = fig.canvas.get_renderer()
    assert not key.get_window_extent(r).overlaps(title.get_window_extent(r))
