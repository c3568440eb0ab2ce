"""The run directory is never corrupted and every mistake around it gets one line: a run
holds its directory (a second run is refused, a killed run's lock is recognised), an
existing run is replaced only with --force, unwritable places, damaged files and a full
disk are one line, and summary.json is written whole or not at all."""
import json
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from helpers import ROOT, pmps_cli as _pmps

TANK = ROOT / "cases" / "hydrostatic.yaml"
# the tank case settles for 2000 steps before t = 0; these runs need none of it
SHORT = ("--set", "time.end=0.02", "--set", "output.interval=0.01", "--set", "time.settle=0",
         "--quiet")


def _lines(text):
    return [ln for ln in text.splitlines() if ln.strip()]


def _one_line(r, rc, needle):
    """Status ``rc``, one line on stderr containing ``needle``, no traceback."""
    assert r.returncode == rc, (r.returncode, r.stderr)
    lines = _lines(r.stderr)
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def _listing(d):
    return sorted(os.listdir(d))


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished short run of the still tank (copied by the tests that change it)."""
    out = tmp_path_factory.mktemp("finished") / "run"
    r = _pmps(TANK, "--out", out, *SHORT)
    assert r.returncode == 0, r.stderr
    return out


def _copy(run, tmp_path):
    return shutil.copytree(run, tmp_path / "run")


# -- an existing run ------------------------------------------------------------------
def test_a_directory_holding_a_run_is_refused_unless_restart_or_force(tmp_path):
    out = tmp_path / "run"
    assert _pmps(TANK, "--out", out, *SHORT).returncode == 0
    (out / "probes.png").write_bytes(b"old plot")            # what `pmps plot` left
    (out / "notes.txt").write_text("mine")                     # not pmps's: kept
    before = {f: (out / f).read_bytes() for f in _listing(out)}
    r = _pmps(TANK, "--out", out, *SHORT)
    _one_line(r, 2, "holds a run")
    assert "--restart" in r.stderr and "--force" in r.stderr
    assert {f: (out / f).read_bytes() for f in _listing(out)} == before   # untouched
    _one_line(_pmps(TANK, "--out", out, "--restart", "--force", *SHORT), 2, "give one of them")
    # --force replaces the run: the old run's files (its plots too) go first
    r = _pmps(TANK, "--out", out, "--force", "--set", "time.end=0.01", "--set", "time.settle=0",
              "--quiet")
    assert r.returncode == 0, r.stderr
    assert _listing(out) == ["case.yaml", "notes.txt", "probes.csv", "state.h5",
                             "state.xdmf", "summary.json"]
    assert json.loads((out / "summary.json").read_text())["time"] == pytest.approx(0.01)


def test_a_case_error_with_force_deletes_nothing(tmp_path, finished):
    out = _copy(finished, tmp_path)
    before = _listing(out)
    _one_line(_pmps(TANK, "--out", out, "--force", "--set", "time.end=-1"), 2, "case error")
    assert _listing(out) == before


# -- the lock ---------------------------------------------------------------------------
def _start(args, **kw):
    from conftest import venv_python
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return subprocess.Popen([venv_python(), "-m", "pmps", *map(str, args)], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def _wait_for_rows(path, rows=2, timeout=120):
    """Until the run's probes.csv has ``rows`` rows (its first frame is then complete)."""
    t0 = time.monotonic()
    while not (os.path.exists(path) and len(open(path).read().splitlines()) > rows):
        assert time.monotonic() - t0 < timeout, f"{path} never got {rows} rows"
        time.sleep(0.05)


def test_a_second_run_into_a_held_directory_is_refused_and_changes_nothing(tmp_path):
    out = tmp_path / "run"
    first = _start([ROOT / "cases" / "dam_break.yaml", "--out", out, "--set", "time.end=5",
                    "--quiet"])
    try:
        _wait_for_rows(out / "probes.csv")
        before = _listing(out)
        lock = (out / "pmps.lock").read_text().split()
        assert lock[1] == str(first.pid)
        r = _pmps(TANK, "--out", out, "--force", *SHORT)       # not even with --force
        _one_line(r, 2, "in use by another run")
        assert f"pid {first.pid}" in r.stderr
        _one_line(_pmps(TANK, "--out", out, "--restart", *SHORT), 2, "in use by another run")
        assert _listing(out) == before and first.poll() is None
        assert (out / "case.yaml").read_text().startswith("name: dam_break")
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)


