"""One semi-implicit MPS time step (method.md section 6), built from the stages a case needs.

The stepper is handed a :class:`~pmps.parallel.Distributor` (all communication goes
through it and the halo it builds) and a :class:`~pmps.ppe.PressureSolver`; the
physics in between are the pure kernels of :mod:`pmps.operators`.  Stages a case does
not use are not run: no viscous Laplacian when nu = 0, no collision pass unless the
safeguard is on, no first neighbour search when nothing needs the start-of-step lists.
"""
from __future__ import annotations

import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from . import operators as ops
from .case import Case
from .geometry import WallSurfaces
from .kernels import KERNELS, lattice_constants
from .neighbours import VerletLists, cell_order
from .particles import DUMMY, FLUID, Particles


class Unstable(RuntimeError):
    """The run is blowing up (time step below dt_min, speed above max_speed)."""


@dataclass(frozen=True)
class Constants:
    """Derived once from the case: radii [m], lattice reference values, coefficients."""
    dim: int
    l0: float
    re_n: float
    re_lap: float
    re_max: float
    kernel: int
    n0: float
    n0_lap: float
    lam: float
    lap_coef: float    # 2d / (lambda n0_lap)
    rho: float
    nu: float
    gravity: np.ndarray
    origin: np.ndarray

    @staticmethod
    def from_case(case: Case) -> "Constants":
        s = case.scheme
        l0 = case.l0
        n0, n0_lap, lam = lattice_constants(case.dim, l0, s.re_n * l0, s.re_lap * l0, s.kernel)
        return Constants(
            dim=case.dim, l0=l0, re_n=s.re_n * l0, re_lap=s.re_lap * l0,
            re_max=max(s.re_n, s.re_lap) * l0, kernel=KERNELS[s.kernel],
            n0=n0, n0_lap=n0_lap, lam=lam, lap_coef=2.0 * case.dim / (lam * n0_lap),
            rho=case.physics.density, nu=case.physics.viscosity,
            gravity=np.array(case.physics.gravity, dtype=float),
            origin=np.array(case.domain.lower, dtype=float))


class Timers:
    """Wall time per phase [s], summed over steps."""

    def __init__(self):
        self.total = defaultdict(float)

    def phase(self, name):
        return _Phase(self.total, name)


class _Phase:
    def __init__(self, total, name):
        self.total, self.name = total, name

    def __enter__(self):
        self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        self.total[self.name] += time.perf_counter() - self.t0


