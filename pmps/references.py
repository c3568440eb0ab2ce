"""Reference data shipped in pmps/data (each file keeps its source header) and how each
is scaled, so plots and error figures compare like with like.

Martin & Moyce (1952), column of width a and height n^2 a with n^2 = 2:
front   Z = z/a against T = t sqrt(2 g/a);
height  H = eta/(2 a) against tau = t sqrt(g/a).

A case may name its own CSV instead (``monitors[k].reference``, a path relative to the case
file, only ever read): the same layout (``#`` comment lines, a header line, then rows of
numbers; time in the first column, the value in the second), its conventions declared by
``reference_time`` and ``reference_value`` (:data:`TIME_CONVENTIONS`,
:data:`VALUE_CONVENTIONS`).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

DATA = os.path.join(os.path.dirname(__file__), "data")


@dataclass(frozen=True)
class Reference:
    file: str
    label: str
    time_label: str
    value_label: str
    time_col: int
    value_col: int
    time_factor: object    # f(a, g): dimensionless time = t * time_factor(a, g)
    value_factor: object   # f(a): dimensionless value = v / value_factor(a)

    def load(self):
        """(dimensionless time, dimensionless value) arrays of the reference."""
        return read_csv(os.path.join(DATA, self.file), (self.time_col, self.value_col))

    def scale(self, t, v, a, g=9.81):
        return np.asarray(t) * self.time_factor(a, g), np.asarray(v) / self.value_factor(a)


def _front_T(a, g):
    return math.sqrt(2 * g / a)


REFERENCES = {
    "martin_moyce_1952_front_n2_2_table2.csv": Reference(
        "martin_moyce_1952_front_n2_2_table2.csv", "Martin & Moyce 1952, Table 2",
        "T = t sqrt(2g/a)", "Z = front / a", 0, 1, _front_T, lambda a: a),
    "martin_moyce_1952_front_n2_2_fig3_digitised.csv": Reference(
        "martin_moyce_1952_front_n2_2_fig3_digitised.csv", "Martin & Moyce 1952, Fig. 3",
        "T = t sqrt(2g/a)", "Z = front / a", 1, 2, _front_T, lambda a: a),
    "koshizuka_oka_1996_front_digitised.csv": Reference(
        "koshizuka_oka_1996_front_digitised.csv", "Koshizuka & Oka 1996 (digitised)",
        "T = t sqrt(2g/a)", "Z = front / a", 0, 1, _front_T, lambda a: a),
    "martin_moyce_1952_height_n2_2_table6.csv": Reference(
        "martin_moyce_1952_height_n2_2_table6.csv", "Martin & Moyce 1952, Table 6",
        "tau = t sqrt(g/a)", "H = height / (2a)", 0, 1, lambda a, g: math.sqrt(g / a),
        lambda a: 2 * a),
}


def read_csv(path, cols=(0, 1)):
    """The columns ``cols`` of a reference CSV as float arrays: '#' lines are comments, the
    first other line the header, then one row of numbers per line.  ValueError naming the
    line when a row is short or not numbers, or there is no row."""
    with open(path, encoding="utf-8") as f:
        lines = [(n, ln.strip()) for n, ln in enumerate(f, 1)
                 if ln.strip() and not ln.startswith("#")]
    out = [[] for _ in cols]
    for n, ln in lines[1:]:                   # lines[0] is the header
        r = ln.split(",")
        try:
            vals = [float(r[c]) for c in cols]
        except (IndexError, ValueError):
            raise ValueError(f"line {n}: expected numbers in columns "
                             f"{', '.join(str(c + 1) for c in cols)}, got {ln!r}") from None
        if not all(np.isfinite(vals)):
            raise ValueError(f"line {n}: expected finite numbers, got {ln!r}")
        for o, v in zip(out, vals):
            o.append(v)
    if not out[0]:
        raise ValueError("no rows of data after the header line")
    return tuple(np.array(o) for o in out)


# A case's own reference file: how its time and value columns relate to the run's t [s]
# and the monitor's value, with a = monitors[k].scale [m] and g = |gravity|
TIME_CONVENTIONS = {
    "t": ("t [s]", lambda a, g: 1.0),
    "t sqrt(2g/a)": ("T = t sqrt(2g/a)", _front_T),
    "t sqrt(g/a)": ("tau = t sqrt(g/a)", lambda a, g: math.sqrt(g / a)),
}
VALUE_CONVENTIONS = {
    "value": ("value", lambda a: 1.0),
    "value/a": ("value / a", lambda a: a),
    "value/(2a)": ("value / (2a)", lambda a: 2 * a),
}


def user_reference(path, time, value):
    """The Reference of a case's own CSV at ``path`` (absolute) with the conventions named
    by ``time`` and ``value`` (keys of TIME_CONVENTIONS, VALUE_CONVENTIONS)."""
    tl, tf = TIME_CONVENTIONS[time]
    vl, vf = VALUE_CONVENTIONS[value]
    return Reference(path, os.path.basename(path), tl, vl, 0, 1, tf, vf)


def for_monitor(m):
    """The Reference a monitor (a mapping of its keys, as in case.yaml) names: a shipped
    one, or its own file; None when it names none."""
    name = m.get("reference")
    if not name:
        return None
    if name in REFERENCES:
        return REFERENCES[name]
    return user_reference(name, m.get("reference_time") or "t",
                          m.get("reference_value") or "value")
