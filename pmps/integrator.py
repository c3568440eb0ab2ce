"""One semi-implicit MPS time step (method.md section 6), built once from the stages a
case needs.

The stepper is handed a :class:`~pmps.parallel.Distributor` (all communication goes
through it and the halo it builds); the physics are the stages of :mod:`pmps.stages` and
the boundaries of :mod:`pmps.boundaries`, chosen from the case when the stepper is made.
A stage the case does not use is not built: no viscous term when nu = 0, no collision
pass unless the safeguard is on, no n^t unless the source needs it.
"""
from __future__ import annotations

import math

import numpy as np

from .boundaries import hooks as boundaries
from .neighbours import cell_order
from .parallel import GlobalIds
from .particles import Particles
from .stages.collision import Collision
from .stages.gradients import SurfaceNormal
from .stages.prediction import Prediction
from .stages.pressure import Pressure
from .stages.setup import Constants, Setup, build
from .state import LocalState
from .timers import Timers


class Unstable(RuntimeError):
    """The run is blowing up (time step below dt_min, speed above max_speed)."""


# the steps before an output time are made equal once it is this many steps away
EVEN_STEPS = 10
# time.settle: the share of its velocity a fluid particle keeps after each settling step
# (0.9 settles the still tank's transient in about 30 steps, docs/schemes.md "Settling")
SETTLE_DAMPING = 0.9


def step_towards(t, dt, targets, tol):
    """(step, landing time or None) from t with the time step dt, given the times not to
    step past (the next frame, probe row, the end).  Within EVEN_STEPS steps of the
    nearest target the stretch to it is cut into equal steps (n of r/n, r the stretch, n
    the fewest that keep each within dt), so no step is much shorter than its neighbours
    (a short step's source terms jump: docs/schemes.md, "Steps that land"); the last one
    lands on it.  A target within dt/2 after the nearest one is aimed at instead (the
    nearer output is then written there).  Within tol of a target, or of a whole number of
    steps dt from it, dt itself is kept."""
    ahead = [T for T in targets if T > t + tol]
    if not ahead:
        return dt, None
    aim = min(ahead)
    aim = max(T for T in ahead if T - aim < 0.5 * dt)
    r = aim - t
    if r < dt - tol:
        return r, aim
    whole = round(r / dt)
    if abs(r - whole * dt) <= tol * whole or r > EVEN_STEPS * dt:
        return dt, None
    return r / math.ceil(r / dt), None


