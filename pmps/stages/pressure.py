"""The pressure stage: numbers the PPE rows over all ranks, assembles this rank's rows
(eq. 5, with the Dirichlet rows of the surface) and solves them (pmps.ppe, PETSc).

Every owned particle in the Laplacian has a row; surface particles' rows are Dirichlet
rows (P = 0), so the system's size changes only when particles move between ranks, leave
or are created, and the solver may keep its preconditioner.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..ppe import PressureSolver
from .surface import depth_pressure


@dataclass
class System:
    """The PPE of one step, as assembled on this rank (the balanced gradient solves on the
    same pairs; tests compare it across rank counts)."""
    unknown: np.ndarray     # (N,) global row number of every local particle, -1: no row
    dirichlet: np.ndarray   # (N,) the row is P = 0 (the final surface flags, ghosts too)
    rows: np.ndarray        # (n,) owned particles with a row
    ptr: np.ndarray         # CSR of the owned rows (global columns)
    cols: np.ndarray
    vals: np.ndarray
    rhs: np.ndarray


class Pressure:
    def __init__(self, setup):
        case, c = setup.case, setup.c
        self.c, self.dist, self.timers = c, setup.dist, setup.timers
        self.compressibility = case.scheme.compressibility
        self.surface_depth = case.scheme.surface_depth * case.l0    # [m]; 0: P = 0 there
        self.memory = case.scheme.compressibility_memory    # needs compressibility (rules)
        self.ramp = case.scheme.surface_ramp      # steps of a row's way in or out; 0: at once
        self.warm_start = case.solver.warm_start
        self.solver = PressureSolver(setup.dist.comm_for_petsc(), case.solver.prefix,
                                     case.solver.options, case.solver.reuse_preconditioner)
        self.iterations = []

    def number(self, mask):
        """Global row numbers: this rank's rows are start, start+1, ...; -1 elsewhere."""
        start = self.dist.exscan(int(mask.sum()))
        unknown = np.full(len(mask), -1, dtype=np.int64)
        unknown[mask] = start + np.arange(int(mask.sum()))
        return unknown

    def __call__(self, st, rhs):
        """Solve -<lap P> = rhs (collective).  Returns the owned rows' pressure and the
        final surface flags: a particle with no neighbour in the Laplacian is a splash, so
        it becomes a surface particle."""
        c = self.c
        surface = st.surface
        dirichlet_diag = c.lap_coef * c.n0_lap
        # kappa rho / dt^2 with the step the limits chose, as the pull: a step shortened to
        # land on an output time would otherwise lower the pressure with it (where the
        # term outweighs the Laplacian, P - P_slow goes as the source times dt^2)
        compress = np.full(st.n, self.compressibility * c.rho / st.dt_nominal ** 2)
        unknown = self.number(st.in_ppe_owned)
        rows = unknown >= 0
        fixed = st.p_fixed     # Dirichlet values other than 0 (None: all 0)
        if self.surface_depth > 0.0:
            at_depth = depth_pressure(st, c, surface, self.surface_depth)
            fixed = at_depth if fixed is None else np.where(st.fluid_owned & surface,
                                                            at_depth, fixed)
        # the rows at P = 0: the surface's, or with the ramp those whose weight reached 0;
        # a row on its way (0 < w < 1) has the penalty (1 - w)/w times the Dirichlet
        # diagonal towards its Dirichlet value
        at_zero, penalty, diag_extra = surface, None, compress
        if self.ramp:
            wet = ramp_weights(st.parts.wet, surface, rows, self.ramp)
            at_zero = rows & (wet == 0.0)
            on = wet > 0.0                      # 0 off the rows (ramp_weights)
            penalty = np.where(on, dirichlet_diag * (1.0 - wet) / np.where(on, wet, 1.0), 0.0)
            diag_extra = compress + penalty
        for _attempt in range(2):
            if fixed is None:
                unk, dirichlet = st.exchange(unknown, at_zero)
            else:
                unk, dirichlet, fixed_local = st.exchange(unknown, at_zero, fixed)
            with self.timers.phase("assembly"):
                ptr, cols, vals, diag_w = ppe_rows(
                    st.w_lap, st.wide.ptr, st.wide.idx, st.n, unk, dirichlet, st.in_ppe,
                    c.lap_coef, diag_extra, dirichlet_diag)
            isolated = (diag_w == 0.0) & ~at_zero[rows] & (self.compressibility == 0.0)
            if not self.dist.any(isolated.any()):
                break
            lone = np.flatnonzero(rows)[isolated]
            surface, at_zero = surface.copy(), at_zero.copy()
            surface[lone] = at_zero[lone] = True
            if self.ramp:
                wet[lone], penalty[lone] = 0.0, 0.0
                diag_extra = compress + penalty
        if self.ramp:
            st.parts.wet = wet
        free = rows & ~at_zero
        b = np.where(free, rhs, 0.0)
        if penalty is not None and fixed is not None:
            b += penalty * fixed
        if self.memory is not None:
            # the term kappa rho (P - P_slow)/dt^2: its P_slow part on the right
            b += np.where(free, compress * st.parts.p_slow, 0.0)
        if fixed is not None:
            b += dirichlet_rhs(st.w_lap, st.wide.ptr, st.wide.idx, st.n, unk, dirichlet,
                               st.in_ppe, fixed_local, c.lap_coef, dirichlet_diag)
        b = b[rows]
        st.system = System(unk, dirichlet, rows, ptr, cols, vals, b)
        guess = np.where(free, st.parts.p, 0.0)[rows] if self.warm_start else None
        # no P = 0 row anywhere (a periodic flow without a free surface): the rows sum to
        # zero and P is fixed only up to a constant, which the solver is told
        singular = (self.compressibility == 0.0 and st.p_fixed is None
                    and not self.dist.any((rows & at_zero).any())
                    and not (penalty is not None and self.dist.any((penalty > 0.0).any())))
        with self.timers.phase("solve"):
            sol, its = self.solver.solve(int(rows.sum()), ptr, cols, vals, b, guess,
                                         same_layout=st.same_layout, constant_null=singular)
        self.iterations.append(its)
        p = np.zeros(st.n)
        p[rows] = sol
        p[~free] = 0.0 if fixed is None else fixed[~free]
        if self.memory is not None:
            keep = np.exp(-st.dt / self.memory)
            st.parts.p_slow = keep * st.parts.p_slow + (1.0 - keep) * p
        return p, surface


