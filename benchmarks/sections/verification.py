"""Verification against exact solutions (cases/verify): each case at three resolutions,
its error and the observed order of convergence, the middle resolution also on 1 rank;
the still tank's and the dam break's orders beside them when those sections ran."""
from __future__ import annotations

import os

from ..fmt import f, mm, table, tag
from ..metrics import guarded, order
from ..report import footnotes
from ..settings import CASES, PRESETS

VERIFY = os.path.join(CASES, "verify")


def _figures(r):
    """The run's verification figures (pmps.analysis.verification_figures) into metrics:
    'error', the one figure per case the order is taken of, and the others."""
    from pmps.analysis import verification_figures
    if not os.path.exists(os.path.join(r.dir, "state.h5")):
        return r.metrics
    v = guarded(verification_figures, r.dir)
    if "error" in v and not isinstance(v.get("error"), float):
        r.metrics.update(v)
        return r.metrics
    if "errors" in v:                       # start-up flows: L2 / u_max at each time
        errs = v["errors"]
        r.metrics.update({f"e{t:g}": e for t, e in errs.items()})
        r.metrics["error"] = errs[max(errs)]
    elif "ab_error" in v:                   # the drop
        r.metrics.update(v)
        r.metrics["error"] = max(abs(v["a_error"]), abs(v["b_error"]))
    else:                                   # Taylor-Green
        r.metrics.update(v)
        r.metrics["error"] = abs(v["rate_error"])
    return r.metrics


def _study(b, name, l0s, sets, ranks=2):
    runs = []
    for l0 in l0s:
        r = b.run(f"verify_{name}_{tag(l0)}_{ranks}r", os.path.join(VERIFY, f"{name}.yaml"),
                  [f"particles.l0={l0:g}"] + list(sets), ranks=ranks)
        _figures(r)
        runs.append((l0, r))
    return runs


def _orders(runs):
    out, prev = [], None
    for l0, r in runs:
        out.append(order(prev[1].metrics.get("error"), r.metrics.get("error"), prev[0], l0)
                   if prev else None)
        prev = (l0, r)
    return out


def sec_verification(b):
    S = b.S
    studies = {
        "elliptical_drop": (S["verify_drop_l0"], []),
        "poiseuille": (S["verify_startup_l0"], [f"time.end={S['verify_startup_end']:g}"]),
        "couette": (S["verify_startup_l0"], [f"time.end={S['verify_startup_end']:g}"]),
        "taylor_green": (S["verify_tg_l0"], [f"time.end={S['verify_tg_end']:g}"]),
    }
    res, one = {}, {}
    for name, (l0s, sets) in studies.items():
        res[name] = _study(b, name, l0s, sets)
        mid = l0s[len(l0s) // 2]
        one[name] = _study(b, name, [mid], sets, ranks=1)[0]
    rows = []
    for name, runs in res.items():
        for (l0, r), o in zip(runs, _orders(runs)):
            m = r.metrics
            if name == "elliptical_drop":
                detail = (f"a {f(m.get('a_error'), '+.4f')}, b {f(m.get('b_error'), '+.4f')}, "
                          f"ab − 1 {f(m.get('ab_error'), '+.4f')}, p0 {f(m.get('p0_error'), '+.3f')}")
            elif name == "taylor_green":
                detail = (f"rate {f(m.get('rate'), '.4f')} vs {f(m.get('exact'), '.4f')} 1/s, "
                          f"KE(end) {f(m.get('ke_end_error'), '+.3f')}")
            else:
                detail = ", ".join(f"t={k[1:]}: {f(v, '.4f')}" for k, v in m.items()
                                   if k.startswith("e") and k[1:2].isdigit())
            rows.append([name, f"{l0:g}", r.status_cell(), f(r.particles(), "d"),
                         f(r.steps if r.ok else None, "d"), r.wall_cell(),
                         f(m.get("error"), ".4f"), f(o, "+.2f"), detail])
    inv = []
    for name, (l0, r1) in one.items():
        r2 = dict(res[name])[l0]
        e1, e2 = r1.metrics.get("error"), r2.metrics.get("error")
        inv.append([name, f"{l0:g}", f(e1, ".6f"), f(e2, ".6f"),
                    f(abs(e1 - e2) if e1 is not None and e2 is not None else None, ".1e")])
    txt = [
        "## Verification against exact solutions\n",
        "`cases/verify/*.yaml --set particles.l0=X`, 2 ranks (pmps/analysis.py "
        "`verification_figures`). Error: elliptical drop, the larger of |a/a_exact − 1| and "
        "|b/b_exact − 1| at the end (semi-axes from second moments; p0 the centre pressure "
        "against rho A² a² b²/(a² + b²)); Poiseuille and Couette, the RMS over the fluid of "
        "u_x − u_exact(y, t) / u_max at the last tabulated time of the run (the others in the "
        "last column; Morris et al. 1997 series); Taylor–Green, |rate / (4 nu k²) − 1| of the "
        "kinetic energy's fitted decay rate over the run. Order: slope of log(error) against "
        "log(l0) from the previous row.\n",
        table(["case", "l0 [m]", "status", "particles", "steps", "wall [s]", "error",
               "order", "figures"], rows),
        "\nThe middle resolution on 1 rank against 2 ranks (periodic axes, halo images):\n",
        table(["case", "l0 [m]", "error, 1 rank", "error, 2 ranks", "|difference|"], inv),
    ]
    # the still tank's and the dam break's orders, when those sections ran in this report
    side = []
    for label, study, key in (("still tank |probe mean − 1|", b.hydro, "mean_err"),
                              ("dam break front RMS", b.dam, "front")):
        for preset in PRESETS if study else ():
            runs = study.get(preset) or []
            errs = [(l0, r.metrics.get(key)) for l0, r in runs]
            os_ = [order(e0, e1, l0a, l0b) for (l0a, e0), (l0b, e1) in zip(errs, errs[1:])]
            side.append([f"{label} ({preset})", ", ".join(mm(l0) for l0, _ in errs) + " mm",
                         ", ".join(f(o, "+.2f") for o in os_)])
    for name, runs in res.items():
        side.append([name, ", ".join(f"{l0:g}" for l0, _ in runs) + " m",
                     ", ".join(f(o, "+.2f") for o in _orders(runs)[1:])])
    txt += ["\nObserved orders side by side (the still tank and the dam break from their "
            "sections of this report, when run):\n",
            table(["study", "resolutions", "orders"], side),
            "\nTaylor–Green's error at these l0 is the time step's (at l0 = 0.02 the rate is "
            "+1.8, +0.55, +0.02 % with dt_max 2, 1, 0.5 ms: docs/verification.md), so its "
            "order in l0 is no measure of the discretisation.\n"]
    txt.append(footnotes([r for runs in res.values() for _, r in runs] + list(
        r for _, r in one.values())))
    b.verification = res
    return "\n".join(txt)
