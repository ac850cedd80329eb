"""The compiled matrix exponential and Van Loan integral against scipy and quadrature."""

import numpy as np
import scipy.integrate
import scipy.linalg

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
