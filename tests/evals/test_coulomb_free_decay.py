"""Free decay of the Coulomb oscillator: linear amplitude loss, exact stop time and position."""

import numpy as np
import pytest

import fricdamp as fd

MASS, STIFFNESS, SLIP_FORCE = 2.0, 50.0, 5.0  # F/k = 0.1 m
WN = np.sqrt(STIFFNESS / MASS)


@pytest.mark.parametrize("steps_per_period", [7.3, 50.0])
def test_peaks_fall_by_two_f_over_k_and_the_mass_stops_exactly(steps_per_period):
    x0 = 1.05  # turning points 1.05 - 0.2 n (alternating sign); |x_5| = 0.05 <= F/k: stop
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    period = 2 * np.pi / WN
    dt = period / steps_per_period
    n_steps = int(np.ceil(4 * period / dt))
    result = fd.simulate(
        plant,
        fd.Coulomb(0.5),
        fd.laws.Passive(SLIP_FORCE / 0.5),
        None,
        dt=dt,
        duration=n_steps * dt,
        x0=x0,
    )
    stop_time = 5 * np.pi / WN
    rest = -(x0 - 5 * 2 * SLIP_FORCE / STIFFNESS)
    # stop time exact: total stuck time = duration - stop time
    stuck_time = result.statistics.stuck_fraction[0] * result.time[-1]
    assert stuck_time == pytest.approx(result.time[-1] - stop_time, abs=1e-12)
    assert result.statistics.stick_events[0] == 1
    after = result.time > stop_time + 1e-9
    assert np.all(result.sticking[after])
    assert np.all(result.velocity[after] == 0.0)
    np.testing.assert_allclose(result.displacement[after], rest, rtol=0, atol=1e-12)
    assert abs(rest) <= SLIP_FORCE / STIFFNESS


def test_half_cycle_turning_points_match_closed_form():
    x0 = 1.05
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    half = np.pi / WN
    # sample exactly at the turning points t = n pi / wn, using a step that divides them
    result = fd.simulate(
        plant, fd.Coulomb(0.5), fd.laws.Passive(10.0), None, dt=half / 3, duration=4 * half, x0=x0
    )
    turning = result.displacement[::3]
    expected = [(-1) ** n * (x0 - 2 * n * SLIP_FORCE / STIFFNESS) for n in range(5)]
    np.testing.assert_allclose(turning, expected, rtol=0, atol=1e-12)


def test_static_friction_keeps_a_mass_that_kinetic_friction_would_not():
    # k x0 = 7.5 N: above the kinetic 5 N but below the static 8 N: never moves
    plant = fd.Oscillator(MASS, STIFFNESS, 0.0)
    contact = fd.Coulomb(0.5, static_friction_coefficient=0.8)
    result = fd.simulate(
        plant, contact, fd.laws.Passive(10.0), None, dt=0.01, duration=1.0, x0=0.15
    )
    assert np.all(result.sticking) and np.all(result.displacement == 0.15)


def test_stiff_chain_is_step_independent():
    # a stiff coupling (internal mode 141 rad/s) and coarse steps: the exact method sub-steps
    # automatically so no stick-slip event inside a step is missed
    plant = fd.Chain(
        [1.0, 1.0], coupling_stiffness=[1e4], coupling_damping=[0.5], ground_stiffness=[10.0, 10.0]
    )
    contacts = [fd.Coulomb(1.0, dof=0), fd.Coulomb(1.0, dof=1)]
    runs = [
        fd.simulate(
            plant,
            contacts,
            fd.laws.Passive(1.0),
            fd.Harmonic(15.0, 3.0),
            dt=dt,
            duration=10.0,
            x0=[0.5, -0.3],
            save_at=np.arange(0.0, 10.01, 0.5),
        )
        for dt in (0.5, 0.05, 0.005)
    ]
    scale = np.abs(runs[-1].displacement).max()
    for run in runs[:-1]:
        np.testing.assert_allclose(
            run.displacement, runs[-1].displacement, rtol=0, atol=1e-9 * scale
        )
        assert run.statistics.mode_changes == runs[-1].statistics.mode_changes
