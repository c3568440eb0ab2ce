"""Inputs checked before a run writes anything (issue 15): what a restart may change, the
size check and its bytes per particle, a case's own reference CSV, the YAML a case file
is read with, and launch/env.sh finding the PETSc that pmps finds."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from pmps import sizing
from pmps.case import CaseError, from_dict, load
from pmps.case.load import read_yaml
from pmps.case.restart import restart_change

from helpers import ROOT, pmps_cli, small_tank

HYDROSTATIC = ROOT / "cases" / "hydrostatic.yaml"


# ---------------------------------------------------------------------------
# --restart: keys that must stay the run's.
# ---------------------------------------------------------------------------
def test_a_restart_refuses_a_moved_probe_and_touches_nothing(tmp_path):
    """README: a restart whose probes changed is refused.  Before, --set
    probes.0.position=[0.5,0.0] exited 0 and column A changed meaning mid-file."""
    out = tmp_path / "run"
    short = ("--set", "output.interval=0.005", "--set", "time.settle=0", "--quiet")
    assert pmps_cli(HYDROSTATIC, "--out", out, "--set", "time.end=0.01", *short).returncode == 0
    before = {f: (out / f).read_bytes() for f in ("probes.csv", "state.h5", "summary.json",
                                                  "case.yaml")}
    r = pmps_cli(HYDROSTATIC, "--out", out, "--restart", "--set", "time.end=0.02",
                 "--set", "probes.0.position=[0.5,0.0]", *short)
    assert r.returncode == 2
    assert r.stderr.splitlines() == [
        f"pmps: cannot restart from {out}: probes[0].position is [0.5, 0.0] in this case, "
        "[0.3, 0.0] in the run (a restart may change only name, time, output, solver, "
        "parallel and monitors' reference keys)"]
    assert {f: (out / f).read_bytes() for f in before} == before
    # what may change does: the end, the step, the frames, the solver
    r = pmps_cli(HYDROSTATIC, "--out", out, "--restart", "--set", "time.end=0.02",
                 "--set", "time.dt_max=5e-4", "--set", "output.interval=0.002",
                 "-ppe_pc_type", "gamg", *short[2:])
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "summary.json").read_text())["restarted_from"]["time"] == \
        pytest.approx(0.01, abs=1e-12)


@pytest.mark.parametrize("key,value,named", [
    ("probes.0.radius", 3.0, "probes[0].radius"),
    ("scheme.preset", "improved", "scheme.preset"),
    ("physics.density", 998.0, "physics.density"),
    ("walls.0.open_top", False, "walls[0].open_top"),
    ("fluid.0.upper", [0.2, 0.09], "fluid[0].upper"),
    ("particles.jitter", 0.1, "particles.jitter"),
])
def test_restart_change_names_the_key(key, value, named):
    raw = small_tank()
    saved = json.loads(json.dumps(from_dict(raw).to_dict()))    # as state.h5 holds it
    node, parts = raw, key.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if p.isdigit() else node.setdefault(p, {})
    node[parts[-1]] = value
    msg = restart_change(saved, from_dict(raw))
    assert msg is not None and msg.startswith(named + " is ")


def test_restart_change_allows_time_output_solver_parallel_name():
    raw = small_tank()
    saved = json.loads(json.dumps(from_dict(raw).to_dict()))
    raw["time"].update(end=5.0, dt_max=1e-4, courant=0.1)
    raw["output"] = {"interval": 0.5, "probe_interval": 0.01, "progress": 1}
    raw["solver"] = {"options": {"ksp_rtol": 1e-9}, "reuse_preconditioner": 3}
    raw["parallel"] = {"rebalance_every": 5, "axis": 1}
    raw["name"] = "renamed"
    assert restart_change(saved, from_dict(raw)) is None
    # keys an older state.h5 does not have are not compared
    del saved["scheme"]["wall_reflection"]
    raw["scheme"]["wall_reflection"] = False
    assert restart_change(saved, from_dict(raw)) is None


# ---------------------------------------------------------------------------
# The size check.
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("path", sorted((ROOT / "cases").glob("*.yaml")), ids=lambda p: p.name)
@pytest.mark.parametrize("preset", ["improved", "original"])
def test_the_estimate_bounds_the_particles_made(path, preset):
    from pmps import geometry
    case = load(path, [f"scheme.preset={preset}"])
    est = sizing.estimate(case)
    _, kind, _ = geometry.generate(case)
    # a region fitted to walls (the U-tank's water under its arc) counts its bounding box:
    # a bound, not a close one
    boxes = all(b.type == "box" and not b.fit_walls for b in case.fluid)
    for k, name in enumerate(("fluid", "wall", "dummy")):
        made = int((kind == k).sum())
        assert made <= est[name], (name, made, est[name])
        if boxes or name != "fluid":
            assert est[name] <= 1.1 * made + 16, (name, made, est[name])


def test_the_size_check_refuses_in_one_line_with_the_figures():
    case = load(HYDROSTATIC, ["particles.l0=2e-4"])     # 3000 x 1500 fluid
    with pytest.raises(CaseError) as e:
        sizing.check(case, ranks=2, memory=16 * 2 ** 30, local=2)
    msg = str(e.value)
    assert msg.startswith("particles.l0: 0.0002 m gives about 4,507,007 particles (4,500,000 "
                          "fluid): about ") and "per rank on 2 rank(s)" in msg
    assert "\n" not in msg and "16 GiB" in msg
    # the same case on machines enough for it passes
    counts, need = sizing.check(case, ranks=8, memory=64 * 2 ** 30, local=4)
    assert counts["fluid"] == 4_500_000 and need * 4 <= 64 * 2 ** 30
    with pytest.raises(CaseError, match="more than --max-particles 1,000,000"):
        sizing.check(case, ranks=8, max_particles=1_000_000, memory=64 * 2 ** 30)


def _peak_rss(l0, tmp_path):
    """Peak RSS [bytes] of a 3-step run of the still tank at l0 (one rank), measured by the
    run's own process at its exit: VmHWM, since getrusage's ru_maxrss survives exec (a
    child of a big pytest process would report the parent's size)."""
    code = ("import runpy\n"
            "try:\n    runpy.run_module('pmps', run_name='__main__')\n"
            "finally:\n    print('maxrss', next(ln.split()[1] for ln in open('/proc/self/status')"
            " if ln.startswith('VmHWM')))\n")
    from conftest import venv_python
    r = subprocess.run([venv_python(), "-c", code, str(HYDROSTATIC), "--out",
                        str(tmp_path / f"r{l0}"), "--set", f"particles.l0={l0}", "--set",
                        "time.end=0.003", "--set", "output.interval=1", "--set",
                        "time.settle=0", "--quiet"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    return 1024 * int(r.stdout.split("maxrss")[-1])


def test_bytes_per_particle_is_measured_not_guessed(tmp_path):
    """sizing.PER_PARTICLE against the slope of peak RSS over particles (29k and 116k
    particles; a first run so that numba's compilation, whose peak would hide the smaller
    run's, is cached): an upper bound, and not more than twice what is measured (or the
    check would refuse runs that fit)."""
    sizes = (0.0025, 0.00125)
    n = [sum(sizing.estimate(load(HYDROSTATIC, [f"particles.l0={l0}"])).values())
         for l0 in sizes]
    _peak_rss(0.01, tmp_path)
    rss = [_peak_rss(l0, tmp_path) for l0 in sizes]
    slope = (rss[1] - rss[0]) / (n[1] - n[0])
    assert slope <= sizing.PER_PARTICLE <= 2 * slope, (rss, n)
    assert rss[1] <= sizing.bytes_per_rank(n[1], 1), (rss, n)


# ---------------------------------------------------------------------------
# A case's own reference data.
# ---------------------------------------------------------------------------
def _dam_break_with(tmp_path, reference, **keys):
    raw = yaml.safe_load((ROOT / "cases" / "dam_break.yaml").read_text())
    front = next(m for m in raw["monitors"] if m["name"] == "front")
    front["reference"] = reference
    front.update(keys)
    path = tmp_path / "case" / "dam.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def test_a_reference_file_of_ones_own_is_read_relative_to_the_case(tmp_path):
    data = tmp_path / "case" / "data" / "front.csv"
    data.parent.mkdir(parents=True)
    data.write_text("# my own measurements\nt_s,front_m\n0.0,0.146\n0.1,0.25\n0.2,0.40\n")
    os.chmod(data, 0o444)                                     # only ever read
    path = _dam_break_with(tmp_path, "data/front.csv", reference_time="t",
                           reference_value="value")
    case = load(path)
    m = next(m for m in case.monitors if m.name == "front")
    assert m.reference == str(data)                          # kept absolute for case.yaml
    from pmps.references import for_monitor
    ref = for_monitor({"reference": m.reference, "reference_time": "t",
                       "reference_value": "value"})
    t, v = ref.load()
    assert list(t) == [0.0, 0.1, 0.2] and list(v) == [0.146, 0.25, 0.40]
    ts, vs = ref.scale([0.1], [0.25], m.scale)
    assert ts[0] == 0.1 and vs[0] == 0.25
    scaled = for_monitor({"reference": m.reference, "reference_time": "t sqrt(2g/a)",
                          "reference_value": "value/a"})
    ts, vs = scaled.scale([0.1], [0.25], 0.146, 9.81)
    assert ts[0] == pytest.approx(0.1 * np.sqrt(2 * 9.81 / 0.146)) and vs[0] == 0.25 / 0.146
    # a run, then its plot overlays the file like a shipped reference
    out = tmp_path / "run"
    r = pmps_cli(path, "--out", out, "--set", "time.end=0.01", "--set", "output.interval=0.005",
                 "--quiet")
    assert r.returncode == 0, r.stderr
    r = pmps_cli("plot", out, "--times", "0.0")
    assert r.returncode == 0, r.stderr
    assert (out / "front.png").read_bytes()[:4] == b"\x89PNG"
    assert data.read_text().startswith("# my own")


@pytest.mark.parametrize("text,keys,needle", [
    (None, {"reference_time": "t", "reference_value": "value"}, "no file"),
    ("t,v\n0,1\n0.1,abc\n", {"reference_time": "t", "reference_value": "value"},
     "line 3: expected numbers"),
    ("t,v\n", {"reference_time": "t", "reference_value": "value"}, "no rows of data"),
    ("t,v\n0,1\n", {"reference_value": "value"}, "reference_time: missing"),
    ("t,v\n0,1\n", {"reference_time": "seconds", "reference_value": "value"},
     "reference_time: expected one of t, "),
])
def test_a_bad_reference_file_is_a_case_error(tmp_path, text, keys, needle):
    if text is not None:
        (tmp_path / "case").mkdir()
        (tmp_path / "case" / "mine.csv").write_text(text)
    with pytest.raises(CaseError, match="^monitors\\[0\\]\\.") as e:
        load(_dam_break_with(tmp_path, "mine.csv", **keys))
    assert needle in str(e.value)


def test_a_shipped_reference_takes_no_conventions(tmp_path):
    path = _dam_break_with(tmp_path, "martin_moyce_1952_front_n2_2_table2.csv",
                           reference_time="t")
    with pytest.raises(CaseError, match="reference_time: not used with a shipped reference"):
        load(path)


# ---------------------------------------------------------------------------
# The YAML of a case file.
# ---------------------------------------------------------------------------
def test_numbers_are_read_as_users_write_them():
    d = read_yaml("a: [6e-1, 0.3, -1.0e12, 1E5, -1e-3, +2e2, .5e1, 1.5, 7, 1.0e+3]\nb: 2e-2\n")
    assert d == {"a": [0.6, 0.3, -1.0e12, 1e5, -1e-3, 200.0, 5.0, 1.5, 7, 1000.0], "b": 0.02}
    assert isinstance(d["a"][-2], int)
    assert read_yaml("a: [3e, e5, 1e5x, '1e5']") == {"a": ["3e", "e5", "1e5x", "1e5"]}


def test_duplicate_keys_are_refused_at_any_depth(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(HYDROSTATIC.read_text() + "time: {end: 1.0}\n")
    with pytest.raises(CaseError, match=r"c\.yaml: line \d+: duplicate key 'time' "
                                        r"\(first given on line \d+\)"):
        load(p)
    with pytest.raises(CaseError, match="--set probes=.*duplicate key 'name'"):
        load(HYDROSTATIC, ["probes=[{name: A, name: B, position: [0.3, 0.0]}]"])


# ---------------------------------------------------------------------------
# launch/env.sh and pmps find the same PETSc.
# ---------------------------------------------------------------------------
def test_env_sh_finds_the_petsc_that_pmps_finds():
    env = {k: v for k, v in os.environ.items() if k != "PETSC_DIR"}
    sh = subprocess.run(["bash", "-c", f". {ROOT}/launch/env.sh; echo \"$PETSC_DIR\""],
                        capture_output=True, text=True, env=env, check=True)
    py = subprocess.run([sys.executable, "-c", "from pmps.ppe import _find_petsc4py; "
                         "_find_petsc4py(); import petsc4py; print(petsc4py.__file__)"],
                        capture_output=True, text=True, env=dict(env, PYTHONPATH=str(ROOT)),
                        check=True)
    assert sh.stderr == "" and sh.stdout.strip()
    assert py.stdout.startswith(sh.stdout.strip() + os.sep), (sh.stdout, py.stdout)


def test_a_memory_without_compressibility_is_refused_by_name():
    with pytest.raises(CaseError, match="^scheme.compressibility_memory: .*compressibility above 0"):
        load(HYDROSTATIC, ["scheme.compressibility_memory=0.1"])
    load(HYDROSTATIC, ["scheme.compressibility=1e-6", "scheme.compressibility_memory=0.1"])
