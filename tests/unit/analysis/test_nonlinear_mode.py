"""Nonlinear modes against results they did not produce: Griffin's describing function of
the Jenkins element in closed form (frequency, damping ratio and the forced response it
implies), the linear modes of the structure with its dampers stuck and free (scipy's
generalised eigenproblem), and the energy the dampers and the structure's damping
dissipate per cycle."""

import matplotlib
import numpy as np
import pytest
from conftest import jenkins_describing_function
from scipy.linalg import eigh
from scipy.optimize import brentq

import fricdamp as fd
from fricdamp.analysis import nonlinear_mode
from fricdamp.errors import ParameterError

matplotlib.use("Agg")

MASS, STIFFNESS = 1.0, 2.5e4
PLANT = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.01)
WN = np.sqrt(STIFFNESS / MASS)
DAMPER = fd.Jenkins(0.2, 5e4)
NORMAL = 2.0
KT, LIMIT = 5e4, 0.4  # N/m, N: slip onset at 8 um
AMPLITUDES = np.geomspace(1e-6, 1e-2, 30)  # m (unit mass: modal amplitude = displacement)


def describing_function(amplitude):
    """Griffin's describing function of this damper (N/m) at deformation amplitude (m)."""
    return jenkins_describing_function(amplitude, KT, LIMIT)


def test_one_harmonic_is_the_describing_function():
    # omega^2 = (k + Re D) / m; xi m = c + Im D / omega; zeta = xi / (2 omega)
    # the loop integrated exactly: to rounding whatever the grid that brackets its
    # transitions (the sampled AFT of sessions 13-18: 1.3e-6 at 2048 samples)
    errors = []
    for samples in (4, 128, 2048):
        mode = nonlinear_mode(PLANT, DAMPER, NORMAL, AMPLITUDES, harmonics=1, samples=samples)
        assert mode.converged.all()
        d = np.array([describing_function(a) for a in mode.modal_amplitude])
        omega = np.sqrt((STIFFNESS + d.real) / MASS)
        zeta = (PLANT.damping + d.imag / omega) / MASS / (2 * omega)
        errors.append(
            max(
                np.max(np.abs(mode.frequency / omega - 1)),
                np.max(np.abs(mode.damping_ratio / zeta - 1)),
            )
        )
    assert max(errors) < 1e-11
    # from the stuck oscillator (sqrt 3 omega_n) towards the free one
    assert mode.frequency[0] == pytest.approx(np.sqrt(3) * WN, rel=1e-12)
    assert mode.frequency[-1] == pytest.approx(WN, rel=1e-4)
    # stuck for the angle beta = arccos(1 - 2 slip / U) after each reversal
    beta = np.arccos(1 - 2 * LIMIT / KT / AMPLITUDES[-1])
    assert mode.stick_fraction[0, 0] == 1.0
    assert mode.stick_fraction[-1, 0] == pytest.approx(beta / np.pi, abs=2 / 2048)
    np.testing.assert_allclose(np.abs(mode.mode_shape[:, 0]), 1.0, rtol=1e-12)
    np.testing.assert_allclose(mode.amplitude[:, 0], mode.modal_amplitude, rtol=1e-12)
    # the amplitudes asked for, and rows between them where the properties change fast
    np.testing.assert_array_equal(mode.modal_amplitude[mode.requested], AMPLITUDES)
    assert (~mode.requested).sum() > 50
    properties = np.stack([mode.frequency, mode.damping_ratio])
    assert np.max(np.abs(properties[:, 1:] / properties[:, :-1] - 1)) <= 0.02


def test_added_rows_resolve_the_resonance_between_coarse_amplitudes():
    coarse = np.geomspace(1e-6, 1e-2, 9)
    for force in (1.0, 3.0):
        peaks = []
        for max_change in (None, 0.02):
            mode = nonlinear_mode(
                PLANT, DAMPER, NORMAL, coarse, harmonics=1, samples=2048, max_change=max_change
            )
            synthesis = mode.forced_response(force)
            refined = np.geomspace(0.97, 1.03, 601) * synthesis.peak_omega
            peak = max(describing_response(w, force) for w in refined) / force
            peaks.append(synthesis.peak_receptance / peak - 1)
        assert abs(peaks[0]) > 1e-2 and abs(peaks[1]) < 1e-3


