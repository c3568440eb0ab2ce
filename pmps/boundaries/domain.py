"""The domain box: a particle that leaves it (or whose position is not finite) is removed
and counted (summary.json 'particles_left_domain'); along a periodic axis it comes back
through the opposite face instead (:class:`PeriodicFaces`)."""
from __future__ import annotations

import numpy as np


class DomainExit:
    def __init__(self, setup):
        self.lower = np.array(setup.case.domain.lower, dtype=float)
        self.upper = np.array(setup.case.domain.upper, dtype=float)
        # a periodic axis has no faces to leave through
        per = np.array(setup.case.domain.periodic or (False,) * len(self.lower), dtype=bool)
        self.lower[per], self.upper[per] = -np.inf, np.inf
        self.dist = setup.dist
        self.left = 0              # over all ranks, since t = 0
        self.escaped = []          # (time, id, position, velocity) of the first 20 (rank 0)

    def remove(self, parts, t):
        """The owned particles outside the box, or None when no rank has any (collective)."""
        bad = ((parts.x < self.lower) | (parts.x > self.upper)
               | ~np.isfinite(parts.x)).any(axis=1)
        nbad = self.dist.sum(int(bad.sum()))
        if not nbad:
            return None
        self.left += nbad
        seen = self.dist.gather([(t, int(g), x.tolist(), v.tolist()) for g, x, v in
                                 zip(parts.gid[bad], parts.x[bad], parts.u[bad])])
        if seen is not None and len(self.escaped) < 20:
            self.escaped += [e for part in seen for e in part][:20 - len(self.escaped)]
        return bad

    def counts(self):
        return {("removed", "domain"): self.left}

    def state(self):
        return {"domain": {"left": self.left}}

    def resume(self, removed, saved):
        # frames written before the boundaries saved their counts: every particle removed
        # before the frame left the domain (no other boundary removed any then)
        mine = (saved or {}).get("domain")
        self.left = int(mine["left"]) if mine else int(removed)

    def summary(self, dist):
        return {"particles_left_domain": self.left, "particles_left_domain_first": self.escaped}


class PeriodicFaces:
    """Periodic axes of the domain: after the move, a position beyond a periodic face is
    wrapped back into the box (the halo gives the neighbours across it images), so the
    output and the slabs only see positions inside."""

    def __init__(self, setup):
        self.periodic = setup.c.periodic

    def after_move(self, st, x, u):
        self.periodic.wrap(x)
