#!/usr/bin/env python3
"""pmps benchmark runner: drives pmps runs through mpirun (subprocess) and writes a
Markdown report with PNG plots.

    launch/bench [--quick | --full | --stress] --out DIR

Every number in DIR/report.md is read from the summary.json / probes.csv / state.h5 of a
run made by this invocation; each run keeps its directory under DIR/runs/NAME (with the
command line, stdout and stderr beside pmps's own files).  A run that fails (non-zero
exit, or summary.json status other than 'finished') is reported as failed with its
status text; it never stops the runner.

This script never imports PETSc or mpi4py: pmps runs in child processes, and the
figures of merit come from pmps.analysis, which only reads files.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import time
import traceback
import warnings

import numpy as np

warnings.filterwarnings("ignore", category=RuntimeWarning)   # nan figures print as a dash

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from pmps.analysis import (hydrostatic_figures, high_pass_rms,  # noqa: E402
                           monitor_reference_error, read_probes)
from pmps.io.hdf5 import read_frames  # noqa: E402
from pmps.references import REFERENCES  # noqa: E402

PY = sys.executable
CASES = os.path.join(ROOT, "cases")
HYDRO = os.path.join(CASES, "hydrostatic.yaml")
DAM = os.path.join(CASES, "dam_break.yaml")
DAM_FINE = os.path.join(CASES, "dam_break_fine.yaml")
PRESETS = ("improved", "original")
PHASES = ("neighbours", "operators", "assembly", "solve", "exchange", "monitors", "output")
RHO, G = 1000.0, 9.81
A_DAM = 0.146
B_SCALE = RHO * G * 0.292          # probe B noise is reported relative to rho g 2a
HYDRO_DEPTH = 0.3

# Run lengths and sizes of each preset.  --quick was cut (run lengths only, never the
# studies) until it finished in about 10 minutes on the 2-core development machine: its
# dam-break study runs to the headline's 0.38 s instead of 0.4 s, so that its 4 mm rows
# are the headline runs.  benchmarks/README.md records the measured durations.
SETTINGS = {
    "quick": dict(
        sections=("headline", "hydro", "dam", "variants", "solver", "scaling"),
        headline_end=0.38, headline_repeats=3, headline_seeds=(0, 1, 2),
        hydro_l0=(0.02, 0.01, 0.005), hydro_end=0.8, hydro_window=(0.4, 0.8),
        dam_l0=(0.016, 0.008, 0.004), dam_end=0.38,
        variants_end=0.4,
        solver_dam_end=0.2, solver_hydro_end=0.02, solver_hydro_l0=(0.01, 0.005, 0.0025),
        scaling_l0=0.00125, scaling_end=0.01, split_end=0.1,
        timeout=1800),
    "full": dict(
        sections=("headline", "hydro", "dam", "variants", "solver", "scaling"),
        headline_end=0.38, headline_repeats=3, headline_seeds=(0, 1, 2),
        hydro_l0=(0.02, 0.01, 0.005, 0.0025), hydro_end=2.0, hydro_window=(0.5, 2.0),
        dam_l0=(0.016, 0.008, 0.004, 0.002), dam_end=1.0,
        variants_end=0.4,
        solver_dam_end=0.2, solver_hydro_end=0.02, solver_hydro_l0=(0.01, 0.005, 0.0025),
        scaling_l0=0.00125, scaling_end=0.05, split_end=0.5,
        timeout=7200),
    "stress": dict(
        sections=("stress",),
        still_end=20.0, still_l0=0.01,
        courant_l0=(0.016, 0.008, 0.004), courants=(0.2, 0.4, 0.6, 0.8), courant_end=1.0,
        jitters=(0.1, 0.2), seeds=(0, 1), jitter_end=2.0, shape_end=2.0,
        timeout=14400),
}

# The lengths the issue asks for, where a preset was cut to fit its time budget.
NOMINAL = {"quick": {"hydro_end": 1.0, "hydro_window": (0.5, 1.0), "dam_end": 0.4}}

SOLVER_SETS = [
    ("default (CG, rtol 1e-6; bjacobi/ICC below 8000 rows, else BoomerAMG st 0.5 trunc 0.3)", []),
    ("CG + BoomerAMG (st 0.5, trunc 0.3)", ["-ppe_pc_type", "hypre"]),
    ("CG + BoomerAMG, hypre's defaults", ["-ppe_pc_type", "hypre",
                                          "-ppe_pc_hypre_boomeramg_strong_threshold", "0.25",
                                          "-ppe_pc_hypre_boomeramg_truncfactor", "0"]),
    ("AMG HMIS + ext+i, P_max 4", ["-ppe_pc_type", "hypre",
                                   "-ppe_pc_hypre_boomeramg_coarsen_type", "HMIS",
                                   "-ppe_pc_hypre_boomeramg_interp_type", "ext+i",
                                   "-ppe_pc_hypre_boomeramg_P_max", "4"]),
    ("CG + bjacobi/ICC", ["-ppe_pc_type", "bjacobi"]),
    ("CG + GAMG", ["-ppe_pc_type", "gamg"]),
    ("GMRES + bjacobi/ILU", ["-ppe_ksp_type", "gmres", "-ppe_pc_type", "bjacobi",
                             "-ppe_sub_pc_type", "ilu"]),
    ("direct LU (MUMPS)", ["-ppe_ksp_type", "preonly", "-ppe_pc_type", "lu",
                           "-ppe_pc_factor_mat_solver_type", "mumps"]),
    ("default with rtol 1e-8 (the default before rtol 1e-6)", ["-ppe_ksp_rtol", "1e-8"]),
]

VARIANTS = [
    ("improved preset (case defaults)", []),
    ("scheme.gamma = 0.02", ["scheme.gamma=0.02"]),
    ("scheme.gamma = 0.1", ["scheme.gamma=0.1"]),
    ("scheme.shifting_coefficient = 0.005", ["scheme.shifting_coefficient=0.005"]),
    ("scheme.shifting_coefficient = 0.02", ["scheme.shifting_coefficient=0.02"]),
    ("scheme.regularisation = xsph (ε 0.05)", ["scheme.regularisation=xsph"]),
    ("scheme.re_lap = 4.0 (the paper's; default 3.1)", ["scheme.re_lap=4.0"]),
    ("scheme.gradient = original", ["scheme.gradient=original"]),
    ("scheme.gradient = balanced (momentum-conserving)", ["scheme.gradient=balanced"]),
    ("scheme.wall_surface = density", ["scheme.wall_surface=density"]),
    ("walls.0.beta = 0.4", ["walls.0.beta=0.4"]),
    ("walls.0.beta = 0.6", ["walls.0.beta=0.6"]),
    ("scheme.kernel = mps", ["scheme.kernel=mps"]),
    ("scheme.surface_rule = single", ["scheme.surface_rule=single"]),
    ("scheme.clamp_negative = false", ["scheme.clamp_negative=false"]),
]


# ---------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------
def log(msg):
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def finite(x):
    return x is not None and isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x)


def f(x, spec=".3g", none="—"):
    """Format a number for a table; None / nan / inf become a dash."""
    if x is None:
        return none
    if isinstance(x, str):
        return x
    try:
        if not math.isfinite(float(x)):
            return none
    except (TypeError, ValueError):
        return str(x)
    return format(x, spec)


def mm(l0):
    return f"{l0 * 1000:g}"


def tag(l0):
    return f"{l0 * 1000:g}mm".replace(".", "p")


def table(header, rows):
    """A Markdown table; a '|' inside a cell (|mean − 1|) is escaped."""
    def cell(c):
        return str(c).replace("|", "\\|")
    out = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        out.append("| " + " | ".join(cell(c) for c in r) + " |")
    return "\n".join(out) + "\n"


def order(e_coarse, e_fine, l_coarse, l_fine):
    """Observed order: slope of log(error) against log(l0) between two resolutions."""
    if not (finite(e_coarse) and finite(e_fine)) or e_coarse <= 0 or e_fine <= 0:
        return None
    return math.log(e_coarse / e_fine) / math.log(l_coarse / l_fine)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=60).stdout.strip()
    except Exception as e:  # noqa: BLE001
        return f"unavailable ({e})"


# ---------------------------------------------------------------------------
# CPU load of other processes (timings are only meaningful on a quiet machine)
# ---------------------------------------------------------------------------
_TCK = os.sysconf("SC_CLK_TCK")
NCPU = os.cpu_count() or 1


def cpu_busy_s():
    """Busy CPU seconds of the whole machine since boot (all cores)."""
    with open("/proc/stat") as fh:
        v = [int(x) for x in fh.readline().split()[1:9]]
    return (sum(v) - v[3] - v[4]) / _TCK


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def loadavg():
    try:
        with open("/proc/loadavg") as fh:
            return " ".join(fh.read().split()[:3])
    except OSError:
        return "unknown"


def foreign_load(seconds=0.5):
    """Cores kept busy by other processes over a short sample (this runner is idle)."""
    b0, t0 = cpu_busy_s(), time.monotonic()
    time.sleep(seconds)
    return (cpu_busy_s() - b0) / max(1e-9, time.monotonic() - t0)


# ---------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------
class Result:
    """One pmps run: its directory, exit code, summary.json and derived status."""

    def __init__(self, name, run_dir, ranks, cmd):
        self.name, self.dir, self.ranks, self.cmd = name, run_dir, ranks, cmd
        self.rc = None
        self.summary = {}
        self.status = "not run"
        self.elapsed = None
        self.foreign = None      # cores used by other processes during the run
        self.metrics = {}
        self.note = ""           # what the runner changed after a first failure (‡)
        self.timed = True        # False: a correctness run (no quiet-machine wait, no †)

    @property
    def ok(self):
        return self.rc == 0 and self.summary.get("status") == "finished"

    @property
    def wall(self):
        return self.summary.get("wall_time_s") if self.summary else None

    @property
    def steps(self):
        return self.summary.get("steps") if self.summary else None

    @property
    def disturbed(self):
        """Other processes wanted cores this run's ranks needed (more than a quarter core)."""
        return (self.timed and self.foreign is not None
                and self.foreign > max(0, NCPU - self.ranks) + 0.25)

    def particles(self, kind=None):
        n = self.summary.get("particles_initial") or {}
        return n.get(kind) if kind else (sum(n.values()) if n else None)

    def phase(self, name):
        return (self.summary.get("phase_time_s") or {}).get(name)

    def wall_cell(self):
        """Wall time for a table, marked when other processes competed for the cores."""
        if not self.ok:
            return "—"
        return f(self.wall, ".2f") + (" †" if self.disturbed else "")  # only finished runs

    @property
    def status_line(self):
        """The status on one line: its first line, and its last one (PETSc's reason)."""
        lines = [ln.strip() for ln in self.status.splitlines() if ln.strip()]
        if not lines:
            return ""
        text = lines[0] if len(lines) == 1 else f"{lines[0]} … {lines[-1]}"
        return text.replace("|", "/")

    def status_cell(self):
        mark = " ‡" if self.note else ""
        if self.ok:
            return "finished" + mark
        return "FAILED: " + self.status_line[:220] + mark


