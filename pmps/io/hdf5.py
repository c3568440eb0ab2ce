"""state.h5: one group per frame, every rank writing its own slice collectively.

Layout (N particles in the frame, d dimensions):

    /frames/000042/position  (N, d) float64  [m]
                  /velocity  (N, d) float64  [m/s]
                  /pressure  (N,)   float64  [Pa]
                  /kind      (N,)   int8     0 fluid, 1 wall, 2 dummy, 3 inflow (the row in
                                             the PPE), 4 inflow_back (the rows behind it)
                  /id        (N,)   int64    global particle id
                  /surface   (N,)   uint8    1 where the particle was a free-surface (P = 0) particle
                  attrs: time [s], step, next_id (the first global id not yet used),
                         boundaries (JSON: the open boundaries' state and the counts of
                         particles created and removed, pmps.boundaries.hooks)
    /connectivity/N           (N, 1) int64    0..N-1, one per particle count N of the frames:
                                             state.xdmf's Polyvertex topology (readers
                                             such as meshio's want it given)
    attrs of /: case (the validated case as JSON), dim, l0, ranks

Rows are in rank order (rank 0's particles first); sort by /id to follow particles.
Each frame is flushed when written, so a run that dies keeps every finished frame, and a
frame holds all a run needs to go on from it (``pmps CASE --restart``).
"""
from __future__ import annotations

import json

import h5py
import numpy as np

FIELDS = ("position", "velocity", "pressure", "kind", "id", "surface")


class StateFile:
    """Collective writer of state.h5 (every method is collective)."""

    def __init__(self, path, dist, case_dict, dim, l0, resume_at=None):
        """A new file, or with ``resume_at`` (a frame's time [s]) the run's existing file,
        its frames after that time dropped, new frames appended."""
        self.dist = dist
        parallel = h5py.get_config().mpi and dist.size > 1
        if dist.size > 1 and not h5py.get_config().mpi:
            raise RuntimeError("h5py was not built with MPI: run under mpirun with Debian's "
                               "python3-h5py-mpi (launch/run does)")
        kw = dict(driver="mpio", comm=dist.comm) if parallel else {}
        self.f = h5py.File(path, "w" if resume_at is None else "r+", **kw)
        self.f.attrs["case"] = json.dumps(case_dict)
        self.f.attrs["dim"] = dim
        self.f.attrs["l0"] = l0
        self.f.attrs["ranks"] = dist.size
        self.frames = []   # (name, time, step, N) of the frames written
        self._next = 0     # number of the next frame's group
        if resume_at is None:
            self.f.create_group("frames")
            return
        frames = self.f["frames"]
        for name in sorted(frames):     # the same metadata operations on every rank
            g = frames[name]
            if not _complete(g) or float(g.attrs["time"]) > resume_at:
                del frames[name]
            else:
                self.frames.append((name, float(g.attrs["time"]), int(g.attrs["step"]),
                                    int(g["id"].shape[0])))
                self._next = int(name) + 1
        for n in sorted({f[3] for f in self.frames}):   # files written before it existed
            self._connectivity(n)
        self.f.flush()

    def _connectivity(self, total):
        """/connectivity/<total>: 0..total-1, each rank writing a share (collective); marked
        complete last, so a file cut short while writing it gets it again."""
        group = self.f.require_group("connectivity")
        name = str(total)
        if name in group and group[name].attrs.get("complete", False):
            return
        if name not in group:
            group.create_dataset(name, shape=(total, 1), dtype=np.int64)
        ds = group[name]
        lo, hi = (total * r // self.dist.size for r in (self.dist.rank, self.dist.rank + 1))
        rows = np.arange(lo, hi, dtype=np.int64)[:, None]
        if self.dist.size > 1:
            with ds.collective:
                ds[lo:hi] = rows
        else:
            ds[...] = rows
        ds.attrs["complete"] = True

    def write(self, t, step, parts, next_id, boundaries=None):
        n = parts.n
        offset = self.dist.exscan(n)
        total = self.dist.sum(n)
        self._connectivity(total)
        name = f"{self._next:06d}"
        self._next += 1
        g = self.f["frames"].create_group(name)
        data = {"position": parts.x, "velocity": parts.u, "pressure": parts.p,
                "kind": parts.kind.astype(np.int8), "id": parts.gid.astype(np.int64),
                "surface": parts.surface.astype(np.uint8)}
        for key in FIELDS:
            a = np.ascontiguousarray(data[key])
            ds = g.create_dataset(key, shape=(total,) + a.shape[1:], dtype=a.dtype)
            if self.dist.size > 1:
                with ds.collective:
                    ds[offset:offset + n] = a
            else:
                ds[...] = a
        # time and step last: a frame without them was cut short (read_last_frame skips it)
        g.attrs["next_id"] = int(next_id)
        if boundaries:
            g.attrs["boundaries"] = json.dumps(boundaries)
        g.attrs["time"] = t
        g.attrs["step"] = step
        self.f.flush()
        self.frames.append((name, float(t), int(step), int(total)))

    def close(self):
        if self.f is not None:
            self.f.close()
            self.f = None


def read_last_frame(path):
    """The last frame of a state.h5 (serial read, every rank may call it): a dict of the
    FIELDS plus time, step, next_id (None in files written before ids were saved) and
    case (the header's case mapping);
    ValueError when the file or its frames are missing."""
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise ValueError(f"no readable {path}") from None
    with f:
        groups = [f["frames"][n] for n in sorted(f["frames"])] if "frames" in f else []
        done = [g for g in groups if _complete(g)]   # a run killed mid-frame leaves a torso
        if not done:
            raise ValueError(f"{path} holds no complete frame")
        g = done[-1]
        d = {k: g[k][...] for k in FIELDS}
        d["time"] = float(g.attrs["time"])
        d["step"] = int(g.attrs["step"])
        d["next_id"] = int(g.attrs["next_id"]) if "next_id" in g.attrs else None
        d["case"] = json.loads(f.attrs["case"]) if "case" in f.attrs else None   # as run
        d["boundaries"] = json.loads(g.attrs["boundaries"]) if "boundaries" in g.attrs else None
    return d


def _complete(g):
    """A frame group with its attributes and every field, all of one length."""
    if "time" not in g.attrs or "step" not in g.attrs or any(k not in g for k in FIELDS):
        return False
    return len({g[k].shape[0] for k in FIELDS}) == 1


def read_frames(path):
    """Serial reader for tests and plots: list of dicts (time, step, and the FIELDS) of
    the complete frames."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            if not _complete(g):
                continue
            d = {k: g[k][...] for k in FIELDS}
            d["time"] = float(g.attrs["time"])
            d["step"] = int(g.attrs["step"])
            d["boundaries"] = json.loads(g.attrs["boundaries"]) if "boundaries" in g.attrs else None
            out.append(d)
    return out
