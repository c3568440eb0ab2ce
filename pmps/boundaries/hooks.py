"""The boundaries of a case as one object whose hooks the step calls.

Each boundary is an object that defines only the hooks it needs:

- ``surface(st, flags) -> flags``: Dirichlet (P = 0) flags of the owned rows, after the
  fluid's surface rule;
- ``source(st, rhs) -> rhs``: the PPE's right-hand side of the owned rows, after the
  scheme's source (a concave corner's hydrostatic row);
- ``after_solve(st)``: after the pressure solve (may replace ``st.p``);
- ``after_move(st, x, u)``: the owned particles' new positions and velocities, in place;
- ``after_step(parts, t)``: once the step is done (counts, checks);
- ``remove(parts, t) -> mask | None``: owned particles to remove, None when no rank
  removes any (decided collectively);
- ``create(st) -> Particles | None``: particles to add on this rank (ids are given by
  the step); every rank calls it;
- ``resume(removed, saved)``: a restart, ``removed`` particles having gone before its
  frame, ``saved`` the boundaries' ``state`` written with it (None in older frames);
- ``state() -> dict``: what a frame must hold for a restart to go on exactly (the same on
  every rank: an inlet's travelled distances, the counters), keyed by boundary;
- ``counts() -> dict``: running counts, {("created" | "removed", name): n}, for monitors;
- ``summary(dist) -> dict``: entries for summary.json (collective).

The inflow rows advance in ``after_move`` (where the step's new positions are known) and
the new rows come from ``create``; outlets and the domain box remove in ``remove``.

A case builds only the boundaries it uses (:func:`build`), so a closed tank pays nothing
for inflow code, a 3D case nothing for 2D wall checks.
"""
from __future__ import annotations

from ..stages.registry import get
from .domain import DomainExit, PeriodicFaces
from .inflow import Inlet
from .outflow import BufferedOutlet, Outlet
from .penetration import Penetration
from .reflection import Reflection
from .wall_pressure import ConcaveCorners, DynamicWallPressure, ExtrapolatedWallPressure

HOOKS = ("surface", "source", "after_solve", "after_move", "after_step", "remove", "create", "resume",
         "state", "counts", "summary")


class Boundaries:
    def __init__(self, objects):
        self.objects = list(objects)
        self.hooks = {h: [getattr(o, h) for o in self.objects if hasattr(o, h)] for h in HOOKS}

    def surface(self, st, flags):
        for hook in self.hooks["surface"]:
            flags = hook(st, flags)
        return flags

    def source(self, st, rhs):
        for hook in self.hooks["source"]:
            rhs = hook(st, rhs)
        return rhs

    def after_solve(self, st):
        for hook in self.hooks["after_solve"]:
            hook(st)

    def after_move(self, st, x, u):
        for hook in self.hooks["after_move"]:
            hook(st, x, u)

    def after_step(self, parts, t):
        for hook in self.hooks["after_step"]:
            hook(parts, t)

    def remove(self, parts, t):
        """The union of what the boundaries remove (None when nothing, on every rank)."""
        out = None
        for hook in self.hooks["remove"]:
            mask = hook(parts, t)
            if mask is not None:
                out = mask if out is None else out | mask
        return out

    def create(self, st):
        """New particles of this rank from every boundary that creates some (a list)."""
        return [p for p in (hook(st) for hook in self.hooks["create"]) if p is not None]

    def resume(self, removed, saved=None):
        for hook in self.hooks["resume"]:
            hook(removed, saved)

    def state(self):
        out = {}
        for hook in self.hooks["state"]:
            out.update(hook())
        return out

    def counts(self):
        out = {}
        for hook in self.hooks["counts"]:
            out.update(hook())
        return out

    def summary(self, dist):
        out = {}
        for hook in self.hooks["summary"]:
            for k, v in hook(dist).items():   # several inlets share the "inlets" entry
                if isinstance(v, dict) and isinstance(out.get(k), dict):
                    out[k].update(v)
                else:
                    out[k] = v
        return out


def build(setup, extra=()):
    """The boundaries a case uses, in the order their hooks run; ``extra`` appends
    boundary objects made elsewhere (tests)."""
    case, s = setup.case, setup.scheme
    out = []
    if case.walls:
        out.append(get("wall_model", s.wall_model)(setup))
        if s.wall_pressure == "extrapolated":
            out.append(ExtrapolatedWallPressure(setup))
        if case.dim == 2:
            if s.wall_pressure == "corners":
                out.append(ConcaveCorners(setup))
            if s.wall_reflection:
                out.append(Reflection(setup))
            out.append(Penetration(setup))
        if s.wall_pressure == "dynamic":
            # after the reflection: its after_move records the step's final acceleration
            out.append(DynamicWallPressure(setup))
    out += [Inlet(setup, e) for e in case.inlets]
    out += [(BufferedOutlet if e.buffer > 0 else Outlet)(setup, e) for e in case.outlets]
    if setup.c.periodic is not None:
        out.append(PeriodicFaces(setup))
    out.append(DomainExit(setup))
    return Boundaries(list(out) + list(extra))
