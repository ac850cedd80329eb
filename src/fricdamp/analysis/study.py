"""Parameter studies: a receptance (or transmissibility) sweep per combination of a grid of
model parameters.

Each combination of the grid's values (every value of the first parameter with every value
of the second, ...) is the model with those fields replaced: plant, contact and law fields by
their dataclass names, and the force (or base-motion) amplitude. Each gets a frequency
sweep (serial, so its continuation from frequency to frequency is intact; the combinations
run on a process pool) and the metrics a comparison of laws needs (Coelho et al. 2014
section 5): the resonance peak and how far it lies below the free damper's (every normal
force 0, same structure and excitation), the friction and normal force levels, the energy
per cycle, and how many frequencies have a periodic orbit.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import write_table
from .._pool import process_pool
from .._records import unit as _unit
from .._validate import array_1d
from ..errors import ParameterError
from .metrics import peak_reduction
from .sweep import FrequencySweep, _progress, excitation_of, frequency_sweep

#: a grid key: force_amplitude or base_amplitude, or plant / contact / law (optionally [k]
#: of a list), a field
_PATH = re.compile(
    r"^(?:(plant|contact|law)(?:\[(\d+)\])?\.([A-Za-z_]\w*)|force_amplitude|base_amplitude)$"
)
#: the most combinations a grid may have (each is a sweep, built before anything runs)
MAX_COMBINATIONS = 100_000
#: the metrics per combination of a force study, in the order of ParameterStudy.table's
#: columns (a base-motion study has peak_transmissibility for peak_receptance: see
#: ParameterStudy.metrics)
METRICS = (
    "peak_receptance",
    "peak_omega",
    "peak_amplitude",
    "peak_reduction",
    "friction_force_max",
    "normal_force_max",
    "energy_per_cycle_max",
    "stroke_max",
    "converged",
)


@dataclass(frozen=True)
class Combination:
    """One point of a parameter grid: its values and the model they make."""

    values: dict = _unit("", "grid key -> value")
    plant: object = _unit("")
    contact: object = _unit("")
    law: object = _unit("")
    force_amplitude: float | None = _unit("N", "None in a base-motion or time-history study")
    base_amplitude: float | None = _unit("m", "None in a force or time-history study")

    @property
    def amplitude(self) -> dict:
        """The sweep's excitation keyword: {"force_amplitude": F0} or {"base_amplitude": Y0}."""
        if self.base_amplitude is None:
            return {"force_amplitude": self.force_amplitude}
        return {"base_amplitude": self.base_amplitude}


