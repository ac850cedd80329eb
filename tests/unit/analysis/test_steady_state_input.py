"""steady_state refuses non-periodic or ambiguous excitation."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError

PLANT = fd.Oscillator(1.0, 100.0, 0.1)


def test_needs_one_harmonic_frequency():
    with pytest.raises(ParameterError, match="frequency"):
        fd.steady_state(
            PLANT,
            fd.Coulomb(0.1),
            fd.laws.Passive(1.0),
            [fd.Harmonic(1.0, 5.0), fd.Harmonic(1.0, 7.0)],
        )
    with pytest.raises(ParameterError, match="ForceSeries"):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.ForceSeries([0.0, 1.0], [0.0, 1.0])
        )
    with pytest.raises(ParameterError, match="steps_per_period"):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.Harmonic(1.0, 5.0), steps_per_period=2
        )


def test_continuation_from_a_neighbour_needs_fewer_periods():
    contact, law = fd.Jenkins(0.2, 200.0), fd.laws.Passive(2.0)
    first = fd.steady_state(PLANT, contact, law, fd.Harmonic(1.0, 9.0))
    near = fd.steady_state(
        PLANT, contact, law, fd.Harmonic(1.0, 9.05), start=first.state, warmup_periods=0
    )
    assert first.converged and near.converged
    assert near.periods_integrated <= first.periods_integrated
    assert np.isfinite(near.receptance[0])


@pytest.mark.parametrize(
    "name, value", [("max_periods", -1), ("stagnation_periods", 2.5), ("max_newton", True)]
)
def test_period_budgets_must_be_counts(name, value):
    with pytest.raises(ParameterError, match=name):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.Harmonic(1.0, 5.0), **{name: value}
        )


def test_marching_gives_up_after_the_stagnation_budget():
    # case B at resonance wanders without a periodic orbit (see test_sweep): marching stops
    # once the change has not halved for stagnation_periods periods
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    force = fd.Harmonic(1.0, 1.02 * rig.natural_frequency)
    runs = {
        budget: fd.steady_state(
            rig.plant,
            rig.contact,
            fd.laws.SmartSpring(),
            force,
            solver="marching",
            stagnation_periods=budget,
        )
        for budget in (50, 200)
    }
    assert not any(ss.converged for ss in runs.values())
    # warm-up (3), first map (1), the budget and the period that exceeds it, then the
    # window of the irregular response (20 periods by default)
    for budget, ss in runs.items():
        assert ss.orbit_periods == 20
        assert budget < ss.periods_integrated - ss.orbit_periods <= budget + 10
