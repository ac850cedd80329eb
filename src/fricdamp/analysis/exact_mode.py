"""Nonlinear modes by shooting the exact integrator: the extended periodic motion concept
of :mod:`fricdamp.analysis.nonlinear_mode` without truncating harmonics, for any contacts
and any control law (the semi-active laws of cases A-D, a law with memory, an actuator
lag).

The periodic motion of M x'' + (C - xi M) x' + K x + f = 0 (f the contacts' forces,
their normal forces set by the laws) is found by MINPACK's Levenberg-Marquardt
(finite-difference Jacobian; where it fails, a damped Newton from the same start) on the
exact one-period map, with the
period T and xi among the unknowns and the same normalisation as the harmonic balance:
the first harmonic's mass-weighted magnitude sqrt(x1^H M x1) is the modal amplitude q,
its sine coefficient at one dof zero. The law's memory (its continuous state) is part of
the state that must come back after one period, as in :func:`fricdamp.steady_state`;
memory that follows the deformation (a peak detector's running extremum) is tied to it.
The first amplitude starts from force appropriation (the forced periodic orbit under a
harmonic force at the stuck mode's frequency, brought to the amplitude), the next ones
from the previous orbit scaled.

What it has been checked on: passive Jenkins dampers (it meets the harmonic balance with
15 harmonics to 1e-5), cases A and B (homogeneous: one frequency and damping ratio at
every amplitude; case A dissipates kt U^2 per cycle). Cases C and D with a boundary layer
thinner than the velocity amplitude do not always converge (on the Coelho-type oscillator,
gain kt / (2 mu), case C at 6 of 7 amplitudes at eta = 0.01 m/s, 4 of 7 at 0.001; case D
4 of 7 at 0.01; a damped Newton is tried where Levenberg-Marquardt fails): their normal
force follows the
sampled velocity steeply, which makes the period map rough, and their modes are damped
near zeta 0.3-0.5; each row's ``converged`` says which. On a multi-dof structure (the
reduced blade of examples/blade_nonlinear_mode.py, 5 dofs) case A converged at every
amplitude tried (to 4e-9), and the passive damper at 1e-6 to 1e-3 m kg^0.5, from stuck
through gross slip (meeting the harmonic balance with 15 harmonics to 2e-6 in frequency,
3e-5 in damping ratio). An amplitude that does not converge from its neighbour nor from a
fresh appropriation is tried once more, at the end, from the nearest converged orbit
scaled to it (a case B orbit at 1e-4 m alone does not converge from its appropriated
start; continued from any converged amplitude it does).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root

from .. import __version__
from .._validate import positive
from ..errors import ParameterError, SimulationError
from ..laws.base import Law, Passive
from ..models import Harmonic, Jenkins, Structure
from ..sim import prepare
from .harmonic_balance import _connection, _dampers
from .nonlinear_mode import NonlinearMode, _check_restoring, _modal_amplitudes, _stuck_mode
from .steady_state import _end, steady_state

#: forced orbits tried to find the phase resonance of the starting guess
APPROPRIATION_STEPS = 8
#: |xi| / omega beyond which a trial is refused (zeta = 2: far beyond a mode)
MAX_XI = 4.0
#: times the step in log q from a converged orbit to a failing amplitude may be halved
MAX_HALVINGS = 3


def exact_nonlinear_mode(
    plant,
    contact,
    law,
    amplitudes,
    *,
    steps_per_period: int,
    mode: int = 0,
    phase_dof: int | None = None,
    harmonics: int = 15,
    tolerance: float = 1e-8,
    max_evaluations: int = 400,
) -> NonlinearMode:
    """A mode's natural frequency and damping ratio at each modal amplitude, by shooting
    the exact integrator (see the module docstring); returns a :class:`NonlinearMode`
    (``forced_response``, ``free_decay`` and ``plot`` as for the harmonic balance's).

    Parameters
    ----------
    plant : Oscillator, Chain or Structure
    contact : Jenkins or list of Jenkins
    law : Law or list of Law
        One law per contact (or one for all), as for :func:`fricdamp.simulate`:
        ``fd.laws.Passive(N)`` for a constant normal force.
    amplitudes : array of float
        Modal amplitudes q (m kg^0.5), > 0 and ascending, solved in order, each from the
        previous one's orbit scaled to it; the first from a free decay of the structure
        started in its mode (the mode with every Jenkins contact stuck).
    steps_per_period : int
        Steps (and law samples) per period: the laws' sample rate, as for steady_state.
    mode : int
        Which mode, counted from the lowest of the structure with its Jenkins contacts stuck.
    phase_dof : int, optional
        The dof whose first-harmonic sine coefficient is zero (default: the largest entry
        of that mode's shape).
    harmonics : int
        Harmonics kept in the reported ``coefficients`` (the solve itself keeps all).
    tolerance : float
        Largest residual to count as converged: the period map's change relative to the
        orbit's scale, and the normalisation's.
    max_evaluations : int
        Period-map evaluations per amplitude.
    """
    contacts, _ = _dampers(plant, contact, 0.0)
    laws = list(law) if isinstance(law, (list, tuple)) else [law] * len(contacts)
    if len(laws) != len(contacts) or not all(isinstance(item, Law) for item in laws):
        raise ParameterError(
            f"law must be a control law (fricdamp.laws) or one per contact, got {law!r}"
        )
    amplitudes = _modal_amplitudes(amplitudes)
    if isinstance(steps_per_period, bool) or not isinstance(steps_per_period, (int, np.integer)):
        raise ParameterError(f"steps_per_period must be an integer >= 8, got {steps_per_period!r}")
    if steps_per_period < 8:
        raise ParameterError(f"steps_per_period must be an integer >= 8, got {steps_per_period!r}")
    if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)):
        raise ParameterError(f"harmonics must be an integer >= 1, got {harmonics!r}")
    if not 1 <= harmonics <= steps_per_period // 2 - 1:
        raise ParameterError(
            f"harmonics must be from 1 to steps_per_period / 2 - 1 "
            f"({steps_per_period // 2 - 1}), got {harmonics!r}"
        )
    tolerance = positive("tolerance", tolerance)
    n = plant.n_dof
    mass, stiffness, damping = plant.mass_matrix(), plant.stiffness_matrix(), plant.damping_matrix()
    connection, kt, _ = _connection(contacts, np.zeros(len(contacts)), n)
    _check_restoring(stiffness, connection, kt)
    omega0, free_frequency, shape, mode, phase_dof = _stuck_mode(
        mass, stiffness, connection, kt, mode, phase_dof
    )
    steps = int(steps_per_period)

    def problem(period, xi, periods=1.0):
        """The problem at this period (s) and negative damping xi (1/s), run over
        ``periods`` periods (a whole number of steps), every step saved."""
        negative = _unchecked_structure(mass, stiffness, damping - xi * mass, plant)
        return prepare(
            negative,
            contacts,
            laws,
            None,
            dt=period / steps,
            duration=round(periods * steps) * period / steps,
        )

    def first_harmonic(result, period):
        x = result.displacement if result.displacement.ndim == 2 else result.displacement[:, None]
        t = result.time[:-1]
        return 2.0 / t.size * (x[:-1] * np.exp(-2j * np.pi * t / period)[:, None]).sum(axis=0)

    def appropriated(q0):
        """(state, period s, xi 1/s) to start the solve at modal amplitude q0, by force
        appropriation (phase-resonance testing): the forced periodic orbit
        (fricdamp.steady_state) under a harmonic force on the phase dof, its frequency
        bracketed (10 % steps) and moved by regula falsi until the phase dof lags the force
        by a quarter period (between the free and the stuck structure's frequencies) and
        its level until the orbit's modal amplitude is q0 (that orbit holds the laws'
        memory as a motion of the structure sets it); xi from its energy (friction and C
        over the integral of x'^T M x'), the state where the phase dof crosses its mean
        upwards."""
        force = omega0**2 * q0 / abs(shape[phase_dof])  # a static push of about q0
        # a Jenkins-damped mode lies between the free and the stuck structure's
        low_limit, high_limit = 0.95 * free_frequency, 1.05 * omega0
        omega, below, above = omega0, None, None  # (omega, g) either side of quadrature
        for _ in range(APPROPRIATION_STEPS):
            excitation = Harmonic(force, omega, dof=phase_dof)
            orbit = steady_state(
                plant, contacts, laws, excitation, steps_per_period=steps, window_periods=0
            )
            x1 = orbit.first_harmonic
            reached = float(np.sqrt(np.real(np.conj(x1) @ mass @ x1)))
            if not reached > 0:
                break
            # in phase quadrature the response's cosine part vanishes (x1 = -i |x1|); below
            # the resonance it is positive
            g = float(np.real(x1[phase_dof]) / abs(x1[phase_dof]))
            if abs(g) < 1e-3 and abs(reached / q0 - 1) < 1e-2:
                break
            force *= q0 / reached
            if g > 0:
                below = (omega, g)
            else:
                above = (omega, g)
            if below is None:
                omega = max(omega / 1.1, low_limit)
            elif above is None:
                omega = min(omega * 1.1, high_limit)
            else:  # regula falsi inside the bracket
                (w0, g0), (w1, g1) = below, above
                omega = w0 + g0 * (w1 - w0) / (g0 - g1)
        period = 2 * np.pi / excitation.omega
        result = orbit.orbit
        x = result.displacement if result.displacement.ndim == 2 else result.displacement[:, None]
        v = result.velocity if result.velocity.ndim == 2 else result.velocity[:, None]
        dt = period / steps
        kinetic = np.einsum("ti,ij,tj->", v[:steps], mass, v[:steps]) * dt
        viscous = np.einsum("ti,ij,tj->", v[:steps], damping, v[:steps]) * dt
        friction = float(np.sum(np.atleast_2d(result.friction_dissipation.T)[:, steps]))
        friction -= float(np.sum(np.atleast_2d(result.friction_dissipation.T)[:, 0]))
        xi_guess = (friction + viscous) / kinetic if kinetic > 0 else np.nan
        if not np.isfinite(xi_guess):  # no motion to measure: the stuck mode's viscous damping
            xi_guess = float(shape @ damping @ shape)
        xi_guess = float(np.clip(xi_guess, 0.0, 0.5 * MAX_XI * omega0))
        centred = x[:, phase_dof] - x[:steps, phase_dof].mean()
        upward = np.flatnonzero((centred[:-1] < 0) & (centred[1:] >= 0)) + 1
        start = orbit.state["state"]
        if upward.size and upward[0] > 0:
            start = _end(
                prepare(plant, contacts, laws, excitation, dt=dt, duration=int(upward[0]) * dt).run(
                    start[0], start[1], slider_position=start[2], law_state=start[3]
                ),
                n,
            )
        start_state = tuple(np.array(a, dtype=float) for a in start)
        return start_state, period, xi_guess

    q0 = amplitudes[0]
    start_state, period, xi_guess = appropriated(q0)
    # the state shooting closes: x, v, the Jenkins sliders, the laws' continuous memory;
    # a memory entry that equals its contact's deformation at the start (a peak
    # detector's running extremum, following the deformation) is tied to it rather than
    # free: perturbed alone it would put a kink into the map right at the orbit
    jenkins = np.array([c for c, item in enumerate(contacts) if isinstance(item, Jenkins)], int)
    template = np.asarray(start_state[3], dtype=float)
    deformation = connection @ start_state[0]
    memory, tied = [], []
    for c, item in enumerate(laws):
        indices = item.continuous_state
        for i in range(template.shape[1]) if indices is None else indices:
            if i >= len(item.initial_state()):
                continue
            scale = max(abs(deformation[c]), 1e-300)
            if abs(template[c, i] - deformation[c]) <= 1e-9 * scale and deformation[c] != 0:
                tied.append((c, i))
            else:
                memory.append((c, i))
    rows_, entries = (np.array([m[0] for m in memory], int), np.array([m[1] for m in memory], int))
    tied_rows = np.array([t[0] for t in tied], int)
    tied_entries = np.array([t[1] for t in tied], int)
    size = 2 * n + jenkins.size + len(memory)

    def pack(x, v, slider, law_state):
        return np.concatenate((x, v, slider[jenkins], law_state[rows_, entries]))

    def unpack(z, law_state):
        x, v = z[:n].copy(), z[n : 2 * n].copy()
        slider = np.zeros(len(contacts))
        slider[jenkins] = z[2 * n : 2 * n + jenkins.size]
        law_state = law_state.copy()
        law_state[rows_, entries] = z[2 * n + jenkins.size :]
        law_state[tied_rows, tied_entries] = (connection @ x)[tied_rows]
        return x, v, slider, law_state

    def evaluate(u, q, scales, discrete):
        """Residual at u = [z / scales, T omega0 / (2 pi), xi / omega0], and the run."""
        z = u[:size] * scales
        period = u[size] * 2 * np.pi / omega0
        xi = u[size + 1] * omega0
        if not (np.isfinite(period) and period > 0 and abs(xi) <= MAX_XI * omega0):
            return np.full(size + 2, 1e3), None
        x0, v0, slider, law_state = unpack(z, discrete)
        try:
            result = problem(period, xi).run(x0, v0, slider_position=slider, law_state=law_state)
        except (SimulationError, ParameterError):
            return np.full(size + 2, 1e3), None
        end = _end(result, n)
        image = pack(*end)
        if not np.all(np.isfinite(image)):
            return np.full(size + 2, 1e3), None
        x1 = first_harmonic(result, period)
        value = np.empty(size + 2)
        value[:size] = (image - z) / scales
        value[size] = np.sqrt(np.real(np.conj(x1) @ mass @ x1)) / q - 1.0
        # the period starts a quarter period before the phase dof's turning point (its
        # first harmonic's cosine coefficient zero): at a turning point a Jenkins slider
        # that slipped up to it sits on its slip limit, a kink of the period map
        value[size + 1] = np.real(x1[phase_dof]) / q
        return value, (result, period, xi, x1, end)

    discrete = template.copy()
    z = pack(*start_state)
    # stuck orbits are centred (see solve) where the normal forces are constant and the
    # structure is held (K positive definite: zero mean displacement balances no force)
    centring = all(isinstance(item, Passive) for item in laws) and bool(
        np.linalg.eigvalsh(stiffness)[0] > 0
    )
    scale_floor = q0 * np.max(np.abs(shape))

    def solve(u_guess, q, scales, discrete):
        """Levenberg-Marquardt from u_guess, then, if that fails, damped Newton from the
        same guess; (solution, residual, details, discrete), the laws' discrete memory (a
        detector's direction) taken from the orbit's end."""

        def function(u_):
            return evaluate(u_, q, scales, discrete)[0]

        solution = root(
            function,
            u_guess,
            method="lm",
            options={"xtol": 1e-13, "ftol": 1e-14, "maxiter": max_evaluations},
        )
        if np.max(np.abs(solution.fun)) > tolerance:
            # LM can stop in a local minimum of |residual|^2 where a damped Newton step
            # still gets through (a peak-based law's rough map; on seeded kinked test
            # maps LM alone reached 74 of 200 roots, the two together 87)
            x, fun, count = _damped_newton(function, u_guess, max_evaluations, tolerance)
            if np.max(np.abs(fun)) < np.max(np.abs(solution.fun)):
                solution.x, solution.fun = x, fun
            solution.nfev = int(solution.nfev) + count
        value, details = evaluate(solution.x, q, scales, discrete)
        if details is not None:
            discrete = np.asarray(details[4][3], dtype=float).copy()
            value, details = evaluate(solution.x, q, scales, discrete)
        if details is not None and centring and np.max(np.abs(value)) <= tolerance:
            stuck = details[0].statistics.stuck_fraction[jenkins]
            if np.all(stuck >= 1.0 - 1e-12):
                # every slider stuck throughout: the orbit is one of a family (any slider
                # position, the structure's mean displacement balancing it); take the
                # centred member (mean displacement and slider positions zero), which
                # the harmonic balance has and from which a larger amplitude slips
                # symmetrically (the solve may have drifted along the family)
                mean = details[0].displacement[:-1].reshape(steps, n).mean(axis=0)
                u = solution.x.copy()
                u[:n] -= mean / scales[:n]
                u[2 * n : 2 * n + jenkins.size] = 0.0
                centred_value, centred_details = evaluate(u, q, scales, discrete)
                if centred_details is not None and np.max(np.abs(centred_value)) <= tolerance:
                    solution.x, value, details = u, centred_value, centred_details
        return solution, value, details, discrete

    def scaled(q, z_guess):
        """The unknowns' scales at modal amplitude q (the guess's memory entries as found)."""
        floor = scale_floor * q / q0
        return np.concatenate(
            (
                np.full(n, floor),
                np.full(n, floor * omega0),
                np.full(jenkins.size, floor),
                np.maximum(np.abs(z_guess[2 * n + jenkins.size :]), floor),
            )
        )

    def from_orbit(q, orbit, discrete):
        """Solve at q from a solved orbit (z, period s, xi 1/s, its q) scaled to q."""
        z_guess = orbit[0] * (q / orbit[3])
        scales = scaled(q, z_guess)
        u_guess = np.concatenate(
            (z_guess / scales, [orbit[1] * omega0 / (2 * np.pi), orbit[2] / omega0])
        )
        return solve(u_guess, q, scales, discrete) + (scales,)

    def orbit_of(solution, scales, q):
        return (
            solution.x[:size] * scales,
            solution.x[size] * 2 * np.pi / omega0,
            solution.x[size + 1] * omega0,
            q,
        )

    def continued(q, orbit, discrete, depth=0):
        """Solve at q from a converged orbit; where that fails, reach q through the
        geometric mean of the two amplitudes first (halving the step in log q at most
        MAX_HALVINGS times). Returns (solution, residual, details, discrete, scales,
        evaluations at q, rows solved on the way (q, x, residual, evaluations, details))."""
        solution, value, details, discrete_out, scales = from_orbit(q, orbit, discrete)
        worst, count = float(np.max(np.abs(value))), int(solution.nfev)
        if worst <= tolerance or depth >= MAX_HALVINGS:
            return solution, worst, details, discrete_out, scales, count, []
        middle = float(np.sqrt(orbit[3] * q))
        found = continued(middle, orbit, discrete, depth + 1)
        extra = list(found[6])
        if found[1] > tolerance:
            return solution, worst, details, discrete_out, scales, count, extra
        extra.append((middle, found[0].x.copy(), found[1], found[5], found[2]))
        again = continued(q, orbit_of(found[0], found[4], middle), found[3], depth + 1)
        extra += again[6]
        count += again[5]
        if again[1] < worst:
            return again[:5] + (count, extra)
        return solution, worst, details, discrete_out, scales, count, extra

    rows, added = [], []  # requested amplitudes' rows; rows added on the way
    orbits = {}  # row index -> ((z, period s, xi 1/s, q), discrete memory) when converged
    solved = (z, period, xi_guess, q0)  # the last converged orbit (first: the appropriated)
    source = {}  # row index -> the converged row it was continued from
    for index, q in enumerate(amplitudes):
        if orbits:
            source[index] = max(orbits)
            found = continued(q, solved, discrete)
            solution, worst, details, discrete, scales, count, extra = found
            added += extra
        else:
            solution, value, details, discrete, scales = from_orbit(q, solved, discrete)
            worst, count = float(np.max(np.abs(value))), int(solution.nfev)
        if worst > tolerance and index > 0:
            # the neighbour's orbit scaled did not lead here (past a slip onset, say):
            # start afresh from force appropriation at this amplitude
            state, period_fresh, xi_fresh = appropriated(q)
            fresh = np.concatenate(
                (pack(*state) / scales, [period_fresh * omega0 / (2 * np.pi), xi_fresh / omega0])
            )
            retry = solve(fresh, q, scales, np.asarray(state[3], dtype=float).copy())
            count += int(retry[0].nfev)
            if np.max(np.abs(retry[1])) < worst:
                solution, value, details, discrete = retry
                worst = float(np.max(np.abs(value)))
        rows.append((q, solution.x.copy(), worst, count, details))
        if worst <= tolerance:
            solved = orbit_of(solution, scales, q)
            orbits[index] = (solved, discrete.copy())
    # amplitudes that failed (the first ones, before any orbit was known: a case B orbit
    # from its appropriated start, say) once more from the nearest converged orbit
    for index, q in enumerate(amplitudes):
        if rows[index][2] <= tolerance or not orbits:
            continue
        nearest = min(orbits, key=lambda j: abs(np.log(amplitudes[j] / q)))
        if source.get(index) == nearest:
            continue  # tried from there already
        solution, worst, details, _, _, count, extra = continued(q, *orbits[nearest])
        added += extra
        count += rows[index][3]
        if worst < rows[index][2]:
            rows[index] = (q, solution.x.copy(), worst, count, details)
        else:
            rows[index] = rows[index][:3] + (count,) + rows[index][4:]
    # rows added on the way, once each (a later step's halving can pass the same
    # amplitudes again), the best of each; one at a requested amplitude serves it
    unique = []
    for row in sorted(added, key=lambda row: (row[0], row[2])):
        if unique and np.isclose(row[0], unique[-1][0], rtol=1e-12, atol=0):
            continue
        unique.append(row)
    added = []
    for row in unique:
        match = np.flatnonzero(np.isclose(amplitudes, row[0], rtol=1e-12, atol=0))
        if match.size == 0:
            added.append(row)
        elif row[2] < rows[match[0]][2]:
            index = int(match[0])
            rows[index] = (rows[index][0], row[1], row[2], rows[index][3] + row[3], row[4])
    requested = [True] * len(rows) + [False] * len(added)
    order = np.argsort([row[0] for row in rows + added], kind="stable")
    rows = [(rows + added)[i] for i in order]
    requested = np.array(requested)[order]
    return _record(
        rows,
        requested,
        mass,
        damping,
        contacts,
        laws,
        plant,
        harmonics,
        tolerance,
        omega0,
        free_frequency,
        mode,
        phase_dof,
        steps,
    )


def _damped_newton(function, x, max_evaluations: int, tolerance: float):
    """Newton's method with a forward-difference Jacobian, least-squares steps and
    backtracking on |function|: (x, function(x), evaluations); stops at the tolerance,
    when no step of at least 1/1024 of Newton's reduces |function|, or at the budget."""
    x = np.array(x, dtype=float)
    value = function(x)
    count = 1
    while np.max(np.abs(value)) > tolerance and count + x.size + 1 <= max_evaluations:
        jacobian = np.empty((value.size, x.size))
        for j in range(x.size):
            step = 1e-7 * max(1.0, abs(x[j]))
            trial = x.copy()
            trial[j] += step
            jacobian[:, j] = (function(trial) - value) / step
        count += x.size
        newton = np.linalg.lstsq(jacobian, -value, rcond=1e-12)[0]
        length, norm = 1.0, np.linalg.norm(value)
        while length >= 1.0 / 1024 and count < max_evaluations:
            trial_value = function(x + length * newton)
            count += 1
            if np.linalg.norm(trial_value) < norm:
                break
            length /= 2
        else:
            break  # no step reduces the residual
        x, value = x + length * newton, trial_value
    return x, value, count


def _unchecked_structure(mass, stiffness, damping, plant) -> Structure:
    """A Structure whose damping may be indefinite (C - xi M): built for the period map
    only, bypassing the model's check that C is semi-definite."""
    structure = object.__new__(Structure)
    for name, value in (
        ("mass", mass),
        ("stiffness", stiffness),
        ("damping", 0.5 * (damping + damping.T)),
        ("ground_influence", np.asarray(plant.ground_influence, dtype=float)),
    ):
        value = np.array(value, dtype=float)
        value.setflags(write=False)
        object.__setattr__(structure, name, value)
    return structure


def _record(
    rows,
    requested,
    mass,
    damping,
    contacts,
    laws,
    plant,
    harmonics,
    tolerance,
    omega0,
    free_frequency,
    mode,
    phase_dof,
    steps,
) -> NonlinearMode:
    """The NonlinearMode of the solved rows."""
    n = mass.shape[0]
    width = 2 * harmonics + 1
    q_values, frequency, xi_values, coefficients, amplitude = [], [], [], [], []
    energy, dissipation, viscous, stick, residual, iterations = [], [], [], [], [], []
    for q, _, worst, count, details in rows:
        q_values.append(q)
        residual.append(worst)
        iterations.append(count)
        if details is None:
            frequency.append(np.nan)
            xi_values.append(np.nan)
            coefficients.append(np.full((n, width), np.nan))
            amplitude.append(np.full(n, np.nan))
            energy.append(np.full(len(contacts), np.nan))
            dissipation.append(np.nan)
            viscous.append(np.nan)
            stick.append(np.full(len(contacts), np.nan))
            continue
        result, period, xi, _, _ = details
        omega = 2 * np.pi / period
        x = result.displacement if result.displacement.ndim == 2 else result.displacement[:, None]
        v = result.velocity if result.velocity.ndim == 2 else result.velocity[:, None]
        spectrum = np.fft.rfft(x[:-1], axis=0) / steps  # (steps/2+1, n)
        row = np.zeros((n, width))
        row[:, 0] = spectrum[0].real
        # c_k = a_k - i b_k, shifted a quarter period later (c_k i^k): the phase dof's
        # turning point at t = 0, its sine coefficient zero, as the harmonic balance has it
        sign = 1.0 if (2 * spectrum[1][phase_dof] * 1j).real >= 0 else -1.0
        for k in range(1, harmonics + 1):
            shifted = 2 * spectrum[k] * (1j**k) * sign**k
            row[:, 2 * k - 1] = shifted.real
            row[:, 2 * k] = -shifted.imag
        coefficients.append(row)
        amplitude.append(np.max(np.abs(x), axis=0))
        frequency.append(omega)
        xi_values.append(xi)
        dt = period / steps
        kinetic = float(np.sum(np.einsum("ti,ij,tj->t", v[:-1], mass, v[:-1])) * dt)
        viscous.append(float(np.sum(np.einsum("ti,ij,tj->t", v[:-1], damping, v[:-1])) * dt))
        dissipation.append(xi * kinetic)
        friction = result.friction_dissipation
        friction = friction[:, None] if friction.ndim == 1 else friction
        energy.append(friction[-1] - friction[0])
        stick.append(result.statistics.stuck_fraction.copy())
    coefficients = np.array(coefficients)
    q_values = np.array(q_values)
    frequency = np.array(frequency)
    first = coefficients[:, :, 1] - 1j * coefficients[:, :, 2]
    residual = np.array(residual)
    return NonlinearMode(
        modal_amplitude=q_values,
        frequency=frequency,
        damping_ratio=np.array(xi_values) / (2.0 * frequency),
        coefficients=coefficients,
        mode_shape=first / q_values[:, None],
        amplitude=np.array(amplitude),
        energy_per_cycle=np.array(energy, dtype=float).reshape(len(rows), len(contacts)),
        dissipation_per_cycle=np.array(dissipation),
        viscous_energy_per_cycle=np.array(viscous),
        stick_fraction=np.array(stick, dtype=float).reshape(len(rows), len(contacts)),
        converged=residual <= tolerance,
        residual=residual,
        iterations=np.array(iterations),
        requested=np.asarray(requested, dtype=bool),
        linear_frequency=omega0,
        free_frequency=free_frequency,
        mode=mode,
        phase_dof=phase_dof,
        harmonics=harmonics,
        samples=steps,
        parameters={
            "plant": plant,
            "contacts": tuple(contacts),
            "laws": tuple(laws),
            "method": "shooting",
            "tolerance": tolerance,
        },
        version=__version__,
    )
