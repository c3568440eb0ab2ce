"""Running pmps: one run per subprocess (mpirun), warm-ups, and the load of other processes."""
from __future__ import annotations

import json
import os
import resource
import shlex
import shutil
import signal
import subprocess
import time

from .fmt import f, finite
from .settings import PY, ROOT


def log(msg):
    """A timestamped progress line on stdout."""
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def sh(cmd):
    """A command's stdout, stripped (a note if it cannot run)."""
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
    """CPU seconds of this runner's finished children."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def loadavg():
    """The 1, 5, 15 min load average as text."""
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
        """Initial particle count of one kind, or of all."""
        n = self.summary.get("particles_initial") or {}
        return n.get(kind) if kind else (sum(n.values()) if n else None)

    def ppe(self, stat="mean"):
        """summary.json ``ppe_iterations[stat]`` (mean, max), None if absent."""
        return (self.summary.get("ppe_iterations") or {}).get(stat)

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
        """The status for a table, ‡ where the runner reran it."""
        mark = " ‡" if self.note else ""
        if self.ok:
            return "finished" + mark
        return "FAILED: " + self.status_line[:220] + mark


class Bench:
    """One invocation: its settings, every run made (``results``), the studies' runs."""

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
        # each study's runs, for the summary and the phases; None until it has run
        self.headline = self.hydro = self.dam = self.variants = self.stress = None
        self.verification = None
        self.solver = self.solver_labels = None
        self.scaling = self.split = None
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
        """Fill ``res.summary`` and ``res.status`` from the run's files."""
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
        sch = tuple(sorted(s for s in sets if s.startswith(COMPILED)))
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


# the scheme keys that choose code numba compiles on first use (a stage or a kernel)
COMPILED = tuple(f"scheme.{k}" for k in ("preset", "kernel", "surface_rule", "regularisation",
                                         "gradient", "source", "wall_model", "wall_surface",
                                         "wall_pressure", "collision"))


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
