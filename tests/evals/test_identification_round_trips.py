"""Identification round trips: records synthesised with the simulator (plus realistic noise
and quantisation) must give back the parameters they were made with, within the issue's
tolerances (damping ratio 3 %, mu 2 %, kt 5 %, m, k, c 2 %)."""

import math

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import identify
from fricdamp.errors import ParameterError

M, K, C = 1.0, 2.5e4, 3.0  # zeta ~ 0.95 %


def test_friction_line_from_simulated_slip_levels():
    plant = fd.Oscillator(M, K, C)
    generator = np.random.default_rng(4)
    normals, levels = [], []
    for normal in (5.0, 10.0, 20.0, 40.0):
        w = 0.5 * math.sqrt(K / M)
        result = fd.simulate(
            plant,
            fd.Coulomb(0.35),
            fd.laws.Passive(normal),
            fd.Harmonic(4 * 0.35 * normal, w),
            dt=2 * math.pi / w / 200,
            duration=10 * 2 * math.pi / w,
        )
        slipping = ~result.sticking[-1000:]
        measured = np.abs(result.friction_force[-1000:][slipping])
        measured = measured + generator.normal(0.0, 0.02 * 0.35 * normal, measured.size)
        normals.append(normal * (1 + generator.normal(0.0, 0.002)))  # load cell error
        levels.append(float(np.median(measured)))
    fit = identify.friction_line(normals, levels)
    assert fit.coefficient == pytest.approx(0.35, rel=0.02)


def _damper_loop(force_amplitude, kt=5e4, mu=0.3, normal=20.0):
    """The last two of six periods of a Jenkins damper (kt N/m, mu, normal N) on the
    oscillator driven at 0.3 omega_n, 400 samples a period: (displacement, friction
    force, sticking) over them."""
    w = 0.3 * math.sqrt(K / M)
    result = fd.simulate(
        fd.Oscillator(M, K, C),
        fd.Jenkins(mu, kt),
        fd.laws.Passive(normal),
        fd.Harmonic(force_amplitude, w),
        dt=2 * math.pi / w / 400,
        duration=6 * 2 * math.pi / w,
    )
    return result.displacement[-800:], result.friction_force[-800:], result.sticking[-800:]


def test_jenkins_loop_from_a_simulated_damper():
    kt, mu, normal = 5e4, 0.3, 20.0
    x, f, _ = _damper_loop(30.0, kt, mu, normal)
    generator = np.random.default_rng(0)
    step = np.ptp(x) / 2**12  # a 12-bit displacement channel
    x_measured = np.round((x + generator.normal(0, 2e-4 * np.ptp(x), x.size)) / step) * step
    f_measured = f + generator.normal(0.0, 0.01 * mu * normal, f.size)
    f_measured[::97] += 0.3 * mu * normal  # a few spikes near transitions and elsewhere
    fit = identify.jenkins_loop(x_measured, f_measured, normal_force=normal)
    assert fit.friction_coefficient == pytest.approx(mu, rel=0.02)
    assert fit.tangential_stiffness == pytest.approx(kt, rel=0.05)
    assert fit.slip_force == pytest.approx(mu * normal, rel=0.02)


def _stepped_sine_record(plant, omega, generator, noise=0.01):
    """A stepped-sine point as on a rig: wait 600 periods (the transient of a 1 % damped
    rig dies in ~100), then record 20 periods at 64 samples per period."""
    period = 2 * math.pi / omega
    settle, record = 600, 20
    times = (settle + np.arange(record * 64 + 1) / 64) * period
    result = fd.simulate(
        plant,
        fd.Coulomb(0.1),
        fd.laws.Passive(0.0),
        fd.Harmonic(1.0, omega),
        dt=period / 64,
        duration=(settle + record) * period,
        save_at=times,
    )
    x = result.displacement if result.displacement.ndim == 1 else result.displacement[:, 0]
    t = result.time
    force = np.cos(omega * t)
    x_noisy = x + generator.normal(0.0, noise * np.std(x), x.size)
    f_noisy = force + generator.normal(0.0, noise, force.size)
    return identify.stepped_sine(t, f_noisy, x_noisy, omega)


def test_receptance_fit_from_a_simulated_stepped_sine_with_a_secondary_peak():
    # main mass plus a light secondary structure resonating at ~3.3 omega_n
    secondary = 0.004
    plant = fd.Chain(
        masses=[M, secondary],
        coupling_stiffness=[secondary * (3.3 * math.sqrt(K / M)) ** 2],
        coupling_damping=[0.02],
        ground_stiffness=[K, 0.0],
        ground_damping=[C, 0.0],
    )
    wn = math.sqrt(K / M)
    omegas = wn * np.concatenate([np.linspace(0.5, 1.5, 41), np.linspace(2.8, 3.8, 15)])
    generator = np.random.default_rng(2)
    points = [_stepped_sine_record(plant, w, generator) for w in omegas]
    measured = np.array([p.receptance for p in points])
    fit = identify.receptance(omegas, measured, exclude=[(2.5 * wn, 4.0 * wn)], band=(0, 2 * wn))
    # the secondary mass rides along below its resonance: reference m = M + secondary
    assert fit.mass == pytest.approx(M + secondary, rel=0.02)
    assert fit.stiffness == pytest.approx(K, rel=0.02)
    assert fit.damping == pytest.approx(C, rel=0.02)
    assert fit.damping_ratio == pytest.approx(C / (2 * math.sqrt(K * (M + secondary))), rel=0.03)


def test_h1_matches_the_linear_receptance_where_coherent():
    plant = fd.Oscillator(M, K, 30.0)
    generator = np.random.default_rng(5)
    step = 1e-3
    time = np.arange(0, 60.0, step)
    force = generator.normal(0.0, 1.0, time.size)
    result = fd.simulate(
        plant,
        fd.Coulomb(0.1),
        fd.laws.Passive(0.0),
        fd.ForceSeries(time, force),
        dt=step,
        duration=time[-1],
    )
    estimate = identify.h1(result.time, force, result.displacement, segment_duration=2.0)
    band = (estimate.omega > 0.3 * math.sqrt(K)) & (estimate.omega < 2.0 * math.sqrt(K))
    exact = 1.0 / (K - M * estimate.omega[band] ** 2 + 1j * 30.0 * estimate.omega[band])
    # a linear ramp between samples: the interpolated force, not the sampled one, drives the
    # plant, which shifts the phase by half a sample; magnitudes agree within 5 %
    assert np.median(np.abs(np.abs(estimate.receptance[band]) / np.abs(exact) - 1)) < 0.05
    assert np.median(estimate.coherence[band]) > 0.95


def test_comparison_reports_zero_error_for_identical_curves_and_the_offset_otherwise():
    omega = np.linspace(100, 200, 80)
    model = 1.0 / (K - M * omega**2 + 1j * C * omega)
    same = identify.compare_receptance(omega, model, omega, model, label="same")
    assert same.rms_error_db < 1e-9 and same.peak_frequency_error == 0.0
    shifted = identify.compare_receptance(omega, model, omega, 2.0 * model, label="double")
    assert shifted.rms_error_db == pytest.approx(20 * math.log10(2.0), rel=1e-9)
    assert shifted.peak_amplitude_error_db == pytest.approx(20 * math.log10(2.0), rel=1e-9)
    # a sweep's failed frequencies (NaN) are bridged, not carried into the figures (they
    # made every error figure NaN)
    failed = np.where((omega > 110) & (omega < 113), np.nan, 2.0 * model)
    bridged = identify.compare_receptance(omega, model, omega, failed)
    assert np.isnan(failed).sum() == 3
    assert bridged.rms_error_db == pytest.approx(20 * math.log10(2.0), rel=1e-4)
    with pytest.raises(ParameterError, match=r"measured\[2\] is .*nan"):
        identify.compare_receptance(omega, np.where(omega == omega[2], np.nan, model), omega, model)


def test_a_loop_that_never_slips_is_refused_naming_its_stiffness():
    # the same damper driven 60 times more gently stays stuck: the force follows the line
    # kt u and the slip force is bounded from below only (the fit reported the largest
    # force as the slip force); the message gives kt from the line
    x, f, stuck = _damper_loop(0.5)
    assert stuck.all()
    with pytest.raises(ParameterError, match=r"does not slip: .*kt = 5e\+04 N/m"):
        identify.jenkins_loop(x, f)
