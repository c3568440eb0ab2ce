"""PNG plots of one or more run directories (``python -m pmps plot RUN [RUN ...]``).

- ``probes.png``: the probe and monitor histories of every run on shared axes (original
  against improved scheme, like the paper's Fig. 5, when both runs are given);
- ``<monitor>.png``: each monitor whose case names reference data, in the reference's
  dimensionless form with the data overlaid (surge front against Martin & Moyce);
- ``noise_<run>.png``: each probe's history with its running mean (5 ms unless
  ``--window``) and the high-pass part, its RMS stated;
- ``snapshot_<run>_t<time>.png``: particles coloured by pressure at chosen times
  (the paper's Fig. 6): fluid and the inflow row in the PPE on one colour scale (the
  inflow row as triangles), the inflow rows behind it light blue, walls grey;
- for a case with curved walls (arc or path): ``surface_<run>.png``, the free surface
  (the top of the water along x, mean and range over the last third of the frames)
  against the walls, a spillway's nappe over its crest; ``wall_pressure_<run>.png``, the
  wall particles' pressure along each curved wall over the same frames, beside
  rho g (level - y) of still water;
- for a run of one of cases/verify: ``verify_<run>.png``, the run against its exact
  solution (the drop's outline and semi-axes, the vortex's kinetic energy, the start-up
  flows' velocity profiles at Morris et al.'s times).
"""
from __future__ import annotations

import os

import numpy as np
import yaml

from . import analysis
from .analysis import high_pass_rms, read_probes, running_mean, water_level
from .case.rules import fluid_bounds
from .io.hdf5 import read_frames
from .particles import INFLOW, INFLOW_BACK, is_fluid, is_inflow
from .references import DATA, REFERENCES, for_monitor


def _gravity(case):
    """|physics.gravity| of a run's case mapping [m/s^2] (0 without gravity)."""
    return float(np.linalg.norm(case["physics"]["gravity"]))


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# the snapshots' colour for the inflow rows behind the first (no pressure of their own)
INFLOW_BACK_COLOUR = "#9ecae1"


def _save(fig, out, name):
    """Lay out, write out/name as PNG, close; returns the path.  The saved area is fitted
    to what is drawn, so keys placed beside or below the axes are never cut off."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, dpi=120, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    return path


def run_label(run_dir):
    c = load_case(run_dir)
    l0 = c["particles"]["l0"] if "particles" in c else c["l0"]   # older runs: flat form
    return f"{os.path.basename(os.path.normpath(run_dir))} ({c['scheme']['preset']}, l0 = {l0 * 1000:g} mm)"


def load_case(run_dir):
    with open(os.path.join(run_dir, "case.yaml")) as f:
        return yaml.safe_load(f)


def plot_histories(runs, out):
    plt = _plt()
    data = [(run_label(r), read_probes(r)) for r in runs]
    cols = [k for k in data[0][1] if k != "time"]
    if not cols:
        return None
    fig, axes = plt.subplots(len(cols), 1, figsize=(8, 2.6 * len(cols)), sharex=True, squeeze=False)
    case = load_case(runs[0])
    units = _units(case)
    for ax, col in zip(axes[:, 0], cols):
        for label, d in data:
            if col in d:
                ax.plot(d["time"], d[col], lw=0.8, label=label)
        ax.set_ylabel(units.get(col, f"{col}: pressure [Pa]"), fontsize=9)
        ax.ticklabel_format(axis="y", useOffset=False)    # values as read, no "+1" offset
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(f"{case['name']}: probe pressures and monitors against time",
                         fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    # the key under the time axis, clear of every curve and of the title
    axes[-1, 0].legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=2,
                       borderaxespad=0.0)
    return _save(fig, out, "probes.png")


def plot_noise(run_dir, out, window=0.005):
    """Each probe's history of one run with its running mean over ``window`` seconds and
    the high-pass part (the history minus that mean), whose RMS is stated in Pa and in
    rho g H (H the deepest fluid region's height): ``noise_<run>.png``."""
    case = load_case(run_dir)
    names = [p["name"] for p in case.get("probes", [])]
    d = read_probes(run_dir)
    names = [n for n in names if n in d]
    if not names or len(d["time"]) < 3:
        return None
    plt = _plt()
    rho = case["physics"]["density"]
    g = _gravity(case) or 9.81
    H = max(hi[-1] - lo[-1] for lo, hi in map(fluid_bounds, case["fluid"]))
    scale = rho * g * H
    t = d["time"]
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 2.8 * len(names)), sharex=True,
                             squeeze=False)
    for ax, n in zip(axes[:, 0], names):
        v = d[n]
        mean = running_mean(t, v, window)
        rms = high_pass_rms(t, v, window)
        ax.plot(t, v, lw=0.6, c="C0", label=f"probe {n}")
        ax.plot(t, mean, lw=1.2, c="C1", label=f"running mean over {window * 1000:g} ms")
        ax.plot(t, v - mean, lw=0.6, c="C3", alpha=0.8, label="high-pass: probe - mean")
        ax.set_ylabel(f"{n}: pressure [Pa]")
        ax.set_title(f"{n}: high-pass RMS {rms:.4g} Pa = {rms / scale:.3g} rho g H over "
                     f"{t[0]:g}-{t[-1]:.3g} s", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))   # beside the data
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"{run_label(run_dir)}; rho g H = {scale:.4g} Pa (H = {H:g} m)", fontsize=10)
    name = os.path.basename(os.path.normpath(run_dir))
    return _save(fig, out, f"noise_{name}.png")