class Bench:
    def __init__(self, out, preset, settings, wait_quiet, wait_total):
        self.out = os.path.abspath(out)
        self.runs_dir = os.path.join(self.out, "runs")
        self.preset = preset
        self.S = settings
        self.wait_quiet = wait_quiet
        self.wait_budget = wait_total
        self.waited = 0.0
        self.results = {}
        self.warm = set()
        self.n_runs = 0
        self.figures = []
        self.reused = []
        os.makedirs(self.runs_dir, exist_ok=True)

    # -- the one place pmps is started -------------------------------------------
    def run(self, name, case, sets=(), ranks=2, petsc=(), warm=True, retry_domain=True,
            timed=True):
        """Run pmps on ``ranks`` ranks into DIR/runs/NAME; returns a Result (never raises).
        ``timed=False``: a correctness run, started without waiting for a quiet machine."""
        if warm:
            self.warmup(case, sets)
        run_dir = os.path.join(self.runs_dir, name)
        if os.path.isdir(run_dir):
            shutil.rmtree(run_dir)            # never read a stale result
        os.makedirs(run_dir)
        cmd = ["mpirun", "-n", str(ranks)]
        if ranks > NCPU:
            cmd.append("--oversubscribe")
        cmd += [PY, "-m", "pmps", case, "--out", run_dir, "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        cmd += list(petsc)
        res = Result(name, run_dir, ranks, cmd)
        res.timed = timed
        with open(os.path.join(run_dir, "command.txt"), "w") as fh:
            fh.write(shlex.join(cmd) + "\n")
        if warm and timed:                    # warm-ups only compile: no need to wait
            self._wait_for_quiet(name, ranks)
        if warm:
            self.n_runs += 1
            log(f"run {self.n_runs}: {name} ({ranks} rank{'s' if ranks > 1 else ''}) ...")
        t0, b0, c0 = time.monotonic(), cpu_busy_s(), children_cpu_s()
        try:
            with open(os.path.join(run_dir, "stdout.txt"), "w") as so, \
                    open(os.path.join(run_dir, "stderr.txt"), "w") as se:
                proc = subprocess.Popen(cmd, stdout=so, stderr=se, cwd=ROOT,
                                        start_new_session=True)
                try:
                    res.rc = proc.wait(timeout=self.S["timeout"])
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGTERM)
                    try:
                        proc.wait(timeout=20)
                    except subprocess.TimeoutExpired:
                        os.killpg(proc.pid, signal.SIGKILL)
                        proc.wait()
                    res.rc = -1
                    res.status = f"killed by the runner after {self.S['timeout']} s"
        except OSError as e:
            res.rc, res.status = -1, f"could not start: {e}"
        res.elapsed = time.monotonic() - t0
        ours = children_cpu_s() - c0
        res.foreign = max(0.0, (cpu_busy_s() - b0 - ours) / max(1e-9, res.elapsed))
        self._read(res)
        if warm:
            extra = (f", loop {res.wall:.2f} s, {res.steps} steps" if res.ok and finite(res.wall)
                     else "")
            busy = (f"  [other processes used {res.foreign:.2f} cores]"
                    if res.disturbed and res.ok else "")
            log(f"  {name}: {'finished' if res.ok else 'FAILED: ' + res.status_line[:200]} "
                f"in {res.elapsed:.1f} s{extra}{busy}")
        if (not res.ok and retry_domain and "falls outside the domain" in res.status
                and "leave" in res.status):
            bigger = enlarge_domain(case, sets, res.status)
            if bigger:
                first = res.status_line
                log(f"  {name}: the case's domain is too small for this lattice; rerunning "
                    f"with {' '.join('--set ' + x for x in bigger)}")
                res = self.run(name, case, list(sets) + bigger, ranks, petsc, warm,
                               retry_domain=False, timed=timed)
                res.note = (f"as given, the run stopped with '{first}'; rerun with "
                            f"`{' '.join('--set ' + x for x in bigger)}` (only the box that "
                            "removes escaped particles changes)")
        self.results[name] = res
        return res

    def _read(self, res):
        p = os.path.join(res.dir, "summary.json")
        if os.path.exists(p):
            try:
                with open(p) as fh:
                    res.summary = json.load(fh)
            except (OSError, ValueError) as e:
                res.summary = {}
                res.status = f"unreadable summary.json ({e})"
        if res.summary.get("status"):
            res.status = res.summary["status"]
            if res.rc not in (0, None) and res.status == "finished":
                res.status = f"finished, but exit status {res.rc}"
        elif res.status == "not run":
            err = ""
            try:
                with open(os.path.join(res.dir, "stderr.txt")) as fh:
                    lines = [ln.strip() for ln in fh if ln.strip()]
                pm = [ln for ln in lines if ln.startswith("pmps:")]
                err = (pm or lines or [""])[-1 if not pm else 0]
            except OSError:
                pass
            res.status = f"exit status {res.rc}, no summary.json" + (f": {err}" if err else "")

    def _wait_for_quiet(self, name, ranks):
        """Wait (bounded) until other processes leave the cores this run needs free."""
        if self.wait_quiet <= 0:
            return
        t0 = time.monotonic()
        load = foreign_load(0.3)
        told = False
        free = max(0, NCPU - ranks) + 0.3
        while (load > free and time.monotonic() - t0 < self.wait_quiet
               and self.waited + (time.monotonic() - t0) < self.wait_budget):
            if not told:
                log(f"  other processes keep {load:.1f} cores busy: waiting up to "
                    f"{self.wait_quiet:.0f} s before {name}")
                told = True
            load = foreign_load(2.0)
        self.waited += time.monotonic() - t0 if told else 0.0

    def warmup(self, case, sets=()):
        """One tiny run per (case, scheme choice) before its first timed run: numba
        compiles and caches on first use.  Never reported."""
        sch = tuple(sorted(s for s in sets if s.startswith(("scheme.preset", "scheme.kernel",
                                                            "scheme.surface_rule",
                                                            "scheme.regularisation"))))
        key = (case, sch)
        if key in self.warm:
            return
        self.warm.add(key)
        # the scheme keys of the run, on the case file's own lattice: it only has to compile
        keep = [s for s in sets if s.startswith("scheme.")]
        name = "warmup_" + os.path.basename(case).replace(".yaml", "") + \
            "".join("_" + s.split("=")[1] for s in sch)
        log(f"warm-up (not reported): {name}")
        self.run(name, case, keep + ["time.end=0.002"], ranks=2, warm=False)

    def fig(self, fig, name, caption):
        path = os.path.join(self.out, name)
        fig.savefig(path, dpi=110)
        _plt().close(fig)
        self.figures.append(name)
        return f"![{caption}]({name})\n"


def enlarge_domain(case, sets, status):
    """--set overrides that widen the case's domain by the margin a case error asks for
    ("... falls outside the domain (leave X m behind each wall)"), around its walls."""
    import re
    import yaml
    m = re.search(r"leave ([0-9.eE+-]+) m behind each wall", status)
    if not m:
        return None
    need = float(m.group(1))
    with open(case) as fh:
        raw = yaml.safe_load(fh)
    l0 = raw["particles"]["l0"]
    for x in sets:
        if x.startswith("particles.l0="):
            l0 = float(x.split("=", 1)[1])
    lo, hi = list(raw["domain"]["lower"]), list(raw["domain"]["upper"])
    for w in raw.get("walls", []):
        if w.get("type") == "rectangle":
            for k in range(len(lo)):
                lo[k] = min(lo[k], w["lower"][k] - need - l0)
                hi[k] = max(hi[k], w["upper"][k] + need + l0)
    r = lambda v: "[" + ",".join(f"{x:.4g}" for x in v) + "]"  # noqa: E731
    return [f"domain.lower={r(lo)}", f"domain.upper={r(hi)}"]


