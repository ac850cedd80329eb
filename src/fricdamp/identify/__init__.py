"""Identification from measured data: fits of the papers' parameters."""

from .fits import (
    FreeDecayFit,
    FrictionLineFit,
    coulomb_viscous_decay,
    free_decay,
    friction_line,
)

__all__ = [
    "FreeDecayFit",
    "FrictionLineFit",
    "coulomb_viscous_decay",
    "free_decay",
    "friction_line",
]
