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

    @property
    def ground_influence(self) -> np.ndarray:
        """How far the dof moves per unit support motion (1)."""
        return np.ones(1)

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix M (1 x 1), kg."""
        return np.diag(self.masses)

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

    @property
    def ground_influence(self) -> np.ndarray:
        """How far each dof moves per unit support motion (ones: all along the chain)."""
        return np.ones(self.n_dof)

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix M, kg (n x n, diagonal)."""
        return np.diag(self.masses)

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


@dataclass(frozen=True, eq=False)
class Structure:
    """A linear structure given by its matrices: M x'' + C x' + K x = forces.

    For models that are not a chain of lumped masses: a finite-element model (or a reduced
    one, see :func:`fricdamp.models.craig_bampton`) with a consistent mass matrix and
    coupled stiffness. Contacts, forces and sensors attach to its dofs as to a Chain's.

    Parameters
    ----------
    mass : (n, n) array
        Mass matrix M, kg (kg m^2 for rotational dofs): symmetric positive definite.
    stiffness : (n, n) array
        Stiffness matrix K, N/m: symmetric positive semi-definite (a free structure's
        rigid-body modes allowed).
    damping : (n, n) array, optional
        Viscous damping matrix C, N s/m: symmetric positive semi-definite. Default zeros;
        see :meth:`rayleigh` for C = alpha M + beta K.
    ground_influence : (n,) array, optional
        How far each dof moves per unit motion of the support (the influence vector r;
        default ones: every dof translates along the support's motion). A ``BaseMotion`` y
        stretches the structure by x - r y (forces -K (x - r y) - C (x' - r y'), valid
        when r is a rigid-body motion of the structure with its support, K r being the
        support's springs); a ``GroundAcceleration`` a loads it with -M r a. A contact to
        the ground on dof i slides against r_i y.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray = field(default=None)  # type: ignore[assignment]
    ground_influence: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        mass = _square("mass", self.mass)
        n = mass.shape[0]
        stiffness = _square("stiffness", self.stiffness, n)
        damping = np.zeros((n, n)) if self.damping is None else _square("damping", self.damping, n)
        for name, matrix, definite in (
            ("mass", mass, True),
            ("stiffness", stiffness, False),
            ("damping", damping, False),
        ):
            _check_symmetric_definite(name, matrix, definite)
        if self.ground_influence is None:
            influence = np.ones(n)
        else:
            influence = np.array(array_1d("ground_influence", self.ground_influence))
            if influence.size != n:
                raise ParameterError(
                    f"ground_influence must have {n} values (one per dof), got {influence.size}"
                )
        for name, value in (
            ("mass", mass),
            ("stiffness", stiffness),
            ("damping", damping),
            ("ground_influence", influence),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def rayleigh(
        cls,
        mass,
        stiffness,
        mass_coefficient: float,
        stiffness_coefficient: float,
        ground_influence=None,
    ) -> Structure:
        """Rayleigh (proportional) damping C = alpha M + beta K: ``mass_coefficient``
        alpha in 1/s, ``stiffness_coefficient`` beta in s (both >= 0). Mode r's damping
        ratio is then alpha / (2 omega_r) + beta omega_r / 2."""
        alpha = non_negative("mass_coefficient", mass_coefficient)
        beta = non_negative("stiffness_coefficient", stiffness_coefficient)
        mass = _square("mass", mass)
        stiffness = _square("stiffness", stiffness, mass.shape[0])
        return cls(mass, stiffness, alpha * mass + beta * stiffness, ground_influence)

    @classmethod
    def modal(cls, mass, stiffness, damping_ratios, ground_influence=None) -> Structure:
        """Damping given per mode: C = M Phi diag(2 zeta_r omega_r) Phi' M with Phi the
        mass-normalised modes of (K, M), so mode r (ascending frequency) has damping ratio
        ``damping_ratios[r]`` (>= 0; a scalar, or a list of one value, for every mode, as
        a config's ``damping_ratios = [0.02]``; a list of two or more values but fewer
        than the modes leaves the higher modes undamped)."""
        from scipy.linalg import eigh

        mass = _square("mass", mass)
        stiffness = _square("stiffness", stiffness, mass.shape[0])
        _check_symmetric_definite("mass", mass, True)
        n = mass.shape[0]
        ratios = np.atleast_1d(np.asarray(array_1d("damping_ratios", damping_ratios)))
        if ratios.size == 1:
            ratios = np.full(n, ratios[0])
        if ratios.size > n or np.any(ratios < 0.0):
            raise ParameterError(
                f"damping_ratios must hold at most {n} values (one per mode), each >= 0, got "
                f"{damping_ratios!r}"
            )
        values, shapes = eigh(stiffness, mass)
        omega = np.sqrt(np.clip(values, 0.0, None))
        coefficients = np.zeros(n)
        coefficients[: ratios.size] = 2.0 * ratios * omega[: ratios.size]
        weighted = mass @ shapes
        damping = (weighted * coefficients) @ weighted.T
        return cls(mass, stiffness, 0.5 * (damping + damping.T), ground_influence)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom."""
        return int(self.mass.shape[0])

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix M, kg (n x n)."""
        return self.mass.copy()

    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix K, N/m (n x n)."""
        return self.stiffness.copy()

    def damping_matrix(self) -> np.ndarray:
        """Damping matrix C, N s/m (n x n)."""
        return self.damping.copy()

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies sqrt(eig(K, M)), rad/s, ascending."""
        return _natural_frequencies(self.mass, self.stiffness)


def _square(name: str, value, n: int | None = None) -> np.ndarray:
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a square matrix of real numbers, got {value!r}"
        ) from None
    if matrix.ndim == 0 and n in (None, 1):
        matrix = matrix.reshape(1, 1)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1] or matrix.shape[0] == 0:
        raise ParameterError(f"{name} must be a square (n x n) matrix, got shape {matrix.shape}")
    if n is not None and matrix.shape[0] != n:
        raise ParameterError(
            f"{name} must be {n} x {n} like the mass matrix, got {matrix.shape[0]} x "
            f"{matrix.shape[1]}"
        )
    if not np.all(np.isfinite(matrix)):
        i, j = np.argwhere(~np.isfinite(matrix))[0]
        raise ParameterError(f"{name}[{i}, {j}] must be finite, got {float(matrix[i, j])!r}")
    return matrix


def _check_symmetric_definite(name: str, matrix: np.ndarray, definite: bool) -> None:
    """Symmetric to 1e-10 of its largest entry; positive definite (mass) or semi-definite
    (eigenvalues >= -1e-10 of the largest)."""
    size = float(np.max(np.abs(matrix))) if matrix.size else 0.0
    asymmetry = float(np.max(np.abs(matrix - matrix.T)))
    if asymmetry > 1e-10 * size:
        i, j = np.unravel_index(np.argmax(np.abs(matrix - matrix.T)), matrix.shape)
        raise ParameterError(
            f"{name} must be symmetric: {name}[{i}, {j}] = {float(matrix[i, j])!r} but {name}[{j}, "
            f"{i}] = {float(matrix[j, i])!r}; pass (A + A.T) / 2 if the difference is rounding"
        )
    eigenvalues = np.linalg.eigvalsh(0.5 * (matrix + matrix.T))
    floor = 1e-10 * max(size, 1e-300)
    if definite and eigenvalues[0] <= floor:
        raise ParameterError(
            f"{name} must be positive definite, its smallest eigenvalue is "
            f"{float(eigenvalues[0])!r}"
        )
    if eigenvalues[0] < -floor:
        raise ParameterError(
            f"{name} must be positive semi-definite, its smallest eigenvalue is "
            f"{float(eigenvalues[0])!r} (it would supply energy)"
        )


def _natural_frequencies(mass: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    from scipy.linalg import eigh

    values = eigh(stiffness, mass, eigvals_only=True)
    return np.sqrt(np.clip(values, 0.0, None))


Plant = Oscillator | Chain | Structure
