"""Analysis: periodic steady state, frequency sweeps and hysteresis loops."""

from .hysteresis import HysteresisLoop, hysteresis_loop
from .steady_state import SteadyState, steady_state
from .sweep import FrequencySweep, frequency_sweep

__all__ = [
    "FrequencySweep",
    "HysteresisLoop",
    "SteadyState",
    "frequency_sweep",
    "hysteresis_loop",
    "steady_state",
]
