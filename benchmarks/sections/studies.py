"""Accuracy against cost (hydrostatic tank, dam break) and the scheme variants."""
from __future__ import annotations

from ..driver import log
from ..fmt import f, mm, table, tag
from ..metrics import dam_metrics, hydro_metrics, order
from ..plots import plot_dam_cost, plot_fronts, plot_hydro_cost
from ..report import footnotes
from ..settings import DAM, HYDRO, PRESETS, VARIANTS


def sec_hydro(b):
    """Still tank at each l0, both presets: probe and field error against cost."""
    S = b.S
    win = S["hydro_window"]
    res = {p: [] for p in PRESETS}
    for preset in PRESETS:
        for l0 in S["hydro_l0"]:
            r = b.run(f"hydro_{preset}_{tag(l0)}", HYDRO,
                      [f"particles.l0={l0:g}", f"time.end={S['hydro_end']:g}",
                       f"scheme.preset={preset}", "time.settle=0"], ranks=2)
            hydro_metrics(r, win)
            res[preset].append((l0, r))
    rows = []
    for preset in PRESETS:
        prev = None
        for l0, r in res[preset]:
            m = r.metrics
            o_mean = o_field = None
            if prev is not None:
                o_mean = order(prev[1].metrics.get("mean_err"), m.get("mean_err"), prev[0], l0)
                o_field = order(prev[1].metrics.get("field_rms_mean"), m.get("field_rms_mean"),
                                prev[0], l0)
            rows.append([preset, mm(l0), r.status_cell(), f(r.particles(), "d"),
                         f(r.steps if r.ok else None, "d"), r.wall_cell(),
                         f(m.get("mean_err"), ".4f"), f(m.get("probe_std"), ".4f"),
                         f(m.get("field_rms_mean"), ".4f"), f(m.get("max_fluid_speed"), ".3g"),
                         f(o_mean, "+.2f"), f(o_field, "+.2f")])
            prev = (l0, r)
    txt = [
        "## Accuracy against cost: hydrostatic tank\n",
        f"`cases/hydrostatic.yaml` (water 0.3 m deep, tank 0.6 m), 2 ranks, to "
        f"{S['hydro_end']:g} s. Figures from `hydrostatic_figures(run, depth=0.3, "
        f"window=({win[0]:g}, {win[1]:g}))`, all relative to ρgH: probe A mean error "
        "|mean − 1| and standard deviation over the window, field RMS of p − ρg(H − y) "
        "over all fluid particles averaged over the frames in the window (one frame's "
        "value varies between runs: the field oscillates); max fluid speed at the last frame "
        "[m/s]. Observed order = slope of log(error) against log(l0) from the previous "
        "(coarser) row; positive means the error falls as l0 falls.\n",
        table(["preset", "l0 [mm]", "status", "particles", "steps", "wall [s]", "|mean − 1|",
               "probe std", "field RMS", "max speed", "order |mean−1|", "order field RMS"],
              rows),
    ]
    txt.append(footnotes([r for p in PRESETS for _, r in res[p]]))
    txt.append(plot_hydro_cost(b, res))
    b.hydro = res
    return "\n".join(txt)


