"""Invariants stated with hypothesis over random oscillators, contacts and excitations."""

import numpy as np
from conftest import run_from_steady_state
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import fricdamp as fd

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def problems(draw):
    mass = draw(st.floats(0.2, 5.0))
    stiffness = draw(st.floats(1.0, 400.0))
    damping = draw(st.floats(0.0, 2.0))
    mu = draw(st.floats(0.05, 1.0))
    normal = draw(st.floats(0.0, 20.0))
    jenkins = draw(st.booleans())
    contact = fd.Jenkins(mu, draw(st.floats(10.0, 2000.0))) if jenkins else fd.Coulomb(mu)
    amplitude = draw(st.floats(0.0, 20.0))
    omega = draw(st.floats(0.5, 30.0))
    x0 = draw(st.floats(-0.5, 0.5))
    v0 = draw(st.floats(-2.0, 2.0))
    return fd.Oscillator(mass, stiffness, damping), contact, normal, amplitude, omega, x0, v0


def _run(problem, **kwargs):
    plant, contact, normal, amplitude, omega, x0, v0 = problem
    return fd.simulate(
        plant,
        contact,
        fd.laws.Passive(normal),
        fd.Harmonic(amplitude, omega),
        dt=0.01,
        duration=2.0,
        x0=x0,
        v0=v0,
        **kwargs,
    )


@SETTINGS
@given(problems())
def test_friction_never_exceeds_the_slip_limit(problem):
    _, contact, normal, *_ = problem
    result = _run(problem)
    limit = contact.static_friction_coefficient * normal
    assert np.all(np.abs(result.friction_force) <= limit * (1 + 1e-12) + 1e-300)
    assert 0.0 <= result.statistics.stuck_fraction[0] <= 1.0


@SETTINGS
@given(problems())
def test_a_passive_contact_never_supplies_energy(problem):
    result = _run(problem)
    scale = result.input_work.max() + result.stored_energy.max() + 1e-30
    assert np.all(np.diff(result.friction_dissipation) >= -1e-12 * scale)


@SETTINGS
@given(problems())
def test_energy_balance_closes(problem):
    plant, _, _, amplitude, *_ = problem
    result = _run(problem)
    scale = np.abs(result.input_work).max() + result.stored_energy.max()
    # rounding floor: a few eps of the problem's natural energy F0^2 / k (when nothing moves)
    floor = 1e-14 * amplitude**2 / plant.stiffness
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-9 * scale + floor + 1e-300


@SETTINGS
@given(problems())
def test_runs_are_bitwise_repeatable(problem):
    a, b = _run(problem), _run(problem)
    assert np.array_equal(a.displacement, b.displacement)
    assert np.array_equal(a.friction_force, b.friction_force)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(), st.sampled_from(["exact", "lu2006"]))
def test_compiled_and_reference_paths_agree(problem, method):
    plant, contact, normal, amplitude, omega, x0, v0 = problem
    kwargs = dict(dt=0.02, duration=0.6, x0=x0, v0=v0, method=method)
    args = (plant, contact, fd.laws.Passive(normal), fd.Harmonic(amplitude, omega))
    compiled = fd.simulate(*args, **kwargs)
    reference = fd.simulate(*args, **kwargs, compiled=False)
    scale = np.abs(compiled.displacement).max() + 1e-12
    assert np.max(np.abs(compiled.displacement - reference.displacement)) <= 1e-12 * scale
    assert np.array_equal(compiled.sticking, reference.sticking)


def _draw_contacts(draw, connections):
    """A random Jenkins or Coulomb contact for each (dof, other_dof)."""
    contacts = []
    for dof, other in connections:
        mu = draw(st.floats(0.05, 1.0))
        if draw(st.booleans()):
            contacts.append(fd.Jenkins(mu, draw(st.floats(10.0, 2000.0)), dof=dof, other_dof=other))
        else:
            contacts.append(fd.Coulomb(mu, dof=dof, other_dof=other))
    return contacts


