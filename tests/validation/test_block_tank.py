"""Validation: a block standing on the floor of the still tank (cases/block_tank.yaml: the
0.6 m tank, water 0.3 m deep, a closed block 0.1 x 0.1 m on the middle of the floor, the
improved scheme, l0 = 10 mm, 2 s) on the ranks the test has (1, or 2 under mpirun -n 2;
skipped at 3).

Where the block meets the floor the two walls are one solid (pmps.boundaries.solids):
before, the block's base row and the floor's row under it were buried, P = 0, and the
wall particles beside them read 20-59 % low.  At t = 2 s every wall particle of the block
and the floor reads rho g (depth) within 2 % (depth from the frame's water level,
pmps.analysis.water_level), the concave corners' particles too (the tank's two and the
block's two feet: they stand for no stretch of surface, and with scheme.wall_pressure
corners, the improved default, their PPE rows ask for hydrostatics; with ppe they read
2.6-2.8 % low).  The force monitors against hydrostatics, their means
over t in [0.5, 2] s: the left wall rho g H^2 / 2 and its moment rho g H^3 / 6 about its
foot within 1 %, the block's downward load rho g (H - 0.1) 0.1 within 2 % and no net
sideways load (under 1 % of it); no fluid particle behind a wall row at any step."""
import json

import numpy as np
import pytest

from pmps.analysis import read_probes, water_level
from pmps.case import load
from pmps.io.hdf5 import read_frames
from pmps.parallel import Distributor
from pmps.particles import is_wall_row
from pmps.run import Run

from helpers import ROOT

pytestmark = [pytest.mark.mpi, pytest.mark.validation]
RHO_G = 1000.0 * 9.81
H = 0.3
CORNERS = [(-0.005, -0.005), (0.605, -0.005), (0.255, -0.005), (0.345, -0.005)]


@pytest.fixture(scope="module")
def block_run(comm, tmp_path_factory):
    if comm.size > 2:
        pytest.skip("runs on 1 and 2 ranks")
    case = load(ROOT / "cases" / "block_tank.yaml", ["output.progress=0"])
    out = comm.bcast(str(tmp_path_factory.mktemp("block_tank")) if comm.rank == 0 else None)
    Run(case, out, Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    res = None
    if comm.rank == 0:
        frame = read_frames(out + "/state.h5")[-1]
        x, p = frame["position"], frame["pressure"]
        level = water_level(frame, case.l0)
        # the floor's row (under the water, between the side walls) and the block's
        floor = (x[:, 1] < 0) & (x[:, 0] > -0.01) & (x[:, 0] < 0.61)
        block = (x[:, 0] > 0.25) & (x[:, 0] < 0.35) & (x[:, 1] > 0) & (x[:, 1] < 0.1)
        w = is_wall_row(frame["kind"]) & (floor | block)
        corner = np.zeros(len(x), bool)
        for c in CORNERS:
            corner |= np.linalg.norm(x - c, axis=1) < 1e-6
        rel = p / (RHO_G * (level - x[:, 1])) - 1.0
        pr = read_probes(out)
        m = pr["time"] >= 0.5 - 1e-9
        summary = json.loads(open(out + "/summary.json").read())
        res = dict(time=frame["time"], level=level, count=int(w.sum()),
                   penetration=summary["wall_penetration"]["max_count"],
                   corners=int((w & corner).sum()),
                   loads={k: float(pr[k][m].mean()) for k in
                          ("left_Fx", "left_M0", "block_Fx", "block_Fy")})
        for name, sel in (("surface", w & ~corner), ("corner", w & corner)):
            j = np.flatnonzero(sel)[np.argmax(np.abs(rel[sel]))]
            res[name] = dict(worst=float(abs(rel[j])), at=x[j].tolist(),
                             depth=float(level - x[j, 1]), zero=int((p[sel] == 0).sum()))
        print(f"\nblock tank, 10 mm, {comm.size} rank(s), t = {res['time']:.3f} s, level "
              f"{level:.4f} m: {res['count']} wall particles of block and floor; worst "
              f"|P/rho g depth - 1| {res['surface']['worst']:.4f} at {res['surface']['at']}"
              f"; concave corners ({res['corners']}) {res['corner']['worst']:.4f} at "
              f"{res['corner']['at']}; loads over [0.5, 2] s {res['loads']}")
    return comm.bcast(res, root=0)


def test_block_and_floor_wall_particles_read_hydrostatic(block_run):
    r = block_run
    assert r["time"] == pytest.approx(2.0)
    assert r["corners"] == 4, r
    assert r["surface"]["zero"] == 0 and r["corner"]["zero"] == 0, r
    assert r["surface"]["worst"] < 0.02, r
    assert r["penetration"] == 0, r


def test_concave_corner_wall_particles_read_hydrostatic(block_run):
    assert block_run["corner"]["worst"] < 0.02, block_run


def test_wall_loads_are_hydrostatic(block_run):
    f = block_run["loads"]
    assert f["left_Fx"] == pytest.approx(-RHO_G * H ** 2 / 2, rel=0.01)
    assert f["left_M0"] == pytest.approx(RHO_G * H ** 3 / 6, rel=0.01)
    top = RHO_G * (H - 0.1) * 0.1
    assert f["block_Fy"] == pytest.approx(-top, rel=0.02)
    assert abs(f["block_Fx"]) < 0.01 * top
