"""Law metrics against closed forms the code does not use.

A Jenkins element whose deformation goes monotonically from -U to U and back each period
traces a parallelogram: slip force mu N, friction work 4 mu N (U - mu N / kt) and sliding
distance 4 (U - mu N / kt) per period. A sweep of a linear oscillator peaks where the
receptance 1 / |k - m w^2 + i c w| does on the same grid.
"""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.analysis import cycle_metrics, linear_peak, linear_response, peak_reduction
from fricdamp.analysis import metrics as metrics_module
from fricdamp.errors import ParameterError
from fricdamp.studies.coelho2014 import Rig

RIG = Rig()
WN = RIG.natural_frequency
MU = RIG.contact.friction_coefficient
KT = RIG.contact.tangential_stiffness


def _extremes(u):
    """Largest and smallest value of a sampled smooth signal, each refined by the parabola
    through its three samples (100 samples a period alone read 5e-5 low, refined 1e-6)."""
    values = []
    for signal in (u, -u):
        i = int(np.argmax(signal[:-1]))
        a, b, c = signal[i - 1], signal[i], signal[i + 1]
        values.append(b - 0.125 * (c - a) ** 2 / (a - 2 * b + c))
    return values[0], -values[1]


@pytest.mark.parametrize("ratio, normal", [(0.7, 0.5), (1.3, 2.0), (1.6, 5.0)])
def test_a_passive_jenkins_loop_has_the_parallelogram_work_and_slip(ratio, normal):
    # a fine record (the exact method does not need it; the peak reading does)
    ss = fd.steady_state(
        RIG.plant,
        RIG.contact,
        fd.laws.Passive(normal),
        fd.Harmonic(1.0, ratio * WN),
        steps_per_period=1000,
    )
    assert ss.converged
    deformation = ss.orbit.deformation
    # the regime of the closed form: one rise and one fall per period, slipping on both
    rises = np.diff(deformation) > 0
    assert np.count_nonzero(rises[1:] != rises[:-1]) <= 2 + int(rises[0] != rises[-1])
    top, bottom = _extremes(deformation)
    slip = MU * normal
    travel = top - bottom - 2 * slip / KT  # the slider's travel each way
    assert travel > 0.0
    level = cycle_metrics(ss)
    assert level.friction_force_max == pytest.approx(slip, rel=1e-9)
    assert level.friction_work == pytest.approx(2 * slip * travel, rel=1e-8)
    assert level.sliding_distance == pytest.approx(2 * travel, rel=1e-8)
    assert level.orbit_periods == 1 and ss.orbit.time.size == 1001
    assert level.normal_force_max == normal and level.normal_force_rms == pytest.approx(normal)
    assert level.actuator_travel == 0.0
    assert 0.0 < level.friction_force_rms < slip
    assert level.converged and level.orbit_periods == 1


def test_case_a_dissipates_kt_u_squared_with_little_actuator_travel():
    # N = kt |P[u]| / (2 mu) with P the last sampled peak: mu N = kt U / 2, the optimum,
    # so W = kt U^2 and the slider travels U each way; N moves only between the sampled
    # values of the peak and the valley (the law samples u every step)
    ss = fd.steady_state(RIG.plant, RIG.contact, fd.laws.PeakOptimal(), fd.Harmonic(1.0, WN))
    assert ss.converged and ss.order == 1
    u = ss.orbit.deformation
    top, bottom = _extremes(u)
    level = cycle_metrics(ss)
    gain = KT / (2 * MU)
    sampled = abs(np.max(u) - abs(np.min(u)))
    assert level.actuator_travel == pytest.approx(2 * gain * sampled, rel=1e-6)
    assert level.friction_work == pytest.approx(KT * (0.5 * (top - bottom)) ** 2, rel=1e-3)
    assert level.sliding_distance == pytest.approx(top - bottom, rel=1e-3)


def _linear_sweep(normal, omegas):
    return fd.frequency_sweep(
        RIG.plant,
        RIG.contact,
        fd.laws.Passive(normal),
        omegas,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
    )


