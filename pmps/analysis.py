"""Figures of merit computed from a run directory (tests, benchmarks, plots).

Reads only the files a run writes (probes.csv, state.h5), serially.
"""
from __future__ import annotations

import os

import numpy as np

from .io.hdf5 import read_frames
from .particles import is_fluid


def read_probes(run_dir):
    """probes.csv as a dict of column name -> array."""
    d = np.genfromtxt(os.path.join(run_dir, "probes.csv"), delimiter=",", names=True)
    d = np.atleast_1d(d)
    return {k: np.asarray(d[k], dtype=float) for k in d.dtype.names}


def hydrostatic_figures(run_dir, depth, probe="A", window=(0.5, 2.0), rho=1000.0, g=9.81,
                        field_time=None):
    """Still-tank figures, all relative to rho g H (H = ``depth``, the water block height):

    - ``probe_mean``: mean of the probe's pressure over ``window`` / rho g H;
    - ``probe_std``: its standard deviation over the window / rho g H;
    - ``field_rms``: RMS over all fluid particles of p - rho g (H - y) at the frame
      nearest ``field_time`` (default: the last frame) / rho g H (one snapshot);
    - ``field_rms_mean``: the same RMS averaged over the frames inside ``window`` (the
      field oscillates, so one snapshot's value varies between runs);
    - ``max_fluid_speed`` [m/s] at that frame and ``rms_fluid_speed_mean`` [m/s], the
      RMS fluid speed averaged over the frames inside the window.
    """
    ref = rho * g * depth
    pr = read_probes(run_dir)
    t, pa = pr["time"], pr[probe]
    m = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    times = np.array([f["time"] for f in frames])
    fr = frames[-1] if field_time is None else frames[int(np.argmin(abs(times - field_time)))]

    def field(f):
        fl = is_fluid(f["kind"])
        dev = f["pressure"][fl] - rho * g * (depth - f["position"][fl, -1])
        speed = np.sqrt((f["velocity"][fl] ** 2).sum(axis=1))
        return float(np.sqrt(np.mean(dev ** 2)) / ref), speed

    rms, speed = field(fr)
    inside = [field(f) for f, tf in zip(frames, times)
              if window[0] - 1e-9 <= tf <= window[1] + 1e-9]
    return {
        "probe_mean": float(pa[m].mean() / ref),
        "probe_std": float(pa[m].std() / ref),
        "field_rms": rms,
        "field_rms_mean": float(np.mean([r for r, _ in inside])) if inside else float("nan"),
        "field_time": fr["time"],
        "samples": int(m.sum()),
        "max_fluid_speed": float(speed.max()),
        "rms_fluid_speed_mean": (float(np.mean([np.sqrt(np.mean(v ** 2)) for _, v in inside]))
                                 if inside else float("nan")),
    }


