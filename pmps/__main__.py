"""Command line:  python -m pmps CASE.yaml [--out DIR] [--set KEY=VALUE ...] [PETSc options]

    mpirun -n 2 python -m pmps cases/hydrostatic.yaml --set time.end=0.5 -ppe_ksp_monitor
    mpirun -n 2 python -m pmps cases/hydrostatic.yaml --restart --set time.end=2  # go on
    python -m pmps keys            # the case-file reference
    python -m pmps check CASE.yaml # validate a case and print its particle counts
    python -m pmps plot RUN [RUN ...] [--times 0.5,1.0]   # PNG plots of run directories

Options that start with a single dash and are not pmps's own go to PETSc.  A bad case
prints one line naming the key and exits with status 2; nothing is written.
"""
from __future__ import annotations

import argparse
import os
import sys


def _parser():
    ap = argparse.ArgumentParser(
        prog="pmps", description="Parallel MPS solver for free-surface flow.",
        epilog="Other options starting with '-' are PETSc options, e.g. -ppe_ksp_monitor "
               "-ppe_pc_type gamg.  'python -m pmps keys' prints the case-file reference.")
    ap.add_argument("case", help="case file (YAML), or 'keys' / 'check CASE'")
    ap.add_argument("--out", help="run directory (default runs/<case name>)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a case key, e.g. --set time.end=0.5 (repeatable)")
    ap.add_argument("--restart", action="store_true",
                    help="go on from the last frame in the run directory (after a crash, a "
                         "job's time limit, or with a later time.end), appending to its files")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    ap.add_argument("--debug", action="store_true", help="full tracebacks on errors")
    return ap


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["plot"]:
        from .plot import main as plot_main
        return plot_main(argv[1:])
    if argv[:1] == ["keys"]:
        from .case import reference
        sys.stdout.write(reference())
        return 0
    check = argv[:1] == ["check"]
    if check:
        argv = argv[1:]
    args, rest = _parser().parse_known_args(argv)
    # PETSc options are '-name [value]'; a word before the first of them is a mistake
    stray = rest[:1] if rest and not rest[0].startswith("-") else []
    from .case import CaseError, load
    from . import ppe
    ppe.init_petsc(rest)   # before anything imports PETSc
    from .parallel import Distributor
    dist = Distributor()
    root = dist.rank == 0
    try:
        if stray:
            raise CaseError(f"unexpected argument {stray[0]!r} (PETSc options start with '-')")
        case = load(args.case, args.set)
        from . import geometry
        x, kind, _ = geometry.generate(case)   # geometry errors are case errors too
    except CaseError as e:
        if root:
            print(f"pmps: case error: {e}", file=sys.stderr)
        return 2
    if check:
        if root:
            from .particles import KIND_NAMES
            counts = {name: int((kind == k).sum()) for k, name in KIND_NAMES.items()}
            print(f"pmps: {args.case} is valid: d = {case.dim}, l0 = {case.l0} m, particles {counts}")
        return 0
    from .run import COLLECTIVE_ERRORS, RestartError, Run
    dist.axis = case.parallel.axis
    out = args.out or os.path.join("runs", case.name)
    try:
        try:
            run = Run(case, out, dist, quiet=args.quiet, restart=args.restart)
        except RestartError as e:
            if root:
                print(f"pmps: {e}", file=sys.stderr)
            return 2
        if root and not args.quiet:
            n = run.n_initial
            print(f"pmps: {case.name}: {n['fluid']} fluid, {n['wall']} wall, {n['dummy']} dummy "
                  f"particles on {dist.size} rank(s), to t = {case.time.end:g} s -> {out}", flush=True)
        r = run.restarted_from
        if r and r["time"] >= case.time.end - 1e-12:
            if root:
                print(f"pmps: {out} is already at t = {r['time']:.6g} s, time.end = "
                      f"{case.time.end:g} s: nothing to do (--set time.end=... to go on)",
                      flush=True)
            return 0
        if root and not args.quiet:
            if r:
                print(f"pmps: restarting from the frame at t = {r['time']:.6g} s (step "
                      f"{r['step']})", flush=True)
        run.run()
    except COLLECTIVE_ERRORS as e:
        if root:
            print(f"pmps: run stopped: {e}", file=sys.stderr)
            print(f"pmps: what was written so far is in {out}", file=sys.stderr)
        if args.debug:
            raise
        return 1
    except Exception:
        import traceback
        traceback.print_exc()
        sys.stderr.flush()
        if dist.size > 1:
            dist.abort(1)
        return 1
    if root and not args.quiet:
        st = run.stepper
        print(f"pmps: done: {st.step_count} steps to t = {st.t:.4g} s in {run.wall_time:.1f} s "
              f"(mean PPE iterations {sum(st.ppe_iterations) / max(1, len(st.ppe_iterations)):.1f}); "
              f"output in {out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
