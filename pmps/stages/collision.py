"""The collision safeguard (scheme.collision; the Koshizuka group's sample code), swept
over the step: fluid pairs that approach each other and come closer than
collision_distance at any moment of the step exchange momentum."""
import numba
import numpy as np

from ..kernels import dist2


class Collision:
    def __init__(self, setup):
        s, self.c = setup.scheme, setup.c
        self.distance = s.collision_distance * setup.c.l0
        self.restitution = s.restitution

    def __call__(self, st, u, x):
        """(u*, r*) after the collisions, from x^t with the predicted velocities."""
        c, dt = self.c, st.dt
        (u_local,) = st.exchange(u)
        vmax = np.sqrt((u_local ** 2).sum(axis=1)).max() if len(u_local) else 0.0
        reach = self.distance + 2.0 * dt * vmax
        # such a pair is within reach at x^t: the re_n list holds it if reach < re_n
        lists = st.near if reach < c.re_n else st.wide
        du = collision_impulse(st.x, u_local, st.fluid, lists.ptr, lists.idx, st.n,
                               self.distance, self.restitution, dt)
        return u + du, x + dt * du


@numba.njit(cache=True)
def collision_impulse(x, u, movable, indptr, indices, nrows, dist, restitution, dt):
    """Velocity change of the collision model, swept over the step.

    The particles move from x with the velocities u for dt [s]; each movable row i and
    neighbour j that approach each other (closing speed v_n > 0 along r_ij at x) and come
    closer than ``dist`` [m] at some moment of that motion collide: i loses
    (1 + e) m_j/(m_i + m_j) v_n along the unit vector r_ij: equal masses for two fluid
    particles, an immovable j (wall) counts as infinitely heavy.  dt = 0 is the pointwise
    model (pairs closer than dist at x).  The sweep catches a pair that would pass
    through each other within one step (docs/schemes.md).  Computed from the velocities
    before any change (Jacobi form).  Returns du (nrows, d).
    """
    dim = x.shape[1]
    du = np.zeros((nrows, dim))
    d2max = dist * dist
    for i in range(nrows):
        if not movable[i]:
            continue
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j)
            if r2 == 0.0:
                continue
            # closing rate r.v with r = x_j - x_i, v = u_i - u_j, and |v|^2
            rv = 0.0
            vv = 0.0
            for a in range(dim):
                va = u[i, a] - u[j, a]
                rv += (x[j, a] - x[i, a]) * va
                vv += va * va
            if rv <= 0.0:
                continue
            # closest distance while r(s) = r - s v, 0 <= s <= dt
            s = min(dt, rv / vv)
            if r2 - 2.0 * s * rv + s * s * vv >= d2max:
                continue
            r = np.sqrt(r2)
            vn = rv / r
            share = 0.5 if movable[j] else 1.0
            c = (1.0 + restitution) * share * vn / r
            for a in range(dim):
                du[i, a] -= c * (x[j, a] - x[i, a])
    return du
