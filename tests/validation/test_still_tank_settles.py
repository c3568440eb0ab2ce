"""Validation: the still tank comes to rest (cases/hydrostatic.yaml as shipped: the
still_water preset, 2000 settling steps) at l0 = 20 mm over 10 s, on the ranks the test has
(1, or 2 under mpirun -n 2; skipped at 3): the fluid's RMS speed is under 5 mm/s in every
frame from t = 5 s on and lower at 10 s than at 5 s.  With the improved preset the same tank
moves at 38-47 mm/s over [5, 10] s; the 10 and 5 mm figures are in docs/validation.md
("Still tank")."""
import pytest

from pmps.analysis import fluid_motion
from pmps.case import load
from pmps.parallel import Distributor
from pmps.run import Run

from helpers import ROOT

pytestmark = [pytest.mark.mpi, pytest.mark.validation]


def test_still_tank_settles_over_ten_seconds(comm, shared_tmp):
    if comm.size > 2:
        pytest.skip("runs on 1 and 2 ranks")
    l0 = 0.02
    case = load(ROOT / "cases" / "hydrostatic.yaml",
                [f"particles.l0={l0}", "time.end=10", "output.interval=0.5",
                 "output.progress=0"])
    out = shared_tmp / "tank20_10s"
    Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    res = None
    if comm.rank == 0:
        m = fluid_motion(out, l0)
        late = m["time"] >= 5.0 - 1e-9
        res = dict(rms=[round(v * 1e3, 2) for v in m["rms_speed"][late]])
        print(f"\nstill tank, 20 mm, {comm.size} rank(s): RMS speed [mm/s] at t = 5, 5.5, "
              f"..., 10 s: {res['rms']}")
    res = comm.bcast(res, root=0)
    assert len(res["rms"]) == 11, res
    assert max(res["rms"]) < 5.0, res
    assert res["rms"][-1] < res["rms"][0], res
