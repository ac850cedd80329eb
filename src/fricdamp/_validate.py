"""Small validation helpers shared by the models and the engine (internal)."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .errors import ParameterError


def finite(name: str, value: float) -> float:
    """Return ``value`` as float, raising if it is not a finite real number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(number):
        raise ParameterError(f"{name} must be finite, got {number!r}; pass a finite number")
    return number


def positive(name: str, value: float) -> float:
    """Return ``value`` as float, raising unless it is finite and > 0."""
    number = finite(name, value)
    if number <= 0.0:
        raise ParameterError(f"{name} must be > 0, got {value!r}; pass a positive value")
    return number


def non_negative(name: str, value: float) -> float:
    """Return ``value`` as float, raising unless it is finite and >= 0."""
    number = finite(name, value)
    if number < 0.0:
        raise ParameterError(f"{name} must be >= 0, got {value!r}; pass zero or a positive value")
    return number


def dof_index(name: str, value: object) -> int:
    """Return ``value`` as a non-negative int degree-of-freedom index."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be a non-negative integer, got {value!r}")
    if value < 0:
        raise ParameterError(f"{name} must be >= 0, got {value!r}")
    return int(value)


def array_1d(
    name: str,
    values: Iterable[float],
    *,
    minimum: float | None = None,
    strictly_positive: bool = False,
) -> np.ndarray:
    """Return ``values`` as a read-only finite 1-D float array, checking bounds."""
    try:
        array = np.array(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a sequence of real numbers, got {values!r}") from None
    if not np.all(np.isfinite(array)):
        bad = int(np.flatnonzero(~np.isfinite(array))[0])
        raise ParameterError(f"{name}[{bad}] must be finite, got {float(array[bad])!r}")
    if strictly_positive and np.any(array <= 0.0):
        bad = int(np.flatnonzero(array <= 0.0)[0])
        raise ParameterError(f"{name}[{bad}] must be > 0, got {float(array[bad])!r}")
    if minimum is not None and np.any(array < minimum):
        bad = int(np.flatnonzero(array < minimum)[0])
        raise ParameterError(f"{name}[{bad}] must be >= {minimum}, got {float(array[bad])!r}")
    array.setflags(write=False)
    return array


def increasing(name: str, array: np.ndarray) -> np.ndarray:
    """``array`` (1-D) back, checked to be strictly increasing; the message names the first
    pair that is not."""
    steps = np.diff(array)
    if np.any(steps <= 0.0):
        bad = int(np.flatnonzero(steps <= 0.0)[0])
        raise ParameterError(
            f"{name} must be strictly increasing; {name}[{bad + 1}] = {float(array[bad + 1])!r} "
            f"follows {name}[{bad}] = {float(array[bad])!r}"
        )
    return array
