"""state.h5: one group per frame, every rank writing its own slice collectively.

Layout (N particles in the frame, d dimensions):

    /frames/000042/position  (N, d) float64  [m]
                  /velocity  (N, d) float64  [m/s]
                  /pressure  (N,)   float64  [Pa]
                  /kind      (N,)   int8     0 fluid, 1 wall, 2 dummy, 3 inflow (the row in
                                             the PPE), 4 inflow_back (the rows behind it)
                  /id        (N,)   int64    global particle id
                  /surface   (N,)   uint8    1 where the particle was a free-surface (P = 0) particle
                  /wall      (N,)   int32    the index of the case's walls entry each wall or
                                             dummy particle belongs to, -1 elsewhere (absent
                                             from files written before it was stored)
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
import os
import re
import sys

import h5py
import numpy as np

from ..particles import acceleration_width

FIELDS = ("position", "velocity", "pressure", "kind", "id", "surface")
# written in every frame since, read when present: older files' frames lack them
OPTIONAL = ("wall", "pressure_slow", "acceleration", "surface_weight")
# room kept free beside a frame (its metadata, probes.csv, summary.json, closing the file)
SPARE_BYTES = 256 * 1024


class NoSpace(OSError):
    """Not enough free disk for the next frame (decided on every rank together)."""


class StateFile:
    """Collective writer of state.h5 (every method is collective)."""

    def __init__(self, path, dist, case_dict, dim, l0, resume_at=None):
        """A new file, or with ``resume_at`` (a frame's time [s]) the run's existing file,
        its frames after that time dropped, new frames appended."""
        self.dist = dist
        # the fields of this run's frames: the running mean of P only where
        # scheme.compressibility_memory keeps one, the acceleration where the wall
        # pressure uses it, the PPE rows' weights where scheme.surface_ramp ramps them
        scheme = case_dict.get("scheme", {})
        kept = {"pressure_slow": scheme.get("compressibility_memory") is not None,
                "acceleration": acceleration_width(scheme.get("wall_pressure"), dim) > 0,
                "surface_weight": bool(scheme.get("surface_ramp"))}
        self.fields = FIELDS + tuple(k for k in OPTIONAL if kept.get(k, True))
        parallel = h5py.get_config().mpi and dist.size > 1
        if dist.size > 1 and not h5py.get_config().mpi:
            raise RuntimeError("h5py was not built with MPI: run under mpirun with Debian's "
                               "python3-h5py-mpi (launch/run does)")
        kw = dict(driver="mpio", comm=dist.comm) if parallel else {}
        self.path = path
        _quiet_failed_writes()
        self.f = h5py.File(path, "w" if resume_at is None else "r+", **kw)
        self.f.attrs["case"] = json.dumps(case_dict)
        self.f.attrs["dim"] = dim
        self.f.attrs["l0"] = l0
        self.f.attrs["ranks"] = dist.size
        self.frames = []   # (name, time, step, N, datasets) of the frames written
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
                                    int(g["id"].shape[0]), _datasets(g)))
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
        # HDF5 cannot recover from a full disk (it may crash at exit): check first, the
        # frame's size being position, velocity (d float64 each), 22 bytes of the other
        # fields and 8 of the connectivity (once per particle count)
        need = total * (16 * parts.dim + 30) + SPARE_BYTES
        free = self.dist.bcast(self._free() if self.dist.rank == 0 else None)
        if free < need:
            raise NoSpace(28, f"No space left on device for the next frame (it needs "
                              f"{need / 1e3:.0f} kB, {free / 1e3:.0f} kB free)", self.path)
        name = f"{self._next:06d}"
        self._next += 1
        try:
            self._connectivity(total)
            self._write(name, total, offset, n, t, step, parts, next_id, boundaries)
        except (RuntimeError, OSError) as e:     # HDF5 reports a full disk as RuntimeError
            raise self._failed(e) from None
        self.frames.append((name, float(t), int(step), int(total), self.fields))

    def _write(self, name, total, offset, n, t, step, parts, next_id, boundaries):
        g = self.f["frames"].create_group(name)
        data = {"position": parts.x, "velocity": parts.u, "pressure": parts.p,
                "kind": parts.kind.astype(np.int8), "id": parts.gid.astype(np.int64),
                "surface": parts.surface.astype(np.uint8), "wall": parts.wall.astype(np.int32),
                "pressure_slow": parts.p_slow, "acceleration": parts.accel,
                "surface_weight": parts.wet}
        for key in self.fields:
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

    def _free(self):
        st = os.statvfs(os.path.dirname(os.path.abspath(self.path)))
        return st.f_bavail * st.f_frsize

    def _failed(self, e):
        """The OSError to raise after a failed write (one line, with its errno), once the
        file is dropped: HDF5 would retry the write at every later step and at exit."""
        text = str(e)
        m = re.search(r"errno = (\d+)", text)
        err = (OSError(int(m.group(1)), os.strerror(int(m.group(1))), self.path) if m else
               OSError(None, text.splitlines()[0] if text else type(e).__name__, self.path))
        try:
            self.f.close()
        except Exception:
            pass
        self.f = None
        return err

    def close(self):
        if self.f is not None:
            try:
                self.f.close()
            except (RuntimeError, OSError) as e:
                self.f = None
                raise self._failed(e) from None
            self.f = None


def _quiet_failed_writes():
    """Once a write has failed (a full disk), every h5py object of the file that is freed
    reports it again (an ignored exception, printed through both hooks): those repeats
    are dropped; the write's own error is raised and reported once."""
    if getattr(sys.unraisablehook, "pmps", False):
        return

    def repeat(e):
        return isinstance(e, RuntimeError) and "write failed" in str(e)
    unraisable, excepthook = sys.unraisablehook, sys.excepthook

    def quiet_unraisable(u):
        if not (repeat(u.exc_value) and "h5py" in repr(u.object)):
            unraisable(u)

    def quiet_excepthook(kind, value, tb):
        if not (repeat(value) and tb is not None and "h5py" in tb.tb_frame.f_code.co_filename):
            excepthook(kind, value, tb)
    quiet_unraisable.pmps = True
    sys.unraisablehook, sys.excepthook = quiet_unraisable, quiet_excepthook


def read_last_frame(path):
    """The last frame of a state.h5 (serial read, every rank may call it): a dict of the
    FIELDS plus time, step, next_id (None in files written before ids were saved) and
    case (the header's case mapping); ValueError when the file or its frames are missing,
    or the file is damaged."""
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise ValueError(f"no readable {path}") from None
    try:
        with f:
            return _last_frame(f, path)
    except (KeyError, TypeError, IndexError, AttributeError, OSError, RuntimeError) as e:
        # opens, but its groups or data do not read: damaged or not a pmps file
        raise ValueError(f"{path} is damaged ({type(e).__name__}: {e})") from None


def _last_frame(f, path):
    frames = f["frames"] if "frames" in f else None
    if frames is not None and not isinstance(frames, h5py.Group):
        raise ValueError(f"{path} is damaged (/frames is not a group)")
    groups = [frames[n] for n in sorted(frames)] if frames is not None else []
    groups = [g for g in groups if isinstance(g, h5py.Group)]
    done = [g for g in groups if _complete(g)]   # a run killed mid-frame leaves a torso
    if not done:
        raise ValueError(f"{path} holds no complete frame")
    g = done[-1]
    d = {k: g[k][...] for k in FIELDS}
    d.update({k: g[k][...] for k in OPTIONAL if k in g})
    d["time"] = float(g.attrs["time"])
    d["step"] = int(g.attrs["step"])
    d["next_id"] = int(g.attrs["next_id"]) if "next_id" in g.attrs else None
    dim = int(f.attrs["dim"]) if "dim" in f.attrs else d["position"].shape[-1]
    for k in [k for k in ("position", "velocity", "acceleration") if k in d]:
        if d[k].ndim != 2 or d[k].shape[1] != dim:
            raise ValueError(f"{path} is damaged (frame {g.name}: {k} has the shape "
                             f"{d[k].shape}, not (N, {dim}))")
        if not np.isfinite(d[k]).all():
            raise ValueError(f"{path} is damaged (frame {g.name}: {k} is not finite)")
    if not np.isfinite(d["time"]) or d["time"] < 0:
        raise ValueError(f"{path} is damaged (frame {g.name}: time {d['time']})")
    try:
        d["case"] = json.loads(f.attrs["case"]) if "case" in f.attrs else None   # as run
        d["boundaries"] = json.loads(g.attrs["boundaries"]) if "boundaries" in g.attrs else None
    except ValueError:
        raise ValueError(f"{path} is damaged (its case or boundaries attribute is not JSON)") from None
    return d


def _complete(g):
    """A frame group with its attributes and every field (and the optional ones it has),
    all of one length."""
    if "time" not in g.attrs or "step" not in g.attrs or any(k not in g for k in FIELDS):
        return False
    return len({g[k].shape[0] for k in _datasets(g)}) == 1


def _datasets(g):
    """The fields a frame group holds: FIELDS and those of OPTIONAL it has."""
    return FIELDS + tuple(k for k in OPTIONAL if k in g)


def read_frames(path):
    """Serial reader for tests and plots: list of dicts (time, step, boundaries, the
    FIELDS, and the OPTIONAL fields, None where a frame lacks them) of the complete
    frames."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            if not _complete(g):
                continue
            d = {k: g[k][...] for k in FIELDS}
            d.update({k: g[k][...] if k in g else None for k in OPTIONAL})
            d["time"] = float(g.attrs["time"])
            d["step"] = int(g.attrs["step"])
            d["boundaries"] = json.loads(g.attrs["boundaries"]) if "boundaries" in g.attrs else None
            out.append(d)
    return out
