"""Wall time per phase of the step (summary.json 'phase_time_s')."""
from __future__ import annotations

import time
from collections import defaultdict


class Timers:
    """Seconds per phase, summed over steps.  Phases nest: time inside an inner phase (an
    exchange inside an operator stage) counts for the inner one only."""

    def __init__(self):
        self.total = defaultdict(float)
        self._stack = []
        self._mark = 0.0

    def phase(self, name):
        return _Phase(self, name)

    def _switch(self, push=None):
        now = time.perf_counter()
        if self._stack:
            self.total[self._stack[-1]] += now - self._mark
        if push is None:
            self._stack.pop()
        else:
            self._stack.append(push)
        self._mark = now


class _Phase:
    __slots__ = ("timers", "name")

    def __init__(self, timers, name):
        self.timers, self.name = timers, name

    def __enter__(self):
        self.timers._switch(self.name)

    def __exit__(self, *exc):
        self.timers._switch()
