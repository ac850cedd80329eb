"""Response curves by arclength continuation, against results they did not produce:
Griffin's describing function (one harmonic), the linear receptance and the linear
oscillator's Floquet multipliers, the slip-onset amplitude mu N / kt, exact frequency sweeps
in both directions, and a curve whose fold is known."""

import numpy as np
import pytest
from conftest import jenkins_describing_function, linear_receptance

import fricdamp as fd
from fricdamp.analysis.harmonic_balance import _problem
from fricdamp.analysis.response_curve import _exact_orbit, _folds
from fricdamp.errors import ParameterError, SimulationError

MASS, STIFFNESS = 1.0, 2.5e4
WN = np.sqrt(STIFFNESS / MASS)
KT = 2 * STIFFNESS


def plant(zeta):
    return fd.Oscillator(MASS, STIFFNESS, 2 * zeta * np.sqrt(STIFFNESS * MASS))


def _two_mass_chain(mass, coupling, zeta):
    """The scans' chain: 1 kg on a 1e4 N/m ground spring damped at zeta, a second mass
    coupled to it (benchmarks/response_curve_scan.py)."""
    return fd.Chain(
        masses=[1.0, mass],
        coupling_stiffness=[coupling],
        coupling_damping=[0.0],
        ground_stiffness=[1e4, 0.0],
        ground_damping=[2 * zeta * np.sqrt(1e4), 0.0],
    )


def _scanned_curve(chain, contact, normal_force, omega_range, excitation_dof=0):
    """A scan's response curve: H = 9, a 1 N force, no stability."""
    return fd.analysis.response_curve(
        chain,
        contact,
        normal_force,
        omega_range,
        force_amplitude=1.0,
        excitation_dof=excitation_dof,
        harmonics=9,
        stability=False,
    )


def _exact_sweep(chain, contact, normal_force, omegas, excitation_dof=0, direction="up"):
    """Exact steady states stepped through omegas (400 steps a period, jobs = 1)."""
    return fd.frequency_sweep(
        chain,
        contact,
        fd.laws.Passive(normal_force),
        omegas,
        force_amplitude=1.0,
        excitation_dof=excitation_dof,
        direction=direction,
        jobs=1,
        progress=False,
        steps_per_period=400,
    )


def test_one_harmonic_curve_satisfies_the_describing_function():
    # with H = 1 every point solves |k - m w^2 + i c w + D(X)| X = F0, D Griffin's
    # equivalent stiffness + i damping of the Jenkins element at amplitude X
    oscillator = plant(0.01)
    limit = 0.2 * 6.0
    curve = fd.analysis.response_curve(
        oscillator,
        fd.Jenkins(0.2, KT),
        6.0,
        (0.6 * WN, 1.9 * WN),
        force_amplitude=1.0,
        harmonics=1,
        samples=2048,
        stability=False,
    )
    assert curve.status.startswith("left the range")
    assert curve.omega[0] == pytest.approx(0.6 * WN) and curve.omega[-1] == pytest.approx(1.9 * WN)
    assert curve.balance.converged.all()
    amplitude = np.abs(curve.balance.receptance)  # X / F0
    stuck = slipping = 0
    for omega, x in zip(curve.omega, amplitude, strict=True):
        describing = jenkins_describing_function(x, KT, limit)
        dynamic = STIFFNESS - MASS * omega**2 + 1j * oscillator.damping * omega + describing
        # the loop integrated exactly: to the corrector's tolerance (the sampled AFT before
        # session 19: about 5e-6 at 2048 samples)
        assert abs(dynamic) * x == pytest.approx(1.0, rel=1e-9)
        stuck += x <= limit / KT
        slipping += x > limit / KT
    assert stuck > 3 and slipping > 10
    # single-valued: the frequency grows along the whole curve, no fold
    assert (curve.omega_slope > 0).all() and curve.fold_omega.size == 0
    assert not np.isfinite(curve.floquet_multiplier).any()


