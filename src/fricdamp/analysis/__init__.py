"""Analysis: periodic steady state and frequency sweeps (hysteresis and metrics to come)."""

from .steady_state import SteadyState, steady_state
from .sweep import FrequencySweep, frequency_sweep

__all__ = ["FrequencySweep", "SteadyState", "frequency_sweep", "steady_state"]