def ramp_weights(last, surface, rows, steps):
    """scheme.surface_ramp: the PPE rows' weights after this step's flags ``surface``, from
    the last step's ``last`` (NaN: none yet, so the flag's own, 0 or 1), each moved by
    1/steps towards 1 (in the PPE) or 0 (P = 0, a surface row); rows without a PPE row
    (``rows`` False) are at 0, so a wall particle the water reaches comes in over the steps
    too."""
    target = np.where(surface, 0.0, 1.0)
    moved = np.clip(np.nan_to_num(last) + (2.0 * target - 1.0) / steps, 0.0, 1.0)
    return np.where(rows, np.where(np.isnan(last), target, moved), 0.0)


@numba.njit(cache=True)
def dirichlet_rhs(w_pair, indptr, indices, nrows, unknown, dirichlet, in_lap, fixed, coef,
                  dirichlet_diag):
    """What Dirichlet values ``fixed`` (local, ghosts too) add to the right-hand side of the
    rows of :func:`ppe_rows`: a Dirichlet row's own value times its diagonal, and for a
    free row coef sum_j w_ij fixed_j over its Dirichlet neighbours j in the Laplacian (the
    matrix leaves those columns out).  Rows without an unknown get 0."""
    b = np.zeros(nrows)
    for i in range(nrows):
        if unknown[i] < 0:
            continue
        if dirichlet[i]:
            b[i] = dirichlet_diag * fixed[i]
            continue
        acc = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if w_pair[q] == 0.0 or not in_lap[j] or not dirichlet[j]:
                continue
            acc += w_pair[q] * fixed[j]
        b[i] = coef * acc
    return b


