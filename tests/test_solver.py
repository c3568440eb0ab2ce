"""The PPE solver: BoomerAMG iterations stay nearly flat as l0 halves; failures are errors."""
import numpy as np
import pytest

from pmps.case import from_dict
from pmps.integrator import Stepper
from pmps.parallel import Distributor
from pmps.ppe import PressureSolver, SolverError
from pmps.initial import initial_particles

from helpers import small_tank


def _stepper(raw, comm):
    case = from_dict(raw)
    dist = Distributor(comm, axis=case.parallel.axis)
    return Stepper(case, dist, initial_particles(case, dist))


def test_amg_iterations_nearly_flat_when_l0_halves(comm):
    its = {}
    for l0 in (0.01, 0.005, 0.0025):
        raw = small_tank(l0=l0, width=0.6, depth=0.3)
        raw["solver"] = {"prefix": "amg_", "options": {"pc_type": "hypre"}}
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


def test_petsc_error_in_setup_is_a_solver_error(comm):
    # a PETSc error raised while setting up the preconditioner (here: no such
    # factorisation package) becomes one SolverError, not a traceback through PETSc
    raw = small_tank()
    raw["solver"] = {"prefix": "bad_", "options": {"pc_type": "lu",
                                                    "pc_factor_mat_solver_type": "nosuchpackage"}}
    st = _stepper(raw, comm)
    with pytest.raises(SolverError, match="failed in PETSc"):
        st.step()


@pytest.mark.parametrize("width, want", [(0.2, "bjacobi"), (1.2, "hypre")])
def test_default_preconditioner_follows_the_size(comm, width, want):
    # without a pc_type: block Jacobi/ICC below SMALL_SYSTEM rows, BoomerAMG from there
    from pmps.ppe import SMALL_SYSTEM
    raw = small_tank(l0=0.005, width=width, depth=0.3)
    raw["solver"] = {"prefix": f"auto{want}_", "reuse_preconditioner": 2}
    st = _stepper(raw, comm)
    st.step()
    rows = st.dist.sum(int((st.parts.kind != 2).sum()))
    assert (rows < SMALL_SYSTEM) == (want == "bjacobi"), rows
    assert st.pressure.solver.ksp.getPC().getType() == want


def test_reused_preconditioner_gives_the_same_pressure(comm):
    # reusing the preconditioner changes the iterations, not the converged solution
    runs = {}
    for k in (1, 4):
        raw = small_tank(l0=0.01)
        raw["solver"] = {"prefix": f"reuse{k}_", "reuse_preconditioner": k,
                         "options": {"pc_type": "hypre", "ksp_rtol": 1e-12}}
        st = _stepper(raw, comm)
        for _ in range(6):
            st.step()
        runs[k] = (st.parts.gid.copy(), st.parts.p.copy(), st.pressure.solver.setups)
    assert runs[1][2] == 6 and runs[4][2] == 2
    assert (runs[1][0] == runs[4][0]).all()
    scale = np.abs(runs[1][1]).max()
    assert np.abs(runs[1][1] - runs[4][1]).max() < 1e-6 * scale


def test_several_right_hand_sides_share_one_setup(comm):
    # solve(rhs (n, k)) is k solves with one matrix and one preconditioner: the same answers
    # as k separate solves (the balanced gradient's two components use it)
    if comm.size > 1:
        pytest.skip("a one-rank matrix")
    n = 50
    ptr, cols, vals = [0], [], []
    for i in range(n):                      # 1D Laplacian + identity, SPD
        for j, v in ((i - 1, -1.0), (i, 3.0), (i + 1, -1.0)):
            if 0 <= j < n:
                cols.append(j)
                vals.append(v)
        ptr.append(len(cols))
    ptr, cols, vals = np.array(ptr), np.array(cols), np.array(vals)
    rhs = np.random.default_rng(3).normal(size=(n, 2))
    solver = PressureSolver(comm, "multi_", {"ksp_rtol": 1e-12})
    both, its = solver.solve(n, ptr, cols, vals, rhs)
    assert both.shape == (n, 2) and solver.setups == 1 and its > 0
    for k in range(2):
        one, _ = solver.solve(n, ptr, cols, vals, rhs[:, k])
        np.testing.assert_allclose(both[:, k], one, rtol=1e-10, atol=1e-12)
    assert solver.setups == 3
