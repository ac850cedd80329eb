"""Amplitude-dependent modal properties of a structure with passive Jenkins dampers
(nonlinear modal analysis), and what they predict: forced resonance and free decay.

A friction-damped mode is not periodic (it decays), so its frequency and damping ratio at
an amplitude are defined through a periodic motion that an artificial negative
mass-proportional damping keeps alive: the extended periodic motion concept (EPMC, Krack
2015),

    M x'' + (C - xi M) x' + K x + f(x) = 0,

solved by multi-harmonic balance (the AFT of :mod:`fricdamp.analysis.harmonic_balance`)
for x(t), the frequency omega and xi, with the first harmonic's mass-weighted magnitude
fixed at the modal amplitude q (x1^H M x1 = q^2, x1 = a1 - i b1) and its sine
coefficient at one dof set to zero (the phase). The damping ratio is xi / (2 omega): the
energy xi takes out of the motion per cycle is what the dampers and C dissipate. Started
from the linear mode of the structure with its loaded dampers stuck, continued in q.

With one harmonic on one dof it is the describing-function result omega^2 = (k +
Re D(q)) / m, xi = (c + Im D(q) / omega) / m (Griffin 1980). From the modal properties,
single-nonlinear-mode theory gives the forced response near the mode's resonance at any
force level, (omega^2 - Omega^2 + 2 i zeta omega Omega) q = phi^H F, phi = x1 / q, and the
envelope of a free decay, dq/dt = -zeta omega q (slow-flow averaging, zeta small).

References: M. Krack, Comput. Struct. 154 (2015) 59-71; M. Krack, L. Panning-von
Scheidt, J. Wallaschek, J. Sound Vib. 332 (2013) 6798-6814; J. H. Griffin, J. Eng. Power
102 (1980) 329-333.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import root

from .. import __version__
from .._records import unit as _unit
from .._validate import array_1d, dof_index, increasing, positive
from ..errors import ParameterError
from .harmonic_balance import (
    _balance_matrix,
    _basis,
    _connection,
    _dampers,
    _friction,
    _harmonic_settings,
    _rotation,
    refuse_laws,
)

# steps of the modal amplitude between solves, at most this ratio (continuation), and
# how often a failed step is halved (in log q) before the amplitude is given up
MAX_RATIO = 1.25
MAX_HALVINGS = 10


@dataclass(frozen=True)
class NonlinearMode:
    """One mode's frequency and damping ratio against its amplitude (one row per modal
    amplitude), from :func:`nonlinear_mode`."""

    modal_amplitude: np.ndarray = _unit(
        "m kg^0.5", "q: the first harmonic's mass-weighted magnitude sqrt(x1^H M x1)"
    )
    frequency: np.ndarray = _unit("rad/s", "the mode's natural frequency at q")
    damping_ratio: np.ndarray = _unit("1", "xi / (2 omega): energy lost per cycle, as a ratio")
    coefficients: np.ndarray = _unit(
        "m", "Fourier coefficients per amplitude and dof: [a0, a1, b1, ..., aH, bH]"
    )
    mode_shape: np.ndarray = _unit(
        "kg^-0.5", "complex first harmonic x1 / q per dof (phi^H M phi = 1)"
    )
    amplitude: np.ndarray = _unit("m", "max |x| per dof over the period")
    energy_per_cycle: np.ndarray = _unit("J", "friction work per cycle, per contact")
    dissipation_per_cycle: np.ndarray = _unit(
        "J", "energy the negative damping xi M puts in per cycle (= friction + viscous)"
    )
    viscous_energy_per_cycle: np.ndarray = _unit("J", "work of the structure's damping C per cycle")
    stick_fraction: np.ndarray = _unit("1", "fraction of the period stuck, per contact")
    converged: np.ndarray = _unit("", "the balance residual is below the tolerance")
    residual: np.ndarray = _unit("1", "largest relative residual")
    iterations: np.ndarray = _unit("1", "residual evaluations (steps to this amplitude)")
    requested: np.ndarray = _unit("", "an amplitude asked for (False: added by max_change)")
    linear_frequency: float = _unit("rad/s", "the mode with the loaded dampers stuck")
    free_frequency: float = _unit("rad/s", "the same mode with every damper free")
    mode: int = _unit("", "mode number (0: lowest) of the structure with dampers stuck")
    phase_dof: int = _unit("", "dof whose first-harmonic sine coefficient is zero")
    harmonics: int = _unit("1", "harmonics H kept")
    samples: int = _unit("1", "grid angles per period that bracket the loop's transitions")
    parameters: dict = _unit("", "what produced the result")
    version: str = _unit("", "fricdamp version")

    def with_normal_force(self, normal_force) -> NonlinearMode:
        """The same mode with the dampers' constant normal forces changed, without solving
        again: friction contacts under constant normal forces are homogeneous (x and N
        scaled together by s leave every equation as it was), so the mode at s N is this
        one at amplitudes s q: frequencies, damping ratios, mode shapes and stick
        fractions the same, amplitudes and coefficients times s, energies times s^2. A
        designer's chart over normal forces is then one solve: with ``forced_response``,
        the resonance at any force level and any normal force.

        normal_force : float or array of float
            N, one for every contact or one per contact; every contact's must change by
            the same factor. Only for modes under constant normal forces (the harmonic
            balance's, or exact modes whose laws are all ``Passive``)."""
        from ..laws.base import Passive

        parameters = dict(self.parameters)
        laws = parameters.get("laws")
        if "normal_force" in parameters:
            current = np.asarray(parameters["normal_force"], dtype=float)
        elif laws is not None and all(isinstance(law, Passive) for law in laws):
            current = np.array([law.normal_force for law in laws], dtype=float)
        else:
            raise ParameterError(
                "with_normal_force needs a mode under constant normal forces (the harmonic "
                "balance's, or exact modes with fd.laws.Passive for every contact)"
            )
        refuse_laws(normal_force)
        requested = np.broadcast_to(np.asarray(normal_force, dtype=float), current.shape)
        if not np.all(np.isfinite(requested)) or np.any(requested <= 0) or np.any(current <= 0):
            raise ParameterError(
                f"normal_force must be finite and > 0 (N), and the mode's own too; got "
                f"{normal_force!r} for a mode at {current.tolist()}"
            )
        ratios = requested / current
        factor = float(ratios[0])
        if not np.allclose(ratios, factor, rtol=1e-12, atol=0):
            raise ParameterError(
                f"every contact's normal force must change by the same factor (the mode is "
                f"at {current.tolist()} N, asked for {requested.tolist()} N)"
            )
        if "normal_force" in parameters:
            parameters["normal_force"] = (current * factor).tolist()
        else:
            parameters["laws"] = tuple(
                dataclasses.replace(law, normal_force=law.normal_force * factor) for law in laws
            )
        return dataclasses.replace(
            self,
            modal_amplitude=self.modal_amplitude * factor,
            coefficients=self.coefficients * factor,
            amplitude=self.amplitude * factor,
            energy_per_cycle=self.energy_per_cycle * factor**2,
            dissipation_per_cycle=self.dissipation_per_cycle * factor**2,
            viscous_energy_per_cycle=self.viscous_energy_per_cycle * factor**2,
            parameters=parameters,
        )

    def forced_response(
        self,
        force_amplitude: float,
        *,
        excitation_dof: int = 0,
        dof: int | None = None,
        damping: str = "hysteretic",
    ):
        """The forced response near this mode's resonance under F0 cos(Omega t) on
        ``excitation_dof`` by single-nonlinear-mode theory (``ModalSynthesis``): at each
        modal amplitude q the (up to two) Omega at which |omega^2 - Omega^2 + i d(Omega)|
        q = |phi^H F|, and the resonance where the two meet.

        ``damping`` says how the modal damping xi = 2 zeta omega scales with the forcing
        frequency: "hysteretic" (default) keeps the dampers' share of it rate-independent,
        as friction is (d = xi_f omega + xi_v Omega, the shares from the friction and the
        viscous energy per cycle; with one harmonic on one dof this is the describing
        function's forced response exactly); "viscous" treats all of it as viscous (d = xi
        Omega, Krack et al. 2013). The two agree at Omega = omega(q), so at the resonance
        to first order; off it the viscous form is off by the friction share times |1 -
        Omega / omega|. Valid near the resonance of a well-separated mode (the other
        modes' share of the response is left out)."""
        from scipy.optimize import brentq

        force = positive("force_amplitude", force_amplitude)
        if damping not in ("hysteretic", "viscous"):
            raise ParameterError(f"damping must be 'hysteretic' or 'viscous', got {damping!r}")
        n = self.mode_shape.shape[1]
        excitation_dof = dof_index("excitation_dof", excitation_dof)
        dof = self.phase_dof if dof is None else dof_index("dof", dof)
        for name, value in (("excitation_dof", excitation_dof), ("dof", dof)):
            if value >= n:
                raise ParameterError(f"{name} must be < {n} (the plant's dofs), got {value}")
        keep = self.converged
        q = self.modal_amplitude[keep]
        omega = self.frequency[keep]
        xi = 2.0 * self.damping_ratio[keep] * omega
        total = self.energy_per_cycle[keep].sum(axis=1) + self.viscous_energy_per_cycle[keep]
        share = (
            np.ones_like(q)
            if damping == "viscous"
            else np.divide(
                self.viscous_energy_per_cycle[keep],
                total,
                out=np.ones_like(q),
                where=total > 0,
            )
        )
        xi_viscous, xi_friction = xi * share, xi * (1.0 - share)
        shape = self.mode_shape[keep]
        target = np.abs(shape[:, excitation_dof]) * force / q  # |phi^H F| / q

        least, smallest = _least_modulus(omega, xi_viscous, xi_friction)
        margin = smallest / target**2 - 1.0  # > 0: no forcing frequency reaches this q
        # the modulus equals (|phi^H F| / q)^2 where W^4 + (xv^2 - 2 w^2) W^2 + 2 xv xf w W
        # + w^4 + xf^2 w^2 - g^2 = 0: the roots nearest the least modulus either side
        quartic = np.column_stack(
            (
                np.ones_like(q),
                np.zeros_like(q),
                xi_viscous**2 - 2 * omega**2,
                2 * xi_viscous * xi_friction * omega,
                omega**4 + xi_friction**2 * omega**2 - target**2,
            )
        )
        roots = _polynomial_roots(quartic)
        real = np.where(np.abs(roots.imag) <= 1e-7 * omega[:, None], roots.real, np.nan)
        real = _polished(real, quartic)
        rows = []
        for i in np.flatnonzero(margin <= 0):
            lower = real[i][(real[i] > 0) & (real[i] <= least[i])]
            upper = real[i][real[i] >= least[i]]
            static = omega[i] ** 4 + (xi_friction[i] * omega[i]) ** 2 > target[i] ** 2
            if lower.size and static:
                rows.append((-1, int(i), float(lower.max())))
            if upper.size:
                rows.append((1, int(i), float(upper.min())))
        rows.sort(key=lambda row: (row[0], row[1] if row[0] < 0 else -row[1]))
        branch = np.array([r[0] for r in rows], dtype=int)
        index = np.array([r[1] for r in rows], dtype=int)
        big_omega = np.array([r[2] for r in rows], dtype=float)
        dynamic = (
            omega[index] ** 2
            - big_omega**2
            + 1j * (xi_viscous[index] * big_omega + xi_friction[index] * omega[index])
        )
        modal = np.conj(shape[index, excitation_dof]) * force / dynamic  # complex q
        first = modal[:, None] * shape[index]
        # the resonance: the largest amplitude reached, where the margin (least modulus
        # over the one q needs, less 1) turns positive for good (interpolated in ln q)
        resonance = (np.nan, np.nan, np.nan)
        turns = np.flatnonzero((margin[:-1] <= 0) & (margin[1:] > 0))
        if turns.size and np.all(margin[turns[-1] + 1 :] > 0):
            i = int(turns[-1])
            log_q = np.log(q)
            magnitude = np.abs(shape[:, excitation_dof])

            def between(name_values, at):
                return np.interp(at, log_q[i : i + 2], name_values[i : i + 2])

            def margin_at(at):
                """The margin at ln q = at, the properties interpolated linearly in ln q
                and q itself exact (the margin grows about as q^2)."""
                _, smallest = _least_modulus(
                    between(omega, at), between(xi_viscous, at), between(xi_friction, at)
                )
                return float(
                    smallest[0] * np.exp(2 * at) / (between(magnitude, at) * force) ** 2 - 1
                )

            log_peak = brentq(margin_at, log_q[i], log_q[i + 1], xtol=1e-14)
            q_peak = float(np.exp(log_peak))
            omega_peak, _ = _least_modulus(
                between(omega, log_peak),
                between(xi_viscous, log_peak),
                between(xi_friction, log_peak),
            )
            shape_peak = between(np.abs(shape[:, dof]), log_peak)
            resonance = (q_peak, float(omega_peak[0]), q_peak * float(shape_peak) / force)
        return ModalSynthesis(
            omega=big_omega,
            modal_amplitude=q[index],
            branch=branch,
            first_harmonic=first,
            receptance=first[:, dof] / force,
            peak_modal_amplitude=resonance[0],
            peak_omega=resonance[1],
            peak_receptance=resonance[2],
            force_amplitude=force,
            excitation_dof=excitation_dof,
            dof=dof,
            damping=damping,
            version=self.version,
        )

    def free_decay(self, initial_amplitude: float, time) -> np.ndarray:
        """The envelope q(t) of a free decay from modal amplitude ``initial_amplitude`` at
        t = 0 over ``time`` (s, ascending from 0), by slow-flow averaging: d ln q / dt =
        -zeta(q) omega(q), zeta and omega interpolated linearly in ln q. Below the
        smallest amplitude solved the properties are held at its values; the decay may not
        start above the largest."""
        from scipy.integrate import solve_ivp

        q0 = positive("initial_amplitude", initial_amplitude)
        if np.ndim(time) != 1 or np.size(time) == 0:
            raise ParameterError(
                f"time must be a 1-D sequence of times from 0 (s), got shape {np.shape(time)}"
            )
        time = increasing("time", array_1d("time", time))
        if time[0] != 0:
            raise ParameterError(f"time must start at 0 (s), got time[0] = {float(time[0])!r}")
        keep = self.converged
        log_q = np.log(self.modal_amplitude[keep])
        if log_q.size == 0:
            raise ParameterError("no converged amplitude to interpolate the decay from")
        if np.log(q0) > log_q[-1] + 1e-12:
            raise ParameterError(
                f"initial_amplitude {q0!r} lies above the largest amplitude solved "
                f"({float(np.exp(log_q[-1])):.6g}); solve the mode up to it"
            )
        rate = self.damping_ratio[keep] * self.frequency[keep]

        def slope(_, y):
            return [-np.interp(y[0], log_q, rate)]

        solution = solve_ivp(
            slope, (0.0, time[-1]), [np.log(q0)], t_eval=time, rtol=1e-10, atol=1e-12
        )
        return np.exp(solution.y[0])

    def plot(self, *, title: str | None = None):
        """Frequency and damping ratio against modal amplitude (matplotlib Figure)."""
        from ..plotting import plot_nonlinear_mode

        return plot_nonlinear_mode(self, title=title)


@dataclass(frozen=True)
class ModalSynthesis:
    """A forced response predicted from a :class:`NonlinearMode` (single-nonlinear-mode
    theory): points along the response curve, below the resonance (branch -1, amplitude
    rising) then above it (branch +1, amplitude falling)."""

    omega: np.ndarray = _unit("rad/s", "forcing frequency of each point")
    modal_amplitude: np.ndarray = _unit("m kg^0.5", "|q| of each point")
    branch: np.ndarray = _unit("", "-1 below the resonance, +1 above")
    first_harmonic: np.ndarray = _unit("m", "complex first harmonic per dof")
    receptance: np.ndarray = _unit("m/N", "first harmonic of dof / F0")
    peak_modal_amplitude: float = _unit("m kg^0.5", "q at the resonance (NaN: not reached)")
    peak_omega: float = _unit("rad/s", "forcing frequency of the resonance")
    peak_receptance: float = _unit("m/N", "|receptance| of dof at the resonance")
    force_amplitude: float = _unit("N", "F0")
    excitation_dof: int = _unit("", "the forced dof")
    dof: int = _unit("", "the response dof of receptance")
    damping: str = _unit("", "how the modal damping scales with Omega: hysteretic or viscous")
    version: str = _unit("", "fricdamp version")


def nonlinear_mode(
    plant,
    contact,
    normal_force,
    amplitudes,
    *,
    harmonics: int,
    mode: int = 0,
    samples: int | None = None,
    phase_dof: int | None = None,
    max_change: float | None = 0.02,
    tolerance: float = 1e-10,
    max_evaluations: int = 400,
) -> NonlinearMode:
    """A mode's natural frequency and damping ratio at each modal amplitude, for a
    structure with passive Jenkins dampers (extended periodic motion concept by harmonic
    balance; see the module's docstring).

    Parameters
    ----------
    plant : Oscillator, Chain or Structure
    contact : Jenkins or list of Jenkins
    normal_force : float or list of float
        Constant normal force per contact, N (>= 0).
    amplitudes : array of float
        Modal amplitudes q (m kg^0.5: x1^H M x1 = q^2; for a unit mass on one dof, the
        displacement amplitude in m), > 0 and ascending. Solved in order, continued from
        the stuck linear mode below the first damper's slip onset (steps of at most 1.25
        in q, halved where a solve fails).
    harmonics : int
        Harmonics H kept (1: the describing function). No default.
    mode : int
        Which mode, counted from the lowest of the structure with its loaded dampers stuck.
    samples : int, optional
        Grid angles per period that bracket the hysteresis loop's transitions (default
        64 H, at least 128); the loop itself is integrated exactly (as harmonic_balance).
    phase_dof : int, optional
        The dof whose first-harmonic sine coefficient is held at zero (default: the
        largest entry of the stuck mode shape).
    max_change : float or None
        Rows are added between neighbouring amplitudes (geometric midpoints, marked
        ``requested`` False) until the frequency, the damping ratio and the mode shape
        change by at most this fraction from row to row, since the synthesis and the
        decay interpolate between rows (the blade example's resonance peaks at F0 = 0.03
        and 1.44 N against the exact ones, from 100 amplitudes over seven decades: 4.9e-4
        and 2.0e-3 without added rows, 3.3e-5 and 7.9e-5 with the 569 added). None: the
        amplitudes given only.
    tolerance : float
        Largest residual to count as converged, relative (balance residual over
        omega^2 max M_ii q, normalisation residuals as fractions).
    max_evaluations : int
        Residual evaluations per solve.
    """
    contacts, normals = _dampers(plant, contact, normal_force)
    amplitudes = _modal_amplitudes(amplitudes)
    h, samples = _harmonic_settings(harmonics, samples)
    n = plant.n_dof
    tolerance = positive("tolerance", tolerance)
    if max_change is not None:
        max_change = positive("max_change", max_change)
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, (int, np.integer)):
        raise ParameterError(f"max_evaluations must be an integer, got {max_evaluations!r}")
    if max_evaluations < 1:
        raise ParameterError(f"max_evaluations must be >= 1, got {max_evaluations!r}")

    mass, stiffness, damping = plant.mass_matrix(), plant.stiffness_matrix(), plant.damping_matrix()
    connection, kt, limit = _connection(contacts, normals, n)
    loaded = limit > 0
    _check_restoring(stiffness, connection, kt)
    linear_frequency, free_frequency, shape, mode, phase_dof = _stuck_mode(
        mass, stiffness, connection[loaded], kt[loaded], mode, phase_dof
    )

    width = 2 * h + 1
    size = n * width
    theta = 2 * np.pi * np.arange(samples) / samples
    basis = _basis(h, theta)
    offset = np.zeros((len(contacts), width))
    omega0 = linear_frequency
    force_scale = omega0**2 * float(np.max(np.diag(mass)))
    first_cos = np.arange(n) * width + 1
    first_sin = first_cos + 1
    rotations = [np.kron(mass, _rotation(k, 1.0, width)) for k in range(1, h + 1)]
    squares = []
    for k in range(1, h + 1):
        block = np.zeros((width, width))
        block[2 * k - 1, 2 * k - 1] = block[2 * k, 2 * k] = 1.0
        squares.append(np.kron(mass, block))
    damping_rotations = [np.kron(damping, _rotation(k, 1.0, width)) for k in range(1, h + 1)]

    def residual(y, q):
        """Scaled residual and Jacobian in y = [x / q, omega / omega0, xi / omega0]."""
        x = y[:size] * q
        omega, xi = y[size] * omega0, y[size + 1] * omega0
        matrix = _balance_matrix(mass, stiffness, damping - xi * mass, omega, h)
        forces, jacobian, *_ = _friction(x, connection, offset, basis, kt, limit)
        value = np.empty(size + 2)
        jac = np.zeros((size + 2, size + 2))
        value[:size] = (matrix @ x + forces) / (q * force_scale)
        jac[:size, :size] = (matrix + jacobian) / force_scale
        d_omega = np.zeros(size)
        d_xi = np.zeros(size)
        for k in range(1, h + 1):
            d_omega += -2.0 * k**2 * omega * (squares[k - 1] @ x)
            # (C - xi M) kron rotation(k, omega) is linear in omega (rotations carry k)
            d_omega += damping_rotations[k - 1] @ x - xi * (rotations[k - 1] @ x)
            d_xi -= omega * (rotations[k - 1] @ x)
        jac[:size, size] = d_omega * omega0 / (q * force_scale)
        jac[:size, size + 1] = d_xi * omega0 / (q * force_scale)
        a, b = y[first_cos], y[first_sin]
        value[size] = a @ mass @ a + b @ mass @ b - 1.0
        jac[size, first_cos] = 2.0 * mass @ a
        jac[size, first_sin] = 2.0 * mass @ b
        value[size + 1] = y[first_sin[phase_dof]]
        jac[size + 1, first_sin[phase_dof]] = 1.0
        return value, jac

    def solve(q, guess):
        solution = root(
            residual,
            guess,
            args=(q,),
            jac=True,
            method="hybr",
            options={"maxfev": max_evaluations, "xtol": 1e-13},
        )
        value, _ = residual(solution.x, q)
        return solution.x, float(np.max(np.abs(value))), int(solution.nfev)

    # the stuck linear mode, below the first slip onset: the continuation's start
    linear = np.zeros(size + 2)
    linear[first_cos] = shape
    linear[size] = 1.0
    linear[size + 1] = float(shape @ damping @ shape) / omega0
    participation = np.abs(connection[loaded] @ shape)
    onsets = limit[loaded][participation > 0] / (
        kt[loaded][participation > 0] * participation[participation > 0]
    )
    q_start = min(0.5 * float(np.min(onsets)), amplitudes[0]) if onsets.size else amplitudes[0]
    current, current_worst, _ = solve(q_start, linear)
    if current_worst > tolerance:
        current = linear
    log_q = np.log(q_start)
    rows = []
    for q in amplitudes:
        target = np.log(q)
        y, worst, evaluations = current, current_worst, 0
        while log_q < target - 1e-14:
            step = min(target - log_q, np.log(MAX_RATIO))
            for _ in range(MAX_HALVINGS + 1):
                trial = target if step >= target - log_q - 1e-15 else log_q + step
                y, worst, count = solve(np.exp(trial), current)
                evaluations += count
                if worst <= tolerance:
                    break
                step *= 0.5
            if worst > tolerance:
                # given up: this amplitude's row is a solve from the last converged one
                y, worst, count = solve(q, current)
                evaluations += count
                break
            log_q, current, current_worst = trial, y, worst
        rows.append((q, y, worst, evaluations, True))

    if max_change is not None:
        rows = _refined(
            rows, solve, tolerance, max_change, size, np.concatenate((first_cos, first_sin))
        )
    q_values = np.array([r[0] for r in rows])
    ys = np.array([r[1] for r in rows])
    coefficients = ys[:, :size].reshape(-1, n, width) * q_values[:, None, None]
    frequency = ys[:, size] * omega0
    xi = ys[:, size + 1] * omega0
    residuals = np.array([r[2] for r in rows])
    fine = _basis(h, np.linspace(0.0, 2 * np.pi, 16 * width + 200, endpoint=False))
    amplitude = np.array([np.max(np.abs(fine @ c.T), axis=0) for c in coefficients])
    energy, stick, dissipation, viscous = [], [], [], []

    def rate_integral(matrix, c_row, omega):
        """The integral of x'^T A x' over a period: (pi / omega) sum (k omega)^2 (a_k' A
        a_k + b_k' A b_k)."""
        return (
            np.pi
            / omega
            * sum(
                (k * omega) ** 2
                * (
                    c_row[:, 2 * k - 1] @ matrix @ c_row[:, 2 * k - 1]
                    + c_row[:, 2 * k] @ matrix @ c_row[:, 2 * k]
                )
                for k in range(1, h + 1)
            )
        )

    for c_row, omega, xi_value in zip(coefficients, frequency, xi, strict=True):
        work, stuck_fraction = _friction(c_row.reshape(-1), connection, offset, basis, kt, limit)[
            5:7
        ]
        energy.append(work)
        stick.append(stuck_fraction)
        dissipation.append(xi_value * rate_integral(mass, c_row, omega))
        viscous.append(rate_integral(damping, c_row, omega))
    first = coefficients[:, :, 1] - 1j * coefficients[:, :, 2]
    return NonlinearMode(
        modal_amplitude=q_values,
        frequency=frequency,
        damping_ratio=xi / (2.0 * frequency),
        coefficients=coefficients,
        mode_shape=first / q_values[:, None],
        amplitude=amplitude,
        energy_per_cycle=np.array(energy),
        dissipation_per_cycle=np.array(dissipation),
        viscous_energy_per_cycle=np.array(viscous),
        stick_fraction=np.array(stick),
        converged=residuals <= tolerance,
        residual=residuals,
        iterations=np.array([r[3] for r in rows]),
        requested=np.array([r[4] for r in rows]),
        linear_frequency=linear_frequency,
        free_frequency=free_frequency,
        mode=mode,
        phase_dof=phase_dof,
        harmonics=h,
        samples=samples,
        parameters={
            "plant": plant,
            "contacts": tuple(contacts),
            "normal_force": normals.tolist(),
            "tolerance": tolerance,
        },
        version=__version__,
    )


