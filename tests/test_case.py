"""Case files: validation (pmps.case.load / from_dict) and the command line's case errors.

A bad case must give exit status 2, one line on stderr ``pmps: case error: ...`` that
names the key or place, no traceback, and no run directory.  The bad cases are small
edits of one valid case: a tank 0.1 m wide with water 0.05 m deep at l0 = 0.01 m, laid
out like cases/hydrostatic.yaml.
"""
import copy
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from pmps import case as C
from pmps.case import CaseError, from_dict, load

ROOT = Path(__file__).resolve().parents[1]
_VENV_PY = ROOT / ".venv" / "bin" / "python"
PYTHON = str(_VENV_PY) if _VENV_PY.exists() else sys.executable
HYDROSTATIC = ROOT / "cases" / "hydrostatic.yaml"
DAM_BREAK = ROOT / "cases" / "dam_break.yaml"

BASE = {
    "name": "small_tank",
    "domain": {"lower": [-0.06, -0.06], "upper": [0.16, 0.12]},
    "particles": {"l0": 0.01},
    "fluid": [{"lower": [0.0, 0.0], "upper": [0.1, 0.05]}],
    "walls": [{"type": "rectangle", "lower": [0.0, 0.0], "upper": [0.1, 0.08], "open_top": True}],
    "physics": {"density": 1000.0, "viscosity": 1.0e-6, "gravity": [0.0, -9.81]},
    "scheme": {"kernel": "mps", "re_n": 2.1, "re_lap": 4.0, "wall_model": "dummy",
               "source": "original", "relaxation": 0.2, "surface_beta": 0.97,
               "gradient": "original", "clamp_negative": True, "collision": True,
               "collision_distance": 0.5, "restitution": 0.2},
    "time": {"end": 0.1, "courant": 0.2, "dt_max": 1.0e-3},
    "output": {"interval": 0.05, "progress": 0},
    "probes": [{"name": "A", "position": [0.05, 0.0]}],
}


def base():
    return copy.deepcopy(BASE)


