"""Stress tests: a long still tank, Courant sweeps, jittered lattices, resized tanks."""
from __future__ import annotations

from ..fmt import f, mm, table, tag
from ..metrics import dam_metrics, energy_metrics
from ..plots import plot_stress_energy
from ..report import footnotes
from ..settings import DAM, HYDRO, HYDRO_SETS


def sec_stress(b):
    """The stress runs: status, kinetic energy, penetrations, drift, losses."""
    S = b.S
    dens = "monitors=[{name: density, type: density}]"   # the tank case has no monitors
    runs = []
    runs.append((f"still tank {mm(S['still_l0'])} mm, {S['still_end']:g} s",
                 b.run("stress_still_20s", HYDRO, [f"particles.l0={S['still_l0']:g}",
                                                   f"time.end={S['still_end']:g}", dens,
                                                   *HYDRO_SETS])))
    for l0 in S["courant_l0"]:
        for c in S["courants"]:
            runs.append((f"dam break {mm(l0)} mm, courant {c:g}",
                         b.run(f"stress_dam_{tag(l0)}_c{c:g}".replace(".", "p"), DAM,
                               [f"particles.l0={l0:g}", f"time.courant={c:g}",
                                f"time.end={S['courant_end']:g}"])))
    for j in S["jitters"]:
        for seed in S["seeds"]:
            runs.append((f"still tank, jitter {j:g} l0, seed {seed}",
                         b.run(f"stress_jitter_{j:g}_seed{seed}".replace(".", "p"), HYDRO,
                               [f"particles.jitter={j:g}", f"particles.seed={seed}",
                                f"time.end={S['jitter_end']:g}", dens, *HYDRO_SETS])))
    runs.append(("tank resized to 1.2 m wide", b.run("stress_wide_tank", HYDRO, [
        "walls.0.upper=[1.2,0.4]", "fluid.0.upper=[1.2,0.3]", "domain.upper=[1.26,0.5]",
        f"time.end={S['shape_end']:g}", dens, *HYDRO_SETS])))
    runs.append(("tall narrow tank: 0.2 m wide, water 0.4 m deep", b.run("stress_tall_tank", HYDRO, [
        "walls.0.upper=[0.2,0.5]", "fluid.0.upper=[0.2,0.4]", "domain.upper=[0.26,0.6]",
        "probes.0.position=[0.1,0.0]", f"time.end={S['shape_end']:g}", dens, *HYDRO_SETS])))
    rows = []
    for label, r in runs:
        dam_metrics(r)
        energy_metrics(r)
        m = r.metrics
        s = r.summary
        ini, fin = s.get("particles_initial") or {}, s.get("particles_final") or {}
        lost = s.get("particles_left_domain")
        if ini and fin:
            lost_txt = f"{lost} (fluid {ini.get('fluid', 0)} → {fin.get('fluid', 0)})"
        else:
            lost_txt = f(lost, "d")
        first = s.get("particles_left_domain_first") or []
        if first:
            # where the first one left: the domain's top, over a wall, ...
            t0, _, x0, _ = first[0]
            lost_txt += f"; first at t = {t0:.3g} s, x = (" + ", ".join(f"{c:.3g}" for c in x0) + ")"
        rows.append([label, r.status_cell(), f(r.steps, "d"), r.wall_cell(),
                     f(m.get("ke_first"), ".3g"), f(m.get("ke_second"), ".3g"),
                     f(m.get("ke_ratio"), ".3g"), f(m.get("penetration"), "d"),
                     f(m.get("reflections"), "d"), f(m.get("density_drift"), ".4f"), lost_txt])
    txt = [
        "## Stress tests\n",
        "Default (improved) preset, 2 ranks. Kinetic energy KE = 0.5 ρ l0² Σ|u|² over "
        "fluid particles (kind 0), computed from the state.h5 frames [J per metre of depth]; "
        "'wall reflections': fluid particles put back through a wall surface by "
        "scheme.wall_reflection (summary.json). "
        "'KE drift' = max KE over the second half of the run / max over the first half "
        "(bounded: ≲ 1 for a tank at rest; a dam break's surge peaks early, so < 1 there). "
        "Volume drift = max |n*/n0 − 1| of the `density` monitor (added to the tank cases "
        "with `--set 'monitors=[{name: density, type: density}]'`). The tall narrow tank "
        "uses `--set walls.0.upper=[0.2,0.5] --set fluid.0.upper=[0.2,0.4] "
        "--set domain.upper=[0.26,0.6] --set probes.0.position=[0.1,0.0]`.\n",
        table(["run", "status", "steps", "wall [s]", "KE max 1st half", "KE max 2nd half",
               "KE drift", "max wall pen.", "wall reflections", "volume drift", "lost"], rows),
    ]
    txt.append(footnotes([r for _, r in runs]))
    txt.append(plot_stress_energy(b, runs))
    b.stress = runs
    return "\n".join(txt)
