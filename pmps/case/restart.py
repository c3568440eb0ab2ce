"""What a ``--restart`` may change in a case: keys that only say how far to go, how often
to write and how to solve (time, output, solver, parallel, the name, a monitor's
reference data) may differ from the run's; every other key would change what the frame
or a probes.csv column means, so it must be the run's."""
from __future__ import annotations

# top-level keys a restart may change, and the keys of a monitor that only its plots use
MAY_CHANGE = ("name", "time", "output", "solver", "parallel")
MONITOR_MAY_CHANGE = ("reference", "scale", "reference_time", "reference_value")


def restart_change(saved: dict, case) -> str | None:
    """The first key whose value in ``case`` differs from ``saved`` (the case a run
    directory's frames were made with, as Case.to_dict wrote it), as one line, or None.
    Keys the saved case does not have (an older pmps's) are not compared."""
    now = case.to_dict()
    for name, value in now.items():
        if name in MAY_CHANGE or name not in saved:
            continue
        skip = MONITOR_MAY_CHANGE if name == "monitors" else ()
        found = _first_difference(name, saved[name], value, skip)
        if found:
            path, was, new = found
            return (f"{path} is {new} in this case, {was} in the run (a restart may change "
                    f"only {', '.join(MAY_CHANGE)} and monitors' reference keys)")
    return None


def _first_difference(path, was, new, skip):
    if isinstance(new, dict) and isinstance(was, dict):
        for k, v in new.items():
            if k in skip or k not in was:
                continue
            found = _first_difference(f"{path}.{k}", was[k], v, ())
            if found:
                return found
        return None
    if isinstance(new, list) and isinstance(was, list) \
            and any(isinstance(v, (list, dict)) for v in new + was):   # not a vector
        if len(new) != len(was):
            return (f"{path} (its length)", len(was), len(new))
        for i, (a, b) in enumerate(zip(was, new)):
            found = _first_difference(f"{path}[{i}]", a, b, skip)
            if found:
                return found
        return None
    if was != new:
        return path, was, new
    return None
