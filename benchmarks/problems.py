"""The benchmark problems of the core-engine issue, shared by the benchmark scripts."""

import numpy as np

import fricdamp as fd

MASS, STIFFNESS = 1.0, (2 * np.pi) ** 2
DURATION = 100.0

PROBLEMS = {
    # mu N = 0.5 > what the force can hold near the turning points: two stops a cycle
    "stops": dict(damping=0.1, slip_force=0.5, omega=np.pi),
    # weak friction, no damping, forced at 0.8 of resonance: continuous motion, no stops
    "no-stops": dict(damping=0.0, slip_force=0.1, omega=0.8 * 2 * np.pi),
}


def fricdamp_args(name):
    """(plant, contact, law, excitation) of a benchmark problem, with mu = 1."""
    p = PROBLEMS[name]
    return (
        fd.Oscillator(MASS, STIFFNESS, p["damping"]),
        fd.Coulomb(1.0),
        fd.laws.Passive(p["slip_force"]),
        fd.Harmonic(1.0, p["omega"]),
    )
