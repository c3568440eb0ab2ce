"""Formatting for the report: numbers, lattice spacings, Markdown tables."""
from __future__ import annotations

import math

import numpy as np


def finite(x):
    """A real, finite number (not None, not nan)."""
    return x is not None and isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x)


def f(x, spec=".3g", none="—"):
    """Format a number for a table; None / nan / inf become a dash."""
    if x is None:
        return none
    if isinstance(x, str):
        return x
    try:
        if not math.isfinite(float(x)):
            return none
    except (TypeError, ValueError):
        return str(x)
    return format(x, spec)


def mm(l0):
    """l0 [m] in mm, as text: 0.0025 -> 2.5."""
    return f"{l0 * 1000:g}"


def tag(l0):
    """l0 [m] for a run name: 0.0025 -> 2p5mm."""
    return f"{l0 * 1000:g}mm".replace(".", "p")


def table(header, rows):
    """A Markdown table; a '|' inside a cell (|mean − 1|) is escaped."""
    def cell(c):
        return str(c).replace("|", "\\|")
    out = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        out.append("| " + " | ".join(cell(c) for c in r) + " |")
    return "\n".join(out) + "\n"
