"""Model fields fitted by least squares on what the model computes (a simulated record, a
swept receptance): the fields named as grid keys, fitted on their logarithms."""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass

import numpy as np

from .._records import SavesJson
from ..errors import ParameterError
from .fits import UNDETERMINED, _standard_errors

#: a fitted start: x0 or v0 (of dof d: x0[d]), of test k in a joint fit (test[k].x0):
#: fitted linearly, where model fields are fitted on their logarithms
START_KEY = re.compile(r"^(?:test\[(\d+)\]\.)?(x0|v0)(?:\[(\d+)\])?$")

#: finite-difference step of the Jacobian, in log(field): a relative change of 1e-6
STEP = 1e-6
#: the residual vector of a failed model evaluation (a run that did not complete): far
#: from any record, so the optimiser steps back
FAILED = 1e3


@dataclass(frozen=True)
class FieldEstimates(SavesJson):
    """What a model fit found for its fields: their names (grid keys), start, estimate and
    standard error in each field's own unit (inf: the data do not determine it), and the
    estimates' correlation matrix, rows and columns in ``names``' order (NaN for an
    undetermined field)."""

    names: tuple[str, ...]
    initial: dict
    estimates: dict
    standard_errors: dict
    estimate_correlation: np.ndarray
    #: standard errors allowing for correlated residuals (see robust_covariance): much
    #: above standard_errors, the residuals are not white (model error, coloured noise)
    #: and the plain ones are optimistic
    robust_standard_errors: dict
    #: their covariance matrix, in the fields' units, rows and columns in ``names``' order
    #: (NaN for an undetermined field)
    robust_covariance: np.ndarray

    def draws(self, count: int, *, seed: int | None = 0) -> list[dict]:
        """``count`` sets of field values drawn from the estimates' (robust) distribution,
        {name: value} each: to carry the fit's uncertainty into predictions
        (``fd.parameter_study(..., grid=fit.draws(200))``). Fields fitted on their
        logarithms are drawn log-normally (their sign kept), fitted starts normally.
        Refused where a field is undetermined."""
        count = int(count)
        if count < 1:
            raise ParameterError(f"count must be at least 1, got {count}")
        unknown = [n for n in self.names if not math.isfinite(self.robust_standard_errors[n])]
        if unknown:
            raise ParameterError(
                f"{unknown} are not determined by the fit (infinite standard errors): fix "
                "them or leave them out of the fit before drawing"
            )
        estimate = np.array([self.estimates[n] for n in self.names])
        linear = np.array([START_KEY.match(n) is not None for n in self.names])
        # the log fields' relative spread, the starts' absolute one
        units = np.where(linear, 1.0, np.abs(estimate))
        covariance = self.robust_covariance / np.outer(units, units)
        generator = np.random.default_rng(seed)
        deviations = generator.multivariate_normal(
            np.zeros(len(self.names)), covariance, size=count, method="eigh"
        )
        values = np.where(linear, estimate + deviations, estimate * np.exp(deviations))
        return [dict(zip(self.names, map(float, row), strict=True)) for row in values]


@dataclass(frozen=True)
class FittedFields(FieldEstimates):
    """What fit_fields found: the field estimates, the model with them, the optimiser's
    reason for stopping."""

    model: dict
    message: str

    def field_estimates(self) -> dict:
        """The FieldEstimates part, as keywords for a fit's result record."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(FieldEstimates)}


def field_names(parameters) -> tuple[str, ...]:
    """The fitted fields' names, checked: at least one, none twice."""
    if isinstance(parameters, str):
        raise ParameterError(f"parameters must be a list of field names, got {parameters!r}")
    names = tuple(parameters)
    if not names:
        raise ParameterError("parameters must name at least one field to fit")
    if len(set(names)) != len(names):
        raise ParameterError(f"parameters names a field twice: {list(names)}")
    return names


def model_field_names(parameters, fit: str) -> tuple[str, ...]:
    """field_names of a fit whose tests each give their own law: law fields refused."""
    names = field_names(parameters)
    laws = [n for n in names if isinstance(n, str) and n.startswith("law")]
    if laws:
        raise ParameterError(
            f"parameters {laws}: {fit} fits plant and contact fields; each test gives its own law"
        )
    return names


