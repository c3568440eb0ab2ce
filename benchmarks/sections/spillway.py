"""The ogee spillway (cases/spillway.yaml) at each l0: time to steady state, the mass
balance over the second after it, the head over the crest, cost per simulated second."""
from __future__ import annotations

import numpy as np

from pmps.analysis import read_probes, steady_balance

from ..fmt import f, mm, table, tag
from ..report import footnotes
from ..settings import CASES

SPILLWAY = f"{CASES}/spillway.yaml"
HD = 0.0508                       # the crest's design head [m]
Q_INLET = 0.1025 * 0.25           # the inlet's discharge: 0.1025 m/s over 50 rows of 5 mm


def sec_spillway(b):
    S = b.S
    rows, runs = [], []
    for l0 in S["spillway_l0"]:
        r = b.run(f"spillway_{tag(l0)}", SPILLWAY, [f"particles.l0={l0:g}",
                                                     f"time.end={S['spillway_end']:g}"])
        runs.append(r)
        t_s = mb = head = piezo = None
        if r.ok:
            t_s, mb = steady_balance(r.dir, l0, Q_INLET, level="head_piezometric")
            if t_s is not None:
                pr = read_probes(r.dir)
                m = (pr["time"] >= t_s - 1e-9) & (pr["time"] <= t_s + 1 + 1e-9)
                head = float(pr["head"][m].mean())
                piezo = float(np.nanmean(pr["head_piezometric"][m]))
        cost = r.wall / S["spillway_end"] if r.ok and r.wall else None
        rows.append([mm(l0), r.status_cell(), f(r.particles(), "d"), f(r.steps if r.ok else None, "d"),
                     r.wall_cell(), f(cost, ".0f"), f(t_s, ".1f"),
                     f(mb and mb["q_out"] / mb["q_in"], ".3f"),
                     f(mb and mb["q_removed"] / Q_INLET, ".3f"),
                     f(head and head / HD, ".3f"), f(head and Q_INLET / head ** 1.5, ".2f"),
                     f(piezo and piezo / HD, ".3f"), f(piezo and Q_INLET / piezo ** 1.5, ".2f"),
                     f(r.summary.get("particles_left_domain"), "d")])
    txt = ["## Spillway\n",
           f"`cases/spillway.yaml` (USACE-WES crest, Hd = {HD} m, inflow 0.1025 m/s), 2 ranks, "
           f"to {S['spillway_end']:g} s. Steady from t_s, the first time on a 0.1 s grid after "
           "which one second balances (`pmps.analysis.steady_balance`: the q_out gauge's mean "
           "within 2 % of q_in's, and within 4 % over each half second, the mean piezometric head of "
           "the two half seconds within 1 % of each other, the particles the outlet removed within 2 % of the inlet's "
           f"discharge {Q_INLET:.4g} m²/s); the figures of that second; the head 4 Hd upstream "
           "over Hd, as the highest particle reads it (`head`) and as the water's pressure "
           "does (`head_piezometric`), with C = q_in / H^1.5 for each (USACE, design head: "
           "2.22 m^0.5/s); cost = loop time per simulated second.\n",
           table(["l0 [mm]", "status", "particles", "steps", "wall [s]", "s per sim. s",
                  "t_s [s]", "q_out/q_in", "removed/inflow", "head/Hd", "C",
                  "piezometric/Hd", "C (piezometric)", "left domain"], rows)]
    txt.append(footnotes(runs))
    return "\n".join(txt)