def footnotes(results):
    """The † and ‡ footnotes of a section's runs (empty when none applies)."""
    results = list(results)
    return (DISTURBED_NOTE if any(r.ok and r.disturbed for r in results) else "") + notes(results)


def notes(results):
    """Footnotes (‡) for runs the runner had to rerun with a change."""
    out = [f"‡ {r.name}: {r.note}." for r in results if r.note]
    return ("\n".join(out) + "\n") if out else ""


# ---------------------------------------------------------------------------
# figures of merit of one run (each guarded: a failed run gives None, never raises)
# ---------------------------------------------------------------------------
def case_dict(res):
    import yaml
    with open(os.path.join(res.dir, "case.yaml")) as fh:
        return yaml.safe_load(fh)


def guarded(fn, *a, **k):
    try:
        return fn(*a, **k)
    except Exception as e:  # noqa: BLE001
        return {"error": f"{type(e).__name__}: {e}"}


def dam_metrics(res, noise_end=0.4):
    """Front and height error against Martin & Moyce, probe B noise, volume drift."""
    m = {}
    if not os.path.exists(os.path.join(res.dir, "probes.csv")):
        return m
    cd = guarded(case_dict, res)
    if "error" not in cd:
        fr = guarded(monitor_reference_error, res.dir, cd, "front", z_max=3.9)
        ht = guarded(monitor_reference_error, res.dir, cd, "height")
        m["front"] = fr.get("rms")
        m["front_shift"] = fr.get("best_shift")
        m["front_rms_shift"] = fr.get("rms_best_shift")
        m["front_points"] = fr.get("points")
        m["height"] = ht.get("rms")
    pr = guarded(read_probes, res.dir)
    if "error" not in pr and "time" in pr:
        t = pr["time"]
        if "B" in pr:
            sel = t <= noise_end + 1e-9
            m["noise_B"] = high_pass_rms(t[sel], pr["B"][sel], 0.02) / B_SCALE
        if "density" in pr:
            d = pr["density"][1:]                  # the t = 0 row is nan (no n* yet)
            d = d[np.isfinite(d)]
            m["density_drift"] = float(np.max(np.abs(d - 1.0))) if len(d) else None
        m["probes"] = pr
    s = res.summary
    m["penetration"] = (s.get("wall_penetration") or {}).get("max_count")
    m["reflections"] = s.get("wall_reflections")
    m["lost"] = s.get("particles_left_domain")
    res.metrics.update(m)
    return m


def hydro_metrics(res, window):
    m = {}
    if not os.path.exists(os.path.join(res.dir, "state.h5")):
        return m
    h = guarded(hydrostatic_figures, res.dir, depth=HYDRO_DEPTH, window=window)
    if "error" not in h:
        m.update(h)
        m["mean_err"] = abs(h["probe_mean"] - 1.0)
    res.metrics.update(m)
    return m


def energy_metrics(res):
    """Kinetic energy 0.5 rho l0^d sum |u|^2 over fluid (kind 0) from the state.h5 frames."""
    m = {}
    p = os.path.join(res.dir, "state.h5")
    if not os.path.exists(p):
        return m
    try:
        import h5py
        with h5py.File(p, "r") as fh:
            l0, dim = float(fh.attrs["l0"]), int(fh.attrs["dim"])
        frames = read_frames(p)
    except Exception as e:  # noqa: BLE001
        m["ke_error"] = str(e)
        return m
    t = np.array([fr["time"] for fr in frames])
    ke = np.array([0.5 * RHO * l0 ** dim * float((fr["velocity"][fr["kind"] == 0] ** 2).sum())
                   for fr in frames])
    m["ke_t"], m["ke"] = t, ke
    if len(t) >= 3:
        half = 0.5 * t[-1]
        first, second = ke[(t > 0) & (t <= half)], ke[t > half]
        if len(first) and len(second):
            m["ke_first"], m["ke_second"] = float(first.max()), float(second.max())
            m["ke_ratio"] = m["ke_second"] / m["ke_first"] if m["ke_first"] > 0 else None
    res.metrics.update(m)
    return m


# ---------------------------------------------------------------------------
# report sections
# ---------------------------------------------------------------------------
def header(b, argv, started):
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for ln in fh:
                if ln.startswith("model name"):
                    cpu = ln.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "unknown"
    try:
        with open("/proc/meminfo") as fh:
            for ln in fh:
                if ln.startswith("MemTotal"):
                    mem = f"{int(ln.split()[1]) / 1024 ** 2:.1f} GiB"
    except OSError:
        pass
    import h5py
    import numba
    petsc = sh([PY, "-c", "import petsc4py; petsc4py.init([]); from petsc4py import PETSc; "
                "v = PETSc.Sys.getVersion(); print('PETSc %d.%d.%d' % tuple(v), "
                "'/ petsc4py', petsc4py.__version__)"])
    mpi4py = sh([PY, "-c", "import mpi4py; print(mpi4py.__version__)"])
    mpirun = (sh(["mpirun", "--version"]).splitlines() or ["unknown"])[0]
    git = sh(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"])
    # nproc honours OMP_NUM_THREADS, which launch/env.sh pins to 1
    env = {k: v for k, v in os.environ.items() if not k.startswith("OMP_")}
    try:
        nproc = subprocess.run(["nproc"], capture_output=True, text=True, env=env).stdout.strip()
    except OSError:
        nproc = str(os.cpu_count())
    # Debian's h5py picks its MPI build only under mpirun: ask a 1-rank job
    h5mpi = sh(["mpirun", "-n", "1", PY, "-c",
                "import h5py; print('yes' if h5py.get_config().mpi else 'no')"])
    dirty = sh(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "pmps"])
    lines = [
        "# pmps benchmark report",
        "",
        f"- command: `{shlex.join(argv)}`",
        f"- date: {started.strftime('%Y-%m-%d %H:%M:%S')} (local time)",
        f"- machine: nproc {nproc}, {cpu}, {mem} memory, "
        f"{platform.system()} {platform.release()}",
        f"- versions: Python {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__}, {petsc}, mpi4py {mpi4py}, {mpirun}, "
        f"h5py {h5py.__version__} (HDF5 {h5py.version.hdf5_version}, "
        f"MPI build under mpirun: {h5mpi})",
        f"- pmps: git {git}" + (" with uncommitted changes under pmps/" if dirty else ""),
        f"- load average at the start (1, 5, 15 min): {loadavg()}",
        "",
    ]
    return "\n".join(lines) + "\n"


def lengths_text(b):
    S = b.S
    if b.preset == "stress":
        return (f"Run lengths of this preset (`--stress`): still tank {S['still_end']:g} s at "
                f"{mm(S['still_l0'])} mm; Courant study to {S['courant_end']:g} s; jittered "
                f"lattices and resized tanks {S['jitter_end']:g} s.\n")
    return (
        f"Run lengths of this preset (`--{b.preset}`): headline to t = {S['headline_end']:g} s; "
        f"hydrostatic study to {S['hydro_end']:g} s (window {S['hydro_window'][0]:g}–"
        f"{S['hydro_window'][1]:g} s), l0 = {', '.join(mm(x) for x in S['hydro_l0'])} mm; "
        f"dam-break study to {S['dam_end']:g} s, l0 = {', '.join(mm(x) for x in S['dam_l0'])} mm; "
        f"variants to {S['variants_end']:g} s; solver study: dam break to "
        f"{S['solver_dam_end']:g} s, tank {S['solver_hydro_end']:g} s; scaling: "
        f"{S['scaling_end']:g} s at l0 = {mm(S['scaling_l0'])} mm, uneven splits "
        f"{S['split_end']:g} s at 10 mm.{cuts_text(b)}\n")


def cuts_text(b):
    nom = NOMINAL.get(b.preset, {})
    diff = [f"{k} {b.S[k]} instead of {v}" for k, v in nom.items() if b.S.get(k) != v]
    if not diff:
        return ""
    return (" Cut (run lengths only, never the studies) so that the preset takes about 10 "
            "minutes on 2 cores: " + "; ".join(diff).replace("(", "[").replace(")", "]") + "."
            + (" At the headline's length the 4 mm dam-break rows are the headline runs."
               if b.S.get("dam_end") == b.S.get("headline_end") else ""))


DISTURBED_NOTE = ("† other processes (not started by this runner) competed for the cores this "
                  "run's ranks needed, by more than a quarter of a core on average (measured "
                  "from /proc/stat minus this runner's children): its time is inflated.\n")


def headline_run(b, name, preset, extra=(), timed=True):
    """The headline dam break (4 mm, to headline_end, 2 ranks) with one preset."""
    return b.run(name, DAM_FINE, [f"time.end={b.S['headline_end']:g}",
                                  f"scheme.preset={preset}", *extra], ranks=2, timed=timed)