def fit_fields(
    model: dict,
    names,
    residuals,
    size: int,
    max_evaluations: int,
    linear: dict | None = None,
    segments=None,
) -> FittedFields:
    """Least squares (scipy's trust-region reflective) on log(field / start) of each named
    field of ``model`` ({"plant", "contact", "law", ...}); ``residuals(model)`` returns the
    ``size`` weighted residuals of a model, or None where its evaluation failed. Names in
    ``linear`` ({name: scale}) are entries of ``model["start"]`` (a run's initial state),
    fitted as start + scale * theta: they may be zero or cross it. Standard errors and
    correlations from the Jacobian at the optimum and the residual variance; inf (NaN) for
    a field the residuals do not determine; robust standard errors allowing for residuals
    correlated within each of ``segments`` (lengths, in order; None: one)."""
    import scipy.optimize

    from ..analysis.study import with_field

    linear = dict(linear or {})
    initial = {}
    for name in names:
        if name in linear:
            initial[name] = float(model["start"][name])
            continue
        value = field_value(model, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"parameters: {name} is {value!r}, not a number to fit")
        if not math.isfinite(value) or value == 0.0:
            raise ParameterError(
                f"parameters: {name} starts at {value!r}; a fitted field starts at a finite, "
                "non-zero number (the fit scales it, keeping its sign)"
            )
        initial[name] = float(value)
    start = np.array([initial[n] for n in names])
    is_linear = np.array([n in linear for n in names])
    scales = np.array([linear.get(n, 1.0) for n in names], dtype=float)

    def values_at(theta):
        return np.where(is_linear, start + scales * theta, start * np.exp(theta))

    def modelled(theta):
        values = dict(zip(names, map(float, values_at(theta)), strict=True))
        current = dict(model)
        fields = {n: v for n, v in values.items() if n not in linear}
        for name, value in fields.items():
            current = with_field(current, name, value, fields)
        if linear:
            current["start"] = dict(model["start"]) | {
                n: v for n, v in values.items() if n in linear
            }
        return current

    evaluated = {}  # the last evaluations, by log-field vector (None: failed)

    def evaluate(theta):
        key = theta.tobytes()
        if key not in evaluated:
            if len(evaluated) > 2 * len(names) + 4:
                evaluated.clear()
            evaluated[key] = residuals(modelled(theta))
        return evaluated[key]

    def weighted(theta):
        values = evaluate(np.asarray(theta, dtype=float))
        return np.full(size, FAILED) if values is None else values

    def jacobian(theta):
        # forward differences; where the forward run fails, the backward one (a failed
        # evaluation must not enter a derivative); a column neither side gives stays zero
        theta = np.asarray(theta, dtype=float)
        base = weighted(theta)
        columns = np.zeros((size, theta.size))
        for i in range(theta.size):
            for step in (STEP, -STEP):
                trial = theta.copy()
                trial[i] += step
                values = evaluate(trial)
                if values is not None:
                    columns[:, i] = (values - base) / step
                    break
        return columns

    if evaluate(np.zeros(len(names))) is None:
        raise ParameterError("the model's evaluation at the starting values failed")
    solution = scipy.optimize.least_squares(
        weighted, np.zeros(len(names)), jac=jacobian, max_nfev=max_evaluations
    )
    estimate = values_at(solution.x)
    # d r / d p = (d r / d theta) / p: standard errors of p from the log-field Jacobian (a
    # linear entry's d r / d p = (d r / d theta) / scale)
    units = np.where(is_linear, scales, np.abs(estimate))
    spread = _standard_errors(solution.jac, solution.fun) * units
    covariance = robust_covariance(solution.jac, solution.fun, segments or [size])
    covariance *= np.outer(units, units)
    robust = np.sqrt(np.clip(np.nan_to_num(np.diag(covariance), nan=np.inf), 0.0, None))
    unfelt = np.linalg.norm(solution.jac, axis=0) == 0.0
    spread[unfelt] = robust[unfelt] = np.inf
    return FittedFields(
        names=tuple(names),
        initial=initial,
        estimates=dict(zip(names, map(float, estimate), strict=True)),
        standard_errors=dict(zip(names, map(float, spread), strict=True)),
        estimate_correlation=estimate_correlation(solution.jac),
        robust_standard_errors=dict(zip(names, map(float, robust), strict=True)),
        robust_covariance=covariance,
        model=modelled(solution.x),
        message=str(solution.message),
    )


