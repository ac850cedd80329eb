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
from scipy import sparse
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


def craig_bampton(structure, boundary, modes: int) -> Reduction:
    """Reduce ``structure`` to its ``boundary`` dofs and ``modes`` fixed-interface modes.

    Parameters
    ----------
    structure : Structure, or dict of matrices
        The full model (mass, stiffness and damping matrices, each projected: M_r = T' M T
        and so on). Its ground influence r is kept exact: the boundary dofs keep theirs,
        and where the boundary's static response does not carry the interior along with
        the support (a clamped root), the remainder of r joins the basis as one more
        coordinate, so a moving support loads and moves the reduced model as the full one.
        A model too large to hold densely is given as {"mass": M, "stiffness": K,
        "damping": C (optional), "ground_influence": r (optional, default ones)} with scipy
        sparse matrices: its constraint modes then come from a sparse LU factorisation and
        its modes from ARPACK in shift-invert mode (scipy's splu and eigsh); the reduced
        model is validated as any Structure.
    boundary : sequence of int
        Dofs kept as physical coordinates: every dof a contact, a force or a sensor uses.
    modes : int
        Fixed-interface modes kept (0 = Guyan's static condensation), at most the number of
        interior dofs.

    Returns
    -------
    Reduction
    """
    mass, stiffness, damping, r = _model(structure)
    n = mass.shape[0]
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
    interior = np.setdiff1d(np.arange(n), kept)
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 0:
        raise ParameterError(f"modes must be an integer >= 0, got {modes!r}")
    if modes > interior.size:
        raise ParameterError(
            f"modes must be at most {interior.size} (the interior dofs), got {modes}"
        )
    transformation = np.zeros((n, len(kept) + modes))
    transformation[kept, np.arange(len(kept))] = 1.0
    frequencies = np.zeros(0)
    if interior.size:
        constraint, values, vectors = _interior(mass, stiffness, interior, kept, modes)
        transformation[interior, : len(kept)] = constraint
        if modes:
            transformation[interior, len(kept) :] = vectors
            frequencies = np.sqrt(np.clip(values, 0.0, None))

    # the support's rigid motion r must lie in the basis, or a moving support would load
    # (T' M r) and move (r at the boundary) the reduced model differently: where the
    # boundary's static response does not carry the interior along (a clamped root), the
    # rest of r joins the basis as one more coordinate, the support mode
    influence = np.zeros(transformation.shape[1])
    influence[: len(kept)] = r[kept]
    rest = r - transformation[:, : len(kept)] @ r[kept]  # zero on the boundary
    if interior.size and np.linalg.norm(rest) > 1e-8 * np.linalg.norm(r):
        modal = transformation[interior, len(kept) :]
        coefficients = np.linalg.lstsq(modal, rest[interior], rcond=None)[0] if modes else []
        residual = rest[interior] - (modal @ coefficients if modes else 0.0)
        if np.linalg.norm(residual) > 1e-8 * np.linalg.norm(r):
            transformation = np.column_stack([transformation, rest])
            influence = np.append(influence, 1.0)
        else:
            influence[len(kept) :] = coefficients

    def project(matrix):
        reduced = np.asarray(transformation.T @ (matrix @ transformation))
        return 0.5 * (reduced + reduced.T)

    reduced = Structure(project(mass), project(stiffness), project(damping), influence)
    return Reduction(reduced, transformation, tuple(kept), frequencies)


_MODEL_KEYS = ("mass", "stiffness", "damping", "ground_influence")