def test_a_resonance_thousands_of_times_the_start_amplitude_is_traced_in_few_points():
    # zeta 1e-4 and a damper slipping from the start (mu N = 0.015 N of F0 = 1 N): the peak
    # is about 2500 times the start's amplitude. With the amplitude scale fixed at the
    # start's, 3000 points did not reach the peak's far side; it follows the curve now.
    # Every point still satisfies Griffin's describing function, and the peak is the
    # first-harmonic closed form X = (F0 - 4 mu N / pi) / (c omega_n) of a slipping damper
    zeta, normal_force = 1e-4, 0.05
    oscillator = plant(zeta)
    limit = 0.3 * normal_force
    curve = fd.analysis.response_curve(
        oscillator,
        fd.Jenkins(0.3, KT),
        normal_force,
        (0.5 * WN, 1.5 * WN),
        force_amplitude=1.0,
        harmonics=1,
        samples=2048,
        stability=False,
        max_points=400,
    )
    assert curve.status.startswith("left the range at")
    assert curve.omega[-1] == pytest.approx(1.5 * WN)
    amplitude = np.abs(curve.balance.receptance)
    assert amplitude.max() / amplitude[0] > 2000
    for omega, x in zip(curve.omega, amplitude, strict=True):
        describing = jenkins_describing_function(x, KT, limit)
        dynamic = STIFFNESS - MASS * omega**2 + 1j * oscillator.damping * omega + describing
        assert abs(dynamic) * x == pytest.approx(1.0, rel=3e-5)
    peak = (1.0 - 4 * limit / np.pi) / (oscillator.damping * WN)
    # the curve's points straddle the peak: the largest within 0.1 % of it
    assert amplitude.max() == pytest.approx(peak, rel=1e-3)
    assert amplitude.max() <= peak * (1 + 1e-4)


def test_free_damper_curve_is_the_linear_receptance_with_its_floquet_multipliers():
    # N = 0: the linear oscillator; its Floquet multipliers are |exp(lambda T)| =
    # exp(-zeta omega_n 2 pi / omega) (the free slider's direction, multiplier 1, left out)
    zeta = 0.01
    oscillator = plant(zeta)
    curve = fd.analysis.response_curve(
        oscillator,
        fd.Jenkins(0.2, KT),
        0.0,
        (0.5 * WN, 1.5 * WN),
        force_amplitude=1.0,
        harmonics=3,
    )
    expected = linear_receptance(MASS, STIFFNESS, oscillator.damping, curve.omega)
    np.testing.assert_allclose(curve.balance.receptance, expected, rtol=1e-9)
    np.testing.assert_allclose(curve.exact_response, expected, rtol=1e-8)
    decay = np.exp(-zeta * WN * 2 * np.pi / curve.omega)
    np.testing.assert_allclose(curve.floquet_multiplier, decay, rtol=1e-4)
    assert curve.stable.all()
    # the steps follow the curve, not the frequency: within 5 % of omega_n (a tenth of
    # the range) lie most points (65 % measured; a uniform grid would put 10 % there)
    near = np.abs(curve.omega / WN - 1) < 0.05
    assert near.mean() > 0.5


