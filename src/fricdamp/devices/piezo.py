"""Piezo stack actuator pressing a friction contact (the VPDA of Laffranchi et al. 2010).

Model (parameters marked G are guesses documented in spec/equations.md 5.2):

* amplifier: the command voltage is clipped to ``voltage_range`` and the stack voltage
  follows it through a first-order lag ``amplifier_time_constant`` (output resistance times
  stack capacitance, G) with a slew limit ``current_limit / capacitance``;
* free stroke ``stroke * V / V_max`` minus an optional Bouc-Wen hysteretic part
  (h' = alpha d V' - beta |V'| h - gamma V' |h|, d = stroke / V_max; Low & Guo 1995 form);
* mechanics: the stack extension follows the free stroke through a second-order mode
  (``mechanical_frequency``, ``mechanical_damping_ratio``), discretised exactly for a held
  input; the unloaded stack resonance is of the order of 20 kHz (spec 5.2);
* contact: the stack (stiffness ``stacks * stack_stiffness``) in series with the frame and
  contact (``frame_stiffness``, G) closes the gap set by the fine-pitch screw (``gap``;
  negative = preload). The force is zero while the gap is open: the actuator can only press.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg

from .._validate import finite, non_negative, positive
from ..errors import ParameterError


@dataclass(frozen=True)
class BoucWen:
    """Bouc-Wen hysteresis of a piezo stack (dimensionless alpha; beta, gamma in 1/V)."""

    alpha: float = 0.15
    beta: float = 0.007
    gamma: float = 0.003

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "gamma"):
            object.__setattr__(self, name, non_negative(name, getattr(self, name)))


@lru_cache(maxsize=64)
def _mechanical_map(omega: float, zeta: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation of x'' = omega^2 (u - x) - 2 zeta omega x'."""
    system = np.array([[0.0, 1.0], [-(omega**2), -2.0 * zeta * omega]])
    augmented = np.zeros((3, 3))
    augmented[:2, :2] = system
    augmented[1, 2] = omega**2
    exponential = scipy.linalg.expm(augmented * step)
    return exponential[:2, :2].copy(), exponential[:2, 2].copy()


