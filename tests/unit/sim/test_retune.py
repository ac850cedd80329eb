"""A sweep's repacking at a new frequency (packing.retune) equals pack() bit for bit."""

import dataclasses

import numpy as np
import pytest
from conftest import two_dof_chain

import fricdamp as fd
from fricdamp.errors import ParameterError
from fricdamp.sim import engine
from fricdamp.sim.packing import pack, retune

CHAIN, CONTACTS = two_dof_chain()


def _assert_same(a, b):
    for field in dataclasses.fields(a):
        left, right = getattr(a, field.name), getattr(b, field.name)
        if isinstance(left, np.ndarray):
            np.testing.assert_array_equal(left, right, err_msg=field.name)
        else:
            assert left == right, field.name


@pytest.mark.parametrize(
    "plant, contacts, build",
    [
        (fd.Oscillator(1.0, 2.5e4, 3.0), [fd.Jenkins(0.2, 5e4)], lambda w: [fd.Harmonic(1.0, w)]),
        (
            CHAIN,
            CONTACTS,
            lambda w: [fd.Harmonic(1.0, w, phase=0.3), fd.Harmonic(0.5, 1.7 * w, dof=1)],
        ),
        (CHAIN, CONTACTS, lambda w: [fd.Harmonic(1.0, w), fd.Harmonic(0.5, w, dof=1)]),
    ],
)
def test_retune_equals_pack(plant, contacts, build):
    before, after = 120.0, 131.5
    steps = 64
    old = pack(plant, contacts, build(before), 2 * np.pi / before / steps, steps)
    new_items = build(after)
    omegas = list(dict.fromkeys(item.omega for item in new_items))
    dt = 2 * np.pi / after / steps
    _assert_same(retune(old, omegas, dt), pack(plant, contacts, new_items, dt, steps))


def test_the_engine_retunes_a_cached_problem_and_simulates_the_same(monkeypatch):
    plant, contact, law = fd.Oscillator(1.0, 2.5e4, 3.0), fd.Jenkins(0.2, 5e4), fd.laws.Passive(2.0)
    engine._PACK_CACHE.clear()
    packs = []
    monkeypatch.setattr(engine, "pack", lambda *args: packs.append(args) or pack(*args))
    runs = []
    for omega in (150.0, 160.0):
        force = fd.Harmonic(1.0, omega)
        dt = 2 * np.pi / omega / 50
        runs.append(fd.simulate(plant, contact, law, force, dt=dt, duration=20 * 50 * dt))
    assert len(engine._PACK_CACHE) == 2 and len(packs) == 1  # the second one retuned
    engine._PACK_CACHE.clear()
    dt = 2 * np.pi / 160.0 / 50
    fresh = fd.simulate(plant, contact, law, fd.Harmonic(1.0, 160.0), dt=dt, duration=1000 * dt)
    np.testing.assert_array_equal(runs[1].displacement, fresh.displacement)
    np.testing.assert_array_equal(runs[1].friction_dissipation, fresh.friction_dissipation)


def test_retune_refuses_another_number_of_frequencies():
    old = pack(fd.Oscillator(1.0, 1.0, 0.0), [], [fd.Harmonic(1.0, 1.0)], 0.1, 10)
    with pytest.raises(ParameterError, match="same number"):
        retune(old, [1.0, 2.0], 0.1)
