"""With N = 0 or N so large the contact never slips, the response is the linear closed form."""

import numpy as np
import pytest
from conftest import linear_receptance

import fricdamp as fd

MASS, STIFFNESS = 1.0, 2.5e4
DAMPING = 2 * 0.01 * np.sqrt(STIFFNESS * MASS)
KT = 2 * STIFFNESS
WN = np.sqrt(STIFFNESS / MASS)


def _steady_response(contact, normal_force, omega, stiffness_total, **kwargs):
    """Start on the closed-form steady orbit and return (simulated, closed-form) samples."""
    plant = fd.Oscillator(MASS, STIFFNESS, DAMPING)
    h = linear_receptance(MASS, stiffness_total, DAMPING, omega)
    period = 2 * np.pi / omega
    result = fd.simulate(
        plant,
        contact,
        fd.laws.Passive(normal_force),
        fd.Harmonic(1.0, omega),
        dt=period / 20,
        duration=4 * period,
        x0=h.real,
        v0=-omega * h.imag,
        **kwargs,
    )
    expected = (h * np.exp(1j * omega * result.time)).real
    return result, expected, abs(h)


@pytest.mark.parametrize("ratio", [0.5, 0.9, 1.0, 1.2, 2.0])
@pytest.mark.parametrize(
    "contact", [fd.Coulomb(0.2), fd.Jenkins(0.2, KT)], ids=["coulomb", "jenkins"]
)
def test_zero_normal_force_is_the_bare_oscillator(contact, ratio):
    result, expected, scale = _steady_response(contact, 0.0, ratio * WN, STIFFNESS)
    assert np.max(np.abs(result.displacement - expected)) <= 1e-9 * scale
    assert np.all(result.friction_force == 0.0)


@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.3, 1.7, 2.5])
def test_stuck_jenkins_adds_its_stiffness(ratio):
    result, expected, scale = _steady_response(
        fd.Jenkins(0.2, KT), 1e9, ratio * WN, STIFFNESS + KT, slider_position=0.0
    )
    assert np.all(result.sticking)
    assert np.max(np.abs(result.displacement - expected)) <= 1e-9 * scale


def test_stuck_coulomb_holds_the_mass_still():
    plant = fd.Oscillator(MASS, STIFFNESS, DAMPING)
    result = fd.simulate(
        plant,
        fd.Coulomb(0.2),
        fd.laws.Passive(1e6),
        fd.Harmonic(1.0, WN),
        dt=1e-3,
        duration=0.5,
        x0=1e-3,
    )
    assert np.all(result.sticking)
    assert np.all(result.displacement == 1e-3)
    # the holding force balances spring and excitation exactly: f = -(k x) + F(t)
    expected = -STIFFNESS * 1e-3 + np.cos(WN * result.time)
    np.testing.assert_allclose(result.friction_force, expected, rtol=0, atol=1e-9)
