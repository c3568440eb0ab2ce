"""Inlets and outlets on several ranks (docs/boundaries.md): a short channel whose slabs
are cut across the inlet line (parallel.axis 1: the cuts are horizontal, so the inlet's
columns lie on every rank) makes the same rows, with the same fresh ids, turns the same
particles into fluid and removes the same ones at the outlet as on one rank; a run
stopped at a frame and restarted goes on with the same particles, ids and inlet state as
the run that never stopped.  Every rank asserts the same broadcast verdict."""
import copy

import numpy as np
import pytest
from mpi4py import MPI

from pmps.case import from_dict
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.io.hdf5 import read_frames
from pmps.monitors import monitor_values
from pmps.parallel import Distributor
from pmps.run import Run

pytestmark = pytest.mark.mpi
STEPS = 120       # 0.12 s at dt = 1 ms: the columns travel 2.4 l0, two rows made

SHORT_CHANNEL = {
    "name": "short_channel",
    "domain": {"lower": [-0.04, -0.03], "upper": [0.14, 0.12]},
    "particles": {"l0": 0.005},
    "fluid": [{"lower": [0.0, 0.0], "upper": [0.1, 0.05], "velocity": [0.1, 0.0]}],
    "walls": [{"type": "polyline", "points": [[-0.03, 0.0], [0.13, 0.0]]}],
    "inlets": [{"name": "in", "points": [[0.0, 0.05], [0.0, 0.0]], "velocity": 0.1}],
    "outlets": [{"name": "out", "points": [[0.1, 0.0], [0.1, 0.1]], "buffer": 4.0,
                 "level": 0.05}],
    "time": {"end": 0.12, "dt_max": 1.0e-3},
    "output": {"interval": 0.03, "progress": 0},
    # its own options prefix: an earlier test's ppe_ options stay in the database
    "solver": {"prefix": "open_", "options": {"ksp_rtol": 1.0e-12}},
    "parallel": {"axis": 1},
    # the gauges gather the band from every rank (the cuts are horizontal: every rank
    # holds part of the column)
    "monitors": [{"name": "h", "type": "elevation", "at": 0.05},
                 {"name": "h_piezo", "type": "elevation", "at": 0.05, "method": "piezometric"}],
}


def stepped(comm):
    case = from_dict(copy.deepcopy(SHORT_CHANNEL))
    dist = Distributor(comm, axis=case.parallel.axis)
    st = Stepper(case, dist, initial_particles(case, dist))
    for _ in range(STEPS):
        st.step()
    p = st.parts
    gauges = monitor_values(case, p, None, st.c.n0, dist)
    got = comm.gather((p.gid, p.x, p.kind), root=0)
    inlet = next(o for o in st.boundaries.objects if type(o).__name__ == "Inlet")
    if comm.rank != 0:
        return None
    gid = np.concatenate([g for g, _, _ in got])
    o = np.argsort(gid)
    return (gid[o], np.concatenate([x for _, x, _ in got])[o],
            np.concatenate([k for _, _, k in got])[o], st.ids.next_id,
            st.boundaries.state(), inlet.travel.copy(), gauges)


def test_inflow_and_outflow_on_any_number_of_ranks(comm):
    mine = stepped(comm)
    ok, msg = True, ""
    if comm.rank == 0:
        ref = stepped(MPI.COMM_SELF)
        gid, x, kind, next_id, state, travel, gauges = mine
        made = state["inlet in"]["created"]
        if made != 20 or state["inlet in"]["converted"] != 20:
            ok, msg = False, f"expected 20 particles made and turned fluid, got {state}"
        elif state != ref[4] or next_id != ref[3]:
            ok, msg = False, f"state {state}, next id {next_id}; one rank: {ref[4]}, {ref[3]}"
        elif not np.array_equal(gid, ref[0]):
            ok, msg = False, (f"ids differ from the one-rank run: {len(gid)} against "
                              f"{len(ref[0])}, {len(np.setxor1d(gid, ref[0]))} not shared")
        elif not np.array_equal(kind, ref[2]):
            ok, msg = False, "kinds differ from the one-rank run"
        elif state["outlet out"]["removed"] == 0:
            ok, msg = False, "the outlet removed nothing"
        elif not (np.all(np.isfinite(gauges)) and np.allclose(gauges, ref[6], rtol=1e-9)
                  and abs(gauges[1] - 0.05) < 0.01):
            ok, msg = False, f"gauges {gauges} against one rank's {ref[6]} (level 0.05 m)"
        else:
            dx = np.abs(x - ref[1]).max()
            print(f"\n{comm.size} rank(s): {made} made, {state['outlet out']['removed']} "
                  f"removed, max |dx| against one rank {dx:.2e} m")
            ok, msg = dx < 1e-8, f"positions differ from the one-rank run by {dx:.3g} m"
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg


# (ramp, stop, wall pressure): the impulsive start stopped at 0.06 s; a 0.05 s ramp stopped
# at 0.03 s, within it (the row it makes comes after the restart, at 0.075 s); the same with
# the wall pressure that carries each particle's acceleration in the frames
@pytest.mark.parametrize("ramp,stop,wall_pressure", [(0.0, 0.06, None), (0.05, 0.03, None),
                                                     (0.05, 0.03, "dynamic")])
def test_a_restart_continues_the_inflow_on_any_number_of_ranks(comm, shared_tmp, ramp, stop,
                                                               wall_pressure):
    def run(out, end, restart=False):
        raw = copy.deepcopy(SHORT_CHANNEL)
        raw["time"]["end"] = end
        raw["inlets"][0]["ramp"] = ramp
        if wall_pressure:
            raw["scheme"] = {"wall_pressure": wall_pressure}
        case = from_dict(raw)
        r = Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True,
                restart=restart)
        r.run()
        return r

    a, b = (shared_tmp / f"{what}{ramp}{wall_pressure}" for what in ("stopped", "straight"))
    run(a, stop)
    ra = run(a, 0.12, restart=True)
    rb = run(b, 0.12)
    ok, msg = True, ""
    if comm.rank == 0:
        fa, fb = read_frames(a / "state.h5"), read_frames(b / "state.h5")
        la, lb = fa[-1], fb[-1]
        oa, ob = np.argsort(la["id"]), np.argsort(lb["id"])
        if [f["time"] for f in fa] != [f["time"] for f in fb]:
            ok, msg = False, "frame times differ"
        elif not np.array_equal(la["id"][oa], lb["id"][ob]):
            ok, msg = False, (f"ids differ: {len(la['id'])} against {len(lb['id'])} particles")
        elif not np.array_equal(la["kind"][oa], lb["kind"][ob]):
            ok, msg = False, "kinds differ"
        elif la["boundaries"] != lb["boundaries"]:
            ok, msg = False, f"boundary state {la['boundaries']} against {lb['boundaries']}"
        elif wall_pressure and not (
                np.abs(la["acceleration"][oa]).max() > 1.0
                and np.allclose(la["acceleration"][oa], lb["acceleration"][ob], rtol=0,
                                atol=1e-3)):
            ok, msg = False, "the accelerations differ from the run that never stopped"
        else:
            dx = np.abs(la["position"][oa] - lb["position"][ob]).max()
            ok, msg = dx < 1e-8, f"positions differ by {dx:.3g} m"
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg
    assert ra.summary()["inlets"] == rb.summary()["inlets"]
    assert rb.summary()["inlets"]["in"]["created"] == (20 if ramp == 0 else 10)
    assert ra.summary()["outlets"] == rb.summary()["outlets"]
