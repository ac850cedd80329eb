"""Python laws, compiled user laws and built-in laws drive the same engine identically."""

import numpy as np
import pytest
from conftest import PeakMemoryLaw, peak_memory_compiled

import fricdamp as fd
from fricdamp.errors import ParameterError
from fricdamp.sim import prepare

PLANT = fd.Oscillator(1.0, 100.0, 0.2)
CONTACT = fd.Jenkins(0.3, 500.0)
EXCITATION = fd.Harmonic(2.0, 9.0)
GAIN, SAMPLE_PERIOD = 20.0, 0.002  # of the peak-memory law (conftest)


def _run(law, **kwargs):
    return fd.simulate(PLANT, CONTACT, law, EXCITATION, dt=0.001, duration=2.0, **kwargs)


def test_python_and_compiled_user_laws_agree():
    python = _run(PeakMemoryLaw(GAIN, SAMPLE_PERIOD))
    compiled = _run(peak_memory_compiled(GAIN, SAMPLE_PERIOD))
    np.testing.assert_array_equal(python.normal_force, compiled.normal_force)
    np.testing.assert_allclose(python.displacement, compiled.displacement, rtol=0, atol=1e-15)
    # the law has memory and acts: the normal force follows the peaks and is held for 2 steps
    assert np.unique(python.normal_force).size > 5
    assert np.all(python.normal_force[1::2] == python.normal_force[0::2][: python.time.size // 2])


def test_compiled_user_law_reference_path_agrees():
    law = peak_memory_compiled(GAIN, SAMPLE_PERIOD)
    compiled = fd.simulate(PLANT, CONTACT, law, EXCITATION, dt=0.001, duration=0.3)
    reference = fd.simulate(PLANT, CONTACT, law, EXCITATION, dt=0.001, duration=0.3, compiled=False)
    np.testing.assert_allclose(compiled.displacement, reference.displacement, rtol=0, atol=1e-15)


def test_passive_law_equals_a_python_constant_law():
    class Constant(fd.laws.Law):
        def step(self, observation, state):
            return 3.0, state

    class StatelessNone(fd.laws.Law):
        def step(self, observation, state):
            return 3.0, None  # a law without state may hand back anything

    a = _run(fd.laws.Passive(3.0))
    b = _run(Constant())
    np.testing.assert_array_equal(a.displacement, b.displacement)
    np.testing.assert_array_equal(a.displacement, _run(StatelessNone()).displacement)


def test_normal_force_drop_releases_a_jenkins_spring_at_once():
    class Drop(fd.laws.Law):
        def step(self, observation, state):
            return (10.0 if observation.time < 0.5 else 0.5), state

    # static equilibrium: k x = 5 N balanced by the stuck spring kt (x - s) = -5 N
    result = fd.simulate(
        fd.Oscillator(1.0, 1000.0, 0.0),
        fd.Jenkins(1.0, 1000.0),
        Drop(),
        None,
        dt=0.01,
        duration=1.0,
        x0=0.005,
        slider_position=0.01,
    )
    before = result.time < 0.5 - 1e-12
    assert np.all(result.sticking[before])
    np.testing.assert_allclose(result.displacement[before], 0.005, rtol=1e-12)
    np.testing.assert_allclose(result.friction_force[before], -5.0, rtol=1e-12)
    # at t = 0.5 the slip limit falls to 0.5 N: the slider jumps and the energy
    # (5^2 - 0.5^2) / (2 kt) is dissipated at that instant
    index = int(round(0.5 / 0.01))
    # samples show the state after the law acted, so the jump is in sample `index`
    jump = result.friction_dissipation[index] - result.friction_dissipation[index - 1]
    assert jump == pytest.approx((25.0 - 0.25) / 2000.0, rel=1e-9)
    assert np.all(np.abs(result.friction_force[index:]) <= 0.5 + 1e-12)


def test_a_python_laws_state_is_carried_from_run_to_run():
    # continuing from a final state equals one long run, the law's peak memory included
    # (the exosystem restarts at t = 0: a forcing whose period divides 1 s keeps its phase)
    excitation = fd.Harmonic(2.0, 2 * np.pi * 4.0)
    law = PeakMemoryLaw(GAIN, SAMPLE_PERIOD)
    whole = fd.simulate(PLANT, CONTACT, law, excitation, dt=0.001, duration=2.0)
    first = fd.simulate(PLANT, CONTACT, law, excitation, dt=0.001, duration=1.0)
    assert first.final_state["law_state"][0, 0] != 0.0  # the memory is in the final state
    second = fd.simulate(
        PLANT, CONTACT, law, excitation, dt=0.001, duration=1.0, initial_state=first.final_state
    )
    np.testing.assert_allclose(second.normal_force, whole.normal_force[1000:], rtol=1e-12)
    scale = np.ptp(whole.displacement)
    np.testing.assert_allclose(
        second.displacement, whole.displacement[1000:], rtol=0, atol=1e-12 * scale
    )


def test_a_python_law_with_a_state_that_is_no_float_array_is_refused():
    class Words(fd.laws.Law):
        def initial_state(self):
            return {"peak": 0.0}

        def step(self, observation, state):
            return 1.0, state

    class Growing(PeakMemoryLaw):
        def step(self, observation, state):
            return 1.0, np.append(state, 0.0)

    with pytest.raises(fd.errors.ParameterError, match="array of floats"):
        _run(Words())
    with pytest.raises(fd.errors.ParameterError, match="returned a state of 3 values"):
        _run(Growing(GAIN, SAMPLE_PERIOD))


class _TablePlayer(fd.laws.Law):
    """The table of a Schedule played by a plain-Python law (the engine calls back)."""

    def __init__(self, values, sample_period):
        self.values, self.sample_period = np.asarray(values, dtype=float), sample_period

    def initial_state(self):
        return np.zeros(1)

    def step(self, observation, state):
        index = min(int(state[0]), self.values.size - 1)
        return float(self.values[index]), state + 1.0


def test_a_schedule_plays_its_table_as_a_python_law_would_and_holds_the_last_value():
    plant, contact = fd.Oscillator(1.0, 2.5e4, 3.0), fd.Jenkins(0.2, 5e4)
    values = np.array([0.0, 4.0, 1.0, 6.0, 0.5, 2.5])
    force = fd.Harmonic(3.0, 140.0)
    options = {"dt": 1e-4, "duration": 0.2, "x0": 2e-4}  # the table ends at 0.06 s
    played = fd.simulate(
        plant, contact, fd.laws.Schedule(values, sample_period=0.01), force, **options
    )
    reference = fd.simulate(plant, contact, _TablePlayer(values, 0.01), force, **options)
    np.testing.assert_array_equal(played.normal_force, reference.normal_force)
    np.testing.assert_array_equal(played.displacement, reference.displacement)
    interpreted = fd.simulate(
        plant,
        contact,
        fd.laws.Schedule(values, sample_period=0.01),
        force,
        compiled=False,
        **options,
    )
    np.testing.assert_array_equal(interpreted.displacement, played.displacement)
    # one sample at a time outside a simulation: the table, then its last value held
    law, seen = fd.laws.Schedule(values, sample_period=0.01), []
    state = law.initial_state()
    for _ in range(values.size + 2):
        value, state = law.step(fd.laws.Observation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), state)
        seen.append(value)
    np.testing.assert_array_equal(seen, np.r_[values, values[-1], values[-1]])
    # values[k] from t = k T on, the last held
    for k, t in enumerate([0.005, 0.015, 0.025, 0.035, 0.045, 0.055, 0.15]):
        index = int(round(t / 1e-4))
        assert played.normal_force[index] == values[min(k, values.size - 1)]
    # continued from its final state it goes on through the table: two halves, one run
    law = fd.laws.Schedule(values, sample_period=0.01)
    first = fd.simulate(plant, contact, law, force, dt=1e-4, duration=0.03, x0=2e-4)
    state = first.final_state
    assert state["law_state"][0, 0] == 3.0
    second = prepare(
        plant, contact, law, fd.Harmonic(3.0, 140.0, phase=140.0 * 0.03), dt=1e-4, duration=0.03
    ).run(initial_state=state)
    np.testing.assert_array_equal(second.normal_force[[50, 150, 250]], values[3:6])
    # a prepared problem replays another table of the same length through law_state
    prepared = prepare(plant, contact, law, force, dt=1e-4, duration=0.2)
    other = values[::-1].copy()
    replayed = prepared.run(2e-4, 0.0, law_state=[np.r_[0.0, other]])
    again = fd.simulate(
        plant, contact, fd.laws.Schedule(other, sample_period=0.01), force, **options
    )
    np.testing.assert_array_equal(replayed.displacement, again.displacement)


@pytest.mark.parametrize("values", [[], [1.0, -0.1], [np.nan], "forces"])
def test_a_schedule_refuses_a_table_that_is_not_normal_forces(values):
    with pytest.raises(ParameterError, match="values"):
        fd.laws.Schedule(values, sample_period=0.01)
