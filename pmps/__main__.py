"""Command line:  python -m pmps CASE.yaml [--out DIR] [--set KEY=VALUE ...] [PETSc options]

    mpirun -n 2 python -m pmps cases/hydrostatic.yaml --set time.end=0.5 -ppe_ksp_monitor
    mpirun -n 2 python -m pmps cases/hydrostatic.yaml --restart --set time.end=2  # go on
    python -m pmps keys            # the case-file reference
    python -m pmps check CASE.yaml # validate a case and print its particle counts
    python -m pmps plot RUN [RUN ...] [--times 0.5,1.0]   # PNG plots of run directories

Options that start with a single dash go to PETSc: each must be one PETSc uses in this
run (checked, with the case's solver.options, by setting the solvers up on a tiny matrix
before anything is written); an unknown --option is an error.  A bad case or option
prints one line naming it and exits with status 2; nothing is written.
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
    ap.add_argument("--force", action="store_true",
                    help="replace the run in the run directory (its files are removed first); "
                         "without it, or --restart, a directory holding a run is refused")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    ap.add_argument("--debug", action="store_true", help="full tracebacks on errors")
    ap.add_argument("--max-particles", type=int, metavar="N",
                    help="refuse a case of more than N particles (estimated before any is made)")
    return ap


def _split_options(rest):
    """The PETSc options among the words argparse did not know, and the first unknown
    --option (None if none): a word of two dashes is never PETSc's here."""
    for w in rest:
        if w.startswith("--") and len(w) > 2:
            return [x for x in rest if not x.startswith("--")], w
    return rest, None


def _unknown_option(word):
    import difflib
    own = [a for act in _parser()._actions for a in act.option_strings
           if a.startswith("--") and a != "--help"]
    near = difflib.get_close_matches(word.split("=")[0], own, n=1)
    return (f"unknown option {word}" + (f" (did you mean {near[0]}?)" if near else "")
            + " (pmps's options: " + ", ".join(own) + "; PETSc options have one dash)")


def _check_petsc(case, dist, given):
    """Set the run's solvers up from the options on a tiny matrix (pmps.ppe.check_options):
    CaseError naming an option PETSc refuses or does not use."""
    from . import ppe
    from .case import CaseError
    from .stages.gradients import Balanced
    solvers = [(case.solver.prefix, case.solver.options, "pressure")]
    hints = {Balanced.prefix: "options of the balanced gradient's solve, scheme.gradient: "
                              f"balanced; this case's is {case.scheme.gradient}"}
    if case.scheme.gradient == "balanced":
        solvers.append((Balanced.prefix, Balanced.options, "balanced-gradient"))
        hints = {}
    ours = [(case.solver.prefix + k, None if v is None else ppe._opt(v), f"solver.options.{k}")
            for k, v in case.solver.options.items()]
    try:
        ppe.check_options(dist.comm_for_petsc(), solvers, given, ours, hints)
    except ppe.OptionError as e:
        raise CaseError(str(e)) from None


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
    rest, unknown = _split_options(rest)
    from .case import CaseError, load
    from .io.rundir import RunDirError
    from . import ppe
    ppe.init_petsc(rest)   # before anything imports PETSc
    from .parallel import Distributor
    dist = Distributor()
    root = dist.rank == 0
    rundir = None
    try:
        if unknown:
            raise CaseError(_unknown_option(unknown))
        try:   # PETSc options are '-name [value]'; another word is a mistake
            given = ppe.command_line_options(rest)
        except ValueError as e:
            raise CaseError(f"unexpected argument {str(e)!r} (PETSc options start with "
                            "'-')") from None
        case = load(args.case, args.set)
        from . import sizing
        _, need = sizing.check(case, dist.size, args.max_particles)   # before any particle
        _check_petsc(case, dist, given)
        if not check:     # the directory is claimed before any particle is made
            rundir = _claim(args, case, dist)
        from . import geometry
        x, kind, _ = geometry.generate(case)   # geometry errors are case errors too
    except CaseError as e:
        if rundir is not None:
            rundir.abandon()
        if root:
            print(f"pmps: case error: {e}", file=sys.stderr, flush=True)
        return _leave(dist, 2)
    except RunDirError as e:
        if root:
            print(f"pmps: {e}", file=sys.stderr, flush=True)
        return _leave(dist, 2)
    if check:
        if root:
            from .particles import KIND_NAMES
            counts = {name: int((kind == k).sum()) for k, name in KIND_NAMES.items()}
            print(f"pmps: {args.case} is valid: d = {case.dim}, l0 = {case.l0} m, particles "
                  f"{counts}, about {need / 2 ** 20:.0f} MiB per rank on {dist.size} rank(s)")
        return 0
    try:
        return _run(args, case, dist, rundir)
    finally:
        rundir.release()