def _modal_amplitudes(amplitudes) -> np.ndarray:
    """Modal amplitudes as a validated ascending array (m kg^0.5)."""
    if np.ndim(amplitudes) > 1:
        raise ParameterError(
            f"amplitudes must be a 1-D sequence of modal amplitudes (m kg^0.5), got an array "
            f"of shape {np.shape(amplitudes)}"
        )
    values = array_1d("amplitudes", amplitudes, strictly_positive=True)
    if values.size == 0:
        raise ParameterError("amplitudes must hold at least one modal amplitude (m kg^0.5)")
    return increasing("amplitudes", values)


def _check_restoring(stiffness, connection, kt) -> None:
    """Refuse a structure that has a rigid-body motion even with every damper stuck."""
    if np.min(np.linalg.eigvalsh(stiffness + (connection.T * kt) @ connection)) <= 0:
        raise ParameterError(
            "the structure with its dampers stuck has a rigid-body motion (a singular "
            "stiffness): a nonlinear mode needs a restoring structure"
        )


def _stuck_mode(mass, stiffness, connection, kt, mode, phase_dof):
    """(omega rad/s, free omega rad/s, mass-normalised shape, mode, phase dof) of mode
    ``mode`` of the structure with the dampers of ``connection`` (kt N/m) stuck, the
    shape's phase-dof entry positive (phase_dof None: its largest entry)."""
    n = mass.shape[0]
    mode = dof_index("mode", mode)
    if mode >= n:
        raise ParameterError(f"mode must be < {n} (the plant's dofs), got {mode}")
    values, vectors = eigh(stiffness + (connection.T * kt) @ connection, mass)
    if values[mode] <= 0:
        raise ParameterError(
            f"mode {mode} of the structure with its loaded dampers stuck has frequency^2 "
            f"{float(values[mode]):.6g} rad^2/s^2; pick an elastic mode"
        )
    free_values = eigh(stiffness, mass, eigvals_only=True)
    shape = vectors[:, mode]
    if phase_dof is None:
        phase_dof = int(np.argmax(np.abs(shape)))
    else:
        phase_dof = dof_index("phase_dof", phase_dof)
        if phase_dof >= n:
            raise ParameterError(f"phase_dof must be < {n} (the plant's dofs), got {phase_dof}")
        if abs(shape[phase_dof]) < 1e-6 * np.max(np.abs(shape)):
            raise ParameterError(
                f"phase_dof {phase_dof} does not move in mode {mode} (a node): pick a dof "
                "the mode moves"
            )
    return (
        float(np.sqrt(values[mode])),
        float(np.sqrt(max(free_values[mode], 0.0))),
        shape * np.sign(shape[phase_dof]),
        mode,
        phase_dof,
    )


