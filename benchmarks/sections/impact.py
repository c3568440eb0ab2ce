"""The dam break's impact on the far wall (cases/dam_impact.yaml, issue 16) at each l0:
per far-wall probe and wall load the step-to-step jump at impact over the peak, the peak
and its time, the run-up plateau, the impulse; and how they change from one l0 to the
next (pmps.analysis.impact_figures).

Also a command of its own, on run directories made already:
    python -m benchmarks.impact RUN [RUN ...]      # coarse to fine
"""
from __future__ import annotations

import math
import os
import sys

import yaml

from pmps.analysis import impact_figures, read_probes

from ..fmt import f, mm, table, tag
from ..report import footnotes
from ..settings import B_SCALE, CASES

IMPACT = os.path.join(CASES, "dam_impact.yaml")
WINDOW = (0.25, 0.35)     # the impact: the surge reaches the far wall at 0.257-0.262 s
PLATEAU = (0.40, 0.60)    # the run-up: water standing on the wall, slowly draining
SMOOTH = 0.005            # the running mean of the smoothed peak and the noise [s]
# the targets: jump below 20 % of the peak; between the two finest l0 the peak
# within 10 %, its time within 2 %, plateaus, loads and impulses within 10 %
TARGETS = {"jump": 0.20, "peak": 0.10, "t_peak": 0.02, "plateau": 0.10, "impulse": 0.10}


def run_figures(run_dir):
    """(l0, {column: (unit scale, unit, figures)}) of one run: its probes in rho g 2a, its
    force monitors as written (N/m, N m/m)."""
    with open(os.path.join(run_dir, "case.yaml")) as fh:
        case = yaml.safe_load(fh)
    pr = read_probes(run_dir)
    cols = [(p["name"], B_SCALE, "ρg2a") for p in case.get("probes", [])]
    cols += [(m["name"], 1.0, "N m/m" if m.get("moment") else "N/m")
             for m in case.get("monitors", []) if m["type"] == "force"]
    out = {}
    for name, scale, unit in cols:
        if name in pr:
            out[name] = (scale, unit, impact_figures(pr["time"], pr[name], WINDOW, PLATEAU,
                                                     SMOOTH))
    return case["particles"]["l0"], out


def tables(dirs):
    """The report's two tables (Markdown) for run directories, coarse to fine."""
    runs = [run_figures(d) for d in dirs]
    rows = []
    for l0, figs in runs:
        for name, (s, unit, g) in figs.items():
            rows.append([mm(l0), name, unit, f(g["peak"] / s, ".3g"), f(g["t_peak"], ".4f"),
                         f(g["jump"], ".2f") + ("" if g["jump"] < TARGETS["jump"] else " ✗"),
                         f(g["peak_smooth"] / s, ".3g"), f(g["noise"] / s, ".3g"),
                         f(g["plateau"] / s, ".3g"), f(g["impulse"] / s, ".4g")])
    txt = [table(["l0 [mm]", "column", "unit", "peak", "t_peak [s]", "jump / peak",
                  f"peak of {SMOOTH * 1000:g} ms mean", "noise RMS", "plateau",
                  "impulse [unit × s]"], rows)]
    conv = []
    for (l0a, a), (l0b, b) in zip(runs, runs[1:]):
        for name in a:
            if name not in b:
                continue
            ga, gb = a[name][2], b[name][2]

            def rel(k, ga=ga, gb=gb):
                v = abs(ga[k] - gb[k]) / abs(gb[k]) if gb[k] else float("nan")
                return f(v, ".3f") + ("" if v <= TARGETS[k] else " ✗")
            conv.append([f"{mm(l0a)} → {mm(l0b)}", name, rel("peak"), rel("t_peak"),
                         rel("plateau"), rel("impulse")])
    if conv:
        txt.append(table(["l0 [mm]", "column", "|Δ peak| / peak", "|Δ t_peak| / t_peak",
                          "|Δ plateau| / plateau", "|Δ impulse| / impulse"], conv))
    orders = []
    for (l0a, a), (l0b, b), (l0c, c) in zip(runs, runs[1:], runs[2:]):
        for name in a:
            if name in b and name in c:
                g = [a[name][2], b[name][2], c[name][2]]
                orders.append([f"{mm(l0a)}, {mm(l0b)}, {mm(l0c)}", name] + [
                    f(richardson_order(*(x[k] for x in g), l0a / l0b), ".2f")
                    for k in ("peak", "t_peak", "plateau", "impulse")])
    if orders:
        txt.append("Observed order of each figure from its three values (Richardson: "
                   "log(|f1 − f2| / |f2 − f3|) / log(l0 ratio); — where the differences do "
                   "not shrink monotonically):\n")
        txt.append(table(["l0 [mm]", "column", "peak", "t_peak", "plateau", "impulse"], orders))
    return txt


def richardson_order(f1, f2, f3, ratio):
    """The observed order of a figure computed at three l0 in a constant ratio (coarse to
    fine), without an exact value; None unless the differences shrink."""
    d1, d2 = f1 - f2, f2 - f3
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or abs(d2) >= abs(d1):
        return None
    return math.log(abs(d1) / abs(d2)) / math.log(ratio)


def sec_impact(b):
    S = b.S
    runs = [b.run(f"impact_{tag(l0)}", IMPACT, [f"particles.l0={l0:g}",
                                                f"time.end={S['impact_end']:g}"], timed=False)
            for l0 in S["impact_l0"]]
    done = [r.dir for r in runs if r.ok]
    txt = ["## Impact on the far wall\n",
           f"`cases/dam_impact.yaml` (the K&O dam break, far-wall probes with 6 mm faces at "
           f"3, 15, 30, 80 mm, the far wall's load and moment about its foot), 2 ranks, to "
           f"{S['impact_end']:g} s, a probes.csv row every step. Impact window "
           f"{WINDOW[0]}-{WINDOW[1]} s: the peak (largest sample), its time, the largest "
           f"step-to-step change over the peak (target < {TARGETS['jump']:.0%}), the peak of "
           f"the {SMOOTH * 1000:g} ms running mean, the RMS about it, the integral over the "
           f"window (impulse); plateau: the mean over {PLATEAU[0]}-{PLATEAU[1]} s. Probes "
           "in ρg2a; ✗ marks a figure off the issue's target "
           "(`pmps.analysis.impact_figures`).\n"]
    if done:
        txt += tables(done)
    txt += [f"{r.name}: {r.status_line}\n" for r in runs if not r.ok]
    txt.append(footnotes(runs))
    return "\n".join(txt)


def main(argv):
    """``python -m benchmarks.impact RUN [RUN ...]``: the tables, printed."""
    if not argv:
        print("usage: python -m benchmarks.impact RUN [RUN ...]   (coarse to fine)",
              file=sys.stderr)
        return 2
    print("\n".join(tables(argv)))
    return 0