def _claim(args, case, dist):
    """The run directory, claimed (RunDirError when it cannot be used)."""
    from .io.rundir import RunDirError, claim, default_out
    if args.restart and args.force:
        raise RunDirError("--restart goes on from the run in the directory, --force replaces "
                          "it: give one of them")
    out = args.out or default_out(case.name)
    rd = claim(out, dist, restart=args.restart, force=args.force)
    if dist.rank == 0 and rd.stale:
        h = rd.stale
        print(f"pmps: {out}: the lock of a run that ended without releasing it (pid "
              f"{h[1] if len(h) > 1 else '?'}) was taken over", file=sys.stderr, flush=True)
    return rd


def _leave(dist, code):
    """Every rank returns ``code`` together (after an error all ranks agree on): rank 0's
    line is out before mpirun sees a non-zero exit and ends the others."""
    sys.stderr.flush()
    dist.barrier()
    return code


def _run(args, case, dist, rundir):
    from .run import COLLECTIVE_ERRORS, Interrupted, RestartError, Run, StopSignals
    root = dist.rank == 0
    out = rundir.path
    dist.axis = case.parallel.axis
    stop = StopSignals().install()    # from here SIGINT/SIGTERM end the run cleanly
    run = None
    try:
        try:
            run = Run(case, out, dist, quiet=args.quiet, restart=args.restart)
        except RestartError as e:
            if root:
                print(f"pmps: {e}", file=sys.stderr, flush=True)
            return _leave(dist, 2)
        if args.force and rundir.existing:
            rundir.clear()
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
        run.run(stop)
    except COLLECTIVE_ERRORS as e:
        note = f"; {run.write_error}" if run is not None and run.write_error else ""
        if root:
            if isinstance(e, Interrupted):
                print(f"pmps: {e} (the run so far is in {out}){note}", file=sys.stderr)
            else:
                print(f"pmps: run stopped: {e} (what was written so far is in {out}){note}",
                      file=sys.stderr)
        if args.debug:
            raise
        return _leave(dist, 128 + e.signum if isinstance(e, Interrupted) else 1)
    except Exception as e:   # raised on this rank alone: the others may be in a collective
        if args.debug:
            import traceback
            traceback.print_exc()
        if run is not None and run.status.startswith("failed at"):
            what = run.status
            what += f"; {run.write_error}" if run.write_error else f" (summary.json in {out})"
        else:
            what = f"failed before the first step: rank {dist.rank}: {type(e).__name__}: {e}"
        print(f"pmps: {what}" + ("" if args.debug else "  [--debug: traceback]"),
              file=sys.stderr, flush=True)
        if root:
            rundir.release()
        sys.stdout.flush()
        sys.stderr.flush()
        if dist.size > 1:
            dist.abort(1)
        os._exit(1)   # no clean-up at exit: it would retry what failed (HDF5 may crash)
    finally:
        stop.restore()
    if run.write_error:
        if root:
            print(f"pmps: run finished, but {run.write_error}", file=sys.stderr)
        return _leave(dist, 1)
    if root and not args.quiet:
        st = run.stepper
        print(f"pmps: done: {st.step_count} steps to t = {st.t:.4g} s in {run.wall_time:.1f} s "
              f"(mean PPE iterations {sum(st.ppe_iterations) / max(1, len(st.ppe_iterations)):.1f}); "
              f"output in {out}", flush=True)
    return 0

if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:    # Ctrl-C before the run's own handler is installed
        print("pmps: interrupted before the run started", file=sys.stderr)
        sys.exit(130)
