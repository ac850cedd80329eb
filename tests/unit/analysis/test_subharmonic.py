"""Shooting on the n-period map: a subharmonic branch continued by Newton.

Case B (the smart spring) on the study's placeholder rig has a stable orbit of three
forcing periods near 0.81 omega_n and a one-period orbit near 0.83 omega_n; time marching
from rest finds both, and the checks below do not use the shooting code: the
engine's period map returns to the orbit after three periods and not before, marching
reaches the same orbit, and a perturbation decays as the reported multiplier says.
"""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.analysis.sweep import _next_start
from fricdamp.errors import ParameterError
from fricdamp.sim.engine import prepare
from fricdamp.studies.coelho2014 import Rig, laws

RIG = Rig()
LAW = laws(RIG)["case B"]
WN = RIG.natural_frequency


def _solve(ratio, **options):
    excitation = fd.Harmonic(RIG.force_amplitude, ratio * WN)
    return fd.steady_state(RIG.plant, RIG.contact, LAW, excitation, **options)


def _branch(solution):
    """A start as a sweep hands it on: this orbit, and before it one of the same order."""
    return dict(solution.state, order=solution.order, previous=dict(solution.state))


def _period_map(ratio):
    period = 2 * np.pi / (ratio * WN)
    excitation = fd.Harmonic(RIG.force_amplitude, ratio * WN)
    return prepare(RIG.plant, RIG.contact, LAW, excitation, dt=period / 100, duration=period)


def _packed(state):
    x, v, slider, law_state = state
    return np.concatenate((x, v, slider, law_state.ravel()))


@pytest.fixture(scope="module")
def three_period_start():
    marched = _solve(0.808, solver="marching")
    assert marched.converged and marched.order == 3
    return _branch(marched)


def test_shooting_continues_a_three_period_orbit(three_period_start):
    shot = _solve(0.810, start=three_period_start)
    marched = _solve(0.810, start=three_period_start, solver="marching")
    assert shot.solver == "shooting" and shot.converged and shot.order == 3
    assert marched.converged and marched.order == 3
    assert shot.periods_integrated < marched.periods_integrated / 2
    # the engine's one-period map: back after three periods, not after one or two
    scale = shot.amplitude[0]
    z = _packed(shot.state["state"])
    state = shot.state["state"]
    one_period = _period_map(0.810)
    changes = []
    for _ in range(3):
        state = one_period.final_state(*state)
        changes.append(np.max(np.abs(_packed(state) - z)[:3]) / scale)
    assert changes[0] > 1e-3 and changes[1] > 1e-3
    assert changes[2] < 1e-9
    # the same orbit as marching's (any of its three phases: peak, first harmonic, energy)
    assert shot.amplitude == pytest.approx(marched.amplitude, rel=1e-8)
    assert abs(shot.receptance[0] - marched.receptance[0]) <= 1e-8 * abs(marched.receptance[0])
    assert shot.energy_per_cycle == pytest.approx(marched.energy_per_cycle, rel=1e-8)
    assert shot.state["order"] == 3


def test_three_period_multiplier_matches_the_decay_of_a_perturbation(three_period_start):
    shot = _solve(0.810, start=three_period_start, fresh_monodromy=True)
    assert shot.monodromy == "finite-difference"
    multiplier = shot.floquet_multiplier
    assert 0.3 < multiplier < 0.95  # a stable orbit, perturbations decay but not at once
    x0, v0, slider, law_state = shot.state["state"]
    kick = 1e-4 * shot.amplitude[0]
    state = (x0 + kick, v0.copy(), slider.copy(), law_state.copy())
    one_period = _period_map(0.810)
    for _ in range(12):
        state = one_period.final_state(*state)
    deviation = max(abs(state[0][0] - x0[0]), abs(state[2][0] - slider[0])) / kick
    # four orbit periods: the dominant multiplier to the fourth power, to a factor 1.5
    assert multiplier**4 / 1.5 < deviation < 1.5 * multiplier**4


def test_an_orbit_of_fewer_periods_is_reported_with_its_order():
    # the one-period orbit at 0.828 omega_n handed on as a three-period branch (until
    # session 16 marching reported it so: its transient came back after three periods
    # within the tolerance while still shrinking; simulate's period ends over 3000
    # periods change by 8e-12 of the amplitude from one to the next)
    marched = _solve(0.828, solver="marching")
    assert marched.converged and marched.order == 1
    branch = dict(marched.state, order=3, previous=dict(marched.state, order=3))
    reduced = _solve(0.830, start=branch, fresh_monodromy=True)
    assert reduced.solver == "shooting" and reduced.converged and reduced.order == 1
    assert reduced.orbit.time.size == 101  # one period, sampled
    assert reduced.state["jacobian"] is None  # a three-period monodromy must not start P
    single = _solve(0.830, start=dict(marched.state, order=1), fresh_monodromy=True)
    assert single.order == 1 and single.solver == "shooting"
    assert abs(reduced.receptance[0] - single.receptance[0]) <= 1e-8 * abs(single.receptance[0])
    # the cube root of the three-period multiplier is the one-period one
    assert reduced.floquet_multiplier == pytest.approx(single.floquet_multiplier, rel=1e-4)


