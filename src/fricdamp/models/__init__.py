"""Models: plants, contacts and excitations (frozen, validated dataclasses, SI units)."""

from .beams import cantilever_beam, cantilever_matrices
from .contacts import Contact, Coulomb, Jenkins
from .excitations import BaseMotion, Excitation, ForceSeries, GroundAcceleration, Harmonic
from .plants import GROUND, Chain, Element, Oscillator, Plant, Structure
from .reduction import Reduction, craig_bampton

__all__ = [
    "GROUND",
    "BaseMotion",
    "Chain",
    "Contact",
    "Coulomb",
    "Element",
    "Excitation",
    "ForceSeries",
    "GroundAcceleration",
    "Harmonic",
    "Jenkins",
    "Oscillator",
    "Plant",
    "Reduction",
    "Structure",
    "cantilever_beam",
    "cantilever_matrices",
    "craig_bampton",
]