def test_stuck_branch_ends_in_a_corner_at_the_slip_onset_and_the_exact_orbits_agree():
    # light damping, N = 8 N: stuck (the linear k + kt system) until the damper's
    # deformation reaches mu N / kt, where slip begins and the curve turns at an angle
    zeta = 0.002
    limit = 0.2 * 8.0
    curve = fd.analysis.response_curve(
        plant(zeta),
        fd.Jenkins(0.2, KT),
        8.0,
        (0.8 * WN, 1.6 * WN),
        force_amplitude=1.0,
        harmonics=5,
    )
    assert curve.parameters["corners"] >= 1
    stick = curve.balance.stick_fraction[:, 0]
    stuck = stick == 1.0
    first_slip = int(np.argmin(stuck))
    assert stuck[:first_slip].all() and first_slip > 3
    # stuck while the deformation stays within mu N / kt (the curve's sliders centred),
    # slipping beyond
    assert (curve.amplitude[:first_slip] <= limit / KT * (1 + 1e-9)).all()
    assert curve.amplitude[first_slip] > limit / KT
    # on the stuck branch: the stuck oscillator's multipliers exp(-zeta omega_n T) (the
    # mass and dashpot are the same, only the stiffness grows), and its receptance
    omega = curve.omega[:first_slip]
    np.testing.assert_allclose(
        curve.floquet_multiplier[:first_slip], np.exp(-zeta * WN * 2 * np.pi / omega), rtol=1e-4
    )
    stuck_receptance = linear_receptance(MASS, STIFFNESS + KT, 2 * zeta * WN * MASS, omega)
    np.testing.assert_allclose(curve.exact_response[:first_slip], stuck_receptance, rtol=1e-8)
    # every exact orbit is stable and within the truncation of the balance (H = 5)
    assert curve.stable.all()
    np.testing.assert_allclose(curve.exact_amplitude, curve.amplitude, rtol=5e-3)
    assert (curve.omega_slope > 0).all() and curve.fold_omega.size == 0


