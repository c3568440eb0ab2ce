"""Serial checks of the scheme-variant kernels of pmps.operators: any_neighbour (f_fluid,
eq. 28), divergence, gradient_cmps (eq. 12), local_minimum (P_hat) and smoothing (XSPH).

Same approach as tests/test_operators.py, whose helpers are reused: each kernel has a
brute-force O(N^2) numpy twin written from method.md sections 2-5, compared on small
seeded jittered lattices of spacing l0 = 0.01 m with both kernels (mps = 0, wendland = 1),
with ghosts (nrows < N) and a ``use`` mask with some points left out.  On top of the twins
there are analytic checks on perfect lattices: the divergence of a linear field is
trace(A), the CMPS gradient as printed exerts no force on a hydrostatic field (the flaw
method.md section 9 reports) while the original gradient is exact, CMPS pair forces
cancel (momentum) while the original ones do not, and XSPH leaves a uniform flow alone.
"""
import numpy as np
import pytest

from pmps import kernels, operators
from test_operators import (KERNELS, L0, RE_LAP, RE_N, jittered, nlist, pair_vectors,
                            perfect_lattice, w_np)

NROWS = 45          # of the 60 (2D) points: 45 rows, 15 ghosts


# ---------------------------------------------------------------------------
# The numpy twins (method.md sections 2-5).
# ---------------------------------------------------------------------------
def any_neighbour_np(x, nrows, flag, re):
    """Row i: is there a j != i with flag[j] and |r_ij| < re?"""
    _, r = pair_vectors(x)
    near = (r[:nrows] < re) & flag[None, :]
    near[np.arange(nrows), np.arange(nrows)] = False
    return near.any(axis=1)


def neighbour_weights(x, nrows, use, re, kernel):
    """(r_ij (nrows, N, d), |r_ij|^2, w_ij) with w = 0 for j = i, j not used, r >= re."""
    rij, r = pair_vectors(x)
    rij, r = rij[:nrows], r[:nrows]
    w = w_np(r, re, kernel)
    w[:, ~use] = 0.0
    w[np.arange(nrows), np.arange(nrows)] = 0.0
    return rij, r ** 2, w


def divergence_np(x, u, nrows, use, re, kernel, n0):
    """<div u>_i = d/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w_ij."""
    rij, r2, w = neighbour_weights(x, nrows, use, re, kernel)
    du = u[None, :, :] - u[:nrows, None, :]
    dot = (du * rij).sum(axis=2)
    s = np.zeros_like(w)
    m = w > 0
    s[m] = dot[m] / r2[m] * w[m]
    return x.shape[1] / n0 * s.sum(axis=1)


def local_minimum_np(x, p, nrows, use, re):
    """P_hat_i = min(P_i, min of P_j over used j != i within re)."""
    _, r = pair_vectors(x)
    out = np.empty(nrows)
    for i in range(nrows):
        nb = use & (r[i] < re) & (np.arange(len(x)) != i)
        out[i] = min(p[i], p[nb].min()) if nb.any() else p[i]
    return out


def gradient_cmps_np(x, p, nrows, use, re, kernel, n0, rows, pmin):
    """<grad P>_i = d/n0 sum_j (P_i + P_j - P_hat_i - P_hat_j) r_ij / |r_ij|^2 w_ij (eq. 12)."""
    rij, r2, w = neighbour_weights(x, nrows, use, re, kernel)
    c = p[:nrows, None] + p[None, :] - pmin[:nrows, None] - pmin[None, :]
    s = np.zeros_like(w)
    m = w > 0
    s[m] = c[m] / r2[m] * w[m]
    g = x.shape[1] / n0 * np.einsum("ij,ijb->ib", s, rij)
    g[~rows] = 0.0
    return g


