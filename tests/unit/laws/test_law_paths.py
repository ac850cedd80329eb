"""Python laws, compiled user laws and built-in laws drive the same engine identically."""

import numpy as np
import pytest
from conftest import PeakMemoryLaw, peak_memory_compiled

import fricdamp as fd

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