def test_sweeps_in_both_directions_meet_the_single_valued_curve():
    # the band where up and down sweeps differ in max |x| (tests/unit/analysis/test_sweep.py):
    # the continued curve has no fold there, and both sweeps' receptances are the curve's
    # exact orbits (their max |x| differs: stuck orbits form a family of offsets)
    oscillator = plant(0.002)
    contact = fd.Jenkins(0.2, KT)
    curve = fd.analysis.response_curve(
        oscillator, contact, 8.0, (1.2 * WN, 1.4 * WN), force_amplitude=1.0, harmonics=5
    )
    assert (curve.omega_slope > 0).all()
    sweep = fd.frequency_sweep(
        oscillator,
        contact,
        fd.laws.Passive(8.0),
        curve.omega,
        force_amplitude=1.0,
        direction="both",
        jobs=1,
        progress=False,
    )
    assert sweep.converged.all() and sweep.down.converged.all()
    np.testing.assert_allclose(sweep.receptance, curve.exact_response, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(sweep.down.receptance, curve.exact_response, rtol=1e-6, atol=1e-12)


def test_fold_is_located_on_a_curve_that_turns_back():
    # omega(s) = 1 - (s - 0.37)^2 along the arclength s: a fold at omega = 1 between the
    # points at s = 0.2 and 0.4; the parabola through three points is exact for it
    s = np.array([0.0, 0.2, 0.4, 0.6])
    omegas = 1 - (s - 0.37) ** 2
    amplitudes = 2.0 * s
    index, omega, amplitude = _folds(s, omegas, amplitudes)
    assert index.tolist() == [1]
    assert omega[0] == pytest.approx(1.0, abs=1e-14)
    assert amplitude[0] == pytest.approx(0.74, abs=1e-12)  # 2 s at s = 0.37
    # an S of no width (the frequency turns back and forth within 1e-9): no fold
    s = np.array([0.0, 1.0, 1.0 + 1e-6, 1.0 + 2e-6, 2.0])
    omegas = np.array([1.0, 2.0, 2.0 - 1e-9, 2.0, 3.0])
    index, omega, _ = _folds(s, omegas, s)
    assert index.size == 0 and omega.size == 0
    # the frequency going on through a kink: no fold, whatever a tangent there says
    index, _, _ = _folds(s, np.array([1.0, 2.0, 2.1, 2.2, 3.0]), s)
    assert index.size == 0


def test_curve_saves_plots_and_refuses_bad_input(tmp_path):
    oscillator = plant(0.01)
    contact = fd.Jenkins(0.2, KT)
    curve = fd.analysis.response_curve(
        oscillator, contact, 2.0, (1.2 * WN, 0.9 * WN), force_amplitude=1.0, harmonics=1
    )
    # continued downwards from the first frequency
    assert curve.omega[0] == pytest.approx(1.2 * WN) and curve.omega[-1] == pytest.approx(0.9 * WN)
    assert (curve.omega_slope < 0).all()
    path = curve.save(tmp_path / "curve")
    lines = path.read_text().splitlines()
    assert path.suffix == ".csv" and len(lines) == curve.omega.size + 1
    assert lines[0].startswith("arclength (1),omega (rad/s)")
    figure = curve.plot()
    assert figure.axes[0].get_xlabel() == "frequency (Hz)"
    for bad in ((1.0, 1.0), (0.0, 100.0), (100.0,), "fast"):
        with pytest.raises(ParameterError, match="omega_range"):
            fd.analysis.response_curve(
                oscillator, contact, 2.0, bad, force_amplitude=1.0, harmonics=1
            )
    with pytest.raises(ParameterError, match="max_points"):
        fd.analysis.response_curve(
            oscillator, contact, 2.0, (100, 200), force_amplitude=1.0, harmonics=1, max_points=1
        )
    with pytest.raises(ParameterError, match="exactly one of force_amplitude"):
        fd.analysis.response_curve(oscillator, contact, 2.0, (100, 200), harmonics=1)
    with pytest.raises(ParameterError, match="Jenkins"):
        fd.analysis.response_curve(
            oscillator, fd.Coulomb(0.2), 2.0, (100, 200), force_amplitude=1.0, harmonics=1
        )
    with pytest.raises(ParameterError, match="stability must be True or False"):
        fd.analysis.response_curve(
            oscillator, contact, 2.0, (100, 200), force_amplitude=1.0, harmonics=1, stability=1
        )
    # a tolerance no solve can meet: the start frequency fails, saying by how much
    with pytest.raises(SimulationError, match="start frequency 100 rad/s .residual .* 1e-300"):
        fd.analysis.response_curve(
            oscillator, contact, 2.0, (100, 200), force_amplitude=1.0, harmonics=1, tolerance=1e-300
        )
    short = fd.analysis.response_curve(
        oscillator, contact, 2.0, (100, 200), force_amplitude=1.0, harmonics=1, max_points=3
    )
    assert short.omega.size == 3 and "max_points" in short.status


def test_harmonic_balance_recovers_where_hybrj_alone_stalls():
    # 0.5 omega_n, N = 2 N, H = 3, light damping: hybrj from the stuck start stalled at a
    # residual of 0.32 F0; from the lifted one-harmonic solution it converges, and the
    # balance meets the exact steady state to its truncation
    oscillator = plant(0.002)
    omega = 0.5 * WN
    balance = fd.analysis.harmonic_balance(
        oscillator, fd.Jenkins(0.2, KT), 2.0, [omega], force_amplitude=1.0, harmonics=3
    )
    assert balance.converged.all()
    exact = fd.steady_state(
        oscillator, fd.Jenkins(0.2, KT), fd.laws.Passive(2.0), fd.Harmonic(1.0, omega)
    )
    assert exact.converged
    assert abs(balance.receptance[0] - exact.receptance[0]) < 3e-2 * abs(exact.receptance[0])


def test_base_motion_curve_meets_the_transmissibility_of_exact_sweeps():
    # support motion: with N = 0 the linear transmissibility (k + i c w) / (k - m w^2 +
    # i c w); with N = 2 N the exact orbits shot from the balance are the sweep's
    oscillator = plant(0.01)
    contact = fd.Jenkins(0.2, KT)
    free = fd.analysis.response_curve(
        oscillator, contact, 0.0, (0.6 * WN, 1.4 * WN), base_amplitude=4e-5, harmonics=3
    )
    w = free.omega
    c = oscillator.damping
    expected = (STIFFNESS + 1j * c * w) / (STIFFNESS - MASS * w**2 + 1j * c * w)
    np.testing.assert_allclose(free.balance.transmissibility, expected, rtol=1e-9)
    np.testing.assert_allclose(free.exact_response, expected, rtol=1e-8)
    curve = fd.analysis.response_curve(
        oscillator, contact, 2.0, (0.6 * WN, 1.6 * WN), base_amplitude=4e-5, harmonics=7
    )
    assert curve.stable.all() and curve.fold_omega.size == 0
    sweep = fd.frequency_sweep(
        oscillator,
        contact,
        fd.laws.Passive(2.0),
        curve.omega,
        base_amplitude=4e-5,
        jobs=1,
        progress=False,
    )
    assert sweep.converged.all()
    np.testing.assert_allclose(sweep.transmissibility, curve.exact_response, rtol=1e-6)
    # the balance with 7 harmonics against the exact orbits: its truncation
    np.testing.assert_allclose(curve.balance.transmissibility, curve.exact_response, rtol=2e-2)


def test_curve_goes_on_past_a_corner_instead_of_back_along_itself():
    # a tuned mass (5 % of the primary) held to ground by the damper: at the slip onset
    # near 0.904 omega_n the curve turns a corner. Oriented by the old tangent the path
    # ran back down the stuck branch to the start frequency (session 15, before the
    # chord orientation); it goes on to the end frequency, single-valued
    ratio = 0.05
    tuned = ratio * STIFFNESS / (1 + ratio) ** 2
    chain = fd.Chain(
        [MASS, ratio * MASS],
        coupling_stiffness=[tuned],
        coupling_damping=[2 * 0.002 * np.sqrt(tuned * ratio * MASS)],
        ground_stiffness=[STIFFNESS, 0.0],
        ground_damping=[2 * 0.002 * np.sqrt(STIFFNESS * MASS), 0.0],
    )
    curve = fd.analysis.response_curve(
        chain,
        fd.Jenkins(0.2, 0.5 * STIFFNESS, dof=1),
        1.0,
        (0.5 * WN, 2.5 * WN),
        force_amplitude=1.0,
        harmonics=3,
        stability=False,
    )
    assert curve.status.startswith("left the range at 395.")
    assert curve.omega[-1] == pytest.approx(2.5 * WN)
    assert curve.parameters["corners"] >= 1 and curve.fold_omega.size == 0
    assert curve.balance.converged.all()
    # the primary's receptance against exact steady states at points on both sides of
    # the onset, to the balance's truncation (the worst, at 0.927 omega_n: 5.8e-2 with
    # H = 3, 5.2e-3 with 5, 1.8e-4 with 9; the sampled AFT before session 19 read 3.7e-2
    # with H = 3 at 0.932)
    for index in np.linspace(0, curve.omega.size - 1, 6).astype(int):
        omega = curve.omega[index]
        exact = fd.steady_state(
            chain,
            fd.Jenkins(0.2, 0.5 * STIFFNESS, dof=1),
            fd.laws.Passive(1.0),
            fd.Harmonic(1.0, omega),
        )
        assert exact.converged
        expected = exact.receptance[0]
        assert abs(curve.balance.receptance[index] - expected) < 8e-2 * abs(expected)


def test_exact_orbit_is_polished_where_marching_from_the_balance_stalls():
    # at the resonance of examples/response_curves.py's N = 2 N curve (0.2 % damping, H = 7)
    # Newton from the balance's orbit stalls (1.4e-5) and marching from it stops 1e-9 short
    # of the orbit (multiplier 0.987): until session 16 the point was left NaN. Shooting
    # from where marching ends reaches the orbit that steady_state finds from rest
    oscillator = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.002)
    contact = fd.Jenkins(0.2, KT)
    omega = 1.00011 * WN
    problem = _problem(
        oscillator,
        contact,
        2.0,
        force_amplitude=1.0,
        base_amplitude=None,
        harmonics=7,
        samples=None,
        excitation_dof=0,
        dof=0,
        omegas=np.array([0.6 * WN, 1.9 * WN]),
    )
    balance, _ = problem.solve(omega, problem.linear_start(omega), 1e-10)
    multiplier, amplitude, receptance = _exact_orbit(problem, balance, omega, 200, 1e-10)
    from_rest = fd.steady_state(
        oscillator,
        contact,
        fd.laws.Passive(2.0),
        fd.Harmonic(1.0, omega),
        steps_per_period=200,
        fresh_monodromy=True,
    )
    assert from_rest.converged
    assert receptance == pytest.approx(from_rest.receptance[0], rel=1e-8)
    assert amplitude == pytest.approx(from_rest.amplitude[0], rel=1e-8)
    assert multiplier == pytest.approx(from_rest.floquet_multiplier, rel=1e-6)