def test_the_negative_damping_puts_in_what_friction_and_viscosity_take_out():
    mode = nonlinear_mode(PLANT, DAMPER, NORMAL, AMPLITUDES, harmonics=5, samples=1024)
    assert mode.converged.all()
    amplitudes = mode.modal_amplitude
    # a Jenkins loop at amplitude U >= slip: 4 mu N (U - mu N / kt) per cycle (first
    # harmonic dominant, so close to it)
    taken = mode.energy_per_cycle[:, 0] + mode.viscous_energy_per_cycle
    # the loop's work integrated exactly, as the balance's harmonics are: the energy
    # balance closes to the solver's tolerance (the sampled loop's trapezoids before
    # session 19: 6e-6 at 1024 samples)
    np.testing.assert_allclose(mode.dissipation_per_cycle, taken, rtol=1e-9)
    slipping = amplitudes > 10 * LIMIT / KT
    loop = 4 * LIMIT * (mode.amplitude[:, 0] - LIMIT / KT)
    np.testing.assert_allclose(mode.energy_per_cycle[slipping, 0], loop[slipping], rtol=1e-3)


def structure():
    """Three masses in a row, mass-proportional damping alpha M (so the linear modes'
    damping ratios are alpha / (2 omega) exactly), dampers at the tip and between 0 and 1."""
    mass = np.diag([1.0, 0.8, 0.5])
    stiffness = np.array([[3e4, -1.5e4, 0.0], [-1.5e4, 2.5e4, -1e4], [0.0, -1e4, 1e4]])
    alpha = 2.0
    plant = fd.Structure(mass, stiffness, alpha * mass)
    dampers = [fd.Jenkins(0.3, 8e3, dof=2), fd.Jenkins(0.2, 4e3, dof=1, other_dof=0)]
    return plant, dampers, alpha, mass, stiffness


@pytest.mark.parametrize("mode_number", [0, 1])
def test_small_and_large_amplitudes_are_the_stuck_and_the_free_linear_modes(mode_number):
    plant, dampers, alpha, mass, stiffness = structure()
    stuck = stiffness.copy()
    stuck[2, 2] += 8e3
    stuck[np.ix_([0, 1], [0, 1])] += 4e3 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    stuck_values, stuck_vectors = eigh(stuck, mass)
    free_values = eigh(stiffness, mass, eigvals_only=True)
    amplitudes = np.geomspace(1e-7, 1.0, 40)
    mode = nonlinear_mode(plant, dampers, [2.0, 1.0], amplitudes, harmonics=3, mode=mode_number)
    assert mode.converged.all()
    omega_stuck = np.sqrt(stuck_values[mode_number])
    assert mode.linear_frequency == pytest.approx(omega_stuck, rel=1e-12)
    assert mode.frequency[0] == pytest.approx(omega_stuck, rel=1e-10)
    assert mode.damping_ratio[0] == pytest.approx(alpha / (2 * omega_stuck), rel=1e-8)
    shape = stuck_vectors[:, mode_number] * np.sign(stuck_vectors[mode.phase_dof, mode_number])
    np.testing.assert_allclose(mode.mode_shape[0], shape, atol=1e-9)
    # slipping far beyond onset: the free structure's mode, its damping alpha / (2 omega)
    omega_free = np.sqrt(free_values[mode_number])
    assert mode.free_frequency == pytest.approx(omega_free, rel=1e-12)
    assert mode.frequency[-1] == pytest.approx(omega_free, rel=1e-4)
    assert mode.damping_ratio[-1] == pytest.approx(alpha / (2 * omega_free), rel=1e-2)
    # between, friction damps: the damping ratio rises well above the viscous one
    assert mode.damping_ratio.max() > 5 * alpha / (2 * omega_free)
    # without normal force the mode is the free one at every amplitude
    free = nonlinear_mode(plant, dampers, 0.0, amplitudes[::8], harmonics=3, mode=mode_number)
    np.testing.assert_allclose(free.frequency, omega_free, rtol=1e-10)
    np.testing.assert_allclose(free.damping_ratio, alpha / (2 * omega_free), rtol=1e-8)


def describing_response(omega, force, limit=LIMIT):
    """|x| of the 1-DOF describing-function balance |k - m W^2 + i c W + D(|x|)| |x| = F0 at
    W = omega (the root above the slip onset's; one root on the grids used), the damper's
    slip limit ``limit`` (N)."""

    def mismatch(amplitude):
        dynamic = STIFFNESS - MASS * omega**2 + 1j * PLANT.damping * omega
        friction = jenkins_describing_function(amplitude, KT, limit)
        return amplitude * abs(dynamic + friction) - force

    return brentq(mismatch, 1e-9, 1.0, xtol=1e-16)


