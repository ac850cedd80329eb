"""Frequency response functions from time records, receptance fits, and measured-against-
simulated comparisons.

Phasor convention (as in the rest of fricdamp): a signal ``Re(X exp(i omega t))``, so
``a cos(omega t) + b sin(omega t)`` has phasor ``a - i b`` and the receptance is X / F.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import scipy.signal

from .._records import SavesJson, unit
from .._validate import array_1d, positive
from ..errors import ParameterError
from ._fields import FieldEstimates, fit_fields, model_field_names
from .fits import _pair, _standard_errors


# --- stepped sine ---------------------------------------------------------------------------
@dataclass(frozen=True)
class FirstHarmonic(SavesJson):
    """First harmonic of a stepped-sine record at one frequency."""

    omega: float = unit("rad/s", "excitation frequency")
    force: complex = unit("N", "force phasor")
    response: complex = unit("m", "response phasor")
    receptance: complex = unit("m/N", "response / force")
    periods: int = unit("", "whole periods used (the last ones of the record)")
    distortion: float = unit("", "RMS of the response residual over its first-harmonic RMS")


def _phasor(time: np.ndarray, signal: np.ndarray, omega: float) -> tuple[complex, np.ndarray]:
    design = np.column_stack([np.cos(omega * time), np.sin(omega * time), np.ones_like(time)])
    coefficients, *_ = np.linalg.lstsq(design, signal, rcond=None)
    residual = signal - design @ coefficients
    return complex(coefficients[0], -coefficients[1]), residual


def stepped_sine(time, force, response, omega: float) -> FirstHarmonic:
    """First-harmonic force and response (least-squares sine fit) over the last whole periods.

    The record should be in steady state; pass only its settled part if it is not.
    """
    time, force = _pair("time", time, "force", force)
    _, response = _pair("time", time, "response", response)
    omega = positive("omega", omega)
    if np.any(np.diff(time) <= 0.0):
        raise ParameterError("time must be strictly increasing")
    period = 2.0 * math.pi / omega
    periods = int(math.floor((time[-1] - time[0]) / period + 1e-9))
    if periods < 1:
        raise ParameterError(
            f"the record ({time[-1] - time[0]:.4g} s) is shorter than one period ({period:.4g} s)"
        )
    window = time >= time[-1] - periods * period - 1e-12
    f_phasor, _ = _phasor(time[window], force[window], omega)
    x_phasor, residual = _phasor(time[window], response[window], omega)
    if abs(f_phasor) == 0.0:
        raise ParameterError("the force has no component at omega")
    harmonic_rms = abs(x_phasor) / math.sqrt(2.0)
    distortion = float(np.sqrt(np.mean(residual**2)) / harmonic_rms) if harmonic_rms else math.inf
    return FirstHarmonic(omega, f_phasor, x_phasor, x_phasor / f_phasor, periods, distortion)


# --- H1 ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FrfEstimate(SavesJson):
    """An FRF estimated from broadband records."""

    frequency: np.ndarray = unit("Hz", "")
    omega: np.ndarray = unit("rad/s", "")
    receptance: np.ndarray = unit("m/N", "H1 = S_fx / S_ff")
    coherence: np.ndarray = unit("", "ordinary coherence, 0..1")
    segments: int = unit("", "averaged segments")

    def plot(self):
        """Magnitude and coherence against frequency; returns the figure."""
        from ..plotting import plot_frf_estimate

        return plot_frf_estimate(self)


def h1(time, force, response, *, segment_duration: float, overlap: float = 0.5) -> FrfEstimate:
    """H1 estimate of the receptance from broadband force and response records (Welch
    averaging with Hann windows, ``segment_duration`` seconds per segment)."""
    time, force = _pair("time", time, "force", force)
    _, response = _pair("time", time, "response", response)
    steps = np.diff(time)
    if np.any(steps <= 0.0):
        raise ParameterError("time must be strictly increasing")
    step = float(np.median(steps))
    if np.max(np.abs(steps - step)) > 1e-6 * step:
        raise ParameterError("h1 needs uniformly sampled records; resample first")
    length = int(round(positive("segment_duration", segment_duration) / step))
    if length < 8 or length > time.size:
        raise ParameterError(
            f"segment_duration gives {length} samples per segment; need 8 to {time.size}"
        )
    if not 0.0 <= overlap < 1.0:
        raise ParameterError(f"overlap must be in [0, 1), got {overlap!r}")
    rate = 1.0 / step
    overlap_samples = int(overlap * length)
    frequency, s_ff = scipy.signal.welch(force, rate, nperseg=length, noverlap=overlap_samples)
    _, s_xx = scipy.signal.welch(response, rate, nperseg=length, noverlap=overlap_samples)
    _, s_fx = scipy.signal.csd(force, response, rate, nperseg=length, noverlap=overlap_samples)
    keep = s_ff > 0.0
    receptance = np.where(keep, s_fx / np.where(keep, s_ff, 1.0), np.nan)
    coherence = np.where(keep, np.abs(s_fx) ** 2 / np.where(keep, s_ff * s_xx, 1.0), 0.0)
    segments = 1 + (time.size - length) // max(length - overlap_samples, 1)
    return FrfEstimate(
        frequency[keep], 2 * math.pi * frequency[keep], receptance[keep], coherence[keep], segments
    )


# --- receptance fit ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ReceptanceFit(SavesJson):
    """Linear 1-DOF fit H = 1 / (k - m omega^2 + i c omega) to a measured receptance."""

    mass: float = unit("kg", "")
    stiffness: float = unit("N/m", "")
    damping: float = unit("N s/m", "")
    standard_errors: dict = unit("", "standard error of each estimate, same units")
    rms_relative_error: float = unit("", "RMS of |H_fit - H| / |H| over the points used")
    omega: np.ndarray = unit("rad/s", "the data")
    receptance: np.ndarray = unit("m/N", "the data")
    used: np.ndarray = unit("", "True where a point entered the fit")

    @property
    def natural_frequency(self) -> float:
        """sqrt(k / m), rad/s."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def damping_ratio(self) -> float:
        """c / (2 sqrt(k m))."""
        return self.damping / (2.0 * math.sqrt(self.stiffness * self.mass))

    def model(self, omega) -> np.ndarray:
        """The fitted receptance at ``omega`` (rad/s), m/N."""
        omega = np.asarray(omega, dtype=float)
        return 1.0 / (self.stiffness - self.mass * omega**2 + 1j * self.damping * omega)

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted receptance at every data point, m/N."""
        return self.receptance - self.model(self.omega)

    def plot(self, ax=None):
        """Measured and fitted receptance (magnitude and phase); returns the figure."""
        from ..plotting import plot_receptance_fit

        return plot_receptance_fit(self)


def receptance(omega, receptance, *, exclude=(), band=None) -> ReceptanceFit:
    """Fit mass, stiffness and damping of a linear 1-DOF model to a measured receptance.

    Parameters
    ----------
    omega : array
        Frequencies, rad/s.
    receptance : array of complex
        Measured X / F, m/N.
    exclude : sequence of (low, high)
        Bands (rad/s) left out, for example the peaks of the rig's secondary structures.
    band : (low, high), optional
        Only this band (rad/s) is used.

    A linear least-squares solution of H (k - m omega^2 + i c omega) = 1 starts a nonlinear
    fit of the relative error |H_model - H| / |H| (so every point counts alike, whatever
    its magnitude).
    """
    omega = array_1d("omega", omega, strictly_positive=True)
    values = np.asarray(receptance, dtype=complex).reshape(-1)
    if values.size != omega.size:
        raise ParameterError(
            f"omega and receptance must have the same length, got {omega.size} and {values.size}"
        )
    _check_finite_nonzero("receptance", omega, values)
    used = _selected(omega, band, exclude, needed=4)
    w, h = omega[used], values[used]
    # linear start: h (k - m w^2 + i c w) = 1, real and imaginary parts
    design = np.vstack(
        [
            np.column_stack([h.real, -h.real * w**2, -h.imag * w]),
            np.column_stack([h.imag, -h.imag * w**2, h.real * w]),
        ]
    )
    target = np.concatenate([np.ones_like(w), np.zeros_like(w)])
    start, *_ = np.linalg.lstsq(design, target, rcond=None)
    k0, m0, c0 = start
    if not (k0 > 0 and m0 > 0):
        raise ParameterError(
            "the data do not look like a 1-DOF receptance (no positive mass and stiffness fit); "
            "restrict band= to one resonance"
        )
    c0 = max(c0, 1e-6 * math.sqrt(k0 * m0))
    scale = np.array([k0, m0, c0])

    def residual(p):
        k, m, c = p * scale
        model = 1.0 / (k - m * w**2 + 1j * c * w)
        relative = (model - h) / np.abs(h)
        return np.concatenate([relative.real, relative.imag])

    solution = scipy.optimize.least_squares(residual, np.ones(3), bounds=(1e-9, np.inf))
    k, m, c = solution.x * scale
    errors = _standard_errors(solution.jac, solution.fun) * scale
    model = 1.0 / (k - m * w**2 + 1j * c * w)
    rms = float(np.sqrt(np.mean(np.abs(model - h) ** 2 / np.abs(h) ** 2)))
    return ReceptanceFit(
        mass=float(m),
        stiffness=float(k),
        damping=float(c),
        standard_errors={
            "stiffness": float(errors[0]),
            "mass": float(errors[1]),
            "damping": float(errors[2]),
        },
        rms_relative_error=rms,
        omega=omega,
        receptance=values,
        used=used,
    )


def _check_finite_nonzero(name: str, omega: np.ndarray, values: np.ndarray) -> None:
    """Refuse an FRF with a point that is not finite or is zero, naming the first (a
    sweep's failed frequencies are NaN: pass its converged points)."""
    bad = np.flatnonzero(~np.isfinite(values) | (values == 0))
    if bad.size:
        raise ParameterError(
            f"{name} must be finite and non-zero everywhere; {name}[{bad[0]}] (omega "
            f"{float(omega[bad[0]]):.6g} rad/s) is {complex(values[bad[0]])}: leave the point "
            "out (of a sweep: its converged points)"
        )


def _selected(omega, band, exclude, needed: int) -> np.ndarray:
    """The points a fit uses: inside ``band`` (low, high) if given, outside every
    ``exclude`` band (rad/s); at least ``needed`` of them."""
    used = np.ones(omega.size, dtype=bool)
    if band is not None:
        low, high = band
        used &= (omega >= low) & (omega <= high)
    for low, high in exclude:
        if not low < high:
            raise ParameterError(
                f"exclude bands must be (low, high) with low < high, got {(low, high)}"
            )
        used &= ~((omega >= low) & (omega <= high))
    if used.sum() < needed:
        raise ParameterError(
            f"only {int(used.sum())} points left after band/exclude; need {needed}"
        )
    return used


# --- transmissibility fit ----------------------------------------------------------------------
@dataclass(frozen=True)
class TransmissibilityFit(SavesJson):
    """Linear 1-DOF fit T = (wn^2 + 2 i zeta wn w) / (wn^2 - w^2 + 2 i zeta wn w) to a
    measured transmissibility (absolute response over the support's motion, or the ratio
    of absolute accelerations). The mass cancels: with ``mass`` given, stiffness and
    damping follow."""

    natural_frequency: float = unit("rad/s", "")
    damping_ratio: float = unit("1", "")
    mass: float | None = unit("kg", "as given (None: stiffness and damping are None)")
    standard_errors: dict = unit("", "standard error of each estimate, same units")
    rms_relative_error: float = unit("", "RMS of |T_fit - T| / |T| over the points used")
    omega: np.ndarray = unit("rad/s", "the data")
    transmissibility: np.ndarray = unit("1", "the data")
    used: np.ndarray = unit("", "True where a point entered the fit")

    @property
    def stiffness(self) -> float | None:
        """m wn^2, N/m (None without the mass)."""
        return None if self.mass is None else self.mass * self.natural_frequency**2

    @property
    def damping(self) -> float | None:
        """2 zeta m wn, N s/m (None without the mass)."""
        if self.mass is None:
            return None
        return 2.0 * self.damping_ratio * self.mass * self.natural_frequency

    def model(self, omega) -> np.ndarray:
        """The fitted transmissibility at ``omega`` (rad/s)."""
        return _transmissibility(
            np.asarray(omega, dtype=float), self.natural_frequency, self.damping_ratio
        )

    def plot(self):
        """Measured and fitted transmissibility (magnitude and phase); returns the figure."""
        from ..plotting import plot_receptance_fit

        return plot_receptance_fit(self)


def _transmissibility(omega, natural_frequency, damping_ratio):
    wn2 = natural_frequency**2
    viscous = 2j * damping_ratio * natural_frequency * omega
    return (wn2 + viscous) / (wn2 - omega**2 + viscous)


def transmissibility(
    omega, transmissibility, *, mass: float | None = None, exclude=(), band=None
) -> TransmissibilityFit:
    """Fit the natural frequency and damping ratio of a linear 1-DOF model to a measured
    transmissibility (a shaker-table or ground-motion test).

    Parameters
    ----------
    omega : array
        Frequencies, rad/s.
    transmissibility : array of complex
        Measured X / Y (absolute), 1.
    mass : float, optional
        The moving mass, kg: then the fit's stiffness and damping are given too.
    exclude, band
        As for :func:`receptance`.

    A linear least-squares solution of (T - 1)(wn^2 + i c' w) = T w^2 (c' = 2 zeta wn)
    starts a nonlinear fit of the relative error |T_model - T| / |T|.
    """
    omega = array_1d("omega", omega, strictly_positive=True)
    values = np.asarray(transmissibility, dtype=complex).reshape(-1)
    if values.size != omega.size:
        raise ParameterError(
            f"omega and transmissibility must have the same length, got {omega.size} and "
            f"{values.size}"
        )
    _check_finite_nonzero("transmissibility", omega, values)
    if mass is not None:
        mass = positive("mass", mass)
    used = _selected(omega, band, exclude, needed=3)
    w, t = omega[used], values[used]
    # linear start: (t - 1) a + i w (t - 1) b = t w^2, a = wn^2, b = 2 zeta wn
    lhs = np.column_stack([t - 1.0, 1j * w * (t - 1.0)])
    rhs = t * w**2
    design = np.vstack([lhs.real, lhs.imag])
    start, *_ = np.linalg.lstsq(design, np.concatenate([rhs.real, rhs.imag]), rcond=None)
    a0, b0 = start
    if not a0 > 0:
        raise ParameterError(
            "the data do not look like a 1-DOF transmissibility (no positive natural "
            "frequency fits); restrict band= to one resonance"
        )
    wn0 = math.sqrt(a0)
    zeta0 = max(b0 / (2.0 * wn0), 1e-6)
    scale = np.array([wn0, zeta0])

    def residual(p):
        wn, zeta = p * scale
        relative = (_transmissibility(w, wn, zeta) - t) / np.abs(t)
        return np.concatenate([relative.real, relative.imag])

    solution = scipy.optimize.least_squares(residual, np.ones(2), bounds=(1e-9, np.inf))
    wn, zeta = solution.x * scale
    errors = _standard_errors(solution.jac, solution.fun) * scale
    model = _transmissibility(w, wn, zeta)
    return TransmissibilityFit(
        natural_frequency=float(wn),
        damping_ratio=float(zeta),
        mass=mass,
        standard_errors={"natural_frequency": float(errors[0]), "damping_ratio": float(errors[1])},
        rms_relative_error=float(np.sqrt(np.mean(np.abs(model - t) ** 2 / np.abs(t) ** 2))),
        omega=omega,
        transmissibility=values,
        used=used,
    )


# --- numerical against experimental ----------------------------------------------------------
@dataclass(frozen=True)
class ReceptanceComparison(SavesJson):
    """A measured receptance against a simulated one, with error figures."""

    label: str
    omega: np.ndarray = unit("rad/s", "measured frequencies")
    measured: np.ndarray = unit("m/N", "")
    simulated: np.ndarray = unit("m/N", "simulated, interpolated onto the measured frequencies")
    rms_error_db: float = unit("dB", "RMS of 20 log10(|simulated| / |measured|)")
    peak_frequency_error: float = unit("", "relative error of the peak's frequency")
    peak_amplitude_error_db: float = unit("dB", "simulated over measured peak")

    def plot(self, ax=None):
        """Overlay of the two curves; returns the figure."""
        from ..plotting import plot_comparisons

        return plot_comparisons([self], ax=ax)


def compare_receptance(
    measured_omega, measured, simulated_omega, simulated, *, label: str = ""
) -> ReceptanceComparison:
    """Compare measured and simulated receptances (as in Coelho et al. Fig. 8); any two
    complex FRFs of one kind compare alike (transmissibilities: a base-motion sweep's
    ``transmissibility`` against a shaker-table test).

    The simulated curve is interpolated (log magnitude and unwrapped phase, linear in
    omega) onto the measured frequencies inside its range; points outside are left out, as
    are simulated points that are not finite (a sweep's failed frequencies: NaN), which the
    interpolation bridges. A measured point that is not finite is refused.
    """
    omega = array_1d("measured_omega", measured_omega, strictly_positive=True)
    sim_omega = array_1d("simulated_omega", simulated_omega, strictly_positive=True)
    measured = np.asarray(measured, dtype=complex).reshape(-1)
    simulated = np.asarray(simulated, dtype=complex).reshape(-1)
    if measured.size != omega.size or simulated.size != sim_omega.size:
        raise ParameterError("each receptance must have the length of its omega")
    if np.any(np.diff(sim_omega) <= 0) or np.any(np.diff(omega) <= 0):
        raise ParameterError("omega must be strictly increasing")
    bad = np.flatnonzero(~np.isfinite(measured) | (measured == 0))
    if bad.size:
        raise ParameterError(
            f"measured[{bad[0]}] is {measured[bad[0]]}: a measured receptance must be finite "
            "and non-zero; leave the point out"
        )
    kept = np.isfinite(simulated) & (simulated != 0)
    sim_omega, simulated = sim_omega[kept], simulated[kept]
    if sim_omega.size < 2:
        raise ParameterError(
            f"only {sim_omega.size} simulated points are finite and non-zero; need 2"
        )
    inside = (omega >= sim_omega[0]) & (omega <= sim_omega[-1])
    if inside.sum() < 2:
        raise ParameterError("the simulated range does not cover the measured frequencies")
    w = omega[inside]
    magnitude = np.exp(np.interp(w, sim_omega, np.log(np.abs(simulated))))
    phase = np.interp(w, sim_omega, np.unwrap(np.angle(simulated)))
    model = magnitude * np.exp(1j * phase)
    data = measured[inside]
    ratio_db = 20.0 * np.log10(np.abs(model) / np.abs(data))
    i_data, i_model = int(np.argmax(np.abs(data))), int(np.argmax(np.abs(model)))
    return ReceptanceComparison(
        label=label,
        omega=w,
        measured=data,
        simulated=model,
        rms_error_db=float(np.sqrt(np.mean(ratio_db**2))),
        peak_frequency_error=float(w[i_model] / w[i_data] - 1.0),
        peak_amplitude_error_db=float(
            20.0 * np.log10(np.abs(model[i_model]) / np.abs(data[i_data]))
        ),
    )


# --- model fields fitted to measured receptances -----------------------------------------------
def _measured_frf(test, name: str, amplitude: str) -> None:
    """Validate a test's frequencies and FRF in place (read-only arrays)."""
    omega = array_1d("omega", test.omega, strictly_positive=True)
    if np.any(np.diff(omega) <= 0):
        raise ParameterError("omega must be strictly increasing")
    values = np.asarray(getattr(test, name), dtype=complex).reshape(-1)
    if values.size != omega.size:
        raise ParameterError(f"{name} has {values.size} values for {omega.size} frequencies")
    bad = np.flatnonzero(~np.isfinite(values) | (values == 0))
    if bad.size:
        raise ParameterError(
            f"{name}[{bad[0]}] is {values[bad[0]]}: a measured {name} is finite and non-zero; "
            "leave the point out"
        )
    values.flags.writeable = False
    object.__setattr__(test, "omega", omega)
    object.__setattr__(test, name, values)
    object.__setattr__(test, amplitude, positive(amplitude, getattr(test, amplitude)))


@dataclass(frozen=True)
class ReceptanceTest:
    """One measured receptance and how it was measured: the law that set the normal force
    (a constant one: ``fd.laws.Passive(N)``), the harmonic force amplitude (N), the
    frequencies (rad/s) and the complex receptance (m/N) there."""

    law: object
    omega: np.ndarray
    receptance: np.ndarray
    force_amplitude: float
    label: str = ""

    def __post_init__(self) -> None:
        _measured_frf(self, "receptance", "force_amplitude")

    def sweep_arguments(self) -> dict:
        """The excitation keyword of frequency_sweep for this test."""
        return {"force_amplitude": self.force_amplitude}

    @property
    def measured(self) -> np.ndarray:
        return self.receptance


@dataclass(frozen=True)
class TransmissibilityTest:
    """One measured transmissibility X / Y (a shaker table moving the support by
    ``base_amplitude``, m) at the law's normal force, frequencies in rad/s."""

    law: object
    omega: np.ndarray
    transmissibility: np.ndarray
    base_amplitude: float
    label: str = ""

    def __post_init__(self) -> None:
        _measured_frf(self, "transmissibility", "base_amplitude")

    def sweep_arguments(self) -> dict:
        """The excitation keyword of frequency_sweep for this test."""
        return {"base_amplitude": self.base_amplitude}

    @property
    def measured(self) -> np.ndarray:
        return self.transmissibility


@dataclass(frozen=True)
class ReceptanceModelFit(FieldEstimates):
    """Model fields fitted to measured receptances by sweeping the model: the fields'
    estimates (see FieldEstimates), ``model`` = (plant, contact) with them, and
    ``comparisons``, each test against the fitted model."""

    model: tuple
    comparisons: tuple
    sweeps: int = unit("", "model sweeps the fit took (one per test and evaluation)")
    message: str = unit("", "the optimiser's reason for stopping")

    def plot(self, ax=None):
        """Each test (points) against the fitted model (lines); returns the figure."""
        from ..plotting import plot_comparisons

        return plot_comparisons(self.comparisons, ax=ax)


def fit_receptance_model(
    plant, contact, tests, parameters, *, max_evaluations: int = 200, **sweep_options
) -> ReceptanceModelFit:
    """Fit model fields to measured receptances (or transmissibilities) by sweeping the
    model at each test's frequencies, normal force and force (or support motion) amplitude
    (``frequency_sweep``, in this process; ``sweep_options`` such as ``steps_per_period`` go
    to it).

    ``tests`` is a sequence of :class:`ReceptanceTest` and :class:`TransmissibilityTest`
    (one per normal force, say: fitted jointly); ``parameters`` names the fields (grid
    keys: ``plant.damping``, ``contact.friction_coefficient``,
    ``contact.tangential_stiffness``, ...) fitted on their logarithms from the model's
    values. The residuals are log(H_model / H_measured) at each
    point, its real part (log magnitude ratio) and imaginary part (phase difference, rad):
    every point weighs alike whatever its magnitude. Standard errors from the Jacobian and
    the residual variance (inf for a field no test feels: a contact's stiffness at N = 0).
    A model point without a periodic orbit, or whose solve failed, counts as far off.
    """
    from ..analysis.sweep import frequency_sweep

    names = model_field_names(parameters, "fit_receptance_model")
    tests = tuple(tests)
    if not tests or not all(isinstance(t, (ReceptanceTest, TransmissibilityTest)) for t in tests):
        raise ParameterError(
            "tests must be a non-empty sequence of fricdamp.identify.ReceptanceTest or "
            f"TransmissibilityTest, got {tests!r}"
        )
    for key in ("jobs", "progress", "force_amplitude", "base_amplitude"):
        if key in sweep_options:
            raise ParameterError(
                f"{key} is set by fit_receptance_model (each test's force amplitude, one "
                "process, no progress display)"
            )
    size = 2 * sum(t.omega.size for t in tests)
    counts = {"sweeps": 0}

    def swept(current):
        results = []
        for test in tests:
            counts["sweeps"] += 1
            sweep = frequency_sweep(
                current["plant"],
                current["contact"],
                test.law,
                test.omega,
                jobs=1,
                progress=False,
                **test.sweep_arguments(),
                **sweep_options,
            )
            results.append(sweep)
        return results

    def residuals(current):
        parts = []
        starting = counts["sweeps"] == 0
        for k, (test, sweep) in enumerate(zip(tests, swept(current), strict=True)):
            model = np.where(sweep.converged, sweep.frequency_response, np.nan)
            ratio = np.log(model / test.measured)
            if not np.all(np.isfinite(ratio)):
                if starting:  # say why, rather than that the start failed
                    missing = test.omega[~np.isfinite(ratio)]
                    raise ParameterError(
                        f"test {test.label or k + 1}: the starting model has no periodic "
                        f"orbit (or its solve failed) at {missing.size} of its frequencies "
                        f"(first {missing[0]:.6g} rad/s); a receptance fit needs steady "
                        "states there: leave those frequencies out of the test"
                    )
                return None
            parts += [ratio.real, np.angle(np.exp(1j * ratio.imag))]
        return np.concatenate(parts)

    model = {"plant": plant, "contact": contact, "law": None}
    # residual segments: each test's log-magnitude ratios, then its phase differences
    segments = [t.omega.size for t in tests for _ in range(2)]
    fields = fit_fields(model, names, residuals, size, max_evaluations, segments=segments)
    best = fields.model
    comparisons = tuple(
        compare_receptance(
            test.omega,
            test.measured,
            sweep.omega,
            sweep.frequency_response,
            label=test.label or f"test {k + 1}",
        )
        for k, (test, sweep) in enumerate(zip(tests, swept(best), strict=True))
    )
    return ReceptanceModelFit(
        **fields.field_estimates(),
        model=(best["plant"], best["contact"]),
        comparisons=comparisons,
        sweeps=counts["sweeps"],
        message=fields.message,
    )
