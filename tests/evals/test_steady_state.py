"""Periodic steady state by shooting against closed forms and long time marching."""

import numpy as np
import pytest
from conftest import den_hartog_amplitude, linear_receptance, run_from_steady_state

import fricdamp as fd

MASS, STIFFNESS = 1.0, 2.5e4
DAMPING = 2 * 0.01 * np.sqrt(STIFFNESS * MASS)
KT = 2 * STIFFNESS
WN = np.sqrt(STIFFNESS / MASS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)


@pytest.mark.parametrize("ratio", [0.6, 1.0, 1.4])
def test_open_contact_gives_the_linear_receptance(ratio):
    omega = ratio * WN
    ss = fd.steady_state(PLANT, fd.Jenkins(0.2, KT), fd.laws.Passive(0.0), fd.Harmonic(1.0, omega))
    assert ss.converged and ss.solver == "shooting"
    # a lightly damped transient (zeta = 1%) would need hundreds of periods to die
    assert ss.periods_integrated < 30
    expected = linear_receptance(MASS, STIFFNESS, DAMPING, omega)
    assert abs(ss.receptance[0] - expected) <= 1e-9 * abs(expected)


@pytest.mark.parametrize("ratio", [1.2, np.sqrt(3.0), 2.0])
def test_stuck_damper_moves_the_resonance_to_k_plus_kt(ratio):
    omega = ratio * WN
    ss = fd.steady_state(PLANT, fd.Jenkins(0.2, KT), fd.laws.Passive(1e9), fd.Harmonic(1.0, omega))
    assert ss.converged and ss.stick_fraction[0] == pytest.approx(1.0, abs=1e-12)
    expected = linear_receptance(MASS, STIFFNESS + KT, DAMPING, omega)
    assert abs(ss.receptance[0] - expected) <= 1e-9 * abs(expected)


@pytest.mark.parametrize("solver", ["auto", "marching"])
def test_a_coulomb_contact_that_holds_the_mass_is_a_steady_state_at_rest(solver):
    # F0 <= mu N: friction holds the mass at rest for ever (the needed force is the forcing
    # itself), so the steady state is x = 0. Its rounding noise (about 1e-21 m here) was
    # once measured against the orbit's own size: residual 0.27, 'not converged' at every
    # frequency after 300 periods
    plant = fd.Oscillator(3.7255, 284.746, 1.5179)
    contact, law = fd.Coulomb(0.159186), fd.laws.Passive(2.95357)  # mu N = 0.470 N
    force = 0.245592
    omegas = np.array([0.5, 1.0, 1.95189]) * np.sqrt(plant.stiffness / plant.mass)
    for omega in omegas:
        ss = fd.steady_state(
            plant, contact, law, fd.Harmonic(force, omega), steps_per_period=200, solver=solver
        )
        assert ss.converged and ss.solver == ("marching" if solver == "marching" else "shooting")
        assert ss.periods_integrated <= 10
        # never above 1 (the summed stuck pieces gave 1 + 3e-15 at 0.5 omega_n once)
        assert 1.0 - 1e-12 <= ss.stick_fraction[0] <= 1.0
        assert ss.amplitude[0] <= 1e-15 * force / plant.stiffness
    sweep = fd.frequency_sweep(
        plant,
        contact,
        law,
        omegas,
        force_amplitude=force,
        jobs=1,
        progress=False,
        steps_per_period=200,
        solver=solver,
    )
    assert sweep.converged.all()
    assert np.all(np.abs(sweep.receptance) <= 1e-15 / plant.stiffness)


def test_a_shot_orbit_is_periodic_in_the_whole_law_state():
    # shooting perturbs the law's continuous memory; the peak detector's direction rides
    # along from the first iterate. From rest it was stale here: a fixed point of z that the
    # second period left by 1.4e-4 of the amplitude (every perturbation too), beside the
    # real attractor. Checked by running the returned state on for several periods
    plant = fd.Oscillator(0.5, 335.137, 0.629)
    contact = fd.Jenkins(0.84586, 82.768)
    omega = 1.38376 * np.sqrt(plant.stiffness / plant.mass)
    excitation = fd.Harmonic(8.89119, omega)
    ss = fd.steady_state(plant, contact, fd.laws.SmartSpring(), excitation)
    assert ss.converged and ss.solver == "shooting"
    x0, _, _, law_state = ss.state["state"]
    run = run_from_steady_state(
        ss, plant, contact, fd.laws.SmartSpring(), excitation, steps=100, periods=5
    )
    scale = ss.amplitude[0]
    assert np.max(np.abs(run.displacement - x0[0])) <= 1e-8 * scale
    assert np.array_equal(run.final_state["law_state"][:, 2:4], law_state[:, 2:4])
    # and it is the orbit time marching finds
    marched = fd.steady_state(plant, contact, fd.laws.SmartSpring(), excitation, solver="marching")
    assert marched.converged
    assert abs(ss.receptance[0] - marched.receptance[0]) <= 1e-8 * abs(marched.receptance[0])