def _draw_support(draw, excitation):
    """excitation with a random support motion added: none, harmonic or an accelerogram."""
    support = draw(st.sampled_from(["fixed", "harmonic", "accelerogram"]))
    if support == "harmonic":
        excitation.append(fd.BaseMotion(draw(st.floats(0.0, 0.05)), draw(st.floats(0.5, 20.0))))
    elif support == "accelerogram":
        time = np.linspace(0.0, 3.0, 76)  # every 0.04 s: on the tests' grid of dt = 0.02 s
        values = st.lists(st.floats(-20.0, 20.0), min_size=time.size, max_size=time.size)
        excitation.append(fd.GroundAcceleration(time, draw(values)))
    return excitation


def _check_passive_contacts(problem):
    """Simulate (plant, contacts, normals, excitation): friction within every slip limit,
    the energy balance closed, no contact supplying energy."""
    plant, contacts, normals, excitation = problem
    laws = [fd.laws.Passive(n) for n in normals]
    result = fd.simulate(plant, contacts, laws, excitation, dt=0.02, duration=3.0)
    limits = np.array(
        [c.static_friction_coefficient * n for c, n in zip(contacts, normals, strict=True)]
    )
    assert np.all(np.abs(result.friction_force) <= limits * (1 + 1e-9) + 1e-12)
    scale = np.abs(result.input_work).max() + result.stored_energy.max()
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-8 * scale + 1e-12
    assert np.all(np.diff(result.friction_dissipation, axis=0) >= -1e-9 * scale - 1e-12)


@st.composite
def chains(draw):
    masses = [draw(st.floats(0.2, 3.0)), draw(st.floats(0.2, 3.0))]
    chain = fd.Chain(
        masses,
        coupling_stiffness=[draw(st.floats(1.0, 500.0))],
        coupling_damping=[draw(st.floats(0.0, 1.0))],
        ground_stiffness=[draw(st.floats(1.0, 200.0)), draw(st.floats(0.0, 50.0))],
        ground_damping=[draw(st.floats(0.0, 1.0)), 0.0],
    )
    contacts = _draw_contacts(draw, ((0, None), (1, 0)))
    normals = [draw(st.floats(0.0, 10.0)), draw(st.floats(0.0, 10.0))]
    excitation = [fd.Harmonic(draw(st.floats(0.0, 10.0)), draw(st.floats(0.5, 20.0)), dof=1)]
    _draw_support(draw, excitation)
    return chain, contacts, normals, excitation


# random examples: the release/re-stick loop of two coupled Coulomb contacts this test found
# is fixed (regression in tests/unit/sim/test_known_issues.py); 1500 random examples passed
@SETTINGS
@given(chains())
def test_two_contact_chains_keep_limits_and_energy(problem):
    _check_passive_contacts(problem)


@st.composite
def structures(draw):
    """A random 3-dof matrix plant (consistent mass, coupled K and C, a ground influence of
    0s and 1s), a contact to ground and one between two dofs, forcing and support motion."""
    floats = st.floats(-1.0, 1.0)
    factor = np.array(draw(st.lists(floats, min_size=9, max_size=9))).reshape(3, 3)
    mass = 0.5 * factor @ factor.T + np.diag(
        draw(st.lists(st.floats(0.2, 3.0), min_size=3, max_size=3))
    )
    shape = np.array(draw(st.lists(floats, min_size=9, max_size=9))).reshape(3, 3)
    stiffness = draw(st.floats(10.0, 500.0)) * (shape @ shape.T + 0.05 * np.eye(3))
    damping = draw(st.floats(0.0, 0.01)) * stiffness
    influence = draw(st.lists(st.sampled_from([0.0, 1.0]), min_size=3, max_size=3))
    plant = fd.Structure(mass, stiffness, damping, influence)
    contacts = _draw_contacts(draw, ((draw(st.integers(0, 2)), None), (0, draw(st.integers(1, 2)))))
    # 0 or at least 1e-9 N: limits below rounding are an open issue (test_known_issues)
    normal = st.one_of(st.just(0.0), st.floats(1e-9, 10.0))
    normals = [draw(normal), draw(normal)]
    excitation = [
        fd.Harmonic(
            draw(st.floats(0.0, 10.0)), draw(st.floats(0.5, 20.0)), dof=draw(st.integers(0, 2))
        )
    ]
    _draw_support(draw, excitation)
    return plant, contacts, normals, excitation


