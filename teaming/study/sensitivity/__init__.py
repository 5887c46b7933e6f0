"""Global sensitivity analysis of a study: which assumptions about the simulated person, the tracker,
the predictor and the planner move its outcomes.

``factors`` declares a factor (a config key, its range, unit and source, or a switch)
and writes a sample row into an experiment through the config's own checks;
``table`` holds the default factors; ``design`` draws the Morris and Sobol samples
with SALib and keeps ``design.json``; ``sweep`` runs every sample point as a study
through ``teaming.study.runner``, resumably. The outcomes and indices are computed in
``analysis.sensitivity`` (the command line).
"""

from teaming.study.sensitivity.design import (
    DESIGN_FILE,
    MORRIS_LEVELS,
    Seeds,
    analysis_seeds,
    morris_samples,
    open_design,
    problem,
    sobol_samples,
    stage_record,
)
from teaming.study.sensitivity.factors import (
    Factor,
    FactorError,
    apply_factors,
    check_factors,
    factor_record,
    select_factors,
    what_moves,
)
from teaming.study.sensitivity.sweep import SweepOutcome, point_folder, run_points
from teaming.study.sensitivity.table import DEFAULT_FACTORS

__all__ = [
    "DEFAULT_FACTORS", "DESIGN_FILE", "MORRIS_LEVELS", "Factor", "FactorError", "Seeds", "SweepOutcome",
    "analysis_seeds", "apply_factors", "check_factors", "factor_record", "morris_samples", "open_design",
    "point_folder", "problem", "run_points", "select_factors", "sobol_samples", "stage_record",
    "what_moves",
]
