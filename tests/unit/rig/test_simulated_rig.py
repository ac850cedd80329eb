"""The simulated VPDA rig and the loop runner."""

import math
from dataclasses import replace

import numpy as np
import pytest

from fricdamp.devices import AnalogSensor
from fricdamp.errors import ParameterError, SimulationError
from fricdamp.laws import Law
from fricdamp.laws.laffranchi import ConstantCommand
from fricdamp.models import ForceSeries
from fricdamp.presets import vpda2010
from fricdamp.rig import Rig, SimulatedRig, read_log, run_loop
from fricdamp.sim import simulate

QUIET = {"torque_sensor": AnalogSensor(), "load_cell": AnalogSensor()}


def linear_free_response(t, x0, omega, zeta):
    damped = omega * math.sqrt(1 - zeta**2)
    return (
        x0
        * np.exp(-zeta * omega * t)
        * (np.cos(damped * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(damped * t))
    )


def test_uncontrolled_free_response_is_the_linear_closed_form():
    device = vpda2010(stop_angle=None, **QUIET)
    rig = SimulatedRig(device, initial_angle=0.35)
    assert isinstance(rig, Rig)
    log = run_loop(rig, ConstantCommand(0.0), 1.5)
    truth = rig.truth()
    assert device.damping_ratio == pytest.approx(0.1075, abs=5e-5)  # spec check 11
    exact = linear_free_response(
        truth["time"], 0.35, device.natural_frequency, device.damping_ratio
    )
    assert np.max(np.abs(truth["angle"] - exact)) < 1e-9
    joint = device.stiffness * truth["angle"] + device.damping * truth["velocity"]
    np.testing.assert_allclose(log["torque"], joint, atol=1e-12)
    counts = np.array([device.encoder.read(a) for a in truth["angle"]])
    np.testing.assert_array_equal(log["encoder"], counts)


def test_preloaded_contact_holds_the_spring_and_the_torque_sensor_reads_zero():
    device = vpda2010(**QUIET)
    normal = 90.0
    device = replace(
        device, piezo=replace(device.piezo, gap=-normal / device.piezo.contact_stiffness)
    )
    angle = 0.5 * device.friction_coefficient * normal / device.stiffness  # inside the limit
    rig = SimulatedRig(device, initial_angle=angle)
    log = run_loop(rig, ConstantCommand(0.0), 0.2)
    truth = rig.truth()
    np.testing.assert_allclose(truth["angle"], angle, rtol=0, atol=1e-15)
    np.testing.assert_allclose(log["load_cell"], normal, rtol=1e-9)
    # joint torque = T_ext - J theta'' = 0 while held
    np.testing.assert_allclose(log["torque"], 0.0, atol=1e-12)


def test_stops_clamp_the_angle_and_bad_starts_are_refused():
    device = vpda2010(stiffness=0.0, stop_angle=math.radians(18), **QUIET)
    rig = SimulatedRig(device, external_torque=lambda t: np.full(np.shape(t), 0.5))
    run_loop(rig, ConstantCommand(0.0), 1.0)
    truth = rig.truth()
    assert truth["angle"].max() == pytest.approx(math.radians(18))
    assert truth["velocity"][-1] == 0.0
    with pytest.raises(ParameterError, match="beyond the stops"):
        SimulatedRig(vpda2010(), initial_angle=0.35)


def test_loop_log_round_trips_and_is_never_left_partial(tmp_path):
    device = vpda2010(stop_angle=None)
    path = tmp_path / "run.csv"
    rig = SimulatedRig(device, initial_angle=0.2, seed=5)
    log = run_loop(rig, ConstantCommand(12.0), 0.1, log_path=path)
    assert path.exists() and not (tmp_path / "run.csv.partial").exists()
    again = read_log(path)
    for name in ("time", "encoder", "torque", "load_cell", "command"):
        np.testing.assert_array_equal(again[name], log[name])
    assert again.units["torque"] == "N m"
    assert log.timing.sample_period == pytest.approx(1e-3)
    assert log.timing.achieved_period > 0 and log.timing.overruns >= 0
    # same seed, same measurements: bit for bit
    repeat = run_loop(SimulatedRig(device, initial_angle=0.2, seed=5), ConstantCommand(12.0), 0.1)
    np.testing.assert_array_equal(repeat["torque"], log["torque"])


def test_interrupted_controller_leaves_only_a_partial_file(tmp_path):
    class Failing(ConstantCommand):
        def step(self, reading, state):
            if reading.time > 0.05:
                raise RuntimeError("controller crashed")
            return 0.0, state

    path = tmp_path / "run.csv"
    with pytest.raises(RuntimeError, match="crashed"):
        run_loop(SimulatedRig(vpda2010()), Failing(), 0.1, log_path=path)
    assert not path.exists()
    assert (tmp_path / "run.csv.partial").exists()
    with pytest.raises(FileNotFoundError, match="interrupted"):
        read_log(path)
    with pytest.raises(ParameterError, match="duration"):
        run_loop(SimulatedRig(vpda2010()), ConstantCommand(), 0.0)


def test_truth_friction_keeps_the_limit_of_the_force_it_acted_under():
    # the command ramps down while the joint slips under an external torque: the piezo force
    # falls over each sample's sub-steps, and the friction torque at a sample's end is under
    # the last sub-step's force (truth's normal_force), not the one after the update
    class Falling(ConstantCommand):
        def step(self, reading, state):
            return 40.0 * min(max((0.05 - reading.time) / 0.03, 0.0), 1.0), state

    device = vpda2010(stop_angle=None, **QUIET)
    rig = SimulatedRig(device, external_torque=lambda t: np.full(np.shape(t), 1.5))
    run_loop(rig, Falling(), 0.06)
    truth = rig.truth()
    mu = device.friction_coefficient
    assert np.all(np.abs(truth["friction_torque"]) <= mu * truth["normal_force"] * (1 + 1e-12))
    # against the force after each sample's update it does not (measured 1.09 here)
    bearing = device.bearing_friction_torque / mu
    after = mu * (truth["piezo_force"] + bearing)
    held = after > 0
    assert np.max(np.abs(truth["friction_torque"][held]) / after[held]) > 1.05
    # the force it acted under: at the start the initial one, later between the forces
    # after the updates at the sample's start and end (falling)
    assert truth["normal_force"][0] == pytest.approx(truth["piezo_force"][0] + bearing)
    falling = np.flatnonzero(np.diff(truth["piezo_force"]) < -1e-9) + 1
    assert falling.size > 5
    assert np.all(truth["normal_force"][falling] >= truth["piezo_force"][falling] + bearing)
    assert np.all(truth["normal_force"][falling] <= truth["piezo_force"][falling - 1] + bearing)


class _Recording(SimulatedRig):
    """The simulated rig, keeping every command written to it."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.written = []

    def write(self, command):
        self.written.append(command)
        super().write(command)


@pytest.mark.parametrize("failure", ["raises", "nan", "interrupt"])
def test_a_loop_that_stops_on_an_error_releases_the_actuator(failure):
    # until session 21 the amplifier kept the last command (the piezo clamped), and a NaN
    # command was written to it
    class Failing(ConstantCommand):
        def step(self, reading, state):
            if reading.time < 0.02:
                return 50.0, state
            if failure == "nan":
                return math.nan, state
            raise RuntimeError("controller crashed") if failure == "raises" else KeyboardInterrupt

    rig = _Recording(vpda2010())
    expected = {"raises": RuntimeError, "nan": SimulationError, "interrupt": KeyboardInterrupt}
    with pytest.raises(expected[failure]):
        run_loop(rig, Failing(), 0.1)
    assert rig.written[-1] == 0.0 and 50.0 in rig.written
    assert all(math.isfinite(c) for c in rig.written)
    # a loop that ends normally holds its last command
    held = _Recording(vpda2010())
    run_loop(held, ConstantCommand(30.0), 0.01)
    assert held.written[-1] == 30.0

    class ZeroDimensional(ConstantCommand):
        def step(self, reading, state):
            return np.array(40.0), state  # any number float() reads is a command

    array_rig = _Recording(vpda2010())
    run_loop(array_rig, ZeroDimensional(), 0.01)
    assert array_rig.written[-1] == 40.0


class _CallbackRig(SimulatedRig):
    """The rig as it was until session 25, the reference: the piezo force handed to the
    engine by a plain-Python law at every sub-step (the engine calling back into Python),
    and each sample's problem validated and packed afresh by simulate."""

    def _simulate_sample(self):
        rig = self

        class Drive(Law):
            sample_period = rig._substep

            def step(self, observation, state):
                rig._advance_piezo(rig._chunk_start + observation.time)
                return rig.piezo_force + rig._bearing_normal, state

        period, excitation = self.sample_period, None
        if self._external_torque is not None:
            times = np.linspace(0.0, period, self.substeps + 1)
            excitation = ForceSeries(times, self._external_torque(self.time + times))
        self._chunk_start = self.time
        start = (
            {"x0": self._angle, "v0": self._velocity}
            if self._state is None
            else {"initial_state": self._state}
        )
        result = simulate(
            self._plant,
            self._contact,
            Drive(),
            excitation,
            dt=Drive.sample_period,
            duration=period,
            **start,
        )
        self._advance_piezo(self.time + period)
        state = result.final_state
        self.time = self._chunk_start + period
        self._state = state
        self._angle, self._velocity = float(state["y"][0]), float(state["y"][1])
        self._friction_torque = float(state["force"][0])
        self._applied_normal = float(state["normal"][0])


@pytest.mark.parametrize("torque", [None, "pushing"])
def test_the_compiled_playback_is_the_engine_called_back_every_sub_step(torque):
    # the piezo forces of a sample computed first and played back by a compiled Schedule,
    # the torque samples swapped into one packed problem: the same joint as the plain-Python
    # law the engine called back at every sub-step (the rig until session 25), with the
    # command stepping through slip and stick
    class Stepping(ConstantCommand):
        def step(self, reading, state):
            return (60.0 if int(reading.time / 0.02) % 2 else 5.0), state

    def pushing(t):
        return 1.2 * np.sin(2 * np.pi * 3.0 * t) + 0.4

    device = vpda2010(stop_angle=None, **QUIET)
    options = {"initial_angle": 0.2, "external_torque": pushing if torque else None}
    rig, reference = SimulatedRig(device, **options), _CallbackRig(device, **options)
    run_loop(rig, Stepping(), 0.2)
    run_loop(reference, Stepping(), 0.2)
    truth, expected = rig.truth(), reference.truth()
    assert np.ptp(expected["normal_force"]) > 30.0  # the command moved the clamp
    stuck = np.abs(np.diff(expected["angle"])) == 0.0
    assert 0 < stuck.sum() < stuck.size  # sticking and slipping samples both
    scale = np.max(np.abs(expected["angle"]))
    np.testing.assert_allclose(truth["angle"], expected["angle"], rtol=0, atol=1e-12 * scale)
    for name in ("velocity", "friction_torque", "normal_force", "piezo_force"):
        np.testing.assert_allclose(
            truth[name], expected[name], rtol=0, atol=1e-12 * np.max(np.abs(expected[name]))
        )
