"""Everything that talks MPI: decomposition, migration, halo exchange, reductions, ids.

Physics and I/O modules never import mpi4py; they are handed a :class:`Distributor`
(which owns the communicator) or a :class:`Halo` built by it.
"""
from .distributor import Distributor, Halo, Periodicity
from .ids import GlobalIds

__all__ = ["Distributor", "Halo", "Periodicity", "GlobalIds"]
