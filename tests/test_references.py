"""The reference data shipped in pmps/data and pmps.references.REFERENCES.

Every entry loads, with as many rows as the file has data lines (counted here with the
csv module, not with Reference.load), the values of the columns it names, and the
Martin & Moyce tables start at the initial state (T, Z) = (0, 1).  Every data file keeps
its source header; where the project's shared/reference directory is present (a
developer checkout, not an installed package), the copy's header and numbers are still
those of the file there.
"""
import csv
import math
import os
from pathlib import Path

import numpy as np
import pytest

from helpers import ROOT
from pmps.references import DATA, REFERENCES

DATA_FILES = sorted(f for f in os.listdir(DATA) if f.endswith(".csv"))
TABLES = [f for f in REFERENCES if f.startswith("martin_moyce") and "_table" in f]


def shared_reference():
    """shared/reference beside or inside the checkout, or None (users have no shared/)."""
    for d in (ROOT / "shared" / "reference", ROOT.parent / "shared" / "reference"):
        if d.is_dir():
            return d
    return None


def parse(path):
    """(comment lines, header fields, data rows) of a reference csv, via the csv module."""
    with open(path, encoding="utf-8", newline="") as f:
        lines = f.read().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    body = [row for row in csv.reader(ln for ln in lines if ln.strip() and not ln.startswith("#"))]
    return comments, body[0], body[1:]


def test_there_is_reference_data():
    assert len(DATA_FILES) >= 4
    assert len(TABLES) == 2          # Table 2 (front) and Table 6 (height)


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_reference_loads_every_row(name):
    ref = REFERENCES[name]
    assert ref.file == name
    assert name in DATA_FILES
    _, header, rows = parse(Path(DATA) / name)
    # the header names columns (no number in it), every data row has all of them
    for h in header:
        with pytest.raises(ValueError):
            float(h)
    assert all(len(r) == len(header) for r in rows)
    t, v = ref.load()
    assert len(t) == len(v) == len(rows) > 5
    np.testing.assert_array_equal(t, [float(r[ref.time_col]) for r in rows])
    np.testing.assert_array_equal(v, [float(r[ref.value_col]) for r in rows])
    assert np.isfinite(t).all() and np.isfinite(v).all()
    assert (t >= 0).all() and (v > 0).all()


@pytest.mark.parametrize("name", TABLES)
def test_martin_moyce_tables_start_at_the_initial_state(name):
    t, v = REFERENCES[name].load()
    assert (t[0], v[0]) == (0.0, 1.0)
    assert (np.diff(t) > 0).all()                          # a table of increasing times
    # the front advances, the residual column falls
    d = np.diff(v)
    assert (d > 0).all() if "front" in name else (d < 0).all()


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_reference_scaling_matches_its_header(name):
    # the file headers: front Z = z/a, T = t sqrt(2 g/a); height H = eta/(2 a), tau = t sqrt(g/a)
    ref = REFERENCES[name]
    a, g = 0.146, 9.81
    ts, vs = ref.scale([0.0, 0.5], [a, 2 * a], a, g)
    if "height" in name:
        np.testing.assert_allclose(ts, [0.0, 0.5 * math.sqrt(g / a)], rtol=1e-14)
        np.testing.assert_allclose(vs, [0.5, 1.0], rtol=1e-14)
    else:
        np.testing.assert_allclose(ts, [0.0, 0.5 * math.sqrt(2 * g / a)], rtol=1e-14)
        np.testing.assert_allclose(vs, [1.0, 2.0], rtol=1e-14)


@pytest.mark.parametrize("name", DATA_FILES)
def test_data_file_keeps_its_source_header(name):
    with open(Path(DATA) / name, encoding="utf-8") as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("#")
    comments, _, _ = parse(Path(DATA) / name)
    assert len(comments) >= 3                                   # source, quantities, confidence
    assert any("Confidence" in c for c in comments)


@pytest.mark.parametrize("name", DATA_FILES)
def test_data_file_matches_shared_reference(name):
    src = shared_reference()
    if src is None:
        pytest.skip("no shared/reference directory (not a developer checkout)")
    if not (src / name).exists():
        pytest.skip(f"{name} is not in {src}")
    with open(Path(DATA) / name, encoding="utf-8") as f:
        first = f.readline().rstrip("\n")
    with open(src / name, encoding="utf-8") as f:
        want = f.readline().rstrip("\n")
    assert first == want
    # and the numbers are still those of the source file
    _, h1, r1 = parse(Path(DATA) / name)
    _, h2, r2 = parse(src / name)
    assert h1 == h2 and r1 == r2
