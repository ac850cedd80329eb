"""steady_state of a plain-Python law and of the same law compiled: the same steps.

The compiled law marches in one compiled loop (kernel.march) and differentiates in one
compiled call (final_states); the Python law goes period by period through Python."""

import numpy as np
import pytest
from conftest import PeakMemoryLaw, peak_memory_compiled

import fricdamp as fd

STIFFNESS = 2.5e4
WN = np.sqrt(STIFFNESS)
PLANT = fd.Oscillator(1.0, STIFFNESS, 2 * 0.01 * np.sqrt(STIFFNESS))
CONTACT = fd.Jenkins(0.2, 5e4)
GAIN = 5e4 / 0.4  # kt / (2 mu): case A's optimum


@pytest.mark.parametrize(
    "ratio, switched, outcome",
    # the switched law (off while u du/dt <= 0, as case B) has a three-period orbit at
    # 1.45 omega_n: simulate's period ends over 2000 periods change by 3 % of the amplitude
    # from one period to the next and return to 1e-12 after three
    [(1.0, False, "orbit"), (1.45, True, "subharmonic"), (0.6, False, "stagnation")],
)
def test_compiled_marching_takes_the_python_loops_steps(ratio, switched, outcome):
    omega = ratio * WN
    sample_period = 2 * np.pi / omega / 100
    results = [
        fd.steady_state(
            PLANT,
            CONTACT,
            law,
            fd.Harmonic(1.0, omega),
            solver="marching",
            stagnation_periods=60,
        )
        for law in (
            PeakMemoryLaw(GAIN, sample_period, switched),
            peak_memory_compiled(GAIN, sample_period, switched),
        )
    ]
    python, compiled = results
    assert {
        "orbit": python.converged and python.order == 1,
        "subharmonic": python.converged and python.order == 3,
        "stagnation": not python.converged and python.periods_integrated < 2000,
    }[outcome]
    assert compiled.periods_integrated == python.periods_integrated
    assert compiled.order == python.order and compiled.residual == python.residual
    np.testing.assert_array_equal(compiled.orbit.displacement, python.orbit.displacement)
    np.testing.assert_array_equal(compiled.state["state"][3], python.state["state"][3])


def test_shooting_a_plain_python_law_gives_the_compiled_laws_orbit():
    # its memory is part of z: Newton perturbs it, the monodromy differentiates it
    omega = 1.0 * WN
    sample_period = 2 * np.pi / omega / 100
    python, compiled = (
        fd.steady_state(PLANT, CONTACT, law, fd.Harmonic(1.0, omega))
        for law in (
            PeakMemoryLaw(GAIN, sample_period),
            peak_memory_compiled(GAIN, sample_period),
        )
    )
    assert python.converged and python.solver == "shooting"
    assert python.floquet_multiplier < 1.0
    assert compiled.periods_integrated == python.periods_integrated
    assert compiled.floquet_multiplier == python.floquet_multiplier
    np.testing.assert_array_equal(compiled.orbit.displacement, python.orbit.displacement)


def test_a_sweep_of_a_plain_python_law_takes_the_compiled_laws_steps():
    # continuation: Newton starts from the neighbour's Broyden-updated monodromy, takes
    # finite differences at the predicted orbit where the estimate needs a check, marches
    # where Newton fails; every point the same in both (the laws sampled every step)
    omegas = np.linspace(0.95, 1.4, 8) * WN
    python, compiled = (
        fd.frequency_sweep(PLANT, CONTACT, law, omegas, force_amplitude=1.0, jobs=1, progress=False)
        for law in (PeakMemoryLaw(GAIN, None), peak_memory_compiled(GAIN, None))
    )
    assert python.converged.sum() >= 6
    for name in ("periods_integrated", "order", "converged", "amplitude", "receptance"):
        np.testing.assert_array_equal(getattr(compiled, name), getattr(python, name))
    np.testing.assert_array_equal(compiled.floquet_multiplier, python.floquet_multiplier)


@pytest.mark.parametrize("ratio", [1.301, 1.306])
def test_subharmonic_shooting_takes_the_same_steps_for_python_and_compiled_laws(ratio):
    # the one-period orbit at 1.3 omega_n handed on as if it were a four-period branch
    # (until session 16 marching itself reported it so: its transient came back after
    # four periods within the tolerance while it still shrank): shooting on the
    # four-period map, then checked (and if need be solved) on the one-period map, ends on
    # the one-period orbit, by the same steps
    results = []
    for make in (PeakMemoryLaw, peak_memory_compiled):
        omega = 1.3 * WN
        marched = fd.steady_state(
            PLANT,
            CONTACT,
            make(GAIN, 2 * np.pi / omega / 100),
            fd.Harmonic(1.0, omega),
            solver="marching",
            stagnation_periods=60,
        )
        assert marched.converged and marched.order == 1
        start = dict(marched.state, order=4, previous=dict(marched.state, order=4))
        omega = ratio * WN
        law = make(GAIN, 2 * np.pi / omega / 100)
        results.append(fd.steady_state(PLANT, CONTACT, law, fd.Harmonic(1.0, omega), start=start))
    python, compiled = results
    assert python.solver == "shooting" and python.converged and python.order == 1
    assert python.floquet_multiplier < 1.0
    assert compiled.periods_integrated == python.periods_integrated
    assert compiled.order == python.order and compiled.residual == python.residual
    assert compiled.floquet_multiplier == pytest.approx(python.floquet_multiplier, rel=1e-12)
    np.testing.assert_array_equal(compiled.orbit.displacement, python.orbit.displacement)
