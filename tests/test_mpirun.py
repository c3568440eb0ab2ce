"""Real 2-rank runs (mpirun started from the serial suite): a case error is one line
under mpirun too; a run holds its directory against a second one; runs stopped from
outside or by a fault -- SIGTERM to mpirun (what Ctrl-C and a job scheduler do), SIGINT
to one rank only, SIGKILL to rank 0, one rank raising mid-step -- end every rank, with
one line, a readable state.h5 and summary.json saying why; they go on with --restart."""
import json
import os
import signal
import subprocess
import time

import pytest

from pmps.io.hdf5 import read_frames

from helpers import ROOT

DAM = ROOT / "cases" / "dam_break.yaml"
LONG = ("--set", "time.end=5", "--set", "output.interval=0.02", "--quiet")


def _env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def _run(*args):
    return subprocess.run([str(ROOT / "launch" / "run"), "-n", "2", *map(str, args)],
                          cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)


def _listing(d):
    return {f: (d / f).stat().st_size for f in os.listdir(d)}


def test_a_case_error_under_mpirun_is_one_line(tmp_path):
    """launch/run and the documented plain form (env.sh sourced, then mpirun): mpirun's
    eleven lines about a non-zero exit are gone (orte_execute_quiet in env.sh)."""
    py = ROOT / ".venv" / "bin" / "python"
    plain = ["bash", "-c", f". {ROOT}/launch/env.sh && mpirun -n 2 {py} -m pmps \"$@\"", "_"]
    for cmd in ([str(ROOT / "launch" / "run"), "-n", "2"], plain):
        r = subprocess.run(cmd + [str(DAM), "--set", "time.end=-1", "--out", tmp_path / "x"],
                           cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
        assert r.returncode == 2
        assert r.stderr.strip() == ("pmps: case error: time.end: expected a positive "
                                    "number, got -1.0"), r.stderr
        assert not (tmp_path / "x").exists()


def _launch(*args):
    """``launch/run -n 2 ARGS`` (it execs mpirun: the process is mpirun), in its own
    session so that signals reach only what a test sends them to."""
    return subprocess.Popen([str(ROOT / "launch" / "run"), "-n", "2", *map(str, args)],
                            cwd=ROOT, env=_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _wait_for_rows(proc, path, rows=3, timeout=180):
    t0 = time.monotonic()
    while not (os.path.exists(path) and len(open(path).read().splitlines()) > rows):
        if proc.poll() is not None or time.monotonic() - t0 > timeout:
            proc.kill()
            out, err = proc.communicate()
            pytest.fail(f"the run ended or stalled before {rows} probe rows: {err}")
        time.sleep(0.05)


def _ranks(mpirun_pid):
    """The pids of mpirun's children (the ranks on this host)."""
    kids = []
    for task in os.listdir(f"/proc/{mpirun_pid}/task"):
        with open(f"/proc/{mpirun_pid}/task/{task}/children") as f:
            kids += [int(p) for p in f.read().split()]
    return kids


def _stopped(proc, out, signame):
    """The run ended non-zero with one line, a readable last frame, summary.json saying
    where it was interrupted, and its lock released."""
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "interrupted at t =" in lines[0] and signame in lines[0]
    assert "restart with --restart" in lines[0]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"].startswith("interrupted at t =") and signame in s["status"]
    assert s["status"].endswith("restart with --restart")
    frames = read_frames(out / "state.h5")
    assert frames[-1]["time"] == pytest.approx(s["time"], abs=1e-12)   # the last step
    assert frames[-1]["step"] == s["steps"] > 0
    assert not (out / "pmps.lock").exists()
    return s


@pytest.mark.timeout(600)
def test_sigterm_to_mpirun_stops_every_rank_and_the_run_goes_on(tmp_path):
    out = tmp_path / "run"
    proc = _launch(DAM, "--out", out, *LONG)
    _wait_for_rows(proc, out / "probes.csv")
    # a second run into the held directory: refused in one line, nothing touched
    before = _listing(out)
    for extra in ("--force", "--restart"):
        r = _run(DAM, "--out", out, extra, *LONG)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "in use by another run" in r.stderr
    assert proc.poll() is None
    assert set(_listing(out)) == set(before)
    proc.send_signal(signal.SIGTERM)        # mpirun passes SIGTERM to every rank
    s = _stopped(proc, out, "SIGTERM")
    r = _run(DAM, "--out", out, "--restart", "--set", f"time.end={s['time'] + 0.02:.6f}",
             "--quiet")
    assert r.returncode == 0, r.stderr
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["status"] == "finished" and s2["restarted_from"]["step"] == s["steps"]


@pytest.mark.timeout(600)
def test_sigint_to_one_rank_stops_them_all(tmp_path):
    out = tmp_path / "run"
    proc = _launch(DAM, "--out", out, *LONG)
    _wait_for_rows(proc, out / "probes.csv")
    root = int((out / "pmps.lock").read_text().split()[1])       # rank 0 holds the lock
    other = [p for p in _ranks(proc.pid) if p != root]
    assert len(other) == 1
    os.kill(other[0], signal.SIGINT)        # rank 1 alone: rank 0 learns it at the step's end
    s = _stopped(proc, out, "SIGINT")
    # rank 0 killed outright: its lock stays behind, and the next run sees it is stale
    rows = len((out / "probes.csv").read_text().splitlines())
    proc = _launch(DAM, "--out", out, "--restart", *LONG)
    t0 = time.monotonic()
    while True:      # until the new run holds the lock and has gone on past its frame
        assert proc.poll() is None and time.monotonic() - t0 < 180
        try:
            root = int((out / "pmps.lock").read_text().split()[1])
            if (root in _ranks(proc.pid)
                    and len((out / "probes.csv").read_text().splitlines()) > rows + 2):
                break
        except (OSError, IndexError, ValueError):
            pass
        time.sleep(0.05)
    os.kill(root, signal.SIGKILL)
    proc.communicate(timeout=120)
    assert proc.returncode != 0 and (out / "pmps.lock").exists()
    r = _run(DAM, "--out", out, "--restart", "--set", f"time.end={s['time'] + 0.1:.6f}",
             "--quiet")
    assert r.returncode == 0, r.stderr
    assert "was taken over" in r.stderr and not (out / "pmps.lock").exists()
    assert json.loads((out / "summary.json").read_text())["status"] == "finished"


FAULT = """\
import sys, time
from mpi4py import MPI
from pmps.stages.pressure import Pressure
calls, solve = [0], Pressure.__call__


def faulty(self, st, rhs):          # rank 1's 5th pressure solve raises, mid-step
    calls[0] += 1
    if MPI.COMM_WORLD.rank == 1 and calls[0] == 5:
        open(sys.argv[1], "w").write(repr(time.time()))
        raise RuntimeError("injected fault")
    return solve(self, st, rhs)


Pressure.__call__ = faulty
from pmps.__main__ import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.timeout(300)
def test_one_rank_raising_mid_step_ends_all_ranks_with_one_line(tmp_path):
    driver, stamp, out = tmp_path / "fault.py", tmp_path / "fault_time", tmp_path / "run"
    driver.write_text(FAULT)
    py = ROOT / ".venv" / "bin" / "python"
    cmd = (f". {ROOT}/launch/env.sh && exec mpirun -n 2 {py} {driver} {stamp} {DAM} "
           f"--out {out} --quiet")
    r = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=_env(), capture_output=True,
                       text=True, timeout=120)
    ended = time.time()
    assert r.returncode == 1
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert "rank 1" in lines[0] and "RuntimeError: injected fault" in lines[0]
    s = json.loads((out / "summary.json").read_text())
    assert s["failed_rank"] == 1 and "RuntimeError: injected fault" in s["status"]
    assert "Traceback" in s["traceback"]           # the details are kept, off the screen
    assert read_frames(out / "state.h5")[0]["time"] == 0.0
    print(f"all ranks ended {ended - float(stamp.read_text()):.2f} s after the fault")
