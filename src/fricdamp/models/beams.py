"""A finite-element cantilever: the simplest continuous structure to put a damper on.

Euler-Bernoulli beam elements (cubic Hermite shape functions, consistent mass), clamped at
x = 0. A turbine blade's first bending modes, a robot link, a frame column: a model with
many coupled dofs and a non-diagonal mass matrix, to reduce with
:func:`fricdamp.models.craig_bampton` and damp at a chosen node.
"""

from __future__ import annotations

import numpy as np

from .._validate import non_negative, positive
from ..errors import ParameterError
from .plants import Structure


def cantilever_beam(
    length: float,
    elements: int,
    bending_stiffness: float,
    mass_per_length: float,
    stiffness_coefficient: float = 0.0,
) -> Structure:
    """A clamped-free beam of ``elements`` equal Euler-Bernoulli elements.

    Parameters
    ----------
    length : float
        Beam length L, m.
    elements : int
        Number of elements (>= 1); node k (1..elements) sits at x = k L / elements.
    bending_stiffness : float
        E I, N m^2.
    mass_per_length : float
        rho A, kg/m.
    stiffness_coefficient : float
        Stiffness-proportional damping C = beta K, beta in s (mode r's damping ratio beta
        omega_r / 2). Default 0.

    Returns
    -------
    Structure
        2 dofs per node: dof 2 (k - 1) is node k's deflection (m), dof 2 (k - 1) + 1 its
        rotation (rad); the tip's deflection is dof 2 (elements - 1). The ground influence
        is 1 on deflections and 0 on rotations (the clamp translating across the beam).
        For many elements, reduce the sparse matrices of :func:`cantilever_matrices`
        instead (see :func:`fricdamp.craig_bampton`).
    """
    model = cantilever_matrices(length, elements, bending_stiffness, mass_per_length)
    stiffness = model["stiffness"].toarray()
    beta = non_negative("stiffness_coefficient", stiffness_coefficient)
    return Structure(
        model["mass"].toarray(), stiffness, beta * stiffness, model["ground_influence"]
    )


def cantilever_matrices(
    length: float, elements: int, bending_stiffness: float, mass_per_length: float
) -> dict:
    """The clamped-free beam's matrices, sparse (scipy CSR), for models too large to hold
    densely: {"mass", "stiffness", "ground_influence"}, dofs as in :func:`cantilever_beam`."""
    from scipy import sparse

    length = positive("length", length)
    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) or elements < 1:
        raise ParameterError(f"elements must be an integer >= 1, got {elements!r}")
    ei = positive("bending_stiffness", bending_stiffness)
    rho_a = positive("mass_per_length", mass_per_length)
    h = length / elements
    # element matrices on [w1, theta1, w2, theta2] (e.g. Przemieniecki, Theory of Matrix
    # Structural Analysis, 1968)
    k_e = (ei / h**3) * np.array(
        [
            [12.0, 6 * h, -12.0, 6 * h],
            [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12.0, -6 * h, 12.0, -6 * h],
            [6 * h, 2 * h * h, -6 * h, 4 * h * h],
        ]
    )
    m_e = (rho_a * h / 420.0) * np.array(
        [
            [156.0, 22 * h, 54.0, -13 * h],
            [22 * h, 4 * h * h, 13 * h, -3 * h * h],
            [54.0, 13 * h, 156.0, -22 * h],
            [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
        ]
    )
    rows, columns = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    starts = 2 * np.arange(elements)
    row_index = (starts[:, None, None] + rows[None]).ravel()
    column_index = (starts[:, None, None] + columns[None]).ravel()
    size = 2 * (elements + 1)

    def assemble(element_matrix):
        values = np.broadcast_to(element_matrix, (elements, 4, 4)).ravel()
        full = sparse.coo_matrix((values, (row_index, column_index)), shape=(size, size))
        return full.tocsr()[2:, 2:]  # the clamp removes the root's deflection and rotation

    return {
        "mass": assemble(m_e),
        "stiffness": assemble(k_e),
        "ground_influence": np.tile([1.0, 0.0], elements),
    }
