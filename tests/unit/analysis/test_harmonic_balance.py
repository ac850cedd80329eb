"""Harmonic balance against results it did not produce: the describing function of the
Jenkins element (Griffin 1980) in closed form, the linear receptances of the free and the
stuck damper, finite differences of its own residual, and the exact time-domain steady
state (fricdamp.steady_state), which it must approach as harmonics are added."""

import numpy as np
import pytest
from conftest import jenkins_describing_function, linear_receptance, two_dof_chain
from scipy.optimize import brentq

import fricdamp as fd
from fricdamp.analysis import harmonic_balance
from fricdamp.analysis.harmonic_balance import _basis, _jenkins
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1.0, 2.5e4
PLANT = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, 0.01)
WN = np.sqrt(STIFFNESS / MASS)
DAMPER = fd.Jenkins(0.2, 5e4)
NORMAL = 2.0  # N: slip limit 0.4 N against a 1 N force


describing_function = jenkins_describing_function


def test_one_harmonic_is_the_describing_function_solution():
    # the hysteresis loop is integrated exactly (transitions located on the series), so
    # one harmonic is Griffin's closed form to rounding whatever the grid that brackets the
    # transitions (the sampled AFT of sessions 12-18 measured 5.8e-4, 3.1e-5 and 4.7e-6 at
    # 128, 512 and 2048 samples)
    kt, limit = DAMPER.tangential_stiffness, DAMPER.friction_coefficient * NORMAL
    omegas = np.linspace(0.8, 1.8, 9) * WN
    expected = []
    for omega in omegas:
        dynamic = STIFFNESS - MASS * omega**2 + 1j * PLANT.damping * omega

        def mismatch(amplitude, dynamic=dynamic):
            return amplitude * abs(dynamic + describing_function(amplitude, kt, limit)) - 1.0

        amplitude = brentq(mismatch, 1e-9, 1.0, xtol=1e-15)  # one root on this grid
        expected.append(1.0 / (dynamic + describing_function(amplitude, kt, limit)))
    for samples in (4, 16, 128, 2048):
        balance = harmonic_balance(
            PLANT, DAMPER, NORMAL, omegas, force_amplitude=1.0, harmonics=1, samples=samples
        )
        assert balance.converged.all()
        np.testing.assert_allclose(balance.receptance, expected, rtol=1e-9)
        # the friction work is the loop's: pi times the describing function's damping part
        # times the amplitude squared
        amplitudes = np.abs(balance.receptance)
        damping = np.array([describing_function(a, kt, limit).imag for a in amplitudes])
        np.testing.assert_allclose(
            balance.energy_per_cycle[:, 0], np.pi * damping * amplitudes**2, rtol=1e-9
        )


def _play_operator(coefficients, kt, limit, samples=2**18):
    """Fourier coefficients, work per cycle and stuck fraction of a Jenkins element's force
    under the series' deformation, by marching the play operator over a fine uniform grid
    (each sample's force the previous plus kt du, clipped to the limit; started at the
    global maximum, where the force is the upper limit); trapezoid sums. Independent of the
    exact integration (no transitions located), accurate to about 1 / samples^2."""
    h = (coefficients.size - 1) // 2
    theta = 2 * np.pi * np.arange(samples) / samples
    basis = _basis(h, theta)
    u = basis @ coefficients
    first = int(np.argmax(u))
    force, forces, stuck = limit, np.empty(samples), np.empty(samples, dtype=bool)
    for step in range(1, samples + 1):
        j = (first + step) % samples
        trial = force + kt * (u[j] - u[j - 1])
        force = min(max(trial, -limit), limit)
        forces[j], stuck[j] = force, abs(trial) < limit
    harmonics = 2 * basis.T @ forces / samples
    harmonics[0] /= 2
    work = np.sum(0.5 * (forces + np.roll(forces, -1)) * (np.roll(u, -1) - u))
    return harmonics, work, stuck.mean()


