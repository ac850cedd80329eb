"""Discrete-time building blocks of controllers: PID with anti-windup, low-pass filter,
filtered differentiator.

Each block is a frozen parameter record with an explicit state (a tuple of floats) and a pure
``step(state, ...) -> (output, new_state)``, sampled every ``sample_period`` seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._validate import finite, non_negative, positive
from ..errors import ParameterError


def _pole(cutoff_hz: float, sample_period: float) -> float:
    """Discrete pole exp(-2 pi f T) of a first-order low-pass (exact step-invariant)."""
    return math.exp(-2.0 * math.pi * cutoff_hz * sample_period)


@dataclass(frozen=True)
class LowPass:
    """First-order low-pass filter y' = 2 pi f (u - y), discretised step-invariantly.

    Parameters
    ----------
    cutoff_hz : float
        -3 dB frequency, Hz (> 0).
    sample_period : float
        Sample period, s (> 0).
    """

    cutoff_hz: float
    sample_period: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "cutoff_hz", positive("cutoff_hz", self.cutoff_hz))
        object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    def initial_state(self, value: float = 0.0) -> tuple[float]:
        """State holding the output ``value``."""
        return (float(value),)

    def step(self, state: tuple[float], value: float) -> tuple[float, tuple[float]]:
        """Filter one sample; returns (output, new state)."""
        pole = _pole(self.cutoff_hz, self.sample_period)
        output = pole * state[0] + (1.0 - pole) * value
        return output, (output,)


@dataclass(frozen=True)
class Differentiator:
    """Backward difference followed by a first-order low-pass (numerical differentiation of a
    sampled, possibly quantised position).

    Parameters
    ----------
    cutoff_hz : float
        Low-pass cutoff, Hz; ``math.inf`` for the raw backward difference.
    sample_period : float
        Sample period, s.
    """

    cutoff_hz: float
    sample_period: float

    def __post_init__(self) -> None:
        cutoff = float(self.cutoff_hz)
        if not cutoff > 0.0:
            raise ParameterError(f"cutoff_hz must be > 0 (or math.inf), got {self.cutoff_hz!r}")
        object.__setattr__(self, "cutoff_hz", cutoff)
        object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    def initial_state(self, position: float = 0.0, rate: float = 0.0) -> tuple[float, float]:
        """State (last position, filtered rate)."""
        return (float(position), float(rate))

    def step(self, state: tuple[float, float], position: float) -> tuple[float, tuple]:
        """Differentiate one sample; returns (rate, new state), rate in units per second."""
        raw = (position - state[0]) / self.sample_period
        pole = 0.0 if math.isinf(self.cutoff_hz) else _pole(self.cutoff_hz, self.sample_period)
        rate = pole * state[1] + (1.0 - pole) * raw
        return rate, (float(position), rate)


@dataclass(frozen=True)
class PID:
    """Parallel PID u = kp e + ki int(e) + kd de/dt on a sampled error, with output limits.

    The derivative acts on the filtered error (first-order filter, ``derivative_cutoff_hz``);
    anti-windup by clamping: while the output is saturated and the error drives it further,
    the integral grows only up to the value that just reaches the limit.

    Parameters
    ----------
    proportional, integral, derivative : float
        Gains kp (output per error), ki (per error second), kd (output s per error).
    sample_period : float
        Sample period, s.
    output_limits : (float, float)
        Lower and upper output limits (may be -inf / inf).
    derivative_cutoff_hz : float
        Cutoff of the derivative filter, Hz.
    """

    proportional: float
    integral: float
    derivative: float
    sample_period: float
    output_limits: tuple[float, float] = (-math.inf, math.inf)
    derivative_cutoff_hz: float = 50.0

    def __post_init__(self) -> None:
        for name in ("proportional", "integral", "derivative"):
            object.__setattr__(self, name, non_negative(name, getattr(self, name)))
        object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))
        low, high = (float(v) for v in self.output_limits)
        if math.isnan(low) or math.isnan(high) or not low < high:
            raise ParameterError(
                f"output_limits must be (low, high) with low < high, got {self.output_limits!r}"
            )
        object.__setattr__(self, "output_limits", (low, high))
        object.__setattr__(
            self,
            "derivative_cutoff_hz",
            positive("derivative_cutoff_hz", self.derivative_cutoff_hz),
        )

    def initial_state(self, integral: float = 0.0) -> tuple[float, float, float]:
        """State (integral term, last filtered error, filtered derivative)."""
        return (float(finite("integral", integral)), math.nan, 0.0)

    def step(
        self, state: tuple[float, float, float], error: float, feedforward: float = 0.0
    ) -> tuple[float, tuple[float, float, float], bool]:
        """One sample: returns (output, new state, saturated).

        ``feedforward`` is added before the limits (so anti-windup accounts for it).
        """
        integral_term, last_error, derivative = state
        if math.isnan(last_error):
            last_error = error
        pole = _pole(self.derivative_cutoff_hz, self.sample_period)
        derivative = pole * derivative + (1.0 - pole) * (error - last_error) / self.sample_period
        candidate = integral_term + self.integral * error * self.sample_period
        low, high = self.output_limits
        rest = feedforward + self.proportional * error + self.derivative * derivative
        unclipped = rest + candidate
        saturated = unclipped > high or unclipped < low
        if unclipped > high and error > 0.0:  # integrate only up to the limit
            candidate = min(candidate, max(integral_term, high - rest))
        elif unclipped < low and error < 0.0:
            candidate = max(candidate, min(integral_term, low - rest))
        integral_term = candidate
        output = min(max(rest + integral_term, low), high)
        return output, (integral_term, float(error), derivative), saturated
