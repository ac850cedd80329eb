"""Sensor models: absolute encoder quantisation and analog sensors with noise and offset.

Noise comes from a ``numpy.random.Generator`` owned by the caller (a rig), so runs are
reproducible from a seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import finite, non_negative
from ..errors import ParameterError


@dataclass(frozen=True)
class Encoder:
    """Absolute rotary encoder (the AMS AS5045 of the VPDA is 12-bit: 4096 counts/rev).

    ``zero_count`` is the reading at angle zero. Readings wrap modulo the counts per
    revolution like the real device; :meth:`angle` unwraps them to (-pi, pi].
    """

    counts_per_revolution: int = 4096
    zero_count: int = 2048

    def __post_init__(self) -> None:
        counts = self.counts_per_revolution
        if isinstance(counts, bool) or not isinstance(counts, int) or counts < 2:
            raise ParameterError(f"counts_per_revolution must be an integer >= 2, got {counts!r}")
        zero = self.zero_count
        if isinstance(zero, bool) or not isinstance(zero, int) or not 0 <= zero < counts:
            raise ParameterError(f"zero_count must be an integer in [0, {counts}), got {zero!r}")

    @property
    def resolution(self) -> float:
        """Angle of one count, rad."""
        return 2.0 * math.pi / self.counts_per_revolution

    def read(self, angle: float) -> int:
        """Counts for the true ``angle`` (rad): rounded to the nearest count, wrapped."""
        return int((self.zero_count + round(angle / self.resolution)) % self.counts_per_revolution)

    def angle(self, counts: int) -> float:
        """Angle (rad) of a reading, unwrapped around ``zero_count``."""
        half = self.counts_per_revolution // 2
        relative = (int(counts) - self.zero_count + half) % self.counts_per_revolution - half
        return relative * self.resolution


@dataclass(frozen=True)
class AnalogSensor:
    """A sensor reading value + offset + Gaussian noise, optionally quantised.

    Parameters
    ----------
    noise : float
        Standard deviation of the noise, in the measured unit (>= 0).
    offset : float
        Constant offset, measured unit.
    resolution : float
        Quantisation step of the acquisition, measured unit (0 = none).
    """

    noise: float = 0.0
    offset: float = 0.0
    resolution: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "noise", non_negative("noise", self.noise))
        object.__setattr__(self, "offset", finite("offset", self.offset))
        object.__setattr__(self, "resolution", non_negative("resolution", self.resolution))

    def read(self, value: float, generator: np.random.Generator) -> float:
        """One reading of the true ``value``."""
        reading = float(value) + self.offset
        if self.noise > 0.0:
            reading += self.noise * float(generator.standard_normal())
        if self.resolution > 0.0:
            reading = self.resolution * round(reading / self.resolution)
        return reading
