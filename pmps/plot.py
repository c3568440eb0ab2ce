"""PNG plots of one or more run directories (``python -m pmps plot RUN [RUN ...]``).

- ``probes.png``: the probe and monitor histories of every run on shared axes (original
  against improved scheme, like the paper's Fig. 5, when both runs are given);
- ``<monitor>.png``: each monitor whose case names reference data, in the reference's
  dimensionless form with the data overlaid (surge front against Martin & Moyce);
- ``snapshot_<run>_t<time>.png``: particles coloured by pressure at chosen times
  (the paper's Fig. 6), walls grey.
"""
from __future__ import annotations

import os

import numpy as np
import yaml

from .analysis import read_probes
from .io.hdf5 import read_frames
from .particles import is_fluid
from .references import DATA, REFERENCES, for_monitor


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out, name):
    """Lay out, write out/name as PNG, close; returns the path."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, dpi=120)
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
    units = _units(load_case(runs[0]))
    for ax, col in zip(axes[:, 0], cols):
        for label, d in data:
            if col in d:
                ax.plot(d["time"], d[col], lw=0.8, label=label)
        ax.set_ylabel(f"{col} [{units.get(col, 'Pa')}]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    return _save(fig, out, "probes.png")


def _units(case):
    u = {}
    for m in case.get("monitors", []):
        u[m["name"]] = "m" if m["type"] == "extent" else "n/n0"
    return u


def plot_references(runs, out, g=None):
    plt = _plt()
    paths = []
    case = load_case(runs[0])
    if g is None:
        g = float(np.linalg.norm(case["physics"]["gravity"])) or 9.81
    for m in case.get("monitors", []):
        ref = for_monitor(m)
        if ref is None:
            continue
        if not os.path.isfile(os.path.join(DATA, ref.file)):
            print(f"pmps plot: {m['name']}: its reference {ref.file} is gone, not plotted")
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for r in runs:
            d = read_probes(r)
            if m["name"] not in d:
                continue
            t, v = ref.scale(d["time"], d[m["name"]], m["scale"], g)
            ax.plot(t, v, lw=1.2, label=run_label(r))
        tr, vr = ref.load()
        ax.plot(tr, vr, "ko", ms=4, mfc="none", label=ref.label)
        if m["name"] == "front" and m["reference"] in REFERENCES:
            ts = np.linspace(0, max(tr), 50)
            ax.plot(ts, 1 + 2 * ts, "k:", lw=0.8, label="Ritter (shallow water) Z = 1 + 2T")
            ax.set_ylim(0.8, 4.3)
        ax.set_xlim(left=0.0, right=min(ax.get_xlim()[1], 1.5 * float(max(tr))))
        ax.set_xlabel(ref.time_label)
        ax.set_ylabel(ref.value_label)
        ax.set_title(f"{m['name']}: a = {m['scale']} m")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        paths.append(_save(fig, out, f"{m['name']}.png"))
    return paths


def plot_snapshots(run_dir, out, times, vmax=None):
    plt = _plt()
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    ft = np.array([f["time"] for f in frames])
    name = os.path.basename(os.path.normpath(run_dir))
    case = load_case(run_dir)
    rho = case["physics"]["density"]
    g = float(np.linalg.norm(case["physics"]["gravity"])) or 9.81
    fluid_y = [b["upper"][-1] - b["lower"][-1] for b in case["fluid"]]
    scale = vmax or rho * g * max(fluid_y)
    paths = []
    # the frame nearest each time, each frame once
    chosen = dict.fromkeys(int(np.argmin(abs(ft - t))) for t in times)
    for i in chosen:
        f = frames[i]
        x, p, k = f["position"], f["pressure"], f["kind"]
        fl = is_fluid(k)
        # the view: every particle across, up to a little above the water (not the top of a
        # tall wall); the figure's width follows it
        lo, hi = x.min(axis=0), x.max(axis=0)
        if fl.any():
            hi[-1] = min(hi[-1], x[fl, -1].max() + 0.1 * (hi[0] - lo[0]))
        span = np.maximum(hi - lo, 1e-12)
        width = float(np.clip(4.5 * span[0] / span[-1] + 1.8, 5.0, 12.0))
        fig, ax = plt.subplots(figsize=(width, 4.5))
        ax.scatter(x[~fl, 0], x[~fl, 1], s=2, c="0.6", marker="s")
        sc = ax.scatter(x[fl, 0], x[fl, 1], s=4, c=p[fl], cmap="jet", vmin=0, vmax=scale)
        fig.colorbar(sc, ax=ax, label="pressure [Pa]")
        ax.set_aspect("equal")
        pad = 0.03 * span.max()
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[-1] - pad, hi[-1] + pad)
        ax.set_title(f"{run_label(run_dir)}, t = {f['time']:.3f} s")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        paths.append(_save(fig, out, f"snapshot_{name}_t{f['time']:.2f}.png"))
    return paths


def main(argv):
    import argparse
    ap = argparse.ArgumentParser(prog="pmps plot", description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", help="run directories (the first sets the case)")
    ap.add_argument("--times", default=None,
                    help="snapshot times [s], comma separated (default: 4 spread over the run)")
    ap.add_argument("--out", default=None, help="where the PNGs go (default: the first run)")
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
        end = read_probes(args.runs[0])["time"][-1]
        times = list(np.linspace(0, end, 5)[1:])
    written = [plot_histories(args.runs, out)] + plot_references(args.runs, out)
    for r in args.runs:
        written += plot_snapshots(r, out, times)
    for p in written:
        if p:
            print(p)
    return 0