def pair_imbalance_np(x, nrows, use, re, kernel, rows):
    """b_i = sum_j r_ij / |r_ij|^2 w_ij."""
    rij, r2, w = neighbour_weights(x, nrows, use, re, kernel)
    s = np.zeros_like(w)
    s[w > 0] = w[w > 0] / r2[w > 0]
    b = np.einsum("ij,ijb->ib", s, rij)
    b[~rows] = 0.0
    return b


def gradient_balanced_np(x, p, pmin, lam, nrows, use, kernel, n0, rows, stab):
    """d/n0 sum_j [(P_i + P_j) G_ij + stab (P_i + P_j - P_hat_i - P_hat_j) r_ij/r^2 w_ij],
    G_ij = r_ij/r^2 w(re_n) + w(re_lap) (lam_j - lam_i)."""
    s = p[:nrows, None] + p[None, :]
    g = gradient_cmps_np(x, p, nrows, use, RE_N, kernel, n0, rows, 0.0 * p)
    g += stab * gradient_cmps_np(x, p, nrows, use, RE_N, kernel, n0, rows, pmin)
    _, _, wl = neighbour_weights(x, nrows, use, RE_LAP, kernel)
    g += x.shape[1] / n0 * np.einsum("ij,ijb->ib", s * wl, lam[None, :, :] - lam[:nrows, None, :])
    g[~rows] = 0.0
    return g


def balancing_lam_np(x, solved, kernel):
    """lam with sum_j w_lap,ij (lam_j - lam_i) = -b_i on the solved rows, 0 elsewhere (dense)."""
    n = len(x)
    _, _, wl = neighbour_weights(x, n, np.ones(n, bool), RE_LAP, kernel)
    lap = wl - np.diag(wl.sum(axis=1))
    b = pair_imbalance_np(x, n, np.ones(n, bool), RE_N, kernel, solved)
    lam = np.zeros_like(x)
    lam[solved] = np.linalg.solve(lap[np.ix_(solved, solved)], -b[solved])
    return lam


def smoothing_np(x, u, nrows, use, re, kernel, n0, rows):
    """sum_j (u_j - u_i) w_ij / n0 (XSPH, Monaghan & Kos 1999)."""
    _, _, w = neighbour_weights(x, nrows, use, re, kernel)
    out = np.einsum("ij,ijb->ib", w, u[None, :, :] - u[:nrows, None, :]) / n0
    out[~rows] = 0.0
    return out


# ---------------------------------------------------------------------------
# Point sets and masks.
# ---------------------------------------------------------------------------
@pytest.fixture
def x2():
    return jittered((10, 6), seed=11)             # 60 points in 2D


@pytest.fixture
def x3():
    return jittered((4, 4, 4), seed=12)           # 64 points in 3D


def masks(n, nrows, seed):
    """A use mask with a few False (over all N) and a rows mask with a few False (over nrows)."""
    rng = np.random.default_rng(seed)
    use = rng.random(n) > 0.15
    rows = rng.random(nrows) > 0.2
    assert 0 < (~use).sum() and 0 < (~rows).sum()
    return use, rows


def n0_of(dim, kernel):
    return kernels.lattice_constants(dim, L0, RE_N, RE_LAP, kernel)[0]


# ---------------------------------------------------------------------------
# any_neighbour
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("re", [RE_N, 1.2 * L0])
def test_any_neighbour_matches_twin(x2, re):
    rng = np.random.default_rng(21)
    flag = rng.random(len(x2)) < 0.12          # a few "fluid" points among "walls"
    ptr, idx = nlist(x2, NROWS, RE_LAP)        # a longer list: the kernel must cut at re
    got = operators.any_neighbour(x2, ptr, idx, NROWS, flag, re)
    want = any_neighbour_np(x2, NROWS, flag, re)
    assert got.dtype == np.bool_ and got.shape == (NROWS,)
    assert (got == want).all()
    assert want.any() and not want.all()       # both outcomes occur


