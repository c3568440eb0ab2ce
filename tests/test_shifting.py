"""Position shifting: grad C_i = d/n0 sum_j r_ij/|r_ij|^2 w_ij, taken from the eq. 12 pair
kernel with P = 1 and P_hat = 0 (halved), as the stepper does."""
import numpy as np
import pytest

from pmps import operators as ops
from pmps.kernels import lattice_constants, weight
from pmps.neighbours import neighbour_lists

L0 = 0.01
RE = 2.1 * L0


def grad_c_numpy(x, rows, re, kernel, n0):
    d = x.shape[1]
    out = np.zeros((len(rows), d))
    for k, i in enumerate(rows):
        r = x - x[i]
        dist = np.sqrt((r ** 2).sum(1))
        for j in np.flatnonzero((dist < re) & (dist > 0)):
            out[k] += r[j] / dist[j] ** 2 * weight(dist[j], re, kernel)
    return out * d / n0


def stepper_grad_c(x, nrows, kernel, n0):
    ptr, idx = neighbour_lists(x, nrows, RE, np.zeros(2))
    ones = np.ones(len(x))
    return 0.5 * ops.gradient_cmps(x, ones, ptr, idx, nrows, np.ones(len(x), bool), RE, kernel,
                                   n0, np.ones(nrows, bool), 0.0 * ones)


@pytest.mark.parametrize("kernel", [0, 1])
def test_grad_c_matches_numpy_twin_on_jittered_points(kernel):
    rng = np.random.default_rng(3)
    g = np.stack(np.meshgrid(np.arange(8), np.arange(8)), -1).reshape(-1, 2) * L0
    x = g + rng.uniform(-0.2, 0.2, g.shape) * L0
    n0 = lattice_constants(2, L0, RE, 4 * L0, kernel)[0]
    got = stepper_grad_c(x, 40, kernel, n0)
    np.testing.assert_allclose(got, grad_c_numpy(x, range(40), RE, kernel, n0), rtol=1e-12, atol=1e-9)


def test_grad_c_vanishes_inside_a_perfect_lattice_and_points_inwards_at_an_edge():
    g = np.stack(np.meshgrid(np.arange(9), np.arange(9)), -1).reshape(-1, 2).astype(float) * L0
    n0 = lattice_constants(2, L0, RE, 4 * L0, 1)[0]
    gc = stepper_grad_c(g, len(g), 1, n0)
    centre = np.flatnonzero((g[:, 0] == 4 * L0) & (g[:, 1] == 4 * L0))[0]
    edge = np.flatnonzero((g[:, 0] == 0) & (g[:, 1] == 4 * L0))[0]
    assert np.abs(gc[centre]).max() < 1e-9
    # at the left edge the neighbours lie to the right: grad C points +x, so the shift
    # -D grad C moves the particle out, towards the empty side
    assert gc[edge, 0] > 1.0 and abs(gc[edge, 1]) < 1e-9
