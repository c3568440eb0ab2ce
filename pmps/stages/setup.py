"""What every stage is built from: the case, the constants derived from it once, the
distributor (the parallel layer) and the phase timers."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import KERNELS, lattice_constants
from .registry import get


@dataclass(frozen=True)
class Constants:
    """Derived once from the case: radii [m], lattice reference values, coefficients."""
    dim: int
    l0: float
    re_n: float
    re_lap: float
    re_max: float
    kernel: int
    n0: float
    n0_lap: float
    lam: float
    lap_coef: float    # 2d / (lambda n0_lap)
    rho: float
    nu: float
    gravity: np.ndarray
    origin: np.ndarray
    periodic: object = None   # pmps.parallel.Periodicity of the domain, None: no periodic axis

    @staticmethod
    def from_case(case) -> "Constants":
        s = case.scheme
        l0 = case.l0
        n0, n0_lap, lam = lattice_constants(case.dim, l0, s.re_n * l0, s.re_lap * l0, s.kernel)
        return Constants(
            dim=case.dim, l0=l0, re_n=s.re_n * l0, re_lap=s.re_lap * l0,
            re_max=max(s.re_n, s.re_lap) * l0, kernel=KERNELS[s.kernel],
            n0=n0, n0_lap=n0_lap, lam=lam, lap_coef=2.0 * case.dim / (lam * n0_lap),
            rho=case.physics.density, nu=case.physics.viscosity + artificial_viscosity(case),
            gravity=np.array(case.physics.gravity, dtype=float),
            origin=np.array(case.domain.lower, dtype=float),
            periodic=_periodicity(case.domain))


def artificial_viscosity(case):
    """scheme.artificial_viscosity's nu_art = c l0 sqrt(|g| l0) [m^2/s]."""
    g = float(np.linalg.norm(case.physics.gravity))
    return case.scheme.artificial_viscosity * case.l0 * np.sqrt(g * case.l0)


def _periodicity(domain):
    if not any(domain.periodic or ()):
        return None
    from ..parallel import Periodicity
    return Periodicity(domain.lower, domain.upper, domain.periodic)


@dataclass(frozen=True)
class Setup:
    """Handed to every stage's and boundary's constructor."""
    case: object
    c: Constants
    dist: object
    timers: object

    @property
    def scheme(self):
        return self.case.scheme


def build(family, setup):
    """The stage of ``family`` that the case names, or None when it has nothing to do (a
    class may say so with a ``build(setup)`` class method)."""
    cls = get(family, getattr(setup.scheme, family))
    make = getattr(cls, "build", None)
    return make(setup) if make is not None else cls(setup)
