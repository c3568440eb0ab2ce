"""Small cases shared by the tests."""

import numpy as np


def small_tank(l0=0.01, width=0.2, depth=0.1, end=0.1, preset="original", **scheme):
    """A small hydrostatic tank case (dict); the original scheme (with its safeguards) unless
    another preset or scheme keys are given."""
    s = dict(preset=preset)
    s.update(scheme)
    return {
        "name": "tank",
        "domain": {"lower": [-0.06, -0.06], "upper": [width + 0.06, depth + 0.2]},
        "particles": {"l0": l0},
        "fluid": [{"lower": [0.0, 0.0], "upper": [width, depth]}],
        "walls": [{"type": "rectangle", "lower": [0.0, 0.0], "upper": [width, depth + 0.1],
                   "open_top": True}],
        "scheme": s,
        "time": {"end": end, "dt_max": 1.0e-3},
        "output": {"interval": 0.05, "progress": 0},
        "probes": [{"name": "A", "position": [width / 2, 0.0]}],
    }


from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def pmps_cli(*args):
    """``python -m pmps ARGS`` in a subprocess (the venv's python), from the repository."""
    import os
    import subprocess
    from conftest import venv_python
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return subprocess.run([venv_python(), "-m", "pmps", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=300)


class SerialDist:
    """The collective reductions of pmps.parallel's distributor, on one rank."""

    def max(self, v):
        return v

    def sum(self, v):
        return np.array(v, copy=True) if isinstance(v, np.ndarray) else v

    def gather(self, obj):
        return [obj]

    def bcast(self, obj):
        return obj