def _refined(rows, solve, tolerance, max_change, size, first, depth=12):
    """rows with geometric midpoints added (solved from the lower neighbour) wherever the
    frequency, the damping ratio or the mode shape (entries ``first`` of y, relative to
    its largest) changes by more than max_change between two converged neighbours;
    at most ``depth`` bisections of one interval."""

    def properties(y):
        omega, xi = y[size], y[size + 1]
        return np.array([omega, xi / (2.0 * omega)])

    out = [rows[0]]
    for upper in rows[1:]:
        stack = [(out[-1], upper, 0)]
        pending = []
        while stack:
            low, high, level = stack.pop()
            change = np.abs(properties(high[1]) / properties(low[1]) - 1.0)
            shapes = high[1][first] - low[1][first]  # x1 / q: the mode shape
            change = max(np.max(change), np.max(np.abs(shapes)) / np.max(np.abs(low[1][first])))
            if low[2] > tolerance or high[2] > tolerance or level >= depth or change <= max_change:
                pending.append(high)
                continue
            q = float(np.sqrt(low[0] * high[0]))
            y, worst, count = solve(q, low[1])
            middle = (q, y, worst, count, False)
            if worst > tolerance:
                pending.append(high)
                continue
            # the upper half waits while the lower one is refined (rows stay in order)
            stack.append((middle, high, level + 1))
            stack.append((low, middle, level + 1))
        out.extend(sorted(pending, key=lambda row: row[0]))
    return out