def test_fresh_monodromy_sees_both_sides_of_a_kink():
    # a case A orbit where the slider jumps to its new slip limit as N drops: the period
    # map has a kink at the orbit; forward differences read 0.89, backward 1.61, and
    # perturbations on the backward side grow (checked here by running them on)
    plant = fd.Oscillator(2.64609, 8.63853, 0.223893)
    contact, law = fd.Jenkins(0.987759, 42.8837), fd.laws.PeakOptimal(gain=30.3862)
    omega = 1.25038 * np.sqrt(plant.stiffness / plant.mass)
    excitation = fd.Harmonic(7.18439, omega)
    ss = fd.steady_state(
        plant,
        contact,
        law,
        excitation,
        steps_per_period=50,
        solver="shooting",
        fresh_monodromy=True,
    )
    assert ss.converged and ss.monodromy == "finite-difference"
    assert ss.floquet_multiplier > 1.2
    x0 = ss.state["state"][0]
    distance = {}
    for sign in (1.0, -1.0):
        run = run_from_steady_state(
            ss, plant, contact, law, excitation, steps=50, periods=60, shift=sign * 1e-9
        )
        distance[sign] = np.abs(run.displacement[-1] - x0[0]) / ss.amplitude[0]
    assert distance[-1.0] > 1e-7  # grew more than a hundredfold
    # and auto, finding it unstable, marches
    auto = fd.steady_state(
        plant,
        contact,
        law,
        excitation,
        steps_per_period=50,
        fresh_monodromy=True,
        start={"state": ss.state["state"]},
    )
    assert auto.solver == "marching"


@pytest.mark.parametrize("normal_force", [0.5, 2.0])
def test_shooting_agrees_with_long_time_marching(normal_force):
    # the contact slips twice a cycle, so the orbit is isolated (a contact that never slips
    # has a family of orbits, one per slider offset, and marching picks one by its history)
    omega = 0.8 * WN
    period = 2 * np.pi / omega
    contact, law, force = (
        fd.Jenkins(0.2, KT),
        fd.laws.Passive(normal_force),
        fd.Harmonic(1.0, omega),
    )
    ss = fd.steady_state(PLANT, contact, law, force, steps_per_period=100)
    assert ss.converged and ss.stops_per_cycle[0] == 2
    marched = fd.simulate(
        PLANT, contact, law, force, dt=period / 100, duration=1500 * period, save_every=100
    )
    shot = ss.orbit.displacement[0]
    assert abs(marched.displacement[-1] - shot) <= 1e-8 * ss.amplitude[0]
    assert ss.periods_integrated < 60


def test_den_hartog_through_steady_state():
    plant = fd.Oscillator(1.0, 1.0, 0.0)
    ss = fd.steady_state(
        plant, fd.Coulomb(1.0), fd.laws.Passive(0.3), fd.Harmonic(1.0, 0.8), steps_per_period=4000
    )
    assert ss.converged and ss.stick_fraction[0] == 0.0
    assert ss.amplitude[0] == pytest.approx(den_hartog_amplitude(1.0, 0.3, 1.0, 0.8), rel=1e-6)


def test_subharmonic_orbit_is_detected_and_is_periodic():
    # case A at 0.8 of resonance settles on an orbit of five forcing periods here
    omega = 0.8 * WN
    ss = fd.steady_state(PLANT, fd.Jenkins(0.2, KT), fd.laws.PeakOptimal(), fd.Harmonic(1.0, omega))
    assert ss.converged and ss.order > 1
    x = ss.orbit.displacement
    n = (x.size - 1) // ss.order
    # the orbit returns to its start after `order` periods, not after one
    assert abs(x[-1] - x[0]) <= 1e-8 * ss.amplitude[0]
    assert abs(x[n] - x[0]) > 1e-3 * ss.amplitude[0]