def fluid_motion(run_dir, l0, rho=1000.0, cell=None):
    """The fluid's motion in every frame of a run, for still-water checks: a dict of arrays
    ``time``, ``kinetic_energy`` (sum of rho l0^d |u|^2 / 2 [J, per metre in 2D]),
    ``rms_speed`` and ``max_speed`` [m/s]; with ``cell`` [m] also ``jitter``, the RMS speed
    left after subtracting each square cell's mean velocity (particle-scale motion), and
    ``coherent``, the RMS of those cell means."""
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    out = {k: [] for k in ("time", "kinetic_energy", "rms_speed", "max_speed", "jitter",
                           "coherent")}
    for f in frames:
        fl = is_fluid(f["kind"])
        u, x = f["velocity"][fl], f["position"][fl]
        s2 = (u ** 2).sum(axis=1)
        out["time"].append(f["time"])
        out["kinetic_energy"].append(0.5 * rho * l0 ** x.shape[1] * s2.sum())
        out["rms_speed"].append(np.sqrt(s2.mean()) if len(s2) else 0.0)
        out["max_speed"].append(np.sqrt(s2.max()) if len(s2) else 0.0)
        if cell is not None and len(s2):
            _, key = np.unique(np.floor(x / cell).astype(np.int64), axis=0,
                               return_inverse=True)
            key = key.ravel()
            counts = np.bincount(key)
            mean = np.stack([np.bincount(key, u[:, a]) / counts for a in range(u.shape[1])],
                            axis=1)[key]
            out["jitter"].append(np.sqrt(((u - mean) ** 2).sum(axis=1).mean()))
            out["coherent"].append(np.sqrt((mean ** 2).sum(axis=1).mean()))
    if cell is None:
        del out["jitter"], out["coherent"]
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def speed_map(run_dir, cell, t_from=0.0, lower=None):
    """Where the fluid moves: the RMS speed [m/s] of the fluid particles in each square
    (cubic) cell of side ``cell`` [m], over every frame at t >= ``t_from``.  The cells are
    counted from ``lower`` (default: the lowest fluid coordinate of those frames).
    Returns a dict: ``lower`` (d,), ``cell``, ``rms`` (one axis per dimension, x first;
    nan where no fluid particle came) and ``samples`` (particle-frames per cell)."""
    frames = [f for f in read_frames(os.path.join(run_dir, "state.h5")) if f["time"] >= t_from]
    if not frames:
        raise ValueError(f"{run_dir}: no frame at t >= {t_from}")
    xs, us = [], []
    for f in frames:
        fl = is_fluid(f["kind"])
        xs.append(f["position"][fl])
        us.append(f["velocity"][fl])
    x, u = np.concatenate(xs), np.concatenate(us)
    low = x.min(axis=0) if lower is None else np.asarray(lower, dtype=float)
    k = np.floor((x - low) / cell).astype(np.int64)
    keep = (k >= 0).all(axis=1)
    k, s2 = k[keep], (u[keep] ** 2).sum(axis=1)
    shape = tuple(k.max(axis=0) + 1) if len(k) else (0,) * x.shape[1]
    flat = np.ravel_multi_index(k.T, shape)
    size = int(np.prod(shape))
    samples = np.bincount(flat, minlength=size)
    total = np.bincount(flat, s2, minlength=size)
    with np.errstate(invalid="ignore"):
        rms = np.sqrt(total / samples)
    return {"lower": low, "cell": float(cell), "rms": rms.reshape(shape),
            "samples": samples.reshape(shape)}


def monitor_reference_error(run_dir, case_dict, name, z_max=None, g=9.81):
    """RMS error of a monitor against the reference data its case names (dimensionless).

    The simulated history is interpolated to the reference times.  Reference points
    with a dimensionless value above ``z_max`` are left out (for the front: the tank end,
    4a, stops the simulated surge; the experiment's tank was longer).  Returns a dict with
    the unshifted RMS error, the reference points used, and the best time shift with
    its RMS (reported, never applied silently).
    """
    from .references import for_monitor
    mon = next(m for m in case_dict["monitors"] if m["name"] == name)
    ref = for_monitor(mon)
    a = mon["scale"]
    pr = read_probes(run_dir)
    ts, zs = ref.scale(pr["time"], pr[name], a, g)
    tr, zr = ref.load()
    use = (tr > 0) & (tr <= ts.max())
    if z_max is not None:
        use &= zr <= z_max
    tr, zr = tr[use], zr[use]
    good = np.isfinite(zs)

    def rms(shift):
        return float(np.sqrt(np.mean((np.interp(tr + shift, ts[good], zs[good]) - zr) ** 2)))

    shifts = np.linspace(-0.5, 0.5, 201)
    errs = [rms(s) for s in shifts]
    k = int(np.argmin(errs))
    sim = np.interp(tr, ts[good], zs[good])
    return {"rms": rms(0.0), "points": int(len(tr)), "best_shift": float(shifts[k]),
            "rms_best_shift": float(errs[k]), "mean_signed": float(np.mean(sim - zr)),
            "reference": ref.file}


