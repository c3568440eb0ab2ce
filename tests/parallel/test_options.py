"""The PETSc option check (pmps.ppe.check_options) on several ranks: every rank sets the
solvers up on the tiny matrix together and every rank reaches the same verdict (so all
stop together, before anything is written)."""
import pytest

from pmps import ppe

pytestmark = pytest.mark.mpi


@pytest.fixture
def clean_options():
    """The test's options (prefix tst_) out of the process's options database after it."""
    yield "tst_"
    from petsc4py import PETSc
    opts = PETSc.Options()
    for name in list(opts.getAll()):
        if name.startswith("tst_"):
            opts.delValue("-" + name)


def _verdict(comm, options, given=()):
    try:
        ppe.check_options(comm, [("tst_", options, "test")], list(given),
                          [("tst_" + k, str(v), f"solver.options.{k}") for k, v in options.items()])
        return None
    except ppe.OptionError as e:
        return str(e)


def test_every_rank_names_the_same_bad_option(comm, clean_options):
    msg = _verdict(comm, {"ksp_rtol": 1e-8, "pc_type": "nonsense"})
    assert msg == ("solver.options.pc_type: -tst_pc_type nonsense: PETSc refused it "
                   "(Unable to find requested PC type nonsense)")
    assert comm.allgather(msg) == [msg] * comm.size


def test_every_rank_finds_the_same_unused_option(comm, clean_options):
    msg = _verdict(comm, {"pc_type": "jacobi", "sub_pc_type": "ilu"})
    assert msg is not None and msg.startswith("solver.options.sub_pc_type: -tst_sub_pc_type "
                                              "ilu: not an option PETSc uses")
    assert comm.allgather(msg) == [msg] * comm.size


def test_options_of_both_automatic_preconditioners_pass(comm, clean_options):
    # no pc_type: the run's size picks block Jacobi or BoomerAMG, so both sets are known
    assert _verdict(comm, {"sub_pc_type": "ilu", "pc_hypre_boomeramg_strong_threshold": 0.6,
                           "ksp_monitor": None}) is None
