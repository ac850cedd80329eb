"""Jenkins loop energy under prescribed motion and the exact energy balance."""

import numpy as np
import pytest

import fricdamp as fd

AMPLITUDE, KT = 1e-3, 1e4


def _prescribed_loop_energy(slip_force, steps_per_period=50, cycles=4):
    """Energy per cycle of a Jenkins element driven by u = -X cos(t) (base motion, rigid mass).

    The structure is a 1e15 kg mass on nothing, so it does not move (to ~1e-15 m) and the
    element's deformation is prescribed by the support motion.
    """
    plant = fd.Oscillator(1e15, 0.0, 0.0)
    period = 1.0
    result = fd.simulate(
        plant,
        fd.Jenkins(1.0, KT),
        fd.laws.Passive(slip_force),
        fd.BaseMotion(AMPLITUDE, 2 * np.pi / period),
        dt=period / steps_per_period,
        duration=cycles * period,
    )
    dissipation = result.friction_dissipation
    return dissipation[-1] - dissipation[-1 - steps_per_period]


@pytest.mark.parametrize("ratio", [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99])
def test_energy_per_cycle_is_the_parallelogram_area(ratio):
    slip_force = ratio * KT * AMPLITUDE
    expected = 4 * slip_force * (AMPLITUDE - slip_force / KT)
    assert _prescribed_loop_energy(slip_force) == pytest.approx(expected, rel=1e-9)


def test_energy_per_cycle_is_maximal_at_half_the_stuck_force():
    ratios = np.linspace(0.3, 0.7, 9)
    energies = [_prescribed_loop_energy(r * KT * AMPLITUDE) for r in ratios]
    assert int(np.argmax(energies)) == 4
    assert energies[4] == pytest.approx(KT * AMPLITUDE**2, rel=1e-9)


def test_a_stuck_element_dissipates_nothing():
    assert abs(_prescribed_loop_energy(1.01 * KT * AMPLITUDE)) < 1e-18


CASES = {
    "coulomb-harmonic": (
        fd.Oscillator(1.0, (2 * np.pi) ** 2, 0.1),
        fd.Coulomb(0.5),
        fd.Harmonic(1.0, np.pi),
    ),
    "jenkins-harmonic": (
        fd.Oscillator(1.0, 100.0, 0.3),
        fd.Jenkins(0.3, 200.0),
        fd.Harmonic(2.0, 9.0),
    ),
    "jenkins-base": (
        fd.Oscillator(1.0, 100.0, 0.3),
        fd.Jenkins(0.3, 200.0),
        fd.BaseMotion(0.02, 11.0),
    ),
    "chain-mixed": (
        fd.Chain([1.0, 0.5], [50.0], [0.1], [100.0, 0.0], [0.2, 0.0]),
        [fd.Coulomb(0.3, dof=0), fd.Coulomb(0.2, dof=1, other_dof=0), fd.Jenkins(0.5, 1e3, dof=1)],
        [fd.BaseMotion(0.05, 8.0), fd.Harmonic(0.5, 12.0, dof=1)],
    ),
    "series": (
        fd.Oscillator(1.0, 100.0, 0.3),
        fd.Coulomb(0.3),
        fd.ForceSeries(np.linspace(0, 5, 51), np.sin(np.linspace(0, 5, 51)) * 3),
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_energy_balance_closes_to_rounding(name):
    plant, contact, excitation = CASES[name]
    result = fd.simulate(plant, contact, fd.laws.Passive(1.0), excitation, dt=0.01, duration=5.0)
    scale = result.input_work.max() + result.stored_energy.max()
    assert scale > 0.0
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-9 * scale
    assert np.all(np.diff(result.viscous_dissipation) >= -1e-15 * scale)


def test_energy_balance_of_lu2006_with_force_excitation():
    plant, contact, excitation = CASES["jenkins-harmonic"]
    result = fd.simulate(
        plant, contact, fd.laws.Passive(1.0), excitation, dt=0.001, duration=3.0, method="lu2006"
    )
    scale = result.input_work.max() + result.stored_energy.max()
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-9 * scale
