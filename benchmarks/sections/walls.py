"""The per-step wall checks on a dense curve (the spillway's WES crest): the segment grid
against the all-pairs loops it replaced, timed in this process on the same particles."""
from __future__ import annotations

import time

import numpy as np

from pmps.boundaries.penetration import WallLines
from pmps.boundaries.reflection import WallSurfaces
from pmps.boundaries.segment_grid import SegmentGrid
from pmps.boundaries.shapes import distance_to_segments
from pmps.case import load
from pmps.geometry import generate
from pmps.particles import FLUID

from ..fmt import f, table
from ..settings import CASES


def _best_ms(fn, reps=20):
    fn()                                                   # compiled and warm
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * min(times)


def sec_walls(b):
    case = load(f"{CASES}/spillway.yaml")
    x, kind, _ = generate(case)
    xf = np.ascontiguousarray(x[kind == FLUID])
    lines, surfaces = WallLines(case), WallSurfaces(case)
    grid = lines.grids[0]
    a, bb = grid.a, grid.b
    path_end = xf + 0.3 * case.l0 * np.random.default_rng(0).standard_normal(xf.shape)
    rows = np.ones(len(xf), bool)

    def reflect(s):
        surfaces.grid = s
        return surfaces.reflect(xf, path_end.copy(), np.zeros_like(xf), rows)

    binned, one_cell = surfaces.grid, SegmentGrid(surfaces.a, surfaces.b, 1e9)
    same = (all(np.array_equal(p, q) for p, q in zip(grid.nearest(xf), distance_to_segments(xf, a, bb)))
            and reflect(binned) == reflect(one_cell))
    near = [_best_ms(lambda: distance_to_segments(xf, a, bb)), _best_ms(lambda: grid.nearest(xf))]
    refl = [_best_ms(lambda: reflect(one_cell)), _best_ms(lambda: reflect(binned))]
    surfaces.grid = binned
    rows_ = [["nearest wall-row segment (penetration count)", f(near[0], ".2f"), f(near[1], ".3f"),
              f(near[0] / near[1], ".0f")],
             ["first crossing of each path (reflection)", f(refl[0], ".2f"), f(refl[1], ".3f"),
              f(refl[0] / refl[1], ".0f")]]
    return "\n".join([
        "## Wall checks on a curved wall\n",
        f"`cases/spillway.yaml` at its default l0: {len(xf)} fluid particles, a wall of "
        f"{len(a)} segments (the WES crest's samples). Best of 20 calls in this process; "
        "both sides answer the same (segments, distances, mirrors): "
        f"{'yes' if same else '**no**'}.\n",
        table(["query", "all segments [ms]", "segment grid [ms]", "ratio"], rows_)])
