"""Global particle ids: unique over all ranks and never reused, so a particle created
mid-run (an inflow row) or one removed (an outflow) is as ordinary as one made at t = 0.

The ids of the initial particles are their order in the case's geometry (every rank
generates it identically); the allocator hands out the ids after them.  Its next id is
saved with every frame, so a restarted run goes on numbering where the run left off.
"""
from __future__ import annotations

import numpy as np


class GlobalIds:
    """The next free id (the same on every rank) and collective allocation of new ones."""

    def __init__(self, dist, next_id: int):
        self.dist = dist
        self.next_id = int(next_id)

    def allocate(self, n: int) -> np.ndarray:
        """Ids for ``n`` new particles of this rank (collective: every rank calls it, with
        0 when it creates none).  Ranks get consecutive blocks in rank order."""
        start = self.next_id + self.dist.exscan(int(n))
        self.next_id += int(self.dist.sum(int(n)))
        return np.arange(start, start + int(n), dtype=np.int64)