@pytest.mark.parametrize("seed", range(4))
def test_the_force_harmonics_are_the_play_operators(seed):
    """Random multi-harmonic deformations (several stick-slip phases a cycle): the exact
    integration against a fine-grid play operator, and the Jacobian against central
    differences of the exact harmonics."""
    rng = np.random.default_rng(seed)
    h = (1, 3, 5, 9)[seed]
    coefficients = np.zeros(2 * h + 1)
    coefficients[0], coefficients[1] = 1e-6, 1e-4
    coefficients[2] = 3e-5 * rng.standard_normal()
    if h > 1:
        orders = np.repeat(np.arange(2, h + 1), 2)
        coefficients[3:] = 2e-5 * rng.standard_normal(2 * h - 2) / orders**1.5
    kt, limit = np.array([5e4]), np.array([0.4 * rng.uniform(0.3, 1.5)])
    basis = _basis(h, 2 * np.pi * np.arange(64 * h + 64) / (64 * h + 64))
    harmonics, jacobian, _, _, work, stuck, largest = _jenkins(coefficients[None], kt, limit, basis)
    assert 0.1 < stuck[0] < 0.9 and largest[0] == limit[0]  # both stick and slip
    expected, expected_work, expected_stuck = _play_operator(coefficients, kt[0], limit[0])
    np.testing.assert_allclose(harmonics[0], expected, atol=1e-8 * limit[0])
    np.testing.assert_allclose(work[0], expected_work, rtol=1e-8)
    assert abs(stuck[0] - expected_stuck) < 1e-4
    for column in range(coefficients.size):
        step = np.zeros(coefficients.size)
        step[column] = 1e-10
        upper = _jenkins((coefficients + step)[None], kt, limit, basis)[0]
        lower = _jenkins((coefficients - step)[None], kt, limit, basis)[0]
        numeric = (upper - lower)[0] / 2e-10
        np.testing.assert_allclose(numeric, jacobian[0, :, column], atol=1e-8 * kt[0])


def test_a_slip_ending_at_a_grid_angle_is_found_once():
    # the deformation of a scanned two-mass chain's balance (gross slip, kt |u| about 1 700
    # times the slip limit), in full: u's minimum near 1.6253 rad lies 4e-8 rad before an
    # angle of the 576-angle grid. The first version searched the slip's end by bisection
    # from the previous event with u' taken as zero there, returned the grid angle, and
    # alternated zero-length stick and slip pieces there forever (the scan hung); with that
    # search and the loop's guard the harmonics are 1.5e-3 of the limit off. Now the loop
    # is the play operator's on the default grid and on grids 7.6 and 14 times coarser
    coefficients = np.array([
        -1.2653012078033790e-17, 3.2538640791695471e-04, 1.0552756351501305e-02,
        5.7110430029565980e-18, 5.7562452079571538e-19, 9.7363231058409611e-06,
        -7.6493693806030708e-06, -1.4736774936653777e-17, -1.2660315407135434e-17,
        -1.6821724994253000e-05, -5.4362959269781293e-04, -1.2698296150125945e-17,
        -4.5802451560596573e-17, 3.9192813380874449e-06, 4.2424772890208359e-06,
        1.8505927199742003e-18, 5.1212516156275611e-18, -2.4579373279131530e-06,
        -1.4048014378633315e-06,
    ])  # fmt: skip
    kt, limit = np.array([6.8522086601494724e04]), np.array([4.0923667526050206e-01])
    expected, expected_work, expected_stuck = _play_operator(
        coefficients, kt[0], limit[0], samples=2**20
    )
    for samples in (576, 76, 40):
        basis = _basis(9, 2 * np.pi * np.arange(samples) / samples)
        harmonics, _, _, _, work, stuck, _ = _jenkins(coefficients[None], kt, limit, basis)
        np.testing.assert_allclose(harmonics[0], expected, atol=1e-8 * limit[0])
        np.testing.assert_allclose(work[0], expected_work, rtol=1e-8)
        assert abs(stuck[0] - expected_stuck) < 1e-4