def test_increasing_passive_normal_force_lowers_the_peak_then_a_new_one_appears():
    # Coelho et al. section 5: a larger passive N first damps the resonance, then the stuck
    # damper's parallel stiffness makes a new resonance at sqrt((k + kt) / m)
    omegas = np.concatenate([np.linspace(0.9, 1.1, 9), np.linspace(1.6, 1.85, 11)]) * WN
    peaks = {}
    for normal in (0.0, 0.5, 5.0, 1e6):
        sweep = fd.frequency_sweep(
            PLANT,
            fd.Jenkins(0.2, KT),
            fd.laws.Passive(normal),
            omegas,
            force_amplitude=1.0,
            jobs=1,
            progress=False,
        )
        magnitude = np.abs(sweep.receptance)
        peaks[normal] = (magnitude.max(), omegas[np.argmax(magnitude)] / WN)
    assert peaks[0.5][0] < peaks[0.0][0]  # friction lowers the peak
    assert peaks[0.0][1] == pytest.approx(1.0, abs=0.03)
    assert peaks[1e6][1] == pytest.approx(np.sqrt(3.0), abs=0.02)  # new resonance
    assert peaks[1e6][0] > 10 * peaks[5.0][0]  # and it is a sharp peak again


def _rig_case_a(ratio):
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    return rig, fd.laws.PeakOptimal(), ratio * rig.natural_frequency


@pytest.mark.parametrize("ratio", [0.8, 1.2])
@pytest.mark.parametrize("fresh", [True, False])
def test_floquet_multiplier_is_the_contraction_of_a_perturbation(ratio, fresh):
    # the largest multiplier of the monodromy (finite-difference, or the Broyden-updated
    # estimate) against what marching from a perturbed orbit measures; a passive Jenkins
    # contact that stops twice a cycle has a smooth period map
    omega = ratio * WN
    contact, law, force = fd.Jenkins(0.2, KT), fd.laws.Passive(0.5), fd.Harmonic(1.0, omega)
    ss = fd.steady_state(PLANT, contact, law, force, fresh_monodromy=fresh)
    assert ss.converged and ss.solver == "shooting" and ss.stops_per_cycle[0] == 2
    # above 0.8 a Broyden estimate is not trusted: a finite-difference monodromy is made
    assert ss.monodromy == "finite-difference"
    scale = ss.amplitude[0]
    marched = run_from_steady_state(
        ss, PLANT, contact, law, force, steps=100, periods=31, shift=1e-5
    )
    # the cycle-to-cycle change decays as the largest multiplier to the power of periods
    change = np.hypot(
        np.diff(marched.displacement) / scale, np.diff(marched.velocity) / (omega * scale)
    )
    measured = (change[30] / change[10]) ** (1 / 20)
    assert 0.5 < measured < 0.95
    assert ss.floquet_multiplier == pytest.approx(measured, rel=0.02)


def test_secant_predictor_finds_the_same_orbit_in_fewer_periods():
    rig, law, omega = _rig_case_a(1.5)
    contact = rig.contact
    first = fd.steady_state(rig.plant, contact, law, fd.Harmonic(1.0, omega))
    second = fd.steady_state(
        rig.plant,
        contact,
        law,
        fd.Harmonic(1.0, 1.004 * omega),
        start=first.state,
        warmup_periods=0,
    )
    target = fd.Harmonic(1.0, 1.008 * omega)
    plain = fd.steady_state(rig.plant, contact, law, target, start=second.state, warmup_periods=0)
    predicted = fd.steady_state(
        rig.plant,
        contact,
        law,
        target,
        start=dict(second.state, previous=first.state),
        warmup_periods=0,
    )
    assert plain.converged and predicted.converged
    assert abs(predicted.receptance[0] - plain.receptance[0]) <= 1e-8 * abs(plain.receptance[0])
    assert predicted.periods_integrated <= plain.periods_integrated


