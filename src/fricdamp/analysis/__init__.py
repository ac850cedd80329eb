"""Analysis: periodic steady state, frequency sweeps, hysteresis loops, law metrics and
parameter studies."""

from .hysteresis import HysteresisLoop, hysteresis_loop
from .metrics import CycleMetrics, cycle_metrics, peak_reduction
from .steady_state import SteadyState, steady_state
from .study import Combination, ParameterStudy, grid_combinations, parameter_study
from .sweep import FrequencySweep, frequency_sweep

__all__ = [
    "Combination",
    "CycleMetrics",
    "FrequencySweep",
    "HysteresisLoop",
    "ParameterStudy",
    "SteadyState",
    "cycle_metrics",
    "frequency_sweep",
    "grid_combinations",
    "hysteresis_loop",
    "parameter_study",
    "peak_reduction",
    "steady_state",
]
