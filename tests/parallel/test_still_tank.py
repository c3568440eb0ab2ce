"""The fast suite's physics check, on 2 ranks: the still tank of cases/hydrostatic.yaml
(the improved scheme, l0 = 10 mm) to t = 1 s meets the paper's targets over [0.5, 1] s:
probe A's mean within 1 % of rho g H, its standard deviation under 2 %, the field's RMS
deviation from rho g (H - y) under 3 %, no fluid particle in a wall, none lost.  The 2 s
runs of both presets on 1 and 2 ranks are in tests/validation (launch/test --all)."""
import json

import pytest

from pmps.analysis import hydrostatic_figures
from pmps.case import load
from pmps.parallel import Distributor
from pmps.run import Run

from helpers import ROOT

pytestmark = pytest.mark.mpi


def test_still_tank_on_two_ranks(comm, shared_tmp):
    if comm.size != 2:
        pytest.skip("the fast suite's physics check runs on 2 ranks")
    case = load(ROOT / "cases" / "hydrostatic.yaml", ["time.end=1.0", "output.progress=0"])
    out = shared_tmp / "tank"
    Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    res = None
    if comm.rank == 0:
        (block,) = case.fluid
        f = hydrostatic_figures(out, depth=block.upper[-1] - block.lower[-1],
                                probe=case.probes[0].name, window=(0.5, case.time.end),
                                rho=case.physics.density, g=-case.physics.gravity[-1])
        s = json.loads((out / "summary.json").read_text())
        res = dict(f, penetration=s["wall_penetration"]["max_count"],
                   kept=s["particles_final"] == s["particles_initial"])
        print(f"\nstill tank, 10 mm, 2 ranks, t in [0.5, 1] s: probe mean {f['probe_mean']:.4f}"
              f" std {f['probe_std']:.4f} field RMS {f['field_rms']:.4f} rho g H")
    res = comm.bcast(res, root=0)
    assert abs(res["probe_mean"] - 1) < 0.01, res
    assert res["probe_std"] < 0.02 and res["field_rms"] < 0.03, res
    assert res["penetration"] == 0 and res["kept"], res