def test_the_returned_orbit_is_the_period_from_the_returned_state():
    # the orbit may be a period saved in passing during Newton or marching: it must be the
    # period that starts from the state handed on to the next frequency
    rig, law, omega = _rig_case_a(1.3)
    force = fd.Harmonic(1.0, omega)
    for solver in ("shooting", "marching"):
        ss = fd.steady_state(rig.plant, rig.contact, law, force, solver=solver)
        x0, v0, slider, law_state = ss.state["state"]
        period = 2 * np.pi / omega
        again = fd.simulate(
            rig.plant,
            rig.contact,
            law,
            force,
            dt=period / 100,
            duration=period,
            x0=x0,
            v0=v0,
            slider_position=slider,
            law_state=law_state,
        )
        assert ss.converged and ss.solver == solver
        np.testing.assert_array_equal(again.displacement, ss.orbit.displacement)
        np.testing.assert_array_equal(again.normal_force, ss.orbit.normal_force)


def test_shooting_converges_along_a_family_of_orbits():
    # case A of the rig near 1.1 omega_n: the monodromy has an eigenvalue 1 (to 3e-7 by
    # finite differences) along which orbits form a family; Newton must step only across it.
    # The sweep runs from one point to the next with shooting alone.
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    omegas = np.linspace(0.5, 2.0, 400)[150:165] * rig.natural_frequency
    sweep = fd.frequency_sweep(
        rig.plant,
        rig.contact,
        fd.laws.PeakOptimal(),
        omegas,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        solver="shooting",
    )
    assert sweep.converged.all()
    assert sweep.periods_integrated[1:].max() <= 20


def test_an_orbit_reported_stable_does_not_repel_perturbations():
    # case C of the rig from rest at 1.526 omega_n: Newton reaches a periodic orbit along a
    # long path whose Broyden-updated monodromy read 0.73 (an estimate, far from the map it
    # had to predict) while perturbations of the orbit grow about 27 times in 150 periods.
    # Its stability now comes from a finite-difference monodromy, so shooting alone reports
    # it as unstable and auto does not return it.
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    law = laws(rig)["case C"]
    omega = (0.5 + 1.5 * 273 / 399) * rig.natural_frequency
    force = fd.Harmonic(rig.force_amplitude, omega)

    def growth(ss):
        # deviation of the period-end displacement from the orbit's, 150 periods after a
        # perturbation of 1e-6 of the amplitude, over the deviation after one period
        marched = run_from_steady_state(
            ss, rig.plant, rig.contact, law, force, steps=100, periods=150, shift=1e-6
        )
        deviation = np.abs(marched.displacement - ss.orbit.displacement[0]) / ss.amplitude[0]
        return deviation[150] / deviation[1]

    shot = fd.steady_state(rig.plant, rig.contact, law, force, solver="shooting")
    assert shot.converged and shot.solver == "shooting"
    assert growth(shot) > 5  # the orbit repels perturbations
    assert shot.floquet_multiplier > 1.0 and shot.monodromy == "finite-difference"
    auto = fd.steady_state(rig.plant, rig.contact, law, force)
    assert auto.solver == "marching"
    if auto.converged:  # an attractor reached by marching is one perturbations return to
        assert growth(auto) < 2


@pytest.mark.parametrize("slider", [0.0, 3e-6])
def test_a_stuck_slider_stays_where_the_start_put_it(slider):
    # a contact that never slips holds its slider where it was: the orbits form a family
    # (one per slider position s, an eigenvalue 1 of the monodromy), and the dynamics keeps
    # s. The orbit from a start with slider s: x oscillates about the spring equilibrium
    # kt s / (k + kt) with the stuck receptance. Newton once stepped along the family
    # (minimum-norm steps) and from rest moved the slider to 7e-6 m, a quarter of the
    # amplitude, so max |x| was 16-48 % off F0 |H| over a sweep.
    omega = 0.5 * WN
    contact, law = fd.Jenkins(0.2, KT), fd.laws.Passive(1e6)
    rest = fd.steady_state(PLANT, contact, law, fd.Harmonic(2.0, 1.3 * omega))
    x0, v0, sliders, law_state = rest.state["state"]
    start = {"state": (x0 * 0.3, v0 * 0.5, np.full_like(sliders, slider), law_state)}
    ss = fd.steady_state(PLANT, contact, law, fd.Harmonic(2.0, omega), start=start)
    assert ss.converged and ss.solver == "shooting" and ss.stick_fraction[0] == 1.0
    expected = linear_receptance(MASS, STIFFNESS + KT, DAMPING, omega)
    np.testing.assert_allclose(ss.state["state"][2], slider, atol=1e-9 * abs(2.0 * expected))
    assert abs(ss.receptance[0] - expected) <= 1e-9 * abs(expected)
    x = ss.orbit.displacement[:-1]
    offset = KT * slider / (STIFFNESS + KT)
    assert abs(x.mean() - offset) <= 1e-9 * abs(2.0 * expected)
    # the largest of 100 samples a period: within 1 - cos(pi / 100) of the peak
    assert ss.amplitude[0] == pytest.approx(abs(offset) + 2.0 * abs(expected), rel=5e-4)


