"""scheme.wall_surface: which active single-layer wall particles are Dirichlet (P = 0).

On the perfect lattice of a still tank the wall particle in a bottom corner has
n*/n0 just below 0.5 (fluid in one quadrant only), so eq. 29 with beta_wall = 0.5 makes
it a P = 0 particle at the bottom of the water column; near_surface keeps it in the PPE
because no free-surface particle is within re_n of it.
"""
import pytest

from pmps.case import from_dict
from pmps.particles import FLUID
from pmps.run import Run

from helpers import small_tank


def _first_step(tmp_path, rule):
    case = from_dict(small_tank(l0=0.01, width=0.2, depth=0.1, end=0.001, preset="improved",
                                wall_surface=rule))
    run = Run(case, str(tmp_path / rule), quiet=True)
    run.stepper.step()
    return run.stepper.parts


@pytest.mark.parametrize("rule", ["density", "near_surface"])
def test_corner_wall_particle(tmp_path, rule):
    p = _first_step(tmp_path, rule)
    wall = p.kind != FLUID
    corner = wall & (p.x[:, 1] < 0) & ((p.x[:, 0] < 0) | (p.x[:, 0] > 0.2))
    assert corner.sum() == 2
    # dry side-wall particles well above the water stay P = 0 (inactive) either way
    dry = wall & (p.x[:, 1] > 0.13)
    assert dry.any() and p.surface[dry].all()
    # covered floor particles are in the PPE either way
    floor = wall & (p.x[:, 1] < 0) & (p.x[:, 0] > 0.05) & (p.x[:, 0] < 0.15)
    assert not p.surface[floor].any()
    if rule == "density":
        assert p.surface[corner].all()
    else:
        assert not p.surface[corner].any() and (p.p[corner] > 0).all()