def _model(structure):
    """(M, K, C, r) of a Structure or of a dict of (sparse or dense) matrices."""
    if isinstance(structure, Structure):
        return structure.mass, structure.stiffness, structure.damping, structure.ground_influence
    if not isinstance(structure, dict):
        raise ParameterError(
            f"structure must be a Structure or a dict of matrices {list(_MODEL_KEYS)}, got "
            f"{type(structure).__name__}"
        )
    unknown = sorted(set(structure) - set(_MODEL_KEYS))
    missing = [k for k in ("mass", "stiffness") if k not in structure]
    if unknown or missing:
        raise ParameterError(
            f"structure: unknown keys {unknown}, missing keys {missing}; give mass, "
            "stiffness and optionally damping and ground_influence"
        )
    mass, stiffness = (_matrix(structure, k) for k in ("mass", "stiffness"))
    n = mass.shape[0]
    damping = (
        sparse.csr_matrix((n, n))
        if structure.get("damping") is None
        else _matrix(structure, "damping")
    )
    for name, matrix in (("stiffness", stiffness), ("damping", damping)):
        if matrix.shape != mass.shape:
            raise ParameterError(f"structure: {name} is {matrix.shape}, mass {mass.shape}")
    r = structure.get("ground_influence")
    r = np.ones(n) if r is None else np.asarray(r, dtype=float).reshape(-1)
    if r.size != n or not np.all(np.isfinite(r)):
        raise ParameterError(f"structure: ground_influence must hold {n} finite values")
    return mass, stiffness, damping, r


def _matrix(structure: dict, name: str):
    value = structure[name]
    matrix = (
        sparse.csr_matrix(value, dtype=float)
        if sparse.issparse(value)
        else np.asarray(value, dtype=float)
    )
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise ParameterError(f"structure: {name} must be square, got shape {matrix.shape}")
    data = matrix.data if sparse.issparse(matrix) else matrix
    if not np.all(np.isfinite(data)):
        raise ParameterError(f"structure: {name} holds a non-finite entry")
    asymmetry = abs(matrix - matrix.T).max()
    if asymmetry > 1e-10 * max(abs(matrix).max(), 1e-300):
        raise ParameterError(f"structure: {name} must be symmetric (differs by {asymmetry!r})")
    return matrix


def _interior(mass, stiffness, interior, kept, modes):
    """Constraint modes -K_ii^-1 K_ib and the lowest fixed-interface modes (mass-normalised)
    with their eigenvalues: dense Cholesky and eigh, or sparse LU and shift-invert ARPACK."""
    singular = ParameterError(
        "the structure is not held by its boundary dofs (the interior's stiffness is "
        "singular: a mechanism or a free part); add a dof that restrains it to the boundary"
    )
    if not sparse.issparse(stiffness):
        ii, ib = np.ix_(interior, interior), np.ix_(interior, kept)
        try:
            factor = cho_factor(stiffness[ii])
        except np.linalg.LinAlgError:
            raise singular from None
        constraint = -cho_solve(factor, stiffness[ib])
        if not modes:
            return constraint, None, None
        values, vectors = eigh(stiffness[ii], mass[ii], subset_by_index=[0, modes - 1])
        return constraint, values, _signed(vectors)
    from scipy.sparse.linalg import eigsh, splu

    k_ii = stiffness[interior][:, interior].tocsc()
    m_ii = sparse.csr_matrix(mass)[interior][:, interior].tocsc()
    try:
        # symmetric ordering, no pivoting: K_ii is symmetric positive definite (measured on a
        # 4000-dof beam: 4e-6 on the static tip flexibility against 6e-5 with splu's default
        # and dense Cholesky, the matrix's conditioning, 1e14, being the limit)
        factor = splu(k_ii, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0)
    except RuntimeError:
        raise singular from None
    constraint = -factor.solve(stiffness[interior][:, kept].toarray())
    if not modes:
        return constraint, None, None
    if modes >= interior.size - 1:  # ARPACK needs k < n - 1: small enough to go dense
        values, vectors = eigh(k_ii.toarray(), m_ii.toarray(), subset_by_index=[0, modes - 1])
        return constraint, values, _signed(vectors)
    # a fixed start vector: ARPACK's default is random, and a config run again must repeat
    values, vectors = eigsh(k_ii, k=modes, M=m_ii, sigma=0.0, which="LM", v0=np.ones(interior.size))
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    vectors /= np.sqrt(np.einsum("ij,ij->j", vectors, m_ii @ vectors))
    return constraint, values, _signed(vectors)


def _signed(vectors):
    """Mode shapes with their largest entry positive (a convention: eigensolvers differ)."""
    largest = vectors[np.argmax(np.abs(vectors), axis=0), np.arange(vectors.shape[1])]
    return vectors * np.where(largest < 0.0, -1.0, 1.0)