@pytest.mark.parametrize(
    "mass, coupling, tangential, zeta, normal_force, between, around",
    [
        # past the sharp second resonance (357 rad/s) the path landed below it (360 -> 349
        # rad/s: a steady turn of 0.5 rad read as a corner) and climbed the peak again
        (0.47101707768969175, 39738.50358253846, 65491.362511822335, 0.0014945465368931062,
         0.8303265487616529, False, (345.0, 365.0)),
        # past the first (97 rad/s) a step grown on the peak's amplitudes spanned hundreds
        # of rad/s along the frequency and the corrector landed back at 75 rad/s
        (0.06249482720134072, 35405.17927573914, 51076.0454801528, 0.005287203471590184,
         10.137022322289518, True, (90.0, 110.0)),
        # a smooth step (small turn, both tangents rising) from 110.7 back to 96 rad/s
        (0.763262754934961, 883.9540611529475, 9786.79306464592, 0.0005100021108915251,
         1.1297231689202476, None, (95.0, 112.0)),
    ],
)  # fmt: skip
def test_curve_does_not_jump_back_below_a_sharp_resonance(
    mass, coupling, tangential, zeta, normal_force, between, around
):
    # two-mass chains (damping on the first mass only) from a random scan (parameters in
    # full), driven on the first mass through both modes: each jump read as two folds
    # that are not there. Exact sweeps up and down agree there, and the curve's
    # frequencies only rise
    chain = _two_mass_chain(mass, coupling, zeta)
    # between the masses (True), grounding the first (False) or the second (None)
    contact = {
        True: fd.Jenkins(0.2, tangential, dof=1, other_dof=0),
        False: fd.Jenkins(0.2, tangential, dof=0),
        None: fd.Jenkins(0.2, tangential, dof=1),
    }[between]
    stiffness = np.array([[1e4 + coupling, -coupling], [-coupling, coupling]])
    modes = np.sqrt(np.linalg.eigvals(stiffness / np.array([[1.0], [mass]])).real)
    top = min(1.5 * np.sqrt((1e4 + coupling + tangential) / min(mass, 1.0)), 6 * modes.max())
    curve = _scanned_curve(chain, contact, normal_force, (0.5 * modes.min(), top))
    assert curve.status.startswith(f"left the range at {top:g}")
    assert curve.fold_omega.size == 0 and (np.diff(curve.omega) > 0).all()
    sweep = fd.frequency_sweep(
        chain,
        contact,
        fd.laws.Passive(normal_force),
        np.linspace(*around, 11),
        force_amplitude=1.0,
        direction="both",
        jobs=1,
        progress=False,
    )
    # (one exact point of the second chain, 100 rad/s, does not converge either way)
    assert sweep.converged.sum() >= 10 and sweep.down.converged.sum() >= 10
    assert sweep.coexisting_responses(tolerance=1e-6) == []


