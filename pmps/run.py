"""Builds a run from a validated case and drives the time loop (collective).

Writes into the run directory: state.h5 + state.xdmf (frames), probes.csv, summary.json
and case.yaml (the validated case, as run).  On any failure the files written so far
stay readable and summary.json records what stopped the run.
"""
from __future__ import annotations

import json
import os
import platform
import time

import numpy as np
import yaml

from . import geometry, operators
from .case import Case
from .integrator import Stepper, Unstable
from .monitors import WallLines, monitor_values
from .io import ProbeTable, StateFile, write_xdmf
from .particles import DUMMY, FLUID, KIND_NAMES, Particles
from .parallel import Distributor
from .ppe import PressureSolver, SolverError

# errors raised on every rank at once (decided from global reductions): after one of
# these the ranks can still finish collectively
COLLECTIVE_ERRORS = (Unstable, SolverError, KeyboardInterrupt)


def initial_particles(case: Case, dist: Distributor) -> Particles:
    """Generate the case's particles (identically on every rank) and keep this rank's slab."""
    x, kind, wall = geometry.generate(case)
    gid = np.arange(len(x), dtype=np.int64)
    dist.cuts = _initial_cuts(x, dist)
    mine = dist.owner(x) == dist.rank
    n = int(mine.sum())
    return Particles(x[mine].copy(), np.zeros((n, case.dim)), np.zeros(n), kind[mine], gid[mine],
                     wall=wall[mine])


def _initial_cuts(x, dist):
    if dist.size == 1:
        return dist.cuts
    c = np.sort(x[:, dist.axis])
    k = (len(c) * np.arange(1, dist.size)) // dist.size
    inner = 0.5 * (c[k - 1] + c[k])
    return np.concatenate([[-np.inf], inner, [np.inf]])


