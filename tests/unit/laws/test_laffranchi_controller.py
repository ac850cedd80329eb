"""The VPDA controller: its force law (Eq. 10), estimator (Eq. 13) and refusals."""

import numpy as np
import pytest

from fricdamp.devices import AnalogSensor
from fricdamp.errors import ParameterError
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import SensorReading, SimulatedRig, run_loop


def test_force_demand_is_equation_10_at_a_steady_speed():
    device = vpda2010()
    controller = VpdaController(device, target=0.4, outer_gains=(0.0, 0.0, 0.0))
    state = controller.initial_state()
    speed = 2.0  # rad/s: encoder counts advance by speed * T / resolution per sample
    for k in range(400):
        angle = -0.2 + speed * k * 1e-3
        counts = device.encoder.read(angle)
        torque = device.stiffness * angle + 0.4 * device.critical_damping * speed
        reading = SensorReading(k * 1e-3, counts, torque, 0.0)
        _, state = controller.step(reading, state)
    velocity, estimate, correction, demand, saturated = controller.signals(state)
    assert velocity == pytest.approx(speed, rel=0.03)  # encoder quantisation, filtered
    gain = 0.4 * 2 * np.sqrt(device.stiffness * device.inertia) - device.damping
    assert gain / device.friction_coefficient == pytest.approx(99.0, abs=0.05)  # spec 5.2 table
    assert demand == pytest.approx(gain * velocity / device.friction_coefficient, rel=1e-12)
    assert estimate == pytest.approx(0.4, rel=0.03)  # Eq. 13 on a torque that holds zeta = 0.4
    assert not saturated


def test_demand_is_clipped_to_the_actuator_and_never_negative():
    device = vpda2010().without_spring()
    controller = VpdaController(device, target=10.0, mode="damping", outer_gains=(0, 0, 0))
    state = controller.initial_state()
    for k in range(100):  # 3 rad/s asks for 9 kN
        reading = SensorReading(k * 1e-3, device.encoder.read(3.0 * k * 1e-3), 0.0, 0.0)
        command, state = controller.step(reading, state)
    assert controller.signals(state)[3] == pytest.approx(controller.force_limit)
    assert controller.signals(state)[4] == 1.0
    assert command <= device.piezo.voltage_range[1]
    below = VpdaController(device, target=0.05, mode="damping")  # below C_tors: no force
    state = below.initial_state()
    for k in range(100):
        reading = SensorReading(k * 1e-3, device.encoder.read(1.0 * k * 1e-3), 0.0, 0.0)
        command, state = below.step(reading, state)
    assert below.signals(state)[3] == 0.0 and command == 0.0


def test_damping_mode_regulates_a_push_without_spring():
    device = vpda2010(torque_sensor=AnalogSensor(), load_cell=AnalogSensor()).without_spring()
    rig = SimulatedRig(device, external_torque=lambda t: np.where(np.asarray(t) < 1.0, 1.6, 0.0))
    log = run_loop(rig, VpdaController(device, target=2.0, mode="damping"), 0.8)
    truth = rig.truth()
    # terminal speed of J w' + c w = T is T / c = 0.8 rad/s
    assert truth["velocity"][-1] == pytest.approx(0.8, rel=0.05)
    assert log["force_demand"][-1] > 0


def test_refusals():
    with pytest.raises(ParameterError, match="mode"):
        VpdaController(vpda2010(), target=0.3, mode="stiffness")
    with pytest.raises(ParameterError, match="needs the spring"):
        VpdaController(vpda2010().without_spring(), target=0.3)
    with pytest.raises(ParameterError, match="unknown Vpda field"):
        vpda2010(inertial=1.0)


def test_realtime_rig_paces_the_loop_to_the_wall_clock():
    rig = SimulatedRig(vpda2010(), realtime=True)
    from fricdamp.laws.laffranchi import ConstantCommand

    log = run_loop(rig, ConstantCommand(), 0.05)
    assert log.timing.realtime
    assert log.timing.achieved_period >= 0.95e-3  # sleeping can only make it longer