def test_any_neighbour_ignores_itself_and_sees_ghosts():
    # three points in a row, l0 apart; only point 2 (a ghost) is flagged
    x = np.array([[0.0, 0.0], [L0, 0.0], [2 * L0, 0.0]])
    flag = np.array([True, False, True])
    ptr, idx = nlist(x, 2, RE_N)
    got = operators.any_neighbour(x, ptr, idx, 2, flag, 1.5 * L0)
    # row 0 is flagged itself but has no flagged neighbour within 1.5 l0; row 1 sees the ghost
    assert got.tolist() == [False, True]
    assert operators.any_neighbour(x, ptr, idx, 2, flag, 2.5 * L0).tolist() == [True, True]


# ---------------------------------------------------------------------------
# divergence
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kernel", KERNELS)
def test_divergence_matches_twin(x2, kernel):
    rng = np.random.default_rng(22)
    u = rng.normal(size=x2.shape)
    use, _ = masks(len(x2), NROWS, 23)
    n0 = n0_of(2, kernel)
    ptr, idx = nlist(x2, NROWS, RE_LAP)
    got = operators.divergence(x2, u, ptr, idx, NROWS, use, RE_N, kernel, n0)
    want = divergence_np(x2, u, NROWS, use, RE_N, kernel, n0)
    assert got.shape == (NROWS,)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())
    # the use mask matters: with every point used the result differs
    ones = np.ones(len(x2), np.bool_)
    other = operators.divergence(x2, u, ptr, idx, NROWS, ones, RE_N, kernel, n0)
    np.testing.assert_allclose(other, divergence_np(x2, u, NROWS, ones, RE_N, kernel, n0),
                               rtol=1e-11, atol=1e-11 * np.abs(want).max())
    assert np.abs(other - got).max() > 1e-3 * np.abs(want).max()


@pytest.mark.parametrize("kernel", KERNELS)
def test_divergence_3d_matches_twin(x3, kernel):
    rng = np.random.default_rng(24)
    u = rng.normal(size=x3.shape)
    nrows = 50
    use, _ = masks(len(x3), nrows, 25)
    n0 = n0_of(3, kernel)
    ptr, idx = nlist(x3, nrows, RE_N)
    got = operators.divergence(x3, u, ptr, idx, nrows, use, RE_N, kernel, n0)
    want = divergence_np(x3, u, nrows, use, RE_N, kernel, n0)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", [2, 3])
def test_divergence_of_linear_field_is_trace(kernel, dim):
    # u = A x + b: sum_j (A r).r / r^2 w = sum_ab A_ab sum_j r_a r_b / r^2 w, and on a perfect
    # square/cubic lattice sum_j r_a r_b / r^2 w = delta_ab n0 / d (90-degree symmetry), so the
    # d/n0 factor makes <div u> = trace(A) exactly: measured factor 1 to ~1e-15.
    rng = np.random.default_rng(26 + dim)
    A = rng.normal(size=(dim, dim)) * 10.0
    b = rng.normal(size=dim)
    x, c = perfect_lattice(dim, 3, (0.05,) * dim)
    u = x @ A.T + b
    n0 = n0_of(dim, kernel)
    ptr, idx = nlist(x, len(x), RE_LAP)
    ones = np.ones(len(x), np.bool_)
    div = operators.divergence(x, u, ptr, idx, len(x), ones, RE_N, kernel, n0)
    assert div[c] == pytest.approx(np.trace(A), rel=1e-10, abs=1e-10 * np.abs(A).max())
    # a rotation (antisymmetric A) has no divergence
    R = A - A.T
    div = operators.divergence(x, x @ R.T, ptr, idx, len(x), ones, RE_N, kernel, n0)
    assert abs(div[c]) < 1e-10 * np.abs(R).max()


