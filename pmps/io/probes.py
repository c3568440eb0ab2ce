"""probes.csv: a ``time`` column [s], then one column per named probe (pressure [Pa]).

Written by rank 0, one row at a time and flushed, so a run that dies keeps its rows.
"""
from __future__ import annotations


class ProbeTable:
    def __init__(self, path, names, active=True):
        self.active = active
        self.f = None
        if active:
            self.f = open(path, "w", buffering=1)
            self.f.write(",".join(["time"] + list(names)) + "\n")

    def write(self, t, values):
        if self.active:
            self.f.write(",".join([f"{t:.9g}"] + [f"{v:.9g}" for v in values]) + "\n")

    def close(self):
        if self.f is not None:
            self.f.close()
            self.f = None
