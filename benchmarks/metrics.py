"""Figures of merit read from a run's directory; each guarded: a failed run gives None."""
from __future__ import annotations

import math
import os

import numpy as np

from pmps.analysis import hydrostatic_figures, high_pass_rms, monitor_reference_error, read_probes
from pmps.io.hdf5 import read_frames

from .fmt import finite
from .settings import B_SCALE, HYDRO_DEPTH, RHO


def order(e_coarse, e_fine, l_coarse, l_fine):
    """Observed order: slope of log(error) against log(l0) between two resolutions."""
    if not (finite(e_coarse) and finite(e_fine)) or e_coarse <= 0 or e_fine <= 0:
        return None
    return math.log(e_coarse / e_fine) / math.log(l_coarse / l_fine)


def case_dict(res):
    """The case a run used (its case.yaml)."""
    import yaml
    with open(os.path.join(res.dir, "case.yaml")) as fh:
        return yaml.safe_load(fh)


def guarded(fn, *a, **k):
    """``fn(*a, **k)``, or ``{'error': ...}`` if it raises."""
    try:
        return fn(*a, **k)
    except Exception as e:  # noqa: BLE001
        return {"error": f"{type(e).__name__}: {e}"}


def dam_metrics(res, noise_end=0.4):
    """Front and height error against Martin & Moyce, probe B noise, volume drift."""
    m = {}
    if not os.path.exists(os.path.join(res.dir, "probes.csv")):
        return m
    cd = guarded(case_dict, res)
    if "error" not in cd:
        fr = guarded(monitor_reference_error, res.dir, cd, "front", z_max=3.9)
        ht = guarded(monitor_reference_error, res.dir, cd, "height")
        m["front"] = fr.get("rms")
        m["front_shift"] = fr.get("best_shift")
        m["front_rms_shift"] = fr.get("rms_best_shift")
        m["front_points"] = fr.get("points")
        m["height"] = ht.get("rms")
    pr = guarded(read_probes, res.dir)
    if "error" not in pr and "time" in pr:
        t = pr["time"]
        if "B" in pr:
            sel = t <= noise_end + 1e-9
            m["noise_B"] = high_pass_rms(t[sel], pr["B"][sel], 0.02) / B_SCALE
        if "density" in pr:
            d = pr["density"][1:]                  # the t = 0 row is nan (no n* yet)
            d = d[np.isfinite(d)]
            m["density_drift"] = float(np.max(np.abs(d - 1.0))) if len(d) else None
        m["probes"] = pr
    s = res.summary
    m["penetration"] = (s.get("wall_penetration") or {}).get("max_count")
    m["reflections"] = s.get("wall_reflections")
    m["lost"] = s.get("particles_left_domain")
    res.metrics.update(m)
    return m


def hydro_metrics(res, window):
    """The still tank's probe and field figures over ``window``."""
    m = {}
    if not os.path.exists(os.path.join(res.dir, "state.h5")):
        return m
    h = guarded(hydrostatic_figures, res.dir, depth=HYDRO_DEPTH, window=window)
    if "error" not in h:
        m.update(h)
        m["mean_err"] = abs(h["probe_mean"] - 1.0)
    res.metrics.update(m)
    return m


def energy_metrics(res):
    """Kinetic energy 0.5 rho l0^d sum |u|^2 over fluid (kind 0) from the state.h5 frames."""
    m = {}
    p = os.path.join(res.dir, "state.h5")
    if not os.path.exists(p):
        return m
    try:
        import h5py
        with h5py.File(p, "r") as fh:
            l0, dim = float(fh.attrs["l0"]), int(fh.attrs["dim"])
        frames = read_frames(p)
    except Exception as e:  # noqa: BLE001
        m["ke_error"] = str(e)
        return m
    t = np.array([fr["time"] for fr in frames])
    ke = np.array([0.5 * RHO * l0 ** dim * float((fr["velocity"][fr["kind"] == 0] ** 2).sum())
                   for fr in frames])
    m["ke_t"], m["ke"] = t, ke
    if len(t) >= 3:
        half = 0.5 * t[-1]
        first, second = ke[(t > 0) & (t <= half)], ke[t > half]
        if len(first) and len(second):
            m["ke_first"], m["ke_second"] = float(first.max()), float(second.max())
            m["ke_ratio"] = m["ke_second"] / m["ke_first"] if m["ke_first"] > 0 else None
    res.metrics.update(m)
    return m
