"""Paths, physical constants, and what each preset runs: SETTINGS, SOLVER_SETS, VARIANTS."""
from __future__ import annotations

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PY = sys.executable
CASES = os.path.join(ROOT, "cases")
HYDRO = os.path.join(CASES, "hydrostatic.yaml")
# the tank as the benchmark tables measure it: the improved scheme from t = 0 (the case file
# itself ships the still_water preset and 2000 settling steps)
HYDRO_SETS = ["scheme.preset=improved", "time.settle=0"]
DAM = os.path.join(CASES, "dam_break.yaml")
DAM_FINE = os.path.join(CASES, "dam_break_fine.yaml")
PRESETS = ("improved", "original")
PHASES = ("neighbours", "operators", "assembly", "solve", "exchange", "monitors", "output")
RHO, G = 1000.0, 9.81
A_DAM = 0.146
B_SCALE = RHO * G * 0.292          # probe B noise is reported relative to rho g 2a
HYDRO_DEPTH = 0.3

# The codes in use today on this run, as the issues quote them (not measured here): 12-17 s
# on two cores (issue 4), fronts 0.22-0.31 a ahead of Martin & Moyce (issue 3)
PEERS = {"wall": (12.0, 17.0), "front": (0.22, 0.31)}

# Run lengths and sizes of each preset.  --quick was cut (run lengths only, never the
# studies) until it finished in about 10 minutes on the 2-core development machine: its
# dam-break study runs to the headline's 0.38 s instead of 0.4 s, so that its 4 mm rows
# are the headline runs.  benchmarks/README.md records the measured durations.
SETTINGS = {
    "quick": dict(
        sections=("headline", "hydro", "dam", "variants", "solver", "scaling", "verification", "walls"),
        headline_end=0.38, headline_repeats=3, headline_seeds=(0, 1, 2),
        hydro_l0=(0.02, 0.01, 0.005), hydro_end=0.8, hydro_window=(0.4, 0.8),
        dam_l0=(0.016, 0.008, 0.004), dam_end=0.38,
        variants_end=0.4,
        solver_dam_end=0.2, solver_hydro_end=0.02, solver_hydro_l0=(0.01, 0.005, 0.0025),
        scaling_l0=0.00125, scaling_end=0.01, split_end=0.1,
        verify_drop_l0=(0.05, 0.025, 0.0125), verify_startup_l0=(1e-4, 5e-5, 2.5e-5),
        verify_startup_end=0.225, verify_tg_l0=(0.05, 0.04, 0.02), verify_tg_end=1.27,
        timeout=1800),
    "full": dict(
        sections=("headline", "hydro", "dam", "variants", "solver", "scaling", "verification", "walls"),
        headline_end=0.38, headline_repeats=3, headline_seeds=(0, 1, 2),
        hydro_l0=(0.02, 0.01, 0.005, 0.0025), hydro_end=2.0, hydro_window=(0.5, 2.0),
        dam_l0=(0.016, 0.008, 0.004, 0.002), dam_end=1.0,
        variants_end=0.4,
        solver_dam_end=0.2, solver_hydro_end=0.02, solver_hydro_l0=(0.01, 0.005, 0.0025),
        scaling_l0=0.00125, scaling_end=0.05, split_end=0.5,
        verify_drop_l0=(0.05, 0.025, 0.0125), verify_startup_l0=(1e-4, 5e-5, 2.5e-5),
        verify_startup_end=1.0, verify_tg_l0=(0.04, 0.02, 0.01), verify_tg_end=1.27,
        timeout=7200),
    "stress": dict(
        sections=("stress",),
        still_end=20.0, still_l0=0.01,
        courant_l0=(0.016, 0.008, 0.004), courants=(0.2, 0.4, 0.6, 0.8), courant_end=1.0,
        jitters=(0.1, 0.2), seeds=(0, 1), jitter_end=2.0, shape_end=2.0,
        timeout=14400),
    "spillway": dict(
        sections=("walls", "spillway"), spillway_l0=(0.005, 0.0025), spillway_end=5.0,
        timeout=14400),
    "impact": dict(
        sections=("impact",), impact_l0=(0.008, 0.004, 0.002), impact_end=1.0,
        impact_seeds=(None, 1, 2), timeout=7200),
}

# The lengths the issue asks for, where a preset was cut to fit its time budget.
NOMINAL = {"quick": {"hydro_end": 1.0, "hydro_window": (0.5, 1.0), "dam_end": 0.4}}

SOLVER_SETS = [
    ("default (CG, rtol 1e-6; bjacobi/ICC below 8000 rows, else BoomerAMG st 0.5 trunc 0.3)", []),
    ("CG + BoomerAMG (st 0.5, trunc 0.3)", ["-ppe_pc_type", "hypre"]),
    ("CG + BoomerAMG, hypre's defaults", ["-ppe_pc_type", "hypre",
                                          "-ppe_pc_hypre_boomeramg_strong_threshold", "0.25",
                                          "-ppe_pc_hypre_boomeramg_truncfactor", "0"]),
    ("AMG HMIS + ext+i, P_max 4", ["-ppe_pc_type", "hypre",
                                   "-ppe_pc_hypre_boomeramg_coarsen_type", "HMIS",
                                   "-ppe_pc_hypre_boomeramg_interp_type", "ext+i",
                                   "-ppe_pc_hypre_boomeramg_P_max", "4"]),
    ("CG + bjacobi/ICC", ["-ppe_pc_type", "bjacobi"]),
    ("CG + GAMG", ["-ppe_pc_type", "gamg"]),
    ("GMRES + bjacobi/ILU", ["-ppe_ksp_type", "gmres", "-ppe_pc_type", "bjacobi",
                             "-ppe_sub_pc_type", "ilu"]),
    ("direct LU (MUMPS)", ["-ppe_ksp_type", "preonly", "-ppe_pc_type", "lu",
                           "-ppe_pc_factor_mat_solver_type", "mumps"]),
    ("default with rtol 1e-8 (the default before rtol 1e-6)", ["-ppe_ksp_rtol", "1e-8"]),
]

VARIANTS = [
    ("improved preset (case defaults)", []),
    ("scheme.gamma = 0.02", ["scheme.gamma=0.02"]),
    ("scheme.gamma = 0.1", ["scheme.gamma=0.1"]),
    ("scheme.shifting_coefficient = 0.005", ["scheme.shifting_coefficient=0.005"]),
    ("scheme.shifting_coefficient = 0.02", ["scheme.shifting_coefficient=0.02"]),
    ("scheme.regularisation = xsph (ε 0.05)", ["scheme.regularisation=xsph"]),
    ("scheme.re_lap = 4.0 (the paper's; default 3.1)", ["scheme.re_lap=4.0"]),
    ("scheme.gradient = original", ["scheme.gradient=original"]),
    ("scheme.gradient = balanced (momentum-conserving)", ["scheme.gradient=balanced"]),
    ("scheme.wall_surface = density", ["scheme.wall_surface=density"]),
    ("walls.0.beta = 0.4", ["walls.0.beta=0.4"]),
    ("walls.0.beta = 0.6", ["walls.0.beta=0.6"]),
    ("scheme.kernel = mps", ["scheme.kernel=mps"]),
    ("scheme.surface_rule = single", ["scheme.surface_rule=single"]),
    ("scheme.clamp_negative = false", ["scheme.clamp_negative=false"]),
]
