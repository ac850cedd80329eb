"""Performance metrics of a control law: peak reduction, force level, wear, actuator effort.

The measures of Coelho et al. (2014) section 5 for comparing laws: how far a law lowers the
resonance peak against a reference damper (the passive one with N = 0, the stuck one), and,
at one steady state, the friction force it needs, the wear it causes (friction work and
sliding distance per cycle) and what it asks of the actuator.

The two references are linear structures (N = 0: the damper transmits nothing; stuck: a
Jenkins contact is its spring kt), so their peaks are known exactly: ``linear_peak`` finds
the largest |H| of such a structure over a band to rounding, where a sweep's grid misses a
lightly damped peak (the placeholder rig's free peak, 1 % damped, is 0.02 omega_n wide; the
120-point grid of the Coelho study passes it 0.004 omega_n off, 0.7 dB low).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .._records import unit as _unit
from .._validate import dof_index
from ..errors import ParameterError
from ..models import GROUND, Coulomb


@dataclass(frozen=True)
class CycleMetrics:
    """Force level, wear and actuator effort of a steady state, per forcing period.

    Forces are summed over contacts for the friction force (the force on the structure)
    and taken as the largest over contacts for the normal force, as in a frequency sweep;
    work, sliding distance and actuator travel are summed over contacts.
    """

    friction_force_max: float = _unit("N", "largest |friction force| over the record")
    friction_force_rms: float = _unit("N", "RMS friction force over the record")
    friction_work: float = _unit("J", "friction dissipation per forcing period (wear)")
    sliding_distance: float = _unit("m", "slip distance per forcing period (wear)")
    normal_force_max: float = _unit("N", "largest normal force over the record")
    normal_force_rms: float = _unit("N", "RMS normal force over the record")
    actuator_travel: float = _unit(
        "N", "total variation of the normal force per forcing period (actuator effort)"
    )
    converged: bool = _unit(
        "", "the steady state is a periodic orbit (else a window of an irregular response)"
    )
    orbit_periods: int = _unit("1", "forcing periods the record spans")


def cycle_metrics(steady) -> CycleMetrics:
    """Force level, wear and actuator effort of a :class:`SteadyState` (its orbit, or the
    window of an irregular response), per forcing period."""
    orbit = getattr(steady, "orbit", None)
    periods = getattr(steady, "orbit_periods", None)
    if orbit is None or periods is None:
        raise ParameterError(f"cycle_metrics needs a SteadyState, got {type(steady).__name__}")
    friction = orbit.friction_force
    friction = friction if friction.ndim == 1 else friction.sum(axis=1)
    normal = orbit.normal_force
    normal_each = normal if normal.ndim == 2 else normal[:, None]
    # no contact at all (a bare structure): no normal force
    normal = normal_each.max(axis=1) if normal_each.shape[1] else np.zeros(len(normal_each))
    # the record's samples are uniform and its last one starts the next period: RMS over
    # the others (a periodic signal's mean square over whole periods)
    return CycleMetrics(
        friction_force_max=float(np.max(np.abs(friction))) if friction.size else 0.0,
        friction_force_rms=float(np.sqrt(np.mean(friction[:-1] ** 2))) if friction.size else 0.0,
        friction_work=float(np.sum(steady.energy_per_cycle)),
        sliding_distance=float(np.sum(orbit.statistics.sliding_distance)) / periods,
        normal_force_max=float(np.max(normal)) if normal.size else 0.0,
        normal_force_rms=float(np.sqrt(np.mean(normal[:-1] ** 2))) if normal.size else 0.0,
        actuator_travel=float(np.sum(np.abs(np.diff(normal_each, axis=0)))) / periods,
        converged=bool(steady.converged),
        orbit_periods=int(periods),
    )


def peak_reduction(sweep, reference, *, converged_only: bool = False) -> float:
    """How far ``sweep``'s resonance peak lies below ``reference``'s, in dB:
    20 log10(peak |H_reference| / max |H_sweep|), H the receptance of force sweeps or the
    transmissibility of base-motion sweeps.

    ``reference`` is a :class:`FrequencySweep` of the same excitation at identical
    frequencies (for direction="both" the up branch each holds; pass ``.down`` for the
    other), whose largest value is its peak; or the reference's peak itself, a number in
    the sweep's unit: for a linear reference (the free damper, the stuck one) its exact
    peak, ``linear_peak(...).magnitude``, which a grid misses when the peak is sharp.
    Frequencies where a point failed (NaN) are left out; with ``converged_only`` so are
    the points without a periodic orbit (by default those count with the values of their
    window, see ``steady_state(window_periods=...)``).
    """
    items = [("sweep", sweep)]
    if isinstance(reference, (int, float, np.floating, np.integer)) and not isinstance(
        reference, bool
    ):
        if not (math.isfinite(reference) and reference > 0.0):
            raise ParameterError(f"a reference peak must be a finite number > 0, got {reference!r}")
        reference_peak = float(reference)
    else:
        items.append(("reference", reference))
        reference_peak = None
    for name, item in items:
        if not hasattr(item, "frequency_response") or not hasattr(item, "omega"):
            raise ParameterError(
                f"{name} must be a FrequencySweep"
                + (" or a peak value (a number)" if name == "reference" else "")
                + f", got {type(item).__name__}"
            )
    if reference_peak is None:
        if sweep.excitation != reference.excitation:
            raise ParameterError(
                f"peak_reduction compares sweeps of one excitation; sweep is a "
                f"{sweep.excitation} sweep ({sweep.frequency_response_name}), reference a "
                f"{reference.excitation} sweep ({reference.frequency_response_name})"
            )
        if sweep.omega.shape != reference.omega.shape or not np.array_equal(
            sweep.omega, reference.omega
        ):
            raise ParameterError("peak_reduction needs two sweeps over the same frequencies")
    peaks = []
    for name, item in items:
        magnitude = np.abs(item.frequency_response)
        usable = np.isfinite(magnitude) & (item.converged if converged_only else True)
        if not usable.any() or not np.max(magnitude[usable]) > 0.0:
            raise ParameterError(f"{name} has no usable point (all failed or not converged)")
        peaks.append(float(np.max(magnitude[usable])))
    if reference_peak is not None:
        peaks.append(reference_peak)
    return 20.0 * math.log10(peaks[1] / peaks[0])


@dataclass(frozen=True)
class LinearPeak:
    """The largest |receptance| (|transmissibility|) of a linear structure over a band
    (``linear_peak``)."""

    omega: float = _unit("rad/s", "forcing frequency of the peak")
    frequency_response: complex = _unit(
        "m/N or 1", "receptance X / F (transmissibility X / Y) there, complex first harmonic"
    )
    excitation: str = _unit("", '"force" (receptance) or "base" (transmissibility)')
    band: tuple = _unit("rad/s", "the band searched (low, high)")

    @property
    def magnitude(self) -> float:
        """|frequency_response| at the peak, m/N (1 for a base-motion one)."""
        return abs(self.frequency_response)


#: frequencies of linear_peak's coarse look over the band (natural frequencies added)
PEAK_GRID = 2001
EXCITATIONS = ("force", "base")
#: structures up to this many dofs are surveyed by direct solves, larger ones through
#: their modes (linear_peak); then the MODAL_CANDIDATES largest peaks are solved directly,
#: and searched directly where the two values differ by more than MODAL_AGREEMENT
DIRECT_DOFS = 12
MODAL_CANDIDATES = 4
MODAL_AGREEMENT = 1e-9
#: dynamic stiffness matrices solved at once (memory: 16 n^2 bytes each)
SOLVE_BYTES = 2**27


def linear_response(
    plant, contacts=(), omegas=(), *, excitation="force", dof: int = 0, excitation_dof: int = 0
):
    """The linear structure's frequency response at each of ``omegas`` (rad/s), complex:
    the plant with ``contacts`` stuck, H = (K_stuck - omega^2 M + i omega C)^-1.

    ``excitation="force"``: the receptance X[dof] / F[excitation_dof], m/N.
    ``"base"``: the transmissibility X[dof] / Y of the absolute displacement over a
    harmonic support motion Y (as ``frequency_sweep(..., base_amplitude=Y)``): the plant's
    springs and dashpots pull with (K + i omega C) r Y (r its ground influence), a stuck
    contact to the support on dof i with kt r_i Y.

    A stuck Jenkins contact is its spring kt between its dofs (or to the support); pass no
    contacts for the free structure (N = 0: the slider transmits nothing). A stuck Coulomb
    contact is a rigid constraint, which this does not model (refused).
    """
    structure = _Linear(plant, contacts, excitation, dof, excitation_dof)
    omegas = np.asarray(omegas, dtype=float)
    if omegas.ndim > 1 or not np.all(np.isfinite(omegas)) or np.any(omegas < 0.0):
        raise ParameterError("omegas must be finite frequencies >= 0 rad/s (a 1-D array)")
    return structure.response(np.atleast_1d(omegas))[() if omegas.ndim else 0]


def linear_peak(
    plant, contacts=(), *, excitation="force", dof: int = 0, excitation_dof: int = 0, band=None
) -> LinearPeak:
    """The resonance peak of the linear structure (as ``linear_response``): the largest
    |receptance| (|transmissibility| for ``excitation="base"``) over ``band`` (low, high)
    rad/s, to rounding (its frequency to about 1e-8 relative: the top is flat).

    ``band`` defaults to 0 to twice the structure's highest natural frequency; pass a
    sweep's first and last frequencies to compare with it (``peak_reduction`` takes the
    magnitude as its reference). Found by looking at PEAK_GRID frequencies and the natural
    frequencies, then maximising between the neighbours of each local maximum (scipy's
    bounded Brent search); the band's ends count. An undamped mode in the band has no
    finite peak (refused).
    """
    structure = _Linear(plant, contacts, excitation, dof, excitation_dof)
    natural = np.sqrt(np.maximum(_eigenvalues(structure.stiffness, structure.mass), 0.0))
    if band is None:
        band = (0.0, 2.0 * float(natural.max()))
    try:
        low, high = (float(b) for b in band)
    except (TypeError, ValueError):
        raise ParameterError(f"band must be (low, high) in rad/s, got {band!r}") from None
    if not (np.isfinite(low) and np.isfinite(high) and 0.0 <= low < high):
        raise ParameterError(f"band must be (low, high) rad/s with 0 <= low < high, got {band!r}")
    grid = np.unique(
        np.concatenate(
            (np.linspace(low, high, PEAK_GRID), natural[(natural > low) & (natural < high)])
        )
    )

    # where the structure is small every value is a direct solve; a larger one is surveyed
    # and its peaks located through its modes (a 300-dof chain: 42 s and 3 GB of
    # dynamic stiffnesses directly), each candidate's value then solved directly
    modal = structure.modal() if structure.mass.shape[0] > DIRECT_DOFS else None
    survey = structure.response if modal is None else modal

    def magnitude(omega, evaluate=survey):
        return np.abs(evaluate(np.atleast_1d(omega)))

    values = magnitude(grid)
    if not np.all(np.isfinite(values)):
        raise ParameterError(
            "the structure has no finite peak in the band (an undamped mode, or a rigid-body "
            "mode at omega = 0): give it damping, or a band that leaves the mode out"
        )
    candidates = [(float(values.max()), float(grid[np.argmax(values)]))]
    for i in range(1, grid.size - 1):
        if values[i] >= values[i - 1] and values[i] >= values[i + 1]:
            found = minimize_scalar(
                lambda w: -magnitude(w)[0],
                bounds=(grid[i - 1], grid[i + 1]),
                method="bounded",
                options={"xatol": 1e-12 * grid[i + 1]},
            )
            candidates.append((-float(found.fun), float(found.x)))
    candidates.sort(reverse=True)
    best, best_omega = candidates[0]
    if modal is not None:
        # the leading candidates' values solved directly (the modal sum rounds by the
        # eigenvectors' condition); where the two differ, the peak is searched directly
        solved = []
        for value, omega in candidates[:MODAL_CANDIDATES]:
            direct = magnitude(omega, structure.response)[0]
            if abs(direct - value) > MODAL_AGREEMENT * direct:
                i = int(np.clip(np.searchsorted(grid, omega), 1, grid.size - 1))
                found = minimize_scalar(
                    lambda w: -magnitude(w, structure.response)[0],
                    bounds=(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]),
                    method="bounded",
                    options={"xatol": 1e-12 * grid[min(i + 1, grid.size - 1)]},
                )
                direct, omega = -float(found.fun), float(found.x)
            solved.append((direct, omega))
        best, best_omega = max(solved)
    response = structure.response(np.array([best_omega]))[0]
    return LinearPeak(
        omega=best_omega,
        frequency_response=complex(response),
        excitation=structure.excitation,
        band=(low, high),
    )


class _Linear:
    """The plant with stuck contacts as a linear structure (M, C, K), validated, and its
    response to a force on one dof or to a support motion."""

    def __init__(self, plant, contacts, excitation, dof, excitation_dof):
        if excitation not in EXCITATIONS:
            raise ParameterError(f"excitation must be one of {EXCITATIONS}, got {excitation!r}")
        self.excitation = excitation
        try:
            self.mass = np.atleast_2d(np.asarray(plant.mass_matrix(), dtype=float))
            self.damping = np.atleast_2d(np.asarray(plant.damping_matrix(), dtype=float))
            plant_stiffness = np.atleast_2d(np.asarray(plant.stiffness_matrix(), dtype=float))
            influence = np.asarray(plant.ground_influence, dtype=float)
        except AttributeError:
            raise ParameterError(
                f"plant must be an Oscillator, Chain or Structure, got {type(plant).__name__}"
            ) from None
        n = self.mass.shape[0]
        self.dof = _dof(dof, "dof", n)
        self.excitation_dof = _dof(excitation_dof, "excitation_dof", n)
        self.stiffness = plant_stiffness.copy()
        # the support's pull per unit support motion: K r (+ i omega C r), and kt r_i of
        # each stuck contact to the support
        self.support_stiffness = plant_stiffness @ influence
        self.support_damping = self.damping @ influence
        contacts = list(contacts) if isinstance(contacts, (list, tuple)) else [contacts]
        for index, contact in enumerate(contacts):
            if isinstance(contact, Coulomb):
                raise ParameterError(
                    f"contacts[{index}] is a Coulomb contact: stuck, it is a rigid constraint, "
                    "which the linear structure here does not model (a Jenkins contact is its "
                    "spring kt)"
                )
            kt = getattr(contact, "tangential_stiffness", None)
            if kt is None:
                raise ParameterError(
                    f"contacts[{index}] must be a Jenkins contact, got {type(contact).__name__}"
                )
            row = np.zeros(n)
            for name, value, sign in (
                ("dof", contact.dof, 1.0),
                ("other_dof", contact.other_dof, -1.0),
            ):
                if value is None or value == GROUND:  # the support
                    continue
                if value >= n:
                    raise ParameterError(
                        f"contacts[{index}].{name} is {value}; the plant has {n} dof(s)"
                    )
                row[value] = sign
            self.stiffness += kt * np.outer(row, row)
            if contact.other_dof is None or contact.other_dof == GROUND:
                self.support_stiffness[contact.dof] += kt * influence[contact.dof]

    def response(self, omegas) -> np.ndarray:
        """X[dof] per unit force (m/N) or support motion (1) at each omega; inf where the
        dynamic stiffness is singular (an undamped mode)."""
        n = self.mass.shape[0]
        chunk = max(1, SOLVE_BYTES // (16 * n * n))
        if omegas.size > chunk:
            return np.concatenate(
                [self.response(omegas[i : i + chunk]) for i in range(0, omegas.size, chunk)]
            )
        w = omegas[:, None, None]
        dynamic = self.stiffness[None] - w**2 * self.mass[None] + 1j * w * self.damping[None]
        load = np.zeros((omegas.size, self.mass.shape[0], 1), dtype=complex)
        if self.excitation == "force":
            load[:, self.excitation_dof, 0] = 1.0
        else:
            load[:, :, 0] = (
                self.support_stiffness[None] + 1j * omegas[:, None] * (self.support_damping[None])
            )
        try:
            return np.linalg.solve(dynamic, load)[:, self.dof, 0]
        except np.linalg.LinAlgError:  # a singular point: inf there
            out = np.empty(omegas.size, dtype=complex)
            for i in range(omegas.size):
                try:
                    out[i] = np.linalg.solve(dynamic[i], load[i])[self.dof, 0]
                except np.linalg.LinAlgError:
                    out[i] = complex(np.inf, 0.0)
            return out

    def modal(self):
        """An evaluator of response(omegas) through the first-order modes: H(omega) =
        sum_k (c v_k)(w_k b(omega)) / (i omega - lambda_k), O(n) a frequency; None where
        the modes are defective (a rigid-body pair) or ill-conditioned."""
        n = self.mass.shape[0]
        inverse_mass = np.linalg.inv(self.mass)
        system = np.zeros((2 * n, 2 * n))
        system[:n, n:] = np.eye(n)
        system[n:, :n] = -inverse_mass @ self.stiffness
        system[n:, n:] = -inverse_mass @ self.damping
        try:
            eigenvalues, vectors = np.linalg.eig(system)
            if np.linalg.cond(vectors) > 1e10:
                return None
            left = np.linalg.inv(vectors)
        except np.linalg.LinAlgError:
            return None
        output = vectors[self.dof, :]
        if self.excitation == "force":
            constant = left[:, n:] @ inverse_mass[:, self.excitation_dof]
            rate = np.zeros_like(constant)
        else:
            constant = left[:, n:] @ (inverse_mass @ self.support_stiffness)
            rate = left[:, n:] @ (inverse_mass @ self.support_damping)

        def evaluate(omegas):
            s = 1j * omegas[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                terms = output[None] * (constant[None] + s * rate[None]) / (s - eigenvalues[None])
            value = terms.sum(axis=1)
            return np.where(np.isfinite(value), value, complex(np.inf, 0.0))

        return evaluate


def _dof(value, name: str, n: int) -> int:
    value = dof_index(name, value)
    if value >= n:
        raise ParameterError(f"{name} must be < {n} (the plant's dofs), got {value}")
    return value


def _eigenvalues(stiffness, mass) -> np.ndarray:
    from scipy.linalg import eigh

    return eigh(stiffness, mass, eigvals_only=True)
