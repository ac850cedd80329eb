"""Regressions of engine bugs found by property testing."""

import numpy as np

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
