"""A minimal hand-written numba loop for the 1-DOF Coulomb oscillator: the speed ceiling.

It does the arithmetic of fricdamp's exact method for this one case, with nothing general:
one contact to ground, two modes, the same exact step matrices (taken from fricdamp's
packing), the same end-of-step event test, the same Newton refinement and the same energy
sums and outputs, written straight through. The benchmark checks that it produces the same
displacements as fricdamp, so the two do the same work.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fricdamp.sim.linalg import expm, van_loan
from fricdamp.sim.packing import pack


@njit(cache=True)
def _root(a, y0, h, row, rate_row, scale, offset, g_hi):
    lo, hi = 0.0, h
    tau = 0.5 * h
    for _ in range(100):
        e = expm(a, tau)
        y = e @ y0
        g = scale * (row @ y) + offset
        d = scale * (rate_row @ y)
        if g > 0.0:
            lo = tau
        else:
            hi = tau
        if hi - lo <= 4e-16 * hi or g == 0.0:
            break
        new = tau - g / d if d != 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - tau) <= 2e-16 * tau:
            tau = new
            break
        tau = new
    return tau


@njit(cache=True)
def ceiling_loop(
    n_steps,
    dt,
    omega,
    slip_force,
    phi,
    a_modes,
    w_input,
    w_viscous,
    q_input,
    q_viscous,
    rate_row,
    rate_rate,
    force_row,
    force_rate,
    projection,
    masses,
    stiffness,
    out_x,
    out_v,
    out_f,
    out_energy,
    out_stored,
    out_normal,
    out_stuck,
    out_time,
):
    y = np.zeros(5)
    y[2] = 1.0
    y_end = np.empty(5)
    stuck = 1
    sigma = 1.0
    energy = np.zeros(3)
    max_x = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        if k % 32 == 0:  # as fricdamp: exosystem reset every 32 steps
            y[2] = np.cos(omega * t)
            y[3] = np.sin(omega * t)
        if k == 0:
            f = force_row[1] @ y
            if abs(f) > slip_force:
                stuck = 0
                sigma = 1.0 if f >= 0.0 else -1.0
                y[4] = sigma * slip_force
        out_time[k] = t
        out_x[k] = y[0]
        out_v[k] = y[1]
        out_f[k] = y[4] if stuck == 0 else force_row[1] @ y
        out_normal[k] = slip_force
        out_stuck[k] = stuck
        out_stored[k] = 0.5 * masses[0] * y[1] * y[1] + 0.5 * stiffness * y[0] * y[0]
        out_energy[k, 0] = energy[0]
        out_energy[k, 1] = energy[1]
        out_energy[k, 2] = energy[2]
        if k == n_steps:
            break
        remaining = dt
        full = True
        while True:
            m = stuck
            for i in range(5):
                acc = 0.0
                for j in range(5):
                    acc += phi[m, i, j] * y[j] if full else 0.0
                y_end[i] = acc
            if not full:
                y_end[:] = expm(a_modes[m], remaining) @ y
            # event test with the Hermite bound, as in fricdamp
            if m == 0:
                g0 = sigma * (rate_row @ y)
                g1 = sigma * (rate_row @ y_end)
                d0 = sigma * (rate_rate[0] @ y)
                d1 = sigma * (rate_rate[0] @ y_end)
                offset = 0.0
                scale = sigma
                row = rate_row
                rrow = rate_rate[0]
            else:
                f0 = force_row[1] @ y
                f1 = force_row[1] @ y_end
                s = 1.0 if f1 >= 0.0 else -1.0
                g0 = slip_force - s * f0
                g1 = slip_force - s * f1
                d0 = -s * (force_rate[1] @ y)
                d1 = -s * (force_rate[1] @ y_end)
                offset = slip_force
                scale = -s
                row = force_row[1]
                rrow = force_rate[1]
            # the same Hermite bound as fricdamp; near an event only the end value is tested
            delta = g1 - g0
            spread = max(abs(d0 * remaining - delta), abs(d1 * remaining - delta))
            event = min(g0, g1) - 0.25 * spread <= 0.0 and g1 < 0.0
            if not event:
                if full:
                    energy[0] += y @ w_input[m] @ y
                    energy[1] += y @ w_viscous[m] @ y
                else:
                    energy[0] += y @ van_loan(a_modes[m], q_input[m], remaining) @ y
                    energy[1] += y @ van_loan(a_modes[m], q_viscous, remaining) @ y
                if m == 0:
                    energy[2] += y[4] * (y_end[0] - y[0])
                y[:] = y_end
                break
            tau = _root(a_modes[m], y.copy(), remaining, row, rrow, scale, offset, g1)
            y_e = expm(a_modes[m], tau) @ y
            energy[0] += y @ van_loan(a_modes[m], q_input[m], tau) @ y
            energy[1] += y @ van_loan(a_modes[m], q_viscous, tau) @ y
            if m == 0:
                energy[2] += y[4] * (y_e[0] - y[0])
            y[:] = y_e
            if m == 0:
                need = force_row[1] @ y
                y[:] = projection[1] @ y
                if abs(need) <= slip_force * (1.0 + 1e-12):
                    stuck = 1
                    y[4] = 0.0
                else:
                    sigma = 1.0 if need >= 0.0 else -1.0
                    y[4] = sigma * slip_force
            else:
                f = force_row[1] @ y
                stuck = 0
                sigma = 1.0 if f >= 0.0 else -1.0
                y[4] = sigma * slip_force
            remaining -= tau
            full = False
            if remaining <= 1e-15 * dt:
                break
        if stuck:
            y[:] = projection[1] @ y
        if abs(y[0]) > max_x:
            max_x = abs(y[0])
    return max_x


def run_ceiling(plant, slip_force, omega, dt, duration):
    """Run the ceiling loop; returns (displacement samples, energy samples)."""
    import fricdamp as fd

    n_steps = int(round(duration / dt))
    packed = pack(plant, [fd.Coulomb(1.0)], fd.Harmonic(1.0, omega), dt, n_steps)
    out_x = np.zeros(n_steps + 1)
    out_v = np.zeros(n_steps + 1)
    out_f = np.zeros(n_steps + 1)
    out_energy = np.zeros((n_steps + 1, 3))
    out_stored = np.zeros(n_steps + 1)
    out_normal = np.zeros(n_steps + 1)
    out_stuck = np.zeros(n_steps + 1, dtype=np.int64)
    out_time = np.zeros(n_steps + 1)
    ceiling_loop(
        n_steps,
        dt,
        omega,
        slip_force,
        packed.phi_modes,
        packed.a_modes,
        packed.w_input,
        packed.w_viscous,
        packed.q_input,
        packed.q_viscous,
        packed.rate_rows[0],
        packed.rate_rate_rows[:, 0],
        packed.force_rows[:, 0],
        packed.force_rate_rows[:, 0],
        packed.projection,
        packed.masses,
        plant.stiffness,
        out_x,
        out_v,
        out_f,
        out_energy,
        out_stored,
        out_normal,
        out_stuck,
        out_time,
    )
    return out_x, out_energy
