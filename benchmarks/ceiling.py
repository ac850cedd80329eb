"""A minimal hand-written numba loop for the 1-DOF Coulomb oscillator: the speed ceiling.

It does the arithmetic of fricdamp's exact method for this one case, with nothing general:
one contact to ground, two modes, the same exact step matrices (taken from fricdamp's
packing), the same end-of-step event test, the same Newton refinement and the same energy
sums and outputs, written straight through as one function with explicit loops, no
allocation and no reference counting (numba's _nrt=False), the way a performance-minded
person writes a single-purpose loop. Partial steps use exponentials (fricdamp uses Taylor
vectors), which matters little at the fine step the throughput is measured with. The
benchmark checks that it produces the same displacements as fricdamp, so the two do the
same work.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fricdamp.sim.linalg import expm_into, van_loan_into
from fricdamp.sim.packing import pack

PLAIN = {"cache": True, "error_model": "numpy", "_nrt": False}


@njit(inline="always")
def _dot(row, y):
    acc = 0.0
    for i in range(y.shape[0]):
        acc += row[i] * y[i]
    return acc


@njit(inline="always")
def _matvec(out, a, y):
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(y.shape[0]):
            acc += a[i, j] * y[j]
        out[i] = acc


@njit(inline="always")
def _quadratic(w, y):
    acc = 0.0
    for i in range(y.shape[0]):
        row = 0.0
        for j in range(y.shape[0]):
            row += w[i, j] * y[j]
        acc += y[i] * row
    return acc


@njit(**PLAIN)
def _root(a, y0, h, row, rate_row, scale, offset, e, temp, y):
    """First root of scale * row . exp(a tau) y0 + offset in (0, h]: safeguarded Newton."""
    lo, hi = 0.0, h
    tau = 0.5 * h
    for _ in range(100):
        expm_into(e, a, tau, temp)
        _matvec(y, e, y0)
        g = scale * _dot(row, y) + offset
        d = scale * _dot(rate_row, y)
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


@njit(**PLAIN)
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
    y,
    y_end,
    scratch,
    matrices,
):
    """y, y_end, scratch: vectors of 5; matrices: (4, 10, 10) workspace."""
    for i in range(5):
        y[i] = 0.0
    y[2] = 1.0
    stuck = 1
    sigma = 1.0
    energy0 = 0.0
    energy1 = 0.0
    energy2 = 0.0
    max_x = 0.0
    e = matrices[0, :5, :5]
    temp = matrices[1, :5, :5]
    integral = matrices[3, :5, :5]
    for k in range(n_steps + 1):
        t = k * dt
        if k % 32 == 0:  # as fricdamp: exosystem reset every 32 steps
            y[2] = np.cos(omega * t)
            y[3] = np.sin(omega * t)
        if k == 0:
            f = _dot(force_row[1], y)
            if abs(f) > slip_force:
                stuck = 0
                sigma = 1.0 if f >= 0.0 else -1.0
                y[4] = sigma * slip_force
        out_time[k] = t
        out_x[k] = y[0]
        out_v[k] = y[1]
        out_f[k] = y[4] if stuck == 0 else _dot(force_row[1], y)
        out_normal[k] = slip_force
        out_stuck[k] = stuck
        out_stored[k] = 0.5 * masses[0] * y[1] * y[1] + 0.5 * stiffness * y[0] * y[0]
        out_energy[k, 0] = energy0
        out_energy[k, 1] = energy1
        out_energy[k, 2] = energy2
        if k == n_steps:
            break
        remaining = dt
        full = True
        while True:
            m = stuck
            if full:
                _matvec(y_end, phi[m], y)
            else:
                expm_into(e, a_modes[m], remaining, temp)
                _matvec(y_end, e, y)
            # event test with the Hermite bound, as in fricdamp
            if m == 0:
                g0 = sigma * _dot(rate_row, y)
                g1 = sigma * _dot(rate_row, y_end)
                d0 = sigma * _dot(rate_rate[0], y)
                d1 = sigma * _dot(rate_rate[0], y_end)
                offset = 0.0
                scale = sigma
                row = rate_row
                rrow = rate_rate[0]
            else:
                f0 = _dot(force_row[1], y)
                f1 = _dot(force_row[1], y_end)
                s = 1.0 if f1 >= 0.0 else -1.0
                g0 = slip_force - s * f0
                g1 = slip_force - s * f1
                d0 = -s * _dot(force_rate[1], y)
                d1 = -s * _dot(force_rate[1], y_end)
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
                    energy0 += _quadratic(w_input[m], y)
                    energy1 += _quadratic(w_viscous[m], y)
                else:
                    van_loan_into(integral, a_modes[m], q_input[m], remaining, matrices)
                    energy0 += _quadratic(integral, y)
                    van_loan_into(integral, a_modes[m], q_viscous, remaining, matrices)
                    energy1 += _quadratic(integral, y)
                if m == 0:
                    energy2 += y[4] * (y_end[0] - y[0])
                for i in range(5):
                    y[i] = y_end[i]
                break
            tau = _root(a_modes[m], y, remaining, row, rrow, scale, offset, e, temp, scratch)
            expm_into(e, a_modes[m], tau, temp)
            _matvec(y_end, e, y)
            van_loan_into(integral, a_modes[m], q_input[m], tau, matrices)
            energy0 += _quadratic(integral, y)
            van_loan_into(integral, a_modes[m], q_viscous, tau, matrices)
            energy1 += _quadratic(integral, y)
            if m == 0:
                energy2 += y[4] * (y_end[0] - y[0])
            for i in range(5):
                y[i] = y_end[i]
            if m == 0:
                need = _dot(force_row[1], y)
                _matvec(scratch, projection[1], y)
                for i in range(5):
                    y[i] = scratch[i]
                if abs(need) <= slip_force * (1.0 + 1e-12):
                    stuck = 1
                    y[4] = 0.0
                else:
                    sigma = 1.0 if need >= 0.0 else -1.0
                    y[4] = sigma * slip_force
            else:
                f = _dot(force_row[1], y)
                stuck = 0
                sigma = 1.0 if f >= 0.0 else -1.0
                y[4] = sigma * slip_force
            remaining -= tau
            full = False
            if remaining <= 1e-15 * dt:
                break
        if stuck:
            _matvec(scratch, projection[1], y)
            for i in range(5):
                y[i] = scratch[i]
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
        np.diag(packed.mass_matrix).copy(),  # one dof: its mass
        plant.stiffness,
        out_x,
        out_v,
        out_f,
        out_energy,
        out_stored,
        out_normal,
        out_stuck,
        out_time,
        np.zeros(5),
        np.zeros(5),
        np.zeros(5),
        np.zeros((4, 10, 10)),
    )
    return out_x, out_energy
