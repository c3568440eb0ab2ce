"""Monitors and the figures computed from them, serially.

pmps.monitors.monitor_values (the extent and density monitors) and
pmps.boundaries.penetration.WallLines (the
wall-penetration test) on hand-built particles, with a fake one-rank distributor that
does the serial thing for the collective reductions; pmps.analysis.high_pass_rms on a
synthetic signal and monitor_reference_error on a run directory written here, whose
front/height histories are the Martin & Moyce tables themselves, scaled back to metres
and seconds with the scalings of the data files' headers (written out here, not taken
from pmps.references).
"""
import json
import math

import numpy as np
import pytest

from helpers import SerialDist, small_tank
from pmps.analysis import high_pass_rms, monitor_reference_error
from pmps.case import from_dict
from pmps.boundaries.penetration import WallLines
from pmps.monitors import connected_extent, monitor_values
from pmps.particles import FLUID, WALL, Particles
from pmps.references import DATA

L0 = 0.01
A = 0.146          # dam-break column width [m]
G = 9.81



class OtherRankDist(SerialDist):
    """As if a second rank held a fluid particle whose coordinate is ``other_max``."""

    def __init__(self, other_max):
        self.other_max = other_max

    def max(self, v):
        return max(v, self.other_max)


def particles(x, kind, surface=None):
    x = np.asarray(x, dtype=float)
    n = len(x)
    return Particles(x, np.zeros_like(x), np.zeros(n), np.asarray(kind, dtype=np.int8),
                     np.arange(n, dtype=np.int64),
                     None if surface is None else np.asarray(surface, dtype=bool))


MONITORS = [
    # surge front along the floor: band |y - 0| <= 2 l0, plus l0/2
    dict(name="front", type="extent", axis=0, band_axis=1, band_from=0.0, band=2.0,
         origin=0.0, particle_radius=True),
    # the same without the half-width, measured from x = 0.05
    dict(name="front_c", type="extent", axis=0, band_axis=1, band_from=0.0, band=2.0,
         origin=0.05, particle_radius=False),
    # column height at the left wall: band |x - 0| <= 1.5 l0, band_axis defaulted (0)
    dict(name="height", type="extent", axis=1, band=1.5, particle_radius=True),
    dict(name="density", type="density"),
]


def monitor_case(monitors=MONITORS, **kw):
    raw = small_tank(l0=L0, **kw)
    raw["monitors"] = monitors
    return from_dict(raw)


# ---------------------------------------------------------------------------
# monitor_values: extent
# ---------------------------------------------------------------------------
def test_extent_picks_furthest_fluid_in_band():
    case = monitor_case()
    assert case.monitors[2].band_axis == 0          # the default: axis 0 for axis 1
    x = [[0.050, 0.005],     # fluid in the floor band
         [0.120, 0.015],     # fluid in the band: the front (0.12)
         [0.190, 0.0205],    # fluid just above the band (2 l0 = 0.02): ignored
         [0.180, -0.021],    # fluid just below it (the band is +-2 l0): ignored
         [0.195, -0.005],    # wall particle in the band, furthest: ignored
         [0.005, 0.140],     # fluid in the left-wall band: the height (0.14)
         [0.016, 0.180],     # fluid just outside that band (1.5 l0 = 0.015): ignored
         [-0.005, 0.250]]    # wall particle in the left band, highest: ignored
    kind = [FLUID, FLUID, FLUID, FLUID, WALL, FLUID, FLUID, WALL]
    v = monitor_values(case, particles(x, kind), None, 1.0, SerialDist())
    assert len(v) == 4
    assert v[0] == pytest.approx(0.120 + 0.5 * L0, abs=1e-15)     # particle_radius: + l0/2
    assert v[1] == pytest.approx(0.120 - 0.05, abs=1e-15)         # minus origin, no half-width
    assert v[2] == pytest.approx(0.140 + 0.5 * L0, abs=1e-15)
    assert math.isnan(v[3])                                       # no n* yet: no density


