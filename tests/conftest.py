"""Shared fixtures and closed forms used by the tests (independent of the engine)."""

import numpy as np
import pytest

import fricdamp as fd


def linear_receptance(mass, stiffness, damping, omega):
    """Closed-form receptance X/F of a linear 1-DOF oscillator, m/N."""
    return 1.0 / (stiffness - mass * omega**2 + 1j * damping * omega)


def den_hartog_amplitude(force_amplitude, friction_force, stiffness, frequency_ratio):
    """Den Hartog (1931) steady amplitude of the undamped Coulomb oscillator, continuous motion.

    X k / F0 = sqrt(1/(1 - r^2)^2 - (Ff/F0 * U)^2), U = sin(pi/r) / (r (1 + cos(pi/r))).
    """
    r = frequency_ratio
    u = np.sin(np.pi / r) / (r * (1.0 + np.cos(np.pi / r)))
    return (
        force_amplitude
        / stiffness
        * np.sqrt(1.0 / (1.0 - r * r) ** 2 - (friction_force / force_amplitude * u) ** 2)
    )


@pytest.fixture
def oscillator():
    """Unit-mass oscillator with a 1 Hz natural frequency and light damping."""
    return fd.Oscillator(mass=1.0, stiffness=(2 * np.pi) ** 2, damping=0.1)


def two_dof_chain():
    """A grounded mass with a second mass hung on it (N/m, kg, N s/m), and its two
    contacts: a Jenkins element to ground on dof 0, a Coulomb slider between the masses."""
    chain = fd.Chain(
        masses=[1.0, 0.5],
        coupling_stiffness=[4e3],
        coupling_damping=[0.5],
        ground_stiffness=[1e4, 0.0],
        ground_damping=[0.2, 0.0],
    )
    return chain, [fd.Jenkins(0.2, 2e3, dof=0), fd.Coulomb(0.4, dof=1, other_dof=0)]


def peak_memory(parameters, state, observation):
    """A compiled user law with memory: N = gain |last extremum of the deformation|; with
    a second parameter > 0, switched off (N = 0) while the deformation moves towards zero
    (u du/dt <= 0), as case B.

    One function object for every test: the engine compiles a kernel variant per user
    function (about half a minute), so tests share this one.
    """
    if observation[2] * state[1] <= 0.0:
        state[0] = observation[1]
    state[1] = observation[2]
    if parameters.shape[0] > 1 and parameters[1] > 0.0 and observation[1] * observation[2] <= 0.0:
        return 0.0
    return parameters[0] * abs(state[0])


class PeakMemoryLaw(fd.laws.Law):
    """peak_memory as a plain-Python law (gain, sample period s, switched or not)."""

    def __init__(self, gain: float, sample_period: float, switched: bool = False) -> None:
        self.gain, self.sample_period, self.switched = gain, sample_period, switched

    def initial_state(self):
        return np.array([0.0, 0.0])  # last extremum, previous rate

    def step(self, observation, state):
        peak, previous = state
        if observation.deformation_rate * previous <= 0.0:
            peak = observation.deformation
        state = np.array([peak, observation.deformation_rate])
        if self.switched and observation.deformation * observation.deformation_rate <= 0.0:
            return 0.0, state
        return self.gain * abs(peak), state


def peak_memory_compiled(gain: float, sample_period: float, switched: bool = False):
    """peak_memory as a CompiledLaw."""
    parameters = [gain, 1.0 if switched else 0.0]
    return fd.laws.CompiledLaw(peak_memory, parameters, [0.0, 0.0], sample_period=sample_period)


def run_from_steady_state(
    ss, plant, contact, law, excitation, *, steps, periods, shift=0.0, every_step=False
):
    """simulate from a steady state's returned state (x, v, sliders, whole law state), x0
    moved by ``shift`` times its amplitude, for ``periods`` forcing periods at ``steps``
    steps a period, saving the period ends (every step with every_step)."""
    x0, v0, slider, law_state = ss.state["state"]
    period = 2 * np.pi / ss.omega
    return fd.simulate(
        plant,
        contact,
        law,
        excitation,
        dt=period / steps,
        duration=periods * period,
        save_every=1 if every_step else steps,
        x0=x0 + shift * ss.amplitude[0],
        v0=v0,
        slider_position=slider,
        law_state=law_state,
    )


def peer_record(path, values, dt=0.01, units="G", count_line=None):
    """A PEER NGA record laid out as the database writes it (5 samples a line, E15.7)."""
    lines = [
        "PEER NGA STRONG MOTION DATABASE RECORD (SYNTHESISED for a test)",
        "TEST EVENT 1/1/2000, TEST STATION, 090",
        f"ACCELERATION TIME SERIES IN UNITS OF {units}",
        count_line or f"NPTS=  {len(values)}, DT=   {dt:.4f} SEC",
    ]
    for start in range(0, len(values), 5):
        lines.append("".join(f"{v:15.7E}" for v in values[start : start + 5]))
    path.write_text("\n".join(lines) + "\n")
    return path


def jenkins_describing_function(amplitude, kt, limit):
    """Griffin's (1980) equivalent stiffness + i damping (N/m) of a Jenkins element (kt N/m,
    slip limit N) under the deformation u = U cos(theta), U = amplitude (m)."""
    slip = limit / kt
    if amplitude <= slip:
        return kt + 0j
    beta = np.arccos(1.0 - 2.0 * slip / amplitude)
    real = kt / np.pi * (beta - np.sin(2.0 * beta) / 2.0)
    imaginary = 4.0 * limit / (np.pi * amplitude) * (1.0 - slip / amplitude)
    return real + 1j * imaginary
