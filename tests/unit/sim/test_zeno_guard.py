"""The accumulation guard of the exact method: ever-shorter slips are resolved into sticking.

In exact arithmetic a Coulomb contact does not chatter: one that comes to rest with its
holding force inside the static limit sticks until that force leaves the limit, and one beyond
it reverses with a finite acceleration (at least (mu_s - mu_k) N / m, or, for mu_s = mu_k, it
stops again only after its force has fallen inside the limit, and then sticks). A chatter comes
from a stick test misjudged by rounding, so the test provokes exactly that in the plain-Python
kernel (same source as the compiled one): every
stop is misread as a reversal. The contact then slips against a force it could hold, comes
back to rest at once, is misread again, and so on without time advancing. The guard must
detect the accumulation, stick the contact, and leave the exact free decay intact.
"""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import SimulationError
from fricdamp.sim import _jit

MASS, STIFFNESS, SLIP_FORCE = 2.0, 50.0, 5.0  # F/k = 0.1 m
WN = np.sqrt(STIFFNESS / MASS)
X0 = 1.05  # turning points 1.05 - 0.2 n; the mass stops at the 5th, at x = -0.05 m


@pytest.fixture
def misread_stops(monkeypatch):
    """Make the plain-Python kernel take every stop of a slipping Coulomb contact for a
    reversal (the contact keeps slipping, in the direction of its holding force)."""
    kernel = _jit.load_pure("kernel")
    original = kernel._transition

    def transition(c, direction, y, stuck, sigma, normal, is_jenkins, mu_kinetic, *rest):
        if stuck[c] or is_jenkins[c]:
            return original(c, direction, y, stuck, sigma, normal, is_jenkins, mu_kinetic, *rest)
        _, _, g_offset, _, force_rows, projection, energy, _, masses, buffer = rest
        trial = kernel._mask(stuck) | (1 << c)
        force = kernel.dot_at2(force_rows, trial, c, y)
        kernel._project(y, projection, trial, masses, c, energy, buffer)
        sigma[c] = kernel._sign(force)
        y[g_offset + c] = sigma[c] * mu_kinetic[c] * normal[c]

    monkeypatch.setattr(kernel, "_transition", transition)
    return kernel


def free_decay():
    period = 2 * np.pi / WN
    return fd.simulate(
        fd.Oscillator(MASS, STIFFNESS, 0.0),
        fd.Coulomb(0.5),
        fd.laws.Passive(SLIP_FORCE / 0.5),
        None,
        dt=period / 20,
        duration=3 * period,
        x0=X0,
        compiled=False,
    )


def test_misread_stops_are_resolved_into_the_exact_rest(misread_stops):
    result = free_decay()
    assert result.statistics.zeno_resolutions == 1
    stop_time = 5 * np.pi / WN
    rest = -(X0 - 5 * 2 * SLIP_FORCE / STIFFNESS)
    after = result.time > stop_time + 1e-9
    assert np.all(result.sticking[after])
    np.testing.assert_allclose(result.displacement[after], rest, rtol=0, atol=1e-12)
    assert np.all(result.velocity[after] == 0.0)
    stuck_time = result.statistics.stuck_fraction[0] * result.time[-1]
    assert stuck_time == pytest.approx(result.time[-1] - stop_time, abs=1e-12)
    scale = result.input_work.max() + result.stored_energy.max()
    assert np.max(np.abs(result.energy_balance_residual)) <= 1e-9 * scale


def test_without_the_guard_the_accumulation_is_reported(misread_stops, monkeypatch):
    monkeypatch.setattr(misread_stops, "ZENO_RESOLVE_AFTER", misread_stops.MAX_EVENTS_PER_STEP)
    with pytest.raises(SimulationError, match="unresolved accumulation"):
        free_decay()


def test_the_unmodified_kernel_never_needs_the_guard():
    result = free_decay()
    assert result.statistics.zeno_resolutions == 0
    assert result.statistics.max_mode_changes_per_step <= 2