def test_extent_without_fluid_in_band_is_nan():
    case = monitor_case()
    x = [[0.10, 0.05], [0.15, 0.08],       # fluid, all above the floor band, right of the wall band
         [0.10, -0.005], [-0.005, 0.1]]    # wall particles in both bands
    v = monitor_values(case, particles(x, [FLUID, FLUID, WALL, WALL]), None, 1.0, SerialDist())
    assert math.isnan(v[0]) and math.isnan(v[1]) and math.isnan(v[2])
    # no particles at all on this rank
    v = monitor_values(case, particles(np.zeros((0, 2)), []), None, 1.0, SerialDist())
    assert all(math.isnan(a) for a in v)


def test_extent_is_the_maximum_over_ranks():
    # this rank has no fluid in the floor band; another holds one at x = 0.17
    case = monitor_case()
    v = monitor_values(case, particles([[0.10, 0.05]], [FLUID]), None, 1.0, OtherRankDist(0.17))
    assert v[0] == pytest.approx(0.17 + 0.5 * L0, abs=1e-15)
    # and one further than the other rank's wins
    v = monitor_values(case, particles([[0.18, 0.01]], [FLUID]), None, 1.0, OtherRankDist(0.17))
    assert v[0] == pytest.approx(0.18 + 0.5 * L0, abs=1e-15)


def test_connected_extent_stops_at_the_first_long_gap():
    # a column from the floor to 0.30 in steps of l0, then a droplet at 0.40
    col = np.arange(0.005, 0.301, 0.01)
    v = np.concatenate([col, [0.40]])
    assert connected_extent(v, 0.0, 1.5 * L0) == pytest.approx(0.295)
    assert connected_extent(v[::-1], 0.0, 1.5 * L0) == pytest.approx(0.295)   # any order
    assert connected_extent(v, 0.0, 15 * L0) == pytest.approx(0.40)           # gap bridged
    # nothing within gap of the origin: no column
    assert connected_extent(np.array([0.05, 0.06]), 0.0, 1.5 * L0) == -np.inf
    assert connected_extent(np.zeros(0), 0.0, 1.5 * L0) == -np.inf
    # a particle a little behind the origin still starts the walk
    assert connected_extent(np.array([-0.004, 0.01]), 0.0, 1.5 * L0) == pytest.approx(0.01)


def test_extent_with_gap_drops_a_detached_droplet():
    mons = [dict(name="height", type="extent", axis=1, band=2.0, particle_radius=True),
            dict(name="height_c", type="extent", axis=1, band=2.0, particle_radius=True,
                 gap=1.5)]
    case = monitor_case(monitors=mons)
    x = [[0.005, y] for y in np.arange(0.005, 0.101, 0.01)] + [[0.012, 0.25]]
    v = monitor_values(case, particles(x, [FLUID] * len(x)), None, 1.0, SerialDist())
    assert v[0] == pytest.approx(0.25 + 0.5 * L0)          # the droplet
    assert v[1] == pytest.approx(0.095 + 0.5 * L0)         # the column's top


# ---------------------------------------------------------------------------
# monitor_values: density
# ---------------------------------------------------------------------------
def test_density_is_mean_over_interior_fluid():
    case = monitor_case()
    n0 = 6.5
    x = np.column_stack([np.linspace(0.05, 0.15, 7), np.full(7, 0.05)])
    kind = [FLUID, FLUID, FLUID, FLUID, FLUID, WALL, WALL]
    surface = [False, False, True, False, True, False, True]
    n_star = np.array([6.5, 6.0, 1.0, 7.0, 2.0, 3.0, 0.5])
    v = monitor_values(case, particles(x, kind, surface), n_star, n0, SerialDist())
    # interior fluid: 0, 1, 3 -> (6.5 + 6.0 + 7.0) / 3 / n0
    assert v[3] == pytest.approx((6.5 + 6.0 + 7.0) / 3.0 / n0, rel=1e-14)
    # only surface fluid and walls: nothing to average
    surface = [True] * 5 + [False, False]
    v = monitor_values(case, particles(x, kind, surface), n_star, n0, SerialDist())
    assert math.isnan(v[3])


# ---------------------------------------------------------------------------
# WallLines
# ---------------------------------------------------------------------------
def wall_case(wall):
    raw = small_tank(l0=L0)
    raw["walls"] = [wall]
    return from_dict(raw)


RECT = dict(type="rectangle", lower=[0.0, 0.0], upper=[0.2, 0.2])

