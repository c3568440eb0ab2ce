"""``python -m benchmarks.rest_stability CASE.yaml [--settle N] [--modes K] [--set KEY=VALUE ...]``:
the linear stability of water at rest under the scheme's step (docs/validation.md, "Still
tank"), on one rank.

The water first settles for ``--settle`` steps (Stepper.settle, as time.settle: the velocity
damped after each) into the scheme's own rest state.  Then the step map (x, u) -> (x', u') of the fluid
particles, at the fixed step dt_max, is differentiated by central differences, one column
per coordinate, the PPE solved by LU so that the columns are exact to round-off.  An
eigenvalue lambda of the map is a mode that grows (|lambda| > 1) or decays by |lambda| a
step; ln|lambda|/dt is its growth rate [1/s].  For the K fastest modes the report gives
the rate, whether it is real (a drift, no oscillation) and where it lives: the share of
its displacement in each row of l0 above the floor and the share along x.  The fluid's
2 N d coordinates make a dense 2 N d matrix: the 20 mm tank (450 particles) takes a
minute, the 10 mm one would take hours.
"""
from __future__ import annotations

import argparse

import numpy as np

# the central differences' steps: small enough that no surface flag changes (the report
# counts the columns where one did), large against the LU solve's round-off
DX, DU = 1.0e-7, 1.0e-4      # [m], [m/s]


class StepMap:
    """The step of one rank's Stepper as a function of the fluid's (x, u), every other
    array restored before each evaluation, at time t = 1 s and the step dt."""

    def __init__(self, stepper, dt):
        self.s, self.dt = stepper, dt
        p = stepper.parts
        self.fluid = np.flatnonzero(p.fluid)
        self.saved = {k: np.copy(getattr(p, k)) for k in p.FIELDS}

    def __call__(self, x, u):
        s = self.s
        for k, v in self.saved.items():
            setattr(s.parts, k, v.copy())
        s.parts.x[self.fluid], s.parts.u[self.fluid] = x, u
        s.t, s.dt = 1.0, self.dt
        s.step()
        p = s.parts
        if p.n != len(self.saved["gid"]) or not np.array_equal(p.gid, self.saved["gid"]):
            raise RuntimeError("the step reordered, removed or created particles")
        return p.x[self.fluid].copy(), p.u[self.fluid].copy(), p.surface.copy()


def jacobian(step, x0, u0):
    """d(x', dt u')/d(x, dt u) by central differences, and the number of columns where a
    surface flag changed (those columns are not derivatives)."""
    n, d = x0.shape
    dt = step.dt
    base = step(x0, u0)[2]
    cols = []
    flips = 0
    for which, h in ((0, DX), (1, DU)):
        for i in range(n):
            for a in range(d):
                out = []
                for sign in (1.0, -1.0):
                    x, u = x0.copy(), u0.copy()
                    (x if which == 0 else u)[i, a] += sign * h
                    xs, us, surf = step(x, u)
                    flips += int(not np.array_equal(surf, base))
                    out.append(np.concatenate([xs.ravel(), dt * us.ravel()]))
                cols.append((out[0] - out[1]) / (2.0 * h * (1.0 if which == 0 else dt)))
    return np.array(cols).T, flips


def modes(J, x0, l0, k):
    """The k eigenvalues of largest modulus with each mode's share of displacement by row
    of l0 above the lowest fluid particle and along x."""
    lam, vec = np.linalg.eig(J)
    order = np.argsort(-np.abs(lam))[:k]
    n, d = x0.shape
    rows = np.floor((x0[:, -1] - x0[:, -1].min()) / l0 + 0.5).astype(int)
    out = []
    for q in order:
        v = np.abs(vec[: n * d, q].reshape(n, d)) ** 2
        per = v.sum(axis=1)
        share = np.bincount(rows, weights=per) / per.sum()
        out.append(dict(lam=lam[q], rows=share, along_x=v[:, 0].sum() / v.sum()))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks.rest_stability")
    ap.add_argument("case")
    ap.add_argument("--settle", type=int, default=500, help="damped steps before [steps]")
    ap.add_argument("--modes", type=int, default=6, help="modes reported")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)

    from mpi4py import MPI

    from pmps.case.load import load
    from pmps.initial import initial_particles
    from pmps.integrator import Stepper
    from pmps.parallel import Distributor

    # a fixed step (no Courant limit), the rows in one order, an exact PPE
    sets = ["time.courant=1000", "parallel.rebalance_every=0",
            "solver.options.ksp_type=preonly", "solver.options.pc_type=lu"] + a.set
    case = load(a.case, sets)
    dist = Distributor(MPI.COMM_WORLD, axis=case.parallel.axis)
    if dist.size != 1:
        raise SystemExit("rest_stability runs on one rank")
    s = Stepper(case, dist, initial_particles(case, dist))
    s.settle(a.settle)
    dt = case.time.dt_max
    step = StepMap(s, dt)
    x0 = s.parts.x[step.fluid].copy()
    u0 = np.zeros_like(x0)
    x1, u1, _ = step(x0, u0)
    print(f"{len(x0)} fluid particles, dt {dt:g} s; one step from the settled rest: RMS speed "
          f"{1e3 * np.sqrt((u1 ** 2).sum(axis=1).mean()):.3g} mm/s")
    J, flips = jacobian(step, x0, u0)
    print(f"step map {J.shape[0]} x {J.shape[1]}; columns where a surface flag changed: {flips}")
    print("| |lambda| | growth [1/s] | real | along x | displacement by row, floor first |")
    print("|---|---|---|---|---|")
    for m in modes(J, x0, case.l0, a.modes):
        lam = m["lam"]
        real = "yes" if abs(lam.imag) < 1e-9 else f"no ({np.angle(lam) / dt:.3g} rad/s)"
        print(f"| {abs(lam):.5f} | {np.log(abs(lam)) / dt:.2f} | {real} | {m['along_x']:.2f} | "
              + " ".join(f"{r:.2f}" for r in m["rows"]) + " |")


if __name__ == "__main__":
    main()
