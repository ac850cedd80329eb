"""A simulated VPDA rig: the exact simulator behind the :class:`~fricdamp.rig.Rig` interface."""

from __future__ import annotations

import math
import time as wallclock
from collections.abc import Callable

import numpy as np

from .._validate import finite
from ..errors import ParameterError, SimulationError
from ..laws.base import Schedule
from ..models import ForceSeries
from ..presets import Vpda
from ..sim import prepare
from .interface import SensorReading


class SimulatedRig:
    """The VPDA on the exact simulator, with quantised and noisy sensors.

    Between two samples the joint is integrated exactly (sticking included) with the piezo
    force updated every ``sample_period / substeps`` from the actuator model under the held
    amplifier command (the actuator does not feel the joint, so its forces over a sample
    are computed first and played back by a compiled :class:`~fricdamp.laws.Schedule`; one
    problem packed per rig, its torque samples replaced each sample). Mechanical stops are
    applied at the sample instants (a crossing is located to within one sample; the angle
    is set to the stop and the velocity reversed times the restitution).

    Parameters
    ----------
    device : Vpda
        The rig (see :func:`fricdamp.presets.vpda2010`).
    initial_angle, initial_velocity : float
        Initial state, rad and rad/s.
    external_torque : callable or None
        ``external_torque(t)`` in N m for an array of times in s (a hand pushing the link).
    seed : int
        Seed of the sensor noise.
    substeps : int
        Actuator updates per sample.
    realtime : bool
        If True, ``wait()`` also sleeps until the wall clock reaches the next sample (to test
        a loop's timing as on hardware); by default the model runs as fast as it can.
    """

    def __init__(
        self,
        device: Vpda,
        *,
        initial_angle: float = 0.0,
        initial_velocity: float = 0.0,
        external_torque: Callable[[np.ndarray], np.ndarray] | None = None,
        seed: int = 0,
        substeps: int = 10,
        realtime: bool = False,
    ) -> None:
        if not isinstance(device, Vpda):
            raise ParameterError(f"device must be a Vpda (see vpda2010()), got {device!r}")
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ParameterError(f"substeps must be a positive integer, got {substeps!r}")
        angle = finite("initial_angle", initial_angle)
        velocity = finite("initial_velocity", initial_velocity)
        if device.stop_angle is not None and abs(angle) > device.stop_angle:
            raise ParameterError(
                f"initial_angle {angle!r} rad lies beyond the stops at +-{device.stop_angle:.4g} "
                "rad; start inside them or pass vpda2010(stop_angle=None)"
            )
        if external_torque is not None and not callable(external_torque):
            raise ParameterError(
                f"external_torque must be callable or None, got {external_torque!r}"
            )
        self.device = device
        self.sample_period = 1.0 / device.sample_rate
        self.substeps = substeps
        self.realtime = bool(realtime)
        self.seed = seed
        self._generator = np.random.default_rng(seed)
        self._external_torque = external_torque
        self._plant = device.plant
        self._contact = device.contact
        self._bearing_normal = device.bearing_friction_torque / device.friction_coefficient
        self._substep = self.sample_period / substeps
        # the joint over one sample (packed at the first): the piezo forces a Schedule, an
        # external torque a force series whose samples change every sample
        self._problem = None
        self.time = 0.0
        self._chunk_start = 0.0
        self.command = 0.0
        self._piezo_state = device.piezo.initial_state(0.0)
        self._piezo_time = 0.0
        self.piezo_force = device.piezo.force(self._piezo_state)
        self._state: dict | None = None
        self._angle, self._velocity = angle, velocity
        self._friction_torque = self._holding_friction(angle)
        # the normal force the friction torque was last under (N)
        self._applied_normal = self.piezo_force + self._bearing_normal
        self._wall_next: float | None = None
        self._truth: list[tuple[float, ...]] = []

    # --- the Rig interface ------------------------------------------------------------------
    def read(self) -> SensorReading:
        """Sample the encoder, the torque sensor (joint torque) and the load cell now."""
        device = self.device
        joint_torque = (
            device.stiffness * self._angle + device.damping * self._velocity + self._friction_torque
        )
        return SensorReading(
            time=self.time,
            encoder=device.encoder.read(self._angle),
            torque=device.torque_sensor.read(joint_torque, self._generator),
            load_cell=device.load_cell.read(self.piezo_force, self._generator),
        )

    def write(self, command: float) -> None:
        """Set the amplifier command, V (clipped to the amplifier range by the device)."""
        value = float(command)
        if not math.isfinite(value):
            raise ParameterError(f"command must be a finite voltage, got {command!r}")
        self.command = value

    def wait(self) -> None:
        """Advance the model by one sample period."""
        self._truth.append(self._truth_row())
        self._simulate_sample()
        if self.realtime:
            now = wallclock.perf_counter()
            if self._wall_next is None:
                self._wall_next = now
            self._wall_next += self.sample_period
            delay = self._wall_next - wallclock.perf_counter()
            if delay > 0:
                wallclock.sleep(delay)

    # --- ground truth (what a real rig cannot give) ------------------------------------------
    def truth(self) -> dict[str, np.ndarray]:
        """True signals at every sample so far: time (s), angle (rad), velocity (rad/s),
        piezo_force (N), friction_torque (N m; the torque resisting positive rotation: the link
        feels minus it), external_torque (N m), normal_force (N).

        piezo_force is the actuator's force from the sample instant on (after its update
        there); friction_torque is the torque at the end of the sample under the force that
        acted over its last sub-step, and normal_force is that force (piezo and the bearing's
        equivalent), so |friction_torque| <= friction_coefficient * normal_force holds at
        every row. Where the force is falling, |friction_torque| can exceed
        friction_coefficient (piezo_force + bearing) by that sub-step's change (measured up
        to 3 % of the limit in a zeta = 0.5 run); the next sub-step applies the new limit."""
        names = (
            "time",
            "angle",
            "velocity",
            "piezo_force",
            "friction_torque",
            "external_torque",
            "normal_force",
        )
        rows = np.array(self._truth, dtype=float).reshape(-1, len(names))
        return {name: rows[:, i].copy() for i, name in enumerate(names)}

    # --- internals --------------------------------------------------------------------------
    def _truth_row(self) -> tuple[float, ...]:
        torque = 0.0
        if self._external_torque is not None:
            torque = float(np.asarray(self._external_torque(np.array([self.time])))[0])
        return (
            self.time,
            self._angle,
            self._velocity,
            self.piezo_force,
            self._friction_torque,
            torque,
            self._applied_normal,
        )

    def _holding_friction(self, angle: float) -> float:
        """Resisting friction torque at rest at ``angle`` before the first step (holds the
        spring if it can), N m."""
        limit = self.device.friction_coefficient * (self.piezo_force + self._bearing_normal)
        holding = -self.device.stiffness * angle
        return float(np.clip(holding, -limit, limit)) if self._velocity == 0.0 else 0.0

    def _advance_piezo(self, until: float) -> None:
        step = self._substep
        count = round((until - self._piezo_time) / step)
        piezo = self.device.piezo
        for _ in range(count):
            self.piezo_force, self._piezo_state = piezo.step(self._piezo_state, self.command, step)
        self._piezo_time += count * step

    def _simulate_sample(self) -> None:
        period = self.sample_period
        step = self._substep
        self._chunk_start = self.time
        # the normal force at each sub-step's start: the actuator advanced to it under the
        # held command (it does not depend on the joint)
        forces = np.empty(self.substeps)
        for i in range(self.substeps):
            self._advance_piezo(self._chunk_start + i * step)
            forces[i] = self.piezo_force + self._bearing_normal
        torque = None
        if self._external_torque is not None:
            times = np.linspace(0.0, period, self.substeps + 1)
            torque = np.asarray(self._external_torque(self.time + times), dtype=float)
        if self._problem is None:
            excitation = None if torque is None else ForceSeries(times, torque)
            self._problem = prepare(
                self._plant,
                self._contact,
                Schedule(forces, sample_period=step),
                excitation,
                dt=step,
                duration=period,
            )
        problem = self._problem
        if torque is not None:
            problem = problem.with_force_samples(torque[:, None])
        table = np.concatenate(([0.0], forces))[None]
        try:
            if self._state is None:
                result = problem.run(self._angle, self._velocity, law_state=table)
            else:
                self._state["law_state"] = table
                result = problem.run(initial_state=self._state)
        except SimulationError as error:
            raise SimulationError(
                f"simulated rig failed at t = {self.time:.6f} s: {error}", result=error.result
            ) from error
        self._advance_piezo(self.time + period)
        state = result.final_state
        self.time = self._chunk_start + period
        angle, velocity = float(state["y"][0]), float(state["y"][1])
        stop = self.device.stop_angle
        if stop is not None and abs(angle) > stop:
            side = math.copysign(1.0, angle)
            angle = side * stop
            if velocity * side > 0.0:
                velocity = -self.device.stop_restitution * velocity
            state["y"][0], state["y"][1] = angle, velocity
        self._state = state
        self._angle, self._velocity = angle, velocity
        self._friction_torque = float(state["force"][0])
        self._applied_normal = float(state["normal"][0])