def test_the_free_and_the_stuck_damper_are_linear():
    omegas = np.linspace(0.5, 2.0, 7) * WN
    free = harmonic_balance(PLANT, DAMPER, 0.0, omegas, force_amplitude=1.0, harmonics=3)
    np.testing.assert_allclose(
        free.receptance, linear_receptance(MASS, STIFFNESS, PLANT.damping, omegas), rtol=1e-10
    )
    stuck = harmonic_balance(PLANT, DAMPER, 1e6, omegas, force_amplitude=1.0, harmonics=3)
    stiff = STIFFNESS + DAMPER.tangential_stiffness
    np.testing.assert_allclose(
        stuck.receptance, linear_receptance(MASS, stiff, PLANT.damping, omegas), rtol=1e-10
    )
    assert stuck.stick_fraction.min() == 1.0 and free.friction_force_max.max() == 0.0


def test_harmonics_converge_to_the_exact_steady_state():
    omegas = np.linspace(0.8, 1.8, 11) * WN
    exact = fd.frequency_sweep(
        PLANT,
        DAMPER,
        fd.laws.Passive(NORMAL),
        omegas,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        steps_per_period=400,
    )
    assert exact.converged.all()
    errors = []
    for harmonics in (1, 3, 7, 15):
        balance = harmonic_balance(
            PLANT, DAMPER, NORMAL, omegas, force_amplitude=1.0, harmonics=harmonics
        )
        assert balance.converged.all()
        errors.append(np.max(np.abs(balance.receptance / exact.receptance - 1)))
    # measured: 2.6e-2, 2.7e-3, 4.9e-4, 2.1e-5 (the sampled AFT before session 19: 2.3e-2,
    # 2.4e-3, 4.4e-4, 3.9e-5)
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[0] > 1e-2 and errors[3] < 1e-4
    np.testing.assert_allclose(balance.energy_per_cycle[:, 0], exact.energy_per_cycle, rtol=1e-3)
    np.testing.assert_allclose(balance.amplitude, exact.amplitude, rtol=1e-3)


def test_two_dampers_on_a_chain_approach_the_exact_steady_state():
    chain, _ = two_dof_chain()
    dampers = [fd.Jenkins(0.2, 2e3, dof=0), fd.Jenkins(0.4, 1e3, dof=1, other_dof=0)]
    normals = [5.0, 2.0]
    omega = 80.0
    balance = harmonic_balance(
        chain,
        dampers,
        normals,
        [omega],
        force_amplitude=20.0,
        harmonics=15,
        excitation_dof=1,
        dof=1,
    )
    exact = fd.steady_state(
        chain,
        dampers,
        [fd.laws.Passive(n) for n in normals],
        fd.Harmonic(20.0, omega, dof=1),
        steps_per_period=400,
    )
    assert balance.converged[0] and exact.converged
    assert 0.05 < exact.stick_fraction.min() and exact.stick_fraction.max() < 0.95
    assert balance.receptance[0] == pytest.approx(exact.receptance[1], rel=1e-3)
    np.testing.assert_allclose(balance.energy_per_cycle[0], exact.energy_per_cycle, rtol=2e-3)


