"""Slab decomposition over MPI ranks, particle migration and halo (ghost) exchange.

Rank r owns the particles whose coordinate along ``axis`` lies in [cuts[r], cuts[r+1]);
the outer cuts are -inf and +inf.  The cuts are re-placed at the quantiles of the
particle distribution (:meth:`Distributor.rebalance`), so ranks hold equal work (or counts).
All communication is Alltoallv over packed float64 buffers, so a rank may exchange
with any other (thin slabs, uneven splits), not only with its neighbours.

Periodic axes (:class:`Periodicity`) are handled by the halo: a particle within the
halo's width of a periodic face is also sent, shifted by the box's length, as a ghost
image to every rank whose slab it then reaches (its own rank too); positions are
wrapped into the box by the periodic boundary (pmps.boundaries.domain) before they
migrate, so ownership never sees a position outside it.
"""
from __future__ import annotations

import itertools

import numpy as np
from mpi4py import MPI

from ..particles import Particles


class Periodicity:
    """The periodic axes of a box lower..upper (``axes``: d booleans)."""

    def __init__(self, lower, upper, axes):
        self.lower = np.asarray(lower, dtype=float)
        self.length = np.asarray(upper, dtype=float) - self.lower
        self.axes = np.asarray(axes, dtype=bool)

    @property
    def any(self):
        return bool(self.axes.any())

    def shifts(self):
        """The image offsets (k, d): every combination of -L, 0, +L along the periodic
        axes except no shift at all."""
        per = np.flatnonzero(self.axes)
        out = []
        for combo in itertools.product((-1, 0, 1), repeat=len(per)):
            if any(combo):
                s = np.zeros(len(self.axes))
                s[per] = np.array(combo) * self.length[per]
                out.append(s)
        return out

    def wrap(self, x):
        """x (N, d) wrapped into [lower, upper) along the periodic axes, in place."""
        for a in np.flatnonzero(self.axes):
            lo, L = self.lower[a], self.length[a]
            c = x[:, a]
            out = (c < lo) | (c >= lo + L)
            if out.any():
                c[out] = lo + np.mod(c[out] - lo, L)
                c[out & (c >= lo + L)] = lo      # rounding of mod at the face
        return x


class Distributor:
    """Owns the communicator and the slab cuts.  Every method is collective."""

    def __init__(self, comm=None, axis=0):
        self.comm = MPI.COMM_WORLD if comm is None else comm
        self.rank = self.comm.rank
        self.size = self.comm.size
        self.axis = int(axis)
        self.cuts = np.array([-np.inf] + [np.inf] * self.size)

    def comm_for_petsc(self):
        """The communicator, for petsc4py and h5py (which accept mpi4py communicators)."""
        return self.comm

    def abort(self, code=1):
        """Stop every rank (after an error on some ranks only)."""
        self.comm.Abort(code)

    # -- reductions -------------------------------------------------------
    def max(self, v):
        return self.comm.allreduce(float(v), op=MPI.MAX)

    def min(self, v):
        return self.comm.allreduce(float(v), op=MPI.MIN)

    def sum(self, v):
        """Sum of a scalar or a numpy array over ranks."""
        if np.isscalar(v):
            return self.comm.allreduce(v, op=MPI.SUM)
        v = np.ascontiguousarray(v)
        out = np.empty_like(v)
        self.comm.Allreduce(v, out, op=MPI.SUM)
        return out

    def exscan(self, n):
        """Sum of n over the ranks below this one (0 on rank 0)."""
        r = self.comm.exscan(int(n), op=MPI.SUM)
        return 0 if r is None else int(r)

    def gather(self, obj):
        return self.comm.gather(obj, root=0)

    def bcast(self, obj):
        return self.comm.bcast(obj, root=0)

    def any(self, flag):
        return bool(self.comm.allreduce(bool(flag), op=MPI.LOR))

    def barrier(self):
        self.comm.Barrier()

    # -- decomposition ----------------------------------------------------
    def owner(self, x):
        """Rank owning each position (N, d)."""
        if self.size == 1:
            return np.zeros(len(x), dtype=np.int64)
        return np.searchsorted(self.cuts[1:-1], x[:, self.axis], side="right").astype(np.int64)

    def rebalance(self, x, weight=None, bins=4096):
        """Place the cuts so that every rank owns about the same total ``weight`` of the
        points x (the same number of them without weights).

        x are this rank's owned positions; the split comes from a global histogram.
        """
        if self.size == 1:
            return
        c = x[:, self.axis]
        lo = self.min(c.min() if len(c) else np.inf)
        hi = self.max(c.max() if len(c) else -np.inf)
        if not np.isfinite(lo) or hi <= lo:
            return
        edges = np.linspace(lo, hi, bins + 1)
        hist = self.sum(np.histogram(c, bins=edges, weights=weight)[0].astype(np.float64))
        cum = np.concatenate([[0], np.cumsum(hist)])
        targets = cum[-1] * np.arange(1, self.size) / self.size
        cuts = np.interp(targets, cum, edges)
        self.cuts = np.concatenate([[-np.inf], cuts, [np.inf]])

    def _alltoallv(self, rows_per_rank, width, recv_rows=None):
        """Exchange lists of (k, width) float64 blocks, one per destination rank.

        ``recv_rows``: the rows that will arrive from each rank, when known (a fixed halo
        pattern); otherwise the counts are exchanged first."""
        send = np.concatenate(rows_per_rank) if rows_per_rank else np.zeros((0, width))
        rows = np.array([len(b) for b in rows_per_rank], dtype=np.int64)
        return self._alltoallv_packed(send, rows, width, recv_rows)

    def _alltoallv_packed(self, send, send_rows, width, recv_rows=None):
        """The same exchange with the blocks already packed in destination order
        (``send`` (sum send_rows, width), ``send_rows`` per destination rank)."""
        send = np.ascontiguousarray(send, dtype=np.float64).ravel()
        scount = send_rows * width
        if recv_rows is None:
            rcount = np.empty(self.size, dtype=np.int64)
            self.comm.Alltoall(scount, rcount)
        else:
            rcount = recv_rows * width
        sdisp = np.concatenate([[0], np.cumsum(scount)[:-1]])
        rdisp = np.concatenate([[0], np.cumsum(rcount)[:-1]])
        recv = np.empty(int(rcount.sum()), dtype=np.float64)
        self.comm.Alltoallv([send, (scount, sdisp), MPI.DOUBLE],
                            [recv, (rcount, rdisp), MPI.DOUBLE])
        return recv.reshape(-1, width), rcount // max(width, 1)

    def migrate(self, parts: Particles) -> Particles:
        """Send every particle to the rank that owns its position; returns the new owned set.

        Particles keep their order (stay first, arrivals after, by source rank).  When no
        particle changes rank (decided over all ranks) the same object is returned.
        """
        if self.size == 1:
            return parts
        dest = self.owner(parts.x)
        stay = dest == self.rank
        if self.max(np.count_nonzero(~stay)) == 0:
            return parts
        leave = np.flatnonzero(~stay)
        packed = parts.pack(leave)                 # only the particles that go
        blocks = [packed[dest[leave] == r] for r in range(self.size)]
        width = packed.shape[1]
        recv, _ = self._alltoallv(blocks, width)
        arrived = Particles.unpack(recv, parts.dim, parts.accel.shape[1])
        return Particles.concat([parts.select(stay), arrived], parts.dim)

    def halo(self, x_owned, width, periodic=None) -> "Halo":
        """Select the owned particles that other ranks need as ghosts (within ``width`` [m]
        of their slab) and build the exchange pattern; with ``periodic``
        (:class:`Periodicity`) also the images across its faces that reach within
        ``width`` of the box and of a slab (this rank's included).  Collective."""
        sends, shifts = [], []
        images = periodic.shifts() if periodic is not None and periodic.any else []
        if self.size > 1 or images:
            d = x_owned.shape[1] if x_owned.ndim == 2 else 1
            for r in range(self.size):
                lo, hi = self.cuts[r] - width, self.cuts[r + 1] + width
                idx, sh = [], []
                if r != self.rank:
                    c = x_owned[:, self.axis]
                    idx.append(np.flatnonzero((c >= lo) & (c < hi)))
                    sh.append(np.zeros((len(idx[-1]), d)))
                for s in images:
                    y = x_owned + s
                    near = ((y >= periodic.lower - width)
                            & (y < periodic.lower + periodic.length + width)).all(axis=1)
                    c = y[:, self.axis]
                    idx.append(np.flatnonzero(near & (c >= lo) & (c < hi)))
                    sh.append(np.broadcast_to(s, (len(idx[-1]), d)))
                sends.append(np.concatenate(idx) if idx else np.zeros(0, dtype=np.int64))
                shifts.append(np.concatenate(sh) if sh else np.zeros((0, d)))
        return Halo(self, sends, shifts if images else None)


