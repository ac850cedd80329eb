"""Matrix plants (Structure), the finite-element cantilever and Craig-Bampton reduction,
checked against closed forms: Euler-Bernoulli's cantilever frequencies and static tip
flexibility, Rayleigh damping's modal ratios, and what a reduction must keep exactly."""

import numpy as np
import pytest
from scipy.linalg import eigh

import fricdamp as fd
from fricdamp.errors import ParameterError

#: beta_r L of a clamped-free Euler-Bernoulli beam, the roots of cos(x) cosh(x) = -1
CANTILEVER_ROOTS = np.array([1.875104068711961, 4.694091132974175, 7.854757438237613])


def test_the_finite_element_cantilever_has_euler_bernoullis_frequencies():
    length, ei, rho_a = 0.8, 250.0, 1.7
    beam = fd.models.cantilever_beam(length, 24, ei, rho_a)
    exact = CANTILEVER_ROOTS**2 * np.sqrt(ei / rho_a) / length**2
    # cubic elements converge as h^4: 24 elements give the first three to 1e-5
    np.testing.assert_allclose(beam.natural_frequencies()[:3], exact, rtol=1e-5)
    tip = 2 * (24 - 1)
    flexibility = np.linalg.inv(beam.stiffness)[tip, tip]
    assert flexibility == pytest.approx(length**3 / (3 * ei), rel=1e-10)  # exact for cubics


def test_rayleigh_damping_gives_each_mode_its_ratio():
    beam = fd.models.cantilever_beam(1.0, 10, 1.0, 1.0)
    alpha, beta = 0.3, 2e-4
    structure = fd.Structure.rayleigh(beam.mass, beam.stiffness, alpha, beta)
    values, shapes = eigh(beam.stiffness, beam.mass)
    omega = np.sqrt(values)
    modal = np.diag(shapes.T @ structure.damping @ shapes)
    np.testing.assert_allclose(modal / (2 * omega), alpha / (2 * omega) + beta * omega / 2)