def floor_pressure_ratio(run_dir, probe, x, l0, window, floor=0.0, rho=1000.0, g=9.81,
                         gap=1.5):
    """A floor probe against the water above it, both averaged over ``window`` (t0, t1):
    mean of the probe's pressure / (rho g mean depth), the depth at each frame being the
    top of the water column within l0 of ``x`` (along axis 0) connected to the floor at
    height ``floor`` (no empty stretch over ``gap`` l0; plus l0/2), from the state.h5
    frames.  Sloshing water is not at rest, so only a time mean can be compared with
    hydrostatics.
    Returns (ratio, mean pressure [Pa], mean depth [m])."""
    from .monitors import connected_extent
    pr = read_probes(run_dir)
    t = pr["time"]
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    if not sel.any():
        raise ValueError(f"floor_pressure_ratio: no probe rows in the window {window} "
                         f"(the run covers {t[0]:.3g}-{t[-1]:.3g} s)")
    depths = []
    for f in read_frames(os.path.join(run_dir, "state.h5")):
        if window[0] - 1e-9 <= f["time"] <= window[1] + 1e-9:
            fl = is_fluid(f["kind"])
            col = fl & (np.abs(f["position"][:, 0] - x) < l0)
            top = connected_extent(f["position"][col, -1], floor, gap * l0)
            depths.append(top + 0.5 * l0 - floor)
    depth = float(np.mean(depths)) if depths else float("nan")
    p = float(pr[probe][sel].mean())
    return p / (rho * g * depth), p, depth


