"""The report: header, footnotes, summary, and writing report.md."""
from __future__ import annotations

import os
import platform
import shlex
import subprocess
import time

import numpy as np

from .driver import loadavg, sh
from .fmt import f, mm, tag
from .settings import NOMINAL, PRESETS, PY, ROOT

DISTURBED_NOTE = ("† other processes (not started by this runner) competed for the cores this "
                  "run's ranks needed, by more than a quarter of a core on average (measured "
                  "from /proc/stat minus this runner's children): its time is inflated.\n")


def footnotes(results):
    """The † and ‡ footnotes of a section's runs (empty when none applies)."""
    results = list(results)
    return (DISTURBED_NOTE if any(r.ok and r.disturbed for r in results) else "") + notes(results)


def notes(results):
    """Footnotes (‡) for runs the runner had to rerun with a change."""
    out = [f"‡ {r.name}: {r.note}." for r in results if r.note]
    return ("\n".join(out) + "\n") if out else ""


def header(argv, started):
    """Command line, date, machine, versions, git revision, load average."""
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for ln in fh:
                if ln.startswith("model name"):
                    cpu = ln.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "unknown"
    try:
        with open("/proc/meminfo") as fh:
            for ln in fh:
                if ln.startswith("MemTotal"):
                    mem = f"{int(ln.split()[1]) / 1024 ** 2:.1f} GiB"
    except OSError:
        pass
    import h5py
    import numba
    petsc = sh([PY, "-c", "import petsc4py; petsc4py.init([]); from petsc4py import PETSc; "
                "v = PETSc.Sys.getVersion(); print('PETSc %d.%d.%d' % tuple(v), "
                "'/ petsc4py', petsc4py.__version__)"])
    mpi4py = sh([PY, "-c", "import mpi4py; print(mpi4py.__version__)"])
    mpirun = (sh(["mpirun", "--version"]).splitlines() or ["unknown"])[0]
    git = sh(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"])
    # nproc honours OMP_NUM_THREADS, which launch/env.sh pins to 1
    env = {k: v for k, v in os.environ.items() if not k.startswith("OMP_")}
    try:
        nproc = subprocess.run(["nproc"], capture_output=True, text=True, env=env).stdout.strip()
    except OSError:
        nproc = str(os.cpu_count())
    # Debian's h5py picks its MPI build only under mpirun: ask a 1-rank job
    h5mpi = sh(["mpirun", "-n", "1", PY, "-c",
                "import h5py; print('yes' if h5py.get_config().mpi else 'no')"])
    dirty = sh(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "pmps"])
    lines = [
        "# pmps benchmark report",
        "",
        f"- command: `{shlex.join(argv)}`",
        f"- date: {started.strftime('%Y-%m-%d %H:%M:%S')} (local time)",
        f"- machine: nproc {nproc}, {cpu}, {mem} memory, "
        f"{platform.system()} {platform.release()}",
        f"- versions: Python {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__}, {petsc}, mpi4py {mpi4py}, {mpirun}, "
        f"h5py {h5py.__version__} (HDF5 {h5py.version.hdf5_version}, "
        f"MPI build under mpirun: {h5mpi})",
        f"- pmps: git {git}" + (" with uncommitted changes under pmps/" if dirty else ""),
        f"- load average at the start (1, 5, 15 min): {loadavg()}",
        "",
    ]
    return "\n".join(lines) + "\n"


def lengths_text(b):
    """The run lengths of this invocation, and where the preset was cut."""
    S = b.S
    if b.preset == "stress":
        return (f"Run lengths of this preset (`--stress`): still tank {S['still_end']:g} s at "
                f"{mm(S['still_l0'])} mm; Courant study to {S['courant_end']:g} s; jittered "
                f"lattices and resized tanks {S['jitter_end']:g} s.\n")
    if "headline_end" not in S:     # a preset of one study (spillway, impact): its keys
        keys = "; ".join(f"{k} {v}" for k, v in S.items() if k not in ("sections", "timeout"))
        return f"Run lengths of this preset (`--{b.preset}`): {keys}.\n"
    return (
        f"Run lengths of this preset (`--{b.preset}`): headline to t = {S['headline_end']:g} s; "
        f"hydrostatic study to {S['hydro_end']:g} s (window {S['hydro_window'][0]:g}–"
        f"{S['hydro_window'][1]:g} s), l0 = {', '.join(mm(x) for x in S['hydro_l0'])} mm; "
        f"dam-break study to {S['dam_end']:g} s, l0 = {', '.join(mm(x) for x in S['dam_l0'])} mm; "
        f"variants to {S['variants_end']:g} s; solver study: dam break to "
        f"{S['solver_dam_end']:g} s, tank {S['solver_hydro_end']:g} s; scaling: "
        f"{S['scaling_end']:g} s at l0 = {mm(S['scaling_l0'])} mm, uneven splits "
        f"{S['split_end']:g} s at 10 mm.{cuts_text(b)}\n")


def cuts_text(b):
    """Where this preset's lengths differ from the issue's (NOMINAL)."""
    nom = NOMINAL.get(b.preset, {})
    diff = [f"{k} {b.S[k]} instead of {v}" for k, v in nom.items() if b.S.get(k) != v]
    if not diff:
        return ""
    return (" Cut (run lengths only, never the studies) so that the preset takes about 10 "
            "minutes on 2 cores: " + "; ".join(diff).replace("(", "[").replace(")", "]") + "."
            + (" At the headline's length the 4 mm dam-break rows are the headline runs."
               if b.S.get("dam_end") == b.S.get("headline_end") else ""))


