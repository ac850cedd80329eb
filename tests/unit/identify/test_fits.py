"""Free-decay and friction-line fits on data the engine synthesised."""

import math
import sys

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError
from fricdamp.identify import coulomb_viscous_decay, free_decay, friction_line

FITS = sys.modules["fricdamp.identify.fits"]
J, K, C = 0.0342, 9.11, 0.12


def decay_record(coulomb_torque, noise=2e-4, seed=1):
    plant = fd.Oscillator.rotary(J, K, C)
    result = fd.simulate(
        plant,
        fd.Coulomb(1.0),
        fd.laws.Passive(coulomb_torque),
        None,
        dt=1e-3,
        duration=3.0,
        x0=0.35,
    )
    step = 2 * math.pi / 4096
    quantised = np.round(result.displacement / step) * step
    return result, quantised + np.random.default_rng(seed).normal(0.0, noise, quantised.size)


@pytest.mark.parametrize("coulomb_torque", [0.0, 0.02, 0.05])
def test_closed_form_decay_matches_the_exact_engine(coulomb_torque):
    result, _ = decay_record(coulomb_torque)
    zeta = C / (2 * math.sqrt(K * J))
    model = coulomb_viscous_decay(
        result.time, 0.0, 0.35, math.sqrt(K / J), zeta, coulomb_torque / K
    )
    assert np.max(np.abs(model - result.displacement)) < 1e-12


@pytest.mark.parametrize("coulomb_torque", [0.0, 0.02, 0.05, 0.1])
def test_free_decay_recovers_damping_despite_coulomb_stop(coulomb_torque):
    _, measured = decay_record(coulomb_torque)
    time = np.arange(measured.size) * 1e-3
    fit = free_decay(time, measured, mass=J)
    zeta = C / (2 * math.sqrt(K * J))
    assert fit.damping_ratio == pytest.approx(zeta, rel=0.03)
    assert fit.damping == pytest.approx(C, rel=0.03)
    assert fit.natural_frequency == pytest.approx(math.sqrt(K / J), rel=0.005)
    assert fit.coulomb_force == pytest.approx(coulomb_torque, abs=0.004)
    if coulomb_torque >= 0.05:  # the classic decrement is biased by the friction
        assert abs(fit.decrement_damping_ratio - zeta) > 5 * abs(fit.damping_ratio - zeta)


def test_free_decay_refuses_records_without_a_turning_point():
    time = np.linspace(0.0, 1.0, 100)
    with pytest.raises(ParameterError, match="natural_frequency"):
        free_decay(time, np.exp(-5 * time))
    with pytest.raises(ParameterError, match="same length"):
        free_decay(time, time[:-1])


def test_free_decay_refuses_a_growing_response():
    # a negatively damped oscillation (an unstable loop, or a driven record): the fit used
    # to clamp the damping ratio at 0 and report it (3.9e-19) with the decrement at -0.02
    time = np.linspace(0.0, 5.0, 5001)
    omega = 4 * np.pi
    growing = np.exp(0.02 * omega * time) * np.cos(omega * time)
    with pytest.raises(ParameterError, match="grows after the release"):
        free_decay(time, growing, mass=1.0)
    # the same record decaying is fitted (damping ratio 0.02)
    fit = free_decay(time, growing[::-1], mass=1.0)
    assert fit.damping_ratio == pytest.approx(0.02, rel=1e-3)


def test_friction_line_recovers_coefficient_and_intercept():
    generator = np.random.default_rng(0)
    normal = np.repeat([30.0, 60.0, 90.0, 120.0], 5)
    torque = 3.3e-3 * normal + 0.03 + generator.normal(0.0, 0.002, normal.size)
    fit = friction_line(normal, torque, intercept=True)
    assert fit.coefficient == pytest.approx(3.3e-3, rel=0.02)
    assert fit.intercept == pytest.approx(0.03, abs=0.003)
    assert abs(fit.coefficient - 3.3e-3) < 4 * fit.coefficient_error
    assert fit.r_squared > 0.99
    through_origin = friction_line(normal, 3.3e-3 * normal)
    assert through_origin.coefficient == pytest.approx(3.3e-3, rel=1e-12)
    with pytest.raises(ParameterError, match="two different"):
        friction_line([50.0, 50.0, 50.0], [0.1, 0.2, 0.1], intercept=True)
    # a normal force presses; friction is each test's magnitude
    with pytest.raises(ParameterError, match=r"normal_force\[0\] is -30.0"):
        friction_line([-30.0, 60.0, 90.0], [0.1, 0.2, 0.3])
    with pytest.raises(ParameterError, match=r"friction\[1\] is -0.2.*\|force\|"):
        friction_line([30.0, 60.0, 90.0], [0.1, -0.2, 0.3])


def test_free_decay_refuses_a_record_shorter_than_a_period():
    # the first 50 ms of the 0.385 s oscillation read damping ratio 0.24 +- 0.91 (true 0.11)
    _, measured = decay_record(0.02)
    time = np.arange(measured.size) * 1e-3
    for samples in (50, 150, 300):
        with pytest.raises(ParameterError, match="less than one period"):
            free_decay(time[:samples], measured[:samples], mass=J)
    fit = free_decay(time[:600], measured[:600], mass=J)  # 1.6 periods
    assert fit.damping_ratio == pytest.approx(C / (2 * math.sqrt(K * J)), rel=0.05)


def _unit_decay(zeta, coulomb_force, noise=0.0):
    """Free decay of a 1 Hz unit oscillator from x0 = 1 m with the exact engine."""
    plant = fd.Oscillator.from_damping_ratio(1.0, (2 * np.pi) ** 2, zeta)
    result = fd.simulate(
        plant, fd.Coulomb(1.0), fd.laws.Passive(coulomb_force), None, dt=1e-3, duration=4.0, x0=1.0
    )
    generator = np.random.default_rng(0)
    return result, result.displacement + generator.normal(0.0, noise, result.time.size)


@pytest.mark.parametrize("zeta", [1.0 - 1e-12, 1.0, 1.2, 2.0, 5.0])
@pytest.mark.parametrize("coulomb_force", [0.0, 0.5])
def test_the_closed_form_decay_creeps_from_critical_damping_on(zeta, coulomb_force):
    result, _ = _unit_decay(zeta, coulomb_force)
    model = coulomb_viscous_decay(
        result.time, 0.0, 1.0, 2 * np.pi, zeta, coulomb_force / (2 * np.pi) ** 2
    )
    assert np.max(np.abs(model - result.displacement)) < 1e-11


@pytest.mark.parametrize("zeta", [1.2, 2.0, 5.0])
def test_an_overdamped_decay_is_fitted_not_clipped(zeta):
    # the damping ratio was bounded at 0.99: zeta 1.2 and 2 read 0.99 (natural frequency
    # 5.18 and 3.07 rad/s instead of 6.28), reported without a word
    _, measured = _unit_decay(zeta, 0.5, noise=1e-4)
    time = np.arange(measured.size) * 1e-3
    fit = free_decay(time, measured, natural_frequency=2 * np.pi, coulomb=False)
    assert fit.damping_ratio == pytest.approx(zeta, rel=3e-3)
    assert fit.natural_frequency == pytest.approx(2 * np.pi, rel=3e-3)
    assert abs(fit.damping_ratio - zeta) < 4 * fit.standard_errors["damping_ratio"] + 1e-12
    # a creep towards offset + a shows only their sum: the Coulomb term is refused
    with pytest.raises(ParameterError, match="does not separate the Coulomb term"):
        free_decay(time, measured, natural_frequency=2 * np.pi)


def test_a_parameter_the_data_do_not_determine_gets_an_infinite_standard_error():
    # y = (a + b) x: a and b are not separable; a pseudo-inverse called both exact
    x = np.linspace(1.0, 2.0, 20)
    noise = np.random.default_rng(2).normal(0.0, 0.01, x.size)
    jacobian = np.column_stack([x, x, np.ones_like(x), np.zeros_like(x)])
    errors = FITS._standard_errors(jacobian, noise)
    assert np.isinf(errors[0]) and np.isinf(errors[1])
    assert 0.0 < errors[2] < 1.0 and errors[3] == 0.0  # determined, and held fixed
    # separable columns: the usual formula
    design = np.column_stack([x, np.ones_like(x)])
    expected = np.sqrt(np.diag(np.linalg.inv(design.T @ design)) * (noise @ noise) / 18)
    np.testing.assert_allclose(FITS._standard_errors(design, noise), expected, rtol=1e-10)