def _lightly_damped_chain():
    """20 masses (1-2 kg) on one ground spring, couplings 1e4 N/m, the dashpots light (the
    first mode damped 1.5e-4), a Jenkins contact (mu 0.3, kt 3e3 N/m) between masses 11
    and 12."""
    n = 20
    plant = fd.Chain(
        masses=np.linspace(1.0, 2.0, n),
        coupling_stiffness=np.full(n - 1, 1e4),
        coupling_damping=np.full(n - 1, 0.5),
        ground_stiffness=np.r_[5e3, np.zeros(n - 1)],
        ground_damping=np.r_[0.3, np.zeros(n - 1)],
    )
    return plant, fd.Jenkins(0.3, 3e3, dof=12, other_dof=11)


@pytest.mark.parametrize("normal_force", [0.0, 1e6])
def test_a_lightly_damped_chain_at_resonance_is_shot_from_rest(normal_force):
    # 20 masses, the first mode damped 1.5e-4: the orbit lies about 1 / (2 pi zeta) = 1100
    # one-period responses from rest, far beyond Newton's trust region (4 scales), which
    # took 25 clipped steps, then failed (and Anderson's iteration, in 41 unknowns, too);
    # the fresh Jacobian's whole step solves it (the map is linear: free, or stuck at N)
    plant, contact = _lightly_damped_chain()
    n = plant.n_dof
    stuck = () if normal_force == 0.0 else contact
    mass, stiffness, damping = (
        plant.mass_matrix(),
        plant.stiffness_matrix(),
        plant.damping_matrix(),
    )
    if stuck:
        row = np.zeros(n)
        row[12], row[11] = 1.0, -1.0
        stiffness = stiffness + 3e3 * np.outer(row, row)
    values, _ = np.linalg.eig(
        np.block(
            [
                [np.zeros((n, n)), np.eye(n)],
                [-stiffness / mass.diagonal()[:, None], -damping / mass.diagonal()[:, None]],
            ]
        )
    )
    omega = float(np.min(np.abs(values.imag)))  # the first damped natural frequency
    ss = fd.steady_state(
        plant, contact, fd.laws.Passive(normal_force), fd.Harmonic(1.0, omega), steps_per_period=64
    )
    assert ss.converged and ss.solver == "shooting"
    assert ss.periods_integrated < 2 * (2 * n + 1) + 10  # a monodromy or two and a few maps
    load = np.zeros(n)
    load[0] = 1.0
    expected = np.linalg.solve(stiffness - omega**2 * mass + 1j * omega * damping, load)
    np.testing.assert_allclose(
        ss.receptance, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max()
    )


class _PythonPassive(fd.laws.Law):
    """Passive as a plain-Python law: steady_state runs its Python loops for it."""

    constant = True

    def __init__(self, normal_force):
        self.normal_force = normal_force

    def parameters(self, contact=None, period=None):
        return np.array([self.normal_force])

    def step(self, observation, state):
        return self.normal_force, state


def test_from_rest_the_python_and_compiled_newton_take_the_same_steps():
    # the chain near its first resonance from rest takes every branch of Newton's trust
    # region (the whole step tried, clipped steps doubling the region, halved ones
    # shrinking it): kernel.newton (compiled laws) and steady_state's Python loop
    # (plain-Python laws) take the same steps, the same periods; in 41 unknowns numpy's
    # and the compiled linear algebra round differently, so the orbits agree to rounding
    # (8e-13 measured; the one-dof tests of test_marching.py agree to the last bit)
    plant, contact = _lightly_damped_chain()
    python, compiled = (
        fd.steady_state(plant, contact, law, fd.Harmonic(1.0, 5.61), steps_per_period=64)
        for law in (_PythonPassive(0.3), fd.laws.Passive(0.3))
    )
    assert python.converged and python.solver == "shooting"
    assert compiled.periods_integrated == python.periods_integrated
    assert compiled.floquet_multiplier == pytest.approx(python.floquet_multiplier, rel=1e-6)
    scale = np.max(np.abs(python.orbit.displacement))
    np.testing.assert_allclose(
        compiled.orbit.displacement, python.orbit.displacement, atol=1e-10 * scale
    )


