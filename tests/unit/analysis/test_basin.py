"""basin_check against what the code did not produce: a stuck Jenkins damper's orbit is
left exactly when the linear transient it starts makes the spring force reach mu N (a
closed form), the linear oscillator takes back every perturbation, and the Coelho study's
case A has an orbit whose family holds only tiny perturbations."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.analysis.basin import DIRECTIONS
from fricdamp.errors import ParameterError

MASS, STIFFNESS, KT, MU, NORMAL = 1.0, 2.5e4, 5e4, 0.2, 6.0


def stuck_slip_threshold(orbit, plant, omega, direction):
    """The smallest perturbation size (relative to max |x|) after which the spring force
    kt |x - s| of a stuck orbit reaches mu N: the orbit (its mean kt s / (k + kt) and first
    harmonic) plus the free response of the stuck oscillator (m, c, k + kt) from the
    perturbation, sampled finely, the size found by bisection."""
    stiffness = STIFFNESS + KT
    natural = np.sqrt(stiffness / MASS)
    zeta = plant.damping / (2 * np.sqrt(stiffness * MASS))
    damped = natural * np.sqrt(1 - zeta**2)
    slider = orbit.state["state"][2][0]
    amplitude = orbit.amplitude[0]
    t = np.arange(0.0, 10 / (zeta * natural), 2 * np.pi / natural / 400)
    steady = KT * slider / stiffness + np.real(orbit.first_harmonic[0] * np.exp(1j * omega * t))
    decay = np.exp(-zeta * natural * t)

    def force(size):
        sign = 1.0 if direction[0] == "+" else -1.0
        dx = sign * size * amplitude if direction[1] == "x" else 0.0
        dv = sign * size * omega * amplitude if direction[1] == "v" else 0.0
        free = decay * (
            dx * np.cos(damped * t) + (dv + zeta * natural * dx) / damped * np.sin(damped * t)
        )
        return KT * np.max(np.abs(steady + free - slider))

    low, high = 0.0, 10.0
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if force(middle) < MU * NORMAL else (low, middle)
    return 0.5 * (low + high)


def test_stuck_orbit_is_left_where_the_transient_makes_the_damper_slip():
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.01)
    contact, law = fd.Jenkins(MU, KT), fd.laws.Passive(NORMAL)
    omega = 0.5 * np.sqrt(STIFFNESS / MASS)
    excitation = fd.Harmonic(1.0, omega)
    orbit = fd.steady_state(plant, contact, law, excitation, steps_per_period=200)
    assert orbit.converged and orbit.stick_fraction[0] == 1.0
    thresholds = {d: stuck_slip_threshold(orbit, plant, omega, d) for d in DIRECTIONS}
    assert 0.3 < min(thresholds.values()) and max(thresholds.values()) < 3.0
    for direction, threshold in thresholds.items():
        sizes = threshold * np.array([0.5, 0.9, 1.1, 2.0])
        check = fd.analysis.basin_check(plant, contact, law, excitation, orbit, sizes=sizes)
        column = check.outcome[:, DIRECTIONS.index(direction)]
        # below the threshold the damper stays stuck and the transient dies: the orbit;
        # above it the slider moves and the response settles on another stuck orbit
        # (another offset: the same first harmonic, another max |x|)
        assert list(column[:2]) == ["returned", "returned"], direction
        assert "returned" not in column[2:], direction


def test_linear_oscillator_takes_back_every_perturbation(tmp_path):
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.02)
    excitation = fd.Harmonic(2.0, 0.9 * np.sqrt(STIFFNESS / MASS))
    orbit = fd.steady_state(plant, None, [], excitation, steps_per_period=64)
    check = fd.analysis.basin_check(plant, None, [], excitation, orbit, sizes=(0.5, 1e-3, 10.0))
    assert check.sizes.tolist() == [1e-3, 0.5, 10.0]  # sorted
    assert check.returned.all() and check.largest_returning_size == 10.0
    assert check.largest_staying_size == 10.0 and (check.difference < 1e-6).all()
    # larger perturbations take longer to die out
    assert (np.diff(check.periods, axis=0) >= 0).all()
    path = check.save(tmp_path / "basin")
    lines = path.read_text().splitlines()
    assert path.suffix == ".csv" and len(lines) == 1 + 3 * len(DIRECTIONS)
    assert lines[0].startswith("size (1),direction,outcome")
    figure = check.plot()
    assert "returned up to 10" in figure.axes[0].get_title()


def test_case_a_orbit_whose_family_holds_only_tiny_perturbations():
    # the Coelho study's case A at 0.55 omega_n, continued down from 0.575 (800 samples a
    # period): a one-period orbit with multiplier 0.6; perturbations of 1e-6 leave it for
    # neighbours in its family (case A is homogeneous) and some of 1e-4 go to another
    # orbit about twice as large (the one the up sweep follows); an independent run of
    # simulate from such a start for 150 periods ends there too
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    law = laws(rig)["case A"]
    state = None
    for ratio in np.linspace(0.575, 0.55, 5):
        excitation = fd.Harmonic(1.0, ratio * rig.natural_frequency)
        orbit = fd.steady_state(
            rig.plant,
            rig.contact,
            law,
            excitation,
            steps_per_period=800,
            start=state,
            warmup_periods=0 if state else 3,
        )
        state = orbit.state
    assert orbit.converged and orbit.floquet_multiplier < 1
    check = fd.analysis.basin_check(
        rig.plant, rig.contact, law, excitation, orbit, sizes=(1e-6, 1e-4, 1e-2)
    )
    assert check.stayed[0].all() and not check.stayed[1].all() and not check.stayed[2].any()
    assert 1e-6 <= check.largest_staying_size < 1e-4
    far = check.difference[check.outcome == "elsewhere"]
    assert far.size and (far > 0.5).all()  # another orbit, not a nearby one
    i, j = np.argwhere(check.outcome == "elsewhere")[0]
    x, v, slider, memory = orbit.state["state"]
    sign = 1.0 if DIRECTIONS[j][0] == "+" else -1.0
    shift = sign * check.sizes[i] * orbit.amplitude
    period = 2 * np.pi / excitation.omega
    run = fd.simulate(
        rig.plant,
        rig.contact,
        law,
        excitation,
        dt=period / 800,
        duration=150 * period,
        x0=x + (shift if DIRECTIONS[j][1] == "x" else 0.0),
        v0=v + (shift * excitation.omega if DIRECTIONS[j][1] == "v" else 0.0),
        slider_position=slider,
        law_state=memory,
    )
    last = run.displacement.ravel()[-801:]
    assert np.abs(last).max() > 1.5 * orbit.amplitude[0]


def test_basin_check_refuses_what_it_cannot_check():
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.02)
    omega = np.sqrt(STIFFNESS / MASS)
    orbit = fd.steady_state(plant, None, [], fd.Harmonic(1.0, omega), steps_per_period=32)
    check = fd.analysis.basin_check
    with pytest.raises(ParameterError, match="SteadyState"):
        check(plant, None, [], fd.Harmonic(1.0, omega), "orbit")
    with pytest.raises(ParameterError, match="orbit's own excitation"):
        check(plant, None, [], fd.Harmonic(1.0, 1.1 * omega), orbit)
    # another problem's orbit (its outcomes meant nothing until session 21)
    with pytest.raises(ParameterError, match="plant .* is not the orbit's"):
        check(fd.Oscillator(MASS, 1.1 * STIFFNESS, 1.0), None, [], fd.Harmonic(1.0, omega), orbit)
    with pytest.raises(ParameterError, match="excitation .* is not the orbit's"):
        check(plant, None, [], fd.Harmonic(2.0, omega), orbit)
    jenkins = fd.Jenkins(MU, KT)
    damped = fd.steady_state(
        plant, jenkins, fd.laws.Passive(NORMAL), fd.Harmonic(1.0, omega), steps_per_period=32
    )
    with pytest.raises(ParameterError, match="laws .* is not the orbit's"):
        check(plant, jenkins, fd.laws.Passive(2 * NORMAL), fd.Harmonic(1.0, omega), damped)
    with pytest.raises(ParameterError, match="contacts .* is not the orbit's"):
        check(
            plant, fd.Jenkins(MU, 2 * KT), fd.laws.Passive(NORMAL), fd.Harmonic(1.0, omega), damped
        )
    # equal models made afresh are the orbit's
    same = check(
        fd.Oscillator(plant.mass, plant.stiffness, plant.damping),
        [fd.Jenkins(MU, KT)],
        [fd.laws.Passive(NORMAL)],
        fd.Harmonic(1.0, omega),
        damped,
        sizes=(1e-3,),
    )
    assert same.outcome.shape == (1, 4)
    with pytest.raises(ParameterError, match="sizes"):
        check(plant, None, [], fd.Harmonic(1.0, omega), orbit, sizes=(1e-3, -1.0))
    with pytest.raises(ParameterError, match="nearby"):
        check(plant, None, [], fd.Harmonic(1.0, omega), orbit, nearby=0.0)
    from dataclasses import replace

    with pytest.raises(ParameterError, match="converged"):
        check(plant, None, [], fd.Harmonic(1.0, omega), replace(orbit, converged=False))
