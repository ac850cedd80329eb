"""steady_state refuses non-periodic or ambiguous excitation."""

import sys

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError

PLANT = fd.Oscillator(1.0, 100.0, 0.1)


def test_needs_one_harmonic_frequency():
    with pytest.raises(ParameterError, match="frequency"):
        fd.steady_state(
            PLANT,
            fd.Coulomb(0.1),
            fd.laws.Passive(1.0),
            [fd.Harmonic(1.0, 5.0), fd.Harmonic(1.0, 7.0)],
        )
    with pytest.raises(ParameterError, match="ForceSeries"):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.ForceSeries([0.0, 1.0], [0.0, 1.0])
        )
    with pytest.raises(ParameterError, match="steps_per_period"):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.Harmonic(1.0, 5.0), steps_per_period=2
        )


def test_continuation_from_a_neighbour_needs_fewer_periods():
    contact, law = fd.Jenkins(0.2, 200.0), fd.laws.Passive(2.0)
    first = fd.steady_state(PLANT, contact, law, fd.Harmonic(1.0, 9.0))
    near = fd.steady_state(
        PLANT, contact, law, fd.Harmonic(1.0, 9.05), start=first.state, warmup_periods=0
    )
    assert first.converged and near.converged
    assert near.periods_integrated <= first.periods_integrated
    assert np.isfinite(near.receptance[0])


def test_a_start_of_another_problem_is_refused_saying_so():
    # the message was the engine's "final_state needs x0, v0 ..." (or a bare KeyError)
    contact = fd.Jenkins(0.2, 200.0)
    first = fd.steady_state(PLANT, contact, fd.laws.PeakOptimal(), fd.Harmonic(1.0, 9.0))
    other = fd.Chain(masses=[1.0, 1.0], coupling_stiffness=[100.0], ground_stiffness=[100.0, 0.0])
    with pytest.raises(ParameterError, match=r"another problem: .*\(2,\)"):
        fd.steady_state(
            other, contact, fd.laws.PeakOptimal(), fd.Harmonic(1.0, 9.0), start=first.state
        )
    with pytest.raises(ParameterError, match=r"another problem: .*law memory \(1, 1\)"):
        fd.steady_state(
            PLANT, contact, fd.laws.Passive(1.0), fd.Harmonic(1.0, 9.0), start=first.state
        )
    with pytest.raises(ParameterError, match="SteadyState's .state"):
        fd.steady_state(PLANT, contact, fd.laws.Passive(1.0), fd.Harmonic(1.0, 9.0), start={"x": 0})


@pytest.mark.parametrize(
    "name, value", [("max_periods", -1), ("stagnation_periods", 2.5), ("max_newton", True)]
)
def test_period_budgets_must_be_counts(name, value):
    with pytest.raises(ParameterError, match=name):
        fd.steady_state(
            PLANT, fd.Coulomb(0.1), fd.laws.Passive(1.0), fd.Harmonic(1.0, 5.0), **{name: value}
        )


def test_marching_gives_up_after_the_stagnation_budget():
    # case B at resonance wanders without a periodic orbit (see test_sweep): marching stops
    # once the change has not halved for stagnation_periods periods
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    force = fd.Harmonic(1.0, 1.02 * rig.natural_frequency)
    runs = {
        budget: fd.steady_state(
            rig.plant,
            rig.contact,
            fd.laws.SmartSpring(),
            force,
            solver="marching",
            stagnation_periods=budget,
        )
        for budget in (50, 200)
    }
    assert not any(ss.converged for ss in runs.values())
    # warm-up (3), first map (1), the budget and the period that exceeds it, then the
    # window of the irregular response (20 periods by default)
    for budget, ss in runs.items():
        assert ss.orbit_periods == 20
        assert budget < ss.periods_integrated - ss.orbit_periods <= budget + 10


def test_where_shooting_fails_from_the_secant_prediction_it_tries_the_neighbours_orbit(
    monkeypatch,
):
    # the two-mass chain of the response-curve scan (chain 6) at 130.16 rad/s, continued
    # from its orbit at 128.35 rad/s: its stick pattern turns over between the two (stuck
    # 16 % and 58 % of the period), and on session 20's machine (the same libraries as
    # before, another CPU: OpenBLAS's kernels, the last bits) Newton and Anderson stalled at
    # 9.5e-6 from the secant predictor's start, then marching (multiplier 0.996) ran out of
    # its 2000 periods. Here the prediction is made hopeless for Newton alone
    # (Anderson off): 1000 times the neighbour's orbit (from 100 times Newton converges
    # within its 60 iterations since session 24; it stopped at 25 before). Newton fails from
    # it, and the retry from the neighbour's orbit reaches the orbit a solve from the
    # neighbour reaches
    steady = sys.modules["fricdamp.analysis.steady_state"]
    chain = fd.Chain(
        masses=[1.0, 0.40167611113586005],
        coupling_stiffness=[3706.202735393912],
        coupling_damping=[0.0],
        ground_stiffness=[1e4, 0.0],
        ground_damping=[2 * 0.001301497295786887 * 100.0, 0.0],
    )
    contact = fd.Jenkins(0.2, 170028.9373229776, dof=1)
    law = fd.laws.Passive(5.297411207043983)

    def solve(omega, **options):
        return fd.steady_state(
            chain, contact, law, fd.Harmonic(1.0, omega), steps_per_period=400, **options
        )

    neighbour = solve(128.3483378012233)
    direct = solve(130.16298958578017, start=neighbour.state, warmup_periods=0)
    assert neighbour.converged and direct.converged
    monkeypatch.setattr(steady, "ANDERSON_MAPS", 0)
    monkeypatch.setattr(
        steady,
        "_secant",
        lambda current, *args: tuple(
            np.array(a, dtype=float) * (1000.0 if i < 3 else 1.0) for i, a in enumerate(current)
        ),
    )
    start = dict(neighbour.state, previous={"state": neighbour.state["state"], "omega": 127.0})
    options = dict(start=start, warmup_periods=0, solver="shooting")
    monkeypatch.setattr(steady, "RETRY_UNEXTRAPOLATED", False)
    assert not solve(130.16298958578017, **options).converged
    monkeypatch.setattr(steady, "RETRY_UNEXTRAPOLATED", True)
    retried = solve(130.16298958578017, **options)
    assert retried.converged
    np.testing.assert_allclose(retried.receptance, direct.receptance, rtol=1e-6)
