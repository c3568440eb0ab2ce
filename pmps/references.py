"""Reference data shipped in pmps/data (each file keeps its source header) and how each
is scaled, so plots and error figures compare like with like.

Martin & Moyce (1952), column of width a and height n^2 a with n^2 = 2:
front   Z = z/a against T = t sqrt(2 g/a);
height  H = eta/(2 a) against tau = t sqrt(g/a).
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
        with open(os.path.join(DATA, self.file), encoding="utf-8") as f:
            lines = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
        rows = [ln.split(",") for ln in lines[1:]]        # lines[0] is the header
        return (np.array([float(r[self.time_col]) for r in rows]),
                np.array([float(r[self.value_col]) for r in rows]))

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
