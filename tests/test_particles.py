"""pmps.particles.Particles: the packed form that moves particles between ranks, and the
acceleration column, carried only where the wall pressure reads it."""
import numpy as np

from pmps.particles import FLUID, INFLOW, WALL, Particles, acceleration_width


def _parts(n, accel_width, seed=0):
    rng = np.random.default_rng(seed)
    accel = None if accel_width is None else rng.normal(size=(n, accel_width))
    return Particles(rng.random((n, 2)), rng.normal(size=(n, 2)), rng.random(n) * 1e3,
                     rng.choice([FLUID, WALL, INFLOW], n).astype(np.int8),
                     rng.permutation(10 * n)[:n].astype(np.int64),
                     rng.random(n) < 0.3, rng.integers(-1, 3, n).astype(np.int32),
                     rng.random(n), accel, rng.random(n))


def test_pack_then_unpack_gives_every_field_back_with_or_without_the_acceleration():
    for width in (0, 2):
        a = _parts(7, width)
        idx = np.array([5, 0, 3])
        b = Particles.unpack(a.pack(idx).ravel(), 2, width)
        for f in Particles.FIELDS:
            got, want = getattr(b, f), getattr(a, f)[idx]
            assert got.dtype == want.dtype and np.array_equal(got, want), (width, f)


def test_the_acceleration_is_carried_only_where_it_is_read():
    assert acceleration_width("dynamic", 2) == 2 and acceleration_width("dynamic", 3) == 3
    assert acceleration_width("corners", 2) == 0 and acceleration_width("ppe", 3) == 0
    # made without one, a particle carries no acceleration column
    assert _parts(4, None).accel.shape == (4, 0)
    assert Particles.concat([], 2).accel.shape == (0, 0)
    # new particles (an inlet's) joining a run that carries it start from none
    run, new = _parts(5, 2), _parts(3, None, seed=1)
    both = Particles.concat([run, new], 2)
    assert both.accel.shape == (8, 2)
    assert np.array_equal(both.accel[:5], run.accel) and not both.accel[5:].any()
    assert new.accel.shape == (3, 0)                    # the inputs are left as they were
    # a run that does not carry it never gains the column
    assert Particles.concat([_parts(5, 0), new], 2).accel.shape == (8, 0)
