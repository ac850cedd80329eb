"""Models: plants, contacts and excitations (frozen, validated dataclasses, SI units)."""

from .contacts import Contact, Coulomb, Jenkins
from .excitations import BaseMotion, Excitation, ForceSeries, GroundAcceleration, Harmonic
from .plants import GROUND, Chain, Element, Oscillator, Plant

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
]