def _headline_repeats(b, runs):
    """The headline runs again (headline_repeats in all, the presets alternating), for the
    spread of the wall time on this noisy machine; a markdown paragraph.  The table above
    holds the first runs; each preset's times go to metrics['walls'] and their median to
    metrics['wall_median']."""
    k = b.S.get("headline_repeats", 1)
    if not all(r.ok for r in runs.values()):
        return ""
    walls = {p: [r.wall_cell()] for p, r in runs.items()}    # texts, † where disturbed
    for p, r in runs.items():
        r.metrics["walls"] = [r.wall]
    same = {p: True for p in runs}
    for rep in range(1, k):
        for p in PRESETS:
            r = headline_run(b, f"headline_{p}_rep{rep}", p)
            if not r.ok:
                return f"A repeat of the headline run failed: {r.status_line()}.\n"
            dam_metrics(r)
            walls[p].append(r.wall_cell())
            runs[p].metrics["walls"].append(r.wall)
            fa, fb = r.metrics.get("front"), runs[p].metrics.get("front")
            same[p] &= (r.steps == runs[p].steps and fa is not None and fb is not None
                        and abs(fa - fb) < 1e-9)
    if k < 2:
        return ""
    for p in PRESETS:
        runs[p].metrics["wall_median"] = float(np.median(runs[p].metrics["walls"]))
    parts = [f"{p} {runs[p].metrics['wall_median']:.2f} s (" + " / ".join(walls[p]) + ")"
             for p in PRESETS]
    ratio = [o / i for i, o in zip(runs["improved"].metrics["walls"],
                                   runs["original"].metrics["walls"])]
    return (f"Each headline run was made {k} times, the two presets alternating: median loop "
            f"time " + ", ".join(parts) + "; original / improved time in each pair "
            + " / ".join(f"{v:.2f}" for v in ratio) + ". Steps and front error "
            + ("were the same in every repeat" if all(same.values()) else
               "differed between repeats (" + ", ".join(p for p, v in same.items() if not v)
               + ")") + ".\n")


def _headline_perturbed(b, runs):
    """The improved headline run on lattices jittered by 1e-6 l0 (round-off level, one seed
    each): how much of its front error is the lattice's exact symmetry; a paragraph."""
    seeds = b.S.get("headline_seeds", ())
    base = runs.get("improved")
    if not seeds or base is None or not base.ok:
        return ""
    got = []
    for seed in seeds:
        r = headline_run(b, f"headline_improved_jitter_seed{seed}", "improved",
                         ["particles.jitter=1e-6", f"particles.seed={seed}"], timed=False)
        dam_metrics(r)
        got.append((seed, r))
    cells = [f"seed {seed}: " + (f"{f(r.metrics.get('front'), '.4f')} a, probe B "
                                 f"{f(r.metrics.get('noise_B'), '.4f')}, {r.steps} steps"
                                 if r.ok else f"FAILED ({r.status_line()})")
             for seed, r in got]
    return (f"The improved run on lattices jittered by 1e-6 l0 (`particles.jitter=1e-6`, "
            f"one run per seed; round-off-level perturbations, which violent flow amplifies): "
            + "; ".join(cells) + f" (unjittered: {f(base.metrics.get('front'), '.4f')} a, "
            f"probe B {f(base.metrics.get('noise_B'), '.4f')}, {base.steps} steps).\n")


def sec_headline(b):
    S = b.S
    rows, runs = [], {}
    for preset in PRESETS:
        r = headline_run(b, f"headline_{preset}", preset)
        dam_metrics(r)
        runs[preset] = r
        m = r.metrics
        n_all, n_fl = r.particles(), r.particles("fluid")
        psps = n_all * r.steps / r.wall / 2 if r.ok and r.wall else None
        fsps = n_fl * r.steps / r.wall / 2 if r.ok and r.wall else None
        rows.append([preset, r.status_cell(), f"{n_all} ({n_fl} fluid)" if n_all else "—",
                     f(r.steps if r.ok else None, "d"), r.wall_cell(),
                     f(1e3 * r.wall / r.steps if r.ok and r.steps else None, ".1f"),
                     f(psps, ",.0f"),
                     f(fsps, ",.0f"), f(m.get("front"), ".3f"), f(m.get("front_shift"), "+.3f"),
                     f(m.get("front_rms_shift"), ".3f"),
                     f((r.summary.get("ppe_iterations") or {}).get("mean"), ".1f")])
        r.metrics["psps"] = psps
    repeats = _headline_repeats(b, runs) + _headline_perturbed(b, runs)
    T = S["headline_end"] * math.sqrt(2 * G / A_DAM)
    txt = [
        "## Headline: Koshizuka & Oka dam break, l0 = 4 mm, 2 ranks\n",
        f"`cases/dam_break_fine.yaml` to t = {S['headline_end']:g} s (T = t sqrt(2g/a) = "
        f"{T:.2f}), 2 ranks, after a warm-up run (numba compiled and cached). Wall time is "
        "the time loop only (summary.json `wall_time_s`). Particle-steps per second per core "
        "= total particles (fluid + wall + dummy) × steps / wall / 2 cores; the fluid-only "
        "figure is beside it (the original preset carries dummy wall rows). Front error: "
        "RMS of Z = front/a against Martin & Moyce (1952) Table 2, points with Z ≤ 3.9, "
        "**unshifted**; the best time shift (in T) and the RMS at that shift are diagnostics "
        "only, never applied.\n",
        table(["preset", "status", "particles", "steps", "wall [s]", "ms/step",
               "particle-steps/s/core",
               "fluid particle-steps/s/core", "front RMS (unshifted)", "best shift ΔT",
               "RMS at best shift", "mean PPE its"], rows),
        repeats,
        "For comparison: codes in use today take 12–17 s for this run on two cores of this "
        "kind (figure quoted from the issue, not measured here).\n",
    ]
    txt.append(footnotes([r for r in runs.values()]))
    txt.append(plot_fronts(b, [(f"{p}, 4 mm", runs[p]) for p in PRESETS], "headline_front.png",
                           "Headline: surge front against Martin & Moyce"))
    txt.append(plot_headline_cost(b, runs))
    b.headline = runs
    return "\n".join(txt)


# The codes in use today on this run, as the issues quote them (not measured here): 12-17 s
# on two cores (issue 4), fronts 0.22-0.31 a ahead of Martin & Moyce (issue 3)
PEERS = {"wall": (12.0, 17.0), "front": (0.22, 0.31)}


def plot_headline_cost(b, runs):
    """Front error against loop time of every headline run, beside the quoted range of the
    codes in use (a labelled box: quoted, not measured)."""
    plt = _plt()
    from matplotlib.patches import Rectangle
    fig, ax = plt.subplots(figsize=(6, 4))
    (w0, w1), (e0, e1) = PEERS["wall"], PEERS["front"]
    ax.add_patch(Rectangle((w0, e0), w1 - w0, e1 - e0, color="grey", alpha=0.25,
                           label="codes in use (quoted in the issues, not measured)"))
    for i, p in enumerate(PRESETS):
        r = runs[p]
        walls = r.metrics.get("walls", [])
        if walls and r.metrics.get("front") is not None:
            ax.plot(walls, [r.metrics["front"]] * len(walls), "o^"[i % 2], color=f"C{i}",
                    label=f"pmps {p} ({len(walls)} run{'s' if len(walls) > 1 else ''})")
    ax.set_xlim(0, 1.1 * w1)
    ax.set_ylim(0, 1.2 * e1)
    ax.set_xlabel("loop wall time, 2 ranks [s]")
    ax.set_ylabel("front RMS error, unshifted [a]")
    ax.set_title("Headline: error against run time")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return b.fig(fig, "headline_cost.png", "Headline: front error against run time")


