"""Semi-active laws of Coelho et al. (cases A-D): energy per cycle, homogeneity, conditioning."""

import dataclasses
import math

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import ParameterError

AMPLITUDE, KT, MU = 1e-3, 1e4, 0.5
RIGID = fd.Oscillator(1e15, 0.0, 0.0)  # does not move: the support prescribes u


def _prescribed(law, steps_per_period, phase, cycles):
    """The Jenkins element under prescribed deformation u = -X cos(t + phase) (period 1 s)."""
    return fd.simulate(
        RIGID,
        fd.Jenkins(MU, KT),
        law,
        fd.BaseMotion(AMPLITUDE, 2 * np.pi, phase=phase),
        dt=1.0 / steps_per_period,
        duration=float(cycles),
    )


def _cycle_energy(law, steps_per_period=200, phase=0.0, cycles=5):
    """Friction energy over one cycle of prescribed deformation u = -X cos(t + phase)."""
    result = _prescribed(law, steps_per_period, phase, cycles)
    end = result.time.size - 1 - steps_per_period // 4
    return (
        result.friction_dissipation[end] - result.friction_dissipation[end - steps_per_period]
    ) / (KT * AMPLITUDE**2)


def test_case_a_dissipates_kt_u_squared_per_cycle():
    # peaks fall on samples, so P[u] = X exactly and the loop is the optimal parallelogram
    assert _cycle_energy(fd.laws.PeakOptimal()) == pytest.approx(1.0, rel=1e-9)


def test_case_a_default_gain_is_the_optimum():
    gains = np.array([0.3, 0.4, 0.5, 0.6, 0.7]) * KT / MU
    energies = [_cycle_energy(fd.laws.PeakOptimal(gain=g)) for g in gains]
    assert int(np.argmax(energies)) == 2
    # and each matches the parallelogram 4 Fs (X - Fs/kt) with Fs = mu g X
    for g, e in zip(gains, energies, strict=True):
        fs = MU * g * AMPLITUDE
        assert e == pytest.approx(4 * fs * (AMPLITUDE - fs / KT) / (KT * AMPLITUDE**2), rel=1e-9)


@pytest.mark.parametrize("on_factor, expected", [(0.5, 0.75), (1.0, 1.0)])
def test_case_b_energy_converges_to_the_reconstruction(on_factor, expected):
    # the on/off switch acts at law samples, so the energy converges as the sample shrinks
    errors = []
    for steps in (200, 800, 3200):
        energy = _cycle_energy(fd.laws.SmartSpring(on_factor=on_factor), steps, phase=0.1)
        errors.append(abs(energy - expected))
    assert errors[-1] < 5e-3
    assert errors[0] > errors[2]


def _cycle_sliding(law, steps_per_period, phase=0.1):
    """Sliding distance of the fifth cycle of prescribed u = -X cos(t + phase), over X:
    the fifth cycle's run minus the fourth's (the runs agree up to the end of the fourth)."""
    totals = [
        _prescribed(law, steps_per_period, phase, cycles).statistics.sliding_distance[0]
        for cycles in (4, 5)
    ]
    return (totals[1] - totals[0]) / AMPLITUDE


@pytest.mark.parametrize("on_factor", [0.5, 1.0])
def test_case_b_slides_four_amplitudes_per_cycle(on_factor):
    # each half cycle: stuck from u = 0 (gripped with no force) until the slip force, sliding
    # to the peak, then switched off at the peak: the slider jumps back by its force over kt
    # (the stored energy lost), and slides freely back to u = 0: U in all on the way out
    # (U/2 + U/2 for on_factor 1/2; 0 + U for 1) and U on the way back, 4 U per cycle
    assert _cycle_sliding(fd.laws.SmartSpring(on_factor=on_factor), 3200) == pytest.approx(
        4.0, rel=5e-3
    )


def test_case_a_slides_two_amplitudes_per_cycle():
    # the optimal parallelogram, slip force kt X / 2: the slider travels X / 2 each way twice
    assert _cycle_sliding(fd.laws.PeakOptimal(), 200, phase=0.0) == pytest.approx(2.0, rel=1e-9)


def test_case_a_is_homogeneous_of_degree_one():
    plant = fd.Oscillator(1.0, (2 * np.pi) ** 2, 0.05)
    contact = fd.Jenkins(MU, 3 * (2 * np.pi) ** 2)
    runs = [
        fd.simulate(
            plant,
            contact,
            fd.laws.PeakOptimal(),
            fd.Harmonic(f, 2 * np.pi * 1.1),
            dt=0.005,
            duration=10.0,
        )
        for f in (1.0, 3.0)
    ]
    scale = np.abs(runs[1].displacement).max()
    np.testing.assert_allclose(
        runs[1].displacement, 3.0 * runs[0].displacement, rtol=0, atol=1e-11 * scale
    )
    np.testing.assert_allclose(
        runs[1].normal_force, 3.0 * runs[0].normal_force, rtol=1e-9, atol=1e-12
    )
    assert runs[0].normal_force.max() > 0.0


@pytest.mark.parametrize(
    "law",
    [
        fd.laws.BoundaryLayer(gain=KT, eta=1e-3),
        fd.laws.PredictiveBoundaryLayer(gain=KT, eta=1e-3),
        fd.laws.PredictiveBoundaryLayer(
            gain=KT, eta=1e-3, predictor="harmonic", omega=2 * np.pi, horizon=0.01
        ),
        fd.laws.BoundaryLayer(gain=KT, eta=1e-3, phi="saturation"),
    ],
)
def test_boundary_layer_laws_bound_the_force_by_gain_times_peak(law):
    result = fd.simulate(
        RIGID,
        fd.Jenkins(MU, KT),
        law,
        fd.BaseMotion(AMPLITUDE, 2 * np.pi),
        dt=1 / 200,
        duration=3.0,
    )
    assert np.all(result.normal_force <= KT * AMPLITUDE * (1 + 1e-9))
    # the force vanishes near velocity reversals (the boundary layer) and is large between
    assert result.normal_force.max() > 0.9 * KT * AMPLITUDE
    assert np.any(result.normal_force[200:] < 0.2 * KT * AMPLITUDE)


def test_law_step_matches_the_formula_outside_a_simulation():
    law = fd.laws.BoundaryLayer(gain=100.0, eta=0.5, initial_peak=0.02, sample_period=0.01)
    observation = fd.laws.Observation(0.0, 0.01, 0.3, 0.0, 0.0, 0.01, 0.3)
    force, state = law.step(observation, law.initial_state())
    assert force == pytest.approx(100.0 * 0.02 * math.tanh(0.3 / 0.5))


def test_conditioning_clips_lags_and_rate_limits():
    base = dict(gain=1000.0, initial_peak=0.01, sample_period=0.01)
    observation = fd.laws.Observation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # raw command 10 N
    assert fd.laws.PeakOptimal(**base).step(observation, np.zeros(6) + [0.01, 0, 0, 0, 0, 0])[
        0
    ] == pytest.approx(10.0)
    state = fd.laws.PeakOptimal(**base).initial_state()
    assert fd.laws.PeakOptimal(maximum_force=4.0, **base).step(observation, state)[0] == 4.0
    assert (
        fd.laws.PeakOptimal(minimum_force=12.0, **base).step(
            observation, fd.laws.PeakOptimal(minimum_force=12.0, **base).initial_state()
        )[0]
        == 12.0
    )
    assert fd.laws.PeakOptimal(rate_limit=100.0, **base).step(observation, state)[0] == (
        pytest.approx(1.0)
    )
    lagged = fd.laws.PeakOptimal(time_constant=0.01, **base).step(observation, state)[0]
    assert lagged == pytest.approx(10.0 * (1 - math.exp(-1.0)))


def test_peak_detector_band_ignores_noise():
    rng = np.random.default_rng(0)
    clean = fd.laws.PeakOptimal(gain=1.0, sample_period=1.0)
    banded = fd.laws.PeakOptimal(gain=1.0, sample_period=1.0, peak_band=0.05)
    t = np.linspace(0, 4 * np.pi, 400)
    u = np.sin(t) + 0.01 * rng.normal(size=t.size)
    peaks = {}
    for name, law in (("clean", clean), ("banded", banded)):
        state = law.initial_state()
        values = []
        for ui in u:
            force, state = law.step(fd.laws.Observation(0, ui, 0, 0, 0, ui, 0), state)
            values.append(force)
        peaks[name] = np.unique(np.round(values, 12))
    # noise makes the band-less detector see many spurious extrema; the band sees ~4
    assert peaks["clean"].size > 20
    assert peaks["banded"].size <= 6
    assert np.all(peaks["banded"][1:] > 0.95)


@pytest.mark.parametrize(
    "law", [fd.laws.PeakOptimal, fd.laws.BoundaryLayer, fd.laws.PredictiveBoundaryLayer]
)
def test_gain_none_needs_a_jenkins_contact(law):
    with pytest.raises(ParameterError, match=f"{law.__name__}: gain=None means kt / \\(2 mu\\)"):
        fd.simulate(
            fd.Oscillator(1.0, 1.0),
            fd.Coulomb(0.3),
            law(),
            None,
            dt=0.01,
            duration=0.1,
        )


@pytest.mark.parametrize("law", [fd.laws.BoundaryLayer, fd.laws.PredictiveBoundaryLayer])
def test_cases_c_and_d_default_to_the_case_a_gain(law):
    # gain None is kt / (2 mu): the run equals the one with that gain given, and the
    # damper works (the default was once gain 0, a free damper)
    default = _prescribed(law(eta=1e-3), 200, 0.0, 3)
    given = _prescribed(law(gain=KT / (2 * MU), eta=1e-3), 200, 0.0, 3)
    np.testing.assert_array_equal(default.normal_force, given.normal_force)
    assert default.normal_force.max() > 0.5 * KT / (2 * MU) * AMPLITUDE  # N = g |P[u]|


@pytest.mark.parametrize(
    "factory, name",
    [
        (lambda: fd.laws.BoundaryLayer(gain=1.0, eta=0.0), "eta"),
        (lambda: fd.laws.BoundaryLayer(gain=-1.0, eta=1.0), "gain"),
        (lambda: fd.laws.BoundaryLayer(gain=1.0, phi="cubic"), "phi"),
        (lambda: fd.laws.PeakOptimal(minimum_force=5.0, maximum_force=1.0), "maximum_force"),
        (lambda: fd.laws.PeakOptimal(rate_limit=0.0), "rate_limit"),
        (lambda: fd.laws.PredictiveBoundaryLayer(gain=1.0, predictor="oracle"), "predictor"),
        (lambda: fd.laws.PredictiveBoundaryLayer(gain=1.0, predictor="harmonic"), "omega"),
    ],
)
def test_bad_law_parameters(factory, name):
    with pytest.raises(ParameterError, match=name):
        factory()


def test_registry_names():
    import typing

    from fricdamp.config import LawConfig

    names = {"passive", "case-a", "case-b", "case-c", "case-d", "schedule"}
    assert set(fd.laws.REGISTRY) == names
    # configs take exactly the registry's names
    assert set(typing.get_args(LawConfig.model_fields["name"].annotation)) == names


@pytest.mark.parametrize(
    "law, remembered",
    [
        (fd.laws.PeakOptimal(), False),
        (fd.laws.PeakOptimal(time_constant=2e-3), True),
        (fd.laws.BoundaryLayer(gain=5e5, eta=1e-3, rate_limit=50.0), True),
    ],
)
def test_state_left_out_of_shooting_is_state_the_period_map_cannot_depend_on(law, remembered):
    # continuous_state leaves out the actuator output unless a lag or rate limit remembers
    # it: the end of a period must then not depend on the output it started with
    from fricdamp.sim import prepare

    plant, contact = fd.Oscillator(1.0, 2.5e4, 3.16), fd.Jenkins(0.2, 5e4)
    omega = 200.0
    period = 2 * np.pi / omega
    prepared = prepare(
        plant, contact, law, fd.Harmonic(1.0, omega), dt=period / 100, duration=period
    )
    warm = prepared.run(0.0, 0.0).final_state
    ends = []
    for output in (warm["law_state"][0, 4], 3.0 * warm["law_state"][0, 4] + 1.0):
        law_state = warm["law_state"].copy()
        law_state[0, 4] = output
        ends.append(
            prepared.final_state(warm["y"][:1], warm["y"][1:2], warm["slider_position"], law_state)
        )
    same = all(np.array_equal(a, b) for a, b in zip(ends[0], ends[1], strict=True))
    assert same is not remembered
    assert (4 in law.continuous_state) is remembered


def test_a_thin_boundary_layer_sampled_coarsely_makes_the_loop_chaotic():
    # the study's placeholder rig under a chirp through resonance, case C at the study's
    # gain sampled at 1 kHz (40 samples a period at omega_n): two runs whose friction
    # coefficients differ by 1e-9, their displacements compared
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    dt, steps = 1e-3, 1500
    time = np.arange(steps + 1) * dt
    wn = rig.natural_frequency
    excitation = fd.ForceSeries(time, np.sin(0.5 * wn * time + 0.5 * wn * time**2))

    def divergence(eta, sample_period):
        runs = [
            fd.simulate(
                rig.plant,
                fd.Jenkins(mu, rig.contact.tangential_stiffness),
                dataclasses.replace(laws(rig, eta=eta)["case C"], sample_period=sample_period),
                excitation,
                dt=sample_period,
                duration=steps * dt,
            ).displacement
            for mu in (0.2, 0.2 * (1 + 1e-9))
        ]
        return np.max(np.abs(runs[1] - runs[0])) / np.max(np.abs(runs[0]))

    assert divergence(1e-3, dt) > 1e-2  # chatter: the perturbation grows to the response's size
    assert divergence(1e-2, dt) < 1e-7  # a thicker layer: regular
    # a controller eight times faster amplifies the perturbation (1.1e-6 here) but keeps it small
    assert divergence(1e-3, dt / 8) < 1e-4
