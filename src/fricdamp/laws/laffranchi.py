"""The VPDA damping controller of Laffranchi, Tsagarakis & Caldwell (2010), Fig. 7.

Each sample (default 1 kHz) from the encoder counts, torque sensor and load cell:

1. angle from the encoder; velocity by numerical differentiation with a low-pass filter;
2. estimator (Eq. 13): zeta_meas = (T_meas - K theta) / (2 theta' sqrt(K J)), returning the
   desired value while |theta'| is below ``velocity_threshold``; in ``mode="damping"``
   (spring removed) the damping coefficient C_meas = T_meas / theta' instead (Eqs. 11-12);
   the estimate is low-pass filtered (``estimator_cutoff_hz``);
3. outer PID on (desired - estimate) gives a correction added to the desired value;
4. force demand (Eq. 10): F = (2 zeta sqrt(K J) - C) |theta'| / mu_d (or (c - C) |theta'| /
   mu_d), less an optional known bearing friction torque (``friction_compensation`` / mu_d),
   clipped to [0, ``force_limit``];
5. inner force PID on the load cell, in volts, with the static force model as
   feed-forward; or, with ``force_loop=False`` (the paper's future-work variant without the
   force sensor), the open-loop voltage of the static force model only.

The paper gives neither gains, loop rate nor filters: all defaults below are choices (G),
tuned on the simulated rig and documented in the study.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validate import non_negative, positive
from ..errors import ParameterError
from ..presets import Vpda
from .blocks import PID, Differentiator, LowPass

MODES = ("damping-ratio", "damping")


@dataclass(frozen=True)
class VpdaController:
    """Damping-ratio (or damping) controller of the VPDA, sampling a rig at its rate.

    Parameters
    ----------
    device : Vpda
        The controller's model of the rig (nominal J, K, C, mu_d and the piezo force model).
    target : float
        Desired damping ratio (``mode="damping-ratio"``) or damping coefficient in N m s/rad
        (``mode="damping"``).
    mode : str
        "damping-ratio" (Eq. 13 estimator) or "damping" (spring removed, Eqs. 11-12).
    force_loop : bool
        Close the inner force loop on the load cell (True) or drive the piezo open loop.
    velocity_cutoff_hz : float
        Low-pass cutoff of the differentiated encoder, Hz.
    velocity_threshold : float
        Below this speed the estimator returns the desired value, rad/s.
    estimator_cutoff_hz : float
        Low-pass cutoff of the estimate, Hz.
    outer_gains : (kp, ki, kd)
        Outer PID gains on the (dimensionless or N m s/rad) damping error.
    outer_limit : float
        Largest correction, as a fraction of ``target``.
    inner_gains : (kp, ki, kd)
        Inner PID gains, V/N, V/(N s), V s/N.
    force_limit : float or None
        Largest force demand, N; ``None`` = 95 % of the piezo's static maximum.
    friction_compensation : float or None
        Coulomb torque of the joint itself (bearings) that the damper need not supply, N m:
        subtracted from the damping torque demand. ``None`` = the device's
        ``bearing_friction_torque`` (pass the identified value on a real rig).
    """

    device: Vpda
    target: float
    mode: str = "damping-ratio"
    force_loop: bool = True
    velocity_cutoff_hz: float = 60.0
    velocity_threshold: float = 0.3
    estimator_cutoff_hz: float = 5.0
    outer_gains: tuple[float, float, float] = (0.0, 2.0, 0.0)
    outer_limit: float = 0.5
    inner_gains: tuple[float, float, float] = (0.02, 10.0, 0.0)
    force_limit: float | None = None
    friction_compensation: float | None = None

    signal_names = ("velocity", "estimate", "correction", "force_demand", "force_saturated")
    signal_units = ("rad/s", "", "", "N", "")

    def __post_init__(self) -> None:
        if not isinstance(self.device, Vpda):
            raise ParameterError(f"device must be a Vpda, got {self.device!r}")
        if self.mode not in MODES:
            raise ParameterError(f"mode must be one of {MODES}, got {self.mode!r}")
        if self.mode == "damping-ratio" and self.device.stiffness == 0.0:
            raise ParameterError(
                "mode='damping-ratio' needs the spring (device.stiffness > 0); with the spring "
                "removed use mode='damping'"
            )
        object.__setattr__(self, "target", non_negative("target", self.target))
        for name in ("velocity_cutoff_hz", "estimator_cutoff_hz"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("velocity_threshold", "outer_limit"):
            object.__setattr__(self, name, non_negative(name, getattr(self, name)))
        for name in ("outer_gains", "inner_gains"):
            gains = tuple(non_negative(name, g) for g in getattr(self, name))
            if len(gains) != 3:
                raise ParameterError(f"{name} must be (kp, ki, kd), got {getattr(self, name)!r}")
            object.__setattr__(self, name, gains)
        limit = self.force_limit
        if limit is None:
            limit = 0.95 * self.device.piezo.maximum_force
        object.__setattr__(self, "force_limit", positive("force_limit", limit))
        compensation = self.friction_compensation
        if compensation is None:
            compensation = self.device.bearing_friction_torque
        object.__setattr__(
            self, "friction_compensation", non_negative("friction_compensation", compensation)
        )

    @property
    def sample_period(self) -> float:
        """Controller period, s (the device's sample rate)."""
        return 1.0 / self.device.sample_rate

    @property
    def damping_command(self) -> float:
        """Desired damping coefficient, N m s/rad."""
        if self.mode == "damping-ratio":
            return self.target * self.device.critical_damping
        return self.target

    def _blocks(self):
        period = self.sample_period
        low, high = self.device.piezo.voltage_range
        limit = self.outer_limit * self.target
        return (
            Differentiator(self.velocity_cutoff_hz, period),
            LowPass(self.estimator_cutoff_hz, period),
            PID(*self.outer_gains, period, output_limits=(-limit - 1e-300, limit + 1e-300)),
            PID(*self.inner_gains, period, output_limits=(low, high)),
        )

    def initial_state(self) -> dict:
        """Controller state before the first sample."""
        differentiator, estimator, outer, inner = self._blocks()
        return {
            "started": False,
            "differentiator": differentiator.initial_state(),
            "estimator": estimator.initial_state(self.target),
            "outer": outer.initial_state(),
            "inner": inner.initial_state(),
            "signals": (0.0, self.target, 0.0, 0.0, 0.0),
        }

    def signals(self, state: dict) -> tuple[float, ...]:
        """Internal signals of the last sample, in the order of ``signal_names``."""
        return state["signals"]

    def force_command(
        self, demand: float, load_cell: float, inner_state: tuple
    ) -> tuple[float, tuple]:
        """Inner loop: amplifier voltage (V) that makes the piezo force follow ``demand`` (N).

        Feed-forward from the static force model plus, with ``force_loop``, the PID on the
        load-cell error; a zero demand releases the stacks (0 V) and resets the PID.
        """
        inner = self._blocks()[3]
        if demand <= 0.0:
            return 0.0, inner.initial_state()
        feedforward = self.device.piezo.voltage_for_force(demand)
        if not self.force_loop:
            return feedforward, inner.initial_state()
        command, inner_state, _ = inner.step(inner_state, demand - load_cell, feedforward)
        return command, inner_state

    def step(self, reading, state: dict) -> tuple[float, dict]:
        """One sample: returns (amplifier command in V, new state)."""
        device = self.device
        differentiator, estimator, outer, inner = self._blocks()
        angle = device.encoder.angle(reading.encoder)
        if not state["started"]:
            state = state | {"started": True, "differentiator": (angle, 0.0)}
        velocity, differentiator_state = differentiator.step(state["differentiator"], angle)
        if abs(velocity) > self.velocity_threshold:
            damping_torque = reading.torque - device.stiffness * angle
            raw = damping_torque / velocity
            if self.mode == "damping-ratio":
                raw /= device.critical_damping
        else:
            raw = self.target
        estimate, estimator_state = estimator.step(state["estimator"], raw)
        previous_saturated = state["signals"][4] > 0.5
        outer_state = state["outer"]
        if previous_saturated:  # anti-windup through the force limit
            correction = state["signals"][2]
        else:
            correction, outer_state, _ = outer.step(outer_state, self.target - estimate)
        scale = device.critical_damping if self.mode == "damping-ratio" else 1.0
        extra_damping = (self.target + correction) * scale - device.damping
        torque = max(extra_damping, 0.0) * abs(velocity) - self.friction_compensation
        demand = max(torque, 0.0) / device.friction_coefficient
        saturated = demand > self.force_limit
        demand = min(demand, self.force_limit)
        command, inner_state = self.force_command(demand, reading.load_cell, state["inner"])
        new_state = {
            "started": True,
            "differentiator": differentiator_state,
            "estimator": estimator_state,
            "outer": outer_state,
            "inner": inner_state,
            "signals": (velocity, estimate, correction, demand, float(saturated)),
        }
        return float(command), new_state


@dataclass(frozen=True)
class ConstantCommand:
    """Holds the amplifier at a constant voltage (no control; identification runs)."""

    voltage: float = 0.0
    signal_names = ()

    def initial_state(self) -> None:
        return None

    def step(self, reading, state) -> tuple[float, None]:
        return float(self.voltage), state


@dataclass(frozen=True)
class ForceTracking:
    """Makes the piezo force follow ``reference(t)`` (N) with a controller's inner loop
    (force-loop step responses and bandwidth)."""

    controller: VpdaController
    reference: object
    signal_names = ("force_demand",)
    signal_units = ("N",)

    def initial_state(self) -> dict:
        return {"inner": self.controller._blocks()[3].initial_state(), "demand": 0.0}

    def signals(self, state: dict) -> tuple[float]:
        return (state["demand"],)

    def step(self, reading, state: dict) -> tuple[float, dict]:
        demand = min(max(float(self.reference(reading.time)), 0.0), self.controller.force_limit)
        command, inner = self.controller.force_command(demand, reading.load_cell, state["inner"])
        return command, {"inner": inner, "demand": demand}