# ---------------------------------------------------------------------------
# local_minimum
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("re", [RE_N, RE_LAP])
def test_local_minimum_matches_twin(x2, re):
    rng = np.random.default_rng(27)
    p = rng.uniform(0.0, 1000.0, len(x2))
    use, _ = masks(len(x2), NROWS, 28)
    ptr, idx = nlist(x2, NROWS, RE_LAP)
    got = operators.local_minimum(x2, p, ptr, idx, NROWS, use, re)
    want = local_minimum_np(x2, p, NROWS, use, re)
    assert (got == want).all()                 # a minimum: bit-exact
    assert (got <= p[:NROWS]).all() and (got < p[:NROWS]).any() and (got == p[:NROWS]).any()
    # a used ghost can be the minimum of a row
    ghost_min = [i for i in range(NROWS) if want[i] in p[NROWS:][use[NROWS:]]]
    assert ghost_min


def test_local_minimum_by_hand():
    # row 0 at the origin: neighbour 1 (not used) is the lowest, 2 is inside re, 3 outside
    x = np.array([[0.0, 0.0], [L0, 0.0], [0.0, L0], [1.8 * L0, 0.0]])
    p = np.array([5.0, -100.0, 3.0, 1.0])
    use = np.array([True, False, True, True])
    ptr, idx = nlist(x, 1, RE_LAP)
    assert operators.local_minimum(x, p, ptr, idx, 1, use, 1.5 * L0).tolist() == [3.0]
    assert operators.local_minimum(x, p, ptr, idx, 1, use, 2.0 * L0).tolist() == [1.0]
    use[1] = True
    assert operators.local_minimum(x, p, ptr, idx, 1, use, 1.5 * L0).tolist() == [-100.0]
    # i's own pressure counts even when it is the lowest
    p[0] = -1e3
    assert operators.local_minimum(x, p, ptr, idx, 1, use, 2.0 * L0).tolist() == [-1e3]