def test_peak_reduction_between_two_linear_sweeps_is_the_closed_forms():
    # N = 0: the bare oscillator (k, c); N huge: stuck, stiffness k + kt
    omegas = np.linspace(0.5, 2.0, 61) * WN
    free, stuck = _linear_sweep(0.0, omegas), _linear_sweep(1e6, omegas)
    m, k, c = RIG.plant.mass, RIG.plant.stiffness, RIG.plant.damping
    free_peak = np.max(1.0 / np.abs(k - m * omegas**2 + 1j * c * omegas))
    stuck_peak = np.max(1.0 / np.abs(k + KT - m * omegas**2 + 1j * c * omegas))
    expected = 20 * np.log10(free_peak / stuck_peak)
    assert expected > 1.0  # the grid sees the sharper free peak
    assert peak_reduction(stuck, free) == pytest.approx(expected, abs=1e-6)
    assert peak_reduction(free, stuck) == pytest.approx(-expected, abs=1e-6)
    assert peak_reduction(free, free) == 0.0


def test_peak_reduction_can_leave_out_irregular_points():
    omegas = np.array([1.0, 1.02, 1.5, 1.6]) * WN
    smart = fd.frequency_sweep(
        RIG.plant,
        RIG.contact,
        fd.laws.SmartSpring(),
        omegas,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        stagnation_periods=60,
    )
    free = _linear_sweep(0.0, omegas)
    assert not smart.converged.all() and smart.converged.any()
    everything = peak_reduction(smart, free)
    periodic = peak_reduction(smart, free, converged_only=True)
    peak = np.max(np.abs(free.receptance))
    assert everything == pytest.approx(20 * np.log10(peak / np.max(np.abs(smart.receptance))))
    assert periodic == pytest.approx(
        20 * np.log10(peak / np.max(np.abs(smart.receptance[smart.converged])))
    )


def test_bad_inputs_are_refused():
    omegas = np.linspace(0.9, 1.1, 5) * WN
    free = _linear_sweep(0.0, omegas)
    other = _linear_sweep(0.0, omegas * 1.01)
    with pytest.raises(ParameterError, match="same frequencies"):
        peak_reduction(free, other)
    with pytest.raises(ParameterError, match="FrequencySweep"):
        peak_reduction(np.ones(5), free)
    with pytest.raises(ParameterError, match="SteadyState"):
        cycle_metrics(free)


def test_a_structure_without_contacts_has_zero_metrics_and_its_linear_receptance():
    plant = fd.Oscillator(1.0, 100.0, 0.5)
    omegas = np.array([8.0, 10.0, 12.0])
    # the orbit to 1e-12 (the default 1e-10 bounds the receptance's error by about 1e-9
    # here: the period map contracts by only 0.88)
    sweep = fd.frequency_sweep(
        plant, None, [], omegas, force_amplitude=1.0, jobs=1, progress=False, tolerance=1e-12
    )
    assert sweep.converged.all()
    expected = 1.0 / (100.0 - omegas**2 + 0.5j * omegas)
    np.testing.assert_allclose(sweep.receptance, expected, rtol=1e-11)
    assert np.all(sweep.friction_force_max == 0.0) and np.all(sweep.normal_force_max == 0.0)


def test_linear_peak_of_the_oscillator_is_the_closed_form_free_and_stuck():
    # 1 / (2 zeta sqrt(1 - zeta^2) k) at omega_n sqrt(1 - 2 zeta^2), stuck with k + kt
    m, k, c = RIG.plant.mass, RIG.plant.stiffness, RIG.plant.damping
    band = (0.5 * WN, 2.0 * WN)
    for contacts, stiffness in (((), k), (RIG.contact, k + KT), ([RIG.contact], k + KT)):
        zeta = c / (2 * np.sqrt(stiffness * m))
        peak = linear_peak(RIG.plant, contacts, band=band)
        assert peak.magnitude == pytest.approx(
            1 / (2 * zeta * np.sqrt(1 - zeta**2) * stiffness), rel=1e-12
        )
        assert peak.omega == pytest.approx(np.sqrt(stiffness / m * (1 - 2 * zeta**2)), rel=1e-7)
        assert peak.band == band
        # the receptance there, and linear_response, are the oscillator's
        direct = 1 / (stiffness - m * peak.omega**2 + 1j * c * peak.omega)
        assert peak.frequency_response == pytest.approx(direct, rel=1e-12)
        assert linear_response(RIG.plant, contacts, peak.omega) == pytest.approx(direct)


def test_linear_peak_of_a_chain_is_where_the_exact_integrator_peaks():
    # two masses, a Jenkins contact between them; stuck = a normal force it never slips at
    plant = fd.Chain(
        masses=[1.0, 0.5],
        coupling_stiffness=[2e4],
        coupling_damping=[3.0],
        ground_stiffness=[3e4, 0.0],
        ground_damping=[2.0, 0.0],
    )
    contact = fd.Jenkins(0.3, 1e4, dof=1, other_dof=0)
    for law, contacts in ((fd.laws.Passive(0.0), ()), (fd.laws.Passive(1e5), contact)):
        peak = linear_peak(plant, contacts, dof=1, band=(50.0, 400.0))

        def simulated(omega, law=law):
            ss = fd.steady_state(plant, contact, law, fd.Harmonic(1.0, omega), steps_per_period=64)
            assert ss.converged
            return abs(ss.receptance[1])

        top = simulated(peak.omega)
        assert top == pytest.approx(peak.magnitude, rel=1e-8)
        # a per mille off the peak the response is lower, on both sides
        assert simulated(peak.omega * 0.999) < top and simulated(peak.omega * 1.001) < top


def test_linear_peak_at_the_band_end_and_in_the_default_band():
    below = linear_peak(RIG.plant, band=(0.2 * WN, 0.8 * WN))
    assert below.omega == pytest.approx(0.8 * WN)
    assert below.magnitude == pytest.approx(abs(linear_response(RIG.plant, (), 0.8 * WN)))
    # the default band, 0 to twice the highest natural frequency, holds the resonance
    assert linear_peak(RIG.plant).omega == pytest.approx(WN, rel=1e-3)


def test_linear_peak_refuses_what_it_cannot_answer():
    with pytest.raises(ParameterError, match="rigid constraint"):
        linear_peak(RIG.plant, fd.Coulomb(0.2))
    with pytest.raises(ParameterError, match="no finite peak"):
        linear_peak(fd.Oscillator(1.0, 1e4, 0.0))
    with pytest.raises(ParameterError, match="0 <= low < high"):
        linear_peak(RIG.plant, band=(2 * WN, WN))
    with pytest.raises(ParameterError, match="band must be"):
        linear_peak(RIG.plant, band=WN)
    with pytest.raises(ParameterError, match="dof must be < 1"):
        linear_peak(RIG.plant, dof=1)
    with pytest.raises(ParameterError, match="other_dof is 3"):
        linear_peak(RIG.plant, fd.Jenkins(0.2, 1e4, dof=0, other_dof=3))
    with pytest.raises(ParameterError, match="Oscillator, Chain or Structure"):
        linear_peak("rig")
    with pytest.raises(ParameterError, match="omegas must be finite"):
        linear_response(RIG.plant, (), [WN, np.nan])


def test_peak_reduction_against_an_exact_reference_peak():
    omegas = np.linspace(0.5, 2.0, 60) * WN  # 1.0085 omega_n the nearest to resonance
    stuck = _linear_sweep(1e6, omegas)
    free = linear_peak(RIG.plant, band=(omegas[0], omegas[-1]))
    expected = 20 * np.log10(free.magnitude / np.max(np.abs(stuck.receptance)))
    assert peak_reduction(stuck, free.magnitude) == pytest.approx(expected, rel=1e-12)
    # the grid's free peak is lower than the exact one: the swept reference reads less
    assert peak_reduction(stuck, _linear_sweep(0.0, omegas)) < expected - 1.0
    for bad in (0.0, -1.0, np.nan, np.inf, True):
        with pytest.raises(ParameterError, match="reference"):
            peak_reduction(stuck, bad)


def test_linear_peak_of_the_transmissibility_is_the_closed_form():
    # |T| = |k + i c w| / |k - m w^2 + i c w| peaks at r^2 = (sqrt(1 + 8 zeta^2) - 1) / (4 zeta^2)
    m, k, c = RIG.plant.mass, RIG.plant.stiffness, RIG.plant.damping
    for contacts, stiffness in (((), k), (RIG.contact, k + KT)):
        zeta = c / (2 * np.sqrt(stiffness * m))
        ratio = np.sqrt((np.sqrt(1 + 8 * zeta**2) - 1) / (4 * zeta**2))
        omega = ratio * np.sqrt(stiffness / m)
        closed = (stiffness + 1j * c * omega) / (stiffness - m * omega**2 + 1j * c * omega)
        peak = linear_peak(RIG.plant, contacts, excitation="base", band=(0.5 * WN, 2.0 * WN))
        assert peak.excitation == "base"
        assert peak.omega == pytest.approx(omega, rel=1e-7)
        assert peak.magnitude == pytest.approx(abs(closed), rel=1e-12)