@numba.njit(cache=True, inline="always")
def _sort_row(cols, vals, lo, hi):
    """Insertion sort of cols[lo:hi] (vals alongside): linear when nearly sorted."""
    for a in range(lo + 1, hi):
        c = cols[a]
        v = vals[a]
        b = a - 1
        while b >= lo and cols[b] > c:
            cols[b + 1] = cols[b]
            vals[b + 1] = vals[b]
            b -= 1
        cols[b + 1] = c
        vals[b + 1] = v


@numba.njit(cache=True)
def ppe_rows(w_pair, indptr, indices, nrows, unknown, dirichlet, in_lap, coef,
             diag_extra, dirichlet_diag):
    """Rows of A = -<lap> for the PPE unknowns among rows 0..nrows-1 (eq. 5).

    ``w_pair[q]`` is the Laplacian's weight w(|r_ij|, re_lap) of the pair (i, indices[q])
    (from :func:`pmps.operators.densities`).  ``unknown[j]`` is the global row number of
    local particle j, or -1 when it has no row.  ``dirichlet[j]`` marks a row whose
    pressure is fixed at P = 0 (surface): its row is ``dirichlet_diag`` on the diagonal
    alone, so that the system keeps one row per particle while the flags change.
    ``in_lap[j]``: j takes part in the Laplacian at all (dummy particles do not).  Row i:
    A_ii = coef sum_j w_ij + diag_extra[i],  A_ij = -coef w_ij for a free unknown j; a
    neighbour at P = 0 (Dirichlet or without a row) only adds to the diagonal.  Returns
    the CSR (indptr, global columns, values) of the rows in local order and each row's sum
    of w_ij (0: an isolated row; 0 for Dirichlet rows).  A row's columns ascend (PETSc's
    zero-copy sequential matrix needs them sorted and inserts sorted rows without
    shifting): the diagonal, then the neighbours in list order (nearly sorted for
    cell-ordered particles), put in order by insertion.
    """
    nnz = 0
    nrow_out = 0
    for i in range(nrows):
        if unknown[i] >= 0:
            nrow_out += 1
            nnz += 1
            if dirichlet[i]:
                continue
            for q in range(indptr[i], indptr[i + 1]):
                if unknown[indices[q]] >= 0:
                    nnz += 1
    ptr = np.zeros(nrow_out + 1, dtype=np.int32)
    cols = np.empty(nnz, dtype=np.int32)
    vals = np.empty(nnz)
    diag_w = np.zeros(nrow_out)
    k = 0
    r = 0
    for i in range(nrows):
        if unknown[i] < 0:
            continue
        if dirichlet[i]:
            cols[k] = unknown[i]
            vals[k] = dirichlet_diag
            k += 1
            r += 1
            ptr[r] = k
            continue
        d = k              # the diagonal first; the sort below puts it in its place
        k += 1
        diag = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            w = w_pair[q]
            if w == 0.0 or not in_lap[j]:
                continue
            diag += w
            if unknown[j] >= 0 and not dirichlet[j]:
                cols[k] = unknown[j]
                vals[k] = -coef * w
                k += 1
        cols[d] = unknown[i]
        vals[d] = coef * diag + diag_extra[i]
        _sort_row(cols, vals, ptr[r], k)
        diag_w[r] = diag
        r += 1
        ptr[r] = k
    # entries were counted for every neighbour with a row; those beyond re, at P = 0 or
    # not in the Laplacian were skipped, so compact the arrays to what was written
    return ptr, cols[:k].copy(), vals[:k].copy(), diag_w