def test_modal_damping_gives_each_mode_its_ratio():
    beam = fd.models.cantilever_beam(1.0, 6, 1.0, 1.0)
    ratios = [0.01, 0.02, 0.05]
    structure = fd.Structure.modal(beam.mass, beam.stiffness, ratios)
    values, shapes = eigh(beam.stiffness, beam.mass)
    modal = shapes.T @ structure.damping @ shapes  # diagonal in the modes
    expected = np.zeros(beam.n_dof)
    expected[:3] = 2 * np.array(ratios) * np.sqrt(values[:3])
    np.testing.assert_allclose(modal, np.diag(expected), atol=1e-10 * expected.max())
    # the free-decay envelope of mode 1 from a simulation: exp(-zeta omega t)
    omega = np.sqrt(values[0])
    start = shapes[:, 0] * 1e-3
    result = fd.simulate(
        structure,
        fd.Jenkins(0.3, 1.0),
        fd.laws.Passive(0.0),
        None,
        dt=0.01,
        duration=20.0,
        x0=start,
    )
    modal_x = result.displacement @ (beam.mass @ shapes[:, 0])
    zeta, t = 0.01, result.time
    damped = omega * np.sqrt(1 - zeta**2)
    exact = (
        1e-3
        * np.exp(-zeta * omega * t)
        * (np.cos(damped * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(damped * t))
    )
    np.testing.assert_allclose(modal_x, exact, atol=1e-9 * 1e-3)
    with pytest.raises(ParameterError, match="damping_ratios must hold at most 12"):
        fd.Structure.modal(beam.mass, beam.stiffness, np.full(13, 0.01))


def test_a_full_reduction_keeps_every_frequency():
    beam = fd.models.cantilever_beam(1.0, 8, 3.0, 2.0)
    reduction = fd.craig_bampton(beam, [14, 6], modes=14)
    np.testing.assert_allclose(
        reduction.structure.natural_frequencies()[: beam.n_dof],
        beam.natural_frequencies(),
        rtol=1e-9,
    )


def test_a_reduction_bounds_the_frequencies_from_above_and_converges():
    beam = fd.models.cantilever_beam(1.0, 30, 1.0, 1.0)
    exact = beam.natural_frequencies()[:3]
    errors = []
    for modes in (1, 3, 6):
        reduced = fd.craig_bampton(beam, [58], modes).structure.natural_frequencies()[:3]
        assert np.all(reduced >= exact * (1 - 1e-12))  # a Rayleigh-Ritz basis
        errors.append(reduced[1] / exact[1] - 1)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4


def test_guyan_reduction_keeps_the_static_flexibility_of_the_boundary():
    beam = fd.models.cantilever_beam(1.0, 12, 5.0, 1.0)
    boundary = [22, 10]
    reduction = fd.craig_bampton(beam, boundary, modes=0)
    flexibility = np.linalg.inv(beam.stiffness)[np.ix_(boundary, boundary)]
    np.testing.assert_allclose(np.linalg.inv(reduction.structure.stiffness)[:2, :2], flexibility)


def test_the_reduced_model_moves_and_loads_with_its_support_as_the_full_one():
    beam = fd.models.cantilever_beam(1.0, 12, 5.0, 1.0, stiffness_coefficient=1e-3)
    reduction = fd.craig_bampton(beam, [22], modes=2)
    reduced = reduction.structure
    # a clamped root: the support's translation is not the tip's static response, so a
    # support-mode coordinate joins the basis
    assert reduced.n_dof == 1 + 2 + 1
    t = reduction.transformation
    np.testing.assert_allclose(t @ reduced.ground_influence, beam.ground_influence, atol=1e-14)
    np.testing.assert_allclose(
        reduced.mass @ reduced.ground_influence, t.T @ beam.mass @ beam.ground_influence
    )
    assert reduction.dof(22) == 0
    assert reduction.expand(np.eye(4)[0]) == pytest.approx(t[:, 0])


def test_structure_validation_names_the_problem():
    mass = np.eye(2)
    with pytest.raises(ParameterError, match="square"):
        fd.Structure(np.ones((2, 3)), np.eye(2))
    with pytest.raises(ParameterError, match="stiffness must be 2 x 2"):
        fd.Structure(mass, np.eye(3))
    with pytest.raises(ParameterError, match="symmetric"):
        fd.Structure(mass, [[2.0, 1.0], [0.0, 2.0]])
    with pytest.raises(ParameterError, match="mass must be positive definite"):
        fd.Structure([[1.0, 0.0], [0.0, 0.0]], np.eye(2))
    with pytest.raises(ParameterError, match="damping must be positive semi-definite"):
        fd.Structure(mass, np.eye(2), [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(ParameterError, match=r"stiffness\[0, 1\] must be finite"):
        fd.Structure(mass, [[1.0, np.nan], [np.nan, 1.0]])
    with pytest.raises(ParameterError, match="ground_influence must have 2"):
        fd.Structure(mass, np.eye(2), ground_influence=[1.0])
    # a free structure (rigid-body mode) is allowed: K semi-definite
    fd.Structure(mass, [[1.0, -1.0], [-1.0, 1.0]])


def test_reduction_validation_names_the_problem():
    beam = fd.models.cantilever_beam(1.0, 4, 1.0, 1.0)
    with pytest.raises(ParameterError, match="boundary must list distinct dofs"):
        fd.craig_bampton(beam, [2, 2], 1)
    with pytest.raises(ParameterError, match="boundary must list distinct dofs"):
        fd.craig_bampton(beam, [8], 1)
    with pytest.raises(ParameterError, match="modes must be at most 7"):
        fd.craig_bampton(beam, [6], 8)
    free = fd.Structure(np.eye(3), [[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    with pytest.raises(ParameterError, match="not held by its boundary"):
        fd.craig_bampton(fd.Structure(np.eye(3), np.diag([1.0, 0.0, 0.0])), [0], 1)
    fd.craig_bampton(free, [0], 1)  # a free chain held at one end: its interior is held
    with pytest.raises(ParameterError, match="not a boundary dof"):
        fd.craig_bampton(beam, [6], 1).dof(4)
    with pytest.raises(ParameterError, match="elements must be an integer"):
        fd.models.cantilever_beam(1.0, 0, 1.0, 1.0)


def test_a_sparse_model_reduces_as_the_dense_one():
    beam = fd.models.cantilever_beam(1.0, 12, 5.0, 1.0, stiffness_coefficient=1e-3)
    matrices = fd.models.cantilever_matrices(1.0, 12, 5.0, 1.0)
    model = {**matrices, "damping": 1e-3 * matrices["stiffness"]}
    dense = fd.craig_bampton(beam, [22, 10], 4)
    sparse = fd.craig_bampton(model, [22, 10], 4)
    np.testing.assert_allclose(sparse.interior_frequencies, dense.interior_frequencies, rtol=1e-9)
    np.testing.assert_allclose(
        sparse.structure.natural_frequencies(), dense.structure.natural_frequencies(), rtol=1e-9
    )
    # the same basis (mode shapes signed alike: their largest entry positive), so the same
    # reduced matrices
    scale = np.abs(dense.transformation).max()
    np.testing.assert_allclose(sparse.transformation, dense.transformation, atol=1e-9 * scale)
    for name in ("mass", "stiffness", "damping"):
        reduced = getattr(dense.structure, name)
        np.testing.assert_allclose(
            getattr(sparse.structure, name), reduced, atol=1e-9 * np.abs(reduced).max()
        )
    np.testing.assert_allclose(
        sparse.transformation @ sparse.structure.ground_influence,
        beam.ground_influence,
        atol=1e-12,
    )


def test_a_large_sparse_beam_reduces_to_euler_bernoullis_frequencies():
    # 4000 dofs: too many to hold densely at ease, quick to reduce sparsely (measured 3.6e-6,
    # 1.6e-6, 9.3e-6 with 12 modes: the 4000-dof stiffness matrix's conditioning, about
    # 1e13, bounds the first; 6 modes leave the third at 2.2e-4)
    length, ei, rho_a = 2.0, 30.0, 1.5
    matrices = fd.models.cantilever_matrices(length, 2000, ei, rho_a)
    reduction = fd.craig_bampton(matrices, [2 * 1999], 12)
    exact = CANTILEVER_ROOTS**2 * np.sqrt(ei / rho_a) / length**2
    np.testing.assert_allclose(reduction.structure.natural_frequencies()[:3], exact, rtol=2e-5)
    tip_flexibility = np.linalg.inv(reduction.structure.stiffness)[0, 0]
    # exact for cubic elements but for rounding: the stiffness matrix's condition number is
    # 1.4e14 (a solve K x = e_tip: dense Cholesky 5.5e-5 off, the sparse path's symmetric
    # ordering 4.5e-6), and the reduced stiffness T' K T cancels about ten digits at the tip
    # (K's tip entry 3.6e11 N/m against the 11.25 N/m left): 2.2e-5 off on session 20's
    # machine (an AMD EPYC; the same numpy 2.4.6 and scipy 1.17.1 as before, but OpenBLAS
    # picks its kernels by CPU), below 2e-5 on the machines before, so the bound is a
    # machine's rounding away from either
    assert tip_flexibility == pytest.approx(length**3 / (3 * ei), rel=1e-4)


def test_bad_sparse_models_are_refused_naming_the_problem():
    from scipy import sparse

    matrices = fd.models.cantilever_matrices(1.0, 4, 1.0, 1.0)
    with pytest.raises(ParameterError, match=r"missing keys \['stiffness'\]"):
        fd.craig_bampton({"mass": matrices["mass"]}, [6], 1)
    with pytest.raises(ParameterError, match=r"unknown keys \['colour'\]"):
        fd.craig_bampton({**matrices, "colour": 1}, [6], 1)
    lopsided = matrices["stiffness"].tolil()
    lopsided[0, 1] += 1.0
    with pytest.raises(ParameterError, match="stiffness must be symmetric"):
        fd.craig_bampton({**matrices, "stiffness": lopsided.tocsr()}, [6], 1)
    with pytest.raises(ParameterError, match="not held by its boundary"):
        fd.craig_bampton({**matrices, "stiffness": sparse.csr_matrix((8, 8))}, [6], 1)
    with pytest.raises(ParameterError, match="must be a Structure or a dict"):
        fd.craig_bampton([1, 2], [0], 0)
