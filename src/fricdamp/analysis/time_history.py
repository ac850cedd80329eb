"""Time-history studies: peak responses of simulations over a parameter grid and a suite of
excitations (earthquake records, say).

Each combination of the grid (plant, contact and law fields, as for parameter_study) is
simulated under every excitation of the suite, and each run is reduced at once to the
figures a design comparison needs: the peak and RMS displacement of a dof (relative to the
ground under a GroundAcceleration), its peak velocity and absolute acceleration, the peak
friction and normal forces, the share of the input energy the contacts dissipated, and how
far the peak lies below the free damper's (every normal force 0, same structure and
excitation), in dB. The mean over the suite is each combination's summary (the practice
of seismic design codes, which ask for the mean of the peaks over several records).
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import write_table
from .._pool import process_pool
from .._records import unit as _unit
from .._validate import positive
from ..errors import ParameterError
from .study import _plain, free_laws, grid_combinations, grid_values
from .sweep import _progress

#: the figures of every run, in the order of the tables' columns
METRICS = (
    "peak_displacement",
    "rms_displacement",
    "peak_velocity",
    "peak_absolute_acceleration",
    "peak_stroke",
    "peak_friction_force",
    "peak_normal_force",
    "friction_energy_share",
    "peak_reduction",
)


@dataclass(frozen=True)
class TimeHistoryStudy:
    """Per grid combination and excitation, the figures of one simulation; each metric is
    an array (combinations, records), in grid order (the last key fastest) and suite order.
    ``mean(metric)`` is the mean over the suite, per combination."""

    names: tuple = _unit("", "the grid keys, in grid order")
    values: np.ndarray = _unit("", "(combinations, keys): each combination's values")
    records: tuple = _unit("", "the excitations' names, in suite order")
    dof: int = _unit("", "the dof whose displacement and velocity are reported")
    peak_displacement: np.ndarray = _unit("m", "largest |x| of the dof over the run")
    rms_displacement: np.ndarray = _unit("m", "RMS of x over the run (every step)")
    peak_velocity: np.ndarray = _unit("m/s", "largest |x'| of the dof")
    peak_absolute_acceleration: np.ndarray = _unit(
        "m/s^2", "largest |absolute acceleration| of the dof (see absolute_acceleration)"
    )
    peak_stroke: np.ndarray = _unit(
        "m",
        "largest |deformation| of any contact (a brace's stroke: between two floors of a "
        "chain, the inter-storey drift); 0 without contacts",
    )
    peak_friction_force: np.ndarray = _unit("N", "largest |friction force| of any contact")
    peak_normal_force: np.ndarray = _unit("N", "largest normal force of any contact")
    friction_energy_share: np.ndarray = _unit(
        "1", "friction dissipation over the input work at the end of the run"
    )
    peak_reduction: np.ndarray = _unit(
        "dB",
        "20 log10 of the free damper's peak displacement (every normal force 0, same "
        "structure and excitation) over this one's",
    )
    errors: np.ndarray = _unit("", "(combinations, records): '' or why the run failed (NaNs)")
    parameters: dict = _unit("", "simulation options, the base model and the grid")
    version: str = _unit("", "fricdamp version")

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metric names, in table order."""
        return METRICS

    def mean(self, metric: str) -> np.ndarray:
        """A metric's mean over the suite of excitations, per combination (NaN where a run
        failed)."""
        if metric not in METRICS:
            raise ParameterError(f"metric must be one of {METRICS}, got {metric!r}")
        return np.mean(getattr(self, metric), axis=1)

    def metric_values(self, metric: str) -> np.ndarray:
        """The values a figure of the grid shows for a metric: its mean over the suite."""
        return self.mean(metric)

    def table(self) -> tuple[list[str], list[list]]:
        """(header, rows): one row per combination and excitation, its values, the record,
        then the metrics, units in the header."""
        units = {f.name: f.metadata["unit"] for f in dataclasses.fields(self)}
        header = [*self.names, "record"]
        header += [f"{name} [{units[name]}]" if units[name] else name for name in METRICS]
        header.append("error")
        rows = []
        for i in range(self.values.shape[0]):
            for j, record in enumerate(self.records):
                row = [_plain(v) for v in self.values[i]] + [record]
                row += [float(getattr(self, name)[i, j]) for name in METRICS]
                rows.append(row + [str(self.errors[i, j])])
        return header, rows

    def save(self, folder: str | os.PathLike) -> list[Path]:
        """Write ``runs.csv`` (the table: a row per run) and ``study.csv`` (a row per
        combination: the means over the suite) into folder, atomically; returns the paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        units = {f.name: f.metadata["unit"] for f in dataclasses.fields(self)}
        header = list(self.names) + [
            f"mean {name} [{units[name]}]" if units[name] else f"mean {name}" for name in METRICS
        ]
        means = {name: self.mean(name) for name in METRICS}
        rows = [
            [_plain(v) for v in self.values[i]] + [float(means[name][i]) for name in METRICS]
            for i in range(self.values.shape[0])
        ]
        return [
            write_table(folder / "runs.csv", *self.table()),
            write_table(folder / "study.csv", header, rows),
        ]

    def plot(self, metric: str = "peak_reduction", **kwargs):
        """A metric's mean over the suite across the grid (matplotlib Figure): a curve for
        one key, a map for two, curves against the first key for more."""
        from ..plotting import plot_study

        return plot_study(self, metric, **kwargs)


def _suite(excitations) -> dict:
    """The excitations as name -> excitation (one excitation, or None, is a suite of one)."""
    if isinstance(excitations, dict):
        if not excitations:
            raise ParameterError("excitations: the suite is empty; give at least one")
        for name in excitations:
            if not isinstance(name, str) or not name:
                raise ParameterError(f"excitations: record names must be text, got {name!r}")
        return dict(excitations)
    return {"excitation": excitations}


def time_history_study(
    plant,
    contact,
    law,
    excitations,
    *,
    dt: float,
    duration: float,
    grid: dict | list | None = None,
    dof: int = 0,
    jobs: int | None = None,
    progress: bool = True,
    **simulate_options,
) -> TimeHistoryStudy:
    """Simulate every grid combination under every excitation and keep each run's figures.

    Parameters
    ----------
    plant, contact, law
        The base model, as for :func:`fricdamp.simulate`.
    excitations : excitation, or dict of name -> excitation
        A suite of records (``{"record 1": fd.GroundAcceleration(t1, a1), ...}``) or one
        excitation (Harmonic, ForceSeries, BaseMotion, GroundAcceleration, a list of them,
        or None for a free response from x0, v0).
    dt, duration : float
        Step and length of every run, s (as for simulate; at least the longest record to
        see all of it, longer to see the free vibration after it).
    grid : dict or list of dict, optional
        Model fields to vary, as for :func:`fricdamp.parameter_study` (``plant.<field>``,
        ``contact.<field>``, ``law.<field>``; no amplitudes: give scaled copies of a
        record as separate records). None: the base model alone.
    dof : int
        The dof whose displacement and velocity are reported.
    jobs : int or None
        Processes running the simulations side by side (None: all cores).
    progress : bool
        A progress bar (tqdm, on stderr) over the runs.
    **simulate_options
        Passed to :func:`fricdamp.simulate` (method, x0, v0, ...; not save_every or
        save_at: every step is needed for the RMS).

    The free damper (every law a passive one at N = 0) runs once per distinct structure
    (combination of the keys outside ``law``) and excitation. A run that raises is recorded
    in ``errors`` (its figures NaN), not raised; bad arguments raise before anything runs.
    """
    suite = _suite(excitations)
    dt, duration = positive("dt", dt), positive("duration", duration)
    starts = ("x0", "v0", "slider_position")
    if all(excitation is None for excitation in suite.values()) and not any(
        np.any(np.asarray(simulate_options.get(name, 0.0), dtype=float) != 0.0) for name in starts
    ):
        raise ParameterError(
            "nothing moves the structure: no excitation, and x0, v0 and slider_position are "
            "zero (every figure would be zero); give x0 or v0 for a free decay, or records"
        )
    for name in ("save_every", "save_at"):
        if name in simulate_options:
            raise ParameterError(
                f"{name}: a time-history study reads every step of each run (for the RMS); "
                "leave it out"
            )
    if grid is None:
        names, combinations = [], [None]
        base = {"plant": plant, "contact": contact, "law": law}
    else:
        names, combinations = grid_combinations(plant, contact, law, grid)
    models = [
        base if c is None else {"plant": c.plant, "contact": c.contact, "law": c.law}
        for c in combinations
    ]
    n_dof = models[0]["plant"].n_dof
    if isinstance(dof, bool) or not isinstance(dof, (int, np.integer)) or not 0 <= dof < n_dof:
        raise ParameterError(f"dof must be an integer from 0 to {n_dof - 1}, got {dof!r}")

    structure_keys = [k for k in names if not k.startswith("law")]
    reference_of, references = [], {}
    for c, model in zip(combinations, models, strict=True):
        key = () if c is None else tuple(repr(c.values[k]) for k in structure_keys)
        if key not in references:
            references[key] = (len(references), dict(model, law=free_laws(model["law"])))
        reference_of.append(references[key][0])
    runs = [model for _, model in references.values()] + models
    tasks = [
        (model, excitation, dt, duration, dof, simulate_options)
        for model in runs
        for excitation in suite.values()
    ]
    workers = (os.cpu_count() or 1) if jobs is None else int(jobs)
    if workers < 1:
        raise ParameterError(f"jobs must be >= 1 or None, got {jobs!r}")
    bar = _progress(len(tasks), progress, "time histories", "run")
    # the first structure under every record in this process: a bad record or simulate
    # option raises here, before the pool starts
    n_records = len(suite)
    figures = []
    for task in tasks[:n_records]:
        figures.append(_run(task, raise_errors=True))
        bar.update(1)
    rest = tasks[n_records:]
    if workers > 1 and len(rest) > 1:
        with process_pool(min(workers, len(rest))) as pool:
            for result in pool.map(_run, rest, chunksize=max(1, len(rest) // (8 * workers))):
                figures.append(result)
                bar.update(1)
    else:
        for task in rest:
            figures.append(_run(task))
            bar.update(1)
    bar.close()
    shaped = [figures[k : k + n_records] for k in range(0, len(figures), n_records)]
    free_runs, own_runs = shaped[: len(references)], shaped[len(references) :]
    arrays = {
        name: np.array([[run[name] for run in row] for row in own_runs], dtype=float)
        for name in METRICS
        if name != "peak_reduction"
    }
    free_peaks = np.array(
        [[run["peak_displacement"] for run in free_runs[k]] for k in reference_of], dtype=float
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        arrays["peak_reduction"] = 20.0 * np.log10(free_peaks / arrays["peak_displacement"])
    return TimeHistoryStudy(
        names=tuple(names),
        values=grid_values(names, combinations),
        records=tuple(suite),
        dof=int(dof),
        errors=np.array([[run["error"] for run in row] for row in own_runs], dtype=object),
        parameters={
            "plant": plant,
            "contact": contact,
            "law": law,
            "dt": dt,
            "duration": duration,
            "grid": grid,
            **simulate_options,
        },
        version=__version__,
        **arrays,
    )


def _run(task, raise_errors: bool = False) -> dict:
    """One simulation of a study reduced to its figures (a process pool's task)."""
    from ..sim import simulate
    from .response import absolute_acceleration

    model, excitation, dt, duration, dof, options = task
    try:
        result = simulate(
            model["plant"],
            model["contact"],
            model["law"],
            excitation,
            dt=dt,
            duration=duration,
            **options,
        )
    except (ValueError, RuntimeError, ArithmeticError) as error:
        if raise_errors:
            raise
        return {name: math.nan for name in METRICS} | {"error": f"{type(error).__name__}: {error}"}
    acceleration = absolute_acceleration(result)
    acceleration = acceleration if acceleration.ndim == 1 else acceleration[:, dof]
    x = result.displacement if result.displacement.ndim == 1 else result.displacement[:, dof]
    v = result.velocity if result.velocity.ndim == 1 else result.velocity[:, dof]
    friction = np.abs(np.asarray(result.friction_force))
    deformation = np.abs(np.asarray(result.deformation))
    normal = np.asarray(result.normal_force)
    work = float(result.input_work[-1])
    return {
        "peak_displacement": float(result.statistics.max_abs_displacement[dof]),
        "rms_displacement": float(np.sqrt(np.mean(x * x))),
        "peak_velocity": float(np.max(np.abs(v))),
        "peak_absolute_acceleration": float(np.max(np.abs(acceleration))),
        "peak_stroke": float(deformation.max()) if deformation.size else 0.0,
        "peak_friction_force": float(friction.max()) if friction.size else 0.0,
        "peak_normal_force": float(normal.max()) if normal.size else 0.0,
        "friction_energy_share": (
            float(np.sum(result.friction_dissipation[-1]) / work) if work > 0.0 else math.nan
        ),
        "error": "" if result.status == "ok" else f"status {result.status}",
    }