@dataclass(frozen=True)
class PiezoActuator:
    """Three piezo stacks in parallel clamping a friction contact (SI units).

    Parameters
    ----------
    stacks : int
        Stacks in parallel (3 in the VPDA).
    stroke : float
        Free stroke at the maximum voltage, m (54.7 um, verified).
    stack_stiffness : float
        Stiffness of one stack, N/m (18 N/um, estimated).
    frame_stiffness : float
        Frame plus contact stiffness in series with the stacks, N/m (G).
    gap : float
        Clearance the stacks must close before pressing, m (set by the screw; G).
    voltage_range : (float, float)
        Amplifier output range, V (0 to 200 V, estimated).
    capacitance : float
        Total capacitance of the stacks, F (about 6 uF, estimated).
    amplifier_time_constant : float
        First-order lag of the stack voltage, s (G).
    current_limit : float
        Amplifier current limit, A (sets the slew rate current / capacitance; G).
    mechanical_frequency : float
        Loaded stack mode, Hz (G; unloaded about 20-25 kHz).
    mechanical_damping_ratio : float
        Damping ratio of that mode (G).
    hysteresis : BoucWen or None
        Hysteresis of the stroke; ``None`` = linear stacks.
    """

    stacks: int = 3
    stroke: float = 54.7e-6
    stack_stiffness: float = 18e6
    frame_stiffness: float = 45e6
    gap: float = 3e-6
    voltage_range: tuple[float, float] = (0.0, 200.0)
    capacitance: float = 6e-6
    amplifier_time_constant: float = 1.5e-3
    current_limit: float = 0.2
    mechanical_frequency: float = 15e3
    mechanical_damping_ratio: float = 0.3
    hysteresis: BoucWen | None = None

    def __post_init__(self) -> None:
        if isinstance(self.stacks, bool) or not isinstance(self.stacks, int) or self.stacks < 1:
            raise ParameterError(f"stacks must be a positive integer, got {self.stacks!r}")
        for name in (
            "stroke",
            "stack_stiffness",
            "frame_stiffness",
            "capacitance",
            "amplifier_time_constant",
            "current_limit",
            "mechanical_frequency",
        ):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        object.__setattr__(self, "gap", finite("gap", self.gap))
        object.__setattr__(
            self,
            "mechanical_damping_ratio",
            positive("mechanical_damping_ratio", self.mechanical_damping_ratio),
        )
        low, high = (finite("voltage_range", v) for v in self.voltage_range)
        if not 0.0 <= low < high:
            raise ParameterError(
                "voltage_range must be (low, high) with 0 <= low < high, got "
                f"{self.voltage_range!r}"
            )
        object.__setattr__(self, "voltage_range", (low, high))
        if self.gap >= self.stroke:
            raise ParameterError(
                f"gap ({self.gap!r} m) must be smaller than the stroke ({self.stroke!r} m), "
                "otherwise the stacks never reach the contact; turn the screw in"
            )
        if self.hysteresis is not None and not isinstance(self.hysteresis, BoucWen):
            raise ParameterError(f"hysteresis must be a BoucWen or None, got {self.hysteresis!r}")

    # --- derived quantities ---------------------------------------------------------------
    @property
    def contact_stiffness(self) -> float:
        """Stacks in series with the frame, N/m."""
        stacks = self.stacks * self.stack_stiffness
        return stacks * self.frame_stiffness / (stacks + self.frame_stiffness)

    @property
    def blocking_force(self) -> float:
        """Force of the stacks against a rigid wall at full voltage, N."""
        return self.stacks * self.stack_stiffness * self.stroke

    @property
    def stroke_per_volt(self) -> float:
        """Free stroke per volt, m/V."""
        return self.stroke / self.voltage_range[1]

    @property
    def force_per_volt(self) -> float:
        """Static force gain once the gap is closed (no hysteresis), N/V."""
        return self.contact_stiffness * self.stroke_per_volt

    @property
    def contact_voltage(self) -> float:
        """Voltage at which the stacks touch the contact (no hysteresis), V."""
        return max(self.gap / self.stroke_per_volt, 0.0)

    @property
    def maximum_force(self) -> float:
        """Static force at the maximum voltage (no hysteresis), N."""
        return self.static_force(self.voltage_range[1])

    def static_force(self, voltage: float) -> float:
        """Static force at ``voltage`` (no hysteresis, clipped at zero), N."""
        low, high = self.voltage_range
        volts = min(max(float(voltage), low), high)
        return self.contact_stiffness * max(volts * self.stroke_per_volt - self.gap, 0.0)

    def voltage_for_force(self, force: float) -> float:
        """Inverse of :meth:`static_force` (a force model for open-loop use), V."""
        volts = (max(float(force), 0.0) / self.contact_stiffness + self.gap) / self.stroke_per_volt
        low, high = self.voltage_range
        return min(max(volts, low), high)

    # --- dynamics -------------------------------------------------------------------------
    def initial_state(self, voltage: float = 0.0) -> tuple[float, float, float, float]:
        """State (stack voltage V, hysteretic stroke m, extension m, extension rate m/s) at rest
        at ``voltage``."""
        low, high = self.voltage_range
        volts = min(max(float(voltage), low), high)
        extension = volts * self.stroke_per_volt
        return (volts, 0.0, extension, 0.0)

    def force(self, state: tuple[float, float, float, float]) -> float:
        """Normal force on the contact in ``state``, N (>= 0)."""
        return self.contact_stiffness * max(state[2] - self.gap, 0.0)

    def step(
        self, state: tuple[float, float, float, float], command: float, step: float
    ) -> tuple[float, tuple[float, float, float, float]]:
        """Advance ``step`` seconds with the amplifier ``command`` (V) held.

        Returns (force at the end of the step in N, new state).
        """
        low, high = self.voltage_range
        target = min(max(float(command), low), high)
        volts, hysteretic, extension, rate = state
        new_volts = target + (volts - target) * math.exp(-step / self.amplifier_time_constant)
        slew = self.current_limit / self.capacitance * step
        new_volts = min(max(new_volts, volts - slew), volts + slew)
        change = new_volts - volts
        if self.hysteresis is not None:
            model = self.hysteresis
            hysteretic += (
                model.alpha * self.stroke_per_volt * change
                - model.beta * abs(change) * hysteretic
                - model.gamma * change * abs(hysteretic)
            )
        free_stroke = new_volts * self.stroke_per_volt - hysteretic
        omega = 2.0 * math.pi * self.mechanical_frequency
        transition, input_column = _mechanical_map(omega, self.mechanical_damping_ratio, step)
        extension, rate = (
            transition[0, 0] * extension + transition[0, 1] * rate + input_column[0] * free_stroke,
            transition[1, 0] * extension + transition[1, 1] * rate + input_column[1] * free_stroke,
        )
        new_state = (new_volts, hysteretic, extension, rate)
        return self.force(new_state), new_state
