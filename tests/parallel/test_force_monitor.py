"""The force monitors (wall loads) under MPI: cases/block_tank.yaml for 5 steps on the
ranks the test has; the loads written to probes.csv at the last step equal those one rank
computes from the last frame's pressures (pmps.monitors.force with a serial distributor),
whichever ranks own the wall particles; so do probes with a sensor face."""
import numpy as np
import pytest

from pmps import geometry
from pmps.analysis import read_probes
from pmps.case import load
from pmps.io.hdf5 import read_frames
from pmps.monitors import face_sums, monitor_values
from pmps.parallel import Distributor
from pmps.particles import Particles
from pmps.run import Run

from helpers import ROOT, SerialDist

pytestmark = pytest.mark.mpi



def test_force_monitors_match_a_serial_sum(comm, shared_tmp):
    # with sensor faces too: on the left wall, the floor, and across the block's top (the
    # slabs of 2 ranks meet near x = 0.3)
    faces = ("probes=[{name: floor, position: [0.125, 0.0]}, "
             "{name: left, position: [0.0, 0.15], face: 0.1}, "
             "{name: floor_face, position: [0.18, 0.0], face: 0.12}, "
             "{name: top_face, position: [0.3, 0.1], face: 0.1}]")
    case = load(ROOT / "cases" / "block_tank.yaml",
                ["output.progress=0", "time.end=0.005", "output.interval=0.005", faces])
    out = shared_tmp / "block"
    Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    if comm.rank != 0:
        return
    frame = read_frames(out / "state.h5")[-1]
    x, kind, wall = geometry.generate(case)[:3]
    p = np.zeros(len(x))
    ids = frame["id"]
    init = ids < len(x)
    p[ids[init]] = frame["pressure"][init]      # initial particles: id = generated row
    parts = Particles(x, np.zeros_like(x), p, kind, np.arange(len(x)), wall=wall)
    serial = monitor_values(case, parts, None, 1.0, SerialDist())
    pr = read_probes(out)
    assert pr["time"][-1] == pytest.approx(frame["time"])
    names = [m.name for m in case.monitors]
    for name, v in zip(names, serial):
        assert pr[name][-1] == pytest.approx(v, rel=1e-6, abs=1e-6), name
    assert pr["left_Fx"][-1] < -100.0              # the loads are there (P > 0 under water)
    for k, probe in enumerate(case.probes):
        if probe.face is not None:
            want = np.divide(*face_sums(case, k, parts, SerialDist()))
            assert pr[probe.name][-1] == pytest.approx(want, rel=1e-6), probe.name
            assert pr[probe.name][-1] > 500.0, probe.name      # under 0.2-0.3 m of water