def plot_fronts(b, labelled, name, title):
    plt = _plt()
    ref = REFERENCES["martin_moyce_1952_front_n2_2_table2.csv"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    tr, zr = ref.load()
    ax.plot(tr, zr, "ko", ms=4, label=ref.label)
    colours = {}
    for label, r in labelled:
        pr = r.metrics.get("probes")
        if not pr or "front" not in pr:
            continue
        ts, zs = ref.scale(pr["time"], pr["front"], A_DAM, G)
        c = colours.setdefault(label.split(",")[-1].strip(), f"C{len(colours)}")
        ls = "--" if "original" in label else "-"
        ax.plot(ts, zs, ls, color=c, lw=1.2, label=label + ("" if r.ok else " (failed)"))
    ax.axhline(3.9, color="grey", ls=":", lw=0.8, label="Z = 3.9 (error cut-off)")
    ax.set_xlabel(ref.time_label)
    ax.set_ylabel(ref.value_label)
    ax.set_title(title)
    ax.set_xlim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return b.fig(fig, name, title)


def sec_hydro(b):
    S = b.S
    win = S["hydro_window"]
    res = {p: [] for p in PRESETS}
    for preset in PRESETS:
        for l0 in S["hydro_l0"]:
            r = b.run(f"hydro_{preset}_{tag(l0)}", HYDRO,
                      [f"particles.l0={l0:g}", f"time.end={S['hydro_end']:g}",
                       f"scheme.preset={preset}"], ranks=2)
            hydro_metrics(r, win)
            res[preset].append((l0, r))
    rows = []
    for preset in PRESETS:
        prev = None
        for l0, r in res[preset]:
            m = r.metrics
            o_mean = o_field = None
            if prev is not None:
                o_mean = order(prev[1].metrics.get("mean_err"), m.get("mean_err"), prev[0], l0)
                o_field = order(prev[1].metrics.get("field_rms_mean"), m.get("field_rms_mean"), prev[0], l0)
            rows.append([preset, mm(l0), r.status_cell(), f(r.particles(), "d"),
                         f(r.steps if r.ok else None, "d"), r.wall_cell(),
                         f(m.get("mean_err"), ".4f"), f(m.get("probe_std"), ".4f"),
                         f(m.get("field_rms_mean"), ".4f"), f(m.get("max_fluid_speed"), ".3g"),
                         f(o_mean, "+.2f"), f(o_field, "+.2f")])
            prev = (l0, r)
    txt = [
        "## Accuracy against cost: hydrostatic tank\n",
        f"`cases/hydrostatic.yaml` (water 0.3 m deep, tank 0.6 m), 2 ranks, to "
        f"{S['hydro_end']:g} s. Figures from `hydrostatic_figures(run, depth=0.3, "
        f"window=({win[0]:g}, {win[1]:g}))`, all relative to ρgH: probe A mean error "
        "|mean − 1| and standard deviation over the window, field RMS of p − ρg(H − y) "
        "over all fluid particles averaged over the frames in the window (one frame's "
        "value varies between runs: the field oscillates); max fluid speed at the last frame "
        "[m/s]. Observed order = slope of log(error) against log(l0) from the previous "
        "(coarser) row; positive means the error falls as l0 falls.\n",
        table(["preset", "l0 [mm]", "status", "particles", "steps", "wall [s]", "|mean − 1|",
               "probe std", "field RMS", "max speed", "order |mean−1|", "order field RMS"],
              rows),
    ]
    txt.append(footnotes([r for p in PRESETS for _, r in res[p]]))
    # plots: three figures of merit against wall time (top) and particle count (bottom)
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    foms = [("mean_err", "|probe mean − 1|"), ("probe_std", "probe std / ρgH"),
            ("field_rms_mean", "field RMS (time mean) / ρgH")]
    for j, (key, lab) in enumerate(foms):
        for i, (xkey, xlab) in enumerate([("wall", "loop wall time [s]"),
                                          ("n", "particles")]):
            ax = axes[i, j]
            for preset, mk in zip(PRESETS, ("o-", "s--")):
                pts = [((r.wall if xkey == "wall" else r.particles()), r.metrics.get(key), l0)
                       for l0, r in res[preset] if r.ok]
                pts = [p for p in pts if finite(p[0]) and finite(p[1]) and p[1] > 0]
                if pts:
                    ax.loglog([p[0] for p in pts], [p[1] for p in pts], mk, label=preset)
                    for x, y, l0 in pts:
                        ax.annotate(f"{mm(l0)} mm", (x, y), fontsize=7,
                                    textcoords="offset points", xytext=(4, 4))
            ax.set_xlabel(xlab)
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
    fig.suptitle(f"Hydrostatic tank, 2 ranks, {S['hydro_end']:g} s: accuracy against cost")
    fig.tight_layout()
    txt.append(b.fig(fig, "hydro_cost.png", "hydrostatic accuracy against cost"))
    b.hydro = res
    return "\n".join(txt)


def sec_dam(b):
    S = b.S
    res = {p: [] for p in PRESETS}
    for preset in PRESETS:
        for l0 in S["dam_l0"]:
            head = getattr(b, "headline", {}).get(preset)
            if head is not None and abs(l0 - 0.004) < 1e-12 and S["dam_end"] == S["headline_end"]:
                # cases/dam_break_fine.yaml is cases/dam_break.yaml at l0 = 4 mm: the
                # headline run is this run
                log(f"  dam_{preset}_{tag(l0)}: the headline run (same case, same length)")
                b.reused.append(f"dam_{preset}_{tag(l0)} = {head.name}")
                res[preset].append((l0, head))
                continue
            r = b.run(f"dam_{preset}_{tag(l0)}", DAM,
                      [f"particles.l0={l0:g}", f"time.end={S['dam_end']:g}",
                       f"scheme.preset={preset}"], ranks=2)
            dam_metrics(r)
            res[preset].append((l0, r))
    rows = []
    for preset in PRESETS:
        prev = None
        for l0, r in res[preset]:
            m = r.metrics
            o = order(prev[1].metrics.get("front"), m.get("front"), prev[0], l0) if prev else None
            rows.append([preset, mm(l0), r.status_cell(), f(r.particles(), "d"),
                         f(r.steps if r.ok else None, "d"), r.wall_cell(),
                         f(m.get("front"), ".3f"), f(o, "+.2f"), f(m.get("height"), ".3f"),
                         f(m.get("noise_B"), ".4f"), f(m.get("density_drift"), ".4f"),
                         f(m.get("penetration"), "d"), f(m.get("lost"), "d")])
            prev = (l0, r)
    txt = [
        "## Accuracy against cost: dam break\n",
        f"`cases/dam_break.yaml --set particles.l0=X`, 2 ranks, to {S['dam_end']:g} s. Front "
        "RMS: Z = front/a against Martin & Moyce Table 2 (Z ≤ 3.9, unshifted); height RMS: "
        "H = η/2a against Martin & Moyce Table 6 (unshifted, reference points up to the end "
        "of the run); probe B noise: `high_pass_rms(t, B, 0.02)` over t ≤ 0.4 s / "
        "(ρ g 2a = 2864 Pa); volume: max |n*/n0 − 1| of the `density` monitor (t = 0 row "
        "skipped); wall penetrations: the largest number of fluid particles on or behind a "
        "wall's particle line in any step; lost: particles that left the domain.\n",
        table(["preset", "l0 [mm]", "status", "particles", "steps", "wall [s]", "front RMS",
               "order front", "height RMS", "B noise", "max |ρ−1|", "wall pen.", "lost"], rows),
    ]
    if b.reused:
        txt.append("The 4 mm rows are the headline runs (`cases/dam_break_fine.yaml` is "
                   "`cases/dam_break.yaml` at l0 = 4 mm, run to the same time): "
                   + ", ".join(b.reused) + ".\n")
    txt.append(footnotes([r for p in PRESETS for _, r in res[p]]))
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for preset, mk in zip(PRESETS, ("o-", "s--")):
        for ax, xkey, xlab in ((axes[0], "wall", "loop wall time [s]"),
                               (axes[1], "n", "particles")):
            pts = [((r.wall if xkey == "wall" else r.particles()), r.metrics.get("front"), l0)
                   for l0, r in res[preset] if r.ok]
            pts = [p for p in pts if finite(p[0]) and finite(p[1]) and p[1] > 0]
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], mk, label=preset)
                for x, y, l0 in pts:
                    ax.annotate(f"{mm(l0)} mm", (x, y), fontsize=7, textcoords="offset points",
                                xytext=(4, 4))
            ax.set_xlabel(xlab)
            ax.set_ylabel("front RMS error (Z = z/a)")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
    fig.suptitle(f"Dam break, 2 ranks, {S['dam_end']:g} s: front error against cost")
    fig.tight_layout()
    txt.append(b.fig(fig, "dam_cost.png", "dam-break front error against cost"))
    txt.append(plot_fronts(b, [(f"{p}, {mm(l0)} mm", r) for p in PRESETS for l0, r in res[p]],
                           "dam_fronts.png", "Dam break: surge fronts at every resolution"))
    b.dam = res
    return "\n".join(txt)


def sec_variants(b):
    S = b.S
    rows, runs = [], []
    for i, (label, sets) in enumerate(VARIANTS):
        r = b.run(f"variant_{i:02d}_" + (sets[0].replace("=", "_").replace("scheme.", "")
                                         if sets else "base"),
                  DAM, ["particles.l0=0.008", f"time.end={S['variants_end']:g}"] + sets, ranks=1)
        dam_metrics(r)
        runs.append((label, r))
        m = r.metrics
        rows.append([label, r.status_cell(), r.wall_cell(), f(m.get("front"), ".3f"),
                     f(m.get("height"), ".3f"), f(m.get("noise_B"), ".4f"),
                     f(m.get("density_drift"), ".4f"), f(m.get("penetration"), "d"),
                     "no" if r.ok else "**yes**"])
    txt = [
        "## Variants the paper leaves open (dam break, 8 mm, 1 rank)\n",
        f"The improved preset (the case file's defaults, which include `clamp_negative: true`) "
        f"with one change each, l0 = 8 mm, to {S['variants_end']:g} s, **1 rank** each. "
        "Figures as in the dam-break study.\n",
        table(["variant", "status", "wall [s]", "front RMS", "height RMS", "B noise",
               "max |ρ−1|", "wall pen.", "blew up"], rows),
    ]
    txt.append(footnotes([r for _, r in runs]))
    b.variants = runs
    return "\n".join(txt)


def pmps_has_key(key):
    """Whether this pmps knows a case key (``python -m pmps keys``; no PETSc import)."""
    out = sh([PY, "-m", "pmps", "keys"])
    return f"`{key}`" in out


