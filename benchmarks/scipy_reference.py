"""A stick-slip reference written with scipy.integrate.solve_ivp and terminal events.

This is the best a user would write by hand: integrate the smooth equations of the current
mode, stop at the first mode change (velocity zero while slipping, holding force at the
slip limit while stuck), decide the next mode from forces, and restart.

    m x'' + c x' + k x = F0 cos(omega t) - f,   f = sigma * Fs while slipping
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def simulate_reference(
    mass,
    stiffness,
    damping,
    slip_force,
    force_amplitude,
    omega,
    duration,
    sample_times,
    rtol=1e-10,
    atol=1e-12,
    method="DOP853",
):
    """Displacement at sample_times (s) of the 1-DOF Coulomb oscillator starting at rest.

    Returns (displacement array, number of restarts).
    """

    def forcing(t):
        return force_amplitude * np.cos(omega * t)

    def holding_force(t, x, v):
        # friction force needed for zero acceleration at zero velocity
        return forcing(t) - stiffness * x - damping * v

    t, x, v = 0.0, 0.0, 0.0
    out = np.full(sample_times.size, np.nan)
    restarts = 0
    released = False
    while t < duration:
        need = holding_force(t, x, 0.0)
        if v == 0.0 and abs(need) <= slip_force and not released:
            # stuck until |holding force| reaches the slip force
            def release(s, y, x_stuck=x):
                return abs(holding_force(s, x_stuck, 0.0)) - slip_force

            release.terminal = True
            release.direction = 1
            # the state is constant, so the step size would grow without bound and step
            # over releases: cap it at an eighth of the forcing period
            sol = solve_ivp(
                lambda s, y: [0.0, 0.0],
                (t, duration),
                [x, 0.0],
                method=method,
                events=release,
                dense_output=True,
                rtol=rtol,
                atol=atol,
                max_step=np.pi / (4.0 * omega),
            )
            t_end = sol.t_events[0][0] if sol.t_events[0].size else duration
            mask = (sample_times >= t) & (sample_times <= t_end)
            out[mask] = x
            t = t_end
            restarts += 1
            released = True  # the holding force reached the slip force: slip next
            continue
        released = False
        sigma = np.sign(v) if v != 0.0 else np.sign(need)

        def rhs(s, y, sigma=sigma):
            return [
                y[1],
                (forcing(s) - stiffness * y[0] - damping * y[1] - sigma * slip_force) / mass,
            ]

        def stop(s, y, sigma=sigma):
            return sigma * y[1]

        stop.terminal = True
        stop.direction = -1
        sol = solve_ivp(
            rhs,
            (t, duration),
            [x, v],
            method=method,
            events=stop,
            dense_output=True,
            rtol=rtol,
            atol=atol,
        )
        if sol.t_events[0].size and sol.t_events[0][0] > t:
            t_end = sol.t_events[0][0]
            x_end = sol.y_events[0][0][0]
            v_end = 0.0
        else:
            t_end = sol.t[-1]
            x_end, v_end = sol.y[0, -1], sol.y[1, -1]
        mask = (sample_times >= t) & (sample_times <= t_end)
        if mask.any():
            out[mask] = sol.sol(sample_times[mask])[0]
        t, x, v = t_end, x_end, v_end
        restarts += 1
    return out, restarts