def test_a_corner_sharper_than_a_right_angle_is_turned_and_the_way_on_is_the_curve():
    # a two-mass chain of the session-17 scan (damper grounding the first mass): at
    # 46.398 rad/s the tangent beyond a kink is 99 degrees from the one before it, so no
    # corrector along the old tangent converges at any step (the curve stopped there; the
    # corrector cycled between the kink's two sides). Now the path goes on along the
    # tangent beyond, to the end of the range, frequencies rising; exact steady states
    # stepped up through the same frequencies meet it to the truncation's 1e-3
    chain = _two_mass_chain(0.13818350023307038, 1802.1811008130055, 0.002418588014425911)
    contact = fd.Jenkins(0.2, 9366.98162342633, dof=0)
    normal_force = 2.3005099785237286
    top = 587.1039537181993
    curve = _scanned_curve(chain, contact, normal_force, (43.40076742123066, top))
    assert curve.status.startswith(f"left the range at {top:g}")
    assert (np.diff(curve.omega) > 0).all() and curve.fold_omega.size == 0
    past = np.flatnonzero(curve.omega > 46.3981)
    chosen = np.r_[past[:12:3], past[np.searchsorted(curve.omega[past], [48.0, 59.0])]]
    sweep = _exact_sweep(chain, contact, normal_force, curve.omega[chosen])
    assert sweep.converged.all()
    np.testing.assert_allclose(
        np.abs(sweep.receptance / curve.balance.receptance[chosen] - 1), 0.0, atol=1e-3
    )