class Stepper:
    """Advances the owned particles of one rank by one time step (collective)."""

    def __init__(self, case, dist, parts: Particles, next_id=None, boundaries_extra=()):
        """``next_id``: the first global id not yet used (default: after the largest id of
        ``parts`` over all ranks); ``boundaries_extra``: boundary objects to add to the
        case's own (tests)."""
        self.case, self.dist, self.parts = case, dist, parts
        self.c = Constants.from_case(case)
        self.timers = Timers()
        setup = Setup(case, self.c, dist, self.timers)
        s = case.scheme
        self.prediction = Prediction(setup)
        self.collision = Collision(setup) if s.collision else None
        self.surface_rule = build("surface_rule", setup)
        self.source = build("source", setup)
        self.pressure = Pressure(setup)
        self.gradient = build("gradient", setup)
        self.surface_normal = SurfaceNormal.build(setup)
        self.regularisation = build("regularisation", setup)
        self.boundaries = boundaries.build(setup, boundaries_extra)
        self.clamp = s.clamp_negative
        # what the stages need computed for them (n_start: n^t at the step's start)
        self.needs = set().union(*(getattr(x, "needs", ()) for x in (
            self.surface_rule, self.source, self.gradient, self.regularisation)))
        if next_id is None:
            next_id = int(dist.max(parts.gid.max() + 1 if parts.n else 0))
        self.ids = GlobalIds(dist, next_id)
        self.t, self.step_count, self.dt = 0.0, 0, case.time.dt_max
        # scheme.step_fall: the source terms' reference step of the last step (None: none yet)
        self.step_fall, self.dt_ref = case.scheme.step_fall, None
        # times within t_tol of each other are one (a step landing on an output time)
        self.t_tol = 1.0e-6 * case.time.dt_max
        self._landing = None
        # Verlet skin of the step's single neighbour search: a step moves a particle by at
        # most about courant * l0, a pair closes in by twice that, plus 0.3 l0 of slack; the
        # halo reaches that far beyond re_max (at least l0)
        self.skin = (2.0 * case.time.courant + 0.3) * case.l0
        self.halo_margin = max(1.0 * case.l0, self.skin)
        # particles changed rank, left or were born since the last PPE solve (decided
        # collectively), so the solver must rebuild
        self.layout_changed = True
        self.extra_searches = 0    # steps where a particle outran the skin (second search)
        self.n_star = np.zeros(parts.n)
        self.work = np.zeros(0)    # 1 + neighbour candidates of each owned particle (last step)
        self.n_ghost = 0
        self.state = None          # the last step's LocalState
        self.vmax = 0.0
        # the first step obeys the limits too (an initial velocity field, a viscous flow)
        self.dt = self._next_dt()

    def resume(self, t, step, removed=0, saved=None):
        """Go on from a saved state at time t after ``step`` steps, ``removed`` particles
        having been removed before it, ``saved`` the boundaries' state of its frame (the
        particles given to the constructor are that state): the next step is the one the
        run would have taken."""
        self.t, self.step_count = float(t), int(step)
        self.boundaries.resume(removed, saved)
        self.dt = self._next_dt()

    def densities_now(self):
        """(n, fluid surface flags) of the owned rows at their current positions: n (re_n)
        and the case's free-surface rule applied to it, as a step applies them to n*; for
        the monitors before the first step (collective, changes nothing)."""
        halo = self.dist.halo(self.parts.x, self.c.re_max + self.halo_margin, self.c.periodic)
        st = LocalState(self.parts, halo, self.timers, self.dt, self.c, same_layout=True)
        st.search(self.skin)
        st.move_to(self.parts.x, self.parts.u)     # n, n(re_lap) at x^t
        return st.n_star, self.surface_rule(st)

    def settle(self, steps):
        """time.settle: ``steps`` steps of the water at rest before t = 0 (collective), the
        fluid's velocity damped by SETTLE_DAMPING after each and the inflow rows held
        still, so the lattice takes the compression the scheme's source holds its
        hydrostatic pressure with; then the clock, the step count and the solver's tallies
        start again at 0 from the settled positions and pressure."""
        self.parts.u[self.parts.moves] = 0.0
        for _ in range(steps):
            self.step(settling=True)
            self.parts.u[self.parts.fluid] *= SETTLE_DAMPING
        # the water starts at rest (where it cannot rest, over a crest, it had begun to flow)
        self.parts.u[self.parts.fluid] = 0.0
        self.parts.accel[self.parts.fluid] = 0.0
        self.t, self.step_count, self.extra_searches = 0.0, 0, 0
        self.dt_ref = None
        # the summary's tallies and phase times are the run's (summary.json "settle": these)
        for tally in (self.pressure.iterations, getattr(self.gradient, "iterations", None),
                      self.timers.total):
            if tally is not None:
                tally.clear()
        self.dt = self._next_dt()

    @property
    def ppe_iterations(self):
        return self.pressure.iterations

    # -- the step ----------------------------------------------------------
    def step(self, until=(), settling=False):
        """One step of every rank (collective), in the order of method.md section 6.
        ``until``: times not to step past (output times, the end): the steps before the
        nearest are made equal and the last lands on it (step_towards); ``settling``: a
        step of :meth:`settle`."""
        self._landing = None
        nominal = self.dt
        if self.step_fall is not None and self.dt_ref is not None:
            nominal = max(nominal, self.step_fall * self.dt_ref)   # scheme.step_fall
        self.dt_ref = nominal
        if until:
            self.dt, self._landing = step_towards(self.t, self.dt, until, self.t_tol)
        st = self._local_state()                       # slabs, halo, ghosts, lists at x^t
        st.dt_nominal, st.t, st.settling = nominal, self.t, settling
        with self.timers.phase("operators"):
            if "n_start" in self.needs:
                st.n_start = st.number_density()       # n^t
            u, x = self.prediction(st)                 # u*, r*
            if self.collision is not None:
                u, x = self.collision(st, u, x)
        st.move_to(x, u)                               # ghosts, lists, n* at r*
        self._check_move(st, x)
        with self.timers.phase("operators"):
            fluid_rule = self.surface_rule(st)          # then the walls' rules; dummy rows
            st.surface = self.boundaries.surface(st, fluid_rule) & st.in_ppe_owned  # have no row
            rhs = self.boundaries.source(st, self.source(st))   # corner rows
        st.p, st.surface = self.pressure(st, rhs)      # numbering, rows, solve
        with self.timers.phase("operators"):
            self.boundaries.after_solve(st)            # wall pressure
            if self.clamp:
                np.maximum(st.p, 0.0, out=st.p)
            grad = self.gradient(st)
            if self.surface_normal is not None:
                grad = self.surface_normal(st, grad)
            du = -st.dt / self.c.rho * grad            # eq. 10
            u_new, x_new = u + du, x + st.dt * du      # eqs. 22-23
            if self.regularisation is not None:
                x_new += self.regularisation(st, u_new)
            self.boundaries.after_move(st, x_new, u_new)   # reflection
        self._finish(st, x_new, u_new)

    def _local_state(self):
        """Ownership (slabs re-cut now and then, particles sent to their owners and put in
        cell order), the halo, the ghosts and the neighbour lists at x^t."""
        c, dist, every = self.c, self.dist, self.case.parallel.rebalance_every
        with self.timers.phase("exchange"):
            if dist.size > 1 and every and (self.step_count % every == 0 or self.step_count == 1):
                # balance the work: a particle costs in proportion to its neighbour
                # candidates, so bare wall far from the water counts for little
                dist.rebalance(self.parts.x, self.work if len(self.work) == self.parts.n else None)
            owned = dist.migrate(self.parts)
            self.layout_changed |= owned is not self.parts
            self.parts = owned
            if self.layout_changed or (every and self.step_count % every == 0):
                # cell order whenever the rows are renumbered anyway (and now and then):
                # sorted neighbour lists and PPE rows, memory walked forwards
                self.parts = self.parts.select(cell_order(self.parts.x, c.origin,
                                                          c.re_max + self.skin))
                self.layout_changed = True
            halo = dist.halo(self.parts.x, c.re_max + self.halo_margin, c.periodic)
        st = LocalState(self.parts, halo, self.timers, self.dt, c,
                        same_layout=not self.layout_changed)
        self.layout_changed = False
        st.search(self.skin)
        self.n_ghost = st.n_ghost
        self.work = 1.0 + np.diff(st.wide.ptr)
        return st

    def _check_move(self, st, x):
        moved = self.dist.max(np.abs(x - st.parts.x).max() if st.n else 0.0)
        if 2.0 * moved > self.halo_margin:
            raise Unstable(f"particles moved {moved:.3g} m in one step, more than the halo "
                           f"allows ({0.5 * self.halo_margin:.3g} m): lower time.courant or dt_max"
                           f"{self._safeguard_hint()}")

    def _finish(self, st, x, u):
        """The step's results into the owned particles; removals, births, the next dt."""
        p = st.parts
        p.u, p.x, p.p, p.surface = u, x, st.p, st.surface
        self.n_star = st.n_star
        self.extra_searches += st.verlet.fresh_searches
        self.state = st
        # a landing step ends on its target exactly (not off by the rounding of t + dt)
        self.t = self._landing if self._landing is not None else self.t + st.dt
        self.step_count += 1
        gone = self.boundaries.remove(p, self.t)
        if gone is not None:
            self.parts = p.select(~gone)
            self.n_star, self.work = self.n_star[~gone], self.work[~gone]
            self.layout_changed = True
        self._add(self.boundaries.create(st))
        self.dt = self._next_dt()
        with self.timers.phase("monitors"):
            self.boundaries.after_step(self.parts, self.t)

    def _add(self, born):
        """Particles created by the boundaries get fresh global ids (collective: every rank
        allocates, with 0 when it creates none)."""
        if not self.boundaries.hooks["create"]:
            return
        new = Particles.concat(born, self.c.dim)
        if new.n > 1:
            # in position order, along the slab axis first: rank blocks then follow one
            # global order, so a particle's id does not depend on the ranks or the cuts
            axis = self.dist.axis
            keys = [new.x[:, a] for a in reversed(range(self.c.dim)) if a != axis]
            new = new.select(np.lexsort(keys + [new.x[:, axis]]))
        new.gid = self.ids.allocate(new.n)
        if not self.dist.any(new.n > 0):
            return
        self.parts = Particles.concat([self.parts, new], self.c.dim)
        self.n_star = np.concatenate([self.n_star, np.full(new.n, self.c.n0)])
        self.work = np.concatenate([self.work, np.full(new.n, self.work.mean() if len(self.work) else 1.0)])
        self.layout_changed = True

    def _next_dt(self):
        case, c = self.case, self.c
        fluid = self.parts.moves     # the fluid and the inflow rows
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
        """Blow-up messages name the safeguards the case leaves off (docs/schemes.md:
        breaking, splashing flow needs them; the dam-break cases turn both on)."""
        s = self.case.scheme
        off = [k for k in ("collision", "clamp_negative") if not getattr(s, k)]
        if not off:
            return ""
        return ("; violent flow (breaking, splash) needs the safeguards "
                + " and ".join(f"scheme.{k}: true" for k in off) + ", off in this run")