@SETTINGS
@given(structures())
def test_matrix_plants_keep_limits_and_energy(problem):
    _check_passive_contacts(problem)


@st.composite
def contacts_on_their_limit(draw):
    """A Jenkins contact started exactly on its slip limit, far from the origin (large states
    make rounding of the holding force visible), with a small velocity; often the velocity
    first moves the spring force inwards while the structure's spring reverses it at once
    (the configuration of the chatter bug)."""
    mass = draw(st.floats(0.1, 10.0))
    stiffness = draw(st.floats(1e3, 1e5))
    offset = draw(st.floats(1e2, 1e4))
    velocity = draw(st.floats(1e-4, 1e-1))
    kt = draw(st.floats(1e3, 1e5))
    slip = draw(st.floats(0.1, 10.0))
    side = draw(st.sampled_from([-1.0, 1.0]))
    inward = draw(st.booleans())
    offset *= side
    velocity *= side if inward else -side
    return mass, stiffness, offset, velocity, kt, slip, side


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(contacts_on_their_limit())
def test_contacts_started_on_their_limit_never_chatter(problem):
    # regression family of the Jenkins chatter found from Newton trial states (see
    # tests/unit/sim/test_known_issues.py): no run may stop on an accumulation
    mass, stiffness, offset, velocity, kt, slip, side = problem
    plant = fd.Oscillator(mass, stiffness, 0.01 * np.sqrt(stiffness * mass))
    omega = 0.9 * np.sqrt(stiffness / mass)
    result = fd.simulate(
        plant,
        fd.Jenkins(1.0, kt),
        fd.laws.Passive(slip),
        fd.Harmonic(1.0, omega),
        dt=2 * np.pi / omega / 50,
        duration=2 * 2 * np.pi / omega,
        x0=offset,
        v0=velocity,
        slider_position=offset + side * slip / kt,  # spring force -side * mu N
    )
    assert result.status == "ok", result.status
    # the limit holds up to the rounding of the given state (kt times the ulp of the offset)
    rounding = 1e-12 * kt * (abs(offset) + 1.0)
    assert np.all(np.abs(result.friction_force) <= slip * (1 + 1e-9) + rounding)
    assert result.statistics.max_mode_changes_per_step <= 8


@st.composite
def controlled_points(draw):
    """A Jenkins damper on the study's placeholder rig under one of the Coelho laws, at a
    frequency of 0.5-2 omega_n."""
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    name = draw(st.sampled_from(["case A", "case B", "case C", "case D"]))
    ratio = draw(st.floats(0.5, 2.0))
    return rig, laws(rig)[name], ratio * rig.natural_frequency


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(controlled_points())
def test_cycle_metrics_obey_the_friction_limit_and_energy_bounds(point):
    # whatever the law and whether or not an orbit is found: |f| <= mu N, the work per
    # period is not negative and is at most the largest slip force times the slip
    from fricdamp.analysis import cycle_metrics

    rig, law, omega = point
    ss = fd.steady_state(
        rig.plant, rig.contact, law, fd.Harmonic(1.0, omega), stagnation_periods=40
    )
    level = cycle_metrics(ss)
    mu = rig.contact.friction_coefficient
    assert level.friction_force_max <= mu * level.normal_force_max * (1 + 1e-12) + 1e-300
    assert level.friction_work >= 0.0 and level.sliding_distance >= 0.0
    assert (
        level.friction_work
        <= mu * level.normal_force_max * level.sliding_distance * (1 + 1e-9) + 1e-18
    )
    assert level.friction_force_rms <= level.friction_force_max * (1 + 1e-12)
    assert level.normal_force_rms <= level.normal_force_max * (1 + 1e-12)
    assert level.actuator_travel >= 0.0


@st.composite
def controlled_problems(draw):
    """A random oscillator and contact under one of the Coelho laws with random conditioning
    (force bounds, actuator lag and rate limit, peak band), from a random initial state."""
    mass = draw(st.floats(0.2, 5.0))
    stiffness = draw(st.floats(1.0, 400.0))
    damping = draw(st.floats(0.0, 2.0))
    mu = draw(st.floats(0.05, 1.0))
    kt = draw(st.floats(10.0, 2000.0))
    contact = fd.Jenkins(mu, kt) if draw(st.booleans()) else fd.Coulomb(mu)
    common = dict(
        minimum_force=draw(st.floats(0.0, 1.0)),
        maximum_force=draw(st.sampled_from([np.inf, 5.0, 50.0])),
        rate_limit=draw(st.sampled_from([np.inf, 100.0])),
        time_constant=draw(st.sampled_from([0.0, 0.05])),
        peak_band=draw(st.sampled_from([0.0, 1e-3])),
    )
    gain = draw(st.floats(1.0, 1e3))
    law = draw(
        st.sampled_from(
            [
                fd.laws.PeakOptimal(gain=gain, **common),
                fd.laws.SmartSpring(**common) if isinstance(contact, fd.Jenkins) else None,
                fd.laws.BoundaryLayer(gain=gain, eta=draw(st.floats(1e-3, 1.0)), **common),
                fd.laws.PredictiveBoundaryLayer(
                    gain=gain, eta=draw(st.floats(1e-3, 1.0)), **common
                ),
            ]
        ).filter(lambda item: item is not None)
    )
    excitation = fd.Harmonic(draw(st.floats(0.1, 20.0)), draw(st.floats(0.5, 30.0)))
    x0, v0 = draw(st.floats(-0.5, 0.5)), draw(st.floats(-2.0, 2.0))
    return fd.Oscillator(mass, stiffness, damping), contact, law, excitation, x0, v0


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(controlled_problems())
def test_controlled_contacts_keep_limits_energy_and_dissipate(problem):
    # the slip limit holds at the commanded normal force, the energy balance closes with
    # the released spring energy booked, and friction never supplies energy
    plant, contact, law, excitation, x0, v0 = problem
    result = fd.simulate(plant, contact, law, excitation, dt=0.01, duration=3.0, x0=x0, v0=v0)
    limit = contact.static_friction_coefficient * result.normal_force
    assert np.all(np.abs(result.friction_force) <= limit * (1 + 1e-9) + 1e-12)
    assert np.all(result.normal_force >= 0.0)
    scale = np.abs(result.input_work).max() + result.stored_energy.max() + 1e-30
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-8 * scale + 1e-14
    assert np.all(np.diff(result.friction_dissipation) >= -1e-12 * scale)
    # and the work is at most the largest slip force times the slip
    work = result.friction_dissipation[-1]
    largest = contact.friction_coefficient * result.normal_force.max()
    assert work <= largest * result.statistics.sliding_distance[0] * (1 + 1e-9) + 1e-12


