"""Encoder quantisation and analog sensor noise."""

import math

import numpy as np
import pytest

from fricdamp.devices import AnalogSensor, Encoder
from fricdamp.errors import ParameterError


def test_encoder_resolution_and_round_trip():
    encoder = Encoder()
    assert encoder.resolution == pytest.approx(1.534e-3, rel=1e-3)  # spec 5.1
    for angle in np.linspace(-3.0, 3.0, 301):
        assert abs(encoder.angle(encoder.read(angle)) - angle) <= encoder.resolution / 2 + 1e-15


def test_encoder_wraps_like_an_absolute_encoder():
    encoder = Encoder(zero_count=4000)
    counts = encoder.read(0.5)
    assert 0 <= counts < 4096
    assert encoder.angle(counts) == pytest.approx(0.5, abs=encoder.resolution)
    with pytest.raises(ParameterError):
        Encoder(zero_count=4096)


def test_noise_is_seeded_and_has_the_stated_spread():
    sensor = AnalogSensor(noise=0.5, offset=2.0)
    first = [sensor.read(10.0, np.random.default_rng(3)) for _ in range(3)]
    second = [sensor.read(10.0, np.random.default_rng(3)) for _ in range(3)]
    assert first == second
    generator = np.random.default_rng(1)
    readings = np.array([sensor.read(10.0, generator) for _ in range(20000)])
    assert readings.mean() == pytest.approx(12.0, abs=0.02)
    assert readings.std() == pytest.approx(0.5, rel=0.03)
    quantised = AnalogSensor(resolution=0.25).read(1.1, generator)
    assert math.isclose(quantised / 0.25, round(quantised / 0.25))
