"""Controller building blocks against closed forms."""

import math

import numpy as np
import pytest

from fricdamp.errors import ParameterError
from fricdamp.laws.blocks import PID, Differentiator, LowPass


def test_low_pass_step_response_is_exact_at_the_samples():
    block = LowPass(cutoff_hz=5.0, sample_period=1e-3)
    state = block.initial_state(0.0)
    for k in range(1, 200):
        output, state = block.step(state, 1.0)
        assert output == pytest.approx(1.0 - math.exp(-2 * math.pi * 5.0 * k * 1e-3), rel=1e-12)


def test_differentiator_of_a_ramp_tends_to_its_slope():
    block = Differentiator(cutoff_hz=30.0, sample_period=1e-3)
    state = block.initial_state(0.0)
    for k in range(1, 500):
        rate, state = block.step(state, 2.5 * k * 1e-3)
    assert rate == pytest.approx(2.5, rel=1e-9)
    raw = Differentiator(cutoff_hz=math.inf, sample_period=1e-3)
    rate, _ = raw.step(raw.initial_state(0.0), 1e-3)
    assert rate == pytest.approx(1.0)


def test_pid_integrates_and_does_not_wind_up():
    pid = PID(0.0, 10.0, 0.0, 1e-3, output_limits=(0.0, 1.0))
    state = pid.initial_state()
    outputs = []
    for _ in range(1000):  # error 1 for 1 s: unlimited integral would reach 10
        output, state, saturated = pid.step(state, 1.0)
        outputs.append(output)
    assert saturated and outputs[-1] == 1.0
    assert state[0] <= 1.0 + 1e-2  # frozen near the limit
    output, state, saturated = pid.step(state, -0.5)  # recovers at once
    assert output < 1.0 and not saturated
    assert outputs[49] == pytest.approx(10.0 * 50e-3)


def test_pid_rejects_bad_limits():
    with pytest.raises(ParameterError, match="output_limits"):
        PID(1.0, 0.0, 0.0, 1e-3, output_limits=(1.0, 0.0))
    assert np.isfinite(
        PID(1.0, 0.0, 0.0, 1e-3).step(PID(1.0, 0.0, 0.0, 1e-3).initial_state(), 2.0)[0]
    )
