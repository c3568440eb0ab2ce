"""Builds a run from a validated case and drives the time loop (collective).

Writes into the run directory: state.h5 + state.xdmf (frames), probes.csv, summary.json
and case.yaml (the validated case, as run).  On any failure the files written so far
stay readable and summary.json records what stopped the run.  A restarted run goes on
from the last frame of its run directory, appending to the same files.
"""
from __future__ import annotations

import json
import os
import platform
import signal
import time
import traceback

import numpy as np
import yaml

from . import geometry, operators
from .case import Case
from .case.restart import restart_change
from .initial import RestartError, initial_particles, initial_velocity, next_free_id
from .integrator import Stepper, Unstable
from .monitors import face_sums, monitor_values
from .io import ProbeTable, StateFile, write_xdmf
from .io.hdf5 import NoSpace, read_last_frame
from .io.rundir import write_atomic
from .particles import KIND_NAMES, is_inflow
from .parallel import Distributor
from .ppe import SolverError


class Interrupted(Exception):
    """SIGINT or SIGTERM reached some rank: every rank stopped at the same step boundary."""

    def __init__(self, message, signum):
        super().__init__(message)
        self.signum = signum


# errors raised on every rank at once (decided from global reductions): after one of
# these the ranks can still finish collectively
COLLECTIVE_ERRORS = (Unstable, SolverError, Interrupted, NoSpace)

__all__ = ["Run", "RestartError", "COLLECTIVE_ERRORS", "Interrupted", "StopSignals",
           "initial_particles"]