def summary(b, elapsed):
    """The key numbers, failures, runs marked †, and how long the invocation took."""
    lines = ["## Summary\n"]
    h = b.headline
    if h:
        for p, r in h.items():
            if r.ok:
                m = r.metrics
                med = m.get("wall_median")
                lines.append(f"- Headline ({p}, 4 mm dam break to {b.S['headline_end']:g} s, "
                             f"2 ranks): {r.wall:.1f} s loop wall time{' †' if r.disturbed else ''}"
                             + (f" (median of {b.S['headline_repeats']}: {med:.1f} s)"
                                if med else "") + ", "
                             f"{r.steps} steps, {f(m.get('psps'), ',.0f')} particle-steps/s/core, "
                             f"front RMS {f(m.get('front'), '.3f')} (unshifted; "
                             f"{f(m.get('front_rms_shift'), '.3f')} at best shift "
                             f"ΔT = {f(m.get('front_shift'), '+.3f')}).")
            else:
                lines.append(f"- Headline ({p}): FAILED: {r.status}")
    if h:
        lines.append("- Codes in use today take 12–17 s for the headline run on two cores "
                     "(quoted from the issue, not measured here).")
    for attr, label, key, fmt in (("hydro", "Still tank |mean − 1|", "mean_err", ".4f"),
                                  ("dam", "Dam-break front RMS", "front", ".3f")):
        d = getattr(b, attr, None)
        if d:
            for p in PRESETS:
                parts = [f"{mm(l0)} mm {f(r.metrics.get(key), fmt)}" + ("" if r.ok else " (failed)")
                         for l0, r in d[p]]
                lines.append(f"- {label}, {p}: " + ", ".join(parts))
    v = b.variants
    if v:
        blown = [lab for lab, r in v if not r.ok]
        lines.append(f"- Variants: {len(v) - len(blown)} of {len(v)} finished"
                     + (f"; failed: {', '.join(blown)}" if blown else ""))
    sv = b.solver
    if sv:
        # set 1 is BoomerAMG forced (set 0, the default, switches from ICC to AMG by size)
        for k, what in ((1, "BoomerAMG (forced)"), (0, "the default solver")):
            its = []
            for l0 in b.S["solver_hydro_l0"]:
                r = sv.get((f"tank_{tag(l0)}", k))
                its.append(f"{mm(l0)} mm {f(r.ppe() if r and r.ok else None, '.1f')}")
            lines.append(f"- {what}, mean iterations per step (tank): " + ", ".join(its))
    sc = b.scaling
    if sc and sc[1].ok and sc[2].ok:
        sp = sc[1].wall / sc[2].wall
        lines.append(f"- Large still tank ({sc[1].particles()} particles): "
                     f"{f(sc[1].metrics.get('psps'), ',.0f')} particle-steps/s/core on 1 rank, "
                     f"{f(sc[2].metrics.get('psps'), ',.0f')} on 2")
        lines.append(f"- Strong scaling at {sc[1].particles()} particles: speed-up {sp:.2f} on "
                     f"2 ranks (efficiency {sp / 2 * 100:.0f}%)")
    sp = b.split
    if sp:
        okn = [n for n, r in sp.items() if r.ok]
        lines.append(f"- Uneven splits: runs on {', '.join(map(str, okn))} rank(s) finished")
    st = b.stress
    if st:
        blown = [lab for lab, r in st if not r.ok]
        lines.append(f"- Stress: {len(st) - len(blown)} of {len(st)} finished"
                     + (f"; failed: {'; '.join(blown)}" if blown else ""))
    failed = [r for r in b.results.values() if not r.ok and not r.name.startswith("warmup")]
    icc = [r.name for r in failed if r.name.startswith("solver_") and "-ppe_pc_type" in r.cmd
           and "icc" in r.cmd and r.ranks > 1]
    other = [r.name for r in failed if r.name not in icc]
    why = []
    if icc:
        why.append(f"{len(icc)} ICC on 2 ranks, expected: rerun on 1 rank")
    if other:
        why.append(", ".join(other))
    lines.append(f"- Runs: {sum(1 for r in b.results.values() if not r.name.startswith('warmup'))} "
                 f"reported ({len(failed)} failed{': ' + '; '.join(why) if why else ''}), "
                 f"plus {sum(1 for r in b.results.values() if r.name.startswith('warmup'))} "
                 "warm-up runs not reported")
    dist = [r.name for r in b.results.values()
            if r.ok and r.disturbed and not r.name.startswith("warmup")]
    lines.append(f"- Runs disturbed by other processes (†): {len(dist)}"
                 + (f" ({', '.join(dist)})" if dist else ""))
    lines.append(f"- This invocation took {elapsed / 60:.1f} min "
                 f"({elapsed:.0f} s, of which {b.waited:.0f} s waiting for a quiet machine)")
    return "\n".join(lines) + "\n"


def write_report(b, head, body, elapsed, t0, sections, partial=False):
    """Write DIR/report.md (atomically); ``partial``: the runner is still running."""
    el = elapsed if elapsed is not None else time.monotonic() - t0
    intro = [head, lengths_text(b)]
    if partial:
        intro.append("**Partial report: the runner is still running.**\n")
    intro.append(f"Sections: {', '.join(sections)}. Every number below is read from the "
                 "summary.json, probes.csv or state.h5 of a run made by this invocation "
                 "(directories under `runs/`, each with `command.txt`, `stdout.txt`, "
                 "`stderr.txt`), except the 12–17 s comparison figure, which is quoted "
                 "from the issue. Timed runs follow a warm-up run of their case and scheme "
                 "(numba compiles on first use); warm-ups are not reported. One pmps job "
                 "runs at a time.\n")
    text = "\n".join(intro) + "\n" + "\n".join(body) + "\n" + summary(b, el)
    path = os.path.join(b.out, "report.md")
    with open(path + ".tmp", "w") as fh:
        fh.write(text)
    os.replace(path + ".tmp", path)
    return path

