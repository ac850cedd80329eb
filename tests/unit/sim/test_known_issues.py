"""Reproductions of known, unfixed engine bugs (strict xfail: they must fail until fixed)."""

import pytest

import fricdamp as fd


@pytest.mark.xfail(
    strict=True,
    raises=fd.SimulationError,
    reason="two coupled Coulomb contacts loop between release and re-stick of "
    "the relative contact at the slip limit (found by hypothesis)",
)
def test_two_coulomb_chain_release_restick_loop():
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
    laws = [fd.laws.Passive(0.3023209699356973), fd.laws.Passive(2.238418811137253)]
    fd.simulate(
        chain,
        contacts,
        laws,
        fd.Harmonic(0.5013812473229808, 19.999999999999996, dof=1),
        dt=0.02,
        duration=0.3,
    )