def sec_dam(b):
    """Dam break at each l0, both presets (the 4 mm rows may be the headline runs)."""
    S = b.S
    res = {p: [] for p in PRESETS}
    for preset in PRESETS:
        for l0 in S["dam_l0"]:
            head = (b.headline or {}).get(preset)
            if head is not None and abs(l0 - 0.004) < 1e-12 and S["dam_end"] == S["headline_end"]:
                # cases/dam_break_fine.yaml is cases/dam_break.yaml at l0 = 4 mm: the
                # headline run is this run
                log(f"  dam_{preset}_{tag(l0)}: the headline run (same case, same length)")
                b.reused.append(f"dam_{preset}_{tag(l0)} = {head.name}")
                res[preset].append((l0, head))
                continue
            r = b.run(f"dam_{preset}_{tag(l0)}", DAM,
                      [f"particles.l0={l0:g}", f"time.end={S['dam_end']:g}",
                       f"scheme.preset={preset}"], ranks=2)
            dam_metrics(r)
            res[preset].append((l0, r))
    rows = []
    for preset in PRESETS:
        prev = None
        for l0, r in res[preset]:
            m = r.metrics
            o = order(prev[1].metrics.get("front"), m.get("front"), prev[0], l0) if prev else None
            rows.append([preset, mm(l0), r.status_cell(), f(r.particles(), "d"),
                         f(r.steps if r.ok else None, "d"), r.wall_cell(),
                         f(m.get("front"), ".3f"), f(o, "+.2f"), f(m.get("height"), ".3f"),
                         f(m.get("noise_B"), ".4f"), f(m.get("density_drift"), ".4f"),
                         f(m.get("penetration"), "d"), f(m.get("lost"), "d")])
            prev = (l0, r)
    txt = [
        "## Accuracy against cost: dam break\n",
        f"`cases/dam_break.yaml --set particles.l0=X`, 2 ranks, to {S['dam_end']:g} s. Front "
        "RMS: Z = front/a against Martin & Moyce Table 2 (Z ≤ 3.9, unshifted); height RMS: "
        "H = η/2a against Martin & Moyce Table 6 (unshifted, reference points up to the end "
        "of the run); probe B noise: `high_pass_rms(t, B, 0.02)` over t ≤ 0.4 s / "
        "(ρ g 2a = 2864 Pa); volume: max |n*/n0 − 1| of the `density` monitor (t = 0 row "
        "skipped); wall penetrations: the largest number of fluid particles on or behind a "
        "wall's particle line in any step; lost: particles that left the domain.\n",
        table(["preset", "l0 [mm]", "status", "particles", "steps", "wall [s]", "front RMS",
               "order front", "height RMS", "B noise", "max |ρ−1|", "wall pen.", "lost"], rows),
    ]
    if b.reused:
        txt.append("The 4 mm rows are the headline runs (`cases/dam_break_fine.yaml` is "
                   "`cases/dam_break.yaml` at l0 = 4 mm, run to the same time): "
                   + ", ".join(b.reused) + ".\n")
    txt.append(footnotes([r for p in PRESETS for _, r in res[p]]))
    txt.append(plot_dam_cost(b, res))
    txt.append(plot_fronts(b, [(f"{p}, {mm(l0)} mm", r) for p in PRESETS for l0, r in res[p]],
                           "dam_fronts.png", "Dam break: surge fronts at every resolution"))
    b.dam = res
    return "\n".join(txt)


def sec_variants(b):
    """The 8 mm dam break on 1 rank with one scheme change each."""
    S = b.S
    rows, runs = [], []
    for i, (label, sets) in enumerate(VARIANTS):
        r = b.run(f"variant_{i:02d}_" + (sets[0].replace("=", "_").replace("scheme.", "")
                                         if sets else "base"),
                  DAM, ["particles.l0=0.008", f"time.end={S['variants_end']:g}"] + sets, ranks=1)
        dam_metrics(r)
        runs.append((label, r))
        m = r.metrics
        rows.append([label, r.status_cell(), r.wall_cell(), f(m.get("front"), ".3f"),
                     f(m.get("height"), ".3f"), f(m.get("noise_B"), ".4f"),
                     f(m.get("density_drift"), ".4f"), f(m.get("penetration"), "d"),
                     "no" if r.ok else "**yes**"])
    txt = [
        "## Variants the paper leaves open (dam break, 8 mm, 1 rank)\n",
        f"The improved preset (the case file's defaults, which include `clamp_negative: true` "
        f"and the compressibility on short times) "
        f"with one change each, l0 = 8 mm, to {S['variants_end']:g} s, **1 rank** each. "
        "Figures as in the dam-break study.\n",
        table(["variant", "status", "wall [s]", "front RMS", "height RMS", "B noise",
               "max |ρ−1|", "wall pen.", "blew up"], rows),
    ]
    txt.append(footnotes([r for _, r in runs]))
    b.variants = runs
    return "\n".join(txt)
