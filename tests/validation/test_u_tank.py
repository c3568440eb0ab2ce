"""Validation: still water in the U-tank (cases/u_tank.yaml: a half-circle floor of radius
0.3 m under vertical sides, one curved row of wall particles, the improved scheme, l0 =
10 mm, 2 s) on the ranks the test has (1, or 2 under mpirun -n 2; skipped at 3).

At t = 2 s every wall particle more than 10 l0 under the surface reads rho g (depth) within
2 % (depth from the frame's water level, water_level), the largest deviation of any wall
particle under water stays under 2 % of rho g H, and no fluid particle got behind the
curved row at any step (summary.json wall_penetration).  Nearer the surface the relative
figure is ruled by where the surface is taken to be (1 mm is 2 % at 5 cm depth), so
there the test bounds the deviation in rho g H instead."""
import json

import pytest

from pmps.analysis import wall_hydrostatic
from pmps.case import load
from pmps.io.hdf5 import read_frames
from pmps.parallel import Distributor
from pmps.run import Run

from helpers import ROOT

pytestmark = [pytest.mark.mpi, pytest.mark.validation]


def test_u_tank_wall_pressure_is_hydrostatic(comm, shared_tmp):
    if comm.size > 2:
        pytest.skip("runs on 1 and 2 ranks")
    case = load(ROOT / "cases" / "u_tank.yaml", ["output.progress=0"])
    out = shared_tmp / "u_tank"
    Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    res = None
    if comm.rank == 0:
        frame = read_frames(out / "state.h5")[-1]
        rho, g = case.physics.density, -case.physics.gravity[-1]
        deep = wall_hydrostatic(frame, case.l0, rho, g, min_depth=10 * case.l0)
        under = wall_hydrostatic(frame, case.l0, rho, g, min_depth=0.0)
        s = json.loads((out / "summary.json").read_text())
        res = dict(deep=deep, under=under, penetration=s["wall_penetration"]["max_count"],
                   time=frame["time"])
        print(f"\nU-tank, 10 mm, {comm.size} rank(s), t = {frame['time']:.3f} s, level "
              f"{deep['level']:.4f} m: {deep['count']} wall particles deeper than 10 l0, "
              f"worst |P/rho g depth - 1| {deep['worst']:.4f} at {deep['worst_at']}; all "
              f"{under['count']} under water: worst {under['worst']:.4f} (depth "
              f"{under['worst_depth']:.3f} m), largest |P - rho g depth| "
              f"{under['max_dev']:.4f} rho g H; penetrations {res['penetration']}")
    res = comm.bcast(res, root=0)
    assert res["time"] == pytest.approx(2.0)
    assert res["deep"]["worst"] < 0.02, res
    assert res["under"]["max_dev"] < 0.02, res
    assert res["penetration"] == 0, res
