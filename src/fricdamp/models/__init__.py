"""Models: plants, contacts and excitations (frozen, validated dataclasses, SI units)."""

from .contacts import Contact, Coulomb, Jenkins
from .excitations import BaseMotion, Excitation, ForceSeries, Harmonic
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
    "Harmonic",
    "Jenkins",
    "Oscillator",
    "Plant",
]
