"""Dry-friction contacts: the rigid Coulomb slider and the Jenkins (elasto-slip) element.

A contact joins ``dof`` to ``other_dof`` (``None`` = the support, which moves with a
``BaseMotion`` excitation). Its deformation is u = x[dof] - x[other]; the friction force f
resists positive deformation rate and acts as -f on ``dof`` and +f on ``other_dof``.
The normal force N is set by a control law; the slip force is friction_coefficient * N.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .._validate import dof_index, non_negative, positive
from ..errors import ParameterError


def _check_common(contact) -> None:
    object.__setattr__(
        contact,
        "friction_coefficient",
        non_negative("friction_coefficient", contact.friction_coefficient),
    )
    static = contact.static_friction_coefficient
    if static is None:
        static = contact.friction_coefficient
    static = non_negative("static_friction_coefficient", static)
    if static < contact.friction_coefficient:
        raise ParameterError(
            f"static_friction_coefficient must be >= friction_coefficient "
            f"({contact.friction_coefficient!r}), got {static!r}; leave it None to use the "
            "kinetic value"
        )
    object.__setattr__(contact, "static_friction_coefficient", static)
    object.__setattr__(contact, "dof", dof_index("dof", contact.dof))
    if contact.other_dof is not None:
        other = dof_index("other_dof", contact.other_dof)
        if other == contact.dof:
            raise ParameterError(
                f"other_dof must differ from dof ({contact.dof}); use None for the support"
            )
        object.__setattr__(contact, "other_dof", other)


@dataclass(frozen=True)
class Coulomb:
    """Rigid Coulomb slider: stuck (no relative motion) while |f| <= mu_s N, else f = mu N sgn(u').

    Parameters
    ----------
    friction_coefficient : float
        Kinetic friction coefficient mu (dimensionless, or m for a rotary damper where the
        friction torque is mu * N), >= 0.
    dof : int
        Degree of freedom the contact acts on.
    other_dof : int or None
        The other side of the contact; None means the support.
    static_friction_coefficient : float or None
        Static coefficient mu_s >= mu; None means equal to ``friction_coefficient``.
    """

    friction_coefficient: float
    dof: int = 0
    other_dof: int | None = None
    static_friction_coefficient: float | None = None
    #: fields that default to another field's value (a parameter study that replaces the
    #: source lets a defaulted one follow it)
    DERIVED_DEFAULTS: ClassVar[dict] = {"static_friction_coefficient": "friction_coefficient"}

    def __post_init__(self) -> None:
        _check_common(self)


@dataclass(frozen=True)
class Jenkins:
    """Tangential spring kt in series with a Coulomb slider (Coelho et al. 2014, Fig. 1).

    The force f = kt (u - s), with s the slider position; |f| <= mu_s N while stuck,
    f = mu N sgn(u') while slipping. If N drops below |f| / mu_s the slider jumps at once
    and the released spring energy is dissipated.

    Parameters
    ----------
    friction_coefficient : float
        Kinetic friction coefficient mu, >= 0.
    tangential_stiffness : float
        Tangential contact stiffness kt, N/m, > 0.
    dof, other_dof, static_friction_coefficient
        As for :class:`Coulomb`.
    """

    friction_coefficient: float
    tangential_stiffness: float
    dof: int = 0
    other_dof: int | None = None
    static_friction_coefficient: float | None = None
    DERIVED_DEFAULTS: ClassVar[dict] = Coulomb.DERIVED_DEFAULTS

    def __post_init__(self) -> None:
        _check_common(self)
        object.__setattr__(
            self,
            "tangential_stiffness",
            positive("tangential_stiffness", self.tangential_stiffness),
        )


Contact = Coulomb | Jenkins
