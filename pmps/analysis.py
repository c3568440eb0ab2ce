"""Figures of merit computed from a run directory (tests, benchmarks, plots).

Reads only the files a run writes (probes.csv, state.h5), serially.
"""
from __future__ import annotations

import os

import numpy as np

from .io.hdf5 import read_frames
from .particles import FLUID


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
      nearest ``field_time`` (default: the last frame) / rho g H.
    """
    ref = rho * g * depth
    pr = read_probes(run_dir)
    t, pa = pr["time"], pr[probe]
    m = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    frames = read_frames(os.path.join(run_dir, "state.h5"))
    times = np.array([f["time"] for f in frames])
    fr = frames[-1] if field_time is None else frames[int(np.argmin(abs(times - field_time)))]
    fl = fr["kind"] == FLUID
    y = fr["position"][fl, -1]
    dev = fr["pressure"][fl] - rho * g * (depth - y)
    return {
        "probe_mean": float(pa[m].mean() / ref),
        "probe_std": float(pa[m].std() / ref),
        "field_rms": float(np.sqrt(np.mean(dev ** 2)) / ref),
        "field_time": fr["time"],
        "samples": int(m.sum()),
        "max_fluid_speed": float(np.sqrt((fr["velocity"][fl] ** 2).sum(axis=1)).max()),
    }
