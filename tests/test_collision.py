"""The collision safeguard's kernel (pmps.stages.collision.collision_impulse) against a
numpy twin that samples the step, and by hand for two particles and a wall."""

import numpy as np
import pytest

from pmps.stages.collision import collision_impulse
from test_operators import (KERNELS, L0, RE_N, nlist, pair_vectors)


def collision_np(x, u, movable, nrows, dist, e, dt=0.0):
    rij, r = pair_vectors(x)
    du = np.zeros((nrows, x.shape[1]))
    s = np.linspace(0.0, dt, 2001)                   # the step, sampled
    for i in range(nrows):
        if not movable[i]:
            continue
        for j in range(len(x)):
            if j == i or r[i, j] == 0.0:
                continue
            n = rij[i, j] / r[i, j]
            vn = (u[i] - u[j]) @ n
            closest = np.linalg.norm(rij[i, j][None, :] - s[:, None] * (u[i] - u[j]), axis=1).min()
            if vn > 0 and closest < dist:
                du[i] -= (1 + e) * (0.5 if movable[j] else 1.0) * vn * n
    return du


# ---------------------------------------------------------------------------
# collision_impulse
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kernel", KERNELS)   # the collision model has no kernel: both runs are
@pytest.mark.parametrize("dt", [0.0, 5e-3])
def test_collision_matches_twin(x2, kernel, dt):  # a second random draw (seed from the kernel id)
    rng = np.random.default_rng(7 + kernel)
    x = np.vstack([x2, x2[5:6]])                # one coincident pair (r = 0 is skipped)
    n, nrows = len(x), 50
    u = rng.normal(size=(n, 2))
    movable = rng.random(n) > 0.25
    dist = 0.5 * L0 if dt else 1.0 * L0          # swept: 5e-3 s at ~1.4 m/s relative is ~0.7 l0
    ptr, idx = nlist(x, nrows, RE_N)
    du = collision_impulse(x, u, movable, ptr, idx, nrows, dist, 0.2, dt)
    want = collision_np(x, u, movable, nrows, dist, 0.2, dt)
    np.testing.assert_allclose(du, want, rtol=1e-12, atol=1e-14)
    assert (np.abs(want).sum(axis=1) > 0).sum() >= 5    # enough colliding rows to mean something
    assert (du[~movable[:nrows]] == 0).all()
    if dt:   # the sweep finds pairs the pointwise model at either end of the step misses
        at_start = collision_np(x, u, movable, nrows, dist, 0.2)
        at_end = collision_np(x + dt * u, u, movable, nrows, dist, 0.2)
        hit = lambda d: np.abs(d).sum(axis=1) > 0
        assert (hit(want) & ~hit(at_start) & ~hit(at_end)).any()


def test_collision_sweep_stops_a_pass_through():
    # two particles 0.67 l0 apart closing at 1.1 l0 per step: at the end of the step they
    # have passed each other (separating, 0.43 l0 apart: the pointwise model sees nothing);
    # the swept model collides them at the start of the step
    x = np.array([[0.0, 0.0], [0.0, 0.67 * L0]])
    u = np.array([[0.0, 0.55 * L0], [0.0, -0.55 * L0]])    # m/s, so 1.1 l0 in dt = 1 s
    ptr, idx = nlist(x, 2, RE_N)
    movable = np.ones(2, bool)
    assert (collision_impulse(x + u, u, movable, ptr, idx, 2, 0.5 * L0, 0.2, 0.0) == 0).all()
    du = collision_impulse(x, u, movable, ptr, idx, 2, 0.5 * L0, 0.2, 1.0)
    un = u + du
    assert un[0, 1] - un[1, 1] == pytest.approx(-0.2 * 1.1 * L0)   # relative velocity * -e
    assert un.sum(axis=0) == pytest.approx([0.0, 0.0], abs=1e-15)    # momentum kept
    # a pair that stays apart over the step is left alone
    du = collision_impulse(x, 0.1 * u, movable, ptr, idx, 2, 0.5 * L0, 0.2, 1.0)
    assert (du == 0).all()


@pytest.mark.parametrize("e", [0.0, 0.2, 1.0])
def test_collision_two_particles_and_wall(e):
    # two equal particles closing head-on at 2 m/s: relative velocity reversed times e,
    # momentum kept.  A particle hitting an immovable wall particle: normal velocity -> -e v.
    x = np.array([[0.0, 0.0], [0.004, 0.0], [0.1, 0.0], [0.1, -0.004]])
    u = np.array([[1.0, 0.5], [-1.0, 0.5], [0.3, -1.0], [0.0, 0.0]])
    movable = np.array([True, True, True, False])
    ptr, idx = nlist(x, 4, RE_N)
    du = collision_impulse(x, u, movable, ptr, idx, 4, 0.5 * L0, e, 0.0)
    un = u + du
    assert un[1, 0] - un[0, 0] == pytest.approx(e * 2.0)
    assert un[0, 0] + un[1, 0] == pytest.approx(0.0, abs=1e-15)
    assert un[0, 1] == un[1, 1] == 0.5                  # tangential part untouched
    assert un[2, 1] == pytest.approx(e * 1.0) and un[2, 0] == 0.3
    assert (du[3] == 0).all()
    # separating particles do not collide
    du = collision_impulse(x, -u, movable, ptr, idx, 4, 0.5 * L0, e, 0.0)
    assert (du == 0).all()
