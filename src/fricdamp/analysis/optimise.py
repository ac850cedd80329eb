"""Design optimisation: the model parameters (a law's gain and boundary layer, a passive
normal force, a damper's stiffness, ...) that minimise (or maximise) a metric within
bounds, under limits on other metrics.

The metrics are a parameter study's (:data:`fricdamp.analysis.study.METRICS`, read off a
receptance or transmissibility sweep) or a time-history study's (over a suite of records:
:data:`fricdamp.analysis.time_history.METRICS`): piecewise smooth in the parameters at
best (a sweep's peak moves from one frequency of the grid to the next, a run's stick-slip
pattern changes), so the search is derivative-free: a scan of the box (a study, on the
process pool), then Nelder-Mead from its best feasible point, on the parameters'
logarithms.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._records import unit
from .._validate import array_1d
from ..errors import ParameterError
from .study import METRICS, _metrics, _sweep_task, free_laws, grid_combinations, parameter_study
from .sweep import _progress

#: metrics larger is better for (the rest: smaller is better)
LARGER_IS_BETTER = ("peak_reduction", "energy_per_cycle_max", "friction_energy_share")


@dataclass(frozen=True)
class Optimisation:
    """The best parameters found, the sweep there and every evaluation on the way."""

    names: tuple = unit("", "the optimised keys (grid keys)")
    bounds: dict = unit("", "key -> (low, high)")
    metric: str = unit("", "the metric optimised")
    maximise: bool = unit("", "True: larger is better")
    limits: dict = unit("", "metric -> largest value allowed")
    best: dict = unit("", "key -> value at the best feasible evaluation")
    best_metrics: dict = unit("", "every metric there")
    start: dict | None = unit("", "the design given to beat (evaluation 0), or None")
    start_metrics: dict | None = unit("", "its metrics")
    sweep: object = unit("", "the best evaluation's FrequencySweep (None for records)")
    reference: object = unit("", "its free damper's sweep (None unless peak_reduction is used)")
    records: dict | None = unit("", "a suite's best: metric -> {record: value} (None for sweeps)")
    evaluations: np.ndarray = unit("", "(evaluations, keys): every evaluated combination")
    metric_values: np.ndarray = unit("", "the optimised metric at each (NaN: no usable point)")
    feasible: np.ndarray = unit("", "within the limits, every frequency periodic")
    scanned: int = unit("", "how many evaluations were the scan's")
    runs: int = unit("", "sweeps or simulations run (the free damper's included)")
    message: str = unit("", "why the search stopped")
    version: str = unit("", "fricdamp version")

    def plot(self):
        """The search (metric per evaluation, the best so far) and the best sweep; returns
        the figure."""
        from ..plotting import plot_optimisation

        return plot_optimisation(self)

    def save(self, folder: str | os.PathLike) -> list[Path]:
        """Write evaluations.csv (every evaluation), optimisation.json and (a sweep
        search) best_sweep.csv."""
        from ..runs import write_json, write_table

        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        rows = [
            [*map(float, values), value, bool(ok), k < self.scanned]
            for k, (values, value, ok) in enumerate(
                zip(self.evaluations, self.metric_values, self.feasible, strict=True)
            )
        ]
        table = write_table(
            folder / "evaluations.csv", [*self.names, self.metric, "feasible", "scan"], rows
        )
        summary = {
            "metric": self.metric,
            "maximise": self.maximise,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "limits": self.limits,
            "best": self.best,
            "best_metrics": self.best_metrics,
            "start": self.start,
            "start_metrics": self.start_metrics,
            "evaluations": len(self.metric_values),
            "scanned": self.scanned,
            "runs": self.runs,
            "records": self.records,
            "message": self.message,
            "version": self.version,
        }
        sweeps = [] if self.sweep is None else self.sweep.save(folder / "best_sweep.csv")
        return [table, *sweeps, write_json(folder / "optimisation.json", summary)]


def optimise(
    plant,
    contact,
    law,
    omegas=None,
    *,
    bounds: dict,
    metric: str | None = None,
    maximise: bool | None = None,
    limits: dict | None = None,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    excitations=None,
    dt: float | None = None,
    duration: float | None = None,
    aggregate: str = "mean",
    start: dict | None = None,
    scan: int = 3,
    max_evaluations: int = 80,
    min_periodic: float = 1.0,
    jobs: int | None = None,
    progress: bool = True,
    **options,
) -> Optimisation:
    """The parameters within ``bounds`` that optimise a ``metric`` of the model's sweeps
    (``omegas``, rad/s, and the force or support amplitude) or of its runs under a suite of
    records (``excitations``, ``dt``, ``duration``, as for
    :func:`fricdamp.time_history_study`; each metric over the suite by ``aggregate``,
    "mean" or "max": the worst record).

    ``bounds`` maps grid keys (``law.gain``, ``law.eta``, ``law.normal_force``,
    ``contact.tangential_stiffness``, ``plant.damping``, ``force_amplitude``, ...; see
    :func:`fricdamp.parameter_study`) to (low, high), both > 0: the search runs on their
    logarithms. ``metric`` is one of the study's metrics: of a parameter study
    (peak_receptance by default, peak_amplitude, peak_reduction, friction_force_max,
    normal_force_max, energy_per_cycle_max, stroke_max; in a base-motion sweep
    peak_transmissibility) or of a time-history study (peak_displacement by default,
    rms_displacement, peak_velocity, peak_absolute_acceleration, peak_stroke,
    peak_friction_force, peak_normal_force, friction_energy_share, peak_reduction);
    minimised, or maximised where ``maximise`` (None: peak_reduction,
    energy_per_cycle_max and friction_energy_share maximised, the rest minimised).
    ``limits`` (metric -> largest value) make an evaluation infeasible where a metric
    exceeds its limit, and so does a sweep with fewer than ``min_periodic`` of its
    frequencies periodic (default all: the metrics of a sweep leave its irregular points
    out, and a search would otherwise seek them) or a suite with a failed run.

    First a scan: ``scan`` values a key, log-spaced over its bounds, every combination (a
    study on ``jobs`` processes); then Nelder-Mead from the best feasible point, one
    evaluation (a sweep, or the suite's runs) at a time in this process, until the metric
    and the parameters settle (0.01 % of the metric, 0.1 % of each log-range; restarted
    with a smaller simplex while it improves) or ``max_evaluations`` (the scan's
    included) are spent. Sweep metrics are read on the ``omegas`` grid: a peak between two
    frequencies reads low, so make the grid fine where the peaks go. ``start`` (key ->
    value, within the bounds): a design to beat, evaluated first (the result's ``start``
    and ``start_metrics``; the search starts from it where it is the best so far).
    ``options`` go to
    each sweep (steps_per_period, ...) or run (method, x0, ...). Refused: a bound that is
    not a positive (low, high), an unknown metric or limit, a scan too large for the
    budget, both or neither of omegas and excitations.
    """
    names, low, high = _bounds(bounds)
    if (omegas is None) == (excitations is None):
        raise ParameterError(
            "give omegas (a sweep's frequencies) or excitations (a suite of records), not "
            "both or neither"
        )
    if omegas is not None:
        problem = _Sweeps(plant, contact, law, omegas, force_amplitude, base_amplitude, options)
        if dt is not None or duration is not None:
            raise ParameterError("dt and duration are for excitations; a sweep has omegas")
    else:
        if force_amplitude is not None or base_amplitude is not None:
            raise ParameterError(
                "force_amplitude and base_amplitude are for sweeps; scale the records instead"
            )
        problem = _Histories(plant, contact, law, excitations, dt, duration, aggregate, options)
    metric = problem.metrics[0] if metric is None else metric
    problem.check(metric, limits)
    maximise = metric in LARGER_IS_BETTER if maximise is None else bool(maximise)
    if not 0.0 <= float(min_periodic) <= 1.0:
        raise ParameterError(f"min_periodic must be a fraction in [0, 1], got {min_periodic!r}")
    problem.needs_reference = metric == "peak_reduction" or "peak_reduction" in (limits or {})
    return _optimise(
        problem,
        names,
        low,
        high,
        metric,
        maximise,
        limits,
        start,
        scan,
        max_evaluations,
        min_periodic,
        jobs,
        progress,
    )


def search(
    evaluate,
    bounds: dict,
    *,
    metric: str,
    maximise: bool = False,
    limits: dict | None = None,
    start: dict | None = None,
    scan: int = 3,
    max_evaluations: int = 80,
    progress: bool = True,
) -> Optimisation:
    """:func:`optimise`'s search on a function of your own: ``evaluate(values)`` takes
    {name: value} (the names of ``bounds``, each value within its (low, high), both > 0)
    and returns {metric name: number} (the same names every call; a NaN or an exception
    of fricdamp's, a ParameterError or SimulationError, is an infeasible point). The
    named ``metric`` is minimised (maximised where ``maximise``) with the ``limits``
    (metric -> largest value) held, by a scan of ``scan`` values a key and Nelder-Mead on
    the logarithms, within ``max_evaluations`` calls (all in this process). For what
    fricdamp's studies cannot compute: a controller run through a rig loop, a metric of
    your own."""
    if not callable(evaluate):
        raise ParameterError(f"evaluate must be a function of {{name: value}}, got {evaluate!r}")
    names, low, high = _bounds(bounds)
    problem = _Function(evaluate)
    problem.check(metric, limits)
    return _optimise(
        problem,
        names,
        low,
        high,
        metric,
        bool(maximise),
        limits,
        start,
        scan,
        max_evaluations,
        1.0,
        1,
        progress,
    )


def _optimise(
    problem,
    names,
    low,
    high,
    metric,
    maximise,
    limits,
    start,
    scan,
    max_evaluations,
    min_periodic,
    jobs,
    progress,
) -> Optimisation:
    """The scan and the search of a problem (_Sweeps, _Histories or _Function)."""
    limits = {} if limits is None else dict(limits)
    scan = int(scan)
    if scan < 1:
        raise ParameterError(f"scan must be at least 1 value a key, got {scan}")
    first = scan ** len(names) + (start is not None)
    if first >= max_evaluations:
        raise ParameterError(
            f"the scan alone takes {first} evaluations, max_evaluations is "
            f"{max_evaluations}: raise max_evaluations or lower scan"
        )
    if start is not None:
        if not isinstance(start, dict) or sorted(start) != sorted(names):
            raise ParameterError(
                f"start must give a value for each of {names} (the bounds' keys), got {start!r}"
            )
        for name, a, b in zip(names, low, high, strict=True):
            if not a <= float(start[name]) <= b:
                raise ParameterError(
                    f"start[{name!r}] = {start[name]!r} lies outside ({a:g}, {b:g})"
                )
    logs_low, span = np.log(low), np.log(high) - np.log(low)
    spread = np.linspace(0.0, 1.0, scan) if scan > 1 else np.array([0.5])
    grid = {  # within the bounds to the last bit (the exponential rounds)
        name: [float(v) for v in np.clip(np.exp(logs_low[i] + spread * span[i]), low[i], high[i])]
        for i, name in enumerate(names)
    }
    sign = -1.0 if maximise else 1.0
    record = {"values": [], "metric": [], "feasible": [], "metrics": [], "details": []}

    def judge(values, metrics, details):
        within = all(
            math.isfinite(metrics[name]) and metrics[name] <= value
            for name, value in limits.items()
        )
        value = metrics[metric]
        ok = problem.complete(metrics, min_periodic) and within and math.isfinite(value)
        record["values"].append(values)
        record["metric"].append(value)
        record["feasible"].append(ok)
        record["metrics"].append(metrics)
        record["details"].append(details)
        return sign * value if ok else math.inf

    if start is not None:  # the design to beat, evaluation 0
        given = {name: float(start[name]) for name in names}
        judge(list(given.values()), *problem.evaluate(given))
    for values, metrics, details in problem.scan(grid, jobs, progress):
        judge(values, metrics, details)
    scanned = len(record["metric"])
    scores = np.where(record["feasible"], sign * np.array(record["metric"]), np.inf)
    seen = {}  # evaluated points in the unit box (the search revisits the scan's): scores
    for values, score in zip(record["values"], scores, strict=True):
        point = (np.log(values) - logs_low) / np.where(span > 0, span, 1.0)
        seen[tuple(np.round(point, 12))] = float(score)

    bar = _progress(max_evaluations - scanned, progress, "search", "evaluation")

    def evaluate(point):
        point = np.clip(point, 0.0, 1.0)
        key = tuple(np.round(point, 12))
        if key not in seen:
            if len(record["metric"]) >= max_evaluations:
                raise _Budget
            values = [float(v) for v in np.clip(np.exp(logs_low + point * span), low, high)]
            combination = dict(zip(names, values, strict=True))
            seen[key] = judge(values, *problem.evaluate(combination))
            bar.update(1)
        return seen[key]

    if not np.isfinite(scores).any():
        message = "no scanned combination is feasible: widen the bounds, relax the limits"
    else:
        message = _search(evaluate, record, sign, logs_low, span, scan, max_evaluations)
    bar.close()
    feasible = np.array(record["feasible"], dtype=bool)
    scores = np.where(feasible, sign * np.array(record["metric"]), np.inf)
    if not feasible.any():
        raise ParameterError(
            f"no evaluation is feasible ({len(scores)} tried): every one exceeds a limit, "
            f"{problem.incomplete}; widen the bounds or relax the limits"
        )
    best = int(np.argmin(scores))
    sweep, reference, per_record = record["details"][best]
    return Optimisation(
        names=tuple(names),
        bounds={n: (float(a), float(b)) for n, a, b in zip(names, low, high, strict=True)},
        metric=metric,
        maximise=maximise,
        limits=limits,
        best=dict(zip(names, record["values"][best], strict=True)),
        best_metrics=record["metrics"][best],
        start=None if start is None else dict(zip(names, record["values"][0], strict=True)),
        start_metrics=None if start is None else record["metrics"][0],
        sweep=sweep,
        reference=reference,
        records=per_record,
        evaluations=np.array(record["values"], dtype=float),
        metric_values=np.array(record["metric"], dtype=float),
        feasible=feasible,
        scanned=scanned,
        runs=problem.runs,
        message=message,
        version=__version__,
    )


class _Problem:
    """What an optimisation evaluates; ``metrics`` names what an evaluation returns."""

    metrics: tuple = ()
    needs_reference = False
    incomplete = ""

    def check(self, metric, limits) -> None:
        """Refuse a metric or limit the evaluations do not give, or a bad limit."""
        known = list(self.metrics)
        if metric not in known:
            raise ParameterError(f"metric {metric!r}: choose one of {known}")
        for name, value in (limits or {}).items():
            if name not in known:
                raise ParameterError(f"limits: {name!r} is not a metric; choose among {known}")
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(f"limits: {name} = {value!r}; a limit is a finite number")

    def complete(self, metrics, min_periodic: float) -> bool:
        return True


class _Function(_Problem):
    """Evaluations by a function of the user's: details (None, None, None)."""

    incomplete = "or gives a metric that is not a number"

    def __init__(self, function):
        self.function = function
        self.runs = 0

    def check(self, metric, limits) -> None:  # the names are the function's: seen later
        for name, value in (limits or {}).items():
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(f"limits: {name} = {value!r}; a limit is a finite number")
        self.wanted = (metric, *(limits or {}))

    def scan(self, grid, jobs, progress):
        import itertools

        names = list(grid)
        bar = _progress(math.prod(len(v) for v in grid.values()), progress, "scan", "evaluation")
        for values in itertools.product(*grid.values()):
            metrics, details = self.evaluate(dict(zip(names, values, strict=True)))
            bar.update(1)
            yield list(values), metrics, details
        bar.close()

    def evaluate(self, combination):
        from ..errors import SimulationError

        self.runs += 1
        try:
            metrics = self.function(dict(combination))
        except (ParameterError, SimulationError) as error:
            return {name: math.nan for name in self.wanted} | {"error": str(error)}, (
                None,
                None,
                None,
            )
        if not isinstance(metrics, dict):
            raise ParameterError(f"evaluate returned {metrics!r}; it returns {{metric: number}}")
        missing = [name for name in self.wanted if name not in metrics]
        if missing:
            raise ParameterError(
                f"evaluate returned no {missing} (it gave {sorted(metrics)}): name a metric "
                "and limits it returns"
            )
        return dict(metrics), (None, None, None)


class _Sweeps(_Problem):
    """Evaluations by frequency sweep: details (sweep, its free damper's or None, None)."""

    incomplete = "or has frequencies without a periodic orbit (see min_periodic)"

    def __init__(self, plant, contact, law, omegas, force_amplitude, base_amplitude, options):
        self.model = (plant, contact, law)
        self.omegas = array_1d("omegas", omegas, strictly_positive=True)
        self.amplitude = {"force_amplitude": force_amplitude, "base_amplitude": base_amplitude}
        self.options = options
        peak = "peak_receptance" if base_amplitude is None else "peak_transmissibility"
        rest = [m for m in METRICS if m not in ("converged", "peak_omega", "peak_receptance")]
        self.metrics = (peak, *rest)  # a force sweep's peak, or a base-motion sweep's
        self.needs_reference = False
        self.runs = 0  # sweeps, the free damper's included
        self.references = {}

    def complete(self, metrics, min_periodic: float) -> bool:
        return metrics["converged"] >= min_periodic * self.omegas.size

    def scan(self, grid, jobs, progress):
        study = parameter_study(
            *self.model,
            self.omegas,
            **self.amplitude,
            grid=grid,
            jobs=jobs,
            progress=progress,
            **self.options,
        )
        self.runs += len(study.sweeps) + len(set(map(id, study.references)))
        for k, sweep in enumerate(study.sweeps):
            metrics = {m: float(study.metric_values(m)[k]) for m in self.metrics}
            metrics["converged"] = int(study.converged[k])
            reference = study.references[k] if self.needs_reference else None
            yield [float(v) for v in study.values[k]], metrics, (sweep, reference, None)

    def evaluate(self, combination):
        _, (model,) = grid_combinations(*self.model, [combination], **self.amplitude)
        sweep = self._sweep(model, model.law)
        reference = None
        if self.needs_reference:
            structure = tuple(repr(v) for k, v in combination.items() if not k.startswith("law"))
            if structure not in self.references:
                self.references[structure] = self._sweep(model, free_laws(model.law))
            reference = self.references[structure]
        return _metrics(sweep, reference), (sweep, reference, None)

    def _sweep(self, model, law):
        self.runs += 1
        return _sweep_task(
            (model.plant, model.contact, law, model.amplitude, None, self.omegas, self.options)
        )


class _Histories(_Problem):
    """Evaluations by a suite of runs: details (None, None, {metric: per-record values})."""

    incomplete = "or has a run that failed"

    def __init__(self, plant, contact, law, excitations, dt, duration, aggregate, options):
        from .time_history import METRICS as HISTORY_METRICS

        if dt is None or duration is None:
            raise ParameterError("a suite of records needs dt and duration (s)")
        if aggregate not in ("mean", "max"):
            raise ParameterError(f"aggregate must be 'mean' or 'max', got {aggregate!r}")
        self.model, self.excitations = (plant, contact, law), excitations
        self.dt, self.duration, self.aggregate, self.options = dt, duration, aggregate, options
        self.metrics = HISTORY_METRICS
        self.needs_reference = False
        self.runs = 0  # simulations, the free damper's included

    def complete(self, metrics, min_periodic: float) -> bool:
        return metrics["failed"] == 0

    def scan(self, grid, jobs, progress):
        return self._study(grid, jobs, progress)

    def evaluate(self, combination):
        ((_, metrics, details),) = self._study([combination], 1, False)
        return metrics, details

    def _study(self, grid, jobs, progress):
        from .time_history import time_history_study

        study = time_history_study(
            *self.model,
            self.excitations,
            dt=self.dt,
            duration=self.duration,
            grid=grid,
            jobs=jobs,
            progress=progress,
            **self.options,
        )
        structure = [i for i, name in enumerate(study.names) if not name.startswith("law")]
        references = len({tuple(repr(row[i]) for i in structure) for row in study.values})
        self.runs += study.errors.size + references * len(study.records)
        reduce = np.mean if self.aggregate == "mean" else np.max
        found = []
        for k in range(len(study.values)):
            per_record = {m: getattr(study, m)[k] for m in self.metrics}
            metrics = {m: float(reduce(values)) for m, values in per_record.items()}
            metrics["failed"] = int(np.sum(study.errors[k] != ""))
            per_record = {
                m: dict(zip(study.records, map(float, v), strict=True))
                for m, v in per_record.items()
            }
            found.append(([float(v) for v in study.values[k]], metrics, (None, None, per_record)))
        return found


def _search(evaluate, record, sign, logs_low, span, scan: int, budget: int) -> str:
    """Nelder-Mead in the unit box from the best feasible evaluation so far, restarted
    from the new best with a simplex half the size while a run improves it (a simplex
    pressed flat against a bound, or shrunk away from infeasible points, stops early);
    returns why the search stopped."""
    import scipy.optimize

    step = 0.5 / max(scan - 1, 1)  # half the scan's spacing, inwards from a bound
    message = ""
    while True:
        scores = np.where(record["feasible"], sign * np.array(record["metric"]), np.inf)
        first = int(np.argmin(scores))
        start = (np.log(record["values"][first]) - logs_low) / np.where(span > 0, span, 1.0)
        scale = abs(record["metric"][first]) or 1.0
        simplex = [start]
        for i in range(start.size):
            vertex = start.copy()
            vertex[i] += step if start[i] + step <= 1.0 else -step
            simplex.append(vertex)
        try:
            found = scipy.optimize.minimize(
                lambda point, scale=scale: evaluate(point) / scale,
                start,
                method="Nelder-Mead",
                bounds=[(0.0, 1.0)] * start.size,
                options={
                    "initial_simplex": np.array(simplex),
                    "xatol": 1e-3,
                    "fatol": 1e-4,
                    "maxfev": budget,
                },
            )
        except _Budget:
            return f"the budget of {budget} evaluations is spent"
        message = str(found.message)
        improved = sign * found.fun * scale < scores[first] - 1e-4 * scale
        if not improved or step < 1e-2:
            return message
        step /= 2.0


class _Budget(Exception):
    """The evaluation budget is spent (ends the search, not an error)."""


def _bounds(bounds) -> tuple[list[str], np.ndarray, np.ndarray]:
    if not isinstance(bounds, dict) or not bounds:
        raise ParameterError(
            "bounds must map at least one grid key to (low, high), e.g. {'law.gain': (1e5, 1e7)}"
        )
    names, low, high = [], [], []
    for name, pair in bounds.items():
        try:
            a, b = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ParameterError(f"bounds[{name!r}] must be (low, high), got {pair!r}") from None
        if not (math.isfinite(a) and math.isfinite(b) and 0.0 < a < b):
            raise ParameterError(
                f"bounds[{name!r}] = {pair!r}: need 0 < low < high (the search runs on logarithms)"
            )
        names.append(str(name))
        low.append(a)
        high.append(b)
    return names, np.array(low), np.array(high)
