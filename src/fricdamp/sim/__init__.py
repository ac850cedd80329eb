"""Simulation: packing of models into arrays, the compiled kernel, and the engine.

This is the only package that knows about numba.
"""

from .engine import METHODS, PreparedSimulation, prepare, simulate
from .result import SimulationResult, SimulationStatistics

__all__ = [
    "METHODS",
    "PreparedSimulation",
    "SimulationResult",
    "SimulationStatistics",
    "prepare",
    "simulate",
]
