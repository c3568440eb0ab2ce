"""pmps benchmark runner: drives pmps runs through mpirun (subprocess) and writes a
Markdown report with PNG plots.

    launch/bench [--quick | --full | --stress] --out DIR     (python -m benchmarks ...)

Every number in DIR/report.md is read from the files of a run made by this invocation
(DIR/runs/NAME); a failed run is a row marked FAILED, never an exception.  The package
never imports PETSc or mpi4py.  Modules: settings (presets, option sets, variants),
driver (runs, warm-ups, machine load), metrics, plots, report, sections/ (one module per
study), __main__ (the command line).
"""
