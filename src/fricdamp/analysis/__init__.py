"""Analysis: periodic steady state (exact, and by harmonic balance) and how far it attracts,
response curves by continuation, nonlinear modes, frequency sweeps, hysteresis loops, law
metrics, parameter studies, time-history studies and design optimisation (optimise,
search)."""

from .basin import BasinCheck, basin_check
from .exact_mode import exact_nonlinear_mode
from .harmonic_balance import HarmonicBalance, harmonic_balance
from .hysteresis import HysteresisLoop, hysteresis_loop
from .metrics import (
    CycleMetrics,
    LinearPeak,
    cycle_metrics,
    linear_peak,
    linear_response,
    peak_reduction,
)
from .nonlinear_mode import ModalSynthesis, NonlinearMode, nonlinear_mode
from .optimise import Optimisation, optimise, search
from .response import absolute_acceleration
from .response_curve import ResponseCurve, response_curve
from .steady_state import SteadyState, steady_state
from .study import Combination, ParameterStudy, grid_combinations, parameter_study
from .sweep import FrequencySweep, frequency_sweep
from .time_history import TimeHistoryStudy, time_history_study

__all__ = [
    "BasinCheck",
    "Combination",
    "CycleMetrics",
    "FrequencySweep",
    "HarmonicBalance",
    "HysteresisLoop",
    "LinearPeak",
    "ModalSynthesis",
    "NonlinearMode",
    "ParameterStudy",
    "ResponseCurve",
    "SteadyState",
    "TimeHistoryStudy",
    "absolute_acceleration",
    "basin_check",
    "cycle_metrics",
    "exact_nonlinear_mode",
    "frequency_sweep",
    "grid_combinations",
    "harmonic_balance",
    "hysteresis_loop",
    "linear_peak",
    "linear_response",
    "nonlinear_mode",
    "parameter_study",
    "Optimisation",
    "optimise",
    "search",
    "peak_reduction",
    "response_curve",
    "steady_state",
    "time_history_study",
]
