"""The report's sections, by the names ``--only`` takes, in report order."""
from .headline import sec_headline
from .impact import sec_impact
from .scaling import sec_phases, sec_scaling
from .solver import sec_solver
from .spillway import sec_spillway
from .stress import sec_stress
from .studies import sec_dam, sec_hydro, sec_variants
from .verification import sec_verification
from .walls import sec_walls

SECTIONS = {"headline": sec_headline, "hydro": sec_hydro, "dam": sec_dam,
            "variants": sec_variants, "solver": sec_solver, "scaling": sec_scaling,
            "stress": sec_stress, "spillway": sec_spillway, "verification": sec_verification,
            "impact": sec_impact, "walls": sec_walls}

__all__ = ["SECTIONS", "sec_phases"]
