"""Exact nonlinear modes (shooting the exact integrator) against results they did not
produce: the harmonic-balance modes with many harmonics (an independent method that must
meet it), the homogeneity of case A (its frequency and damping ratio cannot depend on the
amplitude), case A's energy per cycle kt U^2 (Coelho et al.), Griffin's describing
function for case A's slip limit kt U / 2, and the exact forced resonance."""

import sys

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.analysis import exact_nonlinear_mode, nonlinear_mode
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1.0, 2.5e4
PLANT = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.01)
WN = np.sqrt(STIFFNESS / MASS)
KT = 5e4
DAMPER = fd.Jenkins(0.2, KT)


def test_passive_damper_meets_the_harmonic_balance():
    amplitudes = np.geomspace(1e-6, 1e-2, 12)
    exact = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.Passive(2.0), amplitudes, steps_per_period=400
    )
    assert exact.converged.all() and exact.residual.max() < 1e-11
    # the requested amplitudes, in order, and any added on the way (where a step from the
    # neighbour failed: here across the slip onset), each row checked below
    np.testing.assert_array_equal(exact.modal_amplitude[exact.requested], amplitudes)
    assert np.all(np.diff(exact.modal_amplitude) > 0)
    balance = nonlinear_mode(
        PLANT, DAMPER, 2.0, exact.modal_amplitude, harmonics=15, max_change=None
    )
    # measured 2e-6 (frequency) and 9e-6 (damping ratio): the balance's truncation
    np.testing.assert_allclose(exact.frequency, balance.frequency, rtol=2e-5)
    np.testing.assert_allclose(exact.damping_ratio, balance.damping_ratio, rtol=5e-5)
    np.testing.assert_allclose(
        np.abs(exact.mode_shape), np.abs(balance.mode_shape), rtol=1e-5, atol=0
    )
    # max |x| too, where the damper sticks throughout as well: of the family of orbits a
    # stuck slider allows (any slider position), the centred one is reported (until
    # session 14 wherever the solve drifted, up to 12 % off here)
    np.testing.assert_allclose(exact.amplitude, balance.amplitude, rtol=1e-4)
    # the energy the negative damping puts in is what friction and C take out (exact
    # friction work from the integrator; the integrals over the saved samples)
    taken = exact.energy_per_cycle[:, 0] + exact.viscous_energy_per_cycle
    np.testing.assert_allclose(exact.dissipation_per_cycle, taken, rtol=1e-6)


def test_case_a_is_homogeneous_and_dissipates_kt_u_squared():
    amplitudes = np.geomspace(1e-5, 1e-2, 4)
    mode = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.PeakOptimal(), amplitudes, steps_per_period=800
    )
    assert mode.converged.all()
    # N = kt |P| / (2 mu): the law scales with the motion, so the mode cannot change
    np.testing.assert_allclose(mode.frequency, mode.frequency[0], rtol=1e-9)
    np.testing.assert_allclose(mode.damping_ratio, mode.damping_ratio[0], rtol=1e-9)
    # kt U^2 per cycle (U the largest deformation; measured 6e-6 off: the motion is
    # nearly harmonic)
    deformation = mode.amplitude[:, 0]
    np.testing.assert_allclose(mode.energy_per_cycle[:, 0], KT * deformation**2, rtol=1e-4)
    # the describing function of a Jenkins element with slip limit kt U / 2: equivalent
    # stiffness kt / 2 and damping kt / pi (measured 0.2 % and 0.7 % off)
    omega = np.sqrt((STIFFNESS + KT / 2) / MASS)
    zeta = (PLANT.damping + KT / (np.pi * omega)) / (2 * MASS * omega)
    assert mode.frequency[0] == pytest.approx(omega, rel=1e-2)
    assert mode.damping_ratio[0] == pytest.approx(zeta, rel=2e-2)


def test_case_a_resonance_from_its_mode_matches_the_exact_sweep():
    mode = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.PeakOptimal(), np.geomspace(1e-6, 1e-2, 9), steps_per_period=800
    )
    synthesis = mode.forced_response(1.0)
    omegas = np.linspace(0.98, 1.02, 21) * synthesis.peak_omega
    sweep = fd.frequency_sweep(
        PLANT,
        DAMPER,
        fd.laws.PeakOptimal(),
        omegas,
        force_amplitude=1.0,
        steps_per_period=800,
        progress=False,
        jobs=1,
    )
    assert sweep.converged.all()
    # measured 0.46 % (the single-mode synthesis of a heavily damped mode, zeta 0.165)
    assert np.abs(sweep.receptance).max() == pytest.approx(synthesis.peak_receptance, rel=1e-2)


def test_case_b_converges_and_is_homogeneous():
    mode = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.SmartSpring(), [1e-4, 1e-3], steps_per_period=800
    )
    assert mode.converged.all()
    np.testing.assert_allclose(mode.frequency, mode.frequency[0], rtol=1e-9)
    assert WN < mode.frequency[0] < np.sqrt(3) * WN
    assert 0.01 < mode.damping_ratio[0] < 0.5


def test_bad_arguments_are_refused_naming_them():
    law = fd.laws.Passive(1.0)
    options = dict(steps_per_period=100)
    with pytest.raises(ParameterError, match="Jenkins element"):
        exact_nonlinear_mode(PLANT, fd.Coulomb(0.2), law, [1e-4], **options)
    with pytest.raises(ParameterError, match="law must be a control law"):
        exact_nonlinear_mode(PLANT, DAMPER, 1.0, [1e-4], **options)
    with pytest.raises(ParameterError, match=r"amplitudes\[1\] = 0.0001 follows amplitudes\[0\]"):
        exact_nonlinear_mode(PLANT, DAMPER, law, [1e-3, 1e-4], **options)
    with pytest.raises(ParameterError, match="steps_per_period must be an integer >= 8"):
        exact_nonlinear_mode(PLANT, DAMPER, law, [1e-4], steps_per_period=4)
    with pytest.raises(ParameterError, match="harmonics must be from 1 to"):
        exact_nonlinear_mode(PLANT, DAMPER, law, [1e-4], harmonics=60, **options)
    with pytest.raises(ParameterError, match="mode must be < 1"):
        exact_nonlinear_mode(PLANT, DAMPER, law, [1e-4], mode=1, **options)


def test_passive_damper_on_the_reduced_blade_meets_the_harmonic_balance():
    # the 5-dof Craig-Bampton blade of examples/blade_nonlinear_mode.py, from stuck (1e-6)
    # through the slip transition to gross slip (1e-3 m kg^0.5); until the matrix
    # exponential was balanced (session 14) only one of these amplitudes converged
    beam = fd.models.cantilever_beam(0.15, 10, 210e9 * 0.03 * 0.003**3 / 12, 7850 * 9e-5, 5.7e-6)
    plant = fd.craig_bampton(beam, [18], 3).structure
    damper = fd.Jenkins(0.5, 2e4)
    amplitudes = np.array([1e-6, 1e-5, 1e-4, 1e-3])
    exact = exact_nonlinear_mode(
        plant, damper, fd.laws.Passive(1.0), amplitudes, steps_per_period=400
    )
    assert exact.converged.all()
    assert exact.requested.sum() == amplitudes.size
    # every row, those the continuation added on the way included (since the forced
    # orbits of the appropriation near the stuck resonance, multiplier 0.9915, are solved
    # rather than left unconverged by marching, 1e-6 -> 1e-5 takes two on the way)
    balance = nonlinear_mode(
        plant, damper, 1.0, exact.modal_amplitude, harmonics=15, max_change=None, samples=1024
    )
    # measured 2e-6 (frequency) and 3e-5 (damping ratio) with 15 harmonics
    np.testing.assert_allclose(exact.frequency, balance.frequency, rtol=2e-5)
    np.testing.assert_allclose(exact.damping_ratio, balance.damping_ratio, rtol=1e-4)
    # stuck at 1e-6 (the stuck structure's mode), gross slip at 1e-3 (near the free one)
    assert abs(exact.frequency[0] / exact.linear_frequency - 1) < 1e-6
    assert exact.frequency[-1] < 1.01 * exact.free_frequency


def test_an_exact_passive_mode_at_another_normal_force_is_this_one_scaled():
    amplitudes = np.array([3e-5, 3e-4])
    base = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.Passive(2.0), amplitudes, steps_per_period=400
    )
    direct = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.Passive(5.0), 2.5 * amplitudes, steps_per_period=400
    )
    scaled = base.with_normal_force(5.0)
    assert base.converged.all() and direct.converged.all()
    assert scaled.parameters["laws"][0].normal_force == 5.0
    # to the solves' tolerance (1e-8 of the orbit)
    np.testing.assert_allclose(scaled.frequency, direct.frequency, rtol=1e-7)
    np.testing.assert_allclose(scaled.damping_ratio, direct.damping_ratio, rtol=1e-6)
    np.testing.assert_allclose(scaled.energy_per_cycle, direct.energy_per_cycle, rtol=1e-6)
    case_a = exact_nonlinear_mode(
        PLANT, DAMPER, fd.laws.PeakOptimal(), [1e-4], steps_per_period=200
    )
    with pytest.raises(ParameterError, match="constant normal forces"):
        case_a.with_normal_force(5.0)


def test_case_c_with_a_thin_boundary_layer_converges_where_the_forced_response_is_periodic():
    # case C's normal force follows the sampled velocity steeply (eta = 0.01 m/s against
    # velocity amplitudes of 1.6e-3 to 1.6 m/s). Up to 1e-4 m kg^0.5 every amplitude
    # converges; above it the force appropriation that starts each solve meets irregular
    # forced responses, and whether a start lands near the mode's orbit depends on the
    # rounding of the steady-state solver's iterates: on this grid shifted by 0.9-1.1 it
    # converged at 0 to all 4 of the four higher amplitudes (session 17's solver: 4, 0, 3,
    # 3, 1; session 18's: 1, 0, 0, 0, 1), and reversing one summation in Anderson's
    # iterate moved one grid from 0 to 3 (measured)
    law = fd.laws.BoundaryLayer(gain=KT / (2 * 0.2), eta=0.01)
    amplitudes = np.geomspace(1e-5, 1e-2, 7)
    mode = exact_nonlinear_mode(PLANT, DAMPER, law, amplitudes, steps_per_period=800)
    np.testing.assert_array_equal(mode.modal_amplitude[mode.requested], amplitudes)
    assert mode.converged[mode.requested][amplitudes <= 1e-4].all()
    # periodic orbits of the negatively damped structure: what xi M puts in per cycle is
    # what friction and C take out (the integrator's exact friction work; the xi M and C
    # integrals are sums over the 800 samples: measured 1.6e-6)
    ok = mode.converged
    taken = mode.energy_per_cycle[ok, 0] + mode.viscous_energy_per_cycle[ok]
    np.testing.assert_allclose(mode.dissipation_per_cycle[ok], taken, rtol=1e-5)
    assert np.all((mode.damping_ratio[ok] > 0.05) & (mode.damping_ratio[ok] < 0.5))


def test_the_damped_newton_fallback_solves_kinked_maps_where_levenberg_marquardt_stops():
    # exact_nonlinear_mode's solve: Levenberg-Marquardt, then a damped Newton from the same
    # guess where LM stops short (a local minimum of |residual|^2 on a rough map). On 200
    # seeded linear maps with a small kinked roughness (|sin|, as a sampled law's
    # decisions put into a period map) LM alone reached 74 roots, the two together 87
    # (measured); every root the fallback returns is one
    from scipy.optimize import root

    exact_mode = sys.modules["fricdamp.analysis.exact_mode"]
    rng = np.random.default_rng(0)
    by_lm = by_both = 0
    for _ in range(200):
        matrix = np.eye(3) + 0.3 * rng.normal(size=(3, 3))
        offset = rng.normal(size=3)
        amplitude, frequency = 10 ** rng.uniform(-3, -1), 10 ** rng.uniform(1, 3)

        def function(u, matrix=matrix, offset=offset, amplitude=amplitude, frequency=frequency):
            return matrix @ u - offset + amplitude * np.abs(np.sin(frequency * u))

        guess = np.zeros(3)
        options = {"xtol": 1e-13, "ftol": 1e-14, "maxiter": 200}
        lm_solved = np.max(np.abs(root(function, guess, method="lm", options=options).fun)) <= 1e-10
        x, value, count = exact_mode._damped_newton(function, guess, 200, 1e-10)
        newton_solved = np.max(np.abs(value)) <= 1e-10
        if newton_solved:
            np.testing.assert_array_equal(value, function(x))
        assert count <= 200
        by_lm += lm_solved
        by_both += lm_solved or newton_solved
    assert by_both >= by_lm + 8
