"""The run directory: held by one run at a time, never overwritten by accident.

A run claims its directory before it makes any particle (:func:`claim`, collective):

* the directory is created if needed; one that cannot be (a path under a regular file, a
  read-only file system, no permission) is refused in one line;
* rank 0 holds ``DIR/pmps.lock`` for the run's life.  The lock file is created with
  O_EXCL (atomic on local disks and on NFSv3+/Lustre/GPFS, where flock may be node-local)
  and flock()ed while the run lives; it names the holder (host, pid, start time).  A
  second run finds it and is refused; a lock left by a run that was killed (SIGKILL, a
  node lost) is stale: on the same host the released flock and the dead pid show it, and
  it is taken over; a lock naming another host cannot be checked from here, so the
  message says which run holds it and how to remove it;
* a directory that holds a run (any of ``RUN_FILES``) is refused unless the run goes on
  from it (``--restart``) or replaces it (``--force``: the old run's files, plots
  included, are removed first; other files are left alone).

The claim is decided on rank 0 and broadcast, so every rank raises the same
:class:`RunDirError` together.
"""
from __future__ import annotations

import errno
import fcntl
import glob
import os
import socket

RUN_FILES = ("state.h5", "state.xdmf", "probes.csv", "summary.json", "case.yaml")
# what `pmps plot` writes into a run directory (stale after --force), besides a PNG per
# monitor of the old case
PLOT_FILES = ("probes.png", "snapshot_*.png")
LOCK = "pmps.lock"


class RunDirError(Exception):
    """The run directory cannot be used (one line)."""


def default_out(name):
    """``runs/<name>`` (the case's name is a plain name: pmps.case checks it)."""
    return os.path.join("runs", name)


def _start_time(pid):
    """The start time of process ``pid`` (clock ticks since boot), None if unknown."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid, start):
    """Process ``pid`` on this host exists and (when known) started at ``start``."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    now = _start_time(pid)
    return start is None or now is None or now == start


class Lock:
    """DIR/pmps.lock, held by rank 0 (see the module's docstring)."""

    def __init__(self, directory):
        self.path = os.path.join(directory, LOCK)
        self.fd = None
        self.stale = None       # the holder of a stale lock that was taken over
        self._acquire()

    def _acquire(self):
        me = f"{socket.gethostname()} {os.getpid()} {_start_time(os.getpid())}\n"
        for _ in range(10):       # the lock may vanish between the steps: try again
            created = True
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                created = False
                try:
                    fd = os.open(self.path, os.O_RDWR)
                except FileNotFoundError:
                    continue
            flocked = True
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 200).decode(errors="replace").split()
                os.close(fd)
                raise RunDirError(self._held(holder)) from None
            except OSError:      # no flock on this file system: the holder's pid decides
                flocked = False
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:         # released and removed while we opened it
                os.close(fd)
                continue
            if not created:
                holder = os.read(fd, 200).decode(errors="replace").split()
                if holder:
                    if holder[0] != socket.gethostname():
                        os.close(fd)
                        raise RunDirError(self._held(holder, remote=True))
                    pid = int(holder[1]) if holder[1:2] and holder[1].isdigit() else None
                    start = int(holder[2]) if holder[2:3] and holder[2].isdigit() else None
                    if not flocked and pid is not None and _alive(pid, start):
                        os.close(fd)
                        raise RunDirError(self._held(holder))
                    self.stale = holder
            os.ftruncate(fd, 0)
            os.pwrite(fd, me.encode(), 0)
            os.fsync(fd)
            self.fd = fd
            return
        raise RunDirError(f"{self.path}: could not take the lock (it kept changing)")

    def _held(self, holder, remote=False):
        d = os.path.dirname(self.path)
        who = f"pid {holder[1]} on {holder[0]}" if len(holder) >= 2 else "another run"
        if remote:
            return (f"{d} is locked by a run on another host ({who}); if that run is no "
                    f"longer running, remove {self.path}")
        return f"{d} is in use by another run ({who}): wait for it, or use another --out"

    def release(self):
        """Remove the lock file and close it (rank 0; no collectives)."""
        if self.fd is None:
            return
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None


