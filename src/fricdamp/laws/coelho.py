"""Semi-active laws of Coelho et al. (2014), cases A-D.

All four are built on Inaudi's modulated homogeneous friction: the normal force follows the
magnitude of the last peak (or valley) P[u] of the damper deformation u. What [C14]'s text
says is verified; the exact equations were damaged in the source, so the forms of cases B-D
below are reconstructions (spec/equations.md section 2), kept configurable:

* case A (:class:`PeakOptimal`): N = g |P[u]|, g = kt / (2 mu) by default, the optimum of a
  Jenkins element under harmonic motion (energy kt U^2 per cycle). Verified in meaning.
* case B (:class:`SmartSpring`): case A's force while the structure moves away from
  equilibrium (u u' > 0), an off level while it moves back. Reconstructed: the on level is
  ``on_factor * kt |P| / mu`` with on_factor = 1/2 (literally case A, 3/4 kt U^2 per cycle) by
  default; on_factor = 1 keeps the element stuck over the quarter cycle (kt U^2).
* case C (:class:`BoundaryLayer`, He, Agrawal & Yang 2003): N = g |P[u]| phi(u' / eta) with a
  boundary-layer parameter eta. Reconstructed (guessed): phi = |tanh| by default; "saturation"
  (min(|x|, 1)) is the alternative; the velocity could also sit elsewhere in the argument.
* case D (:class:`PredictiveBoundaryLayer`, Santos & Lepore 2013): case C driven by a predicted
  future rate K instead of u'. Reconstructed (guessed): K = u'_k + (tau / Ts)(u'_k - u'_{k-1})
  (linear extrapolation over a horizon tau, default one sample) or, with
  ``predictor="harmonic"``, K = u' - tau omega^2 u; N = g |P| phi(gamma K / eta).

Every law shares the output conditioning of :class:`SemiActiveLaw`: clipping to
[minimum_force, maximum_force], an optional first-order actuator lag and rate limit, and a peak
detector with a hysteresis band (robust to measurement noise) and a defined start-up value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import finite, non_negative, positive
from ..errors import ParameterError
from .base import Law

KIND_CASE_A, KIND_CASE_B, KIND_CASE_C, KIND_CASE_D = 1, 2, 3, 4
PHI_CODES = {"abs-tanh": 0.0, "saturation": 1.0}
PREDICTOR_CODES = {"linear": 0.0, "harmonic": 1.0}

#: layout of the common parameter block (shared with fricdamp.sim.law_kernels)
COMMON_PARAMETERS = (
    "minimum_force",
    "maximum_force",
    "rate_limit",
    "time_constant",
    "sample_period",
    "peak_band",
    "initial_peak",
)
#: layout of the state array
STATE_FIELDS = ("peak", "extremum", "direction", "started", "output", "previous_rate")


def _gain_for(contact, gain: float | None, factor: float, name: str) -> float:
    """gain, or factor * kt / mu of the contact it drives."""
    if gain is not None:
        return gain
    kt = getattr(contact, "tangential_stiffness", None)
    if contact is None or kt is None:
        raise ParameterError(
            f"{name}: gain=None means kt / (2 mu) of a Jenkins contact, but the contact is "
            f"{type(contact).__name__}; pass gain= explicitly (N/m)"
        )
    if contact.friction_coefficient <= 0.0:
        raise ParameterError(f"{name}: gain=None needs friction_coefficient > 0")
    return factor * kt / contact.friction_coefficient


@dataclass(frozen=True)
class SemiActiveLaw(Law):
    """Common conditioning of the semi-active laws (all SI).

    Parameters
    ----------
    minimum_force, maximum_force : float
        Normal force limits, N (0 <= min <= max; max may be inf).
    rate_limit : float
        Largest |dN/dt| of the actuator, N/s (inf = none).
    time_constant : float
        First-order actuator lag, s (0 = none).
    peak_band : float
        Hysteresis band of the peak detector, m: an extremum counts once u has moved back
        from it by more than the band (0 = every reversal of the sampled u).
    initial_peak : float
        Value of P[u] before the first extremum, m (default 0: from rest the law stays
        homogeneous).
    sample_period : float or None
        Law sample period, s (None = every simulation step).
    """

    minimum_force: float = 0.0
    maximum_force: float = math.inf
    rate_limit: float = math.inf
    time_constant: float = 0.0
    peak_band: float = 0.0
    initial_peak: float = 0.0
    sample_period: float | None = None

    def __post_init__(self) -> None:
        lo = non_negative("minimum_force", self.minimum_force)
        hi = float(self.maximum_force)
        if math.isnan(hi) or hi < lo:
            raise ParameterError(
                f"maximum_force must be >= minimum_force ({lo!r}), got {self.maximum_force!r}"
            )
        rate = float(self.rate_limit)
        if math.isnan(rate) or rate <= 0.0:
            raise ParameterError(f"rate_limit must be > 0 (inf for none), got {rate!r}")
        object.__setattr__(self, "minimum_force", lo)
        object.__setattr__(self, "maximum_force", hi)
        object.__setattr__(self, "rate_limit", rate)
        object.__setattr__(self, "time_constant", non_negative("time_constant", self.time_constant))
        object.__setattr__(self, "peak_band", non_negative("peak_band", self.peak_band))
        object.__setattr__(self, "initial_peak", finite("initial_peak", self.initial_peak))
        if self.sample_period is not None:
            object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    @property
    def continuous_state(self) -> tuple[int, ...]:
        """State entries a period map depends on continuously: the peak and the running
        extremum; the actuator output only when a lag or rate limit remembers it (otherwise
        each sample overwrites it before it is read)."""
        remembers_output = self.time_constant > 0.0 or math.isfinite(self.rate_limit)
        return (0, 1, 4) if remembers_output else (0, 1)

    @property
    def discrete_state(self) -> tuple[int, ...]:
        """The peak detector's direction and the start flag."""
        return (2, 3)

    def _common(self, period: float) -> list[float]:
        return [
            self.minimum_force,
            self.maximum_force,
            self.rate_limit,
            self.time_constant,
            period,
            self.peak_band,
            self.initial_peak,
        ]

    def initial_state(self) -> np.ndarray:
        return np.array([self.initial_peak, 0.0, 0.0, 0.0, self.minimum_force, 0.0])

    def _specific(self, contact) -> list[float]:
        raise NotImplementedError

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        if period is None:
            raise ParameterError(f"{type(self).__name__}.parameters needs the sample period")
        return np.array(self._common(period) + self._specific(contact), dtype=float)

    def step(self, observation, state, *, contact=None, period: float | None = None):
        """One sample evaluated outside a simulation: (normal force N, new state).

        ``contact`` is needed when gain=None; ``period`` defaults to ``sample_period``.
        Runs the same code as the compiled loop (interpreted).
        """
        from ..laws.base import OBSERVATION_FIELDS
        from ..sim._jit import load_pure

        period = self.sample_period if period is None else period
        if period is None:
            raise ParameterError(
                f"{type(self).__name__}.step needs period= (s) when sample_period is None"
            )
        values = np.array([getattr(observation, name) for name in OBSERVATION_FIELDS])
        new_state = np.array(state, dtype=float)
        law = load_pure("law_kernels").builtin_law
        command = law(self.kind, self.parameters(contact, period), new_state, values)
        return float(command), new_state