@pytest.mark.parametrize(
    "omega, normal_force", [(30.2, 0.3), (30.2, 3.0), (5.61, 0.3), (18.05, 0.3)]
)
def test_a_lightly_damped_chain_with_a_slipping_damper_is_shot_from_rest(omega, normal_force):
    # the same chain near its third resonance, the damper between two masses slipping 53-89
    # % of the cycle: Newton's first steps from rest are clipped far from the orbit and the
    # nonlinear map leaves the whole step no better; the trust region now doubles while
    # whole clipped steps succeed (it stayed 4 scales: 25 steps, then marching, not
    # converged after 500-600 periods). Near the first and second resonances (slipping 96-97
    # %) the steps creep for some 15 iterations before Newton takes hold: about 35 in all,
    # beyond the earlier default of 25 (then marching, not converged). Checked against
    # harmonic balance (15 harmonics; near the first resonance it converges slowly: 1e-4 at
    # 15 and 25 harmonics, 1.8e-6 at 50 and 8.5e-8 at 100)
    plant, contact = _lightly_damped_chain()
    n = plant.n_dof
    ss = fd.steady_state(
        plant, contact, fd.laws.Passive(normal_force), fd.Harmonic(1.0, omega), steps_per_period=64
    )
    assert ss.converged and ss.solver == "shooting"
    assert 0.0 < ss.stick_fraction[0] < 0.6
    balance = fd.analysis.harmonic_balance(
        plant, contact, normal_force, [omega], force_amplitude=1.0, harmonics=15, dof=n - 1
    )
    assert abs(balance.receptance[0]) == pytest.approx(
        abs(ss.receptance[n - 1]), rel=2e-4 if omega < 10.0 else 1e-5
    )


def _scan_chain(masses, springs, zeta):
    """A chain of benchmarks/from_rest_scan.py: masses in a line on a ground spring (the
    first), each spring damped alone by zeta."""
    masses, springs = np.array(masses), np.array(springs)
    n = masses.size
    return fd.Chain(
        masses=masses,
        coupling_stiffness=springs[1:],
        coupling_damping=2 * zeta * np.sqrt(springs[1:] * masses[1:]),
        ground_stiffness=np.r_[springs[0], np.zeros(n - 1)],
        ground_damping=np.r_[2 * zeta * np.sqrt(springs[0] * masses[0]), np.zeros(n - 1)],
    )


_STUCK_FAMILIES = {
    # two masses, a Jenkins damper on the second, damped 1.3e-3: it slips in the first four
    # periods from rest (before: max |x| 7.7 % and 133 % off on the two masses)
    "jenkins": (
        [1.50545997, 1.53929335],
        [2473.67489008, 1214.99932581],
        0.0012925797835677618,
        fd.Jenkins(0.48578453606414296, 7092.685555420979, dof=1),
        2.277903651151171,
        fd.Harmonic(1.2479232451683702, 12.65525992347022, dof=0),
    ),
    # two masses, damped 1.2e-3: the damper sticks in period 4 from rest and slips again in
    # periods 5, 11, 12 and 21; the member is taken once the stuck transient's energy can
    # no longer reach the friction limit (before: 4.5 % and 31 % off in max |x|; taking the
    # first stuck period gave the same)
    "jenkins, slipping again": (
        [1.2474028365688252, 0.6180046379524364],
        [6498.818086239061, 3084.969052877119],
        0.001163285154711014,
        fd.Jenkins(0.32210504904808845, 8526.459843164208, dof=1),
        1.9481846672052063,
        fd.Harmonic(1.0879655305560476, 48.596959593251256, dof=0),
    ),
    # two masses, a Jenkins damper grounding the second (slipping two thirds of the period)
    # and a Coulomb contact between the masses, held: it slips only in the warm-up, yet
    # Newton's iterates slid along the family (its position 1.9e-5 m off); marched instead
    "coulomb beside a slipping jenkins": (
        [0.5168271123801644, 1.438737539744487],
        [6077.70701564659, 8380.469186182982],
        0.009663028079564576,
        [
            fd.Jenkins(0.1716925865107743, 9722.254935797855, dof=1),
            fd.Coulomb(0.1593223962719995, dof=1, other_dof=0),
        ],
        [2.5595767264332587, 2.638784876358803],
        fd.Harmonic(1.9131947927703106, 97.41014192720655, dof=1),
    ),
    # three masses, a Coulomb contact grounding the third, damped 1.4e-2 (before: the third
    # mass held at -3.3e-5 m instead of -5.4e-6 m); no bound on its future: taken after 10
    # periods without slip
    "coulomb": (
        [0.5869909834880684, 0.931022736040394, 1.3597576419553017],
        [3008.681674153516, 4789.885186404979, 4156.634648926232],
        0.013586878485216431,
        fd.Coulomb(0.30713946391025204, dof=2),
        1.8824489656408965,
        fd.Harmonic(0.5730479780545509, 36.37995163098019, dof=1),
    ),
}