def running_mean(t, v, window):
    """The mean of the samples v within ``window``/2 seconds of each time t (centred; the
    samples, not the time, are averaged, so uneven steps count as samples)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    c = np.concatenate([[0.0], np.cumsum(v)])
    lo = np.searchsorted(t, t - window / 2)
    hi = np.searchsorted(t, t + window / 2, side="right")
    return (c[hi] - c[lo]) / np.maximum(hi - lo, 1)


def high_pass_rms(t, v, window):
    """RMS of v minus its running mean over ``window`` seconds (pressure noise of a probe)."""
    t, v = np.asarray(t), np.asarray(v)
    if len(t) < 3:
        return float("nan")
    return float(np.sqrt(np.mean((v - running_mean(t, v, window)) ** 2)))


def impact_figures(t, v, impact, plateau=None, smooth=0.005, rise=0.9):
    """Figures of one history v(t) (a wall probe's pressure, a wall force) over an impact:
    ``impact`` = (t0, t1), the window of the impact [s]; ``plateau`` = (t2, t3), a window
    where it holds a level (the run-up), or None.  Returns a dict:

    - peak, t_peak: the sample of largest magnitude in the impact window (its sign kept);
    - t_rise: the first time in the window |v| reaches ``rise`` |peak| (the rise's end; a
      load whose maximum is a plateau has a t_peak the plateau's noise picks, a t_rise not);
    - jump: the largest step-to-step change |v[k+1] - v[k]| within the window over |peak|
      (a spike of one sample scores about 1, a resolved rise well below);
    - peak_smooth: the peak of the ``smooth``-second running mean over the window;
    - noise: the RMS about that running mean over the window;
    - impulse: the integral of v over the window (trapezoids);
    - plateau: the mean of the samples in the plateau window (nan without one)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    w = (t >= impact[0]) & (t <= impact[1])
    out = dict(peak=float("nan"), t_peak=float("nan"), t_rise=float("nan"), jump=float("nan"),
               peak_smooth=float("nan"), noise=float("nan"), impulse=float("nan"),
               plateau=float("nan"))
    if w.sum() >= 2:
        tw, vw = t[w], v[w]
        k = int(np.argmax(np.abs(vw)))
        peak = float(vw[k])
        mean = running_mean(tw, vw, smooth)
        out.update(peak=peak, t_peak=float(tw[k]),
                   t_rise=float(tw[np.argmax(np.abs(vw) >= rise * abs(peak))]),
                   jump=float(np.abs(np.diff(vw)).max() / abs(peak)) if peak else float("nan"),
                   peak_smooth=float(mean[np.argmax(np.abs(mean))]),
                   noise=float(np.sqrt(np.mean((vw - mean) ** 2))),
                   impulse=float(np.sum(0.5 * (vw[1:] + vw[:-1]) * np.diff(tw))))
    if plateau is not None:
        m = (t >= plateau[0]) & (t <= plateau[1])
        if m.any():
            out["plateau"] = float(v[m].mean())
    return out


def water_level(frame, l0):
    """The free surface's elevation in a frame of still water [m]: the median over the
    lattice columns of the highest fluid particle, plus l0/2 (the half-cell above it)."""
    x = frame["position"][is_fluid(frame["kind"])]
    cols = np.round(x[:, 0] / l0).astype(np.int64)
    order = np.lexsort((x[:, -1], cols))
    last = np.r_[np.flatnonzero(np.diff(cols[order])), len(order) - 1]
    return float(np.median(x[order[last], -1])) + 0.5 * l0


def wall_hydrostatic_mean(frames, l0, rho=1000.0, g=9.81, min_depth=0.0):
    """wall_hydrostatic of the frames' mean: each wall particle's pressure averaged over
    ``frames`` (walls do not move: matched by id) against rho g times its mean depth;
    also ``worst_frame``, the largest per-frame ``worst``."""
    from .particles import WALL, is_wall_row
    ids = None
    p_sum, level_sum = None, 0.0
    for f in frames:
        w = is_wall_row(f["kind"])
        order = np.argsort(f["id"][w])
        p = f["pressure"][w][order]
        if ids is None:
            ids, x = f["id"][w][order], f["position"][w][order]
            p_sum = np.zeros(len(ids))
        p_sum += p
        level_sum += water_level(f, l0)
    mean = {"position": x, "pressure": p_sum / len(frames),
            "kind": np.full(len(ids), WALL, np.int8)}
    level = level_sum / len(frames)
    out = _wall_figures(mean, level, l0, rho, g, min_depth)
    out["worst_frame"] = max(wall_hydrostatic(f, l0, rho, g, min_depth)["worst"] for f in frames)
    return out


def wall_hydrostatic(frame, l0, rho=1000.0, g=9.81, min_depth=0.0):
    """Wall particles of still water against rho g (depth), depth = water_level - y: a
    dict with ``level`` [m], ``count`` (wall particles deeper than ``min_depth``),
    ``worst`` (the largest |P / rho g depth - 1| among them), ``worst_at`` (its position),
    ``worst_depth`` [m] and ``max_dev`` (the largest |P - rho g depth| / rho g H, H the
    deepest wall particle's depth)."""
    return _wall_figures(frame, water_level(frame, l0), l0, rho, g, min_depth)


def _wall_figures(frame, level, l0, rho, g, min_depth):
    from .particles import is_wall_row
    x, p = frame["position"], frame["pressure"]
    w = is_wall_row(frame["kind"]) & (level - x[:, -1] > min_depth)
    depth = level - x[w, -1]
    ref = rho * g * depth
    rel = p[w] / ref - 1.0
    j = int(np.argmax(np.abs(rel)))
    return {"level": level, "count": int(w.sum()), "worst": float(abs(rel[j])),
            "worst_at": x[w][j].tolist(), "worst_depth": float(depth[j]),
            "max_dev": float(np.abs(p[w] - ref).max() / (rho * g * depth.max()))}


def mass_balance(run_dir, window, l0, q_in="q_in", q_out="q_out", created="created",
                 removed="removed"):
    """An open channel's balance over ``window`` = (t0, t1) [s] from its gauges (monitor
    columns of probes.csv) and frames, per metre of width:

    - ``q_in``, ``q_out``: the flux gauges' means over the window [m^2/s];
    - ``q_created``, ``q_removed``: the particles the inlet made and the outlet removed
      in the window times l0^2, over its length [m^2/s];
    - ``volume_start``, ``volume_end``: fluid particles times l0^2 in the frames nearest
      t0 and t1 [m^2], and ``volume_drift`` their difference over the window [m^2/s].
    """
    pr = read_probes(run_dir)
    t = pr["time"]
    m = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    i0, i1 = np.flatnonzero(m)[[0, -1]]
    span = t[i1] - t[i0]
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    times = np.array([f["time"] for f in frames])
    f0, f1 = (frames[int(np.argmin(np.abs(times - w)))] for w in window)
    v0, v1 = (float(is_fluid(f["kind"]).sum()) * l0 ** 2 for f in (f0, f1))
    return {"q_in": float(pr[q_in][m].mean()), "q_out": float(pr[q_out][m].mean()),
            "q_created": (pr[created][i1] - pr[created][i0]) * l0 ** 2 / span,
            "q_removed": (pr[removed][i1] - pr[removed][i0]) * l0 ** 2 / span,
            "volume_start": v0, "volume_end": v1,
            "volume_drift": (v1 - v0) / max(f1["time"] - f0["time"], 1e-300)}


def steady_balance(run_dir, l0, q_inlet, length=1.0, tol=0.02, step=0.1, level=None,
                   level_tol=0.01, **columns):
    """The first window [t, t + length] (t on a ``step`` grid) over which an open flow
    balances: the outflow gauge's mean within ``tol`` of the inflow gauge's over the
    window and within 2 ``tol`` over each of its halves (a window that straddles the
    start-up's overshoot can balance on average), the particles the outlet removed
    (times l0^2, per second) within ``tol`` of the inlet's discharge ``q_inlet``
    [m^2/s] (the created count moves in whole rows: it is reported, not tested), and the
    water's volume changing by less than ``tol`` q_inlet per second (the frames nearest
    the window's ends); with ``level`` (a gauge column, e.g. a head) also that gauge's
    means over the two halves within ``level_tol`` of each other (a reservoir still
    draining its start-up can pass its fluxes on balance).  Returns (t, mass_balance of
    that window) or (None, the last window's) when no window balances; ``columns`` name
    the gauges as mass_balance takes them."""
    pr = read_probes(run_dir)
    end = pr["time"][-1]
    q_in, q_out = columns.get("q_in", "q_in"), columns.get("q_out", "q_out")

    def halves_balance(t0):
        levels = []
        for a in (t0, t0 + 0.5 * length):
            m = (pr["time"] >= a - 1e-9) & (pr["time"] <= a + 0.5 * length + 1e-9)
            if abs(pr[q_out][m].mean() / pr[q_in][m].mean() - 1) >= 2 * tol:
                return False
            if level is not None:
                levels.append(np.nanmean(pr[level][m]))
        return level is None or abs(levels[1] / levels[0] - 1) < level_tol

    t, last = 0.0, None
    while t + length <= end + 1e-9:
        mb = mass_balance(run_dir, (t, t + length), l0, **columns)
        last = mb
        if (abs(mb["q_out"] / mb["q_in"] - 1) < tol
                and abs(mb["q_removed"] / q_inlet - 1) < tol
                and abs(mb["volume_drift"]) < tol * q_inlet and halves_balance(t)):
            return t, mb
        t = round(t + step, 9)
    return None, last


# ---------------------------------------------------------------------------
# Verification against exact solutions (cases/verify, docs/validation.md)
# ---------------------------------------------------------------------------
def observed_order(h, err):
    """The observed order of convergence of errors ``err`` at resolutions ``h``: the
    least-squares slope of log err against log h (two points: their slope)."""
    h, err = np.log(np.asarray(h, float)), np.log(np.asarray(err, float))
    return float(np.polyfit(h, err, 1)[0])


def poiseuille_exact(y, t, force, nu, width, terms=200):
    """Start-up of plane Poiseuille flow between plates y = 0 and y = width under the body
    force ``force`` from rest (Morris et al. 1997, eq. 21) [m/s]."""
    y = np.asarray(y, float)
    u = force / (2.0 * nu) * y * (width - y)
    for n in range(terms):
        m = 2 * n + 1
        u -= (4.0 * force * width ** 2 / (nu * np.pi ** 3 * m ** 3)
              * np.sin(np.pi * y * m / width) * np.exp(-m * m * np.pi ** 2 * nu * t / width ** 2))
    return u


def couette_exact(y, t, v0, nu, width, terms=400):
    """Start-up of plane Couette flow, plate y = 0 fixed, y = width moved at v0 from t = 0
    (Morris et al. 1997, eq. 22) [m/s]."""
    y = np.asarray(y, float)
    u = v0 * y / width
    for n in range(1, terms + 1):
        u += (2.0 * v0 / (n * np.pi) * (-1) ** n * np.sin(n * np.pi * y / width)
              * np.exp(-nu * n * n * np.pi ** 2 * t / width ** 2))
    return u


def frame_at(frames, t):
    """(the frame nearest t, its time)."""
    times = np.array([f["time"] for f in frames])
    k = int(np.argmin(np.abs(times - t)))
    return frames[k], float(times[k])


def profile_errors(run_dir, exact, times, u_max, lower=0.0):
    """Start-up flows: at the frame nearest each of ``times``, the RMS over the fluid
    particles of u_x - exact(y - lower, t), divided by ``u_max``.  {time: error}."""
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    out = {}
    for t in times:
        f, tf = frame_at(frames, t)
        fl = is_fluid(f["kind"])
        y = f["position"][fl, 1] - lower
        err = f["velocity"][fl, 0] - exact(y, tf)
        out[float(t)] = float(np.sqrt(np.mean(err ** 2)) / u_max)
    return out


def elliptical_drop_exact(tau, alpha0=1.0, dtau=1.0e-4):
    """The elliptical drop's (a/R, b/R, A/A0, p0/(rho A0^2 R^2)) at tau = A0 t, by RK4 of
    da/dt = A a, db/dt = -A b, dA/dt = A^2 (b^2 - a^2)/(a^2 + b^2) (Monaghan 1994)."""
    def rhs(s):
        a, b, A = s
        return np.array([A * a, -A * b, A * A * (b * b - a * a) / (a * a + b * b)])
    s = np.array([1.0, 1.0, alpha0])
    n = max(1, int(round(tau / dtau)))
    h = tau / n
    for _ in range(n):
        k1 = rhs(s); k2 = rhs(s + 0.5 * h * k1); k3 = rhs(s + 0.5 * h * k2); k4 = rhs(s + h * k3)
        s = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    a, b, A = s
    return a, b, A, A * A * a * a * b * b / (a * a + b * b)


def drop_semi_axes(x, l0):
    """Semi-axes (along x, along y) of a drop of particles x (N, 2), from second moments:
    a uniform ellipse has <x^2> = a^2/4; each particle stands for an l0 x l0 cell (its own
    moment l0^2/12)."""
    c = x - x.mean(axis=0)
    return tuple(2.0 * np.sqrt((c ** 2).mean(axis=0) + l0 * l0 / 12.0))


def elliptical_drop_figures(run_dir, radius, a0, l0, t=None, rho=1000.0):
    """At the frame nearest t (default the last): the semi-axes a, b against the exact
    ones (relative errors), a b / R^2 - 1, and the centre pressure (the mean over the
    fluid within 2 l0 of the centre) against p0(t), relative."""
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    f, tf = (frames[-1], frames[-1]["time"]) if t is None else frame_at(frames, t)
    fl = is_fluid(f["kind"])
    x = f["position"][fl]
    a, b = drop_semi_axes(x, l0)
    ae, be, _, p0e = elliptical_drop_exact(a0 * tf)
    ae, be, p0e = ae * radius, be * radius, p0e * rho * a0 ** 2 * radius ** 2
    centre = np.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=1)) < 2.0 * l0
    p0 = float(f["pressure"][fl][centre].mean())
    return {"time": tf, "a": float(a), "b": float(b), "a_exact": ae, "b_exact": be,
            "a_error": float(a / ae - 1.0), "b_error": float(b / be - 1.0),
            "ab_error": float(a * b / radius ** 2 - 1.0),
            "p0": p0, "p0_exact": p0e, "p0_error": float(p0 / p0e - 1.0)}