class RunDir:
    """A claimed run directory (see :func:`claim`)."""

    def __init__(self, path, dist, lock, created, existing):
        self.path, self.dist, self.lock = path, dist, lock
        self.created = created       # made by this run (removed again by abandon())
        self.existing = existing     # the run files that were there when claimed

    @property
    def stale(self):
        return self.lock.stale if self.lock else None

    def clear(self):
        """``--force``: remove the previous run's files (collective)."""
        err = None
        if self.dist.rank == 0:
            try:
                plots = self._plots()           # before case.yaml (which names them) goes
                for name in RUN_FILES:
                    p = os.path.join(self.path, name)
                    if os.path.lexists(p):
                        os.remove(p)
                for p in plots:
                    os.remove(p)
            except OSError as e:
                err = f"{self.path}: cannot remove the previous run's files ({e.strerror})"
        err = self.dist.bcast(err)
        if err:
            raise RunDirError(err)

    def _plots(self):
        """The PNGs `pmps plot` wrote here for the previous run."""
        d = glob.escape(self.path)
        found = [p for pat in PLOT_FILES for p in glob.glob(os.path.join(d, pat))]
        try:   # the old case's monitors, each with its own plot
            import yaml
            with open(os.path.join(self.path, "case.yaml")) as f:
                old = yaml.safe_load(f)
            names = [m["name"] for m in old.get("monitors", [])]
        except Exception:    # no readable case.yaml: only the fixed names
            names = []
        found += [os.path.join(self.path, f"{n}.png") for n in names
                  if isinstance(n, str) and "/" not in n]
        return [p for p in found if os.path.isfile(p)]

    def release(self):
        """At the end of the run (rank 0 only, so safe after an error on some ranks)."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def abandon(self):
        """Undo the claim of a run that never started: the lock, and the directory when
        this run made it and it is still empty."""
        self.release()
        if self.dist.rank == 0 and self.created:
            try:
                os.rmdir(self.path)
            except OSError:
                pass


def _claim_local(path, restart, force):
    """Rank 0's part of :func:`claim`: (Lock, created, existing) or raises RunDirError."""
    if os.path.exists(path) and not os.path.isdir(path):
        raise RunDirError(f"--out {path}: exists and is not a directory")
    created = not os.path.isdir(path)
    try:
        os.makedirs(path, exist_ok=True)
        lock = Lock(path)
    except OSError as e:
        if created:
            try:
                os.rmdir(path)
            except OSError:
                pass
        why = e.strerror or str(e)
        if e.errno in (errno.ENOTDIR, errno.EEXIST):
            why = "a part of the path is a file, not a directory"
        raise RunDirError(f"--out {path}: cannot write there ({why})") from None
    existing = [f for f in RUN_FILES if os.path.lexists(os.path.join(path, f))]
    if existing and not (restart or force):
        lock.release()
        raise RunDirError(f"{path} holds a run ({', '.join(existing)}): --restart to go on "
                          "from its last frame, --force to replace it, or another --out")
    return lock, created, existing


def claim(path, dist, restart=False, force=False) -> RunDir:
    """Claim ``path`` for a run (collective): RunDirError on every rank when it cannot be
    used.  ``restart``: the run goes on from the run there; ``force``: it replaces it
    (call :meth:`RunDir.clear` once the case is known to be good)."""
    res, err = None, None
    if dist.rank == 0:
        try:
            res = _claim_local(path, restart, force)
        except RunDirError as e:
            err = str(e)
    err = dist.bcast(err)
    if err:
        raise RunDirError(err)
    created, existing = dist.bcast(res[1:] if res else None)
    return RunDir(path, dist, res[0] if res else None, created, existing)


def write_atomic(path, text):
    """Write a whole file so that it is never seen empty or cut short: into a temporary
    file beside it, then renamed over it (a full disk leaves the old file as it was)."""
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise
