"""The compiled matrix exponential and Van Loan integral against scipy and quadrature."""

import numpy as np
import scipy.integrate
import scipy.linalg

import fricdamp as fd
from fricdamp.sim import linalg


def test_expm_matches_scipy_across_scales():
    rng = np.random.default_rng(1)
    for scale in (1e-6, 0.1, 1.0, 30.0, 300.0):
        a = rng.normal(size=(6, 6)) * scale / 6
        np.testing.assert_allclose(
            linalg.expm(a, 1.0),
            scipy.linalg.expm(a),
            rtol=1e-12,
            atol=1e-14 * np.abs(scipy.linalg.expm(a)).max(),
        )


def test_expm_of_a_badly_scaled_state_matrix_keeps_the_damping():
    # the reduced blade's first-order matrix [[0, I], [-M^-1 K, -M^-1 C]] over one sub-step:
    # 1-norm 1e5 against a spectral radius of 0.9. Plain scaling and squaring by the norm
    # (as before session 14) squared 17 times too often: 3e-8 off after a period, and a
    # change of C by 1e-9 left the result as it was
    beam = fd.models.cantilever_beam(0.15, 10, 210e9 * 0.03 * 0.003**3 / 12, 7850 * 9e-5, 5.7e-6)
    plant = fd.craig_bampton(beam, [18], 3).structure
    mass, stiffness, damping = plant.mass_matrix(), plant.stiffness_matrix(), plant.damping_matrix()
    n, tau = plant.n_dof, 1.0 / 140.0 / 800
    inverse = np.linalg.inv(mass)

    def state_matrix(damping_matrix):
        return np.block(
            [[np.zeros((n, n)), np.eye(n)], [-inverse @ stiffness, -inverse @ damping_matrix]]
        )

    a = state_matrix(damping)
    assert np.abs(a).sum(axis=0).max() * tau > 1e4  # the scaling this test is about
    expected = scipy.linalg.expm(a * tau)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(linalg.expm(a, tau), expected, rtol=0, atol=1e-14 * scale)
    period = np.linalg.matrix_power(linalg.expm(a, tau), 800)
    exact_period = scipy.linalg.expm(a * tau * 800)
    assert np.abs(period - exact_period).max() <= 1e-11 * np.abs(exact_period).max()
    # a 1e-9 relative change of the damping matrix moves the exponential as scipy's does
    changed = state_matrix(damping * (1 + 1e-9))
    ours = linalg.expm(changed, tau) - linalg.expm(a, tau)
    theirs = scipy.linalg.expm(changed * tau) - expected
    assert np.abs(theirs).max() > 1e3 * 1e-16 * scale  # far above rounding
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-2 * np.abs(theirs).max())


def test_van_loan_is_the_integral_of_the_quadratic_form():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(4, 4))
    q = rng.normal(size=(4, 4))
    q = q + q.T
    y0 = rng.normal(size=4)
    tau = 0.7

    def integrand(s):
        y = scipy.linalg.expm(a * s) @ y0
        return y @ q @ y

    expected, _ = scipy.integrate.quad(integrand, 0.0, tau, epsabs=1e-14, epsrel=1e-13)
    w = linalg.van_loan(a, q, tau)
    assert abs(y0 @ w @ y0 - expected) <= 1e-11 * abs(expected)


def test_a_vanishing_support_motion_keeps_every_energy_finite():
    # found by hypothesis (tests/property): a support motion of 2.2e-311 m put entries of
    # that size into the state matrix, and unbounded balancing scaled their row by 2^1000,
    # overflowing the energies to NaN; the factors are now bounded (as dgebal's are)
    plant = fd.Chain([1.0, 1.0], coupling_stiffness=[1.0], ground_stiffness=[1.0, 0.0])
    contacts = [fd.Coulomb(1.0, dof=0), fd.Coulomb(1.0, dof=1, other_dof=0)]
    laws = [fd.laws.Passive(1.0), fd.laws.Passive(0.0)]
    for amplitude in (2.225073858507e-311, 1e-300):
        excitation = [fd.Harmonic(0.0, 1.0, dof=1), fd.BaseMotion(amplitude, 1.0)]
        result = fd.simulate(plant, contacts, laws, excitation, dt=0.02, duration=3.0)
        for energy in (result.input_work, result.viscous_dissipation, result.stored_energy):
            assert np.isfinite(energy).all() and np.abs(energy).max() < 1e-250
        assert np.isfinite(result.energy_balance_residual).all()