def test_the_lock_of_a_killed_run_is_recognised_as_stale(tmp_path):
    out = tmp_path / "run"
    first = _start([ROOT / "cases" / "dam_break.yaml", "--out", out, "--set", "time.end=5",
                    "--quiet"])
    _wait_for_rows(out / "probes.csv")
    first.kill()                                   # SIGKILL: no chance to release the lock
    first.communicate(timeout=60)
    assert (out / "pmps.lock").read_text().split()[1] == str(first.pid)
    r = _pmps(ROOT / "cases" / "dam_break.yaml", "--out", out, "--restart", "--set",
              "time.end=0.02", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "was taken over" in r.stderr
    assert not (out / "pmps.lock").exists()        # released at the end
    assert json.loads((out / "summary.json").read_text())["status"] == "finished"


def test_a_lock_naming_another_host_is_not_taken(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "pmps.lock").write_text("some-other-node 4242 123\n")
    r = _pmps(TANK, "--out", out, *SHORT)
    _one_line(r, 2, "locked by a run on another host")
    assert "pid 4242 on some-other-node" in r.stderr and str(out / "pmps.lock") in r.stderr
    assert _listing(out) == ["pmps.lock"]


# -- places that cannot be written ---------------------------------------------------------
def test_an_unwritable_out_is_one_line(tmp_path):
    (tmp_path / "file").write_text("x")
    _one_line(_pmps(TANK, "--out", tmp_path / "file" / "run", *SHORT), 2, "cannot write there")
    _one_line(_pmps(TANK, "--out", tmp_path / "file", *SHORT), 2, "not a directory")
    _one_line(_pmps(TANK, "--out", "/proc/pmps_run", *SHORT), 2, "cannot write there")


@pytest.fixture
def small_fs(tmp_path):
    """A 600 kB tmpfs (needs the right to mount: root in most containers)."""
    d = tmp_path / "small"
    d.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", str(d)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small file system here: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], check=False)


def test_a_read_only_file_system_is_one_line(small_fs):
    assert subprocess.run(["mount", "-o", "remount,ro", str(small_fs)]).returncode == 0
    _one_line(_pmps(TANK, "--out", small_fs / "run", *SHORT), 2, "Read-only file system")


def test_a_full_disk_is_one_line_and_leaves_no_empty_summary(small_fs):
    """The still tank's frames are about 150 kB each: the disk fills after a few."""
    out = small_fs / "run"
    r = _pmps(TANK, "--out", out, "--set", "time.end=0.2", "--set", "time.settle=0",
              "--set", "output.interval=0.01", "--quiet")
    assert r.returncode == 1
    lines = _lines(r.stderr)
    assert len(lines) == 1 and "No space left on device" in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    s = out / "summary.json"
    if s.exists():                                 # written whole, or not at all
        json.loads(s.read_text())
    assert not [f for f in os.listdir(out) if ".tmp" in f]


def test_summary_is_written_whole_or_not_at_all(tmp_path, monkeypatch):
    """write_atomic: a write that fails (here: the disk fills mid-write) leaves the old
    file as it was and no temporary file."""
    from pmps.io import rundir
    p = tmp_path / "summary.json"
    rundir.write_atomic(p, '{"status": "old"}')
    real_fsync = os.fsync

    def full(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(rundir.os, "fsync", full)
    with pytest.raises(OSError):
        rundir.write_atomic(p, '{"status": "new"}')
    monkeypatch.setattr(rundir.os, "fsync", real_fsync)
    assert json.loads(p.read_text()) == {"status": "old"}
    assert _listing(tmp_path) == ["summary.json"]


# -- damaged files ----------------------------------------------------------------------------
def _damage(path, how):
    with h5py.File(path, "r+") as f:
        last = sorted(f["frames"])[-1]
        g = f["frames"][last]
        if how == "shape":
            n = g["position"].shape[0]
            del g["position"]
            g["position"] = np.zeros((n, 3))
        elif how == "nan":
            g["velocity"][0, 0] = np.nan
        elif how == "not-a-group":
            del f["frames"]
            f["frames"] = np.zeros(3)
        elif how == "attrs":
            g.attrs["time"] = "yesterday"


@pytest.mark.parametrize("how", ["shape", "nan", "not-a-group", "attrs"])
def test_restart_on_a_damaged_state_file_is_one_line(tmp_path, finished, how):
    out = _copy(finished, tmp_path)
    _damage(out / "state.h5", how)
    before = {f: (out / f).read_bytes() for f in _listing(out)}
    r = _pmps(TANK, "--out", out, "--restart", "--set", "time.end=0.04", "--quiet")
    _one_line(r, 2, "cannot restart from")
    assert {f: (out / f).read_bytes() for f in _listing(out)} == before


def test_restart_on_a_state_file_of_garbage_is_one_line(tmp_path, finished):
    out = _copy(finished, tmp_path)
    raw = bytearray((out / "state.h5").read_bytes())
    # the superblock survives, the rest is noise (fixed: the same file every time)
    raw[2048:len(raw) - 64] = np.random.default_rng(0).bytes(len(raw) - 64 - 2048)
    (out / "state.h5").write_bytes(bytes(raw))
    r = _pmps(TANK, "--out", out, "--restart", "--set", "time.end=0.04", "--quiet")
    _one_line(r, 2, "cannot restart from")


def test_a_case_file_that_is_not_utf8_is_one_line(tmp_path):
    p = tmp_path / "case.yaml"
    p.write_bytes(TANK.read_bytes().replace(b"name: hydrostatic", b"name: tank\xff"))
    for args in ((p, "--out", tmp_path / "run"), ("check", p)):
        _one_line(_pmps(*args), 2, "UTF-8")
    assert not (tmp_path / "run").exists()


def test_a_disk_that_fills_inside_hdf5_is_one_line_too(small_fs, tmp_path):
    """The free-space check before each frame turned off: HDF5 meets the full disk
    itself, and every h5py object freed afterwards repeats the error; still one line."""
    driver = tmp_path / "nocheck.py"
    driver.write_text("import sys\nimport pmps.io.hdf5 as h\nh.SPARE_BYTES = -10**12\n"
                      "from pmps.__main__ import main\nsys.exit(main(sys.argv[1:]))\n")
    from conftest import venv_python
    out = small_fs / "run"
    r = subprocess.run([venv_python(), driver, TANK, "--out", out, "--set", "time.settle=0",
                        "--set", "time.end=0.2", "--set", "output.interval=0.01", "--quiet"],
                       cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1
    lines = _lines(r.stderr)
    assert len(lines) == 1 and "No space left on device" in lines[0], r.stderr
    assert "state.h5" in lines[0]
    s = out / "summary.json"
    if s.exists():
        json.loads(s.read_text())