# what each monitor type measures and its unit (pmps.case.schema, monitors.type)
_MONITOR_LABELS = {"extent": "extent [m]", "elevation": "surface elevation [m]",
                   "flux": "flux [m^2/s]", "created": "created [particles]",
                   "removed": "removed [particles]", "density": "n*/n0 [-]"}


def _units(case):
    """The y-axis label of each monitor column: its name, what it measures, its unit
    (per metre of width in 2D); probes (not listed) are pressures [Pa]."""
    two_d = len(case["domain"]["lower"]) == 2
    u = {}
    for m in case.get("monitors", []):
        t = m["type"]
        if t == "force":
            what = (f"moment [N m{'/m' if two_d else ''}]" if m.get("moment") is not None
                    else f"force along axis {m.get('axis', 0)} [N{'/m' if two_d else ''}]")
        elif t == "kinetic_energy":
            what = f"kinetic energy [J{'/m' if two_d else ''}]"
        else:
            what = _MONITOR_LABELS.get(t, t)
        u[m["name"]] = f"{m['name']}: {what}"
    return u


def plot_references(runs, out, g=None):
    plt = _plt()
    paths = []
    case = load_case(runs[0])
    if g is None:
        g = _gravity(case) or 9.81
    for m in case.get("monitors", []):
        ref = for_monitor(m)
        if ref is None:
            continue
        if not os.path.isfile(os.path.join(DATA, ref.file)):
            print(f"pmps plot: {m['name']}: its reference {ref.file} is gone, not plotted")
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        tr, vr = ref.load()
        right = 1.02 * float(max(tr))          # the reference's span (and a margin)
        for r in runs:
            d = read_probes(r)
            if m["name"] not in d:
                continue
            t, v = ref.scale(d["time"], d[m["name"]], m["scale"], g)
            shown = t <= right                 # so the value axis fits what is shown
            ax.plot(t[shown], v[shown], lw=1.2, label=run_label(r))
        ax.plot(tr, vr, "ko", ms=4, mfc="none", label=ref.label)
        if m["name"] == "front" and m["reference"] in REFERENCES:
            ts = np.linspace(0, max(tr), 50)
            ax.plot(ts, 1 + 2 * ts, "k:", lw=0.8, label="Ritter (shallow water) Z = 1 + 2T")
            ax.set_ylim(0.8, 4.3)
        ax.set_xlim(left=0.0, right=right)
        ax.set_xlabel(ref.time_label)
        ax.set_ylabel(ref.value_label)
        ax.set_title(f"{case['name']}: {m['name']}, a = {m['scale']} m")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        paths.append(_save(fig, out, f"{m['name']}.png"))
    return paths


