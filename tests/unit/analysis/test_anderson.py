"""Anderson-accelerated iteration of the shooting map, where Newton fails.

The peak-based laws' period maps are piecewise smooth: a kink wherever a law decision
moves to the next of its samples. Newton's finite-difference Jacobians then describe the
piece they were taken on and its steps land on others; steady_state iterates the map with
Anderson's acceleration instead (one map per iterate, no derivatives) before it marches.
"""

import sys

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.studies.coelho2014 import Rig, laws

STEADY = sys.modules["fricdamp.analysis.steady_state"]
SWEEP = sys.modules["fricdamp.analysis.sweep"]


def _linear_map(size, seed):
    """A contractive, non-normal linear map z -> A z + b with slowly decaying iterates
    (spectral radius 0.99), its fixed point from the closed form (I - A)^-1 b."""
    rng = np.random.default_rng(seed)
    basis = rng.normal(size=(size, size))
    eigenvalues = np.linspace(-0.99, 0.99, size)
    matrix = basis @ np.diag(eigenvalues) @ np.linalg.inv(basis)
    offset = rng.normal(size=size)
    return matrix, offset, np.linalg.solve(np.eye(size) - matrix, offset)


def _iterate(period_map, size):
    """steady_state's Anderson iteration of period_map (plain arrays, unit scales) from
    zeros of the given size, to a tolerance of 1e-10: (z, state, image, residual vector,
    residual) of its best iterate."""
    start = np.zeros(size)
    return STEADY._anderson(
        period_map,
        start,
        start,
        period_map(start),
        np.ones(size),
        np.copy,
        lambda values, template: np.array(values),
        1e-10,
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_linear_map_is_solved_in_at_most_its_size_plus_one_maps(seed):
    # with full memory Anderson's type II iteration is GMRES on (I - A) z = b (Walker & Ni
    # 2011, SIAM J. Numer. Anal. 49(4), theorem 2.2): at most size + 1 maps past the first;
    # plain iteration needs about ln(1e-10) / ln(0.99) = 2300
    size = STEADY.ANDERSON_DEPTH - 1
    matrix, offset, fixed_point = _linear_map(size, seed)
    maps = []

    def period_map(state):
        maps.append(state)
        return matrix @ state + offset

    z, state, image, residual_vector, residual = _iterate(period_map, size)
    assert residual <= 1e-10
    assert len(maps) - 1 <= size + 1
    np.testing.assert_allclose(z, fixed_point, rtol=0, atol=1e-9 * np.max(np.abs(fixed_point)))
    np.testing.assert_allclose(residual_vector, image - z)


def test_a_failing_map_ends_the_iteration_with_the_best_iterate():
    # a trial the engine refuses (SimulationError) stops it; what comes back is the best
    # iterate so far, its residual measured
    calls = []

    def period_map(state):
        calls.append(state)
        if len(calls) > 3:
            raise fd.errors.SimulationError("refused")
        return 0.5 * state + 1.0

    z, _, image, _, residual = _iterate(period_map, 2)
    assert residual == pytest.approx(np.max(np.abs(image - z)))
    assert residual < 1.0  # better than the start's (1.0)


def test_case_c_above_resonance_is_shot_where_newton_alone_fails(monkeypatch):
    # the study's case C (800 law samples a period) at 1.45-1.55 omega_n: Newton from the
    # neighbour's orbit failed at three of these six points (measured, below); with the
    # Anderson stage every point is an orbit, stable by its finite-difference monodromy,
    # and the same orbit time marching reaches from the same start
    rig = Rig()
    law = laws(rig)["case C"]
    omegas = np.linspace(1.45, 1.55, 6) * rig.natural_frequency

    def sweep(solver, **options):
        return fd.frequency_sweep(
            rig.plant,
            rig.contact,
            law,
            omegas,
            force_amplitude=rig.force_amplitude,
            jobs=1,
            progress=False,
            solver=solver,
            steps_per_period=800,
            **options,
        )

    shot = sweep("shooting")
    assert shot.converged.all()
    assert np.all(shot.floquet_multiplier < 1.0)
    assert all(source == "finite-difference" or source == "broyden" for source in shot.monodromy)
    marched = sweep("marching")
    assert marched.converged.all()
    np.testing.assert_allclose(shot.amplitude, marched.amplitude, rtol=1e-7)
    np.testing.assert_allclose(shot.receptance, marched.receptance, rtol=1e-7)
    # and fewer periods than marching, the Newton attempts included
    assert shot.periods_integrated.sum() < marched.periods_integrated.sum()
    # a point after one that Anderson's iteration solved starts with it (Newton failing
    # first cost 238 periods over these six points instead of 170, measured): the same
    # orbits without that hint, in more periods
    original = SWEEP._next_start

    def without_hint(*args, **kwargs):
        start = original(*args, **kwargs)
        if start is not None:
            start.pop("anderson", None)
        return start

    monkeypatch.setattr(SWEEP, "_next_start", without_hint)
    unhinted = sweep("shooting")
    assert unhinted.converged.all()
    np.testing.assert_allclose(unhinted.amplitude, shot.amplitude, rtol=1e-9)
    assert shot.periods_integrated.sum() < unhinted.periods_integrated.sum()
    monkeypatch.setattr(STEADY, "ANDERSON_MAPS", 0)
    newton_alone = sweep("shooting")
    assert not newton_alone.converged.all()


def test_the_compiled_iteration_takes_the_python_loops_steps():
    # kernel.anderson (compiled laws) and _anderson (plain-Python laws, one map per Python
    # call) on the study's case C period map at 1.5 omega_n, from rest's first period: the
    # same iterates to the last bit, the same maps, the same best residual
    rig = Rig()
    law = laws(rig)["case C"]
    omega = 1.5 * rig.natural_frequency
    period = 2 * np.pi / omega
    problem = fd.sim.prepare(
        rig.plant,
        rig.contact,
        law,
        fd.Harmonic(rig.force_amplitude, omega),
        dt=period / 800,
        duration=period,
    )
    memory = (np.array([0, 0]), np.array([0, 1]))
    sliders = np.array([0])

    def pack_z(state):
        x, v, slider, law_state = state
        return np.concatenate((x, v, slider[sliders], law_state[memory]))

    def unpack_z(values, template):
        x, v, slider, law_state = (np.array(a, dtype=float) for a in template)
        x[:], v[:], slider[sliders], law_state[memory] = (
            values[:1],
            values[1:2],
            values[2:3],
            values[3:],
        )
        return x, v, slider, law_state

    maps = []

    def period_map(state):
        maps.append(1)
        return problem.final_state(*state)

    state = (np.zeros(1), np.zeros(1), np.zeros(1), problem.initial_law_state.copy())
    for _ in range(3):
        state = problem.final_state(*state)
    mapped = problem.final_state(*state)
    z = pack_z(state)
    scales = np.maximum(np.abs(z), 1e-6 * np.max(np.abs(z)))
    scales[3:] = np.max(np.abs(z[:1]))
    python = STEADY._anderson(period_map, z, state, mapped, scales, pack_z, unpack_z, 1e-10)
    compiled, compiled_maps, status = STEADY._compiled_anderson(
        problem.compiled_loops, z, state, mapped, scales, (sliders, *memory), 1e-10
    )
    assert status == 0 and compiled_maps == len(maps) > 5
    start_residual = np.max(np.abs(pack_z(mapped) - z) / scales)
    assert compiled[4] == python[4] <= 1e-10 < start_residual
    np.testing.assert_array_equal(compiled[0], python[0])
    for ours, theirs in zip(compiled[1] + compiled[2], python[1] + python[2], strict=True):
        np.testing.assert_array_equal(ours, theirs)


def test_a_neutral_direction_with_a_residual_along_it_is_not_extrapolated():
    # z -> R z + b with R a rotation by 1e-15 rad: a multiplier 1 (an undamped resonance,
    # where the map adds the same growth b every period) and no fixed point in exact
    # arithmetic; the rounded map has one near |b| / 1e-15. Anderson's least squares on
    # residual changes that are rounding alone must not extrapolate to it: every iterate
    # stays within the plain iteration's reach (|b| a map) and none is called an orbit
    angle = 1e-15
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    offset = np.array([1.0, 0.5])
    maps = []

    def period_map(state):
        maps.append(state)
        return rotation @ state + offset

    z, _, image, _, residual = _iterate(period_map, 2)
    reach = len(maps) * np.linalg.norm(offset)
    assert max(np.linalg.norm(state) for state in maps) <= 1.01 * reach
    assert residual == pytest.approx(np.max(np.abs(offset)), rel=1e-6)


@pytest.mark.parametrize("solver", ["auto", "shooting", "marching"])
def test_an_undamped_resonance_has_no_orbit(solver):
    # the free damper (N = 0) on an undamped oscillator driven at its natural frequency:
    # x grows as F0 t sin(omega t) / (2 m omega), pi F0 / k a period, without end. Every
    # solver reports no periodic orbit, and the response it describes is within that
    # growth over the periods it integrated (before the fix, auto's Anderson stage
    # extrapolated to a fixed point of the rounded map at 3e13 m, which marching then
    # accepted as converged)
    stiffness = (2 * np.pi) ** 2
    plant = fd.Oscillator(mass=1.0, stiffness=stiffness, damping=0.0)
    damper = fd.Jenkins(friction_coefficient=0.2, tangential_stiffness=80.0)
    result = fd.steady_state(
        plant,
        damper,
        fd.laws.Passive(0.0),
        fd.Harmonic(1.0, np.sqrt(stiffness)),
        steps_per_period=100,
        solver=solver,
    )
    assert not result.converged
    growth = np.pi * 1.0 / stiffness
    assert result.amplitude[0] <= 1.01 * growth * (result.periods_integrated + 1)
