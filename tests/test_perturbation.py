"""Perturbed initial lattices (particles.jitter) and the kinetic-energy monitor."""
import numpy as np
import pytest

from pmps import geometry
from pmps.case import CaseError, from_dict
from pmps.monitors import monitor_values
from pmps.particles import FLUID, Particles

from helpers import small_tank


class Serial:
    def max(self, v):
        return float(v)

    def sum(self, v):
        return v


def test_jitter_is_bounded_reproducible_and_fluid_only():
    base = geometry.generate(from_dict(small_tank()))
    raw = small_tank()
    raw["particles"]["jitter"] = 0.2
    a = geometry.generate(from_dict(raw))
    b = geometry.generate(from_dict(raw))
    raw["particles"]["seed"] = 1
    c = geometry.generate(from_dict(raw))
    fl = base[1] == FLUID
    d = a[0] - base[0]
    assert np.abs(d[fl]).max() <= 0.2 * 0.01 + 1e-15
    assert np.abs(d[fl]).max() > 0.15 * 0.01          # it really moves them
    assert np.array_equal(d[~fl], np.zeros_like(d[~fl]))  # walls and dummies stay put
    assert np.array_equal(a[0], b[0])                  # same seed, same lattice
    assert not np.array_equal(a[0], c[0])              # another seed, another lattice


def test_jitter_of_half_l0_or_more_is_a_case_error():
    raw = small_tank()
    raw["particles"]["jitter"] = 0.5
    with pytest.raises(CaseError, match=r"^particles.jitter"):
        from_dict(raw)


def test_kinetic_energy_monitor():
    raw = small_tank()
    raw["monitors"] = [{"name": "ke", "type": "kinetic_energy"}]
    case = from_dict(raw)
    u = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, 4.0]])
    parts = Particles(np.zeros((3, 2)), u, np.zeros(3), np.array([0, 0, 1], np.int8),
                      np.arange(3))
    (ke,) = monitor_values(case, parts, np.ones(3), 1.0, Serial())
    # 0.5 rho l0^2 (1 + 4); the wall particle's velocity does not count
    assert ke == pytest.approx(0.5 * 1000 * 0.01 ** 2 * 5.0, rel=1e-12)
