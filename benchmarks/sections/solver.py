"""Solver study: PETSc option sets on the dam break and the still tank."""
from __future__ import annotations

from ..driver import sh
from ..fmt import f, mm, table, tag
from ..plots import plot_solver
from ..report import footnotes
from ..settings import DAM, HYDRO, HYDRO_SETS, PY, SOLVER_SETS


def pmps_has_key(key):
    """Whether this pmps knows a case key (``python -m pmps keys``; no PETSc import)."""
    out = sh([PY, "-m", "pmps", "keys"])
    return f"`{key}`" in out


def sec_solver(b):
    """Every option set on each case; iterations as l0 halves; a plot."""
    S = b.S
    cases = [("dam break, 8 mm", DAM, ["particles.l0=0.008", f"time.end={S['solver_dam_end']:g}"],
              "dam_8mm")]
    for l0 in S["solver_hydro_l0"]:
        cases.append((f"tank, {mm(l0)} mm", HYDRO,
                      [f"particles.l0={l0:g}", f"time.end={S['solver_hydro_end']:g}", *HYDRO_SETS],
                      f"tank_{tag(l0)}"))
    sets_ = [(n, o, []) for n, o in SOLVER_SETS]
    warm = pmps_has_key("solver.warm_start")
    if warm:
        sets_.append(("default + warm start", [], ["solver.warm_start=true"]))
        warm_set = len(sets_) - 1
    if pmps_has_key("solver.reuse_preconditioner"):
        sets_.append(("BoomerAMG, preconditioner kept 5 steps", ["-ppe_pc_type", "hypre"],
                      ["solver.reuse_preconditioner=5"]))
    out = {}
    txt = [
        "## Solver study (PETSc options only)\n",
        f"Each option set is given on the command line only (no code change). Dam break at "
        f"8 mm to {S['solver_dam_end']:g} s; still tank to {S['solver_hydro_end']:g} s "
        f"({int(round(S['solver_hydro_end'] / 1e-3))} steps). 2 ranks. PETSc's ICC has no "
        "parallel (MPIAIJ) implementation: where it fails on 2 ranks it is rerun on 1 rank, "
        "beside a 1-rank run of the default for comparison (rows marked **1 rank**). Solve "
        "time per step = phase_time_s.solve / steps (it includes creating the matrix, the "
        "KSP and the preconditioner set-up, which pmps redoes every step unless "
        "`solver.reuse_preconditioner` says otherwise); share = solve / loop wall time.\n",
    ]
    if warm:
        txt.append("Warm start: this pmps has the case key `solver.warm_start` (start the KSP "
                   "from the previous pressures); its row uses the default PETSc options with "
                   "`--set solver.warm_start=true`. Every other row starts each solve from "
                   "zero.\n")
    else:
        txt.append("Warm-starting the solve from the previous step's pressure is not "
                   "implemented in pmps yet: every solve starts from zero.\n")
    for label, case, sets, key in cases:
        rows = []

        def row(sname, r, extra_status=""):
            solve = r.phase("solve")
            per = solve / r.steps if r.ok and solve is not None and r.steps else None
            share = solve / r.wall if r.ok and solve is not None and r.wall else None
            rows.append([sname, r.status_cell() + extra_status,
                         f(r.ppe() if r.ok else None, ".1f"),
                         f(r.ppe("max") if r.ok else None, "d"),
                         f(per * 1e3 if per is not None else None, ".2f"),
                         f(share * 100 if share is not None else None, ".0f"), r.wall_cell()])

        for si, (sname, opts, extra) in enumerate(sets_):
            r = b.run(f"solver_{key}_{si}", case, sets + extra, ranks=2, petsc=opts)
            if not r.ok and "icc" in opts:
                why = f" (on 2 ranks: {r.status_line[:160]})"
                r1 = b.run(f"solver_{key}_{si}_1rank", case, sets + extra, ranks=1, petsc=opts)
                d1 = b.run(f"solver_{key}_0_1rank", case, sets, ranks=1, petsc=sets_[0][1])
                out[(key, si)] = r1
                out[(key, "default_1rank")] = d1
                row(sname + " — **1 rank**", r1, why)
                row(sets_[0][0] + " — **1 rank**", d1)
            else:
                out[(key, si)] = r
                row(sname, r)
        txt.append(f"### {label} ({'`' + ' '.join('--set ' + s for s in sets) + '`'})\n")
        txt.append(table(["option set", "status", "mean its", "max its", "solve [ms/step]",
                          "share of step [%]", "wall [s]"], rows))
    # AMG iterations as l0 halves
    lines = ["### Iterations as l0 halves (still tank)\n"]
    for si in [0, 1, 2, 3] + ([warm_set] if warm else []):
        sname = sets_[si][0]
        parts, prev = [], None
        for l0 in S["solver_hydro_l0"]:
            r = out.get((f"tank_{tag(l0)}", si))
            its = r.ppe() if r and r.ok else None
            if its is None:
                parts.append(f"{mm(l0)} mm: failed")
            elif prev:
                parts.append(f"{mm(l0)} mm: {its:.2f} (×{its / prev:.2f})")
            else:
                parts.append(f"{mm(l0)} mm: {its:.2f}")
            prev = its
        lines.append(f"- {sname}: mean iterations per step: " + "; ".join(parts))
    lines.append("\n(×: growth over the previous, twice as coarse lattice; a mesh-independent "
                 "preconditioner keeps it near ×1; unpreconditioned CG would grow about ×2.)\n")
    txt.append("\n".join(lines))
    txt.append(footnotes(out.values()))
    txt.append(plot_solver(b, out, sets_))
    b.solver = out
    b.solver_labels = {key: label for label, _, _, key in cases}
    return "\n".join(txt)