@dataclass(frozen=True)
class ParameterStudy:
    """A receptance sweep (a transmissibility sweep, in a base-motion study) per grid
    combination and its metrics (one entry per combination, in grid order: for a dict grid
    the last key varies fastest, a list of combinations keeps its order)."""

    names: tuple = _unit("", "the grid keys, in grid order")
    values: np.ndarray = _unit("", "(combinations, keys): each combination's values")
    omega: np.ndarray = _unit("rad/s", "the sweeps' frequencies")
    excitation: str = _unit("", "'force' or 'base', the sweeps' (see FrequencySweep)")
    peak_receptance: np.ndarray = _unit(
        "m/N", "largest |receptance| of the sweep (NaN in a base-motion study)"
    )
    peak_transmissibility: np.ndarray = _unit(
        "1", "largest |transmissibility| of the sweep (NaN in a force study)"
    )
    peak_omega: np.ndarray = _unit("rad/s", "where it lies")
    peak_amplitude: np.ndarray = _unit("m", "largest steady-state amplitude of the sweep")
    peak_reduction: np.ndarray = _unit(
        "dB",
        "20 log10 of the free damper's peak |receptance| (|transmissibility|; every normal "
        "force 0, same structure and excitation) over this one's, both the largest on the "
        "same grid (a sharp free peak between frequencies reads low: for its exact value "
        "see analysis.linear_peak); NaN if either sweep has no usable point",
    )
    friction_force_max: np.ndarray = _unit("N", "largest friction force over the sweep")
    normal_force_max: np.ndarray = _unit("N", "largest normal force over the sweep")
    energy_per_cycle_max: np.ndarray = _unit("J", "largest friction work per forcing period")
    stroke_max: np.ndarray = _unit("m", "largest damper stroke over the sweep (see FrequencySweep)")
    converged: np.ndarray = _unit("1", "frequencies with a periodic orbit")
    sweeps: tuple = _unit("", "each combination's FrequencySweep")
    references: tuple = _unit("", "each combination's free-damper FrequencySweep")
    parameters: dict = _unit("", "sweep options and the base model")
    version: str = _unit("", "fricdamp version")

    @property
    def metrics(self) -> tuple[str, ...]:
        """This study's metric names, in table order (METRICS, with peak_transmissibility
        for peak_receptance in a base-motion study)."""
        return metric_names(self.excitation)

    def metric_values(self, metric: str) -> np.ndarray:
        """A metric per combination (what a figure of the grid shows)."""
        if metric not in self.metrics:
            raise ParameterError(f"metric must be one of {self.metrics}, got {metric!r}")
        return getattr(self, metric)

    def table(self) -> tuple[list[str], list[list]]:
        """(header, rows): one row per combination, its values then the metrics, units in
        the header."""
        units = {f.name: f.metadata["unit"] for f in dataclasses.fields(self)}
        metrics = self.metrics
        header = list(self.names) + [f"{name} [{units[name]}]" for name in metrics]
        header[-1] = f"converged [of {self.omega.size}]"
        rows = []
        for i in range(len(self.sweeps)):
            row = [_plain(v) for v in self.values[i]]
            row += [float(getattr(self, name)[i]) for name in metrics[:-1]]
            rows.append(row + [int(self.converged[i])])
        return header, rows

    def save(self, folder: str | os.PathLike) -> list[Path]:
        """Write ``study.csv`` (the table) and each combination's sweep as
        ``sweeps/combination-NNNN.csv`` into folder (atomically); returns the paths, the
        table's first."""
        folder = Path(folder)
        (folder / "sweeps").mkdir(parents=True, exist_ok=True)
        paths = [write_table(folder / "study.csv", *self.table())]
        for k, sweep in enumerate(self.sweeps):
            paths += sweep.save(folder / "sweeps" / f"combination-{k:04d}.csv")
        return paths

    def plot(self, metric: str = "peak_reduction", **kwargs):
        """A metric over the grid (matplotlib Figure): a curve for one key, a map for two,
        curves against the first key for more."""
        from ..plotting import plot_study

        return plot_study(self, metric, **kwargs)

    def plot_receptances(self, **kwargs):
        """Every combination's |receptance| (|transmissibility| in a base-motion study) and
        the free damper's (matplotlib Figure)."""
        from ..plotting import plot_study_receptances

        return plot_study_receptances(self, **kwargs)


def metric_names(excitation: str = "force") -> tuple[str, ...]:
    """The metrics of a study of this excitation ('force' or 'base'), in table order."""
    if excitation == "force":
        return METRICS
    return tuple("peak_transmissibility" if m == "peak_receptance" else m for m in METRICS)


def _plain(value):
    """A grid value as a CSV cell: a number, a string or a flag as it is, anything else (a
    chain's list of masses) as its text."""
    if isinstance(value, (str, bool, int, float, np.integer, np.floating)):
        return value.item() if isinstance(value, np.generic) else value
    return str(value)


