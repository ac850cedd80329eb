"""Nonlinear modes against the exact time-domain solver they do not use: the free decay
of a friction-damped oscillator simulated exactly, and the forced resonance of a blade
with a tip damper solved exactly (steady_state) at the frequencies the modal synthesis
predicts."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

import fricdamp as fd
from fricdamp.analysis import nonlinear_mode


def test_free_decay_envelope_follows_the_exact_simulation():
    # kt = 0.1 k keeps the friction damping light (zeta at most 0.017), as averaging needs
    plant = fd.Oscillator.from_damping_ratio(1.0, 2.5e4, 0.002)
    kt, normal, mu = 2.5e3, 0.5, 0.2
    slip = mu * normal / kt  # 40 um
    mode = nonlinear_mode(
        plant, fd.Jenkins(mu, kt), normal, np.geomspace(1e-6, 1e-3, 80), harmonics=5
    )
    assert mode.converged.all()
    x0 = 12 * slip
    period = 2 * np.pi / np.sqrt(2.5e4)
    result = fd.simulate(
        plant,
        fd.Jenkins(mu, kt),
        fd.laws.Passive(normal),
        None,
        dt=period / 200,
        duration=60 * period,
        x0=x0,
        slider_position=x0 - slip,  # slipping back from the start, on the slip limit
    )
    x, t = result.displacement, result.time
    peaks, troughs = find_peaks(x)[0], find_peaks(-x)[0]
    envelope, times = [], []
    for p in peaks:  # half the peak-to-trough height about the slider's drifting centre
        before, after = troughs[troughs < p], troughs[troughs > p]
        if before.size and after.size:
            envelope.append((x[p] - 0.5 * (x[before[-1]] + x[after[0]])) / 2)
            times.append(t[p])
    envelope, times = np.array(envelope), np.array(times)
    predicted = mode.free_decay(x0, np.concatenate(([0.0], times)))[1:]
    error = np.abs(envelope / predicted - 1)
    # measured: 1e-4 at 12 slip amplitudes, 8e-4 at 10, 8e-3 at 5, 5e-2 near the onset
    # (where zeta changes within a cycle, beyond what averaging describes)
    assert envelope[0] > 11 * slip and envelope[-1] < 1.5 * slip
    assert np.max(error[envelope > 5 * slip]) < 1.2e-2
    assert np.max(error[envelope > 9 * slip]) < 2e-3
    assert np.max(error) < 8e-2


def test_blade_resonance_from_its_nonlinear_mode_matches_the_exact_steady_state():
    beam = fd.models.cantilever_beam(0.15, 10, 210e9 * 0.03 * 0.003**3 / 12, 7850 * 9e-5, 5.7e-6)
    reduced = fd.craig_bampton(beam, [18], 3).structure  # the tip deflection is dof 0
    damper, normal = fd.Jenkins(0.5, 2e4), 1.0
    mode = nonlinear_mode(reduced, damper, normal, np.geomspace(1e-7, 1e-1, 80), harmonics=5)
    assert mode.converged.all()
    for force in (0.3, 1.0, 3.0):
        synthesis = mode.forced_response(force, dof=0)

        def exact_receptance(omega, force=force):
            state = fd.steady_state(
                reduced,
                damper,
                fd.laws.Passive(normal),
                fd.Harmonic(force, omega),
                steps_per_period=400,
            )
            assert state.converged
            return abs(state.receptance[0])

        peak = minimize_scalar(
            lambda omega: -exact_receptance(omega),
            bounds=(0.98 * synthesis.peak_omega, 1.02 * synthesis.peak_omega),
            method="bounded",
            options={"xatol": 1e-7 * synthesis.peak_omega},
        )
        # measured: peaks 1.7e-4, 3e-7, 1.9e-4 off the prediction; frequencies 1.8e-3,
        # 6e-6, 1e-6 below (F0 = 0.3 N damps hardest: zeta 0.15, the stuck and the free
        # resonances 57 % apart)
        assert -peak.fun == pytest.approx(synthesis.peak_receptance, rel=2e-3)
        assert peak.x == pytest.approx(synthesis.peak_omega, rel=5e-3)
        # point by point over the resonance region (above half the peak): measured 3e-3
        # at 1 N, 4e-4 at 3 N; at 0.3 N, up to 3.2 % above the resonance and 28 % on the
        # steep flank below it (the forced motion in the transition is not the free mode's)
        branches = (1,) if force < 1 else (-1, 1)
        tolerance = 4e-2 if force < 1 else 5e-3
        for branch in branches:
            region = np.flatnonzero(
                (synthesis.branch == branch)
                & (np.abs(synthesis.receptance) > 0.5 * synthesis.peak_receptance)
            )
            for i in region[:: max(1, region.size // 4)]:
                exact = exact_receptance(synthesis.omega[i])
                assert exact == pytest.approx(abs(synthesis.receptance[i]), rel=tolerance)
