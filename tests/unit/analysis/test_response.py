"""absolute_acceleration: scipy's linear simulation, and the acceleration integrated back to
the saved velocity (independent of the formula), converging with the step."""

import numpy as np
import pytest
from conftest import two_dof_chain
from scipy import signal
from scipy.integrate import cumulative_trapezoid

import fricdamp as fd
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1000.0, 1.579e5
DAMPING = 2 * 0.02 * np.sqrt(MASS * STIFFNESS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
TIME = np.linspace(0.0, 10.0, 2001)
GROUND = fd.GroundAcceleration(
    TIME, np.random.default_rng(1).normal(0.0, 2.0, TIME.size) * np.sin(np.pi * TIME / 10.0)
)


def chain_model():
    """conftest's two-mass chain and its two contacts, with passive laws."""
    chain, contacts = two_dof_chain()
    return chain, contacts, [fd.laws.Passive(3.0), fd.laws.Passive(1.0)]


def integration_error(result, ground=None):
    """max |v(0) + integral of (a - a_ground) - v| over max |v|: the trapezoid rule on the
    saved samples."""
    a = fd.analysis.absolute_acceleration(result)
    if ground is not None:
        support = np.interp(result.time, ground.time, ground.acceleration)
        a = a - (support[:, None] if a.ndim == 2 else support)
    integral = cumulative_trapezoid(a, result.time, axis=0, initial=0.0) + result.velocity[0]
    return np.max(np.abs(integral - result.velocity)) / np.max(np.abs(result.velocity))


def test_a_free_damper_reads_scipys_absolute_acceleration():
    result = fd.simulate(
        PLANT, fd.Jenkins(0.3, 2 * STIFFNESS), fd.laws.Passive(0.0), GROUND, dt=0.005, duration=10.0
    )
    a_matrix = [[0, 1], [-STIFFNESS / MASS, -DAMPING / MASS]]
    # output: the absolute acceleration r'' + a = -(k r + c r') / m
    system = signal.lti(a_matrix, [[0], [-1]], [[-STIFFNESS / MASS, -DAMPING / MASS]], 0)
    _, expected, _ = signal.lsim(system, GROUND.acceleration, TIME, interp=True)
    measured = fd.analysis.absolute_acceleration(result)
    assert np.max(np.abs(measured - expected)) <= 1e-9 * np.max(np.abs(expected))


def test_the_acceleration_integrates_to_the_velocity_with_a_sticking_brace():
    result = fd.simulate(
        PLANT, fd.Jenkins(0.3, 2 * STIFFNESS), fd.laws.Passive(2e3), GROUND, dt=5e-4, duration=10.0
    )
    assert result.statistics.stick_events[0] > 20
    assert integration_error(result, GROUND) < 5e-5


def test_chains_under_base_motion_and_forces():
    chain, contacts, laws = chain_model()
    excitation = [fd.BaseMotion(2e-3, 90.0), fd.Harmonic(2.0, 60.0, dof=1)]
    result = fd.simulate(chain, contacts, laws, excitation, dt=1e-5, duration=0.5)
    assert fd.analysis.absolute_acceleration(result).shape == (result.time.size, 2)
    assert integration_error(result) < 1e-4


def test_a_chain_under_ground_acceleration_converges_with_the_step():
    # stick-slip jumps of the acceleration make the trapezoid rule first order: the error
    # falls with the step (it would not if a force were missing or of the wrong sign)
    chain, contacts, laws = chain_model()
    errors = [
        integration_error(
            fd.simulate(
                chain, contacts, laws, [GROUND, fd.Harmonic(2.0, 60.0, dof=1)], dt=dt, duration=1.0
            ),
            GROUND,
        )
        for dt in (1e-4, 2e-5)
    ]
    assert errors[1] < errors[0] / 5 and errors[1] < 3e-4


def test_only_simulation_results():
    with pytest.raises(ParameterError, match="SimulationResult"):
        fd.analysis.absolute_acceleration(object())
