"""Parameter fits from measured records (free decay, friction line).

Every fit returns a record with the estimates, their standard errors, the residuals, a
fit-quality figure and ``.plot()``. Standard errors come from the Jacobian of the
least-squares problem at the optimum: cov = s^2 (J^T J)^-1 with s^2 the residual variance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .._records import SavesJson, unit
from .._validate import array_1d, positive
from ..errors import ParameterError


def _pair(name_x: str, x, name_y: str, y) -> tuple[np.ndarray, np.ndarray]:
    x = array_1d(name_x, x)
    y = array_1d(name_y, y)
    if x.size != y.size:
        raise ParameterError(
            f"{name_x} and {name_y} must have the same length, got {x.size} and {y.size}"
        )
    return x, y


#: a direction of the column-scaled Jacobian whose singular value is below this share of
#: the largest is not determined by the data: the parameters along it get an infinite
#: standard error (a pseudo-inverse would give them none at all)
UNDETERMINED = 1e-6


def _standard_errors(jacobian: np.ndarray, residuals: np.ndarray) -> np.ndarray:
    """Standard errors of least-squares estimates: sqrt(diag((J'J)^-1) s^2), s^2 the
    residual variance; 0 for a parameter held fixed (a zero column), inf for one the data
    do not determine (along a near-null direction of J)."""
    jacobian = np.asarray(jacobian, dtype=float)
    dof = max(residuals.size - jacobian.shape[1], 1)
    variance = float(residuals @ residuals) / dof
    norms = np.linalg.norm(jacobian, axis=0)
    errors = np.zeros(jacobian.shape[1])
    free = norms > 0.0
    if not free.any():
        return errors
    try:
        _, singular, rows = np.linalg.svd(jacobian[:, free] / norms[free], full_matrices=False)
    except np.linalg.LinAlgError:
        return np.full(jacobian.shape[1], np.nan)
    determined = singular > UNDETERMINED * singular[0]
    covariance = (rows[determined].T / singular[determined] ** 2) @ rows[determined]
    spread = np.sqrt(np.clip(np.diag(covariance) * variance, 0.0, None)) / norms[free]
    if not determined.all():
        spread[np.any(np.abs(rows[~determined]) > 1e-3, axis=0)] = np.inf
    errors[free] = spread
    return errors


# --- free decay --------------------------------------------------------------------------------
def coulomb_viscous_decay(
    time: np.ndarray,
    start: float,
    amplitude: float,
    natural_frequency: float,
    damping_ratio: float,
    coulomb_displacement: float,
    offset: float = 0.0,
) -> np.ndarray:
    """Closed-form free decay of a viscous oscillator with Coulomb friction, from rest.

    x'' + 2 zeta w x' + w^2 (x - offset) = -w^2 a sgn(x'), released at rest at ``start`` (s)
    from ``offset + amplitude``; a = Coulomb force / stiffness (m) with equal static and
    kinetic friction. Each half cycle is a damped oscillation about offset +- a; the motion
    stops at the first rest point with |x - offset| <= a. Before ``start`` returns the
    release position. From critical damping (zeta >= 1) on there is no half cycle: the
    motion creeps towards offset +- a without reversing.
    """
    time = np.asarray(time, dtype=float)
    zeta = float(damping_ratio)
    if not zeta >= 0.0 or not math.isfinite(zeta):
        raise ParameterError(f"damping_ratio must be finite and >= 0, got {damping_ratio!r}")
    omega = float(natural_frequency)
    a = abs(float(coulomb_displacement))
    if zeta >= 1.0 - CRITICAL_BAND:
        return offset + _creep(time, start, float(amplitude), omega, zeta, a)
    damped = omega * math.sqrt(1.0 - zeta * zeta)
    half = math.pi / damped
    decay = math.exp(-zeta * omega * half)
    ratio = zeta / math.sqrt(1.0 - zeta * zeta)
    tau = np.maximum(time - start, 0.0)
    result = np.empty_like(tau)
    index = np.floor(tau / half).astype(np.int64)
    # rest positions x_k (relative to offset) at the start of each half cycle
    count = int(index.max()) + 1 if index.size else 1
    rests = np.empty(count)
    position = float(amplitude)
    stopped_at = count
    for k in range(count):
        rests[k] = position
        if abs(position) <= a:
            stopped_at = k
            rests[k:] = position
            break
        centre = math.copysign(a, position)
        position = centre - (position - centre) * decay
    k = np.minimum(index, count - 1)
    local = tau - k * half
    start_position = rests[k]
    centre = np.where(np.abs(start_position) <= a, start_position, np.copysign(a, start_position))
    envelope = np.exp(-zeta * omega * local) * (
        np.cos(damped * local) + ratio * np.sin(damped * local)
    )
    result = centre + (start_position - centre) * envelope
    result = np.where(k >= stopped_at, rests[np.minimum(stopped_at, count - 1)], result)
    return offset + result


#: within this of zeta = 1 the decay is taken as critically damped, (1 + w t) exp(-w t)
#: (the underdamped and overdamped forms divide by sqrt(|1 - zeta^2|) there)
CRITICAL_BAND = 1e-10

#: the free-decay fit's upper bound on the damping ratio (a fit that ends there is refused)
LARGEST_DAMPING_RATIO = 20.0


def _creep(time, start, amplitude, omega, zeta, a) -> np.ndarray:
    """coulomb_viscous_decay relative to the offset for zeta >= 1 (see there)."""
    tau = np.maximum(np.asarray(time, dtype=float) - start, 0.0)
    if abs(amplitude) <= a:
        return np.full_like(tau, amplitude)
    centre = math.copysign(a, amplitude)
    if abs(zeta - 1.0) <= CRITICAL_BAND:
        shape = (1.0 + omega * tau) * np.exp(-omega * tau)
    else:
        root = math.sqrt(zeta * zeta - 1.0)
        # e^(-zeta w t) (cosh + zeta / root sinh)(root w t), as two decaying exponentials
        shape = 0.5 * (1.0 + zeta / root) * np.exp(-(zeta - root) * omega * tau) + 0.5 * (
            1.0 - zeta / root
        ) * np.exp(-(zeta + root) * omega * tau)
    return centre + (amplitude - centre) * shape


@dataclass(frozen=True)
class FreeDecayFit(SavesJson):
    """Damping identified from a free decay released at rest."""

    damping_ratio: float = unit("", "from the combined viscous + Coulomb fit")
    natural_frequency: float = unit("rad/s", "undamped natural frequency")
    coulomb_displacement: float = unit("m", "Coulomb force / stiffness (rad for a joint)")
    amplitude: float = unit("m", "release displacement from the offset")
    offset: float = unit("m", "equilibrium position")
    start: float = unit("s", "release time")
    standard_errors: dict = unit("", "standard error of each estimate, same units")
    decrement_damping_ratio: float = unit("", "from the logarithmic decrement of the peaks")
    decrement_peaks: int = unit("", "peaks the decrement used")
    damping: float | None = unit("N s/m", "2 zeta m w_n, given the mass (N m s/rad for a joint)")
    coulomb_force: float | None = unit("N", "k a, given the mass (N m for a joint)")
    rms_residual: float = unit("m", "root-mean-square residual of the fit")
    time: np.ndarray = unit("s", "the fitted record")
    displacement: np.ndarray = unit("m", "the fitted record")
    fitted: np.ndarray = unit("m", "the model at the estimates")

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted displacement, m."""
        return self.displacement - self.fitted

    def plot(self, ax=None):
        """Measured and fitted decay; returns the matplotlib figure."""
        from ..plotting import plot_free_decay

        return plot_free_decay(self, ax=ax)


def _lobe_peaks(values: np.ndarray, band: float) -> np.ndarray:
    """Index of the largest |value| in each lobe (half cycle) of an oscillation about zero.

    A new lobe starts when the signal crosses the opposite side of a +-``band`` hysteresis
    band, so measurement noise does not create spurious peaks. The first lobe starts at
    index 0 and is not reported (it is the release).
    """
    peaks = []
    side = 1.0 if values[0] >= 0.0 else -1.0
    best, best_value, in_first = 0, abs(values[0]), True
    for index in range(1, values.size):
        value = values[index]
        if side * value < -band:
            if not in_first:
                peaks.append(best)
            in_first = False
            side = -side
            best, best_value = index, abs(value)
        elif side * value > best_value:
            best, best_value = index, side * value
    if not in_first and best_value > band:
        peaks.append(best)
    return np.array(peaks, dtype=np.int64)


def free_decay(
    time,
    displacement,
    *,
    mass: float | None = None,
    peak_floor: float | None = None,
    natural_frequency: float | None = None,
    coulomb: bool = True,
) -> FreeDecayFit:
    """Identify damping ratio, natural frequency and Coulomb friction from a free decay.

    The record must contain the release (the first extremum is taken as the release at
    rest; samples before it are ignored). Two estimates:

    * ``damping_ratio``: least-squares fit of the closed-form viscous + Coulomb decay
      (:func:`coulomb_viscous_decay`) over the whole record, so a decay that stops early on
      Coulomb friction (as in the VPDA paper after 0.8 s) does not bias the viscous part;
    * ``decrement_damping_ratio``: the classic logarithmic decrement, a straight line through
      ln|peak| against half cycles, using the peaks larger than ``peak_floor`` (default 10 %
      of the first).

    Damping ratios from 0 up to 20 are fitted (from 1 on the motion creeps without
    reversing, and ``natural_frequency`` must be given). Refused, rather than reported:
    a record shorter than one period after the release, a fit that ends on a bound of its
    frequency or damping ratio, and a Coulomb term the record does not separate from the
    offset (a motion that never reverses shows only their sum: pass ``coulomb=False``).
    Standard errors are infinite for what the data do not determine.

    Parameters
    ----------
    time, displacement : arrays
        The record, s and m (or rad).
    mass : float, optional
        Mass (inertia), kg (kg m^2): then ``damping`` and ``coulomb_force`` are given too.
    peak_floor : float, optional
        Smallest peak (m) used by the decrement.
    natural_frequency : float, optional
        A first guess of the natural frequency, rad/s; needed when the record has no
        turning point after the release (heavily damped responses).
    coulomb : bool
        Fit the Coulomb term (default); ``False`` fits a purely viscous decay (the reference
        model of a damping controller, for example).
    """
    time, displacement = _pair("time", time, "displacement", displacement)
    if time.size < 8:
        raise ParameterError(f"a free decay needs at least 8 samples, got {time.size}")
    if np.any(np.diff(time) <= 0.0):
        raise ParameterError("time must be strictly increasing")
    offset_guess = float(np.median(displacement[-max(time.size // 10, 1) :]))
    relative = displacement - offset_guess
    release = int(np.argmax(np.abs(relative[: max(time.size // 2, 2)])))
    time_fit = time[release:]
    record = displacement[release:]
    relative = record - offset_guess
    # second differences of a smooth, well-sampled record are noise: std(d2) = sqrt(6) sigma
    noise = float(np.std(np.diff(record, 2))) / math.sqrt(6.0)
    band = max(0.005 * abs(float(relative[0])), 4.0 * noise)
    largest_after = float(np.max(np.abs(relative[1:]))) if relative.size > 1 else 0.0
    if largest_after > 1.05 * abs(float(relative[0])) + band:
        raise ParameterError(
            f"the response grows after the release (taken as the largest |x| in the "
            f"record's first half, at t = {float(time_fit[0]):g} s): later it reaches "
            f"{largest_after / max(abs(float(relative[0])), 1e-300):.3g} times that; a free "
            "decay must decay: start the record shortly before the release, and check that "
            "the structure is neither driven nor unstable"
        )
    extrema = _lobe_peaks(relative, band)
    if extrema.size < 1 and natural_frequency is None:
        raise ParameterError(
            "the record shows no oscillation after the release (no turning point); pass "
            "natural_frequency= (rad/s) as a first guess for a heavily damped record"
        )
    if natural_frequency is not None:
        omega_guess = positive("natural_frequency", natural_frequency)
    else:
        half_period = float(time_fit[extrema[0]] - time_fit[0])
        if extrema.size >= 2:
            half_period = float(time_fit[extrema[-1]] - time_fit[0]) / extrema.size
        omega_guess = math.pi / max(half_period, 1e-12)
    amplitude_guess = float(relative[0])
    # rest points obey |x_(k+1)| = d |x_k| - a (1 + d): a line through successive peaks
    peaks_guess = np.abs(np.concatenate([[relative[0]], relative[extrema]]))
    peaks_guess = peaks_guess[peaks_guess > 0.05 * peaks_guess[0]]
    if peaks_guess.size >= 3:
        d, c = np.polyfit(peaks_guess[:-1], peaks_guess[1:], 1)
        d = min(max(d, 1e-3), 0.999)
        coulomb_start = min(max(-c / (1.0 + d), 0.0), 0.5 * peaks_guess[0]) / peaks_guess[0]
    else:
        d = peaks_guess[-1] / peaks_guess[0] if peaks_guess.size > 1 else 0.05
        d = min(max(d, 1e-3), 0.999)
        coulomb_start = 0.0
    log_d = -math.log(d)
    zeta_guess = min(log_d / math.sqrt(math.pi**2 + log_d**2), 0.9)
    scale = max(abs(amplitude_guess), 1e-300)

    def model(p):
        return coulomb_viscous_decay(
            time_fit, p[0], p[1] * scale, p[2], p[3], p[4] * scale, p[5] * scale
        )

    def residual(p):
        return (model(p) - record) / scale

    dt = float(np.median(np.diff(time_fit)))
    start = float(time_fit[0])
    initial = np.array(
        [start, amplitude_guess / scale, omega_guess, zeta_guess, 0.0, offset_guess / scale]
    )
    # noise moves the largest sample off the release: let the release lie up to a tenth of
    # a half period earlier
    earliest = max(float(time[0]), start - 0.1 * math.pi / omega_guess)
    lower = [earliest - 2 * dt, -np.inf, 0.2 * omega_guess, 0.0, 0.0, -np.inf]
    upper = [start + 2 * dt, np.inf, 5.0 * omega_guess, LARGEST_DAMPING_RATIO, 1.0, np.inf]
    # the stop makes the cost rough in the Coulomb term: profile over it on a grid, then
    # polish all parameters from the best grid point
    free = [0, 1, 2, 3, 5]

    def fixed_coulomb(q, coulomb):
        full = np.insert(q, 4, coulomb)
        return residual(full)

    candidates = np.unique(np.concatenate([np.linspace(0.0, 0.15, 31), [coulomb_start]]))
    if not coulomb:
        candidates = np.zeros(1)
    profile = []
    for coulomb in candidates:
        trial = scipy.optimize.least_squares(
            fixed_coulomb,
            initial[free],
            args=(coulomb,),
            bounds=([lower[i] for i in free], [upper[i] for i in free]),
            x_scale="jac",
            max_nfev=60,
        )
        profile.append((trial.cost, coulomb, trial.x))
    _, coulomb_best, reduced = min(profile, key=lambda item: item[0])
    if coulomb:
        best = scipy.optimize.least_squares(
            residual, np.insert(reduced, 4, coulomb_best), bounds=(lower, upper), x_scale="jac"
        )
    else:
        best = scipy.optimize.least_squares(
            fixed_coulomb,
            reduced,
            args=(0.0,),
            bounds=([lower[i] for i in free], [upper[i] for i in free]),
            x_scale="jac",
        )
        best.x = np.insert(best.x, 4, 0.0)
        best.jac = np.insert(best.jac, 4, 0.0, axis=1)
    p = best.x
    span = float(time_fit[-1] - time_fit[0])
    if span < 2.0 * math.pi / float(p[2]):
        raise ParameterError(
            f"the record after the release spans {span:.4g} s, less than one period of the "
            f"fitted oscillation ({2.0 * math.pi / float(p[2]):.4g} s): its damping and "
            "frequency are not determined; record at least a few periods after the release"
        )
    for index, name in ((2, "natural_frequency"), (3, "damping_ratio")):
        if best.active_mask[index] != 0 and (index != 3 or p[3] > 0.0):
            side = "upper" if best.active_mask[index] > 0 else "lower"
            raise ParameterError(
                f"the free-decay fit ended on the {side} bound of its {name} ({p[index]:.4g}; "
                f"natural frequency searched within 0.2-5 times {omega_guess:.4g} rad/s, "
                f"damping ratio up to {LARGEST_DAMPING_RATIO:g}): the record is not a free "
                "decay this model describes; check natural_frequency= and the record"
            )
    errors = _standard_errors(best.jac, best.fun)
    if coulomb and not np.isfinite(errors[4]):
        raise ParameterError(
            "the record does not separate the Coulomb term from the offset (the motion "
            "never reverses after the release: it creeps towards offset +- a, and only their "
            "sum shows); pass coulomb=False (a Coulomb force then shows in the offset), or "
            "record a response that reverses"
        )
    fitted = model(p)
    # logarithmic decrement
    floor = 0.1 * abs(amplitude_guess) if peak_floor is None else positive("peak_floor", peak_floor)
    peaks = np.concatenate([[0], extrema])
    values = np.abs(record[peaks] - p[5] * scale)
    below = np.flatnonzero(values <= floor)
    keep = np.arange(below[0] if below.size else values.size)
    if keep.size >= 2:
        slope = np.polyfit(keep.astype(float), np.log(values[keep]), 1)[0]
        delta = -2.0 * slope
        decrement_zeta = delta / math.sqrt(4.0 * math.pi**2 + delta**2)
    else:
        decrement_zeta = math.nan
    zeta, omega = float(p[3]), float(p[2])
    damping = coulomb_force = None
    if mass is not None:
        mass = positive("mass", mass)
        damping = 2.0 * zeta * mass * omega
        coulomb_force = mass * omega**2 * float(p[4]) * scale
    names = (
        "start",
        "amplitude",
        "natural_frequency",
        "damping_ratio",
        "coulomb_displacement",
        "offset",
    )
    units_scale = (1.0, scale, 1.0, 1.0, scale, scale)
    return FreeDecayFit(
        damping_ratio=zeta,
        natural_frequency=omega,
        coulomb_displacement=float(p[4]) * scale,
        amplitude=float(p[1]) * scale,
        offset=float(p[5]) * scale,
        start=float(p[0]),
        standard_errors={
            n: float(e * s) for n, e, s in zip(names, errors, units_scale, strict=True)
        },
        decrement_damping_ratio=float(decrement_zeta),
        decrement_peaks=int(keep.size),
        damping=damping,
        coulomb_force=coulomb_force,
        rms_residual=float(np.sqrt(np.mean((fitted - record) ** 2))),
        time=time_fit,
        displacement=record,
        fitted=fitted,
    )


# --- friction line -------------------------------------------------------------------------
@dataclass(frozen=True)
class FrictionLineFit(SavesJson):
    """Friction coefficient from friction force (torque) against normal force."""

    coefficient: float = unit("", "slope: friction per unit normal force (m for a torque)")
    intercept: float = unit("N", "friction at zero normal force (0 unless fitted)")
    coefficient_error: float = unit("", "standard error of the coefficient")
    intercept_error: float = unit("N", "standard error of the intercept (0 unless fitted)")
    r_squared: float = unit("", "coefficient of determination")
    normal_force: np.ndarray = unit("N", "the data")
    friction: np.ndarray = unit("N", "the data")

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted friction."""
        return self.friction - (self.coefficient * self.normal_force + self.intercept)

    def plot(self, ax=None):
        """Data and fitted line; returns the matplotlib figure."""
        from ..plotting import plot_friction_line

        return plot_friction_line(self, ax=ax)


def friction_line(normal_force, friction, *, intercept: bool = False) -> FrictionLineFit:
    """Least-squares friction line friction = coefficient * normal_force (+ intercept).

    ``friction`` is the friction magnitude (use |force| or the slip level of each test).
    Through the origin by default (Coulomb's law); ``intercept=True`` also fits an offset
    (for example a bearing friction present at every normal force).
    """
    normal, values = _pair("normal_force", normal_force, "friction", friction)
    for name, array in (("normal_force", normal), ("friction", values)):
        negative = np.flatnonzero(array < 0.0)
        if negative.size:
            raise ParameterError(
                f"{name}[{negative[0]}] is {float(array[negative[0]])}: {name} must be a "
                "magnitude >= 0 (N; pass |force| of each test)"
            )
    needed = 2 if intercept else 1
    if normal.size < needed + 1:
        raise ParameterError(
            f"a friction line needs at least {needed + 1} points, got {normal.size}"
        )
    columns = [normal] + ([np.ones_like(normal)] if intercept else [])
    design = np.column_stack(columns)
    if np.linalg.matrix_rank(design) < design.shape[1]:
        raise ParameterError("normal_force must take at least two different values")
    solution, *_ = np.linalg.lstsq(design, values, rcond=None)
    residuals = values - design @ solution
    errors = _standard_errors(design, residuals)
    total = values - (values.mean() if intercept else 0.0)
    r_squared = 1.0 - float(residuals @ residuals) / max(float(total @ total), 1e-300)
    return FrictionLineFit(
        coefficient=float(solution[0]),
        intercept=float(solution[1]) if intercept else 0.0,
        coefficient_error=float(errors[0]),
        intercept_error=float(errors[1]) if intercept else 0.0,
        r_squared=r_squared,
        normal_force=normal,
        friction=values,
    )


# --- Jenkins loop ---------------------------------------------------------------------------
def jenkins_response(
    displacement: np.ndarray, slip_force: float, tangential_stiffness: float, start: float
) -> np.ndarray:
    """Force of a Jenkins element (spring kt in series with a slider at +-Fs) driven through
    ``displacement`` (m), starting at force ``start`` (N): the elastic-perfectly-plastic
    play operator, exact for any displacement history."""
    force = np.empty_like(displacement)
    current = min(max(float(start), -slip_force), slip_force)
    force[0] = current
    increments = np.diff(displacement) * tangential_stiffness
    for index, step in enumerate(increments, start=1):
        current = min(max(current + step, -slip_force), slip_force)
        force[index] = current
    return force


@dataclass(frozen=True)
class JenkinsLoopFit(SavesJson):
    """Slip force and tangential stiffness from a measured force-displacement loop."""

    slip_force: float = unit("N", "mu N")
    tangential_stiffness: float = unit("N/m", "kt")
    friction_coefficient: float | None = unit("", "slip_force / normal_force, if N was given")
    standard_errors: dict = unit("", "standard error of each estimate, same units")
    rms_residual: float = unit("N", "root-mean-square force residual")
    displacement: np.ndarray = unit("m", "the data")
    force: np.ndarray = unit("N", "the data")
    fitted: np.ndarray = unit("N", "the model at the estimates")

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted force, N."""
        return self.force - self.fitted

    def plot(self, ax=None):
        """Measured and fitted loop; returns the matplotlib figure."""
        from ..plotting import plot_jenkins_loop

        return plot_jenkins_loop(self, ax=ax)


def jenkins_loop(displacement, force, normal_force: float | None = None) -> JenkinsLoopFit:
    """Identify a Jenkins element (Coelho et al. Fig. 1) from a measured loop.

    The model is the exact play operator driven by the measured displacement, so every
    stick-slip transition is where the physics puts it; the fit uses a robust (soft L1)
    loss, so noise and outliers near the transitions do not pull the estimates. Give
    ``normal_force`` (N) to get the friction coefficient too.

    Noise on the displacement biases kt low where the stuck segments are short (the
    displacement is the regressor: errors in variables): a loop of amplitude 1 mm whose
    stick spans 2 mu N / kt = 8 um read kt 26 % low with 1 um of displacement noise (0.1 %
    of the amplitude) and 1 mN of force noise (0.5 % of the slip force), the slip force
    0.2 % off. A loop that never slips is refused (its
    slip force is bounded from below only).
    """
    x, f = _pair("displacement", displacement, "force", force)
    if x.size < 10:
        raise ParameterError(f"a loop needs at least 10 samples, got {x.size}")
    span = float(np.ptp(x))
    if span <= 0.0:
        raise ParameterError("displacement does not move: no loop to fit")
    slip_guess = 0.5 * float(np.percentile(f, 98) - np.percentile(f, 2))
    if slip_guess <= 0.0:
        raise ParameterError("force does not change: no loop to fit")
    # stiffness guess: force change over displacement change just after the reversals
    stiffness_guess = 4.0 * slip_guess / span
    scale_f, scale_k = slip_guess, stiffness_guess
    noise = float(np.std(np.diff(f, 2))) / math.sqrt(6.0)

    def residual(p):
        model = jenkins_response(x, p[0] * scale_f, p[1] * scale_k, f[0])
        return (model - f) / scale_f

    best = None
    for factor in (1.0, 3.0, 10.0, 0.5):
        solution = scipy.optimize.least_squares(
            residual,
            [1.0, factor],
            bounds=([1e-6, 1e-6], [np.inf, np.inf]),
            loss="soft_l1",
            f_scale=max(3.0 * noise / scale_f, 1e-6),
        )
        if best is None or solution.cost < best.cost:
            best = solution
    slip, stiffness = best.x[0] * scale_f, best.x[1] * scale_k
    fitted = jenkins_response(x, slip, stiffness, f[0])
    # a loop that never slips leaves the slip force bounded from below only (any value
    # above the largest force fits): the model must sit on its limit for a few samples
    on_limit = np.count_nonzero(np.abs(fitted) >= slip * (1.0 - 1e-9))
    if on_limit < max(3, 0.002 * x.size):
        line = float(np.polyfit(x, f, 1)[0])
        raise ParameterError(
            f"the loop does not slip: the force follows a line (kt = {line:.4g} N/m from it) "
            f"and stays below {float(np.max(np.abs(f))):.4g} N, which bounds the slip force "
            "from below only; drive the contact to larger displacements to see it slip"
        )
    errors = _standard_errors(best.jac, (fitted - f) / scale_f)
    coefficient = None
    if normal_force is not None:
        coefficient = slip / positive("normal_force", normal_force)
    return JenkinsLoopFit(
        slip_force=float(slip),
        tangential_stiffness=float(stiffness),
        friction_coefficient=coefficient,
        standard_errors={
            "slip_force": float(errors[0] * scale_f),
            "tangential_stiffness": float(errors[1] * scale_k),
        },
        rms_residual=float(np.sqrt(np.mean((fitted - f) ** 2))),
        displacement=x,
        force=f,
        fitted=fitted,
    )