def plot_snapshots(run_dir, out, times, vmax=None):
    plt = _plt()
    from matplotlib.lines import Line2D
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    ft = np.array([f["time"] for f in frames])
    name = os.path.basename(os.path.normpath(run_dir))
    case = load_case(run_dir)
    rho = case["physics"]["density"]
    g = _gravity(case)
    fluid_y = [hi[-1] - lo[-1] for lo, hi in map(fluid_bounds, case["fluid"])]
    paths = []
    # the frame nearest each time, each frame once
    chosen = dict.fromkeys(int(np.argmin(abs(ft - t))) for t in times)
    # without gravity (the verification flows) the largest |P| of the frames shown
    free = max((float(np.abs(frames[i]["pressure"]).max()) for i in chosen), default=0.0)
    scale = vmax or (rho * g * max(fluid_y) if g > 0 else free or 1.0)
    unit = "rho g H" if g > 0 or vmax else "its largest value"
    # enough decimals in the file names that no two snapshots share one
    digits = 2
    while len({f"{ft[i]:.{digits}f}" for i in chosen}) < len(chosen) and digits < 9:
        digits += 1
    for i in chosen:
        f = frames[i]
        x, p, k = f["position"], f["pressure"], f["kind"]
        fl, water = is_fluid(k), is_fluid(k) | is_inflow(k)
        front, back = k == INFLOW, k == INFLOW_BACK      # the inflow row in the PPE, behind
        # the view: every particle across, up to a little above the water (not the top of a
        # tall wall); the figure's width follows it
        lo, hi = x.min(axis=0), x.max(axis=0)
        if water.any():
            hi[-1] = min(hi[-1], x[water, -1].max() + 0.1 * (hi[0] - lo[0]))
        span = np.maximum(hi - lo, 1e-12)
        w, h, ax_h = _snapshot_size(span[0] / span[-1])
        fig, ax = plt.subplots(figsize=(w, h))
        ax.scatter(x[~water, 0], x[~water, 1], s=2, c="0.6", marker="s",
                   label="walls (wall and dummy rows)")
        # pressure in units of rho g H (H the deepest region's height), a perceptual map;
        # the inflow row in the PPE on the same scale, the rows behind it (no pressure of
        # their own) light: where the water enters
        norm = dict(cmap="viridis", vmin=0, vmax=1)
        sc = ax.scatter(x[fl, 0], x[fl, 1], s=4, c=p[fl] / scale, **norm)
        keys = [("o", "C0", "none", 4, "fluid (colour: pressure)")]
        if front.any():
            ax.scatter(x[front, 0], x[front, 1], s=14, c=p[front] / scale, marker=">",
                       edgecolors="C3", linewidths=0.5, **norm)
            keys.append((">", "C0", "C3", 6, "inflow row, in the PPE (colour: pressure)"))
        if back.any():
            ax.scatter(x[back, 0], x[back, 1], s=6, c=INFLOW_BACK_COLOUR, marker="s")
            keys.append(("s", INFLOW_BACK_COLOUR, "none", 5, "inflow rows behind it (no PPE)"))
        keys.append(("s", "0.6", "none", 4, "walls (wall and dummy rows)"))
        fig.colorbar(sc, ax=ax, fraction=0.04, pad=0.02,
                     label=f"pressure / {unit}\n({unit} = {scale:.4g} Pa)")
        ax.set_aspect("equal")
        pad = 0.03 * span.max()
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[-1] - pad, hi[-1] + pad)
        ax.set_title(f"{run_label(run_dir)}, t = {f['time']:.3f} s")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        # the key below the axes, clear of the particles (0.45 in under the x label's top)
        ax.legend(handles=[Line2D([], [], ls="none", marker=m, mfc=c, mec=e, ms=ms, label=t)
                           for m, c, e, ms, t in keys],
                  fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.5 / ax_h),
                  ncol=len(keys), frameon=False, handletextpad=0.2, columnspacing=1.2)
        paths.append(_save(fig, out, f"snapshot_{name}_t{f['time']:.{digits}f}.png"))
    return paths