@dataclass(frozen=True)
class PeakOptimal(SemiActiveLaw):
    """Case A: N = gain |P[u]|; gain None = kt / (2 mu) of the driven Jenkins contact (N/m)."""

    gain: float | None = None
    kind = KIND_CASE_A

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.gain is not None:
            object.__setattr__(self, "gain", non_negative("gain", self.gain))

    def _specific(self, contact) -> list[float]:
        return [_gain_for(contact, self.gain, 0.5, "PeakOptimal")]


@dataclass(frozen=True)
class SmartSpring(SemiActiveLaw):
    """Case B: on level while u u' > 0, off level otherwise.

    on level = gain |P[u]| with gain = on_factor * kt / mu by default (on_factor 1/2 = case
    A; 1 = stuck over the quarter cycle); off level ``off_force`` (N).
    """

    gain: float | None = None
    on_factor: float = 0.5
    off_force: float = 0.0
    kind = KIND_CASE_B

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.gain is not None:
            object.__setattr__(self, "gain", non_negative("gain", self.gain))
        object.__setattr__(self, "on_factor", positive("on_factor", self.on_factor))
        object.__setattr__(self, "off_force", non_negative("off_force", self.off_force))

    def _specific(self, contact) -> list[float]:
        return [_gain_for(contact, self.gain, self.on_factor, "SmartSpring"), self.off_force]


@dataclass(frozen=True)
class BoundaryLayer(SemiActiveLaw):
    """Case C: N = gain |P[u]| phi(u' / eta); gain in N/m (None, the default: case A's
    kt / (2 mu) of the driven Jenkins contact), eta in m/s (> 0). The paper gives neither:
    choose eta near the deformation rates of interest (the default, 1 m/s, is a
    placeholder), and sweep the gain (fd.parameter_study).

    A boundary layer thin against the rates, sampled coarsely, makes the loop chatter (N
    alternating sample to sample) and can make it chaotic: the Coelho study's placeholder rig
    with eta = 1e-3 m/s sampled at 1 kHz (40 samples a period at omega_n) under a chirp
    through resonance, where a 1e-9 change of mu grows to the response's size within about
    a second; with eta = 1e-2 m/s the response moves by about 1e-9, sampled at 8 kHz by
    1e-9 to 1e-6 (tests/unit/laws/test_coelho_laws.py). Fit such a loop to a record with
    the record's normal force replayed (fricdamp.identify.schedule_from), not with the law."""

    gain: float | None = None
    eta: float = 1.0
    phi: str = "abs-tanh"
    kind = KIND_CASE_C

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.gain is not None:
            object.__setattr__(self, "gain", non_negative("gain", self.gain))
        object.__setattr__(self, "eta", positive("eta", self.eta))
        if self.phi not in PHI_CODES:
            raise ParameterError(f"phi must be one of {sorted(PHI_CODES)}, got {self.phi!r}")

    def _specific(self, contact) -> list[float]:
        return [_gain_for(contact, self.gain, 0.5, "BoundaryLayer"), self.eta, PHI_CODES[self.phi]]


@dataclass(frozen=True)
class PredictiveBoundaryLayer(SemiActiveLaw):
    """Case D: case C driven by a predicted rate K; N = gain |P| phi(extra_gain K / eta).

    predictor "linear": K = u'_k + (horizon / Ts) (u'_k - u'_{k-1}); "harmonic":
    K = u' - horizon omega^2 u, with ``omega`` in rad/s. horizon in s (None = one sample).
    gain and eta as for case C (gain None, the default: kt / (2 mu)).
    """

    gain: float | None = None
    eta: float = 1.0
    extra_gain: float = 1.0
    horizon: float | None = None
    predictor: str = "linear"
    omega: float = 0.0
    phi: str = "abs-tanh"
    kind = KIND_CASE_D

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.gain is not None:
            object.__setattr__(self, "gain", non_negative("gain", self.gain))
        object.__setattr__(self, "eta", positive("eta", self.eta))
        object.__setattr__(self, "extra_gain", finite("extra_gain", self.extra_gain))
        if self.horizon is not None:
            object.__setattr__(self, "horizon", non_negative("horizon", self.horizon))
        if self.predictor not in PREDICTOR_CODES:
            raise ParameterError(
                f"predictor must be one of {sorted(PREDICTOR_CODES)}, got {self.predictor!r}"
            )
        if self.predictor == "harmonic":
            object.__setattr__(self, "omega", positive("omega", self.omega))
        if self.phi not in PHI_CODES:
            raise ParameterError(f"phi must be one of {sorted(PHI_CODES)}, got {self.phi!r}")

    @property
    def continuous_state(self) -> tuple[int, ...]:
        """As for the other laws, plus the previous rate read by the linear predictor."""
        entries = super().continuous_state
        return entries + (5,) if self.predictor == "linear" else entries

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        if period is None:
            raise ParameterError("PredictiveBoundaryLayer.parameters needs the sample period")
        horizon = period if self.horizon is None else self.horizon
        return np.array(
            self._common(period)
            + [
                _gain_for(contact, self.gain, 0.5, "PredictiveBoundaryLayer"),
                self.eta,
                PHI_CODES[self.phi],
                self.extra_gain,
                horizon,
                PREDICTOR_CODES[self.predictor],
                self.omega,
            ],
            dtype=float,
        )