def sec_solver(b):
    S = b.S
    cases = [("dam break, 8 mm", DAM, ["particles.l0=0.008", f"time.end={S['solver_dam_end']:g}"],
              "dam_8mm")]
    for l0 in S["solver_hydro_l0"]:
        cases.append((f"tank, {mm(l0)} mm", HYDRO,
                      [f"particles.l0={l0:g}", f"time.end={S['solver_hydro_end']:g}"],
                      f"tank_{tag(l0)}"))
    sets_ = [(n, o, []) for n, o in SOLVER_SETS]
    warm = pmps_has_key("solver.warm_start")
    if warm:
        sets_.append(("default + warm start", [], ["solver.warm_start=true"]))
    if pmps_has_key("solver.reuse_preconditioner"):
        sets_.append(("BoomerAMG, preconditioner kept 5 steps", ["-ppe_pc_type", "hypre"],
                      ["solver.reuse_preconditioner=5"]))
    b.solver_sets = sets_
    out = {}
    txt = [
        "## Solver study (PETSc options only)\n",
        f"Each option set is given on the command line only (no code change). Dam break at "
        f"8 mm to {S['solver_dam_end']:g} s; still tank to {S['solver_hydro_end']:g} s "
        f"({int(round(S['solver_hydro_end'] / 1e-3))} steps). 2 ranks. PETSc's ICC has no "
        "parallel (MPIAIJ) implementation: where it fails on 2 ranks it is rerun on 1 rank, "
        "beside a 1-rank run of the default for comparison (rows marked **1 rank**). Solve "
        "time per step = phase_time_s.solve / steps (it includes creating the matrix, the "
        "KSP and the preconditioner set-up, which pmps redoes every step unless "
        "`solver.reuse_preconditioner` says otherwise); share = solve / loop wall time.\n",
    ]
    if warm:
        txt.append("Warm start: this pmps has the case key `solver.warm_start` (start the KSP "
                   "from the previous pressures); its row uses the default PETSc options with "
                   "`--set solver.warm_start=true`. Every other row starts each solve from "
                   "zero.\n")
    else:
        txt.append("Warm-starting the solve from the previous step's pressure is not "
                   "implemented in pmps yet: every solve starts from zero.\n")
    for label, case, sets, key in cases:
        rows = []

        def row(sname, r, extra_status=""):
            it = r.summary.get("ppe_iterations") or {}
            solve = r.phase("solve")
            per = solve / r.steps if r.ok and solve is not None and r.steps else None
            share = solve / r.wall if r.ok and solve is not None and r.wall else None
            rows.append([sname, r.status_cell() + extra_status,
                         f(it.get("mean") if r.ok else None, ".1f"),
                         f(it.get("max") if r.ok else None, "d"),
                         f(per * 1e3 if per is not None else None, ".2f"),
                         f(share * 100 if share is not None else None, ".0f"), r.wall_cell()])

        for si, (sname, opts, extra) in enumerate(sets_):
            r = b.run(f"solver_{key}_{si}", case, sets + extra, ranks=2, petsc=opts)
            if not r.ok and "icc" in opts:
                why = f" (on 2 ranks: {r.status_line[:160]})"
                r1 = b.run(f"solver_{key}_{si}_1rank", case, sets + extra, ranks=1, petsc=opts)
                d1 = b.run(f"solver_{key}_0_1rank", case, sets, ranks=1, petsc=sets_[0][1])
                out[(key, si)] = r1
                out[(key, "default_1rank")] = d1
                row(sname + " — **1 rank**", r1, why)
                row(sets_[0][0] + " — **1 rank**", d1)
            else:
                out[(key, si)] = r
                row(sname, r)
        txt.append(f"### {label} ({'`' + ' '.join('--set ' + s for s in sets) + '`'})\n")
        txt.append(table(["option set", "status", "mean its", "max its", "solve [ms/step]",
                          "share of step [%]", "wall [s]"], rows))
    # AMG iterations as l0 halves
    lines = ["### Iterations as l0 halves (still tank)\n"]
    for si in [0, 1, 2, 3] + ([len(sets_) - 1] if warm else []):
        sname = sets_[si][0]
        parts, prev = [], None
        for l0 in S["solver_hydro_l0"]:
            r = out.get((f"tank_{tag(l0)}", si))
            its = (r.summary.get("ppe_iterations") or {}).get("mean") if r and r.ok else None
            if its is None:
                parts.append(f"{mm(l0)} mm: failed")
            elif prev:
                parts.append(f"{mm(l0)} mm: {its:.2f} (×{its / prev:.2f})")
            else:
                parts.append(f"{mm(l0)} mm: {its:.2f}")
            prev = its
        lines.append(f"- {sname}: mean iterations per step: " + "; ".join(parts))
    lines.append("\n(×: growth over the previous, twice as coarse lattice; a mesh-independent "
                 "preconditioner keeps it near ×1; unpreconditioned CG would grow about ×2.)\n")
    txt.append("\n".join(lines))
    txt.append(footnotes(out.values()))
    # plot: mean iterations and solve time per step against unknowns
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    series = [(sname, si) for si, (sname, _, _) in enumerate(b.solver_sets)]
    series.append(("default solver, 1 rank", "default_1rank"))
    for sname, si in series:
        xs, its, per, one = [], [], [], False
        for l0 in S["solver_hydro_l0"]:
            r = out.get((f"tank_{tag(l0)}", si))
            if r and r.ok and r.steps:
                xs.append(r.particles())
                its.append((r.summary.get("ppe_iterations") or {}).get("mean"))
                per.append(1e3 * r.phase("solve") / r.steps)
                one = one or r.ranks == 1
        if xs:
            lab = sname + (" (1 rank)" if one and si != "default_1rank" else "")
            ls = ":" if one else "-"
            axes[0].semilogx(xs, its, "o" + ls, label=lab)
            axes[1].loglog(xs, per, "o" + ls, label=lab)
    axes[0].set_ylabel("mean PPE iterations per step")
    axes[1].set_ylabel("solve time per step [ms]")
    for ax in axes:
        ax.set_xlabel("particles (still tank)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("Solver study, still tank, 20 steps, 2 ranks (dotted: 1 rank)")
    fig.tight_layout()
    txt.append(b.fig(fig, "solver.png", "solver study"))
    b.solver = out
    b.solver_labels = {key: label for label, _, _, key in cases}
    return "\n".join(txt)


def sec_scaling(b):
    S = b.S
    runs = {}
    for n in (1, 2):
        runs[n] = b.run(f"scaling_{tag(S['scaling_l0'])}_{n}rank", HYDRO,
                        [f"particles.l0={S['scaling_l0']:g}", f"time.end={S['scaling_end']:g}"],
                        ranks=n)
    base = runs[1].wall if runs[1].ok else None
    rows = []
    for n, r in runs.items():
        sp = base / r.wall if base and r.ok and r.wall else None
        ld = r.summary.get("load") or {}
        psps = r.particles() * r.steps / r.wall / n if r.ok and r.wall else None
        r.metrics["psps"] = psps
        rows.append([n, r.status_cell(), f(r.particles(), "d"), f(r.steps if r.ok else None, "d"),
                     r.wall_cell(), f(psps, ",.0f"), f(sp, ".2f"),
                     f(sp / n * 100 if sp else None, ".0f"),
                     ld.get("owned", "—"), ld.get("ghosts", "—"), f(ld.get("imbalance"), ".3f"),
                     f(ld.get("work_imbalance"), ".3f")])
    txt = [
        "## Scaling\n",
        f"### Strong scaling: still tank at l0 = {mm(S['scaling_l0'])} mm, "
        f"{S['scaling_end']:g} s\n",
        "Throughput = particles × steps / loop wall time / ranks (one core per rank; the "
        "first steps' preconditioner set-up included).\n",
        table(["ranks", "status", "particles", "steps", "wall [s]", "particle-steps/s/core",
               "speed-up", "efficiency [%]", "owned per rank", "ghosts per rank", "imbalance",
               "work imbalance"], rows),
    ]
    # uneven splits: 1-4 ranks on the 10 mm tank
    split = {}
    for n in (1, 2, 3, 4):
        split[n] = b.run(f"split_10mm_{n}rank", HYDRO, [f"time.end={S['split_end']:g}"], ranks=n,
                         timed=False)
        hydro_metrics(split[n], (0.0, S["split_end"]))
    ref = split[1]
    rows = []
    for n, r in split.items():
        s = r.summary
        ini, fin = s.get("particles_initial") or {}, s.get("particles_final") or {}
        conserved = (ini == fin and s.get("particles_left_domain") == 0
                     and ini == (ref.summary.get("particles_initial") or {}))
        ld = s.get("load") or {}
        dm = (r.metrics.get("probe_mean") - ref.metrics.get("probe_mean")
              if finite(r.metrics.get("probe_mean")) and finite(ref.metrics.get("probe_mean"))
              else None)
        rows.append([n, r.status_cell(), ", ".join(f"{k} {v}" for k, v in ini.items()) or "—",
                     ", ".join(f"{k} {v}" for k, v in fin.items()) or "—",
                     "yes" if (r.ok and conserved) else "**no**",
                     ld.get("owned", "—"), ld.get("ghosts", "—"), f(ld.get("imbalance"), ".3f"),
                     f(ld.get("work_imbalance"), ".3f"), f(dm, ".2e")])
    txt += [
        f"### Uneven splits: still tank at 10 mm, {S['split_end']:g} s, 1–4 ranks\n",
        "3 and 4 ranks run with `--oversubscribe` on this 2-core machine: a correctness "
        "check, not a timing. Conserved = final counts equal initial counts by kind, nothing "
        "left the domain, and the same counts as on 1 rank. Δ probe mean = probe A mean "
        "over the run / ρgH minus the 1-rank value (rank-count invariance). Loads are "
        "summary.json `load` at the end of the run (owned and ghost particles per rank, "
        "imbalance = max owned / mean owned; the slabs are cut to balance work, 1 + "
        "neighbour candidates per particle, and work imbalance = max / mean of it).\n",
        table(["ranks", "status", "initial", "final", "conserved", "owned per rank",
               "ghosts per rank", "imbalance", "work imbalance", "Δ probe mean vs 1 rank"], rows),
    ]
    txt.append(footnotes(list(runs.values())))
    txt.append(notes(split.values()))
    b.scaling = runs
    b.split = split
    return "\n".join(txt)


def sec_phases(b):
    groups = []
    if getattr(b, "headline", None):
        groups += [(f"headline dam break 4 mm, {p}", r) for p, r in b.headline.items()]
    for attr, label in (("hydro", "tank"), ("dam", "dam break")):
        d = getattr(b, attr, None)
        if d:
            groups += [(f"{label} {mm(l0)} mm, {p}", r) for p in PRESETS for l0, r in d[p]]
    if getattr(b, "solver", None):
        groups += [(f"solver study, default: {b.solver_labels[k]}", r)
                   for (k, si), r in b.solver.items() if si == 0]
    if getattr(b, "scaling", None):
        groups += [(f"scaling {mm(b.S['scaling_l0'])} mm, {n} rank(s)", r)
                   for n, r in b.scaling.items()]
    if not groups:
        return ""
    rows, shares, seen = [], [], set()
    for label, r in groups:
        if id(r) in seen:          # a run reused by two studies (the 4 mm dam break) once
            continue
        seen.add(id(r))
        if not r.ok or not r.wall:
            rows.append([label, r.ranks, f(r.particles(), "d"), "failed", "—"] +
                        ["—"] * (len(PHASES) + 1))
            continue
        ph = [(r.phase(p) or 0.0) / r.wall * 100 for p in PHASES]
        other = 100 - sum(ph)
        shares.append((label, ph))
        rows.append([label, r.ranks, f(r.particles(), "d"), f(r.wall, ".2f"),
                     f(1e3 * r.wall / r.steps if r.steps else None, ".1f")] +
                    [f(x, ".1f") for x in ph] + [f(other, ".1f")])
    txt = [
        "## Where the time goes\n",
        "summary.json `phase_time_s` (each phase's total, mean over ranks) as % of the loop "
        "wall time, for the runs above. 'other' = 100 − the phases (bookkeeping between "
        "phases: time-step control, particle removal, Python overhead); it is negative where "
        "the ranks are busy in different phases at different times (each phase is the max over "
        "ranks, so the phases can add up to more than the loop). 'monitors' is the "
        "wall-penetration check every step; probes and frames count as 'output'.\n",
        table(["run", "ranks", "particles", "wall [s]", "ms/step"] + [f"{p} %" for p in PHASES]
              + ["other %"], rows),
    ]
    if shares:
        plt = _plt()
        fig, ax = plt.subplots(figsize=(11, 0.32 * len(shares) + 1.5))
        left = np.zeros(len(shares))
        for j, p in enumerate(PHASES):
            v = np.array([s[1][j] for s in shares])
            ax.barh(range(len(shares)), v, left=left, label=p)
            left += v
        ax.set_yticks(range(len(shares)))
        ax.set_yticklabels([s[0] for s in shares], fontsize=7)
        ax.invert_yaxis()
        ax.set_xlabel("% of loop wall time")
        ax.set_xlim(0, max(105.0, float(left.max()) + 3))
        ax.legend(fontsize=7, ncol=len(PHASES), loc="lower center", bbox_to_anchor=(0.5, 1.0))
        fig.tight_layout()
        txt.append(b.fig(fig, "phases.png", "phase shares of the loop"))
    return "\n".join(txt)


def sec_stress(b):
    S = b.S
    dens = "monitors=[{name: density, type: density}]"   # the tank case has no monitors
    runs = []
    runs.append((f"still tank {mm(S['still_l0'])} mm, {S['still_end']:g} s",
                 b.run("stress_still_20s", HYDRO, [f"particles.l0={S['still_l0']:g}",
                                                   f"time.end={S['still_end']:g}", dens])))
    for l0 in S["courant_l0"]:
        for c in S["courants"]:
            runs.append((f"dam break {mm(l0)} mm, courant {c:g}",
                         b.run(f"stress_dam_{tag(l0)}_c{c:g}".replace(".", "p"), DAM,
                               [f"particles.l0={l0:g}", f"time.courant={c:g}",
                                f"time.end={S['courant_end']:g}"])))
    for j in S["jitters"]:
        for seed in S["seeds"]:
            runs.append((f"still tank, jitter {j:g} l0, seed {seed}",
                         b.run(f"stress_jitter_{j:g}_seed{seed}".replace(".", "p"), HYDRO,
                               [f"particles.jitter={j:g}", f"particles.seed={seed}",
                                f"time.end={S['jitter_end']:g}", dens])))
    runs.append(("tank resized to 1.2 m wide", b.run("stress_wide_tank", HYDRO, [
        "walls.0.upper=[1.2,0.4]", "fluid.0.upper=[1.2,0.3]", "domain.upper=[1.26,0.5]",
        f"time.end={S['shape_end']:g}", dens])))
    runs.append(("tall narrow tank: 0.2 m wide, water 0.4 m deep", b.run("stress_tall_tank", HYDRO, [
        "walls.0.upper=[0.2,0.5]", "fluid.0.upper=[0.2,0.4]", "domain.upper=[0.26,0.6]",
        "probes.0.position=[0.1,0.0]", f"time.end={S['shape_end']:g}", dens])))
    rows = []
    for label, r in runs:
        dam_metrics(r)
        energy_metrics(r)
        m = r.metrics
        s = r.summary
        ini, fin = s.get("particles_initial") or {}, s.get("particles_final") or {}
        lost = s.get("particles_left_domain")
        if ini and fin:
            lost_txt = f"{lost} (fluid {ini.get('fluid', 0)} → {fin.get('fluid', 0)})"
        else:
            lost_txt = f(lost, "d")
        first = s.get("particles_left_domain_first") or []
        if first:
            # where the first one left: the domain's top, over a wall, ...
            t0, _, x0, _ = first[0]
            lost_txt += f"; first at t = {t0:.3g} s, x = (" + ", ".join(f"{c:.3g}" for c in x0) + ")"
        rows.append([label, r.status_cell(), f(r.steps, "d"), r.wall_cell(),
                     f(m.get("ke_first"), ".3g"), f(m.get("ke_second"), ".3g"),
                     f(m.get("ke_ratio"), ".3g"), f(m.get("penetration"), "d"),
                     f(m.get("reflections"), "d"), f(m.get("density_drift"), ".4f"), lost_txt])
    txt = [
        "## Stress tests\n",
        "Default (improved) preset, 2 ranks. Kinetic energy KE = 0.5 ρ l0² Σ|u|² over "
        "fluid particles (kind 0), computed from the state.h5 frames [J per metre of depth]; "
        "'wall reflections': fluid particles put back through a wall surface by "
        "scheme.wall_reflection (summary.json). "
        "'KE drift' = max KE over the second half of the run / max over the first half "
        "(bounded: ≲ 1 for a tank at rest; a dam break's surge peaks early, so < 1 there). "
        "Volume drift = max |n*/n0 − 1| of the `density` monitor (added to the tank cases "
        "with `--set 'monitors=[{name: density, type: density}]'`). The tall narrow tank "
        "uses `--set walls.0.upper=[0.2,0.5] --set fluid.0.upper=[0.2,0.4] "
        "--set domain.upper=[0.26,0.6] --set probes.0.position=[0.1,0.0]`.\n",
        table(["run", "status", "steps", "wall [s]", "KE max 1st half", "KE max 2nd half",
               "KE drift", "max wall pen.", "wall reflections", "volume drift", "lost"], rows),
    ]
    txt.append(footnotes([r for _, r in runs]))
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 5))
    top = 0.0
    for label, r in runs:
        if "ke" in r.metrics and "dam" not in r.name:
            t, ke = r.metrics["ke_t"], r.metrics["ke"]
            sel = t > 0                                  # KE(0) = 0: the tanks start at rest
            if sel.any():
                top = max(top, float(ke[sel].max()))
                ax.semilogy(t[sel], np.maximum(ke[sel], 1e-30), lw=0.9,
                            label=label + ("" if r.ok else " (blew up)"))
    if top > 0:
        ax.set_ylim(top * 1e-4, top * 3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("kinetic energy [J/m]")
    ax.set_title("Stress tests: kinetic energy of the tanks (state.h5 frames)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    txt.append(b.fig(fig, "stress_energy.png", "kinetic energy of the stress tanks"))
    b.stress = runs
    return "\n".join(txt)


def sec_summary(b, elapsed):
    lines = ["## Summary\n"]
    h = getattr(b, "headline", None)
    if h:
        for p, r in h.items():
            if r.ok:
                m = r.metrics
                med = m.get("wall_median")
                lines.append(f"- Headline ({p}, 4 mm dam break to {b.S['headline_end']:g} s, "
                             f"2 ranks): {r.wall:.1f} s loop wall time{' †' if r.disturbed else ''}"
                             + (f" (median of {b.S['headline_repeats']}: {med:.1f} s)"
                                if med else "") + ", "
                             f"{r.steps} steps, {f(m.get('psps'), ',.0f')} particle-steps/s/core, "
                             f"front RMS {f(m.get('front'), '.3f')} (unshifted; "
                             f"{f(m.get('front_rms_shift'), '.3f')} at best shift "
                             f"ΔT = {f(m.get('front_shift'), '+.3f')}).")
            else:
                lines.append(f"- Headline ({p}): FAILED: {r.status}")
    if h:
        lines.append("- Codes in use today take 12–17 s for the headline run on two cores "
                     "(quoted from the issue, not measured here).")
    for attr, label, key, fmt in (("hydro", "Still tank |mean − 1|", "mean_err", ".4f"),
                                  ("dam", "Dam-break front RMS", "front", ".3f")):
        d = getattr(b, attr, None)
        if d:
            for p in PRESETS:
                parts = [f"{mm(l0)} mm {f(r.metrics.get(key), fmt)}" + ("" if r.ok else " (failed)")
                         for l0, r in d[p]]
                lines.append(f"- {label}, {p}: " + ", ".join(parts))
    v = getattr(b, "variants", None)
    if v:
        blown = [lab for lab, r in v if not r.ok]
        lines.append(f"- Variants: {len(v) - len(blown)} of {len(v)} finished"
                     + (f"; failed: {', '.join(blown)}" if blown else ""))
    sv = getattr(b, "solver", None)
    if sv:
        # set 1 is BoomerAMG forced (set 0, the default, switches from ICC to AMG by size)
        for k, what in ((1, "BoomerAMG (forced)"), (0, "the default solver")):
            its = []
            for l0 in b.S["solver_hydro_l0"]:
                r = sv.get((f"tank_{tag(l0)}", k))
                its.append(f"{mm(l0)} mm {f((r.summary.get('ppe_iterations') or {}).get('mean') if r and r.ok else None, '.1f')}")
            lines.append(f"- {what}, mean iterations per step (tank): " + ", ".join(its))
    sc = getattr(b, "scaling", None)
    if sc and sc[1].ok and sc[2].ok:
        sp = sc[1].wall / sc[2].wall
        lines.append(f"- Large still tank ({sc[1].particles()} particles): "
                     f"{f(sc[1].metrics.get('psps'), ',.0f')} particle-steps/s/core on 1 rank, "
                     f"{f(sc[2].metrics.get('psps'), ',.0f')} on 2")
        lines.append(f"- Strong scaling at {sc[1].particles()} particles: speed-up {sp:.2f} on "
                     f"2 ranks (efficiency {sp / 2 * 100:.0f}%)")
    sp = getattr(b, "split", None)
    if sp:
        okn = [n for n, r in sp.items() if r.ok]
        lines.append(f"- Uneven splits: runs on {', '.join(map(str, okn))} rank(s) finished")
    st = getattr(b, "stress", None)
    if st:
        blown = [lab for lab, r in st if not r.ok]
        lines.append(f"- Stress: {len(st) - len(blown)} of {len(st)} finished"
                     + (f"; failed: {'; '.join(blown)}" if blown else ""))
    failed = [r for r in b.results.values() if not r.ok and not r.name.startswith("warmup")]
    icc = [r.name for r in failed if r.name.startswith("solver_") and "-ppe_pc_type" in r.cmd
           and "icc" in r.cmd and r.ranks > 1]
    other = [r.name for r in failed if r.name not in icc]
    why = []
    if icc:
        why.append(f"{len(icc)} ICC on 2 ranks, expected: rerun on 1 rank")
    if other:
        why.append(", ".join(other))
    lines.append(f"- Runs: {sum(1 for r in b.results.values() if not r.name.startswith('warmup'))} "
                 f"reported ({len(failed)} failed{': ' + '; '.join(why) if why else ''}), "
                 f"plus {sum(1 for r in b.results.values() if r.name.startswith('warmup'))} "
                 "warm-up runs not reported")
    dist = [r.name for r in b.results.values()
            if r.ok and r.disturbed and not r.name.startswith("warmup")]
    lines.append(f"- Runs disturbed by other processes (†): {len(dist)}"
                 + (f" ({', '.join(dist)})" if dist else ""))
    lines.append(f"- This invocation took {elapsed / 60:.1f} min "
                 f"({elapsed:.0f} s, of which {b.waited:.0f} s waiting for a quiet machine)")
    return "\n".join(lines) + "\n"


SECTIONS = {"headline": sec_headline, "hydro": sec_hydro, "dam": sec_dam,
            "variants": sec_variants, "solver": sec_solver, "scaling": sec_scaling,
            "stress": sec_stress}


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="launch/bench", description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_const", dest="preset", const="quick",
                   help="about 10 minutes on 2 cores (default)")
    g.add_argument("--full", action="store_const", dest="preset", const="full",
                   help="longer runs, one more resolution in each study")
    g.add_argument("--stress", action="store_const", dest="preset", const="stress",
                   help="the stress tests only (long)")
    ap.add_argument("--out", default=None, help="report directory (default runs/bench_PRESET)")
    ap.add_argument("--only", default=None,
                    help="comma-separated sections to run (debugging): " + ",".join(SECTIONS))
    ap.add_argument("--wait-quiet", type=float, default=30.0, metavar="S",
                    help="before each run wait up to S seconds while other processes keep the "
                         "cores busy (default 30; 0: never wait)")
    ap.add_argument("--wait-total", type=float, default=300.0, metavar="S",
                    help="at most S seconds of such waiting per invocation (default 300)")
    ap.add_argument("--setting", action="append", default=[], metavar="KEY=VALUE",
                    help="override one run length or size of the preset (YAML value), e.g. "
                         "--setting hydro_end=0.5 --setting 'dam_l0=[0.016,0.008]'; the "
                         "report lists the lengths used")
    args = ap.parse_args(argv)
    preset = args.preset or "quick"
    out = args.out or os.path.join(ROOT, "runs", f"bench_{preset}")
    settings = dict(SETTINGS[preset])
    import yaml
    for text in args.setting:
        key, _, value = text.partition("=")
        if key not in settings or not value:
            ap.error(f"--setting {text}: expected KEY=VALUE with KEY one of "
                     f"{', '.join(sorted(settings))}")
        v = yaml.safe_load(value)
        settings[key] = tuple(v) if isinstance(v, list) else v
    sections = list(settings["sections"])
    if args.only:
        want = [s.strip() for s in args.only.split(",") if s.strip()]
        bad = [s for s in want if s not in SECTIONS]
        if bad:
            ap.error(f"--only: unknown section(s) {', '.join(bad)}")
        sections = [s for s in SECTIONS if s in want]
    started = datetime.datetime.now()
    t0 = time.monotonic()
    b = Bench(out, preset, settings, args.wait_quiet, args.wait_total)
    log(f"pmps benchmarks, preset {preset}, sections {', '.join(sections)} -> {b.out}")
    cmdline = ["launch/bench"] + argv
    head = header(b, cmdline, started)
    body = []
    for name in sections:
        log(f"== section {name}")
        try:
            body.append(SECTIONS[name](b))
        except Exception:  # noqa: BLE001 - a broken section must not lose the others
            tb = traceback.format_exc()
            log(f"section {name} failed:\n{tb}")
            body.append(f"## Section {name}: FAILED in the runner\n\n```\n{tb}\n```\n")
        write_report(b, head, body, None, t0, sections, partial=True)
    if preset != "stress" and (not args.only or set(sections) & {"headline", "hydro", "dam",
                                                                  "solver", "scaling"}):
        try:
            ph = sec_phases(b)
            if ph:
                # 'where the time goes' comes after the solver study and before scaling
                idx = sections.index("scaling") if "scaling" in sections else len(body)
                body.insert(idx, ph)
        except Exception:  # noqa: BLE001
            body.append(f"## Where the time goes: FAILED in the runner\n\n```\n"
                        f"{traceback.format_exc()}\n```\n")
    path = write_report(b, head, body, time.monotonic() - t0, t0, sections)
    log(f"report: {path} ({len(b.figures)} plots); {time.monotonic() - t0:.0f} s in all")
    return 0


def write_report(b, head, body, elapsed, t0, sections, partial=False):
    el = elapsed if elapsed is not None else time.monotonic() - t0
    intro = [head, lengths_text(b)]
    if partial:
        intro.append("**Partial report: the runner is still running.**\n")
    intro.append(f"Sections: {', '.join(sections)}. Every number below is read from the "
                 "summary.json, probes.csv or state.h5 of a run made by this invocation "
                 "(directories under `runs/`, each with `command.txt`, `stdout.txt`, "
                 "`stderr.txt`), except the 12–17 s comparison figure, which is quoted "
                 "from the issue. Timed runs follow a warm-up run of their case and scheme "
                 "(numba compiles on first use); warm-ups are not reported. One pmps job "
                 "runs at a time.\n")
    text = "\n".join(intro) + "\n" + "\n".join(body) + "\n" + sec_summary(b, el)
    path = os.path.join(b.out, "report.md")
    with open(path + ".tmp", "w") as fh:
        fh.write(text)
    os.replace(path + ".tmp", path)
    return path


if __name__ == "__main__":
    sys.exit(main())