class Stepper:
    """Advances the owned particles of one rank by one time step (collective)."""

    def __init__(self, case: Case, dist, solver, parts: Particles, balance_solver=None):
        self.case = case
        self.c = Constants.from_case(case)
        self.dist = dist
        self.solver = solver
        # scheme.gradient = balanced: the solver of its pair-vector correction
        self.balance_solver = balance_solver
        self.balance_iterations = []
        self.parts = parts
        self.timers = Timers()
        self.t = 0.0
        self.step_count = 0
        self.dt = case.time.dt_max
        self.ppe_iterations = []
        self.left_domain = 0
        self.n_ghost = 0
        self.escaped = []          # (time, id, position, velocity) of the first that left (rank 0)
        # Verlet skin of the step's single neighbour search: a step moves a particle by at
        # most about courant * l0, a pair closes in by twice that, plus 0.3 l0 of slack; the
        # halo reaches that far beyond re_max (at least l0)
        self.skin = (2.0 * case.time.courant + 0.3) * case.l0
        self.halo_margin = max(1.0 * case.l0, self.skin)
        # True when particles changed rank or left since the last PPE solve (decided
        # collectively by migrate and the removal), so the solver must rebuild
        self.layout_changed = True
        self.extra_searches = 0    # steps where a particle outran the skin (second search)
        self.keep_system = False   # tests: keep the last assembled PPE (by global ids)
        self.last_system = None
        self.n_star = np.zeros(parts.n)
        self.work = np.zeros(0)    # 1 + neighbour candidates of each owned particle (last step)
        self.wall_beta = np.array([w.beta for w in case.walls] or [0.5])
        # scheme.wall_reflection (2D walls): particles put back through a wall surface
        self.wall_surfaces = (WallSurfaces(case) if case.scheme.wall_reflection
                              and case.dim == 2 and case.walls else None)
        self.wall_reflections = 0      # on this rank

    def resume(self, t, step, left_domain):
        """Go on from a saved state at time t after ``step`` steps (the particles given to
        the constructor are that state): the next step is the one the run would have
        taken."""
        self.t, self.step_count, self.left_domain = float(t), int(step), int(left_domain)
        self.dt = self._next_dt()

    # -- helpers -----------------------------------------------------------
    def _exchange(self, halo, *owned):
        with self.timers.phase("exchange"):
            ghosts = halo.update(*owned)
        return [np.concatenate([o, g]) for o, g in zip(owned, ghosts)]

    def _candidates(self, x, nrows):
        """One cell search per step: candidates within re_max + skin of the owned rows."""
        c = self.c
        with self.timers.phase("neighbours"):
            return VerletLists(x, nrows, c.re_max, c.re_n, self.skin, c.origin)

    def _neighbours(self, verlet, x):
        """Neighbour lists of the owned rows among all local particles at positions x:
        within re_max (for the re_lap operators) and its re_n part (everything else)."""
        with self.timers.phase("neighbours"):
            return verlet.at(x)

    # -- the step ----------------------------------------------------------
    def step(self):
        case, c, s = self.case, self.c, self.case.scheme
        dt = self.dt
        dist = self.dist
        # 0. ownership: re-cut the slabs now and then, move particles to their owners
        with self.timers.phase("exchange"):
            every = case.parallel.rebalance_every
            if dist.size > 1 and every and (self.step_count % every == 0 or self.step_count == 1):
                # balance the work: a particle costs in proportion to its neighbour
                # candidates (search, operators and PPE row all loop over them), so a wall
                # particle far from the water costs a fraction of a fluid one; by count, the
                # rank holding more bare wall idles
                dist.rebalance(self.parts.x, self.work if len(self.work) == self.parts.n else None)
            moved_ranks = dist.migrate(self.parts)
            self.layout_changed |= moved_ranks is not self.parts
            self.parts = moved_ranks
            if self.layout_changed or (every and self.step_count % every == 0):
                # owned particles in cell order (whenever the rows are renumbered anyway, and
                # now and then on one rank): sorted neighbour lists, PPE rows that PETSc
                # inserts without shifting (measured: matrix creation 1.6 -> 1.1 ms at 1.7k
                # rows), memory walked forwards
                self.parts = self.parts.select(cell_order(self.parts.x, c.origin,
                                                          c.re_max + self.skin))
                self.layout_changed = True
            halo = dist.halo(self.parts.x, c.re_max + self.halo_margin)
        p = self.parts
        no = p.n
        fluid = p.kind == FLUID
        X, U, K = self._exchange(halo, p.x, p.u, p.kind)
        self.n_ghost = len(X) - no
        in_lap_all = K != DUMMY

        # one cell search per step: at x^t its candidates serve for re_lap (operators skip
        # pairs beyond their radius), its inner list for re_n
        verlet = self._candidates(X, no)
        (ptr, idx), (sptr, sidx) = verlet.candidates, verlet.inner_at_start
        self.work = 1.0 + np.diff(ptr)

        # 1. start-of-step number density n^t (only the sources that use it)
        need_nt = s.source in ("step", "step+relax", "mixed", "div+relax")
        if need_nt:
            with self.timers.phase("operators"):
                n_t = ops.number_density(X, sptr, sidx, no, c.re_n, c.kernel)
        # 2. explicit prediction: u* = u + dt (nu lap u + g) on fluid particles
        with self.timers.phase("operators"):
            acc = np.broadcast_to(c.gravity, (no, c.dim)).copy()
            if c.nu > 0.0:
                acc += c.nu * ops.laplacian_vector(X, U, ptr, idx, no, fluid, c.re_lap, c.kernel,
                                                   c.lap_coef)
            u_star = np.where(fluid[:, None], p.u + dt * acc, 0.0)
            x_star = p.x + dt * u_star
        if s.collision:
            # swept over the step from x^t with u* (operators.collision_impulse): pairs
            # that come closer than the collision distance at any moment of the step
            (Us,) = self._exchange(halo, u_star)
            with self.timers.phase("operators"):
                d_col = s.collision_distance * c.l0
                vmax = np.sqrt((Us ** 2).sum(axis=1)).max() if len(Us) else 0.0
                reach = d_col + 2.0 * dt * vmax
                # such a pair is within reach at x^t: the re_n list holds it if reach < re_n
                cptr, cidx = (sptr, sidx) if reach < c.re_n else (ptr, idx)
                du = ops.collision_impulse(X, Us, K == FLUID, cptr, cidx, no, d_col,
                                           s.restitution, dt)
                u_star = u_star + du
                x_star = x_star + dt * du
        Xs, Us = self._exchange(halo, x_star, u_star)
        (ptr, idx), (sptr, sidx) = self._neighbours(verlet, Xs)
        moved = dist.max(np.abs(x_star - p.x).max() if no else 0.0)
        if 2.0 * moved > self.halo_margin:
            raise Unstable(f"particles moved {moved:.3g} m in one step, more than the halo "
                           f"allows ({0.5 * self.halo_margin:.3g} m): lower time.courant or dt_max"
                           f"{self._safeguard_hint()}")

        # 3-4. number density at r*, boundary conditions, PPE unknowns
        with self.timers.phase("operators"):
            # n* (re_n), n*(re_lap) and the Laplacian's pair weights in one pass
            n_star, n_lap, w_lap = ops.densities(Xs, ptr, idx, no, c.re_n, c.re_lap, c.kernel)
            surface = self._surface(Xs, sptr, sidx, no, n_star, n_lap, K, halo)
        in_lap = p.kind != DUMMY
        with self.timers.phase("operators"):
            src = self._source(n_star, n_t if need_nt else None, fluid, dt, Xs, Us, sptr, sidx,
                               no, in_lap_all, X, ptr, idx, surface, halo, K)
        pres, surface = self._solve_ppe(w_lap, ptr, idx, no, in_lap, surface, src, dt, halo,
                                        in_lap_all)
        if s.wall_pressure == "extrapolated":
            # the active, free wall particles take the fluid pressure carried to them
            # hydrostatically (Adami et al. 2012) instead of their own PPE row's value
            (P,) = self._exchange(halo, pres)
            with self.timers.phase("operators"):
                pres = ops.wall_extrapolation(Xs, P, sptr, sidx, no,
                                              (p.kind != FLUID) & (p.kind != DUMMY) & ~surface,
                                              K == FLUID, c.re_n, c.kernel, c.rho, c.gravity)
        if s.clamp_negative:
            np.maximum(pres, 0.0, out=pres)

        # 6. pressure gradient at r*, correction (eqs. 10, 22-23)
        grad = self._gradient(halo, Xs, sptr, sidx, no, pres, in_lap_all, fluid, K)
        with self.timers.phase("operators"):
            du = -dt / c.rho * grad
            u_new = u_star + du
            x_new = x_star + dt * du
        # 7. particle regularisation (moves positions only)
        x_new += self._regularisation(halo, Xs, sptr, sidx, no, u_new, K, in_lap_all,
                                      fluid, surface, dt)
        if self.wall_surfaces is not None:
            with self.timers.phase("operators"):
                self.wall_reflections += self.wall_surfaces.reflect(p.x, x_new, u_new, fluid)
        p.u, p.x, p.p, p.surface = u_new, x_new, pres, surface
        self.n_star = n_star
        self.extra_searches += verlet.fresh_searches
        self.t += dt
        self.step_count += 1
        self._remove_escaped()
        self.dt = self._next_dt()

    def _gradient(self, halo, Xs, sptr, sidx, no, pres, use, fluid, K):
        """<grad P> at r* for the fluid rows (scheme.gradient: eq. 4, corrected, eq. 12,
        eq. 12 without P_hat, or balanced)."""
        c, s = self.c, self.case.scheme
        (P,) = self._exchange(halo, pres)
        if s.gradient == "balanced":
            return self._gradient_balanced(halo, Xs, sptr, sidx, no, P, use, fluid, K)
        if s.gradient == "original":
            with self.timers.phase("operators"):
                return ops.gradient_original(Xs, P, sptr, sidx, no, use, c.re_n, c.kernel,
                                             c.n0, fluid)
        if s.gradient == "corrected":
            with self.timers.phase("operators"):
                return ops.gradient_corrected(Xs, P, sptr, sidx, no, use, c.re_n, c.kernel,
                                              c.n0, fluid, s.gradient_min_det)
        if s.gradient == "symmetric":
            # eq. 12 with P_hat = 0
            with self.timers.phase("operators"):
                return ops.gradient_cmps(Xs, P, sptr, sidx, no, use, c.re_n, c.kernel, c.n0,
                                         fluid, np.zeros(len(P)))
        with self.timers.phase("operators"):
            pmin = ops.local_minimum(Xs, P, sptr, sidx, no, use, c.re_n)
        (Pmin,) = self._exchange(halo, pmin)
        with self.timers.phase("operators"):
            return ops.gradient_cmps(Xs, P, sptr, sidx, no, use, c.re_n, c.kernel, c.n0,
                                     fluid, Pmin)

    def _gradient_balanced(self, halo, Xs, sptr, sidx, no, P, use, fluid, K):
        """scheme.gradient = balanced (operators.gradient_balanced).  lam (one vector per
        particle) solves the graph Laplacian
        of the PPE's pairs, sum_j w_lap,ij (lam_j - lam_i) = -b_i with b_i = sum_j
        r_ij/|r_ij|^2 w_ij, on the solved fluid rows, lam = 0 on walls and the free surface:
        there the corrected pair vectors sum to zero, so the pair form's 2 P_i b_i error is
        gone while every pair term stays antisymmetric."""
        c, s = self.c, self.case.scheme
        w_lap, ptr, idx, Unk, Dir, rows, surface = self._ppe_pairs
        b = self._pair_imbalance(Xs, sptr, sidx, no, use, fluid) * (c.n0 / c.dim)
        with self.timers.phase("operators"):
            pmin = ops.local_minimum(Xs, P, sptr, sidx, no, use, c.re_n)
        with self.timers.phase("assembly"):
            # the same rows as the PPE; walls and the surface are Dirichlet rows (lam = 0)
            A = ops.ppe_rows(w_lap, ptr, idx, no, Unk, Dir | (K != FLUID), use, 1.0,
                             np.zeros(no), c.n0_lap)
        solved = fluid & ~surface
        rhs = np.where(solved[:, None], b, 0.0)[rows]
        with self.timers.phase("solve"):
            sol, its = self.balance_solver.solve(int(rows.sum()), A[0], A[1], A[2], rhs,
                                                 same_layout=False)
        self.balance_iterations.append(its)
        lam = np.zeros((no, c.dim))
        lam[rows] = sol
        lam[~solved] = 0.0
        Lam, Pmin = self._exchange(halo, lam, pmin)
        with self.timers.phase("operators"):
            return ops.gradient_balanced(Xs, P, Pmin, Lam, sptr, sidx, ptr, idx, no, use,
                                         c.re_n, c.re_lap, c.kernel, c.n0, fluid,
                                         s.gradient_stabiliser)

    def _pair_imbalance(self, Xs, sptr, sidx, no, use, rows):
        """d/n0 sum_j r_ij/|r_ij|^2 w_ij (re_n) for the given rows: the gradient of the
        particle concentration (shifting), the zeroth moment of the pair form (balanced);
        eq. 12's pair form with P = 1 and P_hat = 0, halved."""
        c = self.c
        with self.timers.phase("operators"):
            return 0.5 * ops.gradient_cmps(Xs, np.ones(len(Xs)), sptr, sidx, no, use, c.re_n,
                                           c.kernel, c.n0, rows, np.zeros(len(Xs)))

    def _regularisation(self, halo, Xs, sptr, sidx, no, u_new, K, use, fluid, surface, dt):
        """Position change of the regularisation (method.md section 5, cause 2)."""
        c, s = self.c, self.case.scheme
        if s.regularisation == "xsph" and s.xsph_epsilon > 0:
            # XSPH on the advection velocity
            (Un,) = self._exchange(halo, u_new)
            with self.timers.phase("operators"):
                return dt * s.xsph_epsilon * ops.smoothing(
                    Xs, Un, sptr, sidx, no, K == FLUID, c.re_n, c.kernel, c.n0, fluid)
        if s.regularisation == "shifting" and s.shifting_coefficient > 0:
            rows = fluid & ~surface
            if not s.shifting_near_surface:
                (S,) = self._exchange(halo, surface)
                rows &= ~ops.any_neighbour(Xs, sptr, sidx, no, S & (K == FLUID), c.re_n)
            grad_c = self._pair_imbalance(Xs, sptr, sidx, no, use, rows)
            with self.timers.phase("operators"):
                dr = -s.shifting_coefficient * c.l0 ** 2 * grad_c
                if s.shifting_max > 0:
                    cap = s.shifting_max * c.l0
                    size = np.sqrt((dr ** 2).sum(axis=1))
                    dr *= np.minimum(1.0, cap / np.maximum(size, 1e-300))[:, None]
                return dr
        return 0.0

    def _surface(self, Xs, sptr, sidx, no, n_star, n_lap, K, halo):
        """Dirichlet (P = 0) flags of the owned rows (method.md section 4)."""
        c, s, p = self.c, self.case.scheme, self.parts
        rule = s.surface_rule
        if rule == "single":
            surf = n_star < s.surface_beta * c.n0
        else:
            if rule == "two_radius":
                surf = (n_star < s.surface_beta * c.n0) & (n_lap < s.surface_beta2 * c.n0_lap)
            else:
                surf = c.dim * n_lap / c.n0_lap < s.surface_divergence
        wall = p.kind != FLUID
        if s.wall_model == "single_layer":
            # eq. 28: a wall particle with no fluid within re_n is inactive (out of the PPE,
            # P = 0); eq. 29: an active one is a surface particle below beta_wall n0
            active = ops.any_neighbour(Xs, sptr, sidx, no, K == FLUID, c.re_n)
            beta = self.wall_beta[np.maximum(p.wall, 0)]
            thin = n_star < beta * c.n0
            if s.wall_surface == "near_surface":
                # eq. 29 only where the free surface is near: a covered wall particle whose
                # n* is low for geometric reasons (a corner) stays in the PPE
                (S,) = self._exchange(halo, surf & (p.kind == FLUID))
                thin &= ops.any_neighbour(Xs, sptr, sidx, no, S, c.re_n)
            surf = np.where(wall, ~active | thin, surf)
        return surf & (p.kind != DUMMY)

    def _source(self, n_star, n_t, fluid, dt, Xs, Us, ptr, idx, no, use, X, lptr, lidx,
                surface, halo, K):
        """Right-hand side b of -lap P = b for every owned row (method.md section 3)."""
        c, s = self.c, self.case.scheme
        scale = c.rho / dt ** 2 / c.n0
        if s.source == "original":
            return s.relaxation * scale * (n_star - c.n0)
        if s.source == "step":
            return s.relaxation * scale * (n_star - n_t)
        err = n_t - c.n0
        if s.relax_smoothing:
            # Shepard average of the density error over the non-surface fluid within
            # re_lap (at the start-of-step positions X, lists at x* are close enough)
            E, S = self._exchange(halo, err, surface)
            err = ops.shepard_average(X, E, lptr, lidx, no, (K == FLUID) & ~S, c.re_lap,
                                      c.kernel)
        relax = np.where(fluid, s.gamma * err, 0.0)
        if s.source == "step+relax":
            return scale * (s.alpha * (n_star - n_t) + relax)
        div = ops.divergence(Xs, Us, ptr, idx, no, use, c.re_n, c.kernel, c.n0)
        if s.source == "div+relax":
            return scale * (-s.alpha * dt * c.n0 * div + relax)
        return scale * (-dt * c.n0 * div + relax)     # mixed (Tanaka & Masunaga)

    def _solve_ppe(self, w_lap, ptr, idx, no, in_lap, surface, src, dt, halo, in_lap_all):
        """Number the rows, assemble this rank's rows, solve (collective).

        Every owned particle in the Laplacian has a row; surface particles' rows are
        Dirichlet rows (P = 0), so the system's size changes only when particles move
        between ranks or leave, and the solver may keep its preconditioner.  Returns the
        pressure of the owned particles and the final surface flags (a particle with no
        neighbour in the Laplacian becomes a surface particle).
        """
        c, s = self.c, self.case.scheme
        diag_extra = np.full(no, s.compressibility * c.rho / dt ** 2)
        unknown, start = self._number_unknowns(in_lap)
        rows = unknown >= 0
        for attempt in range(2):
            Unk, Dir = self._exchange(halo, unknown, surface)
            with self.timers.phase("assembly"):
                A = ops.ppe_rows(w_lap, ptr, idx, no, Unk, Dir, in_lap_all, c.lap_coef,
                                 diag_extra, c.lap_coef * c.n0_lap)
            isolated = (A[3] == 0.0) & ~surface[rows] & (s.compressibility == 0.0)
            if not self.dist.any(isolated.any()):
                break
            # a particle with no neighbour in the Laplacian cannot be solved for: it is a
            # splash, so it is a surface particle (P = 0)
            surface = surface.copy()
            surface[np.flatnonzero(rows)[isolated]] = True
        free = rows & ~surface
        rhs = np.where(free, src, 0.0)[rows]
        if self.keep_system:
            self.last_system = dict(rows_gid=self.parts.gid[rows], start=start, ptr=A[0],
                                    cols=A[1], vals=A[2], rhs=rhs)
        guess = np.where(free, self.parts.p, 0.0)[rows] if self.case.solver.warm_start else None
        with self.timers.phase("solve"):
            sol, its = self.solver.solve(int(rows.sum()), A[0], A[1], A[2], rhs, guess,
                                         same_layout=not self.layout_changed)
        self.layout_changed = False
        self.ppe_iterations.append(its)
        # the balanced gradient's graph Laplacian is built on the same pairs and rows
        self._ppe_pairs = (w_lap, ptr, idx, Unk, Dir, rows, surface)
        pres = np.zeros(no)
        pres[rows] = sol
        pres[~free] = 0.0
        return pres, surface

    def _number_unknowns(self, mask):
        """Global unknown numbers: this rank's unknowns are start, start+1, ...; -1 elsewhere."""
        start = self.dist.exscan(int(mask.sum()))
        unknown = np.full(len(mask), -1, dtype=np.int64)
        unknown[mask] = start + np.arange(int(mask.sum()))
        return unknown, start

    def _remove_escaped(self):
        p = self.parts
        lo, hi = self.c.origin, np.array(self.case.domain.upper)
        bad = ((p.x < lo) | (p.x > hi) | ~np.isfinite(p.x)).any(axis=1)
        nbad = self.dist.sum(int(bad.sum()))
        if nbad:
            self.left_domain += nbad
            seen = self.dist.gather([(self.t, int(g), x.tolist(), v.tolist()) for g, x, v in
                                     zip(p.gid[bad], p.x[bad], p.u[bad])])
            if seen is not None and len(self.escaped) < 20:
                self.escaped += [e for part in seen for e in part][:20 - len(self.escaped)]
            self.parts = p.select(~bad)
            self.n_star = self.n_star[~bad]
            self.work = self.work[~bad]
            self.layout_changed = True

    def _next_dt(self):
        case, c = self.case, self.c
        fluid = self.parts.kind == FLUID
        vmax = self.dist.max(np.sqrt((self.parts.u[fluid] ** 2).sum(axis=1)).max()
                             if fluid.any() else 0.0)
        self.vmax = vmax
        if not np.isfinite(vmax) or vmax > case.time.max_speed:
            raise Unstable(f"a fluid particle reached {vmax:.3g} m/s at t = {self.t:.4g} s "
                           f"(time.max_speed = {case.time.max_speed:.3g} m/s): the run is "
                           f"blowing up{self._safeguard_hint()}")
        dt = case.time.dt_max
        if vmax > 0:
            dt = min(dt, case.time.courant * c.l0 / vmax)
        if c.nu > 0:
            dt = min(dt, 0.125 * c.l0 ** 2 / c.nu)
        if dt < case.time.dt_min:
            raise Unstable(f"time step {dt:.3g} s fell below time.dt_min = {case.time.dt_min:.3g} s "
                           f"at t = {self.t:.4g} s (max speed {vmax:.3g} m/s): the run is "
                           f"blowing up{self._safeguard_hint()}")
        return dt

    def _safeguard_hint(self):
        """Blow-up messages name the safeguards the case leaves off (README 'Schemes':
        breaking, splashing flow needs them; the dam-break cases turn both on)."""
        s = self.case.scheme
        off = [k for k in ("collision", "clamp_negative") if not getattr(s, k)]
        if not off:
            return ""
        return ("; violent flow (breaking, splash) needs the safeguards "
                + " and ".join(f"scheme.{k}: true" for k in off) + ", off in this run")
