"""Bad model parameters are refused with a message naming the argument and value."""

import math

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(mass=0.0, stiffness=1.0), "mass"),
        (dict(mass=-1.0, stiffness=1.0), "mass"),
        (dict(mass=1.0, stiffness=-1.0), "stiffness"),
        (dict(mass=1.0, stiffness=1.0, damping=-0.1), "damping"),
        (dict(mass=math.nan, stiffness=1.0), "mass"),
        (dict(mass=1.0, stiffness=math.inf), "stiffness"),
        (dict(mass="heavy", stiffness=1.0), "mass"),
    ],
)
def test_oscillator_rejects_bad_values(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        fd.Oscillator(**kwargs)


def test_errors_are_value_errors():
    assert issubclass(ParameterError, ValueError)
    assert issubclass(fd.SimulationError, RuntimeError)


def test_damping_ratio_constructor_round_trips():
    plant = fd.Oscillator.from_damping_ratio(2.0, 800.0, 0.05)
    assert plant.damping == pytest.approx(2 * 0.05 * math.sqrt(800.0 * 2.0))
    assert plant.damping_ratio == pytest.approx(0.05)
    assert plant.natural_frequency == pytest.approx(20.0)


def test_rotary_joint_uses_the_same_slots():
    joint = fd.Oscillator.rotary(inertia=0.0342, torsional_stiffness=9.11, torsional_damping=0.12)
    assert (joint.mass, joint.stiffness, joint.damping) == (0.0342, 9.11, 0.12)
    assert joint.natural_frequency == pytest.approx(16.32, abs=0.01)


@pytest.mark.parametrize(
    "factory, name",
    [
        (lambda: fd.Coulomb(-0.1), "friction_coefficient"),
        (lambda: fd.Coulomb(math.nan), "friction_coefficient"),
        (lambda: fd.Jenkins(0.2, 0.0), "tangential_stiffness"),
        (lambda: fd.Jenkins(0.2, -5.0), "tangential_stiffness"),
        (lambda: fd.Coulomb(0.3, static_friction_coefficient=0.2), "static_friction_coefficient"),
        (lambda: fd.Coulomb(0.3, dof=-1), "dof"),
        (lambda: fd.Coulomb(0.3, dof=1, other_dof=1), "other_dof"),
        (lambda: fd.Harmonic(1.0, 0.0), "omega"),
        (lambda: fd.Harmonic(math.nan, 1.0), "amplitude"),
        (lambda: fd.BaseMotion(-1.0, 1.0), "amplitude"),
        (lambda: fd.ForceSeries([0.0, 1.0, 1.0], [0.0, 1.0, 2.0]), "increasing"),
        (lambda: fd.ForceSeries([0.0, 1.0], [0.0]), "same length"),
        (lambda: fd.ForceSeries([0.0, 1.0], [0.0, math.nan]), "force"),
        (lambda: fd.laws.Passive(-1.0), "normal_force"),
        (lambda: fd.laws.Passive(math.inf), "normal_force"),
        (lambda: fd.laws.Passive(1.0, sample_period=0.0), "sample_period"),
    ],
)
def test_contacts_excitations_and_laws_reject_bad_values(factory, name):
    with pytest.raises(ParameterError, match=name):
        factory()


def test_chain_checks_lengths_and_assembles_matrices():
    with pytest.raises(ParameterError, match="coupling_stiffness"):
        fd.Chain([1.0, 1.0], coupling_stiffness=[1.0, 2.0])
    with pytest.raises(ParameterError, match="masses"):
        fd.Chain([1.0, 0.0])
    chain = fd.Chain([1.0, 2.0], coupling_stiffness=[3.0], ground_stiffness=[5.0, 7.0])
    np.testing.assert_array_equal(chain.stiffness_matrix(), [[8.0, -3.0], [-3.0, 10.0]])


def test_models_are_frozen():
    plant = fd.Oscillator(1.0, 1.0)
    with pytest.raises(AttributeError):
        plant.mass = 2.0