def _snapshot_size(aspect):
    """(width, height, axes height) [in] of a snapshot whose view is ``aspect`` = width /
    height: the axes fill the figure whether the domain is wide (a channel) or tall (a
    column), with room beside them for the colour bar and below for the key."""
    if aspect >= 1.0:
        ax_w = float(np.clip(4.5 * aspect, 4.5, 10.0))
        ax_h = max(ax_w / aspect, 2.0)     # the colour bar's label needs the height
    else:
        ax_h = 6.0
        ax_w = max(6.0 * aspect, 1.5)
    return ax_w + 2.0, ax_h + 1.7, ax_h


def _late_frames(run_dir):
    """The frames of the last third of the run (at least the last one)."""
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    t_end = frames[-1]["time"]
    return [f for f in frames if f["time"] >= 2.0 / 3.0 * t_end] or frames[-1:]


def _span(frames):
    """The time span of ``frames`` for a title: 't = a-b s (n frames)' or 't = a s'."""
    a, b = frames[0]["time"], frames[-1]["time"]
    if len(frames) == 1:
        return f"t = {a:.3g} s"
    return f"t = {a:.3g}-{b:.3g} s ({len(frames)} frames)"


def _curved_walls(case):
    return [i for i, w in enumerate(case.get("walls", [])) if w["type"] in ("arc", "path")]


def plot_surface(run_dir, out):
    """The water's top along x against the walls (cases with curved walls)."""
    case = load_case(run_dir)
    if not _curved_walls(case):
        return None
    plt = _plt()
    l0 = case["particles"]["l0"]
    frames = _late_frames(run_dir)
    tops = []
    for f in frames:
        x = f["position"][is_fluid(f["kind"])]
        col = np.round(x[:, 0] / l0).astype(np.int64)
        top = {}
        for c, y in zip(col, x[:, -1]):
            top[c] = max(top.get(c, -np.inf), y)
        tops.append(top)
    cols = sorted(set().union(*tops))
    xs = np.array(cols) * l0
    ys = np.array([[t.get(c, np.nan) for c in cols] for t in tops]) + 0.5 * l0
    f = frames[-1]
    kind = f["kind"]
    walls, inflow = ~is_fluid(kind) & ~is_inflow(kind), is_inflow(kind)
    lo, hi = f["position"].min(axis=0), f["position"].max(axis=0)
    span = np.maximum(hi - lo, 1e-12)
    fig, ax = plt.subplots(figsize=(float(np.clip(4.0 * span[0] / span[-1] + 1.5, 6, 14)), 5.0))
    ax.plot(f["position"][walls, 0], f["position"][walls, 1], "s", ms=1.5, c="0.4",
            label="wall particles")
    if inflow.any():
        ax.plot(f["position"][inflow, 0], f["position"][inflow, 1], "s", ms=1.5,
                c=INFLOW_BACK_COLOUR, label="inflow rows (where the water enters)")
    ax.fill_between(xs, np.nanmin(ys, axis=0), np.nanmax(ys, axis=0), color="C0", alpha=0.3,
                    lw=0, label="range over the frames")
    ax.plot(xs, np.nanmean(ys, axis=0), c="C0", lw=1.2,
            label=f"water top + l0/2, mean of {len(frames)} frames")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("elevation [m]")
    ax.set_title(f"{run_label(run_dir)}: free surface, {_span(frames)}")
    ax.grid(alpha=0.3)
    # the key below the axes: inside, it would cover the water or the walls
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4,
              frameon=False)
    name = os.path.basename(os.path.normpath(run_dir))
    return _save(fig, out, f"surface_{name}.png")