class Halo:
    """A fixed ghost exchange pattern: owned rows sent to each rank, ghosts received.

    ``update`` sends the current values of owned rows and returns the ghost rows, in a
    fixed order (by source rank, then the sender's order).  Build a new Halo whenever
    particles migrate.
    """

    def __init__(self, dist: Distributor, sends, shifts=None):
        self.dist = dist
        self.sends = sends
        # per sent row, the offset added to its position (periodic images), or None
        self._send_shift = np.concatenate(shifts) if shifts else None
        self.n_send = int(sum(len(s) for s in sends))
        self.n_ghost = None  # known after the first update
        # the pattern is fixed: one gather index, and the row counts both ways (the
        # received ones known after the first update)
        self._send_idx = np.concatenate(sends) if sends else np.zeros(0, dtype=np.int64)
        self._send_rows = np.array([len(s) for s in sends], dtype=np.int64)
        self._recv_rows = None

    def update(self, *arrays, positions=False):
        """Ghost values of each owned array (N_owned, ...) -> list of (N_ghost, ...) arrays.
        ``positions``: the first array holds positions, which a periodic image gets
        shifted across the box."""
        if self.dist.size == 1 and self.n_send == 0:
            out = [np.zeros((0,) + a.shape[1:], dtype=a.dtype) for a in arrays]
            self.n_ghost = 0
            return out
        widths = [int(np.prod(a.shape[1:], dtype=np.int64)) for a in arrays]
        width = sum(widths)
        packed = np.empty((len(self._send_idx), width))
        k = 0
        for a, m in zip(arrays, widths):
            packed[:, k:k + m] = np.asarray(a).reshape(len(a), m)[self._send_idx]
            k += m
        if positions and self._send_shift is not None:
            packed[:, :widths[0]] += self._send_shift
        if self.dist.size == 1:      # images of this rank's own particles only
            recv, rows = packed, self._send_rows
        else:
            recv, rows = self.dist._alltoallv_packed(packed, self._send_rows, width,
                                                     self._recv_rows if width else None)
        if width:
            self._recv_rows = rows
        self.n_ghost = len(recv)
        out, k = [], 0
        for a, m in zip(arrays, widths):
            block = recv[:, k:k + m].reshape((len(recv),) + a.shape[1:])
            out.append(block.astype(a.dtype) if a.dtype != np.float64 else block)
            k += m
        return out
