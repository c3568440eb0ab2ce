"""``python -m benchmarks`` (what launch/bench runs): options, sections, the report."""
from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
import traceback
import warnings

from . import __doc__ as PACKAGE_DOC
from .driver import Bench, log
from .report import header, write_report
from .sections import SECTIONS, sec_phases
from .settings import ROOT, SETTINGS


def main(argv=None):
    """Run the chosen sections and write DIR/report.md; returns the exit status."""
    warnings.filterwarnings("ignore", category=RuntimeWarning)   # nan figures print as a dash
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="launch/bench", description=PACKAGE_DOC.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_const", dest="preset", const="quick",
                   help="about 10 minutes on 2 cores (default)")
    g.add_argument("--full", action="store_const", dest="preset", const="full",
                   help="longer runs, one more resolution in each study")
    g.add_argument("--stress", action="store_const", dest="preset", const="stress",
                   help="the stress tests only (long)")
    g.add_argument("--spillway", action="store_const", dest="preset", const="spillway",
                   help="the spillway at 5 and 2.5 mm to 5 s (15 minutes on 2 cores)")
    g.add_argument("--impact", action="store_const", dest="preset", const="impact",
                   help="the dam break's impact on the far wall at 8, 4 and 2 mm to 1 s")
    ap.add_argument("--out", default=None, help="report directory (default runs/bench_PRESET)")
    ap.add_argument("--only", default=None,
                    help="comma-separated sections to run (debugging): " + ",".join(SECTIONS))
    ap.add_argument("--wait-quiet", type=float, default=30.0, metavar="S",
                    help="before each run wait up to S seconds while other processes keep the "
                         "cores busy (default 30; 0: never wait)")
    ap.add_argument("--wait-total", type=float, default=300.0, metavar="S",
                    help="at most S seconds of such waiting per invocation (default 300)")
    ap.add_argument("--setting", action="append", default=[], metavar="KEY=VALUE",
                    help="override one run length or size of the preset (YAML value), e.g. "
                         "--setting hydro_end=0.5 --setting 'dam_l0=[0.016,0.008]'; the "
                         "report lists the lengths used")
    args = ap.parse_args(argv)
    preset = args.preset or "quick"
    out = args.out or os.path.join(ROOT, "runs", f"bench_{preset}")
    settings = dict(SETTINGS[preset])
    import yaml
    for text in args.setting:
        key, _, value = text.partition("=")
        if key not in settings or not value:
            ap.error(f"--setting {text}: expected KEY=VALUE with KEY one of "
                     f"{', '.join(sorted(settings))}")
        v = yaml.safe_load(value)
        settings[key] = tuple(v) if isinstance(v, list) else v
    sections = list(settings["sections"])
    if args.only:
        want = [s.strip() for s in args.only.split(",") if s.strip()]
        bad = [s for s in want if s not in SECTIONS]
        if bad:
            ap.error(f"--only: unknown section(s) {', '.join(bad)}")
        sections = [s for s in SECTIONS if s in want]
    started = datetime.datetime.now()
    t0 = time.monotonic()
    b = Bench(out, preset, settings, args.wait_quiet, args.wait_total)
    log(f"pmps benchmarks, preset {preset}, sections {', '.join(sections)} -> {b.out}")
    cmdline = ["launch/bench"] + argv
    head = header(cmdline, started)
    body = []
    for name in sections:
        log(f"== section {name}")
        try:
            body.append(SECTIONS[name](b))
        except Exception:  # noqa: BLE001 - a broken section must not lose the others
            tb = traceback.format_exc()
            log(f"section {name} failed:\n{tb}")
            body.append(f"## Section {name}: FAILED in the runner\n\n```\n{tb}\n```\n")
        write_report(b, head, body, None, t0, sections, partial=True)
    if preset not in ("stress", "spillway", "impact") and (not args.only or set(sections) & {"headline", "hydro", "dam",
                                                                  "solver", "scaling"}):
        try:
            ph = sec_phases(b)
            if ph:
                # 'where the time goes' comes after the solver study and before scaling
                idx = sections.index("scaling") if "scaling" in sections else len(body)
                body.insert(idx, ph)
        except Exception:  # noqa: BLE001
            body.append(f"## Where the time goes: FAILED in the runner\n\n```\n"
                        f"{traceback.format_exc()}\n```\n")
    path = write_report(b, head, body, time.monotonic() - t0, t0, sections)
    log(f"report: {path} ({len(b.figures)} plots); {time.monotonic() - t0:.0f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