def decay_rate(t, e, window=None):
    """The exponential decay rate [1/s] of a positive series e(t): minus the
    least-squares slope of log e over ``window`` (t0, t1) (default all of it)."""
    t, e = np.asarray(t, float), np.asarray(e, float)
    m = np.ones(len(t), bool) if window is None else (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    return float(-np.polyfit(t[m], np.log(e[m]), 1)[0])


def taylor_green_figures(run_dir, nu, length, column="ke", window=None):
    """Taylor-Green vortex: the decay rate of the kinetic energy (monitor ``column``)
    over ``window`` against the exact 4 nu k^2 (k = 2 pi / length): {rate, exact,
    rate_error (relative), ke_end_error (the last value against e0 exp(-4 nu k^2 t))}."""
    pr = read_probes(run_dir)
    t, e = pr["time"], pr[column]
    exact = 4.0 * nu * (2.0 * np.pi / length) ** 2
    rate = decay_rate(t, e, window)
    return {"rate": rate, "exact": exact, "rate_error": rate / exact - 1.0,
            "ke_end_error": float(e[-1] / (e[0] * np.exp(-exact * t[-1])) - 1.0),
            "time": float(t[-1])}


# the times Morris et al. (1997) tabulate (pmps/data/morris_1997_*.csv) [s]
STARTUP_TIMES = (0.0225, 0.045, 0.1125, 0.225, 1.0)


# the cases of cases/verify, told apart by the case's name
VERIFICATION_CASES = ("elliptical_drop", "poiseuille", "couette", "taylor_green")


def verification_setup(case):
    """What a verification case's exact solution needs, read from its case dict (a run's
    case.yaml): a dict with ``name``, ``l0``, ``nu``; the drop's ``radius``, ``a0``; the
    vortex's ``length`` (the box along x); the start-up flows' ``lower`` and ``width`` (the
    fluid between the plates), ``u_max``, ``exact(y, t)`` (y above the lower plate) and
    ``times`` (Morris et al.'s, up to the run's end).  None for any other case."""
    name = case["name"]
    if name not in VERIFICATION_CASES:
        return None
    out = {"name": name, "l0": case["particles"]["l0"], "nu": case["physics"]["viscosity"]}
    b, nu = case["fluid"][0], out["nu"]
    if name == "elliptical_drop":
        out.update(radius=b["radii"][0], a0=b["velocity_gradient"][0][0])
    elif name == "taylor_green":
        out["length"] = case["domain"]["upper"][0] - case["domain"]["lower"][0]
    else:
        lower, width = b["lower"][1], b["upper"][1] - b["lower"][1]
        if name == "poiseuille":
            force = case["physics"]["gravity"][0]
            u_max = force * width ** 2 / (8.0 * nu)
            exact = (lambda y, t: poiseuille_exact(y, t, force, nu, width))
        else:
            v0 = max((w["velocity"][0] for w in case["walls"] if w.get("velocity")), key=abs)
            u_max = abs(v0)
            exact = (lambda y, t: couette_exact(y, t, v0, nu, width))
        out.update(lower=lower, width=width, u_max=u_max, exact=exact,
                   times=[t for t in STARTUP_TIMES if t <= case["time"]["end"] + 1e-9])
    return out


def verification_figures(run_dir):
    """The error figures of a run of one of cases/verify (:func:`verification_setup`).
    Start-up flows: {'errors': {t: L2 error / u_max}, 'u_max'}."""
    import yaml
    with open(os.path.join(run_dir, "case.yaml"), encoding="utf-8") as f:
        case = yaml.safe_load(f)
    v = verification_setup(case)
    if v is None:
        raise ValueError(f"{case['name']}: not a verification case (cases/verify)")
    if v["name"] == "elliptical_drop":
        return elliptical_drop_figures(run_dir, v["radius"], v["a0"], v["l0"],
                                       rho=case["physics"]["density"])
    if v["name"] == "taylor_green":
        return taylor_green_figures(run_dir, v["nu"], v["length"])
    return {"errors": profile_errors(run_dir, v["exact"], v["times"], v["u_max"], v["lower"]),
            "u_max": v["u_max"]}