def grid_combinations(
    plant,
    contact,
    law,
    grid,
    *,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
):
    """(keys, the model at every combination of ``grid``), in grid order.

    For a sweep study exactly one of ``force_amplitude`` (N) and ``base_amplitude`` (m) is
    given, as for :func:`fricdamp.frequency_sweep`, and the grid may vary that one; neither
    (a time-history study, :func:`fricdamp.time_history_study`) and the grid varies only
    model fields.

    ``grid`` is a dict of key -> list of values (every combination of them: the last key
    varies fastest) or a list of dicts of key -> value, the same keys in each (these
    combinations, in this order: a random or space-filling sample, say). Keys:
    ``force_amplitude`` (or ``base_amplitude``), or ``plant.<field>``, ``contact.<field>``,
    ``law.<field>`` (a dataclass field of that object, e.g. ``law.gain``,
    ``contact.friction_coefficient``, ``plant.damping``); where contact or law is a list,
    ``contact[k].<field>`` names one entry and ``contact.<field>`` all of them. Every
    combination is built (and so validated by the objects themselves) before anything runs;
    a bad key or value raises ParameterError naming the key and the combination.
    """
    if isinstance(grid, dict) and grid:
        names = list(grid)
        columns = []
        for name in names:
            _check_key(name)
            values = grid[name]
            if (
                isinstance(values, (str, bytes))
                or not hasattr(values, "__len__")
                or not len(values)
            ):
                raise ParameterError(f"grid key {name!r}: expected a non-empty list of values")
            columns.append(list(values))
        count = math.prod(len(column) for column in columns)
        if count > MAX_COMBINATIONS:
            sizes = " x ".join(str(len(column)) for column in columns)
            raise ParameterError(
                f"the grid has {sizes} = {count} combinations, more than {MAX_COMBINATIONS} "
                "(a sweep each); split it into several studies"
            )
        chosen = [dict(zip(names, item, strict=True)) for item in itertools.product(*columns)]
    elif isinstance(grid, (list, tuple)) and grid and all(isinstance(c, dict) for c in grid):
        names = list(grid[0])
        if not names:
            raise ParameterError("grid: the combinations name no key")
        for name in names:
            _check_key(name)
        for k, combination in enumerate(grid):
            if list(combination) != names:
                raise ParameterError(
                    f"grid combination {k}: keys {list(combination)}, the first's are {names} "
                    "(every combination names the same keys, in the same order)"
                )
        if len(grid) > MAX_COMBINATIONS:
            raise ParameterError(
                f"the grid has {len(grid)} combinations, more than {MAX_COMBINATIONS} (a "
                "sweep each); split it into several studies"
            )
        chosen = [dict(combination) for combination in grid]
    else:
        raise ParameterError(
            "grid must be a non-empty dict of key -> list of values, or a non-empty list of "
            f"dicts of key -> value, got {grid!r}"
        )
    names_of = ("force_amplitude", "base_amplitude")
    if force_amplitude is None and base_amplitude is None:
        # a time-history study: its excitations are given whole, no amplitude to vary
        driven, given = None, None
        for name in names_of:
            if name in names:
                raise ParameterError(
                    f"grid key {name!r}: a time-history study has no amplitude to vary; "
                    "give scaled copies of the excitation as separate records instead"
                )
    else:
        excitation, given = excitation_of(force_amplitude, base_amplitude)
        driven, other = names_of if excitation == "force" else names_of[::-1]
        if other in names:
            raise ParameterError(
                f"grid key {other!r}: this study is driven by {driven} (the grid may vary "
                f"{driven}, or give {other} instead of {driven} to the study)"
            )
    combinations = []
    for values in chosen:
        model = {"plant": plant, "contact": contact, "law": law}
        amplitude = given
        for name, value in values.items():
            if name == driven:
                amplitude = value
                continue
            model = with_field(model, name, value, values)
        if driven is None:
            combinations.append(
                Combination(values, **model, force_amplitude=None, base_amplitude=None)
            )
            continue
        try:
            _, amplitude = excitation_of(**{driven: amplitude, other: None})
        except ParameterError as error:
            raise ParameterError(f"grid combination {values}: {error}") from None
        combinations.append(Combination(values, **model, **{driven: amplitude, other: None}))
    return names, combinations


def _check_key(name) -> None:
    if not isinstance(name, str) or not _PATH.match(name):
        raise ParameterError(
            f"grid key {name!r}: expected force_amplitude, base_amplitude or plant.<field>, "
            "contact.<field>, law.<field> (contact[k]. / law[k]. for one entry of a list)"
        )


def with_field(model: dict, name: str, value, values=None) -> dict:
    """The model ({"plant": ..., "contact": ..., "law": ...}) with the field a grid key
    names (plant.<field>, contact[k].<field>, law[k].<field>) set to value, validated by its
    class; ``values`` (the combination, for messages) defaults to {name: value}."""
    _check_key(name)
    which, index, field = _PATH.match(name).groups()
    if which is None:
        raise ParameterError(f"{name!r} is not a model field (plant., contact. or law.)")
    values = {name: value} if values is None else values
    return dict(model, **{which: _replaced(model[which], which, index, field, value, values)})


