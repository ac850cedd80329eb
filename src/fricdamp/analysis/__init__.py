"""Analysis: periodic steady state (and, to come, sweeps, hysteresis loops and metrics)."""

from .steady_state import SteadyState, steady_state

__all__ = ["SteadyState", "steady_state"]