def test_shooting_only_reports_an_unconverged_subharmonic(three_period_start):
    # at 0.804 omega_n Newton on the three-period map from 0.808's orbit does not converge
    result = _solve(0.804, start=three_period_start, solver="shooting")
    assert result.solver == "shooting" and not result.converged and result.order == 3


def test_a_single_subharmonic_neighbour_is_marched_and_marching_ignores_order(
    three_period_start,
):
    alone = dict(three_period_start)
    del alone["previous"]
    auto = _solve(0.810, start=alone)
    assert auto.solver == "marching" and auto.order == 3
    marched = _solve(0.810, start=three_period_start, solver="marching")
    assert marched.solver == "marching"
    assert np.isnan(marched.floquet_multiplier)


@pytest.mark.parametrize("order", [0, 13, 2.0, True, "3"])
def test_a_bad_start_order_is_refused(three_period_start, order):
    with pytest.raises(ParameterError, match=r"start\['order'\]"):
        _solve(0.810, start=dict(three_period_start, order=order))


def test_sweep_continues_the_branch_by_shooting():
    ratios = np.array([0.806, 0.808, 0.810, 0.812, 0.814])
    options = dict(force_amplitude=RIG.force_amplitude, jobs=1, progress=False)
    auto = fd.frequency_sweep(RIG.plant, RIG.contact, LAW, ratios * WN, **options)
    marched = fd.frequency_sweep(
        RIG.plant, RIG.contact, LAW, ratios * WN, solver="marching", **options
    )
    assert auto.converged.all() and marched.converged.all()
    assert (auto.order == 3).all() and (marched.order == 3).all()
    # the first two points are marched (from rest, then after one subharmonic
    # neighbour); from the third on the branch is shot: finite multipliers below 1
    assert np.isnan(auto.floquet_multiplier[:2]).all()
    assert (auto.floquet_multiplier[2:] < 1.0).all()
    assert auto.periods_integrated[2:].sum() < marched.periods_integrated[2:].sum() / 2
    np.testing.assert_allclose(auto.amplitude, marched.amplitude, rtol=1e-8)
    np.testing.assert_allclose(auto.receptance, marched.receptance, rtol=1e-8)


def test_a_fixed_point_of_the_longer_map_is_solved_as_the_shorter_orbit():
    # the study's case B sweep, 120 points over 0.5-2 omega_n: point 25 is an orbit of
    # three periods, point 26 of one (until session 16 marching reported three); handed
    # on as a three-period branch, Newton at point 27 solves the three-period map and
    # lands on (or within the tolerance of) a one-period orbit, checked and if need be
    # solved on the one-period map; the answer is that orbit, labelled with one period
    omegas = np.linspace(0.5, 2.0, 120)[:28] * WN
    start, solutions = None, []
    for omega in omegas:
        solution = fd.steady_state(
            RIG.plant,
            RIG.contact,
            LAW,
            fd.Harmonic(RIG.force_amplitude, float(omega)),
            start=start,
            warmup_periods=0 if start else 3,
        )
        solutions.append(solution)
        point = {"converged": solution.converged, "order": solution.order}
        start = _next_start(start, solution.state, point)
        if len(solutions) == 27:
            # points 25 and 26 as a three-period branch
            start = dict(solution.state, order=3, previous=dict(solutions[25].state, order=3))
    assert [s.order for s in solutions[25:27]] == [3, 1]
    assert all(s.converged for s in solutions[25:27])
    assert solution.converged and solution.order == 1 and solution.solver == "shooting"
    assert np.isfinite(solution.floquet_multiplier)
    period = 2 * np.pi / omegas[-1]
    one_period = prepare(
        RIG.plant,
        RIG.contact,
        LAW,
        fd.Harmonic(RIG.force_amplitude, float(omegas[-1])),
        dt=period / 100,
        duration=period,
    )
    z = _packed(solution.state["state"])
    after = _packed(one_period.final_state(*solution.state["state"]))
    assert np.max(np.abs(after - z)[:3]) / solution.amplitude[0] < 1e-9


def test_sweep_figure_rings_the_subharmonic_points():
    import matplotlib

    matplotlib.use("Agg")
    ratios = np.array([0.700, 0.806, 0.808])
    sweep = fd.frequency_sweep(
        RIG.plant,
        RIG.contact,
        LAW,
        ratios * WN,
        force_amplitude=RIG.force_amplitude,
        jobs=1,
        progress=False,
    )
    figure = sweep.plot()
    rings = [line for line in figure.axes[0].lines if line.get_label().startswith("subharmonic")]
    assert len(rings) == 1
    marked = sweep.converged & (sweep.order > 1)
    assert marked.any()
    np.testing.assert_array_equal(rings[0].get_xdata(), sweep.omega[marked] / (2 * np.pi))