# The row line lies l0/2 = 0.005 m behind the wall surface: x = -0.005, x = 0.205,
# y = -0.005 (and y = 0.205 when the top is closed).  Points "on" a line are computed as
# pmps computes the line (0.2 + l0/2 is 0.20500000000000002, not the literal 0.205).
ON_RIGHT = 0.2 + 0.5 * L0
RECT_POINTS = [
    # point, behind (closed), behind (open top)
    ((0.10, 0.10), False, False),     # in the water
    ((0.10, -0.004), False, False),   # between the surface and the row line: wet side
    ((0.10, -0.005), True, True),     # on the floor row line
    ((0.10, -0.006), True, True),     # behind the floor
    ((0.2049, 0.10), False, False),
    ((ON_RIGHT, 0.10), True, True),   # on the right wall's row line
    ((0.2051, 0.10), True, True),
    ((-0.0051, 0.05), True, True),    # behind the left wall
    ((-0.005, -0.005), True, True),   # the corner of the row lines
    ((0.08, 0.2049), False, False),
    ((0.08, 0.2051), True, False),    # above the top: behind the lid, free for an open tank
    ((0.08, 0.30), True, False),
    ((-0.10, 0.30), True, True),      # above and outside the left wall
]


@pytest.mark.parametrize("open_top", [False, True], ids=["closed", "open_top"])
def test_wall_lines_rectangle(open_top):
    lines = WallLines(wall_case(dict(RECT, open_top=open_top)))
    pts = np.array([p for p, _, _ in RECT_POINTS])
    want = np.array([o if open_top else c for _, c, o in RECT_POINTS])
    got = lines.behind(pts)
    assert got.dtype == bool and got.shape == (len(pts),)
    assert got.tolist() == want.tolist()
    assert lines.behind(np.zeros((0, 2))).shape == (0,)


SLOPE = [[0.3, 0.1], [0.15, 0.0], [0.0, 0.0]]     # from the right, down a slope, then flat


def slope_points():
    """(points, behind when the fluid is above) around the slope polyline."""
    t = np.array([0.15, 0.1]) / math.hypot(0.15, 0.1)
    n = np.array([t[1], -t[0]])                    # the slope's normal pointing down-right
    m = np.array([0.225, 0.05])                    # the middle of the slope segment
    return [
        ((0.10, 0.05), False),            # above the flat part, in the water
        ((0.10, -0.004), False),          # between the surface and the row line
        ((0.10, -0.005), True),           # on the row line (exactly)
        ((0.10, -0.006), True),
        ((0.05, -0.20), True),            # far below
        (tuple(m - 0.03 * n), False),     # above the slope
        (tuple(m + 0.004 * n), False),    # short of the slope's row line
        (tuple(m + 0.006 * n), True),     # beyond it
    ]


def test_wall_lines_polyline_fluid_side_right():
    # travelling right to left, the right-hand side is up: the water lies above
    lines = WallLines(wall_case(dict(type="polyline", points=SLOPE, fluid_side="right")))
    pts = slope_points()
    got = lines.behind(np.array([p for p, _ in pts]))
    assert got.tolist() == [b for _, b in pts]


def test_wall_lines_polyline_fluid_side_left_is_the_mirror():
    # the same points with the fluid on the left of travel (below): the row line moves to
    # y = +0.005 above the flat part, so the water's side and the dry side swap
    lines = WallLines(wall_case(dict(type="polyline", points=SLOPE, fluid_side="left")))
    pts = np.array([[0.10, 0.05], [0.10, 0.0051], [0.10, 0.0049], [0.10, -0.006]])
    assert lines.behind(pts).tolist() == [True, True, False, False]


def test_wall_lines_count_only_fluid():
    lines = WallLines(wall_case(dict(RECT, open_top=True)))
    x = [[0.10, 0.10], [0.10, -0.006], [0.21, 0.05], [-0.005, 0.05],   # fluid: 3 behind
         [0.10, -0.005], [0.205, 0.10]]                                # wall particles on the lines
    kind = [FLUID, FLUID, FLUID, FLUID, WALL, WALL]
    assert lines.count(particles(x, kind), SerialDist()) == 3
    assert lines.count(particles(x[:1], kind[:1]), SerialDist()) == 0