@pytest.mark.parametrize("kind", sorted(_STUCK_FAMILIES))
def test_from_rest_a_stuck_orbit_is_the_member_a_run_from_rest_settles_on(kind):
    # the steady state holds the contact stuck all along, so its stuck orbits form a
    # family (where it sticks is free; the structure oscillates about the offset). The
    # contact slips for a few periods from rest; shooting after the 3-period warm-up kept
    # where the warm-up left it and found another member (the receptance the same); it now
    # follows the run to where it sticks for good and shoots from there. Checked against
    # simulate from rest over 3000 periods (the stuck transients' multipliers 0.97, 0.99
    # and 0.83)
    masses, springs, zeta, contact, normal_force, force = _STUCK_FAMILIES[kind]
    plant = _scan_chain(masses, springs, zeta)
    if isinstance(contact, list):
        law = [fd.laws.Passive(value) for value in normal_force]
    else:
        law = fd.laws.Passive(normal_force)
    ss = fd.steady_state(plant, contact, law, force, steps_per_period=200)
    assert ss.converged and ss.periods_integrated < 150
    sticking = np.asarray(ss.orbit.sticking).reshape(ss.orbit.time.size, -1)
    assert np.all(sticking[1:, -1])  # the last contact held all along
    period = 2 * np.pi / force.omega
    run = fd.simulate(plant, contact, law, force, dt=period / 200, duration=3000 * period)
    end = run.displacement[-201:]  # the last period, its ends included
    scale = np.max(np.abs(end), axis=0)
    np.testing.assert_allclose(ss.orbit.displacement, end, atol=1e-9 * scale.max())
    np.testing.assert_allclose(ss.amplitude, scale, rtol=1e-9)


def test_an_unstable_orbit_after_a_discrete_fix_is_left_for_the_run_from_rest():
    # three masses on a moving support, case C on the third: Newton's orbit needed its
    # peak detector's direction corrected, the re-solve from there found an unstable
    # orbit, and that re-solve marched from its own start (Newton's orbit), not from the
    # warm-up as the docstring says: auto ended on the mirror image -x(t + T/2) of the
    # response a run from rest settles on (same amplitude, x(0) 70 % off)
    plant = _scan_chain([1.887, 1.273, 1.212], [6142.0, 1053.0, 7909.0], 1.73e-3)
    contact = fd.Jenkins(0.1177, 13945.0, dof=2)
    law = fd.laws.BoundaryLayer(eta=0.0771)
    support = fd.BaseMotion(3.777e-4, 72.256)
    auto = fd.steady_state(plant, contact, law, support, steps_per_period=200)
    marched = fd.steady_state(plant, contact, law, support, steps_per_period=200, solver="marching")
    assert auto.converged and marched.converged and auto.solver == "marching"
    period = 2 * np.pi / support.omega
    run = fd.simulate(plant, contact, law, support, dt=period / 200, duration=1500 * period)
    end = run.displacement[-201:]
    scale = np.max(np.abs(end))
    np.testing.assert_allclose(marched.orbit.displacement, end, atol=1e-8 * scale)
    np.testing.assert_allclose(auto.orbit.displacement, end, atol=1e-8 * scale)