def robust_covariance(jacobian, residuals, segments) -> np.ndarray:
    """The covariance of least-squares estimates allowing for correlated residuals (Newey
    and West 1987: the sandwich (J'J)^-1 S (J'J)^-1, S the Bartlett-weighted
    autocovariance of the scores J_t r_t up to L lags, within each segment only: a record,
    or one test's residuals), in the units of the Jacobian's columns. L per segment from
    Andrews' (1991) AR(1) plug-in on the segment's residuals, 1.1447 (alpha n)^(1/3),
    alpha = 4 rho^2 / (1 - rho^2)^2. White residuals give the plain covariance (to the
    bandwidth's few lags). NaN in the rows and columns of a zero column and of a parameter
    along a near-null direction (undetermined)."""
    jacobian = np.asarray(jacobian, dtype=float)
    residuals = np.asarray(residuals, dtype=float)
    size, count = jacobian.shape
    if sum(segments) != size:
        raise ValueError(f"segments cover {sum(segments)} residuals of {size}")
    result = np.full((count, count), np.nan)
    norms = np.linalg.norm(jacobian, axis=0)
    free = np.flatnonzero(norms > 0.0)
    if free.size == 0:
        return result
    scaled = jacobian[:, free] / norms[free]
    _, singular, rows = np.linalg.svd(scaled, full_matrices=False)
    determined = singular > UNDETERMINED * singular[0]
    inverse = (rows[determined].T / singular[determined] ** 2) @ rows[determined]
    scores = scaled * residuals[:, None]
    middle = np.zeros((free.size, free.size))
    start = 0
    for length in segments:
        block, part = scores[start : start + length], residuals[start : start + length]
        start += length
        middle += block.T @ block
        lags = _bandwidth(part)
        for lag in range(1, lags + 1):
            weight = 1.0 - lag / (lags + 1.0)
            product = block[lag:].T @ block[:-lag]
            middle += weight * (product + product.T)
    covariance = inverse @ middle @ inverse * size / max(size - count, 1)
    covariance /= np.outer(norms[free], norms[free])
    if not determined.all():
        unknown = np.any(np.abs(rows[~determined]) > 1e-3, axis=0)
        covariance[unknown, :] = np.nan
        covariance[:, unknown] = np.nan
    result[np.ix_(free, free)] = covariance
    return result


def _bandwidth(residuals: np.ndarray) -> int:
    """Andrews' (1991) Bartlett bandwidth from the residuals' lag-1 autocorrelation."""
    size = residuals.size
    centred = residuals - residuals.mean()
    power = float(centred @ centred)
    if size < 3 or power == 0.0:
        return 0
    rho = float(np.clip(centred[1:] @ centred[:-1] / power, -0.999, 0.999))
    alpha = 4.0 * rho**2 / (1.0 - rho**2) ** 2
    return int(min(size - 1, math.ceil(1.1447 * (alpha * size) ** (1.0 / 3.0))))


def estimate_correlation(jacobian) -> np.ndarray:
    """The estimates' correlation matrix from a least-squares Jacobian (columns in the
    fields' order): near +-1 where two fields trade off against each other; NaN in the row
    and column of a field the residuals do not determine (its standard error inf)."""
    jacobian = np.asarray(jacobian, dtype=float)
    size = jacobian.shape[1]
    result = np.full((size, size), np.nan)
    norms = np.linalg.norm(jacobian, axis=0)
    free = np.flatnonzero(norms > 0.0)
    if free.size == 0:
        return result
    _, singular, rows = np.linalg.svd(jacobian[:, free] / norms[free], full_matrices=False)
    determined = singular > UNDETERMINED * singular[0]
    covariance = (rows[determined].T / singular[determined] ** 2) @ rows[determined]
    spread = np.sqrt(np.diag(covariance))
    known = np.ones(free.size, dtype=bool)
    if not determined.all():
        known = ~np.any(np.abs(rows[~determined]) > 1e-3, axis=0)
    inner = covariance / np.outer(spread, spread)
    inner[~known, :] = np.nan
    inner[:, ~known] = np.nan
    result[np.ix_(free, free)] = np.clip(inner, -1.0, 1.0)
    return result


def field_value(model: dict, name: str):
    """The value of the field a grid key names, in the model."""
    from ..analysis.study import _PATH

    match = _PATH.match(name) if isinstance(name, str) else None
    if match is None or match.group(1) is None:
        raise ParameterError(
            f"parameters: {name!r} is not a model field; name plant.<field>, "
            "contact.<field> or law.<field> (contact[k]. / law[k]. for one of several)"
        )
    which, index, field = match.groups()
    item = model[which]
    if isinstance(item, (list, tuple)):
        if index is None:
            raise ParameterError(
                f"parameters: {name!r}: the model has {len(item)} {which}s; name one, "
                f"{which}[k].{field}"
            )
        if int(index) >= len(item):
            raise ParameterError(f"parameters: {name!r}: the model has {len(item)} {which}s")
        item = item[int(index)]
    elif index is not None and int(index) > 0:
        raise ParameterError(f"parameters: {name!r}: the model has one {which}")
    if not hasattr(item, field):
        hint = _FIELD_HINTS.get(field, "")
        raise ParameterError(
            f"parameters: {name!r}: {type(item).__name__} has no field {field!r}{hint}"
        )
    return getattr(item, field)


#: config keys that are not model fields, and the field that holds them
_FIELD_HINTS = {
    "inertia": "; a rotary joint's inertia is the oscillator's mass: name plant.mass",
    "torsional_stiffness": "; a rotary joint's stiffness is plant.stiffness",
    "torsional_damping": "; a rotary joint's damping is plant.damping",
    "damping_ratio": "; fit plant.damping (N s/m), the model's own field",
}
