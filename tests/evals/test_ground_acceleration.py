"""Ground acceleration (an accelerogram): the structure relative to its support.

Checked against results the code did not produce: scipy's linear simulation of
m r'' + c r' + k r = -m a(t) (exact for a piecewise-linear input), and fricdamp's own
harmonic BaseMotion path, which integrates the absolute motion through exosystem states
(another route through the engine): the same problem in the other coordinates.
"""

import numpy as np
import pytest
from conftest import two_dof_chain
from scipy import signal

import fricdamp as fd
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1000.0, 1.579e5  # kg, N/m (2 Hz)
DAMPING = 2 * 0.02 * np.sqrt(MASS * STIFFNESS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
WN = np.sqrt(STIFFNESS / MASS)


def record(seed=1, duration=10.0, samples=2001):
    """A synthetic accelerogram: white noise (2 m/s^2) under a half-sine envelope."""
    time = np.linspace(0.0, duration, samples)
    noise = np.random.default_rng(seed).normal(0.0, 2.0, time.size)
    return time, noise * np.sin(np.pi * time / duration)


def test_a_free_damper_is_scipys_linear_oscillator_relative_to_the_ground():
    time, acceleration = record()
    result = fd.simulate(
        PLANT,
        fd.Jenkins(0.3, 2 * STIFFNESS),
        fd.laws.Passive(0.0),
        fd.GroundAcceleration(time, acceleration),
        dt=0.005,
        duration=10.0,
    )
    system = signal.lti([[0, 1], [-STIFFNESS / MASS, -DAMPING / MASS]], [[0], [-1]], [[1, 0]], 0)
    _, expected, _ = signal.lsim(system, acceleration, time, interp=True)
    assert np.max(np.abs(result.displacement - expected)) <= 1e-10 * np.max(np.abs(expected))
    # the input work is the inertial force's on the relative motion (a trapezoid sum on a
    # grid 10 times finer than the record's against the engine's exact integral)
    fine = fd.simulate(
        PLANT,
        None,
        [],
        fd.GroundAcceleration(time, acceleration),
        dt=0.0005,
        duration=10.0,
    )
    power = -MASS * np.interp(fine.time, time, acceleration) * fine.velocity
    work = np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(fine.time))
    assert fine.input_work[-1] == pytest.approx(work, rel=1e-5)
    assert fine.input_work[-1] == pytest.approx(result.input_work[-1], rel=1e-9)


@pytest.mark.parametrize(
    "law", [fd.laws.Passive(2e3), fd.laws.PeakOptimal()], ids=["passive", "case-a"]
)
def test_the_same_ground_motion_as_a_base_motion_gives_the_same_relative_response(law):
    # y = Y cos(w t): a(t) = -Y w^2 cos(w t); base motion starts at y = Y with the mass at
    # 0, i.e. r = -Y, r' = 0 (the Jenkins spring unloaded at that deformation in both)
    amplitude, omega = 5e-3, 1.2 * WN
    period = 2 * np.pi / omega
    dt, duration = period / 400, 12 * period
    time = np.arange(0.0, duration + dt / 2, dt)
    contact = fd.Jenkins(0.3, 2 * STIFFNESS)
    moved = fd.simulate(
        PLANT, contact, law, fd.BaseMotion(amplitude, omega), dt=dt, duration=duration
    )
    shaken = fd.simulate(
        PLANT,
        contact,
        law,
        fd.GroundAcceleration(time, -amplitude * omega**2 * np.cos(omega * time)),
        dt=dt,
        duration=duration,
        x0=-amplitude,
    )
    relative = moved.displacement - amplitude * np.cos(omega * moved.time)
    scale = np.max(np.abs(relative))
    # the accelerogram is the cosine interpolated linearly between steps: O((w dt)^2)
    assert np.max(np.abs(shaken.displacement - relative)) <= 1e-3 * scale
    assert np.max(np.abs(shaken.friction_force - moved.friction_force)) <= 1e-3 * np.max(
        np.abs(moved.friction_force)
    )
    assert moved.statistics.stick_events[0] > 3  # the contact really sticks and slips


def test_a_chain_feels_the_inertial_force_on_every_mass():
    chain, contacts = two_dof_chain()
    laws = [fd.laws.Passive(3.0), fd.laws.Passive(1.0)]
    amplitude, omega = 2e-3, 90.0
    dt = 2 * np.pi / omega / 400
    duration = 400 * 8 * dt
    time = np.arange(0.0, duration + dt / 2, dt)
    moved = fd.simulate(
        chain, contacts, laws, fd.BaseMotion(amplitude, omega), dt=dt, duration=duration
    )
    shaken = fd.simulate(
        chain,
        contacts,
        laws,
        fd.GroundAcceleration(time, -amplitude * omega**2 * np.cos(omega * time)),
        dt=dt,
        duration=duration,
        x0=[-amplitude, -amplitude],
    )
    relative = moved.displacement - amplitude * np.cos(omega * moved.time)[:, None]
    assert np.max(np.abs(shaken.displacement - relative)) <= 1e-3 * np.max(np.abs(relative))


def test_bad_ground_accelerations_are_refused():
    time, acceleration = record(samples=11)
    ground = fd.GroundAcceleration(time, acceleration)
    with pytest.raises(ParameterError, match="same length"):
        fd.GroundAcceleration(time, acceleration[:-1])
    with pytest.raises(ParameterError, match="strictly increasing"):
        fd.GroundAcceleration(time[::-1], acceleration)
    with pytest.raises(ParameterError, match="can not be combined"):
        fd.simulate(PLANT, None, [], [ground, fd.BaseMotion(1e-3, 10.0)], dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="at most one GroundAcceleration"):
        fd.simulate(PLANT, None, [], [ground, ground], dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="not periodic"):
        fd.steady_state(PLANT, fd.Jenkins(0.3, 1e5), fd.laws.Passive(0.0), ground)
