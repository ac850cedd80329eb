"""Excitations: harmonic force, sampled force series, harmonic base (support) motion, a
sampled ground acceleration (an accelerogram).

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


def _samples(series, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(time, values) of a sampled series, validated: 1-D, finite, the same length (at least
    2), time strictly increasing; ``name`` is the values' field."""
    kind = type(series).__name__
    time = array_1d("time", series.time)
    values = array_1d(name, getattr(series, name))
    if time.size != values.size:
        raise ParameterError(
            f"time and {name} must have the same length, got {time.size} and {values.size}"
        )
    if time.size < 2:
        raise ParameterError(f"a {kind} needs at least 2 samples, got {time.size}")
    if np.any(np.diff(time) <= 0.0):
        bad = int(np.flatnonzero(np.diff(time) <= 0.0)[0])
        raise ParameterError(
            f"time must be strictly increasing; time[{bad + 1}] = {float(time[bad + 1])!r} "
            f"follows time[{bad}] = {float(time[bad])!r}"
        )
    return time, values


@dataclass(frozen=True)
class ForceSeries:
    """A sampled force on ``dof``, linearly interpolated in time; zero outside its span.

    time in s (strictly increasing), force in N. The engine integrates the interpolated
    force exactly between simulation steps; samples that do not fall on the simulation
    grid are resampled there by linear interpolation, and where that departs from the
    series by more than 1 % of its peak the run warns (``fd.FricdampWarning``): a step
    that divides the sample interval integrates the series exactly.
    """

    time: np.ndarray
    force: np.ndarray
    dof: int = 0

    def __post_init__(self) -> None:
        time, force = _samples(self, "force")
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


@dataclass(frozen=True)
class GroundAcceleration:
    """A sampled support acceleration (an accelerogram), m/s^2, linearly interpolated in
    time; zero outside its span.

    The structure is then solved relative to the support (the usual seismic form): with r =
    x - x_ground, M r'' + C r' + K r + friction = -M 1 a(t), so every displacement, velocity
    and contact deformation a result reports is relative to the ground (the storey drift of
    a frame, a brace's stroke), and the input work is that of the inertial forces -m a(t) on
    the relative motion. Every spring, dashpot and contact attached to the support moves with
    it. time in s (strictly increasing); acceleration in m/s^2 (for a rotary joint, rad/s^2
    of its base). Not to be combined with BaseMotion (absolute coordinates). As for a
    ForceSeries, samples off the simulation grid are resampled onto it (with a warning where
    that departs from the record by more than 1 % of its peak): with a step that divides the
    record's sample interval the record is integrated exactly.
    """

    time: np.ndarray
    acceleration: np.ndarray

    def __post_init__(self) -> None:
        time, acceleration = _samples(self, "acceleration")
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "acceleration", acceleration)

    def forces(self, masses) -> list[ForceSeries]:
        """The inertial forces -m_i a(t) on every dof (masses in kg, one per dof), N."""
        return [
            ForceSeries(self.time, -float(mass) * self.acceleration, dof=dof)
            for dof, mass in enumerate(np.atleast_1d(masses))
        ]


Excitation = Harmonic | ForceSeries | BaseMotion | GroundAcceleration
