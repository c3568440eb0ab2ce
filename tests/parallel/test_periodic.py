"""Periodic axes on several ranks: the same particles as on one rank, whether the slabs
cut along the periodic axis (migration and ghosts across the faces between the first
and the last rank) or across it (images of a rank's own particles), and with a PPE that
has no P = 0 row (solved up to a constant); and the verification cases' divergence source,
corrected divergence, consistent gradient and asymmetry surface rule (the Taylor-Green
vortex, the elliptical drop).  Compared by global id with rank 0's run on MPI.COMM_SELF,
as tests/parallel/test_invariance.py does."""
import numpy as np
import pytest
from mpi4py import MPI

from pmps.case import from_dict, load
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.parallel import Distributor

from helpers import ROOT

pytestmark = pytest.mark.mpi
STEPS = 20


@pytest.fixture(scope="module", autouse=True)
def several_ranks(comm):
    if comm.size == 1:
        pytest.skip("compares a run on several ranks with one rank")


def stream(axis):
    """A jittered lattice streaming obliquely through a box periodic in both axes: every
    particle crosses a face and a cut within the run; no free surface."""
    return from_dict({
        "name": "stream", "domain": {"lower": [0.0, 0.0], "upper": [1.2, 1.2],
                                     "periodic": [True, True]},
        "particles": {"l0": 0.1, "jitter": 0.1, "seed": 3},
        "fluid": [{"lower": [0.0, 0.0], "upper": [1.2, 1.2], "velocity": [3.0, 1.5]}],
        "physics": {"viscosity": 1e-3, "gravity": [0.0, 0.0]},
        "scheme": {"surface_rule": "none"},
        "time": {"end": 1.0, "courant": 0.5},
        "solver": {"prefix": "per_", "options": {"ksp_rtol": 1e-12}},
        "parallel": {"axis": axis, "rebalance_every": 7},
        "output": {"progress": 0}})


def couette(axis):
    return load(ROOT / "cases" / "verify" / "couette.yaml",
                ["particles.l0=1e-4", f"parallel.axis={axis}", "parallel.rebalance_every=7",
                 "solver.prefix=per_", "solver.options={ksp_rtol: 1.0e-12}"])


def shipped(name, l0):
    def make(axis):
        return load(ROOT / "cases" / "verify" / f"{name}.yaml",
                    [f"particles.l0={l0}", f"parallel.axis={axis}", "parallel.rebalance_every=7",
                     "solver.prefix=per_", "solver.options={ksp_rtol: 1.0e-12}",
                     "output.progress=0"])
    return make


# pressure scales: rho u^2 of the stream, the viscous stress rho nu V0 / l0 of the Couette
# flow (whose pressure is only round-off), rho U^2 of the vortex, rho A0^2 R^2 of the drop
CASES = {"stream": (stream, 1000 * 3.0 ** 2), "couette": (couette, 1000 * 1e-6 * 1.25e-5 / 1e-4),
         "vortex": (shipped("taylor_green", 0.1), 1000 * 1.0 ** 2),
         "drop": (shipped("elliptical_drop", 0.1), 1000 * 100.0 ** 2)}


def gathered(st, comm):
    p = st.parts
    parts = comm.gather((p.gid, p.x, p.u, p.p), root=0)
    if comm.rank != 0:
        return None
    gid = np.concatenate([a[0] for a in parts])
    o = np.argsort(gid)
    return [gid[o]] + [np.concatenate([a[k] for a in parts])[o] for k in (1, 2, 3)]


def run(case, comm):
    dist = Distributor(comm, axis=case.parallel.axis)
    st = Stepper(case, dist, initial_particles(case, dist))
    for _ in range(STEPS):
        st.step()
    return st


@pytest.mark.parametrize("which, axis", [("stream", 0), ("stream", 1), ("couette", 0),
                                         ("couette", 1), ("vortex", 0), ("drop", 0),
                                         ("drop", 1)])
def test_periodic_rank_invariance(which, axis, comm):
    make, scale = CASES[which]
    case = make(axis)
    st = run(case, comm)
    mine = gathered(st, comm)
    ok, msg = True, ""
    if comm.rank == 0:
        ref = gathered(run(case, MPI.COMM_SELF), MPI.COMM_SELF)
        if not np.array_equal(mine[0], ref[0]):
            ok, msg = False, f"particle ids differ: {len(mine[0])} vs {len(ref[0])} on one rank"
        else:
            lo, hi = np.array(case.domain.lower), np.array(case.domain.upper)
            inside = bool(((mine[1] >= lo) & (mine[1] <= hi)).all())
            # positions across a face compare modulo the box
            L = hi - lo
            dx = np.abs(mine[1] - ref[1])
            dx = np.minimum(dx, np.abs(dx - L)).max()
            du = np.abs(mine[2] - ref[2]).max() / np.abs(ref[2]).max()
            dp = np.abs(mine[3] - ref[3]).max() / scale
            print(f"\n{which}, slabs along axis {axis}, {comm.size} ranks vs 1 after {STEPS} "
                  f"steps: max |dx| = {dx:.1e} m, |du| = {du:.1e}, |dp| = {dp:.1e} (relative; "
                  f"max |p| {np.abs(ref[3]).max() / scale:.2g})")
            ok = inside and dx < 1e-9 and du < 1e-7 and dp < 1e-6
            msg = (f"inside the box: {inside}; max |dx| = {dx:.3g} m (1e-9), du = {du:.3g} "
                   f"(1e-7), dp = {dp:.3g} (1e-6)")
    ok, msg = comm.bcast((ok, msg), root=0)
    assert ok, msg
