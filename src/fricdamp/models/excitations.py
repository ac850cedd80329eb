"""Excitations: harmonic force, sampled force series, harmonic base (support) motion.

``None`` passed as excitation means a free response from the initial conditions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import array_1d, dof_index, finite, non_negative, positive
from ..errors import ParameterError


@dataclass(frozen=True)
class Harmonic:
    """Force amplitude * cos(omega * t + phase) on ``dof``.

    amplitude in N (N m for a rotary joint), omega in rad/s (> 0), phase in rad.
    """

    amplitude: float
    omega: float
    phase: float = 0.0
    dof: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", finite("amplitude", self.amplitude))
        object.__setattr__(self, "omega", positive("omega", self.omega))
        object.__setattr__(self, "phase", finite("phase", self.phase))
        object.__setattr__(self, "dof", dof_index("dof", self.dof))

    @property
    def period(self) -> float:
        """Forcing period 2 pi / omega, s."""
        return 2.0 * np.pi / self.omega


@dataclass(frozen=True)
class ForceSeries:
    """A sampled force on ``dof``, linearly interpolated in time; zero outside its span.

    time in s (strictly increasing), force in N. The engine integrates the interpolated
    force exactly between simulation steps; samples that do not fall on the simulation
    grid are resampled there by linear interpolation.
    """

    time: np.ndarray
    force: np.ndarray
    dof: int = 0

    def __post_init__(self) -> None:
        time = array_1d("time", self.time)
        force = array_1d("force", self.force)
        if time.size != force.size:
            raise ParameterError(
                f"time and force must have the same length, got {time.size} and {force.size}"
            )
        if time.size < 2:
            raise ParameterError(f"a ForceSeries needs at least 2 samples, got {time.size}")
        if np.any(np.diff(time) <= 0.0):
            bad = int(np.flatnonzero(np.diff(time) <= 0.0)[0])
            raise ParameterError(
                f"time must be strictly increasing; time[{bad + 1}] = {time[bad + 1]!r} "
                f"follows time[{bad}] = {time[bad]!r}"
            )
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "force", force)
        object.__setattr__(self, "dof", dof_index("dof", self.dof))

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Force at ``times`` (s), N: linear interpolation, zero outside the span."""
        return np.interp(times, self.time, self.force, left=0.0, right=0.0)


@dataclass(frozen=True)
class BaseMotion:
    """Support displacement amplitude * cos(omega * t + phase) (m, rad/s, rad).

    Every spring, dashpot and contact attached to the support moves with it. Reported
    displacements stay absolute.
    """

    amplitude: float
    omega: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", non_negative("amplitude", self.amplitude))
        object.__setattr__(self, "omega", positive("omega", self.omega))
        object.__setattr__(self, "phase", finite("phase", self.phase))


Excitation = Harmonic | ForceSeries | BaseMotion
