"""Transmissibility fits: a base-motion sweep of a known frame recovered, refusals."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError


def test_a_transmissibility_fit_recovers_the_frame_from_a_base_sweep():
    # a fricdamp base-motion sweep of the free brace (the linear frame), with 1 % noise
    mass, stiffness, zeta = 1000.0, 1.579e5, 0.02
    plant = fd.Oscillator.from_damping_ratio(mass, stiffness, zeta)
    wn = np.sqrt(stiffness / mass)
    omegas = np.linspace(0.5, 2.0, 60) * wn
    sweep = fd.frequency_sweep(
        plant,
        fd.Jenkins(0.3, 2 * stiffness),
        fd.laws.Passive(0.0),
        omegas,
        base_amplitude=5e-3,
        jobs=1,
        progress=False,
    )
    noise = 1 + 0.01 * np.random.default_rng(4).normal(size=omegas.size)
    fit = fd.identify.transmissibility(omegas, sweep.transmissibility * noise, mass=mass)
    assert fit.natural_frequency == pytest.approx(wn, rel=2e-3)
    assert fit.damping_ratio == pytest.approx(zeta, rel=0.05)
    assert fit.stiffness == pytest.approx(stiffness, rel=4e-3)
    assert fit.damping == pytest.approx(plant.damping, rel=0.05)
    assert 0.005 < fit.rms_relative_error < 0.02  # the noise
    # noise-free: exact
    exact = fd.identify.transmissibility(omegas, sweep.transmissibility)
    assert exact.natural_frequency == pytest.approx(wn, rel=1e-8)
    assert exact.damping_ratio == pytest.approx(zeta, rel=1e-7)
    assert exact.stiffness is None and exact.damping is None
    np.testing.assert_allclose(exact.model(omegas), sweep.transmissibility, rtol=1e-7)


def test_bad_transmissibility_data_are_refused():
    omegas = np.linspace(1.0, 3.0, 10)
    with pytest.raises(ParameterError, match="same length"):
        fd.identify.transmissibility(omegas, np.ones(9))
    with pytest.raises(ParameterError, match="non-zero"):
        fd.identify.transmissibility(omegas, np.zeros(10))
    # the first bad point named (a sweep's failed frequencies are NaN)
    values = np.full(10, 1.0 + 0.5j)
    values[3] = complex(np.nan, np.nan)
    for fit, name in (
        (fd.identify.transmissibility, "transmissibility"),
        (fd.identify.receptance, "receptance"),
    ):
        with pytest.raises(ParameterError, match=rf"{name}\[3\] \(omega 1.66667 rad/s\) is \(nan"):
            fit(omegas, values)
    with pytest.raises(ParameterError, match="points left"):
        fd.identify.transmissibility(omegas, np.ones(10) * 2, band=(1.0, 1.3))
    with pytest.raises(ParameterError, match="mass"):
        fd.identify.transmissibility(omegas, np.ones(10) * 2, mass=-1.0)
