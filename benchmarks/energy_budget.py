"""``python -m benchmarks.energy_budget CASE.yaml [--every S] [--set KEY=VALUE ...]``: the
fluid's energy over a run on one rank, and where shifting moves it (docs/validation.md,
"Over long runs").

Every ``--every`` seconds a row: kinetic and potential energy of the fluid [J, per metre
in 2D] against t = 0, their sum, the potential energy the shifts added so far (m g dy
summed over every shift; a shift moves a particle without a force) and the RMS speed. At
the end, over the second half of the run, per row of l0 above the floor: the mean shift
dy per step, the mean n*/n0 - 1 and the RMS speed."""
from __future__ import annotations

import argparse

import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks.energy_budget")
    ap.add_argument("case")
    ap.add_argument("--every", type=float, default=0.25, help="row interval [s]")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)

    from mpi4py import MPI

    from pmps.case.load import load
    from pmps.initial import initial_particles
    from pmps.integrator import Stepper
    from pmps.parallel import Distributor

    case = load(a.case, a.set)
    dist = Distributor(MPI.COMM_WORLD, axis=case.parallel.axis)
    s = Stepper(case, dist, initial_particles(case, dist))
    c, end = s.c, case.time.end
    g = -case.physics.gravity[-1]
    m = c.rho * c.l0 ** c.dim
    rows = 1 + int(np.ceil((case.domain.upper[-1] - case.domain.lower[-1]) / c.l0))
    prof = {k: np.zeros(rows) for k in ("dy", "count", "n", "u2")}
    shift_pe = [0.0]

    shifting = s.regularisation
    if shifting is not None:
        def counted(st, u):
            dr = shifting(st, u)
            f = st.fluid_owned
            shift_pe[0] += m * g * dr[f, -1].sum()
            if s.t >= end / 2:
                k = np.clip(np.floor(st.x[:st.n][f, -1] / c.l0).astype(int), 0, rows - 1)
                np.add.at(prof["dy"], k, dr[f, -1])
                np.add.at(prof["count"], k, 1)
                np.add.at(prof["n"], k, st.n_star[f] / c.n0 - 1.0)
                np.add.at(prof["u2"], k, (u[:st.n][f] ** 2).sum(axis=1))
            return dr
        s.regularisation = counted

    def energies():
        p = s.parts
        f = p.fluid
        u2 = (p.u[f] ** 2).sum(axis=1)
        return 0.5 * m * u2.sum(), m * g * p.x[f, -1].sum(), np.sqrt(u2.mean())

    ke0, pe0, _ = energies()
    print("t [s]  KE  PE-PE0  E-E0  shift PE  [J/m]  rms speed [mm/s]")
    nxt = a.every
    while s.t < end - s.t_tol:
        s.step(until=(min(nxt, end), end))
        if s.t >= nxt - s.t_tol or s.t >= end - s.t_tol:
            ke, pe, rms = energies()
            print(f"{s.t:6.2f} {ke:8.4f} {pe - pe0:8.4f} {ke + pe - ke0 - pe0:8.4f} "
                  f"{shift_pe[0]:8.4f} {rms * 1e3:8.1f}", flush=True)
            nxt += a.every
    if prof["count"].any():
        print("row above the floor [l0]  shift dy per step [um]  n*/n0 - 1  rms speed [mm/s]")
        for k in np.flatnonzero(prof["count"]):
            n = prof["count"][k]
            print(f"{k:3d} {prof['dy'][k] / n * 1e6:8.2f} {prof['n'][k] / n:9.5f} "
                  f"{np.sqrt(prof['u2'][k] / n) * 1e3:8.1f}")


if __name__ == "__main__":
    main()
