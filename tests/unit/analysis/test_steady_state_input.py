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