def test_support_motion_gives_the_transmissibility():
    omegas = np.linspace(0.5, 2.0, 7) * WN
    c, kt = PLANT.damping, DAMPER.tangential_stiffness
    options = dict(base_amplitude=1e-3, harmonics=3)
    free = harmonic_balance(PLANT, DAMPER, 0.0, omegas, **options)
    stuck = harmonic_balance(PLANT, DAMPER, 1e6, omegas, **options)
    for balance, k in ((free, STIFFNESS), (stuck, STIFFNESS + kt)):
        # a damper to the moving support: the stuck one is a spring kt to it
        expected = (k + 1j * c * omegas) / (k - MASS * omegas**2 + 1j * c * omegas)
        np.testing.assert_allclose(balance.transmissibility, expected, rtol=1e-10)
        assert balance.excitation == "base" and np.isnan(balance.receptance).all()
    # stick-slip: towards the exact base-motion sweep as harmonics are added
    exact = fd.frequency_sweep(
        PLANT,
        DAMPER,
        fd.laws.Passive(NORMAL),
        omegas,
        base_amplitude=1e-3,
        jobs=1,
        progress=False,
        steps_per_period=400,
    )
    errors = []
    for harmonics in (1, 15):
        balance = harmonic_balance(
            PLANT, DAMPER, NORMAL, omegas, base_amplitude=1e-3, harmonics=harmonics
        )
        errors.append(np.max(np.abs(balance.transmissibility / exact.transmissibility - 1)))
    # measured: 1.2e-3 with one harmonic, 4.5e-6 with fifteen
    assert errors[0] > 5e-4 and errors[1] < 1e-5
    balance.plot()


def test_bad_arguments_are_refused_naming_them():
    options = dict(force_amplitude=1.0, harmonics=3)
    with pytest.raises(ParameterError, match="exactly one of force_amplitude"):
        harmonic_balance(PLANT, DAMPER, 1.0, [WN], harmonics=3)
    with pytest.raises(ParameterError, match="plant must be an Oscillator"):
        harmonic_balance("beam", DAMPER, 1.0, [WN], **options)
    with pytest.raises(ParameterError, match="Jenkins element"):
        harmonic_balance(PLANT, fd.Coulomb(0.2), 1.0, [WN], **options)
    with pytest.raises(ParameterError, match="normal_force must give one"):
        harmonic_balance(PLANT, [DAMPER, DAMPER], [1.0, 2.0, 3.0], [WN], **options)
    with pytest.raises(ParameterError, match="harmonics must be an integer >= 1"):
        harmonic_balance(PLANT, DAMPER, 1.0, [WN], force_amplitude=1.0, harmonics=0)
    with pytest.raises(ParameterError, match="samples must be an integer >= 4 harmonics"):
        harmonic_balance(PLANT, DAMPER, 1.0, [WN], samples=8, **options)
    with pytest.raises(ParameterError, match=r"omegas\[0\] must be > 0, got -1.0"):
        harmonic_balance(PLANT, DAMPER, 1.0, [-1.0], **options)
    # a long array: the message names the first bad entry, not the whole array
    with pytest.raises(ParameterError, match=r"^omegas\[700\] must be finite, got nan$"):
        harmonic_balance(PLANT, DAMPER, 1.0, np.r_[np.linspace(90, 110, 700), np.nan], **options)
    with pytest.raises(ParameterError, match="omegas must hold at least one frequency"):
        harmonic_balance(PLANT, DAMPER, 1.0, [], **options)
    with pytest.raises(ParameterError, match="dof must be < 1"):
        harmonic_balance(PLANT, DAMPER, 1.0, [WN], dof=1, **options)
    # a law in place of the normal force: what to pass instead
    with pytest.raises(ParameterError, match=r"law.normal_force"):
        harmonic_balance(PLANT, DAMPER, fd.laws.Passive(2.0), [WN], **options)
    with pytest.raises(ParameterError, match="exact solver's: fricdamp.steady_state"):
        harmonic_balance(PLANT, [DAMPER, DAMPER], [1.0, fd.laws.PeakOptimal()], [WN], **options)
    # a truncation whose basis would not fit in memory is refused before it is built (10 000
    # harmonics had the machine kill the process)
    with pytest.raises(ParameterError, match=r"harmonics=10000 with 640000 samples .* 95.4 GiB"):
        harmonic_balance(PLANT, DAMPER, 1.0, [WN], force_amplitude=1.0, harmonics=10_000)