def _least_modulus(omega, xi_viscous, xi_friction):
    """(Omega, value) arrays of the least |omega^2 - Omega^2 + i (xv Omega + xf omega)|^2
    over Omega >= 0, elementwise: at 0 or where the derivative vanishes, 4 W^3 + (2 xv^2 -
    4 w^2) W + 2 xv xf w = 0."""
    omega, xi_viscous, xi_friction = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(a, dtype=float)) for a in (omega, xi_viscous, xi_friction))
    )
    cubic = np.column_stack(
        (
            np.full(omega.shape, 4.0),
            np.zeros(omega.shape),
            2 * xi_viscous**2 - 4 * omega**2,
            2 * xi_viscous * xi_friction * omega,
        )
    )
    roots = _polynomial_roots(cubic)
    usable = (np.abs(roots.imag) <= 1e-9 * omega[:, None]) & (roots.real > 0)
    candidates = np.column_stack((np.zeros(omega.shape), np.where(usable, roots.real, 0.0)))
    values = (omega[:, None] ** 2 - candidates**2) ** 2 + (
        xi_viscous[:, None] * candidates + xi_friction[:, None] * omega[:, None]
    ) ** 2
    best = np.argmin(values, axis=1)
    rows = np.arange(omega.size)
    return candidates[rows, best], values[rows, best]