# ---------------------------------------------------------------------------
# analysis.high_pass_rms
# ---------------------------------------------------------------------------
def test_high_pass_rms_of_sine_on_a_ramp():
    # a 10 Hz sine of amplitude 0.3 on a slow ramp; the running mean over two periods
    # removes the ramp (exactly, inside: a symmetric window) and almost all the sine's
    # mean, so the RMS of what is left is amplitude / sqrt 2 (within ~1 %: the truncated
    # windows at both ends and the 1/201 of the sine that the window's extra sample keeps)
    t = np.arange(0, 20001) * 1e-3
    amp = 0.3
    ramp = 2.0 + 0.5 * t
    sine = amp * np.sin(2 * np.pi * 10.0 * t + 0.3)
    got = high_pass_rms(t, ramp + sine, 0.2)
    assert got == pytest.approx(amp / math.sqrt(2), rel=1e-2)
    # the ramp alone leaves next to nothing (only the two half-window ends)
    assert high_pass_rms(t, ramp, 0.2) < 0.01 * amp
    # a constant leaves exactly nothing
    assert high_pass_rms(t, np.full(len(t), 7.0), 0.2) == pytest.approx(0.0, abs=1e-12)
    # and with too few samples there is no figure
    assert math.isnan(high_pass_rms(t[:2], sine[:2], 0.2))


# ---------------------------------------------------------------------------
# analysis.monitor_reference_error
# ---------------------------------------------------------------------------
# The data files' own scalings (their headers): front Z = z/a against T = t sqrt(2 g/a);
# height H = eta/(2 a) against tau = t sqrt(g/a).
SCALINGS = {
    "front": ("martin_moyce_1952_front_n2_2_table2.csv", math.sqrt(2 * G / A), A),
    "height": ("martin_moyce_1952_height_n2_2_table6.csv", math.sqrt(G / A), 2 * A),
}


def read_table(file):
    """(time, value) columns 0 and 1 of a data file, read here independently."""
    with open(f"{DATA}/{file}", encoding="utf-8") as f:
        rows = [ln.split(",") for ln in f if ln.strip() and not ln.startswith("#")][1:]
    return np.array([float(r[0]) for r in rows]), np.array([float(r[1]) for r in rows])


def dam_case_dict():
    """The validated case dict, as a run writes it to case.yaml (lists, not tuples)."""
    raw = small_tank(l0=L0)
    raw["monitors"] = [
        dict(name="front", type="extent", axis=0, band_axis=1, band=2.0, particle_radius=True,
             reference="martin_moyce_1952_front_n2_2_table2.csv", scale=A),
        dict(name="height", type="extent", axis=1, band_axis=0, band=2.0, particle_radius=True,
             reference="martin_moyce_1952_height_n2_2_table6.csv", scale=A),
        dict(name="density", type="density"),
    ]
    d = json.loads(json.dumps(from_dict(raw).to_dict()))
    assert isinstance(d["monitors"], list) and d["monitors"][0]["scale"] == A
    return d


def write_probes(run_dir, t, columns):
    """probes.csv in the format of pmps.io.probes.ProbeTable (%.9g)."""
    names = list(columns)
    with open(run_dir / "probes.csv", "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for k in range(len(t)):
            f.write(",".join(f"{v:.9g}" for v in [t[k]] + [columns[c][k] for c in names]) + "\n")


@pytest.mark.parametrize("name", ["front", "height"])
def test_reference_error_of_the_reference_itself(tmp_path, name):
    file, tfac, vfac = SCALINGS[name]
    T, Z = read_table(file)
    other = "height" if name == "front" else "front"
    # one extra row after the last reference time: a history that ends exactly there could
    # lose that point to the %.9g round-off of its time (ts.max() a hair below T.max())
    Ts, Zs = np.append(T, T[-1] + 0.5), np.append(Z, Z[-1])
    write_probes(tmp_path, Ts / tfac, {name: Zs * vfac, other: np.ones(len(Ts)),
                                       "density": np.ones(len(Ts))})
    e = monitor_reference_error(tmp_path, dam_case_dict(), name)
    assert e["reference"] == file
    assert e["points"] == int((T > 0).sum())          # T = 0 (the initial state) is left out
    assert e["rms"] == pytest.approx(0.0, abs=1e-6)   # %.9g round-off only
    assert abs(e["mean_signed"]) < 1e-6
    assert abs(e["best_shift"]) <= 0.0025 + 1e-12      # the grid point nearest 0
    # the same history 0.1 higher (dimensionless): RMS and mean error 0.1
    write_probes(tmp_path, Ts / tfac, {name: (Zs + 0.1) * vfac, other: np.ones(len(Ts)),
                                       "density": np.ones(len(Ts))})
    e = monitor_reference_error(tmp_path, dam_case_dict(), name)
    assert e["points"] == int((T > 0).sum())
    assert e["rms"] == pytest.approx(0.1, rel=1e-6)
    assert e["mean_signed"] == pytest.approx(0.1, rel=1e-6)


def test_reference_error_z_max_leaves_out_high_points(tmp_path):
    T, Z = read_table(SCALINGS["front"][0])
    _, tfac, vfac = SCALINGS["front"]
    write_probes(tmp_path, T / tfac, {"front": (Z + 0.1) * vfac, "height": np.ones(len(T)),
                                      "density": np.ones(len(T))})
    e = monitor_reference_error(tmp_path, dam_case_dict(), "front", z_max=3.0)
    assert e["points"] == int(((T > 0) & (Z <= 3.0)).sum()) == 10
    assert e["rms"] == pytest.approx(0.1, rel=1e-6)
    # the simulated history only to T = 2.1: later reference points are left out
    Ts = np.append(T[T <= 2.0], 2.1)
    Zs = np.interp(Ts, T, Z)
    write_probes(tmp_path, Ts / tfac, {"front": Zs * vfac, "height": np.ones(len(Ts)),
                                       "density": np.ones(len(Ts))})
    e = monitor_reference_error(tmp_path, dam_case_dict(), "front")
    assert e["points"] == int(((T > 0) & (T <= 2.1)).sum()) == 7
    assert e["rms"] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("shift", [0.15, -0.2])
def test_reference_error_recovers_a_time_shift(tmp_path, shift):
    # the simulation runs `shift` (dimensionless T) late: z_sim(T) = Z(T - shift); written
    # densely so that the interpolation between rows is the table's own piecewise-linear curve
    file, tfac, vfac = SCALINGS["front"]
    T, Z = read_table(file)
    Ts = np.linspace(0.0, T.max() + 0.6, 2001)
    zs = np.interp(Ts - shift, T, Z)
    write_probes(tmp_path, Ts / tfac, {"front": zs * vfac, "height": np.ones(len(Ts)),
                                       "density": np.ones(len(Ts))})
    e = monitor_reference_error(tmp_path, dam_case_dict(), "front")
    assert e["best_shift"] == pytest.approx(shift, abs=0.005 + 1e-9)   # the grid step 0.005
    assert e["rms_best_shift"] < 1e-3                  # measured ~1e-4 (dense sampling)
    assert e["rms"] > 5 * e["rms_best_shift"]
    # late (shift > 0) means behind the reference, early means ahead
    assert np.sign(e["mean_signed"]) == -np.sign(shift)


def test_density_before_the_first_step_is_n0_of_the_start(tmp_path):
    """The probe row at t = 0 reports n^0/n0 of the interior fluid (there is no n* yet;
    it was nan): the particles start on the lattice n0 is computed on, so 1 to within
    the wall layer's deficit, next to the first step's n*/n0."""
    from pmps.run import Run
    raw = small_tank(l0=0.02, width=0.2, depth=0.1, end=0.002, preset="improved")
    raw["monitors"] = [{"name": "density", "type": "density"}]
    Run(from_dict(raw), str(tmp_path / "run"), quiet=True).run()
    rows = np.genfromtxt(tmp_path / "run" / "probes.csv", delimiter=",", names=True)
    assert rows["time"][0] == 0.0 and np.isfinite(rows["density"]).all()
    assert rows["density"][0] == pytest.approx(1.0, abs=1e-3)
    assert rows["density"][0] == pytest.approx(rows["density"][1], abs=1e-3)
