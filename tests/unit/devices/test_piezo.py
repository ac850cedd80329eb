"""Piezo actuator against its closed forms."""

import math

import numpy as np
import pytest

from fricdamp.devices import BoucWen, PiezoActuator
from fricdamp.errors import ParameterError


def test_static_numbers_follow_the_series_stiffness_and_gap():
    piezo = PiezoActuator()
    stacks = 3 * 18e6
    series = stacks * 45e6 / (stacks + 45e6)
    assert piezo.blocking_force == pytest.approx(3 * 18e6 * 54.7e-6)  # ~2.95 kN (spec 5.2)
    assert piezo.contact_stiffness == pytest.approx(series)
    assert piezo.static_force(200.0) == pytest.approx(series * (54.7e-6 - 3e-6))
    assert piezo.static_force(piezo.contact_voltage * 0.99) == 0.0  # gap open: cannot pull
    assert piezo.static_force(-50.0) == 0.0
    for force in (0.0, 10.0, 500.0):
        assert piezo.static_force(piezo.voltage_for_force(force)) == pytest.approx(force)


def test_electrical_lag_is_first_order_and_settles_on_the_static_force():
    piezo = PiezoActuator(current_limit=100.0)  # no slew limit
    state = piezo.initial_state(0.0)
    step = 1e-5
    tau = piezo.amplifier_time_constant
    for _ in range(round(tau / step)):
        _, state = piezo.step(state, 100.0, step)
    assert state[0] == pytest.approx(100.0 * (1.0 - math.exp(-1.0)), rel=1e-9)
    for _ in range(round(30 * tau / step)):
        force, state = piezo.step(state, 100.0, step)
    assert force == pytest.approx(piezo.static_force(100.0), rel=1e-6)


def test_slew_rate_is_limited_by_the_amplifier_current():
    piezo = PiezoActuator(current_limit=0.06, capacitance=6e-6)  # 10 kV/s
    state = piezo.initial_state(0.0)
    _, state = piezo.step(state, 200.0, 1e-3)
    assert state[0] == pytest.approx(10.0)


def test_hysteresis_opens_a_loop_and_none_does_not():
    def loop_area(hysteresis):
        piezo = PiezoActuator(hysteresis=hysteresis, current_limit=100.0)
        state = piezo.initial_state(0.0)
        volts = 100.0 + 90.0 * np.sin(np.linspace(0.0, 4 * np.pi, 4001))
        forces = []
        for v in volts:
            for _ in range(5):
                force, state = piezo.step(state, v, 1e-3)
            forces.append(force)
        half = slice(2000, 4001)  # second cycle
        return abs(np.trapezoid(np.array(forces)[half], volts[half]))

    assert loop_area(None) < 0.01 * loop_area(BoucWen())  # only the amplifier lag's loop
    assert loop_area(BoucWen()) > 100.0  # N V


def test_bad_parameters_are_refused():
    with pytest.raises(ParameterError, match="gap"):
        PiezoActuator(gap=60e-6)
    with pytest.raises(ParameterError, match="voltage_range"):
        PiezoActuator(voltage_range=(100.0, 50.0))
    with pytest.raises(ParameterError, match="stacks"):
        PiezoActuator(stacks=0)