def _replaced(item, which, index, field, value, values):
    """item (one object or a list of them) with field set to value (in entry index, or in
    every entry)."""
    if isinstance(item, (list, tuple)):
        entries = list(item)
        if index is not None and int(index) >= len(entries):
            raise ParameterError(
                f"grid key {which}[{index}].{field}: the model has {len(entries)} {which}s"
            )
        chosen = range(len(entries)) if index is None else [int(index)]
        for k in chosen:
            entries[k] = _replaced(entries[k], which, None, field, value, values)
        return type(item)(entries)
    if index is not None and int(index) > 0:
        raise ParameterError(f"grid key {which}[{index}].{field}: the model has one {which}")
    if not dataclasses.is_dataclass(item):
        raise ParameterError(f"grid key {which}.{field}: {type(item).__name__} has no fields")
    fields = [f.name for f in dataclasses.fields(item) if f.init]
    if field not in fields:
        raise ParameterError(
            f"grid key {which}.{field}: {type(item).__name__} has no field {field!r}; its "
            f"fields are {fields}"
        )
    changes = {field: value}
    # a field that took its default from this one (a contact's static coefficient, equal to
    # the kinetic one unless given) follows it
    for derived, source in getattr(item, "DERIVED_DEFAULTS", {}).items():
        if source == field and getattr(item, derived) == getattr(item, source):
            changes[derived] = None
    try:
        return dataclasses.replace(item, **changes)
    except (ParameterError, TypeError, ValueError) as error:
        raise ParameterError(f"grid combination {values}: {which}.{field}: {error}") from None


def parameter_study(
    plant,
    contact,
    law,
    omegas,
    *,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    grid: dict | list,
    jobs: int | None = None,
    progress: bool = True,
    checkpoint: str | os.PathLike | None = None,
    **sweep_options,
) -> ParameterStudy:
    """A receptance sweep and its metrics at every combination of a parameter grid (or at
    each of a list of combinations); with ``base_amplitude`` a transmissibility sweep.

    Parameters
    ----------
    plant, contact, law
        The base model, as for :func:`fricdamp.frequency_sweep`.
    force_amplitude, base_amplitude : float
        Exactly one: the harmonic force (N) or support motion (m) amplitude, as for
        :func:`fricdamp.frequency_sweep`.
    omegas : array of float
        Forcing frequencies, rad/s, the same for every combination.
    grid : dict or list of dict
        Key -> list of values, every combination of them: ``{"law.gain": [1e5, 5e5],
        "law.eta": [1e-4, 1e-3, 1e-2]}`` is six sweeps. Or a list of combinations, key ->
        value each (a random sample: ``[{"contact.friction_coefficient": mu} for mu in
        rng.normal(0.2, 0.02, 500)]``). See :func:`grid_combinations` for the keys.
    jobs : int or None
        Processes running combinations side by side (None: all cores); each sweep runs
        serially in its process.
    progress : bool
        A progress bar (tqdm, on stderr) over the sweeps.
    checkpoint : path, optional
        A folder holding each sweep's checkpoint (``combination-NNNN``, ``reference-NNNN``):
        run again with the same folder and grid to resume; finished points are read back.
    **sweep_options
        Passed to :func:`fricdamp.frequency_sweep` (direction, dof, excitation_dof,
        steps_per_period, tolerance, solver, ...). With direction="both" the metrics are
        the up branch's.

    The free damper (every law replaced by a passive one at N = 0) is swept once per
    distinct structure and excitation, i.e. per combination of the keys outside ``law``.
    """
    omegas = np.sort(array_1d("omegas", omegas, strictly_positive=True))
    excitation_of(force_amplitude, base_amplitude)  # exactly one, before the grid
    names, combinations = grid_combinations(
        plant,
        contact,
        law,
        grid,
        force_amplitude=force_amplitude,
        base_amplitude=base_amplitude,
    )
    # the free damper per distinct structure and force (keys outside law)
    structure_keys = [k for k in names if not k.startswith("law")]
    reference_of, references = [], {}
    for combination in combinations:
        key = tuple(repr(combination.values[k]) for k in structure_keys)
        if key not in references:
            references[key] = (len(references), combination)
        reference_of.append(references[key][0])
    folder = None if checkpoint is None else Path(checkpoint)
    tasks = [
        (
            c.plant,
            c.contact,
            free_laws(c.law),
            c.amplitude,
            None if folder is None else folder / f"reference-{index:04d}",
        )
        for index, c in references.values()
    ] + [
        (
            c.plant,
            c.contact,
            c.law,
            c.amplitude,
            None if folder is None else folder / f"combination-{i:04d}",
        )
        for i, c in enumerate(combinations)
    ]
    workers = (os.cpu_count() or 1) if jobs is None else int(jobs)
    if workers < 1:
        raise ParameterError(f"jobs must be >= 1 or None, got {jobs!r}")
    # the first task alone in this process: a bad sweep option fails here, not in a worker
    arguments = [(*task, omegas, sweep_options) for task in tasks]
    bar = _progress(len(tasks), progress, "study", "sweep")
    done = [_sweep_task(arguments[0])]
    bar.update(1)
    if workers > 1 and len(tasks) > 2:
        with process_pool(min(workers, len(tasks) - 1)) as pool:
            for result in pool.map(_sweep_task, arguments[1:]):
                done.append(result)
                bar.update(1)
    else:
        for item in arguments[1:]:
            done.append(_sweep_task(item))
            bar.update(1)
    bar.close()
    free_sweeps, sweeps = done[: len(references)], done[len(references) :]
    reference_sweeps = tuple(free_sweeps[k] for k in reference_of)
    metrics = {name: [] for name in (*METRICS, "peak_transmissibility")}
    for sweep, reference in zip(sweeps, reference_sweeps, strict=True):
        for name, value in _metrics(sweep, reference).items():
            metrics[name].append(value)
    return ParameterStudy(
        names=tuple(names),
        values=grid_values(names, combinations),
        omega=omegas,
        excitation="force" if base_amplitude is None else "base",
        sweeps=tuple(sweeps),
        references=reference_sweeps,
        parameters={
            "plant": plant,
            "contact": contact,
            "law": law,
            "force_amplitude": force_amplitude,
            "base_amplitude": base_amplitude,
            "grid": (
                {k: list(v) for k, v in grid.items()}
                if isinstance(grid, dict)
                else [dict(c) for c in grid]
            ),
            **sweep_options,
        },
        version=__version__,
        **{name: np.array(v) for name, v in metrics.items()},
    )