# ---------------------------------------------------------------------------
# gradient_cmps
# ---------------------------------------------------------------------------
def pressure_case(x, kernel, seed):
    """Random pressures on x, masks (NROWS rows), n0, lists within re_lap, and a P_hat
    for every point, ghosts included: an arbitrary array below P (not a minimum), which
    checks a formula that takes P_hat as given.  Returns (rng, p, pmin, use, rows, n0,
    ptr, idx)."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(0.0, 1000.0, len(x))
    use, rows = masks(len(x), NROWS, seed + 1)
    pmin = p - rng.uniform(0.0, 300.0, len(x))
    return (rng, p, pmin, use, rows, n0_of(2, kernel)) + nlist(x, NROWS, RE_LAP)


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_cmps_matches_twin(x2, kernel):
    rng, p, pmin, use, rows, n0, ptr, idx = pressure_case(x2, kernel, 29)
    got = operators.gradient_cmps(x2, p, ptr, idx, NROWS, use, RE_N, kernel, n0, rows, pmin)
    want = gradient_cmps_np(x2, p, NROWS, use, RE_N, kernel, n0, rows, pmin)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())
    assert (got[~rows] == 0).all() and np.abs(got[rows]).min() > 0
    # and with the P_hat of local_minimum (the way the integrator calls it)
    pmin = local_minimum_np(x2, p, len(x2), use, RE_N)
    got = operators.gradient_cmps(x2, p, ptr, idx, NROWS, use, RE_N, kernel, n0, rows, pmin)
    want = gradient_cmps_np(x2, p, NROWS, use, RE_N, kernel, n0, rows, pmin)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())


def hydrostatic_lattice(radius=RE_N):
    """A perfect 11 x 11 lattice with P = c - rho g y: (x, its centre index, P, rho g,
    all-True mask, neighbour lists within ``radius``)."""
    x, c = perfect_lattice(2, 5, (0.3, 0.2))
    rho, g = 1000.0, 9.81
    return (x, c, 2.0e3 - rho * g * x[:, 1], rho * g, np.ones(len(x), np.bool_),
            nlist(x, len(x), radius))


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_cmps_no_force_on_hydrostatic_field(kernel):
    # method.md section 9: eq. 12 as printed exerts NO force on a linear pressure field on a
    # regular lattice.  With P_hat from local_minimum, P_hat_k = P_k - 2 rho g l0 for every
    # particle whose +2 l0 neighbour exists (the highest point within re_n = 2.1 l0), so
    # P_i + P_j - P_hat_i - P_hat_j = 4 rho g l0 for every pair around the centre: a constant,
    # whose sum_j r_ij / r^2 w vanishes by symmetry.  This documents the flaw.
    x, c, p, rhog, ones, (ptr, idx) = hydrostatic_lattice()
    n0 = n0_of(2, kernel)
    pmin = operators.local_minimum(x, p, ptr, idx, len(x), ones, RE_N)
    # the shift is the same 2 rho g l0 at the centre and at each of its neighbours
    near = [c] + list(idx[ptr[c]:ptr[c + 1]])
    np.testing.assert_allclose(p[near] - pmin[near], 2 * rhog * L0, rtol=1e-9)
    g = operators.gradient_cmps(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, ones, pmin)
    assert np.abs(g[c]).max() < 1e-9 * rhog          # zero force: the water would free-fall
    # the original gradient (eq. 4) reads the field exactly: (0, -rho g), factor 1
    go = operators.gradient_original(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, ones)
    assert go[c, 1] / -rhog == pytest.approx(1.0, rel=1e-9)
    assert abs(go[c, 0]) < 1e-9 * rhog


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_symmetric_reads_a_lattice_but_not_a_disordered_cloud(kernel):
    # scheme.gradient = symmetric: eq. 12 without P_hat, s_ij = P_i + P_j (gradient_cmps with
    # P_hat = 0).  It is momentum-conserving (the test below holds for any P_hat) and reads a
    # hydrostatic field exactly on the perfect lattice, where sum_j r_ij/r^2 w_ij = 0 ...
    x, c, p, rhog, ones, (ptr, idx) = hydrostatic_lattice()
    n0 = n0_of(2, kernel)
    zero = np.zeros(len(x))
    g = operators.gradient_cmps(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, ones, zero)
    assert g[c, 1] / -rhog == pytest.approx(1.0, rel=1e-9)
    assert abs(g[c, 0]) < 1e-9 * rhog
    # ... but on a disordered cloud it is the difference form plus 2 P_i b_i, with
    # b_i = d/n0 sum_j r_ij/r^2 w_ij: an error proportional to the pressure itself (not to
    # its gradient), of the order of rho g times P_i/(rho g l0) times the disorder.  Every
    # pair-symmetric s_ij = s(P_i, P_j) with ds/dP_j = 1 has s(P, P) = 2 (P - const), so
    # no central pair form can drop it: the reason this variant is noisy in the still tank.
    x = jittered((9, 9), seed=4)
    i = 40
    p = 2.0e3 - 1000.0 * 9.81 * x[:, 1]
    ptr, idx = nlist(x, len(x), RE_N)
    ones = np.ones(len(x), np.bool_)
    rows = np.zeros(len(x), np.bool_)
    rows[i] = True
    g = operators.gradient_cmps(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, rows,
                                np.zeros(len(x)))
    rij, r = pair_vectors(x)
    nb = (r[i] < RE_N) & (np.arange(len(x)) != i)
    s = w_np(r[i, nb], RE_N, kernel) / r[i, nb] ** 2
    diff = 2 / n0 * ((s * (p[nb] - p[i]))[:, None] * rij[i, nb]).sum(axis=0)
    b = 2 / n0 * (s[:, None] * rij[i, nb]).sum(axis=0)
    np.testing.assert_allclose(g[i], diff + 2 * p[i] * b, rtol=1e-9)
    assert np.linalg.norm(2 * p[i] * b) > 0.5 * rhog


def symmetric_cluster(seed):
    """40 jittered points, all rows (no ghosts), every point used, random pressures."""
    x = jittered((8, 5), seed=seed)
    p = np.random.default_rng(seed + 100).uniform(0.0, 1000.0, len(x))
    return x, p, np.ones(len(x), np.bool_)


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_cmps_conserves_momentum(kernel):
    # pair terms s_ij r_ij with s_ij = s_ji and r_ij = -r_ji: the forces i and j exert on
    # each other cancel, so the sum of the gradients over a closed cluster (equal masses,
    # every particle a row) is zero.  The original gradient's (P_j - P_hat_i) is not
    # symmetric, so its sum is of the order of the gradients themselves.
    x, p, ones = symmetric_cluster(31)
    n0 = n0_of(2, kernel)
    ptr, idx = nlist(x, len(x), RE_N)
    pmin = operators.local_minimum(x, p, ptr, idx, len(x), ones, RE_N)
    g = operators.gradient_cmps(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, ones, pmin)
    go = operators.gradient_original(x, p, ptr, idx, len(x), ones, RE_N, kernel, n0, ones)
    scale = np.abs(g).sum(axis=0)                    # sum of |g_i| per component
    assert np.abs(g.sum(axis=0)).max() < 1e-12 * scale.max()
    scale_o = np.abs(go).sum(axis=0)
    assert np.abs(go.sum(axis=0)).max() > 1e-2 * scale_o.max()


# ---------------------------------------------------------------------------
# pair_correction and gradient_balanced (scheme.gradient = balanced)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_balanced_matches_twin(x2, kernel):
    rng, p, pmin, use, rows, n0, ptr, idx = pressure_case(x2, kernel, 41)
    lam = rng.normal(size=x2.shape) * 10.0      # for ghosts too, arbitrary like P_hat
    for stab in (0.0, 0.25):
        got = operators.gradient_balanced(x2, p, pmin, lam, ptr, idx, ptr, idx, NROWS, use,
                                          RE_N, RE_LAP, kernel, n0, rows, stab)
        want = gradient_balanced_np(x2, p, pmin, lam, NROWS, use, kernel, n0, rows, stab)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10 * np.abs(want).max())
        assert (got[~rows] == 0).all()


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_balanced_conserves_momentum_for_any_lam(kernel):
    x, p, ones = symmetric_cluster(43)
    n0 = n0_of(2, kernel)
    lam = np.random.default_rng(44).normal(size=x.shape) * 10.0
    ptr, idx = nlist(x, len(x), RE_LAP)
    pmin = operators.local_minimum(x, p, ptr, idx, len(x), ones, RE_N)
    g = operators.gradient_balanced(x, p, pmin, lam, ptr, idx, ptr, idx, len(x), ones, RE_N,
                                    RE_LAP, kernel, n0, ones, 0.25)
    assert np.abs(g.sum(axis=0)).max() < 1e-12 * np.abs(g).sum(axis=0).max()


@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_balanced_removes_the_pair_forms_pressure_error(kernel):
    # on a disordered cloud the pair form (symmetric) is off by 2 P_i b_i; with lam from
    # the graph Laplacian the pair vectors sum to zero on every solved row, so a constant
    # pressure exerts no force there and a linear field is read as well as by the
    # difference form (P_j - P_i), not 25-55 rho g off
    x = jittered((11, 11), seed=45, jitter=0.15)
    n = len(x)
    ones = np.ones(n, np.bool_)
    centre = x.mean(axis=0)
    solved = np.abs(x - centre).max(axis=1) < 3.5 * L0      # the rows with a full stencil
    lam = balancing_lam_np(x, solved, kernel)
    n0 = n0_of(2, kernel)
    ptr, idx = nlist(x, n, RE_LAP)
    zero = np.zeros(n)
    const = np.full(n, 3.0e3)
    g = operators.gradient_balanced(x, const, const, lam, ptr, idx, ptr, idx, n, ones, RE_N,
                                    RE_LAP, kernel, n0, solved, 0.0)
    sym = operators.gradient_cmps(x, const, ptr, idx, n, ones, RE_N, kernel, n0, solved, zero)
    assert np.abs(g[solved]).max() < 1e-9 * np.abs(sym[solved]).max()
    rhog = 1000.0 * 9.81
    assert np.abs(sym[solved]).max() > 20.0 * rhog     # 2 P b: about 45 rho g here
    p = 3.0e3 - rhog * x[:, 1]
    g = operators.gradient_balanced(x, p, p, lam, ptr, idx, ptr, idx, n, ones, RE_N, RE_LAP,
                                    kernel, n0, solved, 0.0)
    sym = operators.gradient_cmps(x, p, ptr, idx, n, ones, RE_N, kernel, n0, solved, zero)
    # the difference form d/n0 sum_j (P_j - P_i) r_ij/r^2 w_ij, whose error is the first
    # moment's disorder alone (about 0.2-0.35 rho g at this jitter; eq. 4 with its P_hat: 1.2-2.2)
    b = pair_imbalance_np(x, n, ones, RE_N, kernel, solved)
    diff = sym - 2.0 * p[:, None] * b * 2.0 / n0

    def err(v):
        return np.abs(v[solved] - [0.0, -rhog]).max() / rhog
    assert err(g) < 1.25 * err(diff) and err(sym) > 20.0 * err(g)
    # on the perfect lattice lam = 0 and the balanced gradient is the exact difference form
    x, c, p, rhog, ones, (ptr, idx) = hydrostatic_lattice(RE_LAP)
    pmin = operators.local_minimum(x, p, ptr, idx, len(x), ones, RE_N)
    g = operators.gradient_balanced(x, p, pmin, np.zeros_like(x), ptr, idx, ptr, idx, len(x),
                                    ones, RE_N, RE_LAP, kernel, n0_of(2, kernel), ones, 0.25)
    assert g[c, 1] / -rhog == pytest.approx(1.0, rel=1e-9)
    assert abs(g[c, 0]) < 1e-9 * rhog


# ---------------------------------------------------------------------------
# smoothing (XSPH)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kernel", KERNELS)
def test_smoothing_matches_twin(x2, kernel):
    rng = np.random.default_rng(32)
    u = rng.normal(size=x2.shape)
    use, rows = masks(len(x2), NROWS, 33)
    n0 = n0_of(2, kernel)
    ptr, idx = nlist(x2, NROWS, RE_LAP)
    got = operators.smoothing(x2, u, ptr, idx, NROWS, use, RE_N, kernel, n0, rows)
    want = smoothing_np(x2, u, NROWS, use, RE_N, kernel, n0, rows)
    assert got.shape == (NROWS, 2)
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())
    assert (got[~rows] == 0).all() and np.abs(got[rows]).min() > 0


@pytest.mark.parametrize("kernel", KERNELS)
def test_smoothing_of_uniform_flow_is_zero(x2, kernel):
    use, rows = masks(len(x2), NROWS, 34)
    u = np.tile([0.7, -1.3], (len(x2), 1))
    ptr, idx = nlist(x2, NROWS, RE_LAP)
    s = operators.smoothing(x2, u, ptr, idx, NROWS, use, RE_N, kernel, n0_of(2, kernel), rows)
    assert s.shape == (NROWS, 2)
    assert (s == 0.0).all()
    # a single particle moving against the rest is pulled back: sum_j w_ij / n0 times -du
    u2 = u.copy()
    u2[10] += [1.0, 0.0]
    ones = np.ones(len(x2), np.bool_)
    s = operators.smoothing(x2, u2, ptr, idx, NROWS, ones, RE_N, kernel, n0_of(2, kernel),
                            np.ones(NROWS, np.bool_))
    _, _, w = neighbour_weights(x2, NROWS, ones, RE_N, kernel)
    assert s[10, 0] == pytest.approx(-w[10].sum() / n0_of(2, kernel), rel=1e-12)
    assert s[10, 1] == 0.0
