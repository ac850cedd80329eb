"""Plants: the linear structures that friction contacts are attached to.

All quantities are SI. A rotary joint uses the same slots: inertia (kg m^2) in ``mass``,
torsional stiffness (N m/rad) in ``stiffness``, torsional damping (N m s/rad) in ``damping``;
displacements are then angles (rad) and forces torques (N m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import array_1d, non_negative, positive
from ..errors import ParameterError

GROUND = -1
"""Index used for the support (ground) in element and contact connectivity."""


@dataclass(frozen=True)
class Element:
    """A spring and a dashpot in parallel between ``dof`` and ``other`` (``GROUND`` = support)."""

    dof: int
    other: int
    stiffness: float
    damping: float


@dataclass(frozen=True)
class Oscillator:
    """Single degree of freedom: mass on a spring and a viscous dashpot to the support.

    Parameters
    ----------
    mass : float
        Mass, kg (or inertia, kg m^2, for a rotary joint). Must be > 0.
    stiffness : float
        Spring stiffness to the support, N/m (N m/rad). Must be >= 0.
    damping : float
        Viscous damping coefficient, N s/m (N m s/rad). Must be >= 0.
    """

    mass: float
    stiffness: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", positive("mass", self.mass))
        object.__setattr__(self, "stiffness", non_negative("stiffness", self.stiffness))
        object.__setattr__(self, "damping", non_negative("damping", self.damping))

    @classmethod
    def from_damping_ratio(cls, mass: float, stiffness: float, damping_ratio: float) -> Oscillator:
        """Build from the damping ratio zeta = c / (2 sqrt(k m)) (dimensionless, >= 0)."""
        mass = positive("mass", mass)
        stiffness = positive("stiffness", stiffness)
        zeta = non_negative("damping_ratio", damping_ratio)
        return cls(mass, stiffness, 2.0 * zeta * math.sqrt(stiffness * mass))

    @classmethod
    def rotary(
        cls, inertia: float, torsional_stiffness: float, torsional_damping: float = 0.0
    ) -> Oscillator:
        """A rotary joint: inertia (kg m^2), stiffness (N m/rad), damping (N m s/rad)."""
        return cls(mass=inertia, stiffness=torsional_stiffness, damping=torsional_damping)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (1)."""
        return 1

    @property
    def masses(self) -> np.ndarray:
        """Masses per degree of freedom, kg."""
        return np.array([self.mass])

    @property
    def elements(self) -> tuple[Element, ...]:
        """Springs and dashpots of the plant."""
        return (Element(0, GROUND, self.stiffness, self.damping),)

    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix K (1 x 1), N/m."""
        return _assemble(1, self.elements, "stiffness")

    def damping_matrix(self) -> np.ndarray:
        """Damping matrix C (1 x 1), N s/m."""
        return _assemble(1, self.elements, "damping")

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency sqrt(k/m), rad/s."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def damping_ratio(self) -> float:
        """Viscous damping ratio c / (2 sqrt(k m)); inf when k = 0."""
        if self.stiffness == 0.0:
            return math.inf
        return self.damping / (2.0 * math.sqrt(self.stiffness * self.mass))


@dataclass(frozen=True)
class Chain:
    """A lumped chain of masses with springs and dashpots between neighbours and to ground.

    Parameters
    ----------
    masses : sequence of float
        Masses, kg, one per degree of freedom (n >= 1), all > 0.
    coupling_stiffness, coupling_damping : sequence of float
        Spring (N/m) and dashpot (N s/m) between dof i and i+1, length n-1, >= 0.
        Default zeros.
    ground_stiffness, ground_damping : sequence of float
        Spring (N/m) and dashpot (N s/m) between dof i and the support, length n, >= 0.
        Default zeros.
    """

    masses: np.ndarray
    coupling_stiffness: np.ndarray = field(default=None)  # type: ignore[assignment]
    coupling_damping: np.ndarray = field(default=None)  # type: ignore[assignment]
    ground_stiffness: np.ndarray = field(default=None)  # type: ignore[assignment]
    ground_damping: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        masses = array_1d("masses", self.masses, strictly_positive=True)
        n = masses.size
        if n == 0:
            raise ParameterError("masses must hold at least one mass, got an empty sequence")
        object.__setattr__(self, "masses", masses)
        for name, length in (
            ("coupling_stiffness", n - 1),
            ("coupling_damping", n - 1),
            ("ground_stiffness", n),
            ("ground_damping", n),
        ):
            value = getattr(self, name)
            array = np.zeros(length) if value is None else array_1d(name, value, minimum=0.0)
            if array.size != length:
                raise ParameterError(
                    f"{name} must have {length} values for {n} masses, got {array.size}"
                )
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom."""
        return int(self.masses.size)

    @property
    def elements(self) -> tuple[Element, ...]:
        """Springs and dashpots of the plant (zero-valued ones omitted)."""
        out = []
        for i in range(self.n_dof):
            if self.ground_stiffness[i] or self.ground_damping[i]:
                out.append(
                    Element(
                        i, GROUND, float(self.ground_stiffness[i]), float(self.ground_damping[i])
                    )
                )
        for i in range(self.n_dof - 1):
            if self.coupling_stiffness[i] or self.coupling_damping[i]:
                out.append(
                    Element(
                        i, i + 1, float(self.coupling_stiffness[i]), float(self.coupling_damping[i])
                    )
                )
        return tuple(out)

    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix K, N/m (n x n)."""
        return _assemble(self.n_dof, self.elements, "stiffness")

    def damping_matrix(self) -> np.ndarray:
        """Damping matrix C, N s/m (n x n)."""
        return _assemble(self.n_dof, self.elements, "damping")


def _assemble(n: int, elements: tuple[Element, ...], attribute: str) -> np.ndarray:
    matrix = np.zeros((n, n))
    for element in elements:
        value = getattr(element, attribute)
        matrix[element.dof, element.dof] += value
        if element.other != GROUND:
            matrix[element.other, element.other] += value
            matrix[element.dof, element.other] -= value
            matrix[element.other, element.dof] -= value
    return matrix


Plant = Oscillator | Chain