def free_laws(law):
    """The free damper's laws for ``law`` (one law or a list): passive, N = 0."""
    from ..laws import Passive

    return [Passive(0.0)] * len(law) if isinstance(law, (list, tuple)) else Passive(0.0)


def grid_values(names, combinations) -> np.ndarray:
    """(combinations, keys) object array of each combination's values."""
    values = np.empty((len(combinations), len(names)), dtype=object)
    for i, combination in enumerate(combinations):
        for j, name in enumerate(names):
            values[i, j] = combination.values[name]
    return values


def _sweep_task(arguments) -> FrequencySweep:
    """One sweep of a study (a process pool's task)."""
    plant, contact, law, amplitude, checkpoint, omegas, options = arguments
    return frequency_sweep(
        plant,
        contact,
        law,
        omegas,
        **amplitude,
        jobs=1,
        progress=False,
        checkpoint=checkpoint,
        **options,
    )


def _metrics(sweep: FrequencySweep, reference: FrequencySweep | None) -> dict:
    """A sweep's metrics (METRICS); peak_reduction NaN without a reference."""
    magnitude = np.abs(sweep.frequency_response)
    usable = np.isfinite(magnitude)
    peak = int(np.argmax(np.where(usable, magnitude, -np.inf))) if usable.any() else None
    try:
        reduction = np.nan if reference is None else peak_reduction(sweep, reference)
    except ParameterError:  # a sweep without a usable point
        reduction = np.nan

    def largest(values):
        finite_values = values[np.isfinite(values)]
        return float(finite_values.max()) if finite_values.size else np.nan

    peak_value = np.nan if peak is None else float(magnitude[peak])
    force = sweep.excitation == "force"
    return {
        "peak_receptance": peak_value if force else np.nan,
        "peak_transmissibility": np.nan if force else peak_value,
        "peak_omega": np.nan if peak is None else float(sweep.omega[peak]),
        "peak_amplitude": largest(sweep.amplitude),
        "peak_reduction": reduction,
        "friction_force_max": largest(sweep.friction_force_max),
        "normal_force_max": largest(sweep.normal_force_max),
        "energy_per_cycle_max": largest(sweep.energy_per_cycle),
        "stroke_max": largest(sweep.stroke),
        "converged": int(np.sum(sweep.converged)),
    }
