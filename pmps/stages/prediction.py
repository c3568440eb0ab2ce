"""The explicit prediction (method.md eqs. 19-21): u* = u^n + dt (nu <lap u^n> + g) on the
fluid, r* = r^n + dt u*; inflow rows keep their prescribed velocity, fixed particles
keep theirs (0, or a moving wall's, walls[k].velocity) and do not move.  No viscous term
when nu = 0.  With scheme.viscous_wall = mirrored the wall and dummy particles enter the
viscous term as the fluid's velocity mirrored through the wall surface (Morris et al.
1997), so the no-slip condition holds at the surface rather than at the wall row."""
import numpy as np

from .. import operators as ops
from ..particles import is_solid

# the cap on the mirror factor 1 + d_wall / d_fluid, against a fluid particle at the
# surface (Morris et al. 1997 use 1.5 for SPH; measured on cases/verify/poiseuille.yaml at
# L/20: 1.5 leaves 3.5 % of u_max at steady state, 5 or more 0.2 % at t = 0.45 s)
BETA_MAX = 10.0


class Prediction:
    def __init__(self, setup):
        self.c = setup.c
        self.viscous = setup.c.nu > 0.0
        self.walls = None
        if self.viscous and setup.scheme.viscous_wall == "mirrored" and setup.case.walls:
            from ..boundaries.segment_grid import SegmentGrid
            from ..boundaries.shapes import wall_polyline
            case = setup.case
            self.walls = []
            for w in case.walls:
                line = wall_polyline(w)
                grid = SegmentGrid(*line.segments(), 2.0 * case.l0, case.domain.lower,
                                   case.domain.upper)
                self.walls.append((grid, line.outward_normals()))

    def __call__(self, st):
        c, p, dt = self.c, st.parts, st.dt
        acc = np.broadcast_to(c.gravity, (st.n, c.dim)).copy()
        if self.viscous and self.walls is not None:
            solid, depth = self._depths(st)
            acc += c.nu * ops.laplacian_no_slip(st.x, st.u, st.wide.ptr, st.wide.idx, st.n,
                                                st.fluid_owned, c.re_lap, c.kernel,
                                                c.lap_coef, solid, depth, BETA_MAX)
        elif self.viscous:
            acc += c.nu * ops.laplacian_vector(st.x, st.u, st.wide.ptr, st.wide.idx, st.n,
                                               st.fluid_owned, c.re_lap, c.kernel, c.lap_coef)
        u = np.where(st.fluid_owned[:, None], p.u + dt * acc, p.u)
        return u, p.x + dt * np.where(p.moves[:, None], u, 0.0)

    def _depths(self, st):
        """The wall entry of every local solid particle (-1 else) and the depths of
        :func:`pmps.operators.laplacian_no_slip`: normal distances to the nearest segment
        of a wall (so a periodic image beyond a wall's end is measured as on it)."""
        (wall,) = st.exchange(st.parts.wall)
        solid = np.where(is_solid(st.kind), wall, -1).astype(np.int64)
        depth = np.zeros((len(st.x), 1 + len(self.walls)))
        for k, (grid, nout) in enumerate(self.walls):
            _, seg = grid.nearest(st.x)
            front = -np.einsum("ij,ij->i", st.x - grid.a[seg], nout[seg])   # > 0 on the fluid side
            depth[:, 1 + k] = front
            own = solid == k
            depth[own, 0] = -front[own]
        return solid, depth
