"""The still tank must not boil as the time step shrinks (docs/schemes.md, "The pull and
the time step"): with a pull of fixed weight per step its stiffness grows as 1/dt^2."""
import numpy as np
import pytest

from pmps.case.load import from_dict
from pmps.initial import initial_particles
from pmps.integrator import Stepper
from pmps.parallel import Distributor

from helpers import small_tank


def kinetic_energy_after(comm, end, **scheme):
    """Fluid kinetic energy [J/m] of a 0.6 x 0.3 m still tank at l0 = 20 mm, dt = 0.25 ms."""
    case = small_tank(l0=0.02, width=0.6, depth=0.3, end=end, preset="improved", **scheme)
    case["time"]["dt_max"] = 2.5e-4
    case = from_dict(case)
    dist = Distributor(comm, axis=0)
    st = Stepper(case, dist, initial_particles(case, dist))
    while st.t < end - 1e-9:
        st.step(until=(end,))
    p = st.parts
    return 0.5 * 1000.0 * 0.02 ** 2 * (p.u[p.fluid] ** 2).sum()


@pytest.mark.timeout(120)
def test_a_pull_of_fixed_stiffness_keeps_a_finely_stepped_tank_still(comm):
    """At dt = 0.25 ms to 0.5 s: gamma_step 1 ms (the pull of the 1 ms step) keeps the
    kinetic energy at the 1 ms step's level (measured 0.2 J/m); gamma per step (16 times
    as stiff) lets it reach 5.8 J/m (an RMS speed of 0.25 m/s)."""
    fixed = kinetic_energy_after(comm, 0.5, gamma_step=1.0e-3)
    assert fixed < 0.6, fixed
    assert np.isfinite(fixed)
