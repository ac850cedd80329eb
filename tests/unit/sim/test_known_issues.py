"""Regressions of engine bugs found by property testing."""

import numpy as np
import pytest

import fricdamp as fd


def test_two_coulomb_chain_release_at_the_limit_does_not_loop():
    # two coupled Coulomb contacts: the relative contact is released exactly at its slip limit
    # with zero relative acceleration; a rounding-level negative relative rate used to count
    # as an immediate stop, so it was stuck and released again forever (STATUS_ZENO)
    chain = fd.Chain(
        [1.598546078827739, 0.41566829718507237],
        coupling_stiffness=[1.0],
        coupling_damping=[0.3023209699356973],
        ground_stiffness=[104.35068770266076, 17.770136572818775],
        ground_damping=[0.41566829718507237, 0.0],
    )
    contacts = [
        fd.Coulomb(0.9633837939610465, dof=0),
        fd.Coulomb(0.19601250224231043, dof=1, other_dof=0),
    ]
    normals = [0.3023209699356973, 2.238418811137253]
    result = fd.simulate(
        chain,
        contacts,
        [fd.laws.Passive(n) for n in normals],
        fd.Harmonic(0.5013812473229808, 19.999999999999996, dof=1),
        dt=0.02,
        duration=3.0,
    )
    assert result.statistics.max_mode_changes_per_step < 10
    limits = np.array([c.friction_coefficient * n for c, n in zip(contacts, normals, strict=True)])
    assert np.all(np.abs(result.friction_force) <= limits * (1 + 1e-9))
    scale = result.input_work.max() + result.stored_energy.max()
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-9 * scale


def test_jenkins_at_its_limit_with_a_reversing_rate_does_not_chatter():
    # found by Newton trial states of a sweep: a stuck Jenkins element exactly at its slip
    # limit, its rate pointing inwards but reversed within ~1e-10 s by a huge spring force.
    # The inward motion was below what rounding of the large state can show, so the stuck
    # contact was released at once, saw a wrong-signed slip rate, stuck again, ... forever
    # (STATUS_ZENO at t = 0). The release is now located where the force returns through
    # the limit.
    plant = fd.Oscillator(1.0, 2.5e4, 3.1622776601683795)
    omega = 0.95 * np.sqrt(2.5e4)
    for compiled in (True, False):
        result = fd.simulate(
            plant,
            fd.Jenkins(0.2, 5e4),
            fd.laws.Passive(5.0),
            fd.Harmonic(1.0, omega),
            dt=2 * np.pi / omega / 100,
            duration=2 * np.pi / omega,
            x0=1845.05062869,
            v0=2.2424149e-3,
            slider_position=1845.05064869,  # spring force -1 N = -mu N
            compiled=compiled,
        )
        assert result.status == "ok"
        assert result.statistics.max_mode_changes_per_step <= 4
        assert np.all(np.abs(result.friction_force) <= 1.0 * (1 + 1e-9))


@pytest.mark.xfail(strict=True, reason="open: a slip limit below rounding, see the docstring")
# the record as the property test drew it (every 0.05 s, off the 0.02 s grid: it warns)
@pytest.mark.filterwarnings("ignore::fricdamp.errors.FricdampWarning")
def test_a_jenkins_with_a_slip_limit_below_rounding_starting_from_rest():
    """Open (found by the matrix-plant property test, session 12): a Jenkins element whose
    slip limit (1e-30 N here) lies below the rounding of its stuck force, between dofs that
    the mass matrix couples to a forced dof, starting from rest under a ground acceleration:
    stick, slip and stop alternate at t = 0 and the accumulation guard cannot resolve them
    (STATUS_ZENO). Limits of 1e-12 N and up run, as does the same problem with a diagonal
    mass matrix; the property tests draw normal forces of 0 or at least 1e-9 N."""
    mass = np.array([[1.0, 0.0, 0.0], [0.0, 1.00048828, -0.0078125], [0.0, -0.0078125, 1.125]])
    plant = fd.Structure(mass, np.diag([5.4, 5.4, 113.4]), ground_influence=[0.0, 0.0, 1.0])
    time = np.linspace(0.0, 3.0, 61)
    acceleration = np.zeros(61)
    acceleration[1] = 11.0
    fd.simulate(
        plant,
        fd.Jenkins(1.0, 10.0, dof=0, other_dof=2),
        fd.laws.Passive(1e-30),
        [fd.Harmonic(1.0, 1.0, dof=1), fd.GroundAcceleration(time, acceleration)],
        dt=0.02,
        duration=3.0,
    )
