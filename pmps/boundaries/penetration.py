"""Penetration count: fluid particles on or behind the line of a wall's particle row (l0/2
behind the wall surface), counted after every step of a 2D case with walls."""
from __future__ import annotations

import numpy as np

from .segment_grid import SegmentGrid
from .shapes import offset_polyline, wall_polyline


class WallLines:
    """The lines through each wall's particle row (l0/2 behind the wall surface)."""

    def __init__(self, case):
        self.lines = [offset_polyline(wall_polyline(w), 0.5 * case.l0) for w in case.walls]
        self.grids = [SegmentGrid(*line.segments(), 2.0 * case.l0, case.domain.lower,
                                  case.domain.upper) for line in self.lines]

    def behind(self, x):
        """Mask of points (N, 2) on or behind any wall's particle line (dry side)."""
        bad = np.zeros(len(x), dtype=bool)
        if len(x) == 0:
            return bad
        for line, grid in zip(self.lines, self.grids):
            d, seg = grid.nearest(x)
            if line.closed:
                bad |= line.dry_closed(x)
                bad |= d < 1e-12
            else:
                a = grid.a
                side = np.einsum("ij,ij->i", x - a[seg], line.outward_normals()[seg])
                bad |= (side >= 0) & (d < 1e3)
        return bad

    def count(self, parts, dist):
        """Fluid particles on or behind a wall line, over all ranks (collective)."""
        if not self.lines:
            return 0
        return int(dist.sum(int(self.behind(parts.x[parts.fluid]).sum())))


class Penetration:
    """The boundary that counts penetrations after each step (summary.json
    'wall_penetration')."""

    def __init__(self, setup):
        self.lines = WallLines(setup.case)
        self.dist = setup.dist
        self.stats = {"max_count": 0, "steps_with_penetration": 0, "first_time": None}

    def after_step(self, parts, t):
        n = self.lines.count(parts, self.dist)
        if n:
            s = self.stats
            s["steps_with_penetration"] += 1
            s["max_count"] = max(s["max_count"], n)
            if s["first_time"] is None:
                s["first_time"] = t

    def summary(self, dist):
        return {"wall_penetration": self.stats}
