"""The hydrostatic tank of cases/hydrostatic.yaml (original scheme), on 1 and 2 ranks.

Target (issue 2): probe A's mean over t in [0.5, 2] s within 5 % of rho g H.  The
fluctuation (std over the window) and the RMS deviation of every fluid particle from
rho g (H - y) at t = 2 s are printed: they are the original scheme's figures that the
improved scheme has to beat.
"""
import pytest

from pmps.analysis import hydrostatic_figures
from pmps.case import load
from pmps.parallel import Distributor
from pmps.run import Run

from helpers import ROOT

pytestmark = [pytest.mark.mpi, pytest.mark.slow]


def test_hydrostatic_original_scheme(comm, shared_tmp):
    if comm.size > 2:
        pytest.skip("the 2 s still tank is checked on 1 and 2 ranks")
    case = load(ROOT / "cases" / "hydrostatic.yaml", ["output.progress=0", "scheme.preset=original"])
    out = shared_tmp / "hydrostatic"
    Run(case, str(out), Distributor(comm, axis=case.parallel.axis), quiet=True).run()
    ok, msg = True, ""
    if comm.rank == 0:
        f = hydrostatic_figures(out, depth=0.3)
        msg = (f"hydrostatic, original scheme, l0 = {case.l0} m, {comm.size} rank(s): probe A mean "
               f"{f['probe_mean']:.4f} rho g H, std {f['probe_std']:.4f}, field RMS at t = "
               f"{f['field_time']:.2f} s {f['field_rms']:.4f} rho g H, max fluid speed "
               f"{f['max_fluid_speed']:.3f} m/s ({f['samples']} probe samples)")
        print("\n" + msg)
        ok = abs(f["probe_mean"] - 1.0) < 0.05
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg
