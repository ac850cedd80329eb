"""prepare(): one problem packed once, run again from other states, same numbers as simulate."""

import numpy as np
import pytest
from conftest import two_dof_chain

import fricdamp as fd
from fricdamp.errors import ParameterError, SimulationError
from fricdamp.sim import prepare

PLANT = fd.Oscillator(1.0, 2.5e4, 3.0)
CHAIN, CHAIN_CONTACTS = two_dof_chain()


@pytest.mark.parametrize(
    "plant, contact, law",
    [
        (PLANT, fd.Jenkins(0.2, 5e4), fd.laws.PeakOptimal()),
        (PLANT, fd.Coulomb(0.3), fd.laws.Passive(2.0)),
        (CHAIN, CHAIN_CONTACTS, fd.laws.Passive(1.0)),
    ],
)
def test_final_state_and_run_repeat_simulate_bit_for_bit(plant, contact, law):
    omega = 150.0
    period = 2 * np.pi / omega
    force = fd.Harmonic(1.0, omega)
    n = plant.n_dof
    warm = fd.simulate(plant, contact, law, force, dt=period / 64, duration=7 * period)
    state = warm.final_state
    x0, v0 = state["y"][:n], state["y"][n : 2 * n]
    start = dict(slider_position=state["slider_position"], law_state=state["law_state"])
    reference = fd.simulate(
        plant, contact, law, force, dt=period / 64, duration=period, x0=x0, v0=v0, **start
    )
    prepared = prepare(plant, contact, law, force, dt=period / 64, duration=period)
    for _ in range(2):  # a prepared problem runs again with the same result
        again = prepared.run(x0, v0, **start)
        np.testing.assert_array_equal(again.displacement, reference.displacement)
        np.testing.assert_array_equal(again.friction_force, reference.friction_force)
        x, v, slider, law_state = prepared.final_state(
            x0, v0, start["slider_position"], start["law_state"]
        )
        np.testing.assert_array_equal(x, reference.final_state["y"][:n])
        np.testing.assert_array_equal(v, reference.final_state["y"][n : 2 * n])
        np.testing.assert_array_equal(slider, reference.final_state["slider_position"])
        np.testing.assert_array_equal(law_state, reference.final_state["law_state"])
    # a result keeps its own arrays when the prepared problem runs again
    first = prepared.run(x0, v0, **start)
    kept = first.displacement.copy()
    prepared.run(x0 * 0.5, v0, **start)
    np.testing.assert_array_equal(first.displacement, kept)


def test_final_state_refuses_wrong_shapes_and_reports_failures():
    prepared = prepare(
        PLANT,
        fd.Jenkins(0.2, 5e4),
        fd.laws.PeakOptimal(),
        fd.Harmonic(1.0, 150.0),
        dt=1e-3,
        duration=0.1,
    )
    law_state = prepared.initial_law_state
    with pytest.raises(ParameterError, match="law_state of shape"):
        prepared.final_state([0.0], [0.0], [0.0], law_state[:, :2])
    with pytest.raises(ParameterError, match="x0, v0 of shape"):
        prepared.final_state([0.0, 0.0], [0.0], [0.0], law_state)

    class LateNegative(fd.laws.Law):
        def step(self, observation, state):
            return -1.0 if observation.time > 0.05 else 1.0, state

    bad = prepare(
        PLANT, fd.Coulomb(0.3), LateNegative(), fd.Harmonic(1.0, 150.0), dt=1e-3, duration=0.1
    )
    with pytest.raises(SimulationError, match="returned -1.0") as info:
        bad.final_state([0.0], [0.0], [0.0], bad.initial_law_state)
    # the samples up to the failure come with the error, as from simulate
    assert info.value.result.time[-1] == pytest.approx(0.05, abs=1.5e-3)
