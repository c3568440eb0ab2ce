"""Output written on several ranks reads back complete and indexes correctly.

state.h5 (collective parallel HDF5) holds every particle exactly once per frame;
state.xdmf is valid XML whose every DataItem names a dataset of state.h5 with the
stated dimensions; probes.csv and summary.json are complete.
"""
import json
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from pmps.case import from_dict
from pmps.parallel import Distributor
from pmps.run import Run

from helpers import small_tank

pytestmark = pytest.mark.mpi


def test_state_files_read_back_complete(comm, shared_tmp):
    raw = small_tank(end=0.03)
    raw["output"] = {"interval": 0.01, "probe_interval": 0.005, "progress": 0}
    case = from_dict(raw)
    out = shared_tmp / "run"
    run = Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True)
    run.run()
    ok, msg = True, ""
    if comm.rank == 0:
        try:
            total = sum(run.n_initial.values())
            with h5py.File(out / "state.h5", "r") as f:
                names = sorted(f["frames"])
                assert len(names) == 4, f"expected frames at t = 0, 0.01, 0.02, 0.03; got {len(names)}"
                times = [f["frames"][n].attrs["time"] for n in names]
                assert np.allclose(times, [0, 0.01, 0.02, 0.03], atol=1.5e-3), times
                for n in names:
                    g = f["frames"][n]
                    ids = g["id"][...]
                    assert len(ids) == total and len(np.unique(ids)) == total, \
                        f"frame {n}: {len(ids)} rows, {len(np.unique(ids))} unique ids, expected {total}"
                    assert np.array_equal(np.sort(ids), np.arange(total))
                    assert g["position"].shape == (total, 2)
                    assert np.isfinite(g["pressure"][...]).all()
                    assert set(np.unique(g["kind"][...])) == {0, 1, 2}
                    # each rank's slice of /wall with its rows: the tank's one wall entry
                    wall, kind = g["wall"][...], g["kind"][...]
                    assert (wall[kind == 0] == -1).all() and (wall[kind != 0] == 0).all()
                last = f["frames"][names[-1]]
                p, kind = last["pressure"][...], last["kind"][...]
                assert p[kind == 0].max() > 0, "no fluid pressure in the last frame"
                tree = ET.parse(out / "state.xdmf")
                items = tree.getroot().iter("DataItem")
                checked = 0
                for it in items:
                    fname, path = it.text.strip().split(":")
                    assert fname == "state.h5"
                    dims = tuple(int(v) for v in it.get("Dimensions").split())
                    assert f[path].shape == dims, (path, f[path].shape, dims)
                    checked += 1
                assert checked == 4 * 9, checked   # topology, geometry, 7 attributes
                grids = [g for g in tree.getroot().iter("Grid") if g.get("GridType") == "Uniform"]
                assert len(grids) == 4
            rows = np.genfromtxt(out / "probes.csv", delimiter=",", names=True)
            assert rows.dtype.names == ("time", "A")
            assert len(rows) == 7 and np.allclose(rows["time"][-1], 0.03, atol=1.5e-3)
            s = json.loads((out / "summary.json").read_text())
            assert s["status"] == "finished" and s["ranks"] == comm.size
            assert s["particles_final"] == s["particles_initial"]
            assert len(s["ppe_iterations"]["per_step"]) == s["steps"] == 30
            for k in ("neighbours", "operators", "assembly", "solve", "exchange", "output"):
                assert k in s["phase_time_s"], k
        except AssertionError as e:
            ok, msg = False, str(e)
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg


def test_restart_on_more_ranks_follows_the_straight_run(comm, shared_tmp):
    """A run made on rank 0 alone, stopped at a frame and restarted on all ranks, has the
    frames of the run made on all ranks from the start (a frame does not depend on the
    decomposition that wrote it); positions agree to the PPE's tolerance."""
    from mpi4py import MPI
    from pmps.io.hdf5 import read_frames

    def case(end):
        raw = small_tank(end=end)
        raw["output"] = {"interval": 0.01, "probe_interval": 0.0, "progress": 0}
        return from_dict(raw)

    a, b = shared_tmp / "stopped", shared_tmp / "straight"
    if comm.rank == 0:
        Run(case(0.02), str(a), Distributor(MPI.COMM_SELF), quiet=True).run()
    comm.barrier()
    c = case(0.04)
    Run(c, str(a), Distributor(comm, axis=c.parallel.axis), quiet=True, restart=True).run()
    Run(c, str(b), Distributor(comm, axis=c.parallel.axis), quiet=True).run()
    ok, msg = True, ""
    if comm.rank == 0:
        try:
            fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
            assert [f["step"] for f in fa] == [f["step"] for f in fb] == [0, 10, 20, 30, 40]
            for x, y in zip(fa, fb):
                ia, ib = np.argsort(x["id"]), np.argsort(y["id"])
                assert np.array_equal(x["id"][ia], y["id"][ib])
                d = np.abs(x["position"][ia] - y["position"][ib]).max()
                assert d < 1e-7, f"step {x['step']}: positions {d:.3g} m apart"
            s = json.loads((a / "summary.json").read_text())
            assert s["ranks"] == comm.size and s["restarted_from"]["step"] == 20
            rows = np.genfromtxt(a / "probes.csv", delimiter=",", names=True)
            assert len(rows) == 41 and (np.diff(rows["time"]) > 0).all()
        except AssertionError as e:
            ok, msg = False, str(e)
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg
