"""Case files: the YAML schema, its validation, and the frozen dataclasses a run is built from.

Every key of a case file is declared once, in :data:`SCHEMA`, with its type, default,
unit and meaning; :func:`load` validates a file against it and :func:`reference`
prints the documentation (``python -m pmps keys``). All quantities are SI.

A bad case raises :class:`CaseError` whose message names the key (``time.end``,
``walls[1].points``) and what was expected; the command line prints it on one line
and exits with status 2 before anything is written.
"""
from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import yaml


class CaseError(ValueError):
    """A case file (or an override) that does not satisfy the schema."""


# ---------------------------------------------------------------------------
# The schema.  Each leaf is  Key(type, default, doc).  REQUIRED marks keys with no
# default.  Types: 'float', 'float+' (> 0), 'float0+' (>= 0), 'int+', 'int0+', 'bool',
# 'str', ('choice', (...)), 'vector' (list of d numbers), 'points' (list of vectors),
# 'fraction' (0 < x <= 1), 'map' (free mapping of str -> scalar).
# ---------------------------------------------------------------------------
REQUIRED = object()


@dataclass(frozen=True)
class Key:
    type: Any
    default: Any
    doc: str


@dataclass(frozen=True)
class Section:
    keys: dict
    doc: str
    # a list of such mappings (fluid blocks, walls, probes) when True
    many: bool = False


WALL_TYPES = ("rectangle", "polyline")

SCHEMA = {
    "name": Key("str", "case", "Name of the case, used in output and plots."),
    "domain": Section(
        {
            "lower": Key("vector", REQUIRED, "Lower corner of the computational box [m]."),
            "upper": Key("vector", REQUIRED, "Upper corner of the computational box [m]. "
                         "Every particle (fluid, wall and dummy rows) must start inside; "
                         "a particle that leaves it during the run is removed and counted "
                         "in summary.json (particles_left_domain)."),
        },
        "The box that holds every particle. Its length sets the space dimension d.",
    ),
    "particles": Section(
        {
            "l0": Key("float+", REQUIRED, "Initial particle spacing l0 [m]."),
            "jitter": Key("float0+", 0.0, "Random displacement of the fluid particles at "
                          "t = 0, uniform in [-jitter, jitter] l0 along each axis (stress "
                          "tests of perturbed lattices); below 0.5."),
            "seed": Key("int0+", 0, "Seed of the jitter's random numbers."),
        },
        "Resolution.",
    ),
    "fluid": Section(
        {
            "lower": Key("vector", REQUIRED, "Lower corner of a block of water [m]."),
            "upper": Key("vector", REQUIRED, "Upper corner of the block [m]. The block is "
                         "filled from its lower corner with a square lattice of spacing l0 "
                         "whose particles sit at cell centres (l0/2 inside each face): "
                         "floor(L/l0) particles along a side of length L, so a side that is "
                         "not a whole number of l0 is filled short of its upper face."),
        },
        "Blocks of fluid at rest at t = 0.",
        many=True,
    ),
    "walls": Section(
        {
            "type": Key(("choice", WALL_TYPES), REQUIRED,
                        "rectangle: a box with the fluid inside; polyline: an open or "
                        "closed chain of straight segments."),
            "lower": Key("vector", None, "rectangle: lower corner of the wall surface [m]."),
            "upper": Key("vector", None, "rectangle: upper corner of the wall surface [m]."),
            "open_top": Key("bool", False, "rectangle: leave the top side out (an open tank)."),
            "points": Key("points", None, "polyline: vertices of the wall surface [m], at "
                          "least two."),
            "fluid_side": Key(("choice", ("left", "right")), "left",
                              "polyline: the side of the direction of travel on which the "
                              "fluid lies."),
            "beta": Key("fraction", 0.5, "single_layer walls: an active wall particle of this "
                        "wall is a surface (P = 0) particle when n* < beta n0 (eq. 29)."),
        },
        "Walls. The coordinates are the physical wall surface; pmps places one row of wall "
        "particles l0/2 behind it (so the first fluid row, l0/2 in front, is l0 away) and, "
        "for the dummy wall model, rows of dummy particles behind that. A closed polyline "
        "is a container (fluid inside) or, with the fluid on its outside, an obstacle; "
        "an obstacle must be more than l0 across (more than (2 dummy_rows + 1) l0 with "
        "dummy rows), or its rows would turn inside out (a case error).",
        many=True,
    ),
    "physics": Section(
        {
            "density": Key("float+", 1000.0, "Fluid density rho [kg/m^3]."),
            "viscosity": Key("float0+", 1.0e-6, "Kinematic viscosity nu [m^2/s]; 0 skips "
                             "the viscous term entirely."),
            "gravity": Key("vector", None, "Body force per unit mass [m/s^2]; default "
                           "-9.81 along the last axis."),
        },
        "Physical constants.",
    ),
    "scheme": Section(
        {
            "preset": Key(("choice", ("improved", "original")), "improved",
                          "Where the keys below left out take their values: improved (the "
                          "paper's scheme, section 'Schemes' of README) or original "
                          "(Koshizuka & Oka 1996 with its safeguards)."),
            "kernel": Key(("choice", ("mps", "wendland")), None,
                          "Weight function: mps, w = re/r - 1 (Koshizuka & Oka), or "
                          "wendland, w = (1 - r/re)^4 (1 + 4 r/re)."),
            "re_n": Key("float+", 2.1, "Radius for number density and gradient, in units of l0."),
            "re_lap": Key("float+", None, "Radius for the Laplacian (PPE, viscosity), in units of "
                          "l0; default from scheme.preset: 3.1 improved, 4.0 original."),
            "wall_model": Key(("choice", ("dummy", "single_layer")), None,
                              "dummy: one wall row in the PPE plus rows of dummy particles "
                              "behind it that only add number density; single_layer: one "
                              "row, no dummies (eqs. 27-29): a wall particle with no fluid "
                              "within re_n is inactive (P = 0), an active one is a surface "
                              "particle when n* < walls[k].beta n0."),
            "wall_surface": Key(("choice", ("density", "near_surface")), None,
                                "single_layer: which active wall particles are surface (P = 0) "
                                "particles: density, n* < walls[k].beta n0 (eq. 29); "
                                "near_surface, the same only for wall particles with a "
                                "free-surface fluid particle within re_n (a covered corner, "
                                "whose n* is low because of the wall's shape, stays in the PPE)."),
            "wall_pressure": Key(("choice", ("ppe", "extrapolated")), "ppe",
                                 "single_layer: pressure of the active, free wall particles "
                                 "used by the gradient and written out: ppe, their own PPE "
                                 "row's solution; extrapolated, the Shepard average over the "
                                 "fluid within re_n of P_j + rho g.(x_wall - x_j) (Adami et al. "
                                 "2012), the wall rows staying in the PPE."),
            "dummy_rows": Key("int0+", None, "Rows of dummy particles behind each wall row "
                              "(dummy model); default ceil(re_lap) - 1, enough to fill re_lap."),
            "source": Key(("choice", ("original", "step", "step+relax", "mixed", "div+relax")), None,
                          "PPE source, -lap P = (rho/dt^2) S / n0 with S: original, "
                          "relaxation (n* - n0) (eq. 11); step, relaxation (n* - n^t) "
                          "(eq. 27); step+relax, alpha (n* - n^t) + gamma (n^t - n0) on fluid, "
                          "alpha (n* - n^t) on walls; mixed (Tanaka & Masunaga, eq. 18), "
                          "-dt n0 div u* + gamma (n^t - n0); div+relax, alpha (-dt n0 div u*) "
                          "+ gamma (n^t - n0) on fluid, alpha (-dt n0 div u*) on walls."),
            "relaxation": Key("fraction", None, "Factor on the original and step sources "
                              "(the Koshizuka group's sample code uses 0.2)."),
            "alpha": Key("float0+", 0.2, "step+relax: weight of the step term (n* - n^t)."),
            "gamma": Key("float0+", 0.05, "step+relax and mixed: weight of the pull of n^t "
                         "back to n0."),
            "relax_smoothing": Key("bool", False, "step+relax, mixed and div+relax: the gamma "
                                   "term uses the Shepard average of n^t - n0 over the "
                                   "non-surface fluid neighbours within re_lap instead of the "
                                   "particle's own value (filters particle-scale disorder)."),
            "compressibility": Key("float0+", 0.0, "Artificial compressibility kappa [1/Pa] "
                                   "(Khayyer & Gotoh 2009, eq. 13, with c_s^2 = 1/(kappa rho)): "
                                   "adds kappa rho/dt^2 to the PPE diagonal; 0 = off."),
            "surface_rule": Key(("choice", ("single", "two_radius", "divergence")), None,
                                "Free-surface rule for fluid: single, n* < beta n0 (eq. 24); "
                                "two_radius, n*(re_n) < beta n0 AND n*(re_lap) < beta2 n0_lap "
                                "(eq. 26); divergence (Lee et al. 2008), div r = d "
                                "n*(re_lap)/n0_lap < surface_divergence."),
            "surface_beta": Key("fraction", 0.97, "beta of the single and two_radius rules."),
            "surface_beta2": Key("fraction", 0.85, "beta2 (on re_lap) of the two_radius rule."),
            "surface_divergence": Key("float+", 1.5, "Threshold of the divergence rule "
                                      "(about d inside the fluid)."),
            "gradient": Key(("choice", ("original", "cmps", "corrected", "symmetric", "balanced")), None,
                            "Pressure gradient: original, eq. 4, (P_j - P_hat_i) with P_hat_i "
                            "the minimum over i and its neighbours; cmps, eq. 12 as printed, "
                            "(P_i + P_j - P_hat_i - P_hat_j), momentum-conserving but no force on a "
                            "linear field; symmetric, eq. 12 without P_hat, (P_i + P_j): "
                            "momentum-conserving and exact on the perfect lattice, but off by "
                            "2 P_i d/n0 sum_j r_ij/|r_ij|^2 w_ij on a disordered one (measured: "
                            "noisy still tank, the 4 mm dam break blows up; README 'Schemes'); "
                            "corrected, eq. 4 times the inverse of the correction matrix C_i = "
                            "d/n0 sum_j w_ij r_ij r_ij^T/|r_ij|^2 (Khayyer & Gotoh 2011): exact "
                            "for a linear field on any arrangement but for the (P_i - P_hat_i) "
                            "C_i^-1 sum_j r_ij/|r_ij|^2 w_ij term of the minimum (eq. 4 where "
                            "det C_i < gradient_min_det); balanced, the pair form (P_i + P_j) on "
                            "pair vectors corrected so that they sum to zero on every solved "
                            "fluid row (one graph-Laplacian solve per component, options "
                            "-bal_*), plus gradient_stabiliser times eq. 12: momentum-"
                            "conserving and exact on the perfect lattice (README 'Schemes')."),
            "gradient_stabiliser": Key("float0+", 0.25, "balanced gradient: weight of its eq. 12 "
                                       "term, the repulsion that keeps close pairs apart (still "
                                       "tank, 10 mm: 0 and 0.1 unstable or noisy, 0.25 probe A "
                                       "0.990, 0.5 reads 0.966: it carries some of the weight)."),
            "gradient_min_det": Key("float0+", 0.85, "corrected gradient: below this det C_i "
                                    "(1 on the perfect lattice) eq. 4 is used uncorrected (with 0.3 the "
                                    "truncated rows under the free surface were corrected too "
                                    "and the surface splashed; 0.85 leaves them to eq. 4)."),
            "regularisation": Key(("choice", ("none", "xsph", "shifting")), None,
                                  "Particle regularisation: none; xsph: particles move with "
                                  "u_i + epsilon sum_j (u_j - u_i) w_ij / n0 over fluid "
                                  "neighbours (Monaghan & Kos 1999), the velocity itself "
                                  "unchanged; shifting: interior (non-surface) fluid particles "
                                  "move by -shifting_coefficient l0^2 grad C, grad C_i = d/n0 "
                                  "sum_j r_ij/|r_ij|^2 w_ij (towards emptier space; Xu et al. "
                                  "2009 in MPS form)."),
            "xsph_epsilon": Key("float0+", 0.05, "epsilon of the xsph regularisation."),
            "shifting_coefficient": Key("float0+", 0.01, "Coefficient of the shifting "
                                        "regularisation (dimensionless)."),
            "shifting_max": Key("float0+", 0.0, "Largest shift of one particle in one step, in "
                                "units of l0 (longer shifts are scaled down); 0 = no cap."),
            "shifting_near_surface": Key("bool", True, "Shift the fluid particles within re_n "
                                         "of a free-surface particle too (False: only those "
                                         "with a full fluid neighbourhood move)."),
            "clamp_negative": Key("bool", None, "Safeguard: set negative pressures to 0 "
                                  "before the gradient."),
            "collision": Key("bool", None, "Safeguard: collision model, pairs that approach "
                             "each other and come closer than collision_distance during the "
                             "step (swept from the step's start with the predicted "
                             "velocities) exchange momentum."),
            "collision_distance": Key("float+", 0.5, "Collision distance, in units of l0."),
            "restitution": Key("float0+", 0.2, "Coefficient of restitution of the collision model."),
            "wall_reflection": Key("bool", True, "Safeguard (2D): a fluid particle whose path "
                                   "over a step crossed a wall surface from the fluid side is "
                                   "mirrored back through it and loses its velocity into the "
                                   "wall (summary.json 'wall_reflections' counts them; water "
                                   "spilling over a wall's free end is left alone)."),
        },
        "The numerical scheme and its safeguards (method.md sections 2-5, 8). Keys shown "
        "with default None take it from the preset.",
    ),
    "time": Section(
        {
            "end": Key("float+", REQUIRED, "End time of the run [s]."),
            "courant": Key("float+", None, "Courant number C: dt <= C l0 / max|u|; default "
                           "from scheme.preset: 0.6 improved, 0.4 original (section "
                           "'Schemes' of README)."),
            "dt_max": Key("float+", 1.0e-3, "Largest time step [s]."),
            "dt_min": Key("float+", 1.0e-7, "Smallest time step [s]; a run that needs less "
                          "stops with an error (it is blowing up)."),
            "max_speed": Key("float+", None, "Stop with an error when a fluid particle is "
                             "faster than this [m/s]; default 100 sqrt(g L), L the domain size."),
        },
        "Time control.",
    ),
    "output": Section(
        {
            "interval": Key("float+", 0.1, "Time between frames written to state.h5 [s]; the "
                            "final state is a frame too."),
            "probe_interval": Key("float0+", 0.0, "Time between rows of probes.csv [s]; 0 "
                                  "writes a row every step."),
            "progress": Key("float0+", 5.0, "Wall-clock seconds between progress lines on "
                            "rank 0; 0 silences them."),
        },
        "What is written into the run directory (see --out).",
    ),
    "probes": Section(
        {
            "name": Key("str", REQUIRED, "Column header in probes.csv."),
            "position": Key("vector", REQUIRED, "Where the pressure is read [m]."),
            "radius": Key("float+", None, "Averaging radius, in units of l0 (default re_n). "
                          "The probe reads the Shepard average sum_j W_j P_j / sum_j W_j over "
                          "fluid and wall particles within the radius, W the Wendland "
                          "weight, like a sensor of finite area."),
        },
        "Named points where pressure is recorded in probes.csv [Pa].",
        many=True,
    ),
    "monitors": Section(
        {
            "name": Key("str", REQUIRED, "Column header in probes.csv."),
            "type": Key(("choice", ("extent", "density", "kinetic_energy")), REQUIRED,
                        "extent: the largest coordinate along `axis` of the fluid particles "
                        "that lie within `band` l0 of `band_from` along `band_axis`, minus "
                        "`origin` [m] (a surge front, a residual column height); density: "
                        "the mean n*/n0 over interior (non-surface) fluid particles [-]; "
                        "kinetic_energy: sum of rho l0^d |u|^2 / 2 over fluid particles "
                        "[J, per metre of depth in 2D]."),
            "axis": Key("int0+", 0, "extent: the axis measured along."),
            "band_axis": Key("int0+", None, "extent: the axis of the band (default: the last "
                             "axis if `axis` is 0, else axis 0)."),
            "band_from": Key("float", 0.0, "extent: where the band starts along band_axis "
                             "(a wall surface) [m]."),
            "band": Key("float+", 2.0, "extent: width of the band, in units of l0."),
            "origin": Key("float", 0.0, "extent: the value is measured from this coordinate [m]."),
            "gap": Key("float0+", 0.0, "extent: when > 0, only particles connected to `origin` "
                       "count: walking up from origin through the band's particles, an empty "
                       "stretch longer than gap l0 ends the walk (a splash droplet above the "
                       "column is not its top); 0: the largest coordinate in the band."),
            "particle_radius": Key("bool", False, "extent: add l0/2, the half-width a "
                                   "particle stands for, to the furthest particle centre."),
            "reference": Key("str", None, "Reference data to plot against (a file of "
                             "pmps/data, e.g. martin_moyce_1952_front_n2_2_table2.csv)."),
            "scale": Key("float+", None, "Length scale of the reference data [m] (the "
                         "column width a of a dam break)."),
        },
        "Quantities written to probes.csv beside the probes, every probe row.",
        many=True,
    ),
    "solver": Section(
        {
            "prefix": Key("str", "ppe_", "PETSc options prefix of the pressure solver."),
            "warm_start": Key("bool", False, "Start the KSP from each particle's pressure of "
                              "the previous step instead of zero."),
            "reuse_preconditioner": Key("int+", 1, "Solves that share one preconditioner: "
                                        "it is rebuilt every k steps and whenever a particle "
                                        "changes rank; 1 = rebuilt every step (measured: "
                                        "BoomerAMG kept 5 steps, one rank, 4 mm dam break: "
                                        "iterations 5.9 -> 8.6, PPE time -30 %; on 2 ranks "
                                        "migration forces most rebuilds)."),
            "options": Key("map", {}, "PETSc options (without the prefix and dash) used "
                           "unless given on the command line, e.g. {ksp_rtol: 1.0e-10}. "
                           "Defaults: ksp_type cg, ksp_rtol 1e-6; without a pc_type, bjacobi "
                           "with ICC below 8000 rows and hypre BoomerAMG from there (README: "
                           "PETSc options)."),
        },
        "The pressure Poisson solver (PETSc KSP).",
    ),
    "parallel": Section(
        {
            "axis": Key("int0+", None, "Axis along which ranks own slabs; default: the "
                        "longest axis of the domain across gravity (water settles into a "
                        "layer under gravity, and cuts across the layer keep the halo "
                        "thin); the longest axis when there is no gravity."),
            "rebalance_every": Key("int0+", 50, "Steps between re-cutting the slabs so each "
                                   "rank holds the same number of particles; 0 = never."),
        },
        "Domain decomposition over MPI ranks.",
    ),
}


# ---------------------------------------------------------------------------
# The dataclasses handed to the rest of pmps.
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Box:
    lower: tuple
    upper: tuple


@dataclass(frozen=True)
class Wall:
    type: str
    lower: tuple | None
    upper: tuple | None
    open_top: bool
    points: tuple | None
    fluid_side: str
    beta: float


@dataclass(frozen=True)
class Physics:
    density: float
    viscosity: float
    gravity: tuple


@dataclass(frozen=True)
class Scheme:
    preset: str
    kernel: str
    re_n: float
    re_lap: float
    wall_model: str
    wall_surface: str
    wall_pressure: str
    dummy_rows: int
    source: str
    relaxation: float
    alpha: float
    gamma: float
    relax_smoothing: bool
    compressibility: float
    surface_rule: str
    surface_beta: float
    surface_beta2: float
    surface_divergence: float
    gradient: str
    gradient_min_det: float
    gradient_stabiliser: float
    regularisation: str
    xsph_epsilon: float
    shifting_coefficient: float
    shifting_max: float
    shifting_near_surface: bool
    clamp_negative: bool
    collision: bool
    collision_distance: float
    restitution: float
    wall_reflection: bool


# The two coherent starting points; any key given in the case file wins.
PRESETS = {
    # Koshizuka & Oka (1996) with the safeguards of method.md section 8
    "original": dict(kernel="mps", wall_model="dummy", source="original", relaxation=0.2,
                     surface_rule="single", regularisation="none", clamp_negative=True,
                     collision=True, gradient="original", wall_surface="density", re_lap=4.0),
    # the paper's scheme as method.md section 9 measured it stable (single layer, step+relax,
    # two-radius rule, Wendland), with three changes measured on the still tank and the
    # dam break (README 'Schemes'): the corrected gradient, the near-surface wall rule
    # and shifting instead of XSPH; re_lap = 3.1 (method.md: "also common") instead of 4.0:
    # 30 instead of 50 PPE nonzeros a row, the same accuracy (measured, README 'Schemes':
    # still tank 10 / 5 mm probe A mean 0.994 / 0.996, std 0.003 / 0.001, field RMS 0.006 /
    # 0.002 against 0.995 / 0.996, 0.003 / 0.001, 0.007 / 0.004; dam-break front 0.184 /
    # 0.223 a at 8 / 4 mm against 0.196 / 0.215 a); the 4 mm headline in 0.75 of the time
    # (7.36 / 8.19 s -> 5.54 / 6.12 s, alternating)
    "improved": dict(kernel="wendland", wall_model="single_layer", source="step+relax",
                     relaxation=1.0, surface_rule="two_radius", regularisation="shifting",
                     clamp_negative=False, collision=False, gradient="corrected",
                     wall_surface="near_surface", re_lap=3.1),
}


# Default Courant number of each preset (measured on the dam break, 2 ranks, with the
# case files' collision model).  Improved: 0.6.  It was 0.4 until the collision model
# was swept over the step (operators.collision_impulse): the 2 mm dam break to 1 s
# at 0.6 shot two particles out, because two splash particles 0.67 l0 apart closing at
# 1.1 l0 a step passed each other between the pointwise model's looks, ended 0.07 l0
# apart and the PPE threw them apart at 47 m/s (one through the floor corner, one out of
# the top); that run took 3748 steps (its spikes shrink the step).  With the swept model
# and path-based wall reflection: nothing lost, no particle in a wall, 2353 steps, front
# 0.265 a, probe B 0.020 (at 0.4 before: 3654 steps, 0.265 a, 0.025).  4 mm to 0.38 s,
# C = 0.4 / 0.6: front 0.218 / 0.226 a, 625 / 490 steps; to 2.5 s nothing lost at 0.4,
# 0.5 and 0.6 (4 and 8 mm; before, 0.5 lost two at 4 mm).  Above 0.6 dt_max binds (0.8,
# before the change: 459 against 462 steps).  Original: 0.4 (0.2 before: with the pointwise
# model 1 of 9 8 mm runs to 1 s that differ only by rounding blew up at 0.4, at t = 0.74 s,
# a pair closing to 0.33 l0 in one step, the same pass-through).  With the swept model, at
# 0.4, 2 ranks: 8 mm to 1 s on 1 and 2 ranks and with three 1e-6 l0 jitters, to 2.5 s,
# 4 mm to 1 and 2.5 s, 2 mm to 1 s: all finish, nothing lost, no particle in a wall; 4 mm
# to 1 s front 0.281 a, probe B 0.108 (0.300 a, 0.253 at 0.2 in 3126 instead of 1594
# steps); 2 mm 3250 instead of 7033 steps, 0.316 a, B 0.174 (0.322 a, 0.441).
PRESET_COURANT = {"improved": 0.6, "original": 0.4}


@dataclass(frozen=True)
class Time:
    end: float
    courant: float
    dt_max: float
    dt_min: float
    max_speed: float


@dataclass(frozen=True)
class Output:
    interval: float
    probe_interval: float
    progress: float


@dataclass(frozen=True)
class Probe:
    name: str
    position: tuple
    radius: float


@dataclass(frozen=True)
class Monitor:
    name: str
    type: str
    axis: int
    band_axis: int
    band_from: float
    band: float
    origin: float
    gap: float
    particle_radius: bool
    reference: str | None
    scale: float | None


@dataclass(frozen=True)
class Solver:
    prefix: str
    warm_start: bool
    reuse_preconditioner: int
    options: dict


@dataclass(frozen=True)
class Parallel:
    axis: int
    rebalance_every: int


@dataclass(frozen=True)
class Case:
    name: str
    dim: int
    domain: Box
    l0: float
    jitter: float
    seed: int
    fluid: tuple
    walls: tuple
    physics: Physics
    scheme: Scheme
    time: Time
    output: Output
    probes: tuple
    monitors: tuple
    solver: Solver
    parallel: Parallel
    source_file: str | None = None

    @property
    def particles(self):   # (interim: the case package nests these)
        from types import SimpleNamespace
        return SimpleNamespace(l0=self.l0, jitter=self.jitter, seed=self.seed)

    def to_dict(self) -> dict:
        """The case as a case file, every key given (defaults and preset values filled
        in): what a run writes to case.yaml and the HDF5 header; ``from_dict`` of it is
        this case again, so a run directory's case.yaml runs as it is."""
        d = dataclasses.asdict(self)
        out = {"name": d["name"], "domain": d["domain"],
               "particles": {"l0": d["l0"], "jitter": d["jitter"], "seed": d["seed"]}}
        out.update((k, d[k]) for k in SCHEMA if k not in out)
        return _plain(out)


