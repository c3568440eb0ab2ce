"""scheme.wall_pressure = extrapolated: the Adami et al. (2012) kernel
(pmps.boundaries.wall_pressure.wall_extrapolation) against its twin and on hydrostatics."""

import numpy as np
import pytest

from pmps.boundaries.wall_pressure import wall_extrapolation
from test_operators import (KERNELS, RE_LAP, RE_N, nlist, pair_vectors,
                            w_np)


@pytest.mark.parametrize("kernel", KERNELS)
def test_wall_extrapolation_matches_twin_and_is_exact_for_hydrostatics(x2, kernel):
    # Adami et al. (2012): P_w = sum_f (P_f + rho g.(x_w - x_f)) w / sum_f w over the fluid
    rng = np.random.default_rng(13)
    n = len(x2)
    fluid = rng.random(n) > 0.3
    rows = ~fluid
    g = np.array([0.0, -9.81])
    ptr, idx = nlist(x2, n, RE_LAP)
    p = rng.uniform(0.0, 1000.0, n)
    out = wall_extrapolation(x2, p, ptr, idx, n, rows, fluid, RE_N, kernel, 1000.0, g)
    _, r = pair_vectors(x2)
    for i in range(n):
        nb = fluid & (r[i] < RE_N) & (np.arange(n) != i)
        w = w_np(r[i], RE_N, kernel) * nb
        if not rows[i] or w.sum() == 0:
            assert out[i] == p[i]
            continue
        want = (w * (p + 1000.0 * (x2[i] - x2) @ g)).sum() / w.sum()
        assert out[i] == pytest.approx(want, rel=1e-12)
    # a hydrostatic fluid field is carried to the wall rows exactly
    ph = 1000.0 * 9.81 * (0.3 - x2[:, 1])
    out = wall_extrapolation(x2, np.where(fluid, ph, 0.0), ptr, idx, n, rows, fluid,
                                       RE_N, kernel, 1000.0, g)
    has = np.array([(fluid & (r[i] < RE_N) & (np.arange(n) != i)).any() for i in range(n)])
    np.testing.assert_allclose(out[rows & has], ph[rows & has], rtol=1e-12)
