"""Analysis: periodic steady state, frequency sweeps, hysteresis loops, law metrics,
parameter studies and time-history studies."""

from .hysteresis import HysteresisLoop, hysteresis_loop
from .metrics import CycleMetrics, cycle_metrics, peak_reduction
from .response import absolute_acceleration
from .steady_state import SteadyState, steady_state
from .study import Combination, ParameterStudy, grid_combinations, parameter_study
from .sweep import FrequencySweep, frequency_sweep
from .time_history import TimeHistoryStudy, time_history_study

__all__ = [
    "Combination",
    "CycleMetrics",
    "FrequencySweep",
    "HysteresisLoop",
    "ParameterStudy",
    "SteadyState",
    "TimeHistoryStudy",
    "absolute_acceleration",
    "cycle_metrics",
    "frequency_sweep",
    "grid_combinations",
    "hysteresis_loop",
    "parameter_study",
    "peak_reduction",
    "steady_state",
    "time_history_study",
]
