"""Simulation: packing of models into arrays, the compiled kernel, and the engine.

This is the only package that knows about numba.
"""

from .engine import METHODS, simulate
from .result import SimulationResult, SimulationStatistics

__all__ = ["METHODS", "SimulationResult", "SimulationStatistics", "simulate"]