def _polynomial_roots(coefficients: np.ndarray) -> np.ndarray:
    """Roots (m, n) of m polynomials given by rows of n + 1 coefficients, highest power
    first (leading ones nonzero): the eigenvalues of their companion matrices at once."""
    coefficients = np.asarray(coefficients, dtype=float)
    m, degree = coefficients.shape[0], coefficients.shape[1] - 1
    companion = np.zeros((m, degree, degree))
    companion[:, 0, :] = -coefficients[:, 1:] / coefficients[:, :1]
    companion[:, np.arange(1, degree), np.arange(degree - 1)] = 1.0
    return np.linalg.eigvals(companion)


def _polished(roots: np.ndarray, coefficients: np.ndarray) -> np.ndarray:
    """Real roots (NaN: none) refined by two Newton steps on their rows' polynomials."""
    powers = coefficients.shape[1] - 1
    derivative = coefficients[:, :-1] * np.arange(powers, 0, -1)
    for _ in range(2):
        value = sum(coefficients[:, k : k + 1] * roots ** (powers - k) for k in range(powers + 1))
        slope = sum(derivative[:, k : k + 1] * roots ** (powers - 1 - k) for k in range(powers))
        roots = np.where(slope != 0, roots - value / np.where(slope != 0, slope, 1.0), roots)
    return roots