@st.composite
def steady_problems(draw):
    """A random oscillator, contact and Coelho or passive law at a random frequency."""
    mass = draw(st.floats(0.2, 5.0))
    stiffness = draw(st.floats(1.0, 400.0))
    damping = draw(st.floats(0.0, 0.05)) * np.sqrt(stiffness * mass)
    mu = draw(st.floats(0.05, 1.0))
    kt = draw(st.floats(0.2, 5.0)) * stiffness
    jenkins = draw(st.booleans())
    contact = fd.Jenkins(mu, kt) if jenkins else fd.Coulomb(mu)
    force = draw(st.floats(0.1, 10.0))
    gain = draw(st.floats(0.2, 3.0)) * (kt / (2 * mu) if jenkins else stiffness / mu)
    eta = draw(st.floats(1e-3, 1.0)) * force / np.sqrt(stiffness * mass)
    laws = [
        fd.laws.Passive(draw(st.floats(0.0, 2.0)) * force / mu),
        fd.laws.PeakOptimal(gain=gain),
        fd.laws.BoundaryLayer(gain=gain, eta=eta),
        fd.laws.PredictiveBoundaryLayer(gain=gain, eta=eta),
    ]
    if jenkins:
        laws.append(fd.laws.SmartSpring())
    law = draw(st.sampled_from(laws))
    omega = draw(st.floats(0.5, 2.0)) * np.sqrt(stiffness / mass)
    steps = draw(st.sampled_from([50, 100, 200]))
    return fd.Oscillator(mass, stiffness, damping), contact, law, fd.Harmonic(force, omega), steps


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(steady_problems())
@example(  # a stale peak direction made this one's state leave after one period
    (
        fd.Oscillator(0.5, 335.137, 0.629),
        fd.Jenkins(0.84586, 82.768),
        fd.laws.SmartSpring(),
        fd.Harmonic(8.89119, 1.38376 * np.sqrt(335.137 / 0.5)),
        100,
    )
)
def test_a_steady_state_is_an_orbit_of_an_independent_run(problem):
    # whatever solved it: simulate from the returned state (x, v, sliders and the whole law
    # state) comes back to it after each of three orbits and retraces the orbit record
    plant, contact, law, excitation, steps = problem
    ss = fd.steady_state(
        plant, contact, law, excitation, steps_per_period=steps, stagnation_periods=40
    )
    if not ss.converged:
        return
    run = run_from_steady_state(
        ss, plant, contact, law, excitation, steps=steps, periods=3 * ss.order, every_step=True
    )
    scale = float(ss.amplitude[0]) + 1e-6 * excitation.amplitude / plant.stiffness
    ends = run.displacement[:: steps * ss.order]
    assert np.max(np.abs(ends - ss.state["state"][0][0])) <= 1e-8 * scale
    first = run.displacement[: steps * ss.order + 1]
    assert np.max(np.abs(first - ss.orbit.displacement)) <= 1e-12 * scale


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(steady_problems(), st.sampled_from(["up", "down"]))
def test_sweep_points_are_orbits_of_independent_runs(problem, direction):
    # along a sweep (continuation states, secant predictor, Broyden monodromies): every
    # converged point's state comes back after three orbits under simulate
    import fricdamp.analysis.sweep as sweep_module

    plant, contact, law, excitation, steps = problem
    natural = np.sqrt(plant.stiffness / plant.mass)
    solved = []

    def recorded(*args, **kwargs):
        result = fd.steady_state(*args, **kwargs)
        solved.append(result)
        return result

    original = sweep_module.steady_state
    sweep_module.steady_state = recorded
    try:
        fd.frequency_sweep(
            plant,
            contact,
            law,
            np.linspace(0.6, 1.8, 8) * natural,
            force_amplitude=excitation.amplitude,
            jobs=1,
            progress=False,
            steps_per_period=steps,
            stagnation_periods=40,
            direction=direction,
        )
    finally:
        sweep_module.steady_state = original
    for ss in (s for s in solved if s.converged):
        run = run_from_steady_state(
            ss,
            plant,
            contact,
            law,
            fd.Harmonic(excitation.amplitude, ss.omega),
            steps=steps,
            periods=3 * ss.order,
        )
        ends = run.displacement[:: ss.order]
        scale = float(ss.amplitude[0]) + 1e-6 * excitation.amplitude / plant.stiffness
        assert np.max(np.abs(ends - ss.state["state"][0][0])) <= 1e-8 * scale
