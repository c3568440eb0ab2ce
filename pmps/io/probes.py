"""probes.csv: a ``time`` column [s], then one column per named probe (pressure [Pa]).

Written by rank 0, one row at a time and flushed, so a run that dies keeps its rows.
"""
from __future__ import annotations


class ProbeTable:
    def __init__(self, path, names, active=True, resume_at=None):
        """A new table, or with ``resume_at`` [s] the run's existing one (the caller has
        checked that its columns are ``names``) with its rows after that time dropped, new
        rows appended."""
        self.active = active
        self.f = None
        if not active:
            return
        header = ",".join(["time"] + list(names))
        keep = []
        if resume_at is not None:
            try:
                with open(path) as f:
                    rows = f.read().splitlines()[1:]
            except FileNotFoundError:
                rows = []
            last = float(f"{resume_at:.9g}")           # as the row at that time reads
            keep = [ln for ln in rows if ln and float(ln.split(",", 1)[0]) <= last]
        self.f = open(path, "w", buffering=1)
        self.f.write("\n".join([header] + keep) + "\n")

    def write(self, t, values):
        if self.active:
            self.f.write(",".join([f"{t:.9g}"] + [f"{v:.9g}" for v in values]) + "\n")

    def close(self):
        if self.f is not None:
            self.f.close()
            self.f = None
