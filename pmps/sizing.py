"""The size check made before any particle is allocated: a case's particle count and the
memory each rank will need, estimated from the case alone (cheap), refused in one line
when over the machine's memory or ``--max-particles``.

Fluid: floor(L/l0) lattice points along each side of each region's bounding box; walls:
the length of each row (the wall surface offset behind it, one row plus the dummy rows)
/ l0, plus one per run between corners.
"""
from __future__ import annotations

import math
import os

import numpy as np

from .case import CaseError

# Peak resident memory per rank ~ FIXED + REPLICATED N + PER_PARTICLE N / ranks (N all
# particles).  Measured (peak RSS, /usr/bin/time -v, 3 steps of cases/hydrostatic.yaml on
# 1 rank): the slope between l0 = 2.5 and 1.25 mm (29k and 116k particles) is 5.2 kB per
# particle with the improved preset and 6.4 kB with the original one (dummy rows, re_lap
# 4); 2 ranks at 1.25 mm peak at 0.46 GiB each against 0.76 GiB on one.  REPLICATED: every
# rank generates all initial particles (geometry.generate: 141 B per particle measured at
# 723k particles); FIXED: Python, numba, PETSc and MPI loaded (0.18-0.23 GiB measured).
PER_PARTICLE = 6600
REPLICATED = 150
FIXED = 256 * 2 ** 20


def estimate(case) -> dict:
    """Estimated initial particle counts {'fluid', 'wall', 'dummy'} of a validated case
    (an upper bound: no overlap removed; a region counts its bounding box)."""
    from .boundaries.shapes import offset_polyline, wall_polyline
    from .case.rules import fluid_bounds
    from .stages.registry import get
    l0 = case.l0
    fluid = sum(math.prod(max(0, int(math.floor((hi - lo) / l0 + 1e-6)))
                          for lo, hi in zip(*fluid_bounds(b))) for b in case.fluid)
    rows = 1 + get("wall_model", case.scheme.wall_model).dummy_rows(case.scheme)
    # each row's length along its offset line (a curve's dense chain is cheap to build),
    # plus one particle per run between corners
    per_row = []
    for k in range(rows):
        n = 0.0
        for w in case.walls:
            row = offset_polyline(wall_polyline(w), (0.5 + k) * l0)
            a, b = row.segments()
            n += float(np.linalg.norm(b - a, axis=1).sum()) / l0 + row.corners.sum() + 1
        per_row.append(int(math.ceil(n)))
    return {"fluid": int(fluid), "wall": per_row[0], "dummy": int(sum(per_row[1:]))}


def bytes_per_rank(n_total, ranks) -> int:
    return int(FIXED + REPLICATED * n_total + PER_PARTICLE * n_total / max(1, ranks))


def machine_memory():
    """This machine's memory [bytes] (a cgroup's limit if lower), or None if unknown."""
    total = None
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        pass
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path) as f:
                limit = int(f.read().strip())
        except (OSError, ValueError):
            continue
        if limit > 0 and (total is None or limit < total):
            total = limit
    return total


def ranks_on_this_node(ranks):
    """How many of the run's ranks share this machine's memory (the launcher's count,
    else all of them)."""
    for var in ("OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "MPI_LOCAL_NRANKS",
                "SLURM_NTASKS_PER_NODE"):
        v = os.environ.get(var, "")
        if v.isdigit() and int(v) > 0:
            return min(int(v), ranks)
    return ranks


def _gib(b):
    return f"{b / 2 ** 30:.3g} GiB"


def check(case, ranks, max_particles=None, memory=None, local=None):
    """(counts, bytes per rank) of the case on ``ranks`` ranks; CaseError, in one line with
    the figures, when the particles exceed ``max_particles`` or the ranks on this machine
    would need more than its memory (``memory``, ``local``: defaults from the machine)."""
    counts = estimate(case)
    n = sum(counts.values())
    need = bytes_per_rank(n, ranks)
    what = (f"particles.l0: {case.l0:g} m gives about {n:,} particles "
            f"({counts['fluid']:,} fluid)")
    if max_particles is not None and n > max_particles:
        raise CaseError(f"{what}, more than --max-particles {max_particles:,}")
    memory = machine_memory() if memory is None else memory
    local = ranks_on_this_node(ranks) if local is None else local
    if memory and need * local > memory:
        raise CaseError(f"{what}: about {_gib(need)} per rank on {ranks} rank(s), "
                        f"{_gib(need * local)} for the {local} on this machine, which has "
                        f"{_gib(memory)} (a larger l0, or more machines)")
    return counts, need