def test_hysteretic_synthesis_is_the_describing_function_forced_response():
    mode = nonlinear_mode(
        PLANT, DAMPER, NORMAL, np.geomspace(1e-6, 1e-2, 200), harmonics=1, samples=2048
    )
    synthesis = mode.forced_response(1.0)
    assert set(synthesis.branch) == {-1, 1}
    assert np.all(np.diff(synthesis.omega) > 0)  # below the resonance, then above it
    expected = np.array([describing_response(w, 1.0) for w in synthesis.omega])
    np.testing.assert_allclose(np.abs(synthesis.receptance), expected, rtol=1e-5)
    # the resonance: the largest of the describing function's responses over frequency
    grid = np.linspace(0.98, 1.02, 401) * synthesis.peak_omega
    peak = max(describing_response(w, 1.0) for w in grid)
    assert synthesis.peak_receptance == pytest.approx(peak, rel=1e-5)  # measured 1e-6
    # the viscous form agrees at the resonance, not off it (there by the friction share)
    viscous = mode.forced_response(1.0, damping="viscous")
    assert viscous.peak_receptance == pytest.approx(peak, rel=2e-3)  # measured 3e-4
    off = np.array([describing_response(w, 1.0) for w in viscous.omega])
    assert np.max(np.abs(np.abs(viscous.receptance) / off - 1)) > 5e-2  # measured 0.13


def test_a_mode_at_another_normal_force_is_this_one_scaled():
    # homogeneity: x and N scaled together leave the equations as they were
    amplitudes = AMPLITUDES[::3]
    base = nonlinear_mode(PLANT, DAMPER, NORMAL, amplitudes, harmonics=3, max_change=None)
    scaled = base.with_normal_force(3 * NORMAL)
    direct = nonlinear_mode(PLANT, DAMPER, 3 * NORMAL, 3 * amplitudes, harmonics=3, max_change=None)
    assert direct.converged.all() and scaled.parameters["normal_force"] == [3 * NORMAL]
    np.testing.assert_allclose(scaled.modal_amplitude, direct.modal_amplitude, rtol=1e-15)
    for name in ("frequency", "damping_ratio", "amplitude", "stick_fraction"):
        np.testing.assert_allclose(getattr(scaled, name), getattr(direct, name), rtol=1e-9)
    for name in ("energy_per_cycle", "viscous_energy_per_cycle", "dissipation_per_cycle"):
        expected = getattr(direct, name)  # stuck rows' friction work: rounding, 1e-22 J
        np.testing.assert_allclose(
            getattr(scaled, name), expected, rtol=1e-8, atol=1e-12 * np.abs(expected).max()
        )
    two = nonlinear_mode(
        fd.Chain([1.0, 1.0], coupling_stiffness=[STIFFNESS], ground_stiffness=[STIFFNESS, 0]),
        [fd.Jenkins(0.2, 5e4, dof=0), fd.Jenkins(0.2, 5e4, dof=1)],
        [1.0, 2.0],
        [1e-4],
        harmonics=1,
    )
    assert two.with_normal_force([3.0, 6.0]).parameters["normal_force"] == [3.0, 6.0]
    with pytest.raises(ParameterError, match="same factor"):
        two.with_normal_force([2.0, 2.0])
    with pytest.raises(ParameterError, match="finite and > 0"):
        base.with_normal_force(0.0)
    with pytest.raises(ParameterError, match=r"pass the passive law's normal_force"):
        base.with_normal_force(fd.laws.Passive(1.0))


def test_the_resonance_against_the_normal_force_is_the_describing_functions():
    # one mode (at N = 2 N), scaled to each normal force, against the describing
    # function's forced response maximised over frequency at that normal force: the
    # designer's chart of the peak against the clamping force (Griffin 1980)
    # (rows 0.5 % apart in frequency and damping: the synthesis interpolates between
    # them, measured 7e-6 at most here; 1e-4 with the default 2 %)
    mode = nonlinear_mode(
        PLANT,
        DAMPER,
        NORMAL,
        np.geomspace(1e-7, 1e-1, 300),
        harmonics=1,
        samples=2048,
        max_change=0.005,
    )
    for normal in (0.5, 2.0, 5.0, 20.0):  # from nearly free to nearly stuck
        synthesis = mode.with_normal_force(normal).forced_response(1.0)
        grid = np.linspace(0.99, 1.01, 2001) * synthesis.peak_omega
        peak = max(describing_response(w, 1.0, 0.2 * normal) for w in grid)
        assert synthesis.peak_receptance == pytest.approx(peak, rel=2e-5)


def test_a_force_too_large_for_the_amplitudes_solved_has_no_resonance():
    mode = nonlinear_mode(PLANT, DAMPER, NORMAL, np.geomspace(1e-6, 1e-4, 20), harmonics=1)
    synthesis = mode.forced_response(10.0)  # the peak lies near 1e-1 m
    assert np.isnan(synthesis.peak_receptance) and synthesis.branch.size > 0


def test_free_decay_envelope_integrates_the_decay_rate():
    # with the amplitude below every slip onset the mode is linear: q0 exp(-zeta omega t)
    mode = nonlinear_mode(PLANT, DAMPER, NORMAL, np.geomspace(1e-7, 4e-6, 5), harmonics=1)
    time = np.linspace(0.0, 1.0, 11)
    rate = mode.damping_ratio[0] * mode.frequency[0]
    np.testing.assert_allclose(mode.free_decay(4e-6, time), 4e-6 * np.exp(-rate * time), rtol=1e-8)
    with pytest.raises(ParameterError, match=r"above the largest amplitude solved \(4e-06\)"):
        mode.free_decay(1e-3, time)
    with pytest.raises(ParameterError, match=r"time must start at 0 \(s\), got time\[0\] = 0.5"):
        mode.free_decay(1e-6, [0.5, 1.0])
    with pytest.raises(ParameterError, match=r"time\[2\] = 0.5 follows time\[1\] = 1.0"):
        mode.free_decay(1e-6, [0.0, 1.0, 0.5])


def test_plot_draws_frequency_and_damping(tmp_path):
    mode = nonlinear_mode(PLANT, DAMPER, NORMAL, AMPLITUDES, harmonics=1)
    figure = mode.plot()
    assert len(figure.axes) == 2
    np.testing.assert_allclose(figure.axes[0].lines[0].get_ydata(), mode.frequency / (2 * np.pi))
    np.testing.assert_allclose(figure.axes[1].lines[0].get_ydata(), mode.damping_ratio)
    figure.savefig(tmp_path / "mode.png")
    assert (tmp_path / "mode.png").stat().st_size > 1000


def test_bad_arguments_are_refused_naming_them():
    options = dict(harmonics=1)
    # the first bad entry named, not the whole array
    with pytest.raises(
        ParameterError,
        match=r"^amplitudes must be strictly increasing; amplitudes\[2\] = 0.0001 follows "
        r"amplitudes\[1\] = 0.001$",
    ):
        nonlinear_mode(PLANT, DAMPER, NORMAL, [1e-5, 1e-3, 1e-4], **options)
    with pytest.raises(ParameterError, match=r"^amplitudes\[0\] must be > 0, got 0.0$"):
        nonlinear_mode(PLANT, DAMPER, NORMAL, [0.0, 1e-4], **options)
    with pytest.raises(ParameterError, match="at least one modal amplitude"):
        nonlinear_mode(PLANT, DAMPER, NORMAL, [], **options)
    with pytest.raises(ParameterError, match="mode must be < 1"):
        nonlinear_mode(PLANT, DAMPER, NORMAL, [1e-4], mode=1, **options)
    with pytest.raises(ParameterError, match="Jenkins element"):
        nonlinear_mode(PLANT, fd.Coulomb(0.2), NORMAL, [1e-4], **options)
    with pytest.raises(ParameterError, match="harmonics must be an integer >= 1"):
        nonlinear_mode(PLANT, DAMPER, NORMAL, [1e-4], harmonics=0)
    floating = fd.Chain(masses=[1.0, 1.0], coupling_stiffness=[1e3], ground_stiffness=[0.0, 0.0])
    with pytest.raises(ParameterError, match="rigid-body motion"):
        nonlinear_mode(floating, fd.Jenkins(0.2, 1e3, dof=1, other_dof=0), 1.0, [1e-4], **options)
    plant, dampers, *_ = structure()
    mode = nonlinear_mode(plant, dampers, 1.0, [1e-6], **options)
    with pytest.raises(ParameterError, match="force_amplitude must be > 0"):
        mode.forced_response(-1.0)
    with pytest.raises(ParameterError, match="damping must be 'hysteretic' or 'viscous'"):
        mode.forced_response(1.0, damping="modal")
    with pytest.raises(ParameterError, match="excitation_dof must be < 3"):
        mode.forced_response(1.0, excitation_dof=3)