def _plain(obj):
    """Tuples to lists, recursively (YAML/JSON friendly, and what a case file holds)."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


# ---------------------------------------------------------------------------
# Validation.
# ---------------------------------------------------------------------------
def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_leaf(path, typ, v, dim):
    def fail(expected):
        raise CaseError(f"{path}: expected {expected}, got {v!r}")

    if isinstance(typ, tuple) and typ[0] == "choice":
        if v not in typ[1]:
            fail("one of " + ", ".join(typ[1]))
        return v
    if typ == "str":
        if not isinstance(v, str) or not v:
            fail("a non-empty string")
        return v
    if typ == "bool":
        if not isinstance(v, bool):
            fail("true or false")
        return v
    if typ in ("float", "float+", "float0+", "fraction"):
        if isinstance(v, str):   # YAML 1.1 reads 1e-3 (no dot) as a string
            try:
                v = float(v)
            except ValueError:
                fail("a number")
        if not _is_number(v):
            fail("a number")
        v = float(v)
        if typ == "float+" and not v > 0:
            fail("a positive number")
        if typ == "float0+" and not v >= 0:
            fail("a number >= 0")
        if typ == "fraction" and not 0 < v <= 1:
            fail("a number in (0, 1]")
        return v
    if typ in ("int+", "int0+"):
        if not isinstance(v, int) or isinstance(v, bool):
            fail("a whole number")
        if typ == "int+" and v < 1:
            fail("a whole number >= 1")
        if typ == "int0+" and v < 0:
            fail("a whole number >= 0")
        return v
    if typ == "vector":
        if not isinstance(v, (list, tuple)) or not all(_is_number(c) for c in v):
            fail("a list of numbers")
        if dim is not None and len(v) != dim:
            fail(f"a list of {dim} numbers (the dimension of domain)")
        return tuple(float(c) for c in v)
    if typ == "points":
        if not isinstance(v, (list, tuple)) or len(v) < 2:
            fail("a list of at least two points")
        return tuple(_check_leaf(f"{path}[{k}]", "vector", p, dim) for k, p in enumerate(v))
    if typ == "map":
        if not isinstance(v, dict):
            fail("a mapping")
        for k, x in v.items():
            if not isinstance(k, str) or not (isinstance(x, (str, int, float, bool)) or x is None):
                raise CaseError(f"{path}.{k}: expected a scalar PETSc option value, got {x!r}")
        return dict(v)
    raise AssertionError(typ)


def _check_mapping(path, section, raw, dim):
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise CaseError(f"{path}: expected a mapping of keys, got {raw!r}")
    for k in raw:
        if k not in section.keys:
            raise CaseError(f"{path}.{k}: unknown key (expected one of: "
                            + ", ".join(section.keys) + ")")
    out = {}
    for k, key in section.keys.items():
        if k in raw and raw[k] is not None:
            out[k] = _check_leaf(f"{path}.{k}", key.type, raw[k], dim)
        elif key.default is REQUIRED:
            raise CaseError(f"{path}.{k}: missing (required: {key.doc})")
        else:
            out[k] = copy.deepcopy(key.default)
    return out


def _section(name, raw, dim):
    spec = SCHEMA[name]
    value = raw.get(name)
    if spec.many:
        if value is None:
            value = []
        if not isinstance(value, list):
            raise CaseError(f"{name}: expected a list of mappings, got {value!r}")
        return [_check_mapping(f"{name}[{i}]", spec, item, dim) for i, item in enumerate(value)]
    return _check_mapping(name, spec, value, dim)


def _build(raw: dict, source_file=None) -> Case:
    if not isinstance(raw, dict):
        raise CaseError(f"case file: expected a mapping of sections at the top, got {type(raw).__name__}")
    for k in raw:
        if k not in SCHEMA:
            raise CaseError(f"{k}: unknown key (expected one of: " + ", ".join(SCHEMA) + ")")
    name = _check_leaf("name", "str", raw.get("name", SCHEMA["name"].default), None)
    domain = _section("domain", raw, None)
    dim = len(domain["lower"])
    if dim not in (2, 3) or len(domain["upper"]) != dim:
        raise CaseError("domain: expected lower and upper of equal length 2 or 3, got "
                        f"{list(domain['lower'])} and {list(domain['upper'])}")
    if not all(u > l for l, u in zip(domain["lower"], domain["upper"])):
        raise CaseError("domain.upper: expected every component above domain.lower")
    particles = _section("particles", raw, dim)
    l0 = particles["l0"]
    if particles["jitter"] >= 0.5:
        raise CaseError(f"particles.jitter: expected a number below 0.5, got {particles['jitter']}")
    fluid = _section("fluid", raw, dim)
    if not fluid:
        raise CaseError("fluid: expected at least one block of fluid")
    for i, b in enumerate(fluid):
        if not all(u > l for l, u in zip(b["lower"], b["upper"])):
            raise CaseError(f"fluid[{i}].upper: expected every component above fluid[{i}].lower")
    walls = _section("walls", raw, dim)
    for i, w in enumerate(walls):
        _check_wall(f"walls[{i}]", w, dim)
    physics = _section("physics", raw, dim)
    if physics["gravity"] is None:
        physics["gravity"] = tuple([0.0] * (dim - 1) + [-9.81])
    scheme = _section("scheme", raw, dim)
    for k, v in PRESETS[scheme["preset"]].items():
        if scheme[k] is None:
            scheme[k] = v
    if scheme["re_lap"] < 1.0 or scheme["re_n"] < 1.0:
        raise CaseError("scheme.re_n/re_lap: expected radii of at least 1 (units of l0)")
    if scheme["dummy_rows"] is None:
        scheme["dummy_rows"] = max(1, math.ceil(scheme["re_lap"] - 1e-9) - 1)
    if scheme["wall_model"] == "single_layer":
        scheme["dummy_rows"] = 0
    time = _section("time", raw, dim)
    if time["courant"] is None:
        time["courant"] = PRESET_COURANT[scheme["preset"]]
    if time["dt_min"] > time["dt_max"]:
        raise CaseError("time.dt_min: expected no more than time.dt_max")
    if time["max_speed"] is None:
        size = max(u - l for l, u in zip(domain["lower"], domain["upper"]))
        g = math.sqrt(sum(c * c for c in physics["gravity"])) or 9.81
        time["max_speed"] = 100.0 * math.sqrt(g * size)
    output = _section("output", raw, dim)
    probes = _section("probes", raw, dim)
    names = set()     # probes.csv columns: probe and monitor names, unique, no commas

    def column_name(where, name):
        if name in names or name == "time" or "," in name:
            raise CaseError(f"{where}.name: expected a name unique among probes and monitors, "
                            f"without commas (not 'time'), got {name!r}")
        names.add(name)

    for i, p in enumerate(probes):
        column_name(f"probes[{i}]", p["name"])
        if p["radius"] is None:
            p["radius"] = scheme["re_n"]
        if not _inside(p["position"], domain):
            raise CaseError(f"probes[{i}].position: {list(p['position'])} is outside the domain")
    monitors = _section("monitors", raw, dim)
    for i, m in enumerate(monitors):
        column_name(f"monitors[{i}]", m["name"])
        if m["band_axis"] is None:
            m["band_axis"] = dim - 1 if m["axis"] == 0 else 0
        for k in ("axis", "band_axis"):
            if m[k] >= dim:
                raise CaseError(f"monitors[{i}].{k}: expected an axis below {dim}, got {m[k]}")
        if m["reference"] is not None:
            from .references import REFERENCES
            if m["reference"] not in REFERENCES:
                raise CaseError(f"monitors[{i}].reference: expected one of "
                                + ", ".join(REFERENCES) + f", got {m['reference']!r}")
            if m["scale"] is None:
                raise CaseError(f"monitors[{i}].scale: missing (needed with reference)")
    solver = _section("solver", raw, dim)
    par = _section("parallel", raw, dim)
    if par["axis"] is None:
        # measured, 4 mm dam break (domain 0.68 x 1.65 m) on 2 ranks: slabs along x 13.3
        # ms/step (34 PPE its), along y, the longest axis, 15.3 ms (38 its, 3x the ghosts)
        ext = [u - l for l, u in zip(domain["lower"], domain["upper"])]
        g = [abs(c) for c in physics["gravity"]]
        across = [a for a in range(dim) if g[a] == 0.0] if max(g) > 0 else []
        par["axis"] = int(max(across or range(dim), key=lambda a: ext[a]))
    if par["axis"] >= dim:
        raise CaseError(f"parallel.axis: expected an axis below {dim}, got {par['axis']}")
    for i, b in enumerate(fluid):
        if not (_inside(b["lower"], domain) and _inside(b["upper"], domain)):
            raise CaseError(f"fluid[{i}]: block {list(b['lower'])}..{list(b['upper'])} "
                            "extends outside the domain")
    return Case(
        name=name, dim=dim, domain=Box(**domain), l0=l0, jitter=particles["jitter"],
        seed=particles["seed"],
        fluid=tuple(Box(**b) for b in fluid),
        walls=tuple(Wall(**w) for w in walls),
        physics=Physics(**physics), scheme=Scheme(**scheme), time=Time(**time),
        output=Output(**output), probes=tuple(Probe(**p) for p in probes),
        monitors=tuple(Monitor(**m) for m in monitors),
        solver=Solver(**solver), parallel=Parallel(**par), source_file=source_file,
    )


def _inside(p, box, tol=1e-12):
    lo, hi = (box["lower"], box["upper"]) if isinstance(box, dict) else (box.lower, box.upper)
    return all(l - tol <= x <= h + tol for x, l, h in zip(p, lo, hi))


def _check_wall(path, w, dim):
    if dim != 2:
        raise CaseError(f"{path}: walls are two-dimensional for now (domain has {dim} axes)")
    if w["type"] == "rectangle":
        for k in ("lower", "upper"):
            if w[k] is None:
                raise CaseError(f"{path}.{k}: missing (required for type rectangle)")
        if w["points"] is not None:
            raise CaseError(f"{path}.points: not used by type rectangle")
        if not all(u > l for l, u in zip(w["lower"], w["upper"])):
            raise CaseError(f"{path}.upper: expected every component above {path}.lower")
    else:
        if w["points"] is None:
            raise CaseError(f"{path}.points: missing (required for type polyline)")
        for k in ("lower", "upper"):
            if w[k] is not None:
                raise CaseError(f"{path}.{k}: not used by type polyline")
        pts = w["points"]
        for k in range(len(pts) - 1):
            if all(abs(a - b) < 1e-12 for a, b in zip(pts[k], pts[k + 1])):
                raise CaseError(f"{path}.points[{k + 1}]: repeats the point before it")


# ---------------------------------------------------------------------------
# Loading and overrides.
# ---------------------------------------------------------------------------
def parse_override(text: str):
    """``'time.end=0.5'`` -> (['time', 'end'], 0.5); list indices are numbers: ``fluid.0.upper``."""
    if "=" not in text:
        raise CaseError(f"--set {text}: expected KEY=VALUE, e.g. time.end=0.5")
    key, value = text.split("=", 1)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise CaseError(f"--set {text}: empty key")
    if not value.strip():
        raise CaseError(f"--set {text}: expected a value after '='")
    try:
        val = yaml.safe_load(value)
    except yaml.YAMLError:
        raise CaseError(f"--set {text}: value is not valid YAML") from None
    return parts, val


def apply_override(raw: dict, parts, value):
    node = raw
    for depth, p in enumerate(parts[:-1]):
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not p.isdigit() or int(p) >= len(node):
                raise CaseError(f"--set {'.'.join(parts)}: {where} is not an index of the list")
            node = node[int(p)]
        else:
            if p not in node or node[p] is None:
                node[p] = {}
            node = node[p]
        if not isinstance(node, (dict, list)):
            raise CaseError(f"--set {'.'.join(parts)}: {where} is not a section")
    last = parts[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise CaseError(f"--set {'.'.join(parts)}: {last} is not an index of the list")
        node[int(last)] = value
    else:
        node[last] = value


def load(path, overrides=()) -> Case:
    """Read, override and validate a case file.  Raises CaseError on any problem."""
    try:
        with open(path) as f:
            raw = yaml.safe_load(f)
    except OSError as e:
        raise CaseError(f"{path}: cannot read ({e.strerror})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark else ""
        raise CaseError(f"{path}:{where} is not valid YAML ({getattr(e, 'problem', e)})") from None
    if raw is None:
        raw = {}
    for text in overrides:
        parts, value = parse_override(text)
        if not isinstance(raw, dict):
            break
        apply_override(raw, parts, value)
    return _build(raw, source_file=str(path))


def from_dict(raw: dict) -> Case:
    """Validate a case given as a Python mapping (tests, benchmarks)."""
    return _build(copy.deepcopy(raw))


def reference() -> str:
    """The case-file reference as Markdown, generated from SCHEMA (``python -m pmps keys``).

    README.md carries a copy between the markers ``<!-- keys -->``; a test keeps it equal.
    """
    lines = []
    for name, spec in SCHEMA.items():
        if isinstance(spec, Key):
            lines += [f"**`{name}`** ({_tname(spec.type)}, default `{spec.default}`): {spec.doc}", ""]
            continue
        lines += [f"**`{name}`**{' (a list of these)' if spec.many else ''}: {spec.doc}", "",
                  "| key | type | default | meaning |", "|---|---|---|---|"]
        for k, key in spec.keys.items():
            d = "required" if key.default is REQUIRED else f"`{key.default}`"
            lines.append(f"| `{name}.{k}` | {_tname(key.type)} | {d} | {key.doc} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def _tname(t):
    if isinstance(t, tuple):
        return " / ".join(t[1])
    return {"float+": "number > 0", "float0+": "number >= 0", "fraction": "number in (0,1]",
            "int+": "integer >= 1", "int0+": "integer >= 0", "vector": "list of d numbers",
            "points": "list of points", "map": "mapping"}.get(t, t)