class Run:
    """One simulation: particles, stepper, solver and output on this rank."""

    def __init__(self, case: Case, out_dir, dist=None, quiet=False):
        self.case = case
        self.out_dir = out_dir
        self.dist = dist or Distributor(axis=case.parallel.axis)
        self.quiet = quiet or self.dist.rank != 0
        parts = initial_particles(case, self.dist)
        self.solver = PressureSolver(self.dist.comm_for_petsc(), case.solver.prefix,
                                     case.solver.options, case.solver.reuse_preconditioner)
        # scheme.gradient = balanced: its correction's graph Laplacian has a solver of its
        # own (options -bal_*; the correction needs no more than 4 digits)
        self.balance_solver = (PressureSolver(self.dist.comm_for_petsc(), "bal_",
                                              {"ksp_rtol": 1.0e-4}, what="balanced-gradient")
                               if case.scheme.gradient == "balanced" else None)
        self.stepper = Stepper(case, self.dist, self.solver, parts, self.balance_solver)
        self.n_initial = {KIND_NAMES[k]: self.dist.sum(int((parts.kind == k).sum()))
                          for k in KIND_NAMES}
        self.status = "not started"
        self.walls = WallLines(case) if case.dim == 2 else None
        self.penetration = {"max_count": 0, "steps_with_penetration": 0, "first_time": None}

    # -- observables ---------------------------------------------------------
    def probe_values(self):
        p = self.stepper.parts
        use = p.kind != DUMMY
        sums = np.zeros(2 * len(self.case.probes))
        for k, pr in enumerate(self.case.probes):
            sums[2 * k:2 * k + 2] = operators.probe_sums(
                p.x, p.p, use, np.array(pr.position), pr.radius * self.case.l0)
        sums = self.dist.sum(sums) if len(sums) else sums
        values = [swp / sw if sw > 0 else 0.0 for swp, sw in sums.reshape(-1, 2)]
        n_star = self.stepper.n_star if self.stepper.step_count else None
        return values + monitor_values(self.case, p, n_star, self.stepper.c.n0, self.dist)

    def check_walls(self):
        """Count fluid particles on or behind a wall's particle line (every step)."""
        if self.walls is None:
            return
        n = self.walls.count(self.stepper.parts, self.dist)
        pen = self.penetration
        if n:
            pen["steps_with_penetration"] += 1
            pen["max_count"] = max(pen["max_count"], n)
            if pen["first_time"] is None:
                pen["first_time"] = self.stepper.t

    # -- the loop --------------------------------------------------------------
    def run(self):
        case, st, dist = self.case, self.stepper, self.dist
        root = dist.rank == 0
        if root:
            os.makedirs(self.out_dir, exist_ok=True)
            with open(os.path.join(self.out_dir, "case.yaml"), "w") as f:
                yaml.safe_dump(_plain(case.to_dict()), f, sort_keys=False)
        dist.barrier()
        h5 = StateFile(os.path.join(self.out_dir, "state.h5"), dist, _plain(case.to_dict()),
                       case.dim, case.l0)
        columns = [p.name for p in case.probes] + [m.name for m in case.monitors]
        probes = ProbeTable(os.path.join(self.out_dir, "probes.csv"), columns, active=root)
        t_wall0 = time.perf_counter()
        next_frame, next_probe = 0.0, 0.0
        last_progress = t_wall0
        ref = None
        eps = 1e-12
        self.status = "running"
        try:
            while True:
                if st.t >= next_frame - eps:
                    with st.timers.phase("output"):
                        h5.write(st.t, st.step_count, st.parts)
                        if root:
                            write_xdmf(os.path.join(self.out_dir, "state.xdmf"), "state.h5",
                                       h5.frames, case.dim)
                    next_frame += case.output.interval
                if columns and st.t >= next_probe - eps:
                    with st.timers.phase("output"):
                        probes.write(st.t, self.probe_values())
                    next_probe += case.output.probe_interval
                if st.t >= case.time.end - eps:
                    break
                st.step()
                with st.timers.phase("monitors"):
                    self.check_walls()
                now = time.perf_counter()
                if ref is None:
                    # rate and ETA count from the end of the first step: it includes
                    # numba's compilation on a first run
                    ref = (now, st.t, st.step_count)
                if not self.quiet and case.output.progress and now - last_progress > case.output.progress:
                    self._progress(now, ref)
                    last_progress = now
            self.status = "finished"
        except BaseException as e:  # keep what was written, record why it stopped
            self.status = f"failed at t = {st.t:.6g} s, step {st.step_count}: {e}"
            collective = isinstance(e, COLLECTIVE_ERRORS)
            self._finish(t_wall0, h5, probes, collective)
            raise
        self._finish(t_wall0, h5, probes, True)
        return self

    def _finish(self, t_wall0, h5, probes, collective):
        """Close the files and write summary.json.  After an error raised on some ranks
        only, nothing collective may run: rank 0 then writes what it knows alone."""
        self.wall_time = time.perf_counter() - t_wall0
        probes.close()
        if collective:
            h5.close()
            self._write_summary()
        elif self.dist.rank == 0:
            with open(os.path.join(self.out_dir, "summary.json"), "w") as f:
                json.dump({"case": self.case.name, "status": self.status,
                           "ranks": self.dist.size, "steps": self.stepper.step_count,
                           "time": self.stepper.t}, f, indent=1)

    def _progress(self, now, ref):
        """One progress line; rate and ETA from the steps since ``ref`` = (wall time,
        simulated time, step count) at the end of the first step."""
        st, end = self.stepper, self.case.time.end
        its = st.ppe_iterations[-1] if st.ppe_iterations else 0
        head = (f"pmps: t = {st.t:.4f} / {end:g} s  step {st.step_count}  dt = {st.dt:.2e} s  "
                f"PPE its {its}")
        wall, t0, n0 = now - ref[0], ref[1], ref[2]
        if st.step_count == n0 or wall <= 0.0 or st.t <= t0:
            print(head + "  (first step: includes numba's compilation on a first run)", flush=True)
            return
        rate = (st.step_count - n0) / wall
        eta = wall * (end - st.t) / (st.t - t0)
        print(head + f"  {rate:.1f} steps/s  ETA {eta:.0f} s", flush=True)

    def summary(self):
        st, dist = self.stepper, self.dist
        counts = {KIND_NAMES[k]: dist.sum(int((st.parts.kind == k).sum())) for k in KIND_NAMES}
        # mean over ranks (the phases then add up to at most the loop time) and the
        # slowest rank's figure
        names = sorted(set().union(*dist.bcast(dist.gather(list(st.timers.total)))))
        mine = np.array([st.timers.total.get(k, 0.0) for k in names])
        phases = dict(zip(names, (dist.sum(mine) / dist.size).tolist()))
        phases_max = dict(zip(names, [dist.max(v) for v in mine]))
        load = dist.bcast(dist.gather((st.parts.n, st.n_ghost)))
        # the slabs balance work (1 + neighbour candidates per particle, last step)
        work = dist.bcast(dist.gather(float(st.work.sum()) if len(st.work) == st.parts.n else 0.0))
        its = st.ppe_iterations
        out = {
            "case": self.case.name,
            "status": self.status,
            "ranks": dist.size,
            "steps": st.step_count,
            "time": st.t,
            "wall_time_s": getattr(self, "wall_time", None),
            "particles_initial": self.n_initial,
            "particles_final": counts,
            "particles_left_domain": st.left_domain,
            "particles_left_domain_first": st.escaped,
            "wall_penetration": self.penetration,
            "wall_reflections": dist.sum(int(st.wall_reflections)),
            "ppe_iterations": {"mean": float(np.mean(its)) if its else 0.0,
                               "max": int(max(its)) if its else 0, "per_step": its},
            "phase_time_s": phases,
            "phase_time_max_s": phases_max,
            "extra_neighbour_searches": dist.sum(st.extra_searches),
            "preconditioner_setups": self.solver.setups,
            "load": {"owned": [a for a, _ in load], "ghosts": [b for _, b in load],
                     "imbalance": max(a for a, _ in load) / max(1e-300, np.mean([a for a, _ in load])),
                     "work": work, "work_imbalance": max(work) / max(1e-300, float(np.mean(work)))},
            "lattice": {"n0": st.c.n0, "n0_lap": st.c.n0_lap, "lambda": st.c.lam},
            "machine": {"python": platform.python_version(), "host_cpus": os.cpu_count()},
        }
        if self.balance_solver is not None:
            bi = st.balance_iterations
            out["balance_iterations"] = {"mean": float(np.mean(bi)) if bi else 0.0,
                                         "max": int(max(bi)) if bi else 0}
        return out

    def _write_summary(self):
        s = self.summary()
        if self.dist.rank == 0:
            with open(os.path.join(self.out_dir, "summary.json"), "w") as f:
                json.dump(s, f, indent=1)


def _plain(obj):
    """Tuples to lists, recursively (YAML/JSON friendly)."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj
