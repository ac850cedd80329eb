"""Analysis: periodic steady state, frequency sweeps, hysteresis loops and law metrics."""

from .hysteresis import HysteresisLoop, hysteresis_loop
from .metrics import CycleMetrics, cycle_metrics, peak_reduction
from .steady_state import SteadyState, steady_state
from .sweep import FrequencySweep, frequency_sweep

__all__ = [
    "CycleMetrics",
    "FrequencySweep",
    "HysteresisLoop",
    "SteadyState",
    "cycle_metrics",
    "frequency_sweep",
    "hysteresis_loop",
    "peak_reduction",
    "steady_state",
]
