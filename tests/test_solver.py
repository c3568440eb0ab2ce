"""The PPE solver: BoomerAMG iterations stay nearly flat as l0 halves; failures are errors."""
import numpy as np
import pytest

from pmps.case import from_dict
from pmps.integrator import Stepper
from pmps.parallel import Distributor
from pmps.ppe import PressureSolver, SolverError
from pmps.run import initial_particles

from helpers import small_tank


def _stepper(raw, comm):
    case = from_dict(raw)
    dist = Distributor(comm, axis=case.parallel.axis)
    return Stepper(case, dist, PressureSolver(comm, case.solver.prefix, case.solver.options),
                   initial_particles(case, dist))


def test_amg_iterations_nearly_flat_when_l0_halves(comm):
    its = {}
    for l0 in (0.01, 0.005, 0.0025):
        raw = small_tank(l0=l0, width=0.6, depth=0.3)
        raw["solver"] = {"prefix": "amg_"}
        st = _stepper(raw, comm)
        for _ in range(5):
            st.step()
        its[l0] = st.ppe_iterations
    print("\nCG + BoomerAMG iterations per step (steps 1-5), hydrostatic tank 0.6 x 0.3 m:")
    for l0, v in its.items():
        print(f"  l0 = {l0} m: {v}")
    coarse, fine = np.mean(its[0.01][1:]), np.mean(its[0.0025][1:])
    # 16 times the unknowns: multigrid should need at most a few more iterations
    assert fine <= coarse + 4, f"iterations grew from {coarse:.1f} to {fine:.1f}"


def test_solver_failure_is_an_error_with_its_reason(comm):
    raw = small_tank()
    raw["solver"] = {"prefix": "fail_", "options": {"ksp_max_it": 1, "ksp_rtol": 1e-14,
                                                     "pc_type": "none"}}
    st = _stepper(raw, comm)
    with pytest.raises(SolverError, match="DIVERGED_MAX_IT"):
        for _ in range(3):
            st.step()