class StopSignals:
    """SIGINT and SIGTERM only set a flag; the loop combines the flags of all ranks at
    each step boundary, so every rank stops after the same step (mpirun turns Ctrl-C
    into SIGTERM to the ranks; a job scheduler sends SIGTERM)."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.caught = None       # the first signal's number
        self._old = {}

    def _handler(self, signum, frame):
        if self.caught is None:
            self.caught = signum

    def install(self):
        try:
            for s in self.SIGNALS:
                self._old[s] = signal.signal(s, self._handler)
        except ValueError:       # not the main thread: signals stay as they were
            pass
        return self

    def restore(self):
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}


class Run:
    """One simulation: particles, stepper, solver and output on this rank."""

    def __init__(self, case: Case, out_dir, dist=None, quiet=False, restart=False):
        """``restart``: go on from the last frame of out_dir/state.h5 (RestartError when
        there is none, or it is not this case's), appending to the run's files."""
        self.case = case
        self.out_dir = out_dir
        self.dist = dist or Distributor(axis=case.parallel.axis)
        self.quiet = quiet or self.dist.rank != 0
        generated = geometry.generate(case)
        frame = None
        if restart:
            try:   # ValueError: no file or no complete frame; RestartError: not this case's
                frame = read_last_frame(os.path.join(out_dir, "state.h5"))
                self._check_probe_columns()
                changed = frame["case"] and restart_change(frame["case"], case)
                if changed:   # a moved probe, another scheme, ...: not this run any more
                    raise RestartError(changed)
                parts = initial_particles(case, self.dist, frame, generated)
            except ValueError as e:
                raise RestartError(f"cannot restart from {out_dir}: {e}") from None
            except (KeyError, TypeError, IndexError, AttributeError, OSError,
                    RuntimeError) as e:  # openable, but damaged
                raise RestartError(f"cannot restart from {out_dir}: its state.h5 is damaged "
                                   f"({type(e).__name__}: {e})") from None
        else:
            parts = initial_particles(case, self.dist, generated=generated)
        self.restarted_from = None if frame is None else {"time": frame["time"],
                                                           "step": frame["step"]}
        # the counts at t = 0 (generated identically on every rank)
        kind0 = generated[1]
        self.n_initial = {KIND_NAMES[k]: int((kind0 == k).sum()) for k in KIND_NAMES}
        next_id = next_free_id(frame, len(kind0))
        self.stepper = Stepper(case, self.dist, parts, next_id=next_id)
        if frame is not None:
            # the ids missing from the frame were removed before it
            self.stepper.resume(frame["time"], frame["step"], next_id - len(frame["id"]),
                                frame.get("boundaries"))
        self.settled = None
        if frame is None and case.time.settle:
            t_wall = time.perf_counter()
            self.stepper.settle(case.time.settle)
            # the inflow rows, held at rest while settling, take their speed at t = 0 again
            p = self.stepper.parts
            rows = is_inflow(p.kind)
            p.u[rows] = initial_velocity(case, p.x, p.kind)[rows]
            self.settled = {"steps": case.time.settle,
                            "wall_time_s": time.perf_counter() - t_wall}
        self.status = "not started"

    def _columns(self):
        return [p.name for p in self.case.probes] + [m.name for m in self.case.monitors]

    def _check_probe_columns(self):
        """probes.csv goes on with the same columns (checked on every rank, so that all
        stop together)."""
        path = os.path.join(self.out_dir, "probes.csv")
        try:
            with open(path) as f:
                have = f.readline().strip()
        except FileNotFoundError:
            return
        want = ",".join(["time"] + self._columns())
        if have != want:
            raise RestartError(f"its probes.csv has the columns {have!r}, this case "
                               f"{want!r} (probes or monitors changed?)")

    # -- observables ---------------------------------------------------------
    def probe_values(self):
        p = self.stepper.parts
        use = p.in_ppe
        sums = np.zeros(2 * len(self.case.probes))
        for k, pr in enumerate(self.case.probes):
            if pr.face is not None:    # a sensor's face: the wall surface's mean pressure
                sums[2 * k:2 * k + 2] = face_sums(self.case, k, p, self.dist)
                continue
            sums[2 * k:2 * k + 2] = operators.probe_sums(
                p.x, p.p, use, np.array(pr.position), pr.radius * self.case.l0)
        sums = self.dist.sum(sums) if len(sums) else sums
        values = [swp / sw if sw > 0 else 0.0 for swp, sw in sums.reshape(-1, 2)]
        n_star, surface = self.stepper.n_star, p.surface
        if not self.stepper.step_count and any(m.type == "density" for m in self.case.monitors):
            n_star, surface = self.stepper.densities_now()   # t = 0: n^0 (there is no n*)
        return values + monitor_values(self.case, p, n_star, self.stepper.c.n0, self.dist,
                                       surface, self.stepper.boundaries.counts())

    # -- the loop --------------------------------------------------------------
    def run(self, stop=None):
        """The time loop.  ``stop``: a StopSignals already installed (the command line
        installs it before the run is built); without it the loop installs its own."""
        own = stop is None
        stop = StopSignals().install() if own else stop
        try:
            return self._loop(stop)
        finally:
            if own:
                stop.restore()

    def _loop(self, stop):
        case, st, dist = self.case, self.stepper, self.dist
        root = dist.rank == 0
        if root:
            os.makedirs(self.out_dir, exist_ok=True)
            with open(os.path.join(self.out_dir, "case.yaml"), "w") as f:
                yaml.safe_dump(case.to_dict(), f, sort_keys=False)
        dist.barrier()
        t0 = self.restarted_from["time"] if self.restarted_from else None
        h5 = StateFile(os.path.join(self.out_dir, "state.h5"), dist, case.to_dict(),
                       case.dim, case.l0, resume_at=t0)
        columns = self._columns()
        probes = ProbeTable(os.path.join(self.out_dir, "probes.csv"), columns, active=root,
                            resume_at=t0)
        t_wall0 = time.perf_counter()
        eps = st.t_tol
        interval, pi, end = case.output.interval, case.output.probe_interval, case.time.end

        def after(t, h):
            """The first output time k h after t (on the grid of h, so that a restarted
            run aims at the same times as the run that never stopped), at most the end."""
            return min(float((np.floor((t + 2.0 * eps) / h) + 1.0) * h), end)
        next_frame, next_probe = 0.0, 0.0
        if t0 is not None:
            # the frame and its probe row are on file: the next ones after it
            next_frame = after(t0, interval)
            next_probe = after(t0, pi) if pi > 0 else t0 + 2 * eps
        last_progress = t_wall0
        ref = None
        self.status = "running"

        def write_frame():
            with st.timers.phase("output"):
                h5.write(st.t, st.step_count, st.parts, st.ids.next_id, st.boundaries.state())
                if root:
                    write_xdmf(os.path.join(self.out_dir, "state.xdmf"), "state.h5",
                               h5.frames, case.dim)
        try:
            while True:
                if st.t >= next_frame - eps:
                    write_frame()
                    next_frame = after(st.t, interval)
                if columns and st.t >= next_probe - eps:
                    with st.timers.phase("output"):
                        probes.write(st.t, self.probe_values())
                    if pi > 0:
                        next_probe = after(st.t, pi)
                if st.t >= end - eps:
                    if h5.frames[-1][1] < st.t - eps:
                        write_frame()     # the final state too (a restart goes on from it)
                    break
                signum = int(dist.max(stop.caught or 0))   # any rank's signal stops all
                if signum:
                    if h5.frames[-1][1] < st.t - eps:
                        write_frame()     # the last complete step, to go on from
                    raise Interrupted(f"interrupted at t = {st.t:.6g} s (step "
                                      f"{st.step_count}, {signal.Signals(signum).name}), "
                                      "restart with --restart", signum)
                # the step lands on the next frame, probe row and the end
                st.step(until=(next_frame, end) + ((next_probe,) if columns and pi > 0 else ()))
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
            collective = isinstance(e, COLLECTIVE_ERRORS)
            where = f"t = {st.t:.6g} s, step {st.step_count}"
            if isinstance(e, Interrupted):
                self.status = str(e)
            elif collective:
                self.status = f"failed at {where}: {e}"
            else:   # this rank alone: name it, for the one line the command prints
                self.status = f"failed at {where}: rank {dist.rank}: {type(e).__name__}: {e}"
                self.error = e
            self._finish(t_wall0, h5, probes, collective)
            raise
        self._finish(t_wall0, h5, probes, True)
        return self

    def _finish(self, t_wall0, h5, probes, collective):
        """Close the files and write summary.json (atomically).  After an error raised on
        some ranks only, nothing collective may run: the failing rank writes what it knows
        alone.  A file that cannot be written (a full disk) is noted in write_error."""
        self.wall_time = time.perf_counter() - t_wall0
        failed = []    # (file, reason) of what could not be written (a full disk)

        def attempt(name, f):   # the stop's own reason is reported first
            try:
                f()
            except OSError as e:
                failed.append((name, e.strerror or str(e)))
        attempt("probes.csv", probes.close)
        if collective:
            attempt("state.h5", h5.close)
            s = self.summary()
            if self.dist.rank == 0:
                attempt("summary.json", lambda: self._write_json(s))
        else:   # the failing rank writes it (the others may be stuck in a collective)
            e = getattr(self, "error", None)
            attempt("summary.json", lambda: self._write_json({
                "case": self.case.name, "status": self.status, "ranks": self.dist.size,
                "steps": self.stepper.step_count, "time": self.stepper.t,
                "restarted_from": self.restarted_from, "failed_rank": self.dist.rank,
                "traceback": "".join(traceback.format_exception(e)) if e else None}))
        self.write_error = (f"not written: {', '.join(n for n, _ in failed)} ({failed[0][1]})"
                            if failed else None)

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
            "restarted_from": self.restarted_from,
            "settle": self.settled,
            "particles_initial": self.n_initial,
            "particles_final": counts,
            # the boundaries' entries (below) where the case has those boundaries
            "particles_left_domain": 0,
            "particles_left_domain_first": [],
            "wall_penetration": {"max_count": 0, "steps_with_penetration": 0,
                                 "first_time": None},
            "wall_reflections": 0,
            "ppe_iterations": {"mean": float(np.mean(its)) if its else 0.0,
                               "max": int(max(its)) if its else 0, "per_step": its},
            "phase_time_s": phases,
            "phase_time_max_s": phases_max,
            "extra_neighbour_searches": dist.sum(st.extra_searches),
            "preconditioner_setups": st.pressure.solver.setups,
            "load": {"owned": [a for a, _ in load], "ghosts": [b for _, b in load],
                     "imbalance": max(a for a, _ in load) / max(1e-300, np.mean([a for a, _ in load])),
                     "work": work, "work_imbalance": max(work) / max(1e-300, float(np.mean(work)))},
            "lattice": {"n0": st.c.n0, "n0_lap": st.c.n0_lap, "lambda": st.c.lam},
            "machine": {"python": platform.python_version(), "host_cpus": os.cpu_count()},
        }
        out.update(st.boundaries.summary(dist))
        bi = getattr(st.gradient, "iterations", None)
        if bi is not None:
            out["balance_iterations"] = {"mean": float(np.mean(bi)) if bi else 0.0,
                                         "max": int(max(bi)) if bi else 0}
        return out

    def _write_json(self, s):
        write_atomic(os.path.join(self.out_dir, "summary.json"), json.dumps(s, indent=1))