def test_a_point_no_step_gets_beyond_is_passed_by_a_fixed_frequency_solve():
    # a two-mass chain of the session-18 scan (benchmarks/response_curve_scan.py, seed
    # 2026, chain 6; the damper grounding the second mass): going up at 131.106 rad/s the
    # damper stops slipping and no step down to 1e-5 of the first converged (the curve
    # stopped there; with the sampled AFT of session 18 one of 288 samples slipped and the
    # Jacobian was singular to 6e-7; with the exact loops no step converges either). A
    # fixed-frequency solve 1e-5 further on lands on the stuck branch; the curve goes on to
    # the end of its range, and exact steady states meet it on both sides of the hop: past
    # it (stuck, linear) to rounding, before it (slipping) to the truncation's 1e-2
    # (measured 3.6e-3, 4.3e-3 and 6.3e-3 at 125-129 rad/s, 4.7e-5 and 1.2e-7 nearer the
    # onset)
    chain = _two_mass_chain(0.40167611113586005, 3706.202735393912, 0.001301497295786887)
    contact = fd.Jenkins(0.2, 170028.9373229776, dof=1)
    normal_force = 5.297411207043983
    top = 798.8911377026084
    curve = _scanned_curve(chain, contact, normal_force, (36.071170520561765, top))
    assert curve.status.startswith(f"left the range at {top:g}")
    assert curve.parameters["hops"] >= 1 and curve.fold_omega.size == 0
    # the hop lands 1e-5 on, stuck; before it the damper slips at a few samples
    hop = int(np.flatnonzero(curve.omega > 131.1065)[0])
    assert curve.balance.stick_fraction[hop, 0] == 1.0 > curve.balance.stick_fraction[hop - 1, 0]
    before = np.flatnonzero((curve.omega > 125.0) & (curve.omega < 131.09))
    around = np.r_[before[:: max(before.size // 4, 1)], hop : hop + 5]
    sweep = _exact_sweep(chain, contact, normal_force, curve.omega[around])
    assert sweep.converged.all()
    error = np.abs(sweep.receptance / curve.balance.receptance[around] - 1)
    stuck = curve.balance.stick_fraction[around, 0] == 1.0
    assert stuck.sum() == 5 and np.all(error[stuck] < 1e-9) and np.all(error[~stuck] < 1e-2)


def test_a_corner_does_not_turn_the_path_back_down_its_own_curve():
    # chain 9 of the session-18 scan (damper grounding the first mass, N = 0.1 N, driven on
    # the second): at 55.2 rad/s a kink of the sampled stick pattern (one sample) was
    # turned as a corner whose tangent beyond, oriented along the chord, carried the
    # frequency back; the path retraced its own curve down to the start frequency (a fold
    # marked at 55.21 rad/s; exact sweeps up and down there agree: no fold). A corner now
    # keeps the frequency going the way it went: the curve reaches the end, its frequencies
    # rising, and meets exact steady states around the old turn to the truncation's 1e-3
    chain = _two_mass_chain(0.26125407879162577, 15194.173789831266, 0.0017400054043774362)
    contact = fd.Jenkins(0.2, 26899.15665258245, dof=0)
    normal_force = 0.10103332560510722
    top = 669.8086953087741
    curve = _scanned_curve(chain, contact, normal_force, (43.83538728028629, top), 1)
    assert curve.status.startswith(f"left the range at {top:g}")
    assert (np.diff(curve.omega) > 0).all() and curve.fold_omega.size == 0
    around = np.flatnonzero((curve.omega > 50.0) & (curve.omega < 60.0))
    assert around.size >= 4
    sweep = _exact_sweep(chain, contact, normal_force, curve.omega[around], 1, "both")
    assert sweep.converged.all() and sweep.down.converged.all()
    assert sweep.coexisting_responses(tolerance=1e-6) == []
    np.testing.assert_allclose(
        np.abs(sweep.receptance / curve.balance.receptance[around] - 1), 0.0, atol=1e-3
    )


def test_a_steep_climb_is_traced_without_sample_kinks():
    # chain 38 of the session-18 scan (damper grounding the second mass, driven there): near
    # 437.6 rad/s the response climbs steeply (the curve's slope d ln|x| / d ln omega
    # reaches 4 000), which with the sampled AFT crossed a kink at every sample whose stick
    # flag changed (about 77 of them) and stopped the curve there. With the loops
    # integrated exactly the climb is smooth between a few real pattern changes: the curve
    # reaches the end of its range, frequencies rising, and meets exact steady states on
    # the lower part of the climb to 1e-5 (at its top the exact solver, stepped up through
    # the curve's frequencies at 400 steps a period, finds no periodic orbit)
    chain = _two_mass_chain(0.3829086554797175, 51873.475496871615, 0.0009187679086397126)
    contact = fd.Jenkins(0.2, 1091.0173920913471, dof=1)
    normal_force = 13.871874210306748
    top = 608.2631718356591
    curve = _scanned_curve(chain, contact, normal_force, (42.195145672892544, top), 1)
    assert curve.status.startswith(f"left the range at {top:g}")
    assert (np.diff(curve.omega) > 0).all() and curve.fold_omega.size == 0
    climb = np.flatnonzero((curve.omega > 437.0) & (curve.omega < 438.3))
    assert curve.amplitude[climb[-1]] > 1.5 * curve.amplitude[climb[0]]
    assert curve.omega[climb[-1]] < 1.003 * curve.omega[climb[0]]
    lower = climb[: climb.size // 2][::3]
    sweep = _exact_sweep(chain, contact, normal_force, curve.omega[lower], 1)
    assert sweep.converged.all()
    np.testing.assert_allclose(sweep.receptance, curve.balance.receptance[lower], rtol=1e-5)


def test_a_step_over_a_sharp_peak_to_its_far_flank_is_refused():
    # the 0.2 %-damped rig at N = 4 N, H = 7 (examples/response_curves.py): with the loops
    # integrated exactly the curve takes longer steps (63 points, 82 before), and one went
    # from 1.001 to 1.047 omega_n, over the peak to its far flank, whose tangent (nearly
    # parallel to the near flank's in scaled units) carried the path back up the peak to
    # 1.029: a fold marked where exact sweeps up and down agree. A step whose tangents carry
    # the frequency opposite ways may not move it further than the old tangent would: the
    # curve is single-valued, its frequencies rising, over its peak
    wn = np.sqrt(STIFFNESS / MASS)
    curve = fd.analysis.response_curve(
        plant(0.002),
        fd.Jenkins(0.2, KT),
        4.0,
        (0.6 * wn, 1.9 * wn),
        force_amplitude=1.0,
        harmonics=7,
        stability=False,
    )
    assert curve.status.startswith("left the range")
    assert curve.fold_omega.size == 0 and (np.diff(curve.omega) > 0).all()
    peak = int(np.argmax(curve.amplitude))
    assert 1.0 < curve.omega[peak] / wn < 1.05 and 0 < peak < curve.omega.size - 1
