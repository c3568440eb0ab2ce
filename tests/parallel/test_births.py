"""Particles that are born and die mid-run (what inflow and outflow boundaries will do):
fresh global ids from one allocator, never reused, the same particles and states on any
number of ranks.  Toy boundaries defined here drop a particle into the tank every other
step (created on rank 0 wherever it falls) and remove the first of them later."""
import numpy as np
import pytest
from mpi4py import MPI

from pmps.case import from_dict
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.parallel import Distributor, GlobalIds
from pmps.particles import FLUID, Particles

from helpers import small_tank

pytestmark = pytest.mark.mpi
STEPS = 12


class Dropper:
    """Creates one fluid particle above the water every other step (on rank 0)."""

    def __init__(self, rank):
        self.rank, self.calls = rank, 0

    def create(self, st):
        self.calls += 1
        if self.rank != 0 or self.calls % 2:
            return None
        x = np.array([[0.03 + 0.01 * self.calls, 0.16]])
        return Particles(x, np.array([[0.0, -0.5]]), np.zeros(1), np.array([FLUID], np.int8),
                         np.zeros(1, np.int64))


class Remover:
    """Removes the particle with id ``gid`` once it exists (every rank checks its own)."""

    def __init__(self, dist, gid):
        self.dist, self.gid, self.done = dist, gid, False

    def remove(self, parts, t):
        if self.done:
            return None
        mask = parts.gid == self.gid
        if not self.dist.any(mask.any()):
            return None
        self.done = True
        return mask


def run(comm):
    case = from_dict(small_tank(width=0.2, depth=0.1))
    dist = Distributor(comm, axis=case.parallel.axis)
    parts = initial_particles(case, dist)
    n0 = int(dist.sum(parts.n))
    st = Stepper(case, dist, parts, next_id=n0,
                 boundaries_extra=[Dropper(dist.rank), Remover(dist, n0)])
    for _ in range(STEPS):
        st.step()
    p = st.parts
    got = comm.gather((p.gid, p.x, p.kind), root=0)
    if comm.rank != 0:
        return n0, st.ids.next_id, None
    gid = np.concatenate([g for g, _, _ in got])
    o = np.argsort(gid)
    return n0, st.ids.next_id, (gid[o], np.concatenate([x for _, x, _ in got])[o])


def test_born_and_removed_particles_on_any_number_of_ranks(comm):
    n0, next_id, mine = run(comm)
    ok, msg = True, ""
    if comm.rank == 0:
        _, next1, ref = run(MPI.COMM_SELF)
        gid, x = mine
        born = STEPS // 2
        want = np.concatenate([np.arange(n0), np.arange(n0 + 1, n0 + born)])
        if next_id != n0 + born or next1 != next_id:
            ok, msg = False, f"next id {next_id} (one rank: {next1}), expected {n0 + born}"
        elif not np.array_equal(gid, want):
            ok, msg = False, (f"ids: {len(gid)} particles, {len(np.unique(gid))} unique; "
                              f"expected the {n0} initial ones and {born - 1} born (one removed)")
        elif not np.array_equal(gid, ref[0]):
            ok, msg = False, "the ids differ from the one-rank run"
        else:
            dx = np.abs(x - ref[1]).max()
            print(f"\n{comm.size} rank(s): {born} born, 1 removed; max |dx| against one rank "
                  f"{dx:.2e} m")
            ok, msg = dx < 1e-9, f"positions differ from the one-rank run by {dx:.3g} m"
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg


def test_global_ids_are_unique_consecutive_and_never_reused(comm):
    dist = Distributor(comm)
    ids = GlobalIds(dist, 100)
    a = ids.allocate(comm.rank + 1)            # rank r asks for r + 1 ids
    b = ids.allocate(0 if comm.rank else 2)    # only rank 0 asks, the others take part
    every = np.concatenate(comm.allgather(np.concatenate([a, b])))
    n = comm.size * (comm.size + 1) // 2 + 2
    assert np.array_equal(np.sort(every), np.arange(100, 100 + n))
    assert ids.next_id == 100 + n
    assert len(a) == comm.rank + 1 and (len(b) == 2) == (comm.rank == 0)