def plot_wall_pressure(run_dir, out):
    """The pressure along each curved wall (mean and range over the late frames)."""
    case = load_case(run_dir)
    curved = _curved_walls(case)
    if not curved:
        return None
    from .particles import is_wall_row
    plt = _plt()
    l0 = case["particles"]["l0"]
    rho = case["physics"]["density"]
    g = _gravity(case) or 9.81
    frames = _late_frames(run_dir)
    owner = _wall_index(case, l0)
    fig, axes = plt.subplots(len(curved), 1, figsize=(10, 3.6 * len(curved)), squeeze=False)
    for ax, i in zip(axes[:, 0], curved):
        ps, xw = [], None
        for f in frames:
            w = is_wall_row(f["kind"]) & (owner(f) == i)
            order = np.argsort(f["id"][w])           # ids run along the row
            if xw is None:
                xw = f["position"][w][order]
            ps.append(f["pressure"][w][order])
        p = np.array([q for q in ps if len(q) == len(xw)])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xw, axis=0), axis=1))])
        ax.fill_between(s, p.min(axis=0), p.max(axis=0), color="C0", alpha=0.3, lw=0,
                        label="range")
        ax.plot(s, p.mean(axis=0), c="C0", lw=1.2, label=f"wall pressure, mean of {len(p)} frames")
        top = int(np.argmax(xw[:, -1]))
        if 0 < top < len(xw) - 1:       # a crest: where the wall is highest
            ax.axvline(s[top], c="0.5", ls=":", lw=0.8,
                       label=f"the wall's highest point (a crest), y = {xw[top, -1]:.4g} m")
        level = water_level(frames[-1], l0)
        ax.plot(s, np.maximum(rho * g * (level - xw[:, -1]), 0.0), "k--", lw=0.8,
                label=f"rho g (level - y), still water at {level:.4g} m")
        ax.set_xlabel(f"distance along walls[{i}] from its first particle {np.round(xw[0], 4).tolist()} [m]")
        ax.set_ylabel("wall pressure [Pa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))   # beside the data
    axes[0, 0].set_title(f"{run_label(run_dir)}: pressure along the curved walls, {_span(frames)}")
    name = os.path.basename(os.path.normpath(run_dir))
    return _save(fig, out, f"wall_pressure_{name}.png")


def _wall_index(case, l0):
    """f(frame) -> which wall entry each particle of a frame belongs to (-1: fluid): the
    frame's /wall, or for frames written before it was stored, by matching the positions
    to the case's generated rows (walls do not move)."""
    tree = None

    def owner(frame):
        nonlocal tree
        if frame.get("wall") is not None:
            return frame["wall"]
        if tree is None:              # an older file: the case's geometry, once
            from scipy.spatial import cKDTree
            from .case import from_dict
            from .geometry import generate
            x, _, wall = generate(from_dict(case))
            tree = (cKDTree(x), wall)
        d, j = tree[0].query(frame["position"])
        out = np.where(d < 1e-6 * l0, tree[1][j], -1)
        out[is_fluid(frame["kind"])] = -1
        return out
    return owner


def plot_verification(run_dir, out):
    """verify_<run>.png for a run of cases/verify (analysis.verification_setup); None
    for any other case."""
    case = load_case(run_dir)
    v = analysis.verification_setup(case)
    if v is None:
        return None
    plt = _plt()
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    if v["name"] == "elliptical_drop":
        R, a0 = v["radius"], v["a0"]
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
        f = frames[-1]
        x = f["position"][is_fluid(f["kind"])]
        ae, be, _, _ = analysis.elliptical_drop_exact(a0 * f["time"])
        th = np.linspace(0.0, 2.0 * np.pi, 200)
        c = x.mean(axis=0)
        ax.plot(x[:, 0], x[:, 1], ".", ms=1.5, color="#3b528b", label="particles")
        ax.plot(c[0] + ae * R * np.cos(th), c[1] + be * R * np.sin(th), "k-", lw=1,
                label="exact (Monaghan 1994)")
        ax.plot(c[0] + R * np.cos(th), c[1] + R * np.sin(th), "k:", lw=0.8, label="t = 0")
        ax.set_aspect("equal")
        ax.set_title(f"t = {f['time'] * 1e3:.2f} ms (A0 t = {a0 * f['time']:.2f})")
        ax.legend(fontsize=8, loc="upper right")
        tau = a0 * np.array([g["time"] for g in frames])
        ab = np.array([analysis.drop_semi_axes(g["position"][is_fluid(g["kind"])], v["l0"])
                       for g in frames]) / R
        ts = np.linspace(0.0, tau[-1], 60)
        ex = np.array([analysis.elliptical_drop_exact(t)[:2] for t in ts])
        bx.plot(tau, ab[:, 0], "o", ms=4, mfc="none", label="a / R")
        bx.plot(tau, ab[:, 1], "s", ms=4, mfc="none", label="b / R")
        bx.plot(ts, ex[:, 0], "k-", lw=1, label="exact")
        bx.plot(ts, ex[:, 1], "k-", lw=1)
        bx.set_xlabel("A0 t")
        bx.set_ylabel("semi-axis / R")
        bx.grid(alpha=0.3)
        bx.legend(fontsize=8)
    elif v["name"] == "taylor_green":
        d = read_probes(run_dir)
        rate = 4.0 * v["nu"] * (2.0 * np.pi / v["length"]) ** 2
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.semilogy(d["time"], d["ke"] / d["ke"][0], lw=1.2, label=run_label(run_dir))
        ax.semilogy(d["time"], np.exp(-rate * d["time"]), "k--", lw=1,
                    label=f"exp(-4 nu k^2 t), 4 nu k^2 = {rate:.4g} 1/s")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("kinetic energy / its initial value")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    else:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ys = np.linspace(0.0, v["width"], 100)
        for k, t in enumerate(v["times"]):
            f, tf = analysis.frame_at(frames, t)
            fl = is_fluid(f["kind"])
            ax.plot(f["velocity"][fl, 0] * 1e6, (f["position"][fl, 1] - v["lower"]) * 1e3, ".",
                    ms=2, color=f"C{k}", label=f"t = {tf:g} s")
            ax.plot(v["exact"](ys, tf) * 1e6, ys * 1e3, "k-", lw=0.8)
        ax.set_xlabel("u_x [um/s] (lines: exact, Morris et al. 1997)")
        ax.set_ylabel("y above the lower plate [mm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{v['name']}: {run_label(run_dir)}")
    return _save(fig, out, f"verify_{os.path.basename(os.path.normpath(run_dir))}.png")


def main(argv):
    import argparse
    ap = argparse.ArgumentParser(prog="pmps plot", description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="run directories (the first sets the case)")
    ap.add_argument("--times", default=None,
                    help="snapshot times [s], comma separated (default: 4 spread over the run)")
    ap.add_argument("--out", default=None, help="where the PNGs go (default: the first run)")
    ap.add_argument("--window", type=float, default=0.005,
                    help="the running mean of the noise plots [s] (default 0.005)")
    args = ap.parse_args(argv)
    for r in args.runs:
        for f in ("case.yaml", "probes.csv", "state.h5"):
            if not os.path.exists(os.path.join(r, f)):
                print(f"pmps plot: {r} is not a run directory (no {f})")
                return 2
    out = args.out or args.runs[0]
    os.makedirs(out, exist_ok=True)
    if args.times:
        times = [float(t) for t in args.times.split(",")]
    else:
        t = read_probes(args.runs[0])["time"]
        # a case without probe rows (output.probe_interval 0): the last frame's time
        end = t[-1] if len(t) else read_frames(os.path.join(args.runs[0], "state.h5"))[-1]["time"]
        times = list(np.linspace(0, end, 5)[1:])
    written = [plot_histories(args.runs, out)] + plot_references(args.runs, out)
    for r in args.runs:
        written += plot_snapshots(r, out, times)
        written += [plot_noise(r, out, args.window), plot_surface(r, out),
                    plot_wall_pressure(r, out), plot_verification(r, out)]
    for p in written:
        if p:
            print(p)
    return 0
