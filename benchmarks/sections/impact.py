"""The dam break's impact on the far wall (cases/dam_impact.yaml, issue 16) at each l0:
per far-wall probe and wall load the step-to-step jump at impact over the peak, the peak
and its time, the run-up plateau, the impulse; and how they change from one l0 to the
next (pmps.analysis.impact_figures).  Each l0 runs on several lattices (unjittered and
jittered by 1e-6 l0): a single sample's peak moves from lattice to lattice by as much as
it does between l0, so convergence is judged on the lattices' mean, beside their range.

Also a command of its own, on run directories made already:
    python -m benchmarks.impact RUN [RUN ...]      # coarse to fine
    python -m benchmarks.impact R4,R4s1,R4s2 R2,R2s1,R2s2   # lattices of one l0 by commas
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np
import yaml

from pmps.analysis import impact_figures, read_probes

from ..fmt import f, mm, table, tag
from ..report import footnotes
from ..settings import B_SCALE, CASES

IMPACT = os.path.join(CASES, "dam_impact.yaml")
WINDOW = (0.25, 0.35)     # the impact: the surge reaches the far wall at 0.257-0.262 s
PLATEAU = (0.40, 0.60)    # the run-up: water standing on the wall, slowly draining
SMOOTH = 0.005            # the running mean of the smoothed peak and the noise [s]
JITTER = 1e-6             # the lattices' jitter, in l0 (round-off-level perturbations)
# the issue's targets: jump below 20 % of the peak; between the two finest l0 the peak
# within 10 %, its time within 2 %, plateaus, loads and impulses within 10 %
TARGETS = {"jump": 0.20, "peak": 0.10, "t_peak": 0.02, "plateau": 0.10, "impulse": 0.10}
FIGURES = ("peak", "t_peak", "t_rise", "jump", "peak_smooth", "noise", "plateau", "impulse")


def run_figures(run_dir):
    """(l0, lattice, {column: (unit scale, unit, figures)}) of one run: its probes in
    rho g 2a, its force monitors as written (N/m, N m/m); lattice: the jitter's seed, or
    None for the unjittered lattice."""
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
    parts = case["particles"]
    lattice = parts.get("seed") if parts.get("jitter") else None
    return parts["l0"], lattice, out


def ensemble(runs):
    """The lattices' figures of one l0 combined: {column: (scale, unit, mean figures,
    their range (max - min) over |mean|, the largest jump)} over the runs that have it."""
    out = {}
    for name in runs[0][2]:
        figs = [r[2][name][2] for r in runs if name in r[2]]
        scale, unit = runs[0][2][name][:2]
        mean = {k: float(np.mean([g[k] for g in figs])) for k in FIGURES}
        spread = {k: float(np.ptp([g[k] for g in figs]) / abs(mean[k])) if mean[k] else float("nan")
                  for k in FIGURES}
        out[name] = (scale, unit, mean, spread, max(g["jump"] for g in figs))
    return out


def _mark(v, k):
    """' ✗' where v is off the target k: a jump must be below it, the rest within it
    (none where v is nan: a run too short for the plateau)."""
    ok = math.isnan(v) or (v < TARGETS[k] if k == "jump" else v <= TARGETS[k])
    return "" if ok else " ✗"


def tables(groups):
    """The report's tables (Markdown) for run directories: ``groups``, coarse to fine,
    each the runs of one l0 (one per lattice)."""
    groups = [[run_figures(d) for d in g] for g in groups]
    rows = []
    for runs in groups:
        for l0, lattice, figs in runs:
            for name, (s, unit, g) in figs.items():
                rows.append([mm(l0), "—" if lattice is None else str(lattice), name, unit,
                             f(g["peak"] / s, ".3g"), f(g["t_peak"], ".4f"),
                             f(g["t_rise"], ".4f"),
                             f(g["jump"], ".2f") + _mark(g["jump"], "jump"),
                             f(g["peak_smooth"] / s, ".3g"), f(g["noise"] / s, ".3g"),
                             f(g["plateau"] / s, ".3g"), f(g["impulse"] / s, ".4g")])
    txt = [table(["l0 [mm]", "lattice", "column", "unit", "peak", "t_peak [s]", "t_rise [s]",
                  "jump / peak",
                  f"peak of {SMOOTH * 1000:g} ms mean", "noise RMS", "plateau",
                  "impulse [unit × s]"], rows)]
    means = [(runs[0][0], len(runs), ensemble(runs)) for runs in groups]
    several = any(n > 1 for _, n, _ in means)
    if several:
        ens = []
        for l0, n, figs in means:
            for name, (s, unit, m, sp, jmax) in figs.items():
                ens.append([mm(l0), str(n), name, f"{f(m['peak'] / s, '.3g')} ({sp['peak']:.0%})",
                            f"{f(m['t_peak'], '.4f')} ({sp['t_peak']:.1%})",
                            f"{f(m['t_rise'], '.4f')} ({sp['t_rise']:.1%})",
                            f"{f(m['jump'], '.2f')}{_mark(m['jump'], 'jump')} / "
                            f"{f(jmax, '.2f')}{_mark(jmax, 'jump')}",
                            f(m["plateau"] / s, ".3g"), f(m["impulse"] / s, ".4g")])
        txt.append("Over the lattices of each l0: the mean (in brackets the range, max − "
                   "min, over the mean), and for the jump the mean / the largest:\n")
        txt.append(table(["l0 [mm]", "lattices", "column", "peak", "t_peak [s]", "t_rise [s]",
                          "jump / peak", "plateau", "impulse"], ens))
    conv = []
    for (l0a, _, a), (l0b, _, b) in zip(means, means[1:]):
        for name in a:
            if name not in b:
                continue
            ga, gb = a[name][2], b[name][2]

            def rel(k, ga=ga, gb=gb):
                v = abs(ga[k] - gb[k]) / abs(gb[k]) if gb[k] else float("nan")
                return f(v, ".3f") + (_mark(v, k) if k in TARGETS else "")
            conv.append([f"{mm(l0a)} → {mm(l0b)}", name, rel("peak"), rel("t_peak"),
                         rel("t_rise"), rel("plateau"), rel("impulse")])
    if conv:
        if several:
            txt.append("From one l0 to the next, of the lattices' means:\n")
        txt.append(table(["l0 [mm]", "column", "|Δ peak| / peak", "|Δ t_peak| / t_peak",
                          "|Δ t_rise| / t_rise", "|Δ plateau| / plateau",
                          "|Δ impulse| / impulse"], conv))
    orders = []
    for (l0a, _, a), (l0b, _, b), (l0c, _, c) in zip(means, means[1:], means[2:]):
        for name in a:
            if name in b and name in c:
                g = [a[name][2], b[name][2], c[name][2]]
                orders.append([f"{mm(l0a)}, {mm(l0b)}, {mm(l0c)}", name] + [
                    f(richardson_order(*(x[k] for x in g), l0a / l0b), ".2f")
                    for k in ("peak", "t_peak", "t_rise", "plateau", "impulse")])
    if orders:
        txt.append("Observed order of each figure from its three values (Richardson: "
                   "log(|f1 − f2| / |f2 − f3|) / log(l0 ratio); — where the differences do "
                   "not shrink monotonically):\n")
        txt.append(table(["l0 [mm]", "column", "peak", "t_peak", "t_rise", "plateau", "impulse"],
                         orders))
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
    seeds = S.get("impact_seeds", (None,))
    runs = {}
    for l0 in S["impact_l0"]:
        for seed in seeds:
            sets = [f"particles.l0={l0:g}", f"time.end={S['impact_end']:g}"]
            if seed is not None:
                sets += [f"particles.jitter={JITTER:g}", f"particles.seed={seed}"]
            name = f"impact_{tag(l0)}" + ("" if seed is None else f"_s{seed}")
            runs.setdefault(l0, []).append(b.run(name, IMPACT, sets, timed=False))
    done = [[r.dir for r in rs if r.ok] for rs in runs.values()]
    done = [g for g in done if g]
    lattices = ("the unjittered lattice" if seeds == (None,) else
                f"{len(seeds)} lattices (" + ", ".join(
                    "unjittered" if s is None else f"seed {s}" for s in seeds) +
                f"; jitter {JITTER:g} l0)")
    txt = ["## Impact on the far wall\n",
           f"`cases/dam_impact.yaml` (the K&O dam break, far-wall probes with 6 mm faces at "
           f"3, 15, 30, 80 mm, the far wall's load and moment about its foot), 2 ranks, to "
           f"{S['impact_end']:g} s, a probes.csv row every step, each l0 on {lattices}. "
           f"Impact window "
           f"{WINDOW[0]}-{WINDOW[1]} s: the peak (largest sample), its time, the first time "
           "it reaches 90 % of the peak (t_rise, the rise's end), the largest "
           f"step-to-step change over the peak (target < {TARGETS['jump']:.0%}), the peak of "
           f"the {SMOOTH * 1000:g} ms running mean, the RMS about it, the integral over the "
           f"window (impulse); plateau: the mean over {PLATEAU[0]}-{PLATEAU[1]} s. Probes "
           "in ρg2a; ✗ marks a figure off the issue's target "
           "(`pmps.analysis.impact_figures`).\n"]
    if done:
        txt += tables(done)
    all_runs = [r for rs in runs.values() for r in rs]
    txt += [f"{r.name}: {r.status_line}\n" for r in all_runs if not r.ok]
    txt.append(footnotes(all_runs))
    return "\n".join(txt)


def main(argv):
    """``python -m benchmarks.impact RUN [RUN ...]``: the tables, printed; runs of one l0
    on several lattices joined by commas."""
    if not argv:
        print("usage: python -m benchmarks.impact RUN[,RUN...] [RUN[,RUN...] ...]   "
              "(coarse to fine; the lattices of one l0 joined by commas)", file=sys.stderr)
        return 2
    print("\n".join(tables([a.split(",") for a in argv])))
    return 0
