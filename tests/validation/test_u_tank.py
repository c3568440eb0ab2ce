"""Validation: still water in the U-tank (cases/u_tank.yaml: a half-circle floor of radius
0.3 m under vertical sides, one curved row of wall particles, the improved scheme, l0 =
10 mm, 2 s) on the ranks the test has (1, or 2 under mpirun -n 2; skipped at 3).

Each wall particle's pressure averaged over the frames of t in [1.5, 2] s (6 frames)
against rho g times its mean depth (depth from each frame's water level, water_level):
within 2 % for every wall particle more than 0.1 m (10 l0) under the surface, and within
2 % of rho g H for every one under water; no fluid particle behind the curved row at any
step (summary.json wall_penetration).  One frame alone is noisier (the worst deep wall
particle of a frame reads 1-4 % off at 10 mm, 0.5-2 % at 5 mm: docs/validation.md), and
near the surface the relative figure is ruled by where the surface is taken to be (1 mm
is 2 % at 5 cm), which is why the test bounds the deviation in rho g H there."""
import json

import pytest

from pmps.analysis import wall_hydrostatic, wall_hydrostatic_mean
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
        frames = read_frames(out / "state.h5")
        late = [f for f in frames if f["time"] >= 1.5 - 1e-9]
        rho, g = case.physics.density, -case.physics.gravity[-1]
        deep = wall_hydrostatic_mean(late, case.l0, rho, g, min_depth=0.1)
        under = wall_hydrostatic_mean(late, case.l0, rho, g, min_depth=0.0)
        last = wall_hydrostatic(frames[-1], case.l0, rho, g, min_depth=0.1)
        s = json.loads((out / "summary.json").read_text())
        res = dict(deep=deep, under=under, penetration=s["wall_penetration"]["max_count"],
                   time=frames[-1]["time"], frames=len(late))
        print(f"\nU-tank, 10 mm, {comm.size} rank(s), mean of {len(late)} frames in [1.5, 2] s, "
              f"level {deep['level']:.4f} m: {deep['count']} wall particles deeper than "
              f"0.1 m, worst |P/rho g depth - 1| {deep['worst']:.4f} at {deep['worst_at']} "
              f"(one frame: up to {deep['worst_frame']:.4f}; at t = 2 s {last['worst']:.4f}); "
              f"all {under['count']} under water: largest |P - rho g depth| "
              f"{under['max_dev']:.4f} rho g H; penetrations {res['penetration']}")
    res = comm.bcast(res, root=0)
    assert res["time"] == pytest.approx(2.0) and res["frames"] == 6
    assert res["deep"]["worst"] < 0.02, res
    assert res["under"]["max_dev"] < 0.02, res
    assert res["penetration"] == 0, res