def test_linear_transmissibility_is_the_base_motion_sweep():
    # a chain on a moving support, a Jenkins contact between the masses and one to the
    # support, both stuck (a normal force they never slip at) and both free
    plant = fd.Chain(
        masses=[1.0, 0.5],
        coupling_stiffness=[2e4],
        coupling_damping=[3.0],
        ground_stiffness=[3e4, 1e4],
        ground_damping=[2.0, 1.0],
    )
    contacts = [fd.Jenkins(0.3, 1e4, dof=1, other_dof=0), fd.Jenkins(0.3, 5e3, dof=0)]
    omegas = np.linspace(60.0, 400.0, 9)
    for normal, stuck in ((0.0, ()), (1e5, contacts)):
        sweep = fd.frequency_sweep(
            plant,
            contacts,
            [fd.laws.Passive(normal)] * 2,
            omegas,
            base_amplitude=1e-3,
            dof=1,
            jobs=1,
            progress=False,
            steps_per_period=64,
        )
        assert sweep.converged.all()
        expected = linear_response(plant, stuck, omegas, excitation="base", dof=1)
        np.testing.assert_allclose(sweep.transmissibility, expected, rtol=1e-8)
    with pytest.raises(ParameterError, match="excitation must be one of"):
        linear_response(plant, (), omegas, excitation="ground")


@pytest.mark.parametrize("grounded", [True, False])
def test_linear_peak_of_a_larger_structure_through_its_modes_is_the_direct_one(
    grounded, monkeypatch
):
    # 20 masses in a chain (above DIRECT_DOFS: surveyed through the modes), a stuck Jenkins
    # contact between two of them; without the ground spring a rigid-body pair at 0 (its
    # eigenvectors still conditioned well enough for the modal sum here), the band leaving
    # omega = 0 out
    n = 20
    plant = fd.Chain(
        masses=np.linspace(1.0, 2.0, n),
        coupling_stiffness=np.full(n - 1, 1e4),
        coupling_damping=np.full(n - 1, 0.5),
        ground_stiffness=np.r_[5e3 if grounded else 0.0, np.zeros(n - 1)],
        ground_damping=np.r_[0.3 if grounded else 0.0, np.zeros(n - 1)],
    )
    contact = fd.Jenkins(0.3, 3e3, dof=12, other_dof=11)
    options = dict(dof=n - 1, excitation_dof=0, band=(5.0, 250.0))
    assert n > metrics_module.DIRECT_DOFS
    surveyed = linear_peak(plant, contact, **options)
    # on a moving support too (its springs and a stuck contact to it pull the chain)
    grounded_contacts = [contact, fd.Jenkins(0.3, 2e3, dof=5)]
    base_options = dict(excitation="base", dof=n - 1, band=(5.0, 250.0))
    base = linear_peak(plant, grounded_contacts, **base_options) if grounded else None
    # where the modes are unusable (modal() None) the survey is direct, in chunks of
    # SOLVE_BYTES: here a few frequencies each
    with monkeypatch.context() as patch:
        patch.setattr(metrics_module._Linear, "modal", lambda self: None)
        patch.setattr(metrics_module, "SOLVE_BYTES", 7 * 16 * n * n)
        fallback = linear_peak(plant, contact, **options)
    monkeypatch.setattr(metrics_module, "DIRECT_DOFS", 1000)
    direct = linear_peak(plant, contact, **options)
    assert surveyed.magnitude == pytest.approx(direct.magnitude, rel=1e-12)
    assert surveyed.omega == pytest.approx(direct.omega, rel=1e-7)
    assert fallback.magnitude == pytest.approx(direct.magnitude, rel=1e-12)
    assert fallback.omega == pytest.approx(direct.omega, rel=1e-7)
    if grounded:
        direct_base = linear_peak(plant, grounded_contacts, **base_options)
        assert base.magnitude == pytest.approx(direct_base.magnitude, rel=1e-12)
    if grounded:  # and the exact integrator's orbit there
        ss = fd.steady_state(
            plant,
            contact,
            fd.laws.Passive(1e6),
            fd.Harmonic(1.0, surveyed.omega),
            steps_per_period=64,
        )
        assert abs(ss.receptance[n - 1]) == pytest.approx(surveyed.magnitude, rel=1e-7)