def write_case(tmp_path, raw, name="case.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def pmps_cli(*args):
    return subprocess.run([PYTHON, "-m", "pmps", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


# ---------------------------------------------------------------------------
# The bad-input classes: (id, edit of the case dict, extra command-line args, substring)
# ---------------------------------------------------------------------------
def _set(path, value):
    def edit(raw):
        node = raw
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return edit


def _delete(path):
    def edit(raw):
        node = raw
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return edit


def _polyline_without_points(raw):
    raw["walls"] = [{"type": "polyline", "fluid_side": "left"}]


# schema errors, raised by pmps.case itself (also checked through from_dict below)
SCHEMA_ERRORS = [
    ("unknown-top-level-key", _set(["colour"], "blue"), "colour"),
    ("unknown-key-in-section", _set(["time", "endd"], 1.0), "time.endd"),
    ("wrong-type", _set(["time", "end"], "soon"), "time.end"),
    ("negative-number", _set(["particles", "l0"], -1), "particles.l0"),
    ("missing-required-key", _delete(["time", "end"]), "time.end"),
    ("fluid-outside-domain", _set(["fluid", 0, "upper"], [0.1, 0.13]), "fluid[0]"),
    ("vector-wrong-length", _set(["fluid", 0, "lower"], [0.0, 0.0, 0.0]), "fluid[0].lower"),
    ("wrong-choice", _set(["scheme", "kernel"], "gaussian"), "scheme.kernel"),
    ("polyline-without-points", _polyline_without_points, "walls[0].points"),
    # names become a directory (runs/<name>) and probes.csv columns: plain ones only
    ("name-absolute-path", _set(["name"], "/tmp/elsewhere"), "name: expected a plain name"),
    ("name-parent-dir", _set(["name"], "../../x"), "name: expected a plain name"),
    ("name-dot-dot", _set(["name"], ".."), "name: expected a plain name"),
    ("probe-name-newline", _set(["probes", 0, "name"], "a\nb"), "probes[0].name"),
    ("probe-name-comma", _set(["probes", 0, "name"], "a,b"), "probes[0].name"),
    ("probe-name-slash", _set(["probes", 0, "name"], "a/b"), "probes[0].name"),
    ("monitor-name-control", _set(["monitors"], [{"name": "f\x07", "type": "density"}]),
     "monitors[0].name"),
    # solver.options may not make PETSc write files (the command line may)
    ("viewer-file-in-options", _set(["solver"], {"options": {"ksp_view": "ascii:/tmp/x.txt"}}),
     "solver.options.ksp_view: a viewer writing a file"),
    ("viewer-default-file", _set(["solver"], {"options": {"ksp_view_mat": "binary"}}),
     "solver.options.ksp_view_mat"),
    ("log-view-file-in-options", _set(["solver"], {"options": {"log_view": ":/tmp/log.txt"}}),
     "solver.options.log_view"),
    ("option-name-with-dash", _set(["solver"], {"options": {"-ksp_rtol": 1e-3}}),
     "solver.options.-ksp_rtol"),
    ("solver-prefix-not-plain", _set(["solver"], {"prefix": "ppe -log_view"}), "solver.prefix"),
]
# geometry errors, found when the particles are generated (pmps.geometry.generate)
GEOMETRY_ERRORS = [
    # the block runs 2 cm through the right wall x = 0.1
    ("fluid-crossing-wall", _set(["fluid", 0, "upper"], [0.12, 0.05]), "walls[0]", "behind"),
    # the block moved 4 mm left: its first column is 1 mm from the wall x = 0 (< l0/2)
    ("fluid-too-close-to-wall", lambda raw: raw["fluid"][0].update(lower=[-0.004, 0.0],
                                                                 upper=[0.096, 0.05]),
     "walls[0]", "0.001 m from the wall"),
    # three dummy rows reach 3.5 l0 = 0.035 m behind the walls; the domain leaves 0.02 m
    ("domain-too-tight", _set(["domain", "lower"], [-0.02, -0.02]), "domain",
     "outside the domain"),
]


def assert_case_error(res, needle, out):
    text = res.stdout + res.stderr
    assert res.returncode == 2, text
    lines = res.stderr.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {lines!r}"
    assert lines[0].startswith("pmps: case error:"), lines[0]
    assert needle in lines[0], f"{needle!r} not named in {lines[0]!r}"
    assert "Traceback" not in text
    assert not Path(out).exists(), "a run directory was created for a bad case"


def _cli_scenarios(root):
    """Every command-line scenario: id -> (args, out dir, substring to find on stderr)."""
    sc = {}
    for i, edit, needle, *_ in SCHEMA_ERRORS + GEOMETRY_ERRORS:
        d = root / i
        d.mkdir()
        raw = base()
        edit(raw)
        sc[i] = ([write_case(d, raw), "--out", d / "run"], d / "run", needle)
    d = root / "valid"
    d.mkdir()
    valid = write_case(d, base())
    for i, extra, needle in BAD_ARGUMENTS:
        sc[i] = ([valid, "--out", root / i / "run", *extra], root / i / "run", needle)
    broken = root / "broken.yaml"
    broken.write_text("name: broken\ntime: {end: 0.1\nparticles:\n  l0: 0.01\n")
    sc["yaml-syntax-error"] = ([broken, "--out", root / "b" / "run"], root / "b" / "run",
                               "broken.yaml")
    sc["missing-case-file"] = ([root / "nowhere.yaml", "--out", root / "m" / "run"],
                               root / "m" / "run", "nowhere.yaml")
    dup = root / "duplicate.yaml"
    dup.write_text(HYDROSTATIC.read_text().replace("  l0: 0.01\n", "  l0: 0.01\n  l0: 0.02\n"))
    line = dup.read_text().splitlines().index("  l0: 0.02") + 1
    sc["duplicate-key"] = ([dup, "--out", root / "d" / "run"], root / "d" / "run",
                           f"line {line}: duplicate key 'l0' (first given on line {line - 1})")
    binary = root / "latin1.yaml"
    binary.write_bytes("name: caf\xe9\n".encode("latin-1"))
    sc["not-utf8"] = ([binary, "--out", root / "u" / "run"], root / "u" / "run", "not a UTF-8")
    sc["check-petsc-options"] = (["check", valid, "-ppe_ksp_monitor", "-ppe_pc_type", "gamg",
                                  "-ppe_ksp_view", "-log_view", "-options_left",
                                  "-ppe_ksp_converged_reason"], None, None)
    sc["check-balanced-options"] = (["check", valid, "--set", "scheme.gradient=balanced",
                                     "-bal_ksp_rtol", "1e-3", "-bal_ksp_monitor"], None, None)
    sc["check-numbers"] = (["check", valid, "--set", "fluid.0.upper=[1e-1, 5E-2]", "--set",
                            "physics.gravity=[0.0, -981e-2]", "--set", "time.end=1E-1"],
                           None, None)
    sc["check-base-case"] = (["check", valid], None, None)
    sc["check-hydrostatic"] = (["check", "cases/hydrostatic.yaml"], None, None)
    sc["keys"] = (["keys"], None, None)
    return sc


BAD_ARGUMENTS = [
    ("set-without-equals", ["--set", "time.end"], "time.end"),
    ("set-unknown-key", ["--set", "time.foo=1"], "time.foo"),
    ("set-bad-list-index", ["--set", "fluid.3.upper=[1, 1]"], "fluid.3"),
    ("stray-positional", ["extra"], "extra"),
    # misspelt pmps options: before, PETSc got them and ignored them (exit 0, from t = 0)
    ("misspelt-restart", ["--restrat"], "unknown option --restrat (did you mean --restart?)"),
    ("misspelt-out", ["--outt", "x"], "unknown option --outt (did you mean --out?)"),
    ("single-dash-restart", ["-restart"], "-restart: not an option PETSc uses"),
    # PETSc options PETSc does not use or refuses: named with their value
    ("petsc-option-misspelt", ["-ppe_ksp_rtoll", "1e-3"], "-ppe_ksp_rtoll 1e-3: not an option"),
    ("petsc-bad-pc-type", ["-ppe_pc_type", "nonsense"],
     "-ppe_pc_type nonsense: PETSc refused it (Unable to find requested PC type nonsense)"),
    ("petsc-bad-number", ["-ppe_ksp_rtol", "abc"],
     "-ppe_ksp_rtol abc: PETSc refused it (Input string abc has no numeric value)"),
    ("petsc-option-of-another-pc", ["-ppe_pc_type", "gamg", "-ppe_sub_pc_type", "ilu"],
     "-ppe_sub_pc_type ilu: not an option"),
    ("petsc-bal-without-balanced", ["-bal_ksp_rtol", "1e-3"], "scheme.gradient: balanced"),
    ("case-option-misspelt", ["--set", "solver.options={ksp_rtoll: 1.0e-3}"],
     "solver.options.ksp_rtoll: -ppe_ksp_rtoll 0.001: not an option"),
    ("case-option-bad-value", ["--set", "solver.options={pc_type: bogus}"],
     "solver.options.pc_type: -ppe_pc_type bogus: PETSc refused it"),
    # the size check, before any particle is made (5e9 particles at l0 = 1 um: 33 TB)
    ("too-many-particles-for-memory", ["--set", "particles.l0=1e-6"],
     "particles.l0: 1e-06 m gives about"),
    ("max-particles", ["--max-particles", "20"], "more than --max-particles 20"),
    # YAML 1.1 reads 6e-1 as a string; numbers in these forms are numbers
    ("set-numbers-in-list-then-bad-key", ["--set", "fluid.0.upper=[1e-1, 5E-2]", "--set",
                                          "physics.gravity=[0.0, -1.0e1, 0]"], "physics.gravity"),
]


@pytest.fixture(scope="module")
def cli(tmp_path_factory):
    """All command-line scenarios, run concurrently once (each is a fresh interpreter)."""
    from concurrent.futures import ThreadPoolExecutor
    sc = _cli_scenarios(tmp_path_factory.mktemp("cli"))
    with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
        futures = {k: pool.submit(pmps_cli, *args) for k, (args, _, _) in sc.items()}
        return {k: (f.result(), sc[k][1], sc[k][2]) for k, f in futures.items()}


@pytest.mark.parametrize("scenario", [i for i, *_ in SCHEMA_ERRORS + GEOMETRY_ERRORS]
                         + [i for i, *_ in BAD_ARGUMENTS]
                         + ["yaml-syntax-error", "missing-case-file", "duplicate-key",
                            "not-utf8"])
def test_cli_case_error(cli, scenario):
    res, out, needle = cli[scenario]
    assert_case_error(res, needle, out)
    if scenario == "yaml-syntax-error":
        assert "YAML" in res.stderr


@pytest.mark.parametrize("scenario", ["check-petsc-options", "check-balanced-options",
                                      "check-numbers"])
def test_cli_check_accepts(cli, scenario):
    """PETSc options PETSc uses (prefixed ones of both solvers, global ones read at start
    or at the end) and numbers written 1e-1, 5E-2, -981e-2 pass."""
    res, _, _ = cli[scenario]
    assert res.returncode == 0, res.stderr
    assert "is valid" in res.stdout
    assert "case error" not in res.stderr


def test_cli_check_of_the_base_case(cli):
    # the bad cases above are edits of a case that is itself valid: 10 x 5 fluid
    res, _, _ = cli["check-base-case"]
    assert res.returncode == 0, res.stderr
    assert "'fluid': 50" in res.stdout
    assert res.stderr == ""


# ---------------------------------------------------------------------------
# The same schema errors in-process, through from_dict and load.
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("edit,needle", [pytest.param(e, n, id=i) for i, e, n in SCHEMA_ERRORS])
def test_from_dict_bad_case(edit, needle):
    raw = base()
    edit(raw)
    with pytest.raises(CaseError) as err:
        from_dict(raw)
    assert needle in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("edit,needle,why", [pytest.param(e, n, w, id=i)
                                             for i, e, n, w in GEOMETRY_ERRORS])
def test_geometry_errors_are_case_errors(edit, needle, why):
    from pmps import geometry
    raw = base()
    edit(raw)
    case = from_dict(raw)                 # valid as far as the schema goes
    with pytest.raises(CaseError) as err:
        geometry.generate(case)
    assert needle in str(err.value) and why in str(err.value)


def test_from_dict_does_not_change_its_argument():
    raw = base()
    del raw["scheme"]["re_lap"]
    snapshot = copy.deepcopy(raw)
    from_dict(raw)
    assert raw == snapshot


# ---------------------------------------------------------------------------
# Positive: check, keys, overrides, defaults.
# ---------------------------------------------------------------------------
def test_cli_check_hydrostatic(cli):
    res, _, _ = cli["check-hydrostatic"]
    assert res.returncode == 0, res.stderr
    assert "is valid" in res.stdout
    assert "'fluid': 1800" in res.stdout          # 0.6 x 0.3 m at l0 = 0.01 m: 60 x 30
    assert res.stderr == ""


def test_cli_keys_prints_every_section(cli):
    res, _, _ = cli["keys"]
    assert res.returncode == 0, res.stderr
    for section in ("name", "domain", "particles", "fluid", "walls", "physics", "scheme",
                    "time", "output", "probes", "solver", "parallel"):
        assert f"`{section}`" in res.stdout, section
    for key in ("time.end", "particles.l0", "scheme.re_lap", "walls.fluid_side", "probes.radius"):
        assert key in res.stdout, key


def test_overrides_apply():
    case = load(HYDROSTATIC, ["time.end=0.5", "fluid.0.upper=[0.6, 0.2]"])
    assert case.time.end == 0.5
    assert case.fluid[0].upper == (0.6, 0.2)
    assert case.fluid[0].lower == (0.0, 0.0)
    plain = load(HYDROSTATIC)
    assert plain.time.end == 2.0 and plain.fluid[0].upper == (0.6, 0.3)
    # a section the file leaves out can be set, and a string value stays a string
    case = load(HYDROSTATIC, ["parallel.rebalance_every=7", "name=other"])
    assert case.parallel.rebalance_every == 7 and case.name == "other"


def test_override_with_a_bad_value_names_the_key():
    with pytest.raises(CaseError, match=r"^time\.end: "):
        load(HYDROSTATIC, ["time.end=-3"])


@pytest.mark.parametrize("re_lap,rows", [(4.0, 3), (3.1, 3), (3.0, 2), (2.1, 2), (1.5, 1)])
def test_default_dummy_rows(re_lap, rows):
    raw = base()
    raw["scheme"]["re_lap"] = re_lap
    assert from_dict(raw).scheme.dummy_rows == rows     # enough rows to fill re_lap


def test_defaults_are_filled():
    case = load(HYDROSTATIC, ["scheme.wall_model=dummy"])
    assert case.scheme.dummy_rows == 3                   # ceil(re_lap 3.1) - 1, not in the file
    assert case.dim == 2
    assert case.probes[0].radius == 2.1                  # default: re_n
    assert case.parallel.axis == 0                       # across gravity (and the longest)
    tall = load(DAM_BREAK)                                # domain 0.68 m wide, 1.65 m tall
    assert tall.parallel.axis == 0                        # across gravity, not the longest
    assert load(DAM_BREAK, ["physics.gravity=[0.0, 0.0]"]).parallel.axis == 1   # longest
    assert load(DAM_BREAK, ["physics.gravity=[-9.81, 0.0]"]).parallel.axis == 1
    assert case.solver.prefix == "ppe_" and case.solver.options == {}
    assert case.time.max_speed == pytest.approx(100 * math.sqrt(9.81 * 0.72))
    raw = base()
    del raw["physics"]
    del raw["scheme"]
    case = from_dict(raw)
    assert case.physics.gravity == (0.0, -9.81)
    assert case.physics.density == 1000.0
    assert case.scheme.re_n == 2.1 and case.scheme.re_lap == 3.1     # improved preset
    del raw["time"]["courant"]                                        # from the preset
    assert from_dict(raw).time.courant == 0.6
    raw["scheme"] = {"preset": "original"}
    assert from_dict(raw).scheme.re_lap == 4.0 and from_dict(raw).time.courant == 0.4
    raw["scheme"] = {"preset": "original", "re_lap": 3.5}
    assert from_dict(raw).scheme.re_lap == 3.5                        # the file wins
    still = {p: from_dict(dict(raw, scheme={"preset": p})).scheme
             for p in ("improved", "still_water")}
    assert [(v.regularisation, v.surface_gradient, v.surface_depth, v.artificial_viscosity)
            for v in still.values()] == [("shifting", "full", 0.0, 0.0),
                                         ("none", "normal_fit", 0.5, 0.3)]
    assert case.scheme.collision_distance == 0.5 and case.scheme.restitution == 0.2
    assert case.output.progress == 0 and case.output.interval == 0.05   # given: kept
    assert case.output.probe_interval == 0.0


@pytest.mark.parametrize("path", sorted((ROOT / "cases").glob("*.yaml")), ids=lambda p: p.name)
@pytest.mark.parametrize("preset", ["improved", "still_water", "original"])
def test_to_dict_is_a_case_file_of_the_same_case(path, preset):
    """What a run writes to case.yaml (Case.to_dict, through YAML) validates and gives the
    same case back: a run directory's case.yaml runs as it is.  Before, it held the
    internal form (top-level l0, dim, ...), which the loader rejects."""
    case = load(path, [f"scheme.preset={preset}"])
    text = yaml.safe_dump(case.to_dict(), sort_keys=False)
    again = from_dict(yaml.safe_load(text))
    assert again.to_dict() == case.to_dict()
    assert list(case.to_dict()) == [name for name, _ in C.declared(C.Case)]
    assert list(case.to_dict()) == ["name", "domain", "particles", "fluid", "walls", "inlets",
                                    "outlets", "physics", "scheme", "time", "output", "probes",
                                    "monitors", "solver", "parallel"]


def test_schema_reference_lists_every_key():
    text = C.reference()
    names = [name for name, _ in C.leaves(C.Case)]
    assert "particles.l0" in names and "scheme.source" in names and "name" in names
    for name in names:
        assert f"`{name}`" in text


def test_a_registered_stage_is_a_case_choice():
    """scheme.source takes its choices from the stage registry when a case is validated:
    a class registered here is a valid choice and listed by the reference, until it is
    unregistered."""
    from pmps.stages import registry

    raw = base()
    raw["scheme"]["source"] = "toy"
    with pytest.raises(CaseError, match=r"^scheme\.source: expected one of .*got 'toy'"):
        from_dict(raw)

    @registry.register("source", "toy")
    class Toy:
        doc = "a toy source registered by tests/test_case.py"

    try:
        assert from_dict(raw).scheme.source == "toy"
        assert "toy: a toy source registered by tests/test_case.py" in C.reference()
    finally:
        registry.unregister("source", "toy")
    with pytest.raises(CaseError, match=r"^scheme\.source: expected one of .*got 'toy'"):
        from_dict(raw)
    assert "toy:" not in C.reference()
