"""Test set-up shared by the serial and the MPI tests.

PETSc must be initialised (with no command-line options) before anything imports it.
Under mpirun every rank runs the same tests; ``shared_tmp`` is one directory for all.
"""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from pmps import ppe  # noqa: E402

ppe.init_petsc([])


def venv_python():
    p = ROOT / ".venv" / "bin" / "python"
    return str(p) if p.exists() else sys.executable


@pytest.fixture(scope="session")
def comm():
    from mpi4py import MPI
    return MPI.COMM_WORLD


@pytest.fixture
def shared_tmp(tmp_path, comm):
    """A temporary directory that every rank sees (rank 0's tmp_path)."""
    return Path(comm.bcast(str(tmp_path), root=0))


@pytest.fixture
def x2():
    """60 points of a jittered 2D lattice of spacing 0.01 m (the operator tests' twins)."""
    from test_operators import jittered
    return jittered((10, 6), seed=1)


@pytest.fixture
def x3():
    """64 points of a jittered 3D lattice."""
    from test_operators import jittered
    return jittered((4, 4, 4), seed=2)
