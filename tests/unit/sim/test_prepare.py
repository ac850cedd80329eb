"""prepare(): one problem packed once, run again from other states, same numbers as simulate."""

import numpy as np
import pytest
from conftest import PeakMemoryLaw, peak_memory_compiled, two_dof_chain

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
    # many initial states in one compiled call: each row as final_state gives it
    rng = np.random.default_rng(7)
    rows = 5
    x0s = x0[None] * (1.0 + 1e-2 * rng.standard_normal((rows, n)))
    v0s = v0[None] * (1.0 + 1e-2 * rng.standard_normal((rows, n)))
    sliders = np.repeat(start["slider_position"][None], rows, axis=0)
    laws = np.repeat(start["law_state"][None], rows, axis=0)
    batch = prepared.final_states(x0s, v0s, sliders, laws)
    for r in range(rows):
        single = prepared.final_state(x0s[r], v0s[r], sliders[r], laws[r])
        for got, expected in zip(batch, single, strict=True):
            np.testing.assert_array_equal(got[r], expected)
    assert np.ptp(batch[0], axis=0).max() > 0  # the rows are different runs
    # a result keeps its own arrays when the prepared problem runs again
    first = prepared.run(x0, v0, **start)
    kept = first.displacement.copy()
    prepared.run(x0 * 0.5, v0, **start)
    np.testing.assert_array_equal(first.displacement, kept)


@pytest.mark.parametrize(
    "law",
    [
        peak_memory_compiled(2e4, 2e-3),
        PeakMemoryLaw(2e4, 2e-3),
    ],
    ids=["compiled user law", "python law"],
)
def test_final_states_of_user_laws_equal_final_state_row_by_row(law):
    prepared = prepare(
        PLANT, fd.Jenkins(0.2, 5e4), law, fd.Harmonic(5.0, 150.0), dt=1e-3, duration=0.2
    )
    x0s = np.array([[0.0], [1e-4], [-3e-4]])
    v0s = np.array([[0.0], [0.02], [0.01]])
    sliders = np.zeros((3, 1))
    laws = np.repeat(prepared.initial_law_state[None], 3, axis=0)
    batch = prepared.final_states(x0s, v0s, sliders, laws)
    for r in range(3):
        single = prepared.final_state(x0s[r], v0s[r], sliders[r], laws[r])
        for got, expected in zip(batch, single, strict=True):
            np.testing.assert_array_equal(got[r], expected)
    assert np.unique(batch[0]).size == 3  # three different runs


def test_final_states_compiled_equals_the_plain_python_reference():
    arguments = (PLANT, fd.Jenkins(0.2, 5e4), fd.laws.PeakOptimal(), fd.Harmonic(5.0, 150.0))
    rows = (
        np.array([[1e-4], [-2e-4]]),
        np.array([[0.0], [0.03]]),
        np.array([[0.0], [-1e-4]]),
    )
    results = []
    for compiled in (True, False):
        prepared = prepare(*arguments, dt=1e-3, duration=0.05, compiled=compiled)
        laws = np.repeat(prepared.initial_law_state[None], 2, axis=0)
        results.append(prepared.final_states(*rows, laws))
    for got, expected in zip(*results, strict=True):
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-18)
    assert not np.array_equal(results[0][0], rows[0])  # the rows ran


def test_final_states_refuses_wrong_shapes_and_reports_failures():
    prepared = prepare(
        PLANT, fd.Jenkins(0.2, 5e4), fd.laws.Passive(1.0), None, dt=1e-3, duration=0.01
    )
    law_state = prepared.initial_law_state[None]
    with pytest.raises(ParameterError, match=r"slider_position \(m, 1\)"):
        prepared.final_states([[0.0]], [[0.0]], [[0.0, 0.0]], law_state)
    with pytest.raises(ParameterError, match="must be finite"):
        prepared.final_states([[0.0]], [[0.0]], [[np.nan]], law_state)
    # the second row's state overflows: that row's run is reported, samples attached
    with (
        pytest.raises(SimulationError, match="non-finite") as info,
        np.errstate(over="ignore", invalid="ignore"),
    ):
        prepared.final_states(
            [[0.0], [1e308]], [[0.0], [1e308]], [[0.0], [0.0]], np.repeat(law_state, 2, axis=0)
        )
    assert info.value.result.displacement[0] == 1e308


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


def test_with_force_samples_is_the_problem_packed_with_that_series():
    # one problem packed once, its force samples swapped: the same run as simulate with a
    # ForceSeries through those samples (packed afresh), for each of three records
    dt, steps = 1e-3, 400
    times = np.arange(steps + 1) * dt
    rng = np.random.default_rng(5)
    contact, law = fd.Jenkins(0.2, 5e4), fd.laws.Passive(2.0)
    problem = prepare(
        PLANT, contact, law, fd.ForceSeries(times, np.zeros(steps + 1)), dt=dt, duration=steps * dt
    )
    for _ in range(3):
        record = np.cumsum(rng.normal(0.0, 2.0, steps + 1))
        swapped = problem.with_force_samples(record[:, None]).run(1e-4, 0.0)
        fresh = fd.simulate(
            PLANT, contact, law, fd.ForceSeries(times, record), dt=dt, duration=steps * dt, x0=1e-4
        )
        np.testing.assert_array_equal(swapped.displacement, fresh.displacement)
        np.testing.assert_array_equal(swapped.friction_force, fresh.friction_force)
        assert np.max(np.abs(fresh.friction_force)) > 0.3  # the damper slipped (mu N = 0.4)
    # the original problem is left as it was
    still = problem.run(1e-4, 0.0)
    np.testing.assert_array_equal(
        still.displacement,
        fd.simulate(
            PLANT,
            contact,
            law,
            fd.ForceSeries(times, np.zeros(steps + 1)),
            dt=dt,
            duration=steps * dt,
            x0=1e-4,
        ).displacement,
    )
    with pytest.raises(ParameterError, match=r"shape \(401, 1\)"):
        problem.with_force_samples(np.zeros(400))
    with pytest.raises(ParameterError, match=r"shape \(401, 1\)"):
        problem.with_force_samples(np.zeros((1, 401)))  # not reshaped: rows are steps
    with pytest.raises(ParameterError, match=r"shape \(401, 1\)"):
        problem.with_force_samples("forces")
    with pytest.raises(ParameterError, match="finite"):
        problem.with_force_samples(np.full(401, np.nan))
    harmonic = prepare(PLANT, contact, law, fd.Harmonic(1.0, 100.0), dt=dt, duration=0.1)
    with pytest.raises(ParameterError, match="no force series"):
        harmonic.with_force_samples(np.zeros(101))
