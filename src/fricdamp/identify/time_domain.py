"""Numerical against experimental in the time domain: a measured record against the model
driven by the record's own inputs (its force, and its normal force replayed), sample by sample.

The frequency-domain comparison is :func:`fricdamp.identify.compare_receptance`. A record's
force drives the model as a :class:`fricdamp.ForceSeries`; its normal force, as a
:class:`fricdamp.laws.Schedule` (:func:`schedule_from`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._records import SavesJson
from .._records import unit as field_unit
from .._validate import array_1d, increasing, positive
from ..errors import ParameterError, SimulationError
from ._fields import START_KEY, FieldEstimates, field_names, fit_fields, model_field_names

#: how far a record's sample spacing may wander (relative) and still count as uniform
UNIFORM_SPACING = 1e-6


@dataclass(frozen=True)
class TimeHistoryComparison(SavesJson):
    """A measured time history against a simulated one, on the measured samples.

    ``quantity`` and ``unit`` name what is compared (displacement in m, an angle in rad).
    """

    label: str
    quantity: str
    unit: str
    time: np.ndarray = field_unit("s", "measured sample times inside the simulated span")
    measured: np.ndarray = field_unit("", "measured values (in ``unit``)")
    simulated: np.ndarray = field_unit("", "simulated values, interpolated onto the measured times")
    rms_error: float = field_unit("", "RMS of simulated - measured (in ``unit``)")
    normalised_rms_error: float = field_unit("", "rms_error over the RMS of the measured values")
    peak_error: float = field_unit("", "max |simulated| / max |measured| - 1")
    correlation: float = field_unit("", "Pearson correlation of simulated and measured")
    max_error: float = field_unit("", "largest |simulated - measured| (in ``unit``)")

    def plot(self):
        """Overlay and error against time; returns the figure."""
        from ..plotting import plot_time_history_comparison

        return plot_time_history_comparison(self)


def compare_time_history(
    measured_time,
    measured,
    simulated_time,
    simulated,
    *,
    label: str = "",
    quantity: str = "displacement",
    unit: str = "m",
    window: tuple[float, float] | None = None,
) -> TimeHistoryComparison:
    """Compare a measured time history with a simulated one (times in s, values in ``unit``).

    The simulated record is interpolated linearly onto the measured times inside its span
    (an exact simulation saved on the measured grid is used as it is); measured samples
    outside it, or outside ``window`` = (start, stop) in s where given (a transient from an
    unknown start left out, a saturated sensor's stretch), are left out. Refused: records
    of different lengths than their times,
    times not strictly increasing, values that are not finite, fewer than two measured
    samples inside the simulated span, and a measured record that is identically zero
    (the normalised error would mean nothing).
    """
    time = increasing("measured_time", array_1d("measured_time", measured_time))
    values = array_1d("measured", measured)
    sim_time = increasing("simulated_time", array_1d("simulated_time", simulated_time))
    sim_values = array_1d("simulated", simulated)
    if values.size != time.size or sim_values.size != sim_time.size:
        raise ParameterError(
            f"each record must have the length of its times: measured {values.size} values "
            f"at {time.size} times, simulated {sim_values.size} at {sim_time.size}"
        )
    # a rounding margin, so that a simulation saved on the measured grid covers its ends
    margin = 1e-9 * max(abs(sim_time[0]), abs(sim_time[-1]), sim_time[-1] - sim_time[0])
    inside = (time >= sim_time[0] - margin) & (time <= sim_time[-1] + margin)
    where = f"the simulated span {sim_time[0]:g}-{sim_time[-1]:g} s"
    if window is not None:
        low, high = _window(window)
        inside &= (time >= low) & (time <= high)
        where += f" and the window {low:g}-{high:g} s"
    if inside.sum() < 2:
        raise ParameterError(
            f"only {int(inside.sum())} measured samples lie inside {where}; need 2"
        )
    t, data = time[inside], values[inside]
    model = np.interp(t, sim_time, sim_values)
    data_rms = float(np.sqrt(np.mean(data**2)))
    if data_rms == 0.0:
        raise ParameterError("the measured record is zero throughout: nothing to compare with")
    error = model - data
    rms = float(np.sqrt(np.mean(error**2)))
    spread = np.std(model) * np.std(data)
    correlation = float(np.mean((model - model.mean()) * (data - data.mean())) / spread)
    return TimeHistoryComparison(
        label=label,
        quantity=quantity,
        unit=unit,
        time=t,
        measured=data,
        simulated=model,
        rms_error=rms,
        normalised_rms_error=rms / data_rms,
        peak_error=float(np.max(np.abs(model)) / np.max(np.abs(data)) - 1.0),
        correlation=correlation if spread > 0.0 else math.nan,
        max_error=float(np.max(np.abs(error))),
    )


def _window(window) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ParameterError(f"window must be (start, stop) in s, got {window!r}") from None
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ParameterError(f"window must be (start, stop) with start < stop, got {window!r}")
    return low, high


def uniform_spacing(name: str, time) -> float:
    """The sample interval of a uniformly sampled record (s); refused, with the worst
    departure, where the spacing varies by more than UNIFORM_SPACING (relative)."""
    times = increasing(name, array_1d(name, time))
    if times.size < 2:
        raise ParameterError(f"{name} must hold at least two samples, got {times.size}")
    steps = np.diff(times)
    spacing = float((times[-1] - times[0]) / (times.size - 1))
    worst = int(np.argmax(np.abs(steps - spacing)))
    if abs(steps[worst] - spacing) > UNIFORM_SPACING * spacing:
        raise ParameterError(
            f"{name} is not uniformly sampled: interval {worst} is {steps[worst]:.9g} s against "
            f"a mean of {spacing:.9g} s; resample the record onto a uniform grid"
        )
    return spacing


def record_step(time, what: str = "the record") -> float:
    """The simulation step of a record replayed from t = 0 (s): its uniform sample interval;
    refused where it is not uniform or does not start at 0."""
    spacing = uniform_spacing("time", time)
    start = float(np.asarray(time, dtype=float).reshape(-1)[0])
    if abs(start) > UNIFORM_SPACING * spacing:
        raise ParameterError(
            f"{what} must start at t = 0 (the simulation's start); it starts at {start:g} s: "
            "subtract its first time (every column of the record shifts alike)"
        )
    return spacing


def schedule_from(time, normal_force, *, scale: float = 1.0):
    """A :class:`fricdamp.laws.Schedule` replaying a uniformly sampled normal-force record
    (time in s from 0, force in N): ``normal_force[k]`` held from ``time[k]``, the last value
    held after the record. Negative readings (a load cell's noise about zero) are refused:
    clip them yourself if they are noise."""
    from ..laws import Schedule

    spacing = record_step(time, "a normal-force record replayed as a schedule")
    values = array_1d("normal_force", normal_force) * float(scale)
    if values.size != np.asarray(time).size:
        raise ParameterError(
            f"normal_force has {values.size} samples for {np.asarray(time).size} times"
        )
    if np.any(values < 0.0):
        bad = int(np.flatnonzero(values < 0.0)[0])
        raise ParameterError(
            f"normal_force[{bad}] is {values[bad]:g} N: a normal force is >= 0 (clip a load "
            "cell's noise about zero before replaying it)"
        )
    return Schedule(values, sample_period=spacing)


class _Record:
    """A uniformly sampled record (time from 0, s) made ready for fitting: its step, the
    samples inside the window and their measured RMS, the run that reproduces it."""

    def __init__(self, time, measured, *, excitation, dof, x0, v0, window, what):
        self.step = record_step(time, what)
        self.time = np.asarray(time, dtype=float).reshape(-1)
        self.measured = array_1d("measured", measured)
        if self.measured.size != self.time.size:
            raise ParameterError(
                f"{what}: measured has {self.measured.size} samples for {self.time.size} times"
            )
        self.fitted = np.ones(self.time.size, dtype=bool)
        self.window = window
        if window is not None:
            low, high = _window(window)
            self.fitted = (self.time >= low) & (self.time <= high)
            if self.fitted.sum() < 2:
                raise ParameterError(
                    f"{what}: only {int(self.fitted.sum())} samples lie inside the window "
                    f"{low:g}-{high:g} s; need 2"
                )
        self.size = int(self.fitted.sum())
        self.square_sum = float(np.sum(self.measured[self.fitted] ** 2))
        self.scale = math.sqrt(self.square_sum / self.size)
        if self.scale == 0.0:
            raise ParameterError(f"{what}: the measured record is zero throughout: nothing to fit")
        self.excitation, self.dof, self.x0, self.v0 = excitation, dof, x0, v0

    def initial(self, plant, which: str, dof: int) -> float:
        """The run's given start: x0 or v0 of ``dof`` (m, m/s)."""
        return float(self.start(plant, which)[dof])

    def start_scale(self, which: str) -> float:
        """The scale of a fitted start: the record's RMS (x0), or its finite-difference
        velocity's (v0)."""
        if which == "x0":
            return self.scale
        velocity = np.diff(self.measured) / self.step
        return float(np.sqrt(np.mean(velocity**2))) or self.scale / self.step

    def start(self, plant, which: str, overrides=None) -> np.ndarray:
        """The run's x0 or v0 per dof, with ``overrides`` ({(which, dof): value}) in place."""
        values = np.array(self.x0 if which == "x0" else self.v0, dtype=float).reshape(-1)
        if values.size == 1:
            values = np.full(plant.n_dof, values[0])
        for (name, dof), value in (overrides or {}).items():
            if name == which:
                values[dof] = value
        return values

    def response(self, plant, contact, law, start=None):
        """The model's ``dof`` displacement on the record's samples, from the record's start
        with ``start`` ({("x0" or "v0", dof): value}) in place; None where the run failed
        (a failed evaluation: the optimiser steps back)."""
        from ..sim import simulate

        try:
            result = simulate(
                plant,
                contact,
                law,
                self.excitation,
                dt=self.step,
                duration=self.step * (self.time.size - 1),
                x0=self.start(plant, "x0", start),
                v0=self.start(plant, "v0", start),
            )
        except SimulationError:
            return None
        if result.status != "ok":
            return None
        displacement = np.asarray(result.displacement)
        simulated = displacement[:, self.dof] if displacement.ndim > 1 else displacement
        return simulated if simulated.size == self.time.size else None

    def residuals(self, simulated, scale: float):
        """The fitted samples' errors over ``scale``; None for a failed run."""
        if simulated is None:
            return None
        return (simulated[self.fitted] - self.measured[self.fitted]) / scale

    def comparison(self, simulated, label: str, quantity: str, unit: str):
        return compare_time_history(
            self.time,
            self.measured,
            self.time,
            simulated,
            label=label,
            quantity=quantity,
            unit=unit,
            window=self.window,
        )


def _start_names(names, records, plant, joint: bool) -> dict:
    """The fitted starts among ``names``: {name: (record index, "x0" or "v0", dof)}."""
    found = {}
    for name in names:
        match = START_KEY.match(name) if isinstance(name, str) else None
        if match is None:
            continue
        test, which, dof = match.groups()
        if joint and test is None:
            raise ParameterError(
                f"parameters: {name!r}: name the record whose start is fitted, "
                f"test[k].{name} (k from 0, in the tests' order)"
            )
        if not joint and test is not None:
            raise ParameterError(
                f"parameters: {name!r}: test[k]. names a record of fit_time_history_model; "
                f"here the record's start is {name[name.index('.') + 1 :]}"
            )
        k = int(test or 0)
        if k >= len(records):
            raise ParameterError(f"parameters: {name!r}: there are {len(records)} tests")
        if dof is None and plant.n_dof > 1:
            raise ParameterError(
                f"parameters: {name!r}: the plant has {plant.n_dof} dofs; name one, {which}[d]"
            )
        if int(dof or 0) >= plant.n_dof:
            raise ParameterError(f"parameters: {name!r}: the plant has {plant.n_dof} dofs")
        found[name] = (k, which, int(dof or 0))
    return found


def _fit_records(model: dict, records, laws, scales, names, max_evaluations: int):
    """Fields of ``model`` (and fitted starts) fitted to records, each run with its law
    (``laws`` None: the model's own, one record); returns the fit, the fitted model's
    responses, each record's start (x0, v0 per dof) and the runs taken."""
    dofs = model["plant"].n_dof
    for k, record in enumerate(records):
        if not 0 <= int(record.dof) < dofs:
            which = f"test {k} " if laws is not None else ""
            raise ParameterError(
                f"{which}dof {record.dof}: the plant has {dofs} dof{'s' if dofs > 1 else ''} "
                f"(0-{dofs - 1})"
            )
    starts = _start_names(names, records, model["plant"], joint=laws is not None)
    model = dict(model)
    model["start"] = {
        name: records[k].initial(model["plant"], which, dof)
        for name, (k, which, dof) in starts.items()
    }
    linear = {name: records[k].start_scale(which) for name, (k, which, _) in starts.items()}
    runs = {"count": 0}

    def start_of(current, k):  # record k's fitted start entries, {(which, dof): value}
        return {
            (which, dof): current["start"][name]
            for name, (index, which, dof) in starts.items()
            if index == k
        }

    def responses(current):
        found = []
        for k, record in enumerate(records):
            runs["count"] += 1
            law = current["law"] if laws is None else laws[k]
            simulated = record.response(
                current["plant"], current["contact"], law, start_of(current, k)
            )
            if simulated is None:
                return None
            found.append(simulated)
        return found

    def residuals(current):
        found = responses(current)
        if found is None:
            return None
        return np.concatenate(
            [r.residuals(s, w) for r, s, w in zip(records, found, scales, strict=True)]
        )

    size = sum(record.size for record in records)
    fields = fit_fields(
        model, names, residuals, size, max_evaluations, linear, [r.size for r in records]
    )
    simulated = responses(fields.model)
    if simulated is None:
        raise SimulationError("the fitted model's run of a record failed")
    plant = fields.model["plant"]
    fitted_starts = [
        tuple(record.start(plant, which, start_of(fields.model, k)) for which in ("x0", "v0"))
        for k, record in enumerate(records)
    ]
    return fields, simulated, fitted_starts, runs["count"]


@dataclass(frozen=True)
class TimeHistoryFit(FieldEstimates):
    """Model fields fitted to a record by simulating it (least squares on the record's
    samples): the fields' estimates (see FieldEstimates), ``model`` = (plant, contact, law)
    with them, and ``comparison``, the record against that model."""

    model: tuple
    comparison: TimeHistoryComparison
    x0: np.ndarray = field_unit("m", "the run's start per dof: given, or fitted (x0, x0[d])")
    v0: np.ndarray = field_unit("m/s", "the run's start velocity per dof: given or fitted")
    simulations: int = field_unit("", "runs of the model the fit took")
    message: str = field_unit("", "the optimiser's reason for stopping")

    def plot(self):
        """The record against the fitted model; returns the figure."""
        return self.comparison.plot()


def fit_time_history(
    plant,
    contact,
    law,
    excitation,
    time,
    measured,
    parameters,
    *,
    dof: int = 0,
    x0=0.0,
    v0=0.0,
    quantity: str = "displacement",
    unit: str = "m",
    label: str = "",
    window: tuple[float, float] | None = None,
    max_simulations: int = 400,
) -> TimeHistoryFit:
    """Fit model fields to a measured record by simulating the record's run.

    The model (plant, contact, law; their values the starting guess) is driven by
    ``excitation`` from ``x0``, ``v0`` on the record's uniform grid (``time`` from 0, s; its
    interval the simulation step) and its ``dof`` displacement compared with ``measured``
    sample by sample: scipy's least_squares on the log of each field named in
    ``parameters`` (grid keys: ``plant.damping``, ``contact.friction_coefficient``,
    ``contact[1].tangential_stiffness``, ``law.normal_force``, ...), so every estimate stays
    of its starting sign and each must start non-zero. The exact integrator's response is
    continuous in the parameters (stick-slip instants move with them), so the fit is local:
    start within the basin (a frequency-domain fit's values, say). A control law in the loop
    can make the response chaotic in its parameters (see
    :class:`fricdamp.laws.BoundaryLayer`): replay the record's normal force
    (:func:`schedule_from`) rather than simulating the law. Standard errors from the
    Jacobian at the optimum and the residual variance (the noise taken white: a correlated
    noise makes them optimistic). ``window`` = (start, stop), s: only the samples inside it
    are fitted (the run still starts at t = 0). The run's start may be fitted too (a record
    cut from a longer run, a release whose velocity is unknown): ``x0`` and ``v0`` in
    ``parameters`` (``x0[d]``, ``v0[d]`` for dof d of a plant of several), fitted linearly
    from the given start (so they may be, or cross, zero); the result's ``x0`` and ``v0``
    are the run's start. Several records at once (one model, each record its own law and
    excitation): :func:`fit_time_history_model`.
    """
    names = field_names(parameters)
    record = _Record(
        time,
        measured,
        excitation=excitation,
        dof=dof,
        x0=x0,
        v0=v0,
        window=window,
        what="the record",
    )
    model = {"plant": plant, "contact": contact, "law": law}
    fields, (simulated,), ((x0, v0),), runs = _fit_records(
        model, [record], None, [record.scale], names, max_simulations
    )
    best = fields.model
    comparison = record.comparison(simulated, label, quantity, unit)
    return TimeHistoryFit(
        **fields.field_estimates(),
        model=(best["plant"], best["contact"], best["law"]),
        comparison=comparison,
        x0=x0,
        v0=v0,
        simulations=runs,
        message=fields.message,
    )


@dataclass(frozen=True)
class TimeHistoryTest:
    """One measured run for :func:`fit_time_history_model`: the law that set its normal
    force (a constant one, ``fd.laws.Passive(N)``, or the record's own normal force
    replayed, :func:`schedule_from`), the excitation that drove it (a
    :class:`fricdamp.ForceSeries` of its force; None: a free response from x0, v0), its
    uniform sample times (s, from 0: the simulation step), the measured response of
    ``dof`` (in the fit's unit), the model's start ``x0``, ``v0`` (m, m/s; per dof), the
    fitted ``window`` = (start, stop), s (None: every sample), and the standard deviation
    of the record's measurement ``noise`` (in the fit's unit; None: the same in every
    record of the fit)."""

    law: object
    excitation: object
    time: np.ndarray
    measured: np.ndarray
    dof: int = 0
    x0: object = 0.0
    v0: object = 0.0
    window: tuple[float, float] | None = None
    noise: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if self.noise is not None:
            object.__setattr__(self, "noise", positive("noise", self.noise))
        time = np.array(self.time, dtype=float).reshape(-1)
        measured = np.array(self.measured, dtype=float).reshape(-1)
        time.flags.writeable = measured.flags.writeable = False
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "measured", measured)
        self._record()  # validated now: a bad record is refused where it is made

    def _record(self) -> _Record:
        return _Record(
            self.time,
            self.measured,
            excitation=self.excitation,
            dof=self.dof,
            x0=self.x0,
            v0=self.v0,
            window=self.window,
            what=f"test {self.label!r}" if self.label else "the test",
        )


@dataclass(frozen=True)
class TimeHistoryModelFit(FieldEstimates):
    """Model fields fitted to several records at once by simulating each: the fields'
    estimates (see FieldEstimates), ``model`` = (plant, contact) with them, and
    ``comparisons``, each record against that model (with its own law and excitation)."""

    model: tuple
    comparisons: tuple
    starts: tuple = field_unit("", "each record's run start (x0 in m, v0 in m/s, per dof)")
    simulations: int = field_unit("", "runs of the model the fit took (one per record each)")
    message: str = field_unit("", "the optimiser's reason for stopping")

    def plot(self):
        """Each record against the fitted model, a column each; returns the figure."""
        from ..plotting import plot_time_history_comparison

        return plot_time_history_comparison(self.comparisons)


def fit_time_history_model(
    plant,
    contact,
    tests,
    parameters,
    *,
    quantity: str = "displacement",
    unit: str = "m",
    max_evaluations: int = 200,
) -> TimeHistoryModelFit:
    """Fit plant and contact fields to several measured records at once, each simulated
    with its own law and excitation (:class:`TimeHistoryTest`: runs at several normal
    forces, say, where one record alone leaves a contact's stiffness and friction
    coefficient trading off).

    As :func:`fit_time_history` (least squares on the log of each field ``parameters``
    names, from the model's values; standard errors from the Jacobian and the residual
    variance), on the records' residuals stacked. Records from one sensor share its noise,
    so every sample's error weighs alike (least squares is then the maximum-likelihood fit
    for white noise, and a record twice as long counts twice); where the records' noise
    differs, give every test its ``noise`` and each record's errors are divided by it.
    Law fields are refused (each test gives its own law); a record's start is fitted as
    ``test[k].x0``, ``test[k].v0`` (``test[k].x0[d]``; k from 0 in the tests' order).
    ``max_evaluations`` bounds the optimiser's evaluations, each a run of every record.
    """
    names = model_field_names(parameters, "fit_time_history_model")
    tests = tuple(tests) if not isinstance(tests, TimeHistoryTest) else (tests,)
    if not tests or not all(isinstance(t, TimeHistoryTest) for t in tests):
        raise ParameterError(
            "tests must be a non-empty sequence of fricdamp.identify.TimeHistoryTest, "
            f"got {tests!r}"
        )
    records = [test._record() for test in tests]
    noises = [test.noise for test in tests]
    if all(noise is None for noise in noises):
        # one sensor's noise in every record: absolute errors (over the records' pooled RMS)
        pooled = math.sqrt(sum(r.square_sum for r in records) / sum(r.size for r in records))
        scales = [pooled] * len(records)
    elif any(noise is None for noise in noises):
        missing = [t.label or f"record {k + 1}" for k, t in enumerate(tests) if t.noise is None]
        raise ParameterError(
            f"tests {missing} give no noise: give every test's noise (each record's residuals "
            "are divided by it) or none (one noise level in every record)"
        )
    else:
        scales = noises
    model = {"plant": plant, "contact": contact, "law": None}
    fields, simulated, starts, runs = _fit_records(
        model, records, [t.law for t in tests], scales, names, max_evaluations
    )
    best = fields.model
    comparisons = tuple(
        record.comparison(response, test.label or f"record {k + 1}", quantity, unit)
        for k, (test, record, response) in enumerate(zip(tests, records, simulated, strict=True))
    )
    return TimeHistoryModelFit(
        **fields.field_estimates(),
        model=(best["plant"], best["contact"]),
        comparisons=comparisons,
        starts=tuple(starts),
        simulations=runs,
        message=fields.message,
    )
