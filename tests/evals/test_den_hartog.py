"""Forced undamped Coulomb oscillator against Den Hartog's closed-form steady amplitude."""

import numpy as np
import pytest
from conftest import den_hartog_amplitude

import fricdamp as fd

STIFFNESS, MASS, FORCE = 1.0, 1.0, 1.0


def _steady_amplitude(result, period, tail_periods=1):
    """Peak |x| over the last periods, refined by a parabola through the top three samples."""
    x = result.displacement
    n = int(round(period / (result.time[1] - result.time[0])))
    tail = x[-tail_periods * n - 1 :]
    i = int(np.argmax(tail))
    if 0 < i < tail.size - 1:
        a, b, c = tail[i - 1], tail[i], tail[i + 1]
        return b - 0.125 * (c - a) ** 2 / (a - 2 * b + c)
    return tail[i]


@pytest.mark.parametrize("ratio, friction", [(0.8, 0.3), (1.5, 0.5), (2.0, 0.1), (0.6, 0.2)])
def test_exact_method_matches_den_hartog_at_coarse_steps(ratio, friction):
    omega = ratio * np.sqrt(STIFFNESS / MASS)
    period = 2 * np.pi / omega
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    contact = fd.Coulomb(friction)
    law = fd.laws.Passive(1.0)
    # reach steady state at a coarse step of a fiftieth of the period ...
    settle = fd.simulate(
        plant,
        contact,
        law,
        fd.Harmonic(FORCE, omega),
        dt=period / 50,
        duration=200 * period,
        save_every=50,
    )
    # ... then read the peak on a fine output grid (the integration is exact at any step)
    final = fd.simulate(
        plant,
        contact,
        law,
        fd.Harmonic(FORCE, omega),
        dt=period / 4000,
        duration=period,
        initial_state=settle.final_state,
    )
    assert final.statistics.stuck_fraction[0] == 0.0  # continuous-motion regime
    amplitude = _steady_amplitude(final, period)
    expected = den_hartog_amplitude(FORCE, friction, STIFFNESS, ratio)
    assert amplitude == pytest.approx(expected, rel=1e-6)


def test_exact_method_is_step_independent():
    omega, friction = 0.8, 0.3
    period = 2 * np.pi / omega
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    finals = []
    for steps in (20, 50, 160):
        result = fd.simulate(
            plant,
            fd.Coulomb(friction),
            fd.laws.Passive(1.0),
            fd.Harmonic(FORCE, omega),
            dt=period / steps,
            duration=30 * period,
            save_at=[30 * period],
        )
        finals.append(result.displacement[-1])
    np.testing.assert_allclose(finals, finals[-1], rtol=1e-10)


def test_lu2006_error_is_first_order_in_the_step():
    omega, friction = 0.8, 0.3
    period = 2 * np.pi / omega
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    expected = den_hartog_amplitude(FORCE, friction, STIFFNESS, 0.8)
    errors = []
    for steps in (100, 400, 1600):
        result = fd.simulate(
            plant,
            fd.Coulomb(friction),
            fd.laws.Passive(1.0),
            fd.Harmonic(FORCE, omega),
            dt=period / steps,
            duration=120 * period,
            method="lu2006",
        )
        x = result.displacement[-40 * steps :].reshape(40, steps)
        amplitudes = 0.5 * (x.max(axis=1) - x.min(axis=1))
        errors.append(np.mean(np.abs(amplitudes / expected - 1.0)))
    errors = np.array(errors)
    assert errors[0] > 1e-3  # visibly inexact at 100 steps per period
    assert np.all(np.diff(errors) < 0)
    # a 16-fold smaller step reduces the error by at least 16 / 4 (first order, noisy)
    assert errors[0] / errors[-1] > 4.0
