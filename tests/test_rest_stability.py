"""benchmarks.rest_stability's step map and Jacobian: exact on a particle in free fall."""
import numpy as np

from benchmarks.rest_stability import StepMap, jacobian, modes
from pmps.case import from_dict
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.parallel import Distributor

from helpers import small_tank


def test_the_jacobian_of_a_falling_particle_is_the_free_flight_map(comm):
    raw = small_tank(preset="improved")
    raw["fluid"] = [{"lower": [0.1, 0.25], "upper": [0.11, 0.26]}]    # one particle, alone
    raw["time"]["courant"] = 1000.0
    case = from_dict(raw)
    dist = Distributor(comm, axis=case.parallel.axis)
    s = Stepper(case, dist, initial_particles(case, dist))
    step = StepMap(s, 1.0e-3)
    x0 = s.parts.x[step.fluid].copy()
    assert x0.shape == (1, 2)
    x1, u1, _ = step(x0, np.zeros_like(x0))
    assert np.allclose(u1, [[0.0, -9.81e-3]]) and np.allclose(x1 - x0, [[0.0, -9.81e-6]])
    J, flips = jacobian(step, x0, np.zeros_like(x0))
    # x' = x + (dt u) + dt^2 g, (dt u)' = (dt u) + dt^2 g in the scaled variables
    exact = np.block([[np.eye(2), np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
    assert flips == 0
    assert np.allclose(J, exact, atol=1e-6)
    m = modes(J, x0, case.l0, 2)
    assert all(abs(abs(q["lam"]) - 1.0) < 1e-6 for q in m)
