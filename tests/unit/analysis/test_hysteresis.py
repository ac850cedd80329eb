"""Hysteresis loops: normalised case-A parallelogram and loop energy from a steady state."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError

X, KT = 1e-3, 1e4


def test_case_a_loop_is_the_optimal_parallelogram():
    result = fd.simulate(
        fd.Oscillator(1e15, 0.0, 0.0),
        fd.Jenkins(0.5, KT),
        fd.laws.PeakOptimal(),
        fd.BaseMotion(X, 2 * np.pi),
        dt=1 / 200,
        duration=4.0,
    )
    loop = fd.analysis.hysteresis_loop(result, period=1.0)
    assert loop.amplitude == pytest.approx(X, rel=1e-12)
    assert loop.energy_ratio == pytest.approx(1.0, rel=1e-9)
    # the slip force is kt U / 2: the normalised force spans [-1/2, 1/2]
    assert np.max(loop.normalised_force) == pytest.approx(0.5, rel=1e-9)
    assert np.min(loop.normalised_force) == pytest.approx(-0.5, rel=1e-9)


def test_steady_state_loop_energy_matches_its_energy_per_cycle():
    plant = fd.Oscillator(1.0, 2.5e4, 3.0)
    ss = fd.steady_state(
        plant,
        fd.Jenkins(0.2, 5e4),
        fd.laws.Passive(2.0),
        fd.Harmonic(1.0, 150.0),
        steps_per_period=4000,
    )
    loop = fd.analysis.hysteresis_loop(ss)
    assert loop.energy == pytest.approx(ss.energy_per_cycle[0], rel=1e-12)
    # a slipping parallelogram: 4 Fs (U - Fs / kt) with Fs = 0.4 N and U from the orbit
    # samples (4000 a period: the sampled extremum is low by ~1e-6)
    fs = 0.4
    assert loop.energy == pytest.approx(4 * fs * (loop.amplitude - fs / 5e4), rel=5e-6)


def test_a_plain_result_takes_its_forcing_period_or_needs_one():
    result = fd.simulate(
        fd.Oscillator(1.0, 1.0),
        fd.Coulomb(0.1),
        fd.laws.Passive(1.0),
        fd.Harmonic(1.0, 1.0),
        dt=0.1,
        duration=10.0,
    )
    # its forcing period 2 pi s is not on the 0.1 s grid
    with pytest.raises(ParameterError, match="multiple of the sample spacing"):
        fd.analysis.hysteresis_loop(result)
    free = fd.simulate(
        fd.Oscillator(1.0, 1.0),
        fd.Coulomb(0.1),
        fd.laws.Passive(1.0),
        None,
        dt=0.1,
        duration=10.0,
        x0=1.0,
    )
    with pytest.raises(
        ParameterError, match="needs period= .* unless the run's excitation is harmonic"
    ):
        fd.analysis.hysteresis_loop(free)
    # on the grid, a harmonic run takes its forcing period
    on_grid = fd.simulate(
        fd.Oscillator(1.0, 1.0),
        fd.Coulomb(0.1),
        fd.laws.Passive(1.0),
        fd.Harmonic(1.0, 2 * np.pi),
        dt=0.01,
        duration=10.0,
    )
    default, explicit = (
        fd.analysis.hysteresis_loop(on_grid),
        fd.analysis.hysteresis_loop(on_grid, period=1.0),
    )
    assert default.deformation.size == 101 and default.energy == explicit.energy
    with pytest.raises(ParameterError, match="kt"):
        _ = fd.analysis.hysteresis_loop(result, period=2.0).energy_ratio


def test_equivalent_damping_ratio_of_a_viscous_loop():
    # a linear viscous damper c on an oscillator dissipates pi c omega X^2 per cycle, so the
    # equivalent ratio of that energy is c omega / (2 k); build the loop from that energy
    loop = fd.analysis.HysteresisLoop(
        deformation=np.array([0.0, 1.0]),
        force=np.zeros(2),
        amplitude=0.01,
        energy=np.pi * 2.0 * 10.0 * 0.01**2,
        tangential_stiffness=None,
    )
    assert loop.equivalent_damping_ratio(400.0) == pytest.approx(2.0 * 10.0 / (2 * 400.0))
