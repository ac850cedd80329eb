"""Reduced models of large structures: Craig-Bampton component mode synthesis.

A finite-element model has far more dofs than a friction simulation needs: the contacts and
forces act on a few of them. Craig and Bampton (1968) keep those dofs (the boundary) as
physical coordinates and describe the rest by the static response to the boundary's motion
(constraint modes) plus the lowest modes of the structure with the boundary held fixed
(fixed-interface normal modes). The reduced model is exact for static loads on the boundary
and converges in the modes kept; a friction contact on a boundary dof sees the same
displacement coordinate as in the full model.

Reference: R. R. Craig and M. C. C. Bampton, "Coupling of substructures for dynamic
analyses", AIAA Journal 6(7), 1313-1319, 1968.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_factor, cho_solve, eigh

from ..errors import ParameterError
from .plants import Structure


@dataclass(frozen=True, eq=False)
class Reduction:
    """A Craig-Bampton reduced model and how to go back to the full model's dofs.

    Attributes
    ----------
    structure : Structure
        The reduced model: dof j < len(boundary) is the full model's dof ``boundary[j]``,
        then the amplitudes of the kept fixed-interface modes (mass-normalised shapes),
        then, where the support's motion is not carried by the boundary (a clamped root),
        one support-mode coordinate (m of support motion). Attach contacts and forces to
        its boundary dofs (see :meth:`dof`).
    transformation : (n_full, n_reduced) array
        x_full = transformation @ q.
    boundary : tuple of int
        The full model's dofs kept, in the reduced model's order.
    interior_frequencies : array
        Natural frequencies of the kept fixed-interface modes, rad/s.
    """

    structure: Structure
    transformation: np.ndarray
    boundary: tuple[int, ...]
    interior_frequencies: np.ndarray

    def dof(self, full_dof: int) -> int:
        """The reduced model's dof of the full model's boundary dof ``full_dof``."""
        if full_dof not in self.boundary:
            raise ParameterError(
                f"dof {full_dof!r} of the full model is not a boundary dof of this reduction "
                f"(boundary: {list(self.boundary)}); only boundary dofs are kept physically, "
                "so reduce again with it among the boundary dofs"
            )
        return self.boundary.index(full_dof)

    def expand(self, displacement) -> np.ndarray:
        """The full model's displacements (samples, n_full) from the reduced model's
        (samples, n_reduced), or (n_full,) from (n_reduced,): the same units."""
        q = np.asarray(displacement, dtype=float)
        size = self.transformation.shape[1]
        if q.shape[-1] != size:
            raise ParameterError(
                f"displacement must have {size} columns (the reduced model's dofs), got "
                f"shape {q.shape}"
            )
        return q @ self.transformation.T


def craig_bampton(structure: Structure, boundary, modes: int) -> Reduction:
    """Reduce ``structure`` to its ``boundary`` dofs and ``modes`` fixed-interface modes.

    Parameters
    ----------
    structure : Structure
        The full model (mass, stiffness and damping matrices, each projected: M_r = T' M T
        and so on). Its ground influence r is kept exact: the boundary dofs keep theirs,
        and where the boundary's static response does not carry the interior along with
        the support (a clamped root), the remainder of r joins the basis as one more
        coordinate, so a moving support loads and moves the reduced model as the full one.
    boundary : sequence of int
        Dofs kept as physical coordinates: every dof a contact, a force or a sensor uses.
    modes : int
        Fixed-interface modes kept (0 = Guyan's static condensation), at most the number of
        interior dofs.

    Returns
    -------
    Reduction
    """
    if not isinstance(structure, Structure):
        raise ParameterError(f"structure must be a Structure, got {structure!r}")
    n = structure.n_dof
    try:
        kept = [int(b) for b in boundary]
    except (TypeError, ValueError):
        raise ParameterError(
            f"boundary must be a sequence of dof indices, got {boundary!r}"
        ) from None
    if not kept or len(set(kept)) != len(kept) or min(kept) < 0 or max(kept) >= n:
        raise ParameterError(
            f"boundary must list distinct dofs from 0 to {n - 1}, at least one, got {boundary!r}"
        )
    interior = [i for i in range(n) if i not in kept]
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 0:
        raise ParameterError(f"modes must be an integer >= 0, got {modes!r}")
    if modes > len(interior):
        raise ParameterError(
            f"modes must be at most {len(interior)} (the interior dofs), got {modes}"
        )
    mass, stiffness = structure.mass, structure.stiffness
    ii, ib = np.ix_(interior, interior), np.ix_(interior, kept)
    transformation = np.zeros((n, len(kept) + modes))
    transformation[kept, np.arange(len(kept))] = 1.0
    frequencies = np.zeros(0)
    if interior:
        try:
            factor = cho_factor(stiffness[ii])
        except np.linalg.LinAlgError:
            raise ParameterError(
                "the structure is not held by its boundary dofs (the interior's stiffness is "
                "singular: a mechanism or a free part); add a dof that restrains it to the "
                "boundary"
            ) from None
        transformation[interior, : len(kept)] = -cho_solve(factor, stiffness[ib])
        if modes:
            values, vectors = eigh(stiffness[ii], mass[ii], subset_by_index=[0, modes - 1])
            transformation[interior, len(kept) :] = vectors
            frequencies = np.sqrt(np.clip(values, 0.0, None))

    # the support's rigid motion r must lie in the basis, or a moving support would load
    # (T' M r) and move (r at the boundary) the reduced model differently: where the
    # boundary's static response does not carry the interior along (a clamped root), the
    # rest of r joins the basis as one more coordinate, the support mode
    r = structure.ground_influence
    influence = np.zeros(transformation.shape[1])
    influence[: len(kept)] = r[kept]
    rest = r - transformation[:, : len(kept)] @ r[kept]  # zero on the boundary
    if interior and np.linalg.norm(rest) > 1e-8 * np.linalg.norm(r):
        modal = transformation[interior, len(kept) :]
        coefficients = np.linalg.lstsq(modal, rest[interior], rcond=None)[0] if modes else []
        residual = rest[interior] - (modal @ coefficients if modes else 0.0)
        if np.linalg.norm(residual) > 1e-8 * np.linalg.norm(r):
            transformation = np.column_stack([transformation, rest])
            influence = np.append(influence, 1.0)
        else:
            influence[len(kept) :] = coefficients

    def project(matrix):
        reduced = transformation.T @ matrix @ transformation
        return 0.5 * (reduced + reduced.T)

    reduced = Structure(project(mass), project(stiffness), project(structure.damping), influence)
    return Reduction(reduced, transformation, tuple(kept), frequencies)
