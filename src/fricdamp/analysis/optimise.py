"""Design optimisation: the model parameters (a law's gain and boundary layer, a passive
normal force, a damper's stiffness, ...) that minimise (or maximise) a sweep metric within
bounds, under limits on other metrics.

The metrics are a parameter study's (:data:`fricdamp.analysis.study.METRICS`), read off a
receptance (or transmissibility) sweep: piecewise smooth in the parameters at best (the
peak moves from one frequency of the grid to the next), so the search is derivative-free:
a scan of the box (a parameter study, on the process pool), then Nelder-Mead from its best
feasible point, on the parameters' logarithms.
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

#: metrics larger is better for (the rest: smaller is better)
LARGER_IS_BETTER = ("peak_reduction", "energy_per_cycle_max")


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
    sweep: object = unit("", "the best evaluation's FrequencySweep")
    reference: object = unit("", "its free damper's sweep (None unless peak_reduction is used)")
    evaluations: np.ndarray = unit("", "(evaluations, keys): every evaluated combination")
    metric_values: np.ndarray = unit("", "the optimised metric at each (NaN: no usable point)")
    feasible: np.ndarray = unit("", "within the limits, every frequency periodic")
    scanned: int = unit("", "how many evaluations were the scan's")
    sweeps: int = unit("", "sweeps run (the free damper's included)")
    message: str = unit("", "why the search stopped")
    version: str = unit("", "fricdamp version")

    def plot(self):
        """The search (metric per evaluation, the best so far) and the best sweep; returns
        the figure."""
        from ..plotting import plot_optimisation

        return plot_optimisation(self)

    def save(self, folder: str | os.PathLike) -> list[Path]:
        """Write evaluations.csv (every evaluation), best_sweep.csv and optimisation.json."""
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
            "evaluations": len(self.metric_values),
            "scanned": self.scanned,
            "sweeps": self.sweeps,
            "message": self.message,
            "version": self.version,
        }
        return [
            table,
            *self.sweep.save(folder / "best_sweep.csv"),
            write_json(folder / "optimisation.json", summary),
        ]


def optimise(
    plant,
    contact,
    law,
    omegas,
    *,
    bounds: dict,
    metric: str = "peak_receptance",
    maximise: bool | None = None,
    limits: dict | None = None,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    scan: int = 3,
    max_sweeps: int = 80,
    min_periodic: float = 1.0,
    jobs: int | None = None,
    progress: bool = True,
    **sweep_options,
) -> Optimisation:
    """The parameters within ``bounds`` that optimise a sweep ``metric`` of the model.

    ``bounds`` maps grid keys (``law.gain``, ``law.eta``, ``law.normal_force``,
    ``contact.tangential_stiffness``, ``plant.damping``, ``force_amplitude``, ...; see
    :func:`fricdamp.parameter_study`) to (low, high), both > 0: the search runs on their
    logarithms. ``metric`` is one of the parameter study's metrics (peak_receptance,
    peak_amplitude, peak_reduction, friction_force_max, normal_force_max,
    energy_per_cycle_max, stroke_max; in a base-motion sweep peak_transmissibility),
    minimised, or maximised where ``maximise`` (None: peak_reduction and
    energy_per_cycle_max maximised, the rest minimised). ``limits`` (metric -> largest
    value) make an evaluation infeasible where a metric exceeds its limit, and so does a
    sweep with fewer than ``min_periodic`` of its frequencies periodic (default all: the
    metrics of a sweep leave its irregular points out, and a search would otherwise seek
    them).

    First a scan: ``scan`` values a key, log-spaced over its bounds, every combination (a
    parameter study on ``jobs`` processes); then Nelder-Mead from the best feasible
    point, one sweep an evaluation in this process, until the metric and the parameters
    settle (0.01 % of the metric, 0.1 % of each log-range) or ``max_sweeps`` sweeps are
    spent in all (the free damper's, which peak_reduction needs, included). The metrics
    are read on the ``omegas`` grid: a peak between two frequencies reads low, so make the
    grid fine where the peaks go. Refused: a bound that is not a positive (low, high), an
    unknown metric or limit, a scan too large for the budget.
    """
    names, low, high = _bounds(bounds)
    peak = "peak_receptance" if base_amplitude is None else "peak_transmissibility"
    known = [m for m in METRICS if m not in ("converged", "peak_omega", "peak_receptance")]
    known.insert(0, peak)  # a force sweep's peak, or a base-motion sweep's
    if metric not in known:
        raise ParameterError(f"metric {metric!r}: choose one of {known}")
    limits = {} if limits is None else dict(limits)
    for name, value in limits.items():
        if name not in known:
            raise ParameterError(f"limits: {name!r} is not a metric; choose among {known}")
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParameterError(f"limits: {name} = {value!r}; a limit is a finite number")
    maximise = metric in LARGER_IS_BETTER if maximise is None else bool(maximise)
    if not 0.0 <= float(min_periodic) <= 1.0:
        raise ParameterError(f"min_periodic must be a fraction in [0, 1], got {min_periodic!r}")
    scan = int(scan)
    if scan < 1:
        raise ParameterError(f"scan must be at least 1 value a key, got {scan}")
    omegas = array_1d("omegas", omegas, strictly_positive=True)
    needs_reference = metric == "peak_reduction" or "peak_reduction" in limits
    scan_sweeps = scan ** len(names) + 1  # and the free damper's, once per structure
    if scan_sweeps >= max_sweeps:
        raise ParameterError(
            f"the scan alone takes {scan_sweeps} sweeps, max_sweeps is {max_sweeps}: raise "
            "max_sweeps or lower scan"
        )
    amplitude = {"force_amplitude": force_amplitude, "base_amplitude": base_amplitude}
    logs_low, logs_high = np.log(low), np.log(high)
    span = logs_high - logs_low
    spread = np.linspace(0.0, 1.0, scan) if scan > 1 else np.array([0.5])
    grid = {
        name: [float(v) for v in np.exp(logs_low[i] + spread * span[i])]
        for i, name in enumerate(names)
    }
    study = parameter_study(
        plant,
        contact,
        law,
        omegas,
        **amplitude,
        grid=grid,
        jobs=jobs,
        progress=progress,
        **sweep_options,
    )
    sign = -1.0 if maximise else 1.0
    record = {
        "values": [],
        "metric": [],
        "feasible": [],
        "sweeps": [],
        "references": [],
        "metrics": [],
    }
    count = {"sweeps": len(study.sweeps) + len(set(map(id, study.references)))}

    def judge(values, metrics, sweep, reference):
        periodic = metrics["converged"] >= min_periodic * omegas.size
        within = all(
            math.isfinite(metrics[name]) and metrics[name] <= value
            for name, value in limits.items()
        )
        value = metrics[metric]
        ok = periodic and within and math.isfinite(value)
        record["values"].append(values)
        record["metric"].append(value)
        record["feasible"].append(ok)
        record["sweeps"].append(sweep)
        record["references"].append(reference)
        record["metrics"].append(metrics)
        return sign * value if ok else math.inf

    for k, sweep in enumerate(study.sweeps):
        metrics = {m: float(study.metric_values(m)[k]) for m in known} | {
            "converged": int(study.converged[k])
        }
        reference = study.references[k] if needs_reference else None
        judge([float(v) for v in study.values[k]], metrics, sweep, reference)
    scanned = len(record["metric"])
    references = {}
    scores = np.where(record["feasible"], sign * np.array(record["metric"]), np.inf)

    seen = {}  # evaluated points in the unit box (the search revisits the scan's): scores
    for values, score in zip(record["values"], scores, strict=True):
        point = (np.log(values) - logs_low) / np.where(span > 0, span, 1.0)
        seen[tuple(np.round(point, 12))] = float(score)

    def evaluate(point):
        point = np.clip(point, 0.0, 1.0)
        values = [float(v) for v in np.exp(logs_low + point * span)]
        key = tuple(np.round(point, 12))
        if key in seen:
            return seen[key]
        combination = dict(zip(names, values, strict=True))
        _, (model,) = grid_combinations(plant, contact, law, [combination], **amplitude)
        if count["sweeps"] >= max_sweeps:
            raise _Budget
        count["sweeps"] += 1
        sweep = _sweep_task(
            (model.plant, model.contact, model.law, model.amplitude, None, omegas, sweep_options)
        )
        reference = None
        if needs_reference:
            structure = tuple(repr(combination[n]) for n in names if not n.startswith("law"))
            if structure not in references:
                count["sweeps"] += 1
                references[structure] = _sweep_task(
                    (
                        model.plant,
                        model.contact,
                        free_laws(model.law),
                        model.amplitude,
                        None,
                        omegas,
                        sweep_options,
                    )
                )
            reference = references[structure]
        seen[key] = judge(values, _metrics(sweep, reference), sweep, reference)
        return seen[key]

    if not np.isfinite(scores).any():
        message = "no scanned combination is feasible: widen the bounds, relax the limits"
    else:
        message = _search(evaluate, record, sign, logs_low, span, scan, max_sweeps)
    feasible = np.array(record["feasible"], dtype=bool)
    scores = np.where(feasible, sign * np.array(record["metric"]), np.inf)
    if not feasible.any():
        raise ParameterError(
            f"no evaluation is feasible ({len(scores)} tried): every one exceeds a limit or "
            f"has frequencies without a periodic orbit (min_periodic {min_periodic}); "
            "widen the bounds or relax the limits"
        )
    best = int(np.argmin(scores))
    return Optimisation(
        names=tuple(names),
        bounds={n: (float(a), float(b)) for n, a, b in zip(names, low, high, strict=True)},
        metric=metric,
        maximise=maximise,
        limits=limits,
        best=dict(zip(names, record["values"][best], strict=True)),
        best_metrics=record["metrics"][best],
        sweep=record["sweeps"][best],
        reference=record["references"][best],
        evaluations=np.array(record["values"], dtype=float),
        metric_values=np.array(record["metric"], dtype=float),
        feasible=feasible,
        scanned=scanned,
        sweeps=count["sweeps"],
        message=message,
        version=__version__,
    )


def _search(evaluate, record, sign, logs_low, span, scan: int, max_sweeps: int) -> str:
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
                    "maxfev": max_sweeps,
                },
            )
        except _Budget:
            return f"the budget of {max_sweeps} sweeps is spent"
        message = str(found.message)
        improved = sign * found.fun * scale < scores[first] - 1e-4 * scale
        if not improved or step < 1e-2:
            return message
        step /= 2.0


class _Budget(Exception):
    """The sweep budget is spent (ends the search, not an error)."""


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
