"""TOML configs for the command line, validated into the objects the Python API uses.

The structure (sections, key names, types, ranges) is checked by pydantic models with unknown
keys forbidden; the physics (for example a gap smaller than the stroke) by the fricdamp
objects themselves. Either way a :class:`ConfigError` names the file, the key path and what
was expected. ``examples/*.toml`` shows every section.
"""

from __future__ import annotations

import copy
import inspect
import math
import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from .errors import ParameterError

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Real = Annotated[float, Field(allow_inf_nan=False)]
Dof = Annotated[int, Field(ge=0)]


class ConfigError(ParameterError):
    """A config file that cannot be used; the message names the file and the key path."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


# --- plants ------------------------------------------------------------------------------------
class OscillatorConfig(_Section):
    """[plant] type = "oscillator": mass (kg), stiffness (N/m), damping (N s/m) or damping_ratio."""

    type: Literal["oscillator"]
    mass: Positive
    stiffness: NonNegative
    damping: NonNegative | None = None
    damping_ratio: NonNegative | None = None

    @model_validator(mode="after")
    def _one_damping(self):
        if self.damping is not None and self.damping_ratio is not None:
            raise ValueError("give damping or damping_ratio, not both")
        return self

    def build(self, folder: Path | None = None):
        from .models import Oscillator

        if self.damping_ratio is not None:
            return Oscillator.from_damping_ratio(self.mass, self.stiffness, self.damping_ratio)
        return Oscillator(self.mass, self.stiffness, self.damping or 0.0)


class RotaryConfig(_Section):
    """[plant] type = "rotary": inertia (kg m^2), torsional stiffness and damping."""

    type: Literal["rotary"]
    inertia: Positive
    torsional_stiffness: NonNegative
    torsional_damping: NonNegative = 0.0

    def build(self, folder: Path | None = None):
        from .models import Oscillator

        return Oscillator.rotary(self.inertia, self.torsional_stiffness, self.torsional_damping)


class ChainConfig(_Section):
    """[plant] type = "chain": masses and neighbour/ground springs and dashpots (SI)."""

    type: Literal["chain"]
    masses: list[Positive] = Field(min_length=1)
    coupling_stiffness: list[NonNegative] | None = None
    coupling_damping: list[NonNegative] | None = None
    ground_stiffness: list[NonNegative] | None = None
    ground_damping: list[NonNegative] | None = None

    def build(self, folder: Path | None = None):
        from .models import Chain

        return Chain(**{k: v for k, v in self.model_dump().items() if k != "type"})


class ReduceConfig(_Section):
    """[plant.reduce]: Craig-Bampton reduction (fricdamp.craig_bampton) to the boundary dofs
    (full-model indices) and that many fixed-interface modes. Every other dof in the config
    (contacts, forces, the sweep's response) then counts in the reduced model: dof j is
    boundary[j]."""

    boundary: list[Dof] = Field(min_length=1)
    modes: Annotated[int, Field(ge=0)]

    def apply(self, structure):
        """The reduced Structure of a Structure or of a dict of (sparse) matrices."""
        from .models import craig_bampton

        return craig_bampton(structure, self.boundary, self.modes).structure


class StructureConfig(_Section):
    """[plant] type = "structure": mass, stiffness and optional damping matrices (SI),
    inline (lists of rows) or from ``matrices``, a .npz or MATLAB .mat file (relative to the
    config) holding arrays named mass, stiffness and optionally damping and
    ground_influence; instead of a damping matrix, Rayleigh damping (mass_coefficient 1/s,
    stiffness_coefficient s) or damping_ratios per mode; optional [plant.reduce]."""

    type: Literal["structure"]
    matrices: str | None = None
    mass: list[list[Real]] | None = None
    stiffness: list[list[Real]] | None = None
    damping: list[list[Real]] | None = None
    ground_influence: list[Real] | None = None
    mass_coefficient: NonNegative | None = None
    stiffness_coefficient: NonNegative | None = None
    #: damping ratio per mode (ascending frequency; a single value for every mode)
    damping_ratios: list[NonNegative] | None = None
    reduce: ReduceConfig | None = None

    @model_validator(mode="after")
    def _one_source(self):
        inline = self.mass is not None or self.stiffness is not None
        if self.matrices is not None and inline:
            raise ValueError("give the matrices inline (mass, stiffness) or in a file, not both")
        if self.matrices is None and (self.mass is None or self.stiffness is None):
            raise ValueError("give mass and stiffness (lists of rows) or matrices = FILE")
        rayleigh = self.mass_coefficient is not None or self.stiffness_coefficient is not None
        kinds = [self.damping is not None, rayleigh, self.damping_ratios is not None]
        if sum(kinds) > 1:
            raise ValueError(
                "give one of a damping matrix, Rayleigh coefficients (mass_coefficient, "
                "stiffness_coefficient) and damping_ratios"
            )
        return self

    def build(self, folder: Path | None = None):
        from .models import Structure

        arrays = {
            "mass": self.mass,
            "stiffness": self.stiffness,
            "damping": self.damping,
            "ground_influence": self.ground_influence,
        }
        if self.matrices is not None:
            arrays = _read_matrices(self.matrices, folder, arrays)
        else:
            arrays = {
                k: None if v is None else np.asarray(v, dtype=float) for k, v in arrays.items()
            }
        given = (
            self.mass_coefficient is not None
            or self.stiffness_coefficient is not None
            or self.damping_ratios is not None
        )
        if given and arrays["damping"] is not None:
            raise ParameterError(
                "plant: the matrices file holds a damping matrix and the config gives "
                "damping coefficients or ratios too; keep one"
            )
        if self.reduce is not None and self.damping_ratios is None:
            # reduced straight from the matrices (sparse ones from a .mat file stay sparse):
            # a model too large to hold densely is never built whole
            if given:
                arrays["damping"] = (self.mass_coefficient or 0.0) * arrays["mass"] + (
                    self.stiffness_coefficient or 0.0
                ) * arrays["stiffness"]
            model = {k: v for k, v in arrays.items() if v is not None}
            return self.reduce.apply(model)
        arrays = {k: v.toarray() if hasattr(v, "toarray") else v for k, v in arrays.items()}
        if self.damping_ratios is not None:
            structure = Structure.modal(
                arrays["mass"],
                arrays["stiffness"],
                self.damping_ratios,
                arrays["ground_influence"],
            )
        elif given:
            structure = Structure.rayleigh(
                arrays["mass"],
                arrays["stiffness"],
                self.mass_coefficient or 0.0,
                self.stiffness_coefficient or 0.0,
                arrays["ground_influence"],
            )
        else:
            structure = Structure(**arrays)
        return structure if self.reduce is None else self.reduce.apply(structure)


def _read_matrices(name: str, folder: Path | None, given: dict) -> dict:
    """The arrays of a .npz or .mat matrices file; unknown names are refused."""
    path = _relative_to(name, folder)
    try:
        if path.suffix == ".npz":
            with np.load(path) as data:
                content = {key: np.asarray(data[key]) for key in data.files}
        elif path.suffix == ".mat":
            from scipy.io import loadmat

            content = {k: v for k, v in loadmat(path).items() if not k.startswith("__")}
        else:
            raise ParameterError(
                f"plant.matrices: {path} must be a .npz or .mat file, got suffix {path.suffix!r}"
            )
    except OSError as error:
        raise ParameterError(f"plant.matrices: cannot read {path}: {error}") from None
    unknown = sorted(set(content) - set(given))
    if unknown:
        raise ParameterError(
            f"plant.matrices: {path} holds {unknown}, expected only {sorted(given)}"
        )
    for key in ("mass", "stiffness"):
        if key not in content:
            raise ParameterError(f"plant.matrices: {path} has no array named {key!r}")
    from scipy import sparse

    arrays = dict.fromkeys(given)
    for key, value in content.items():
        if sparse.issparse(value) and key != "ground_influence":
            arrays[key] = sparse.csr_matrix(value, dtype=float)  # MATLAB sparse matrices
            continue
        value = np.asarray(value.toarray() if sparse.issparse(value) else value, dtype=float)
        arrays[key] = value.reshape(-1) if key == "ground_influence" else value
    return arrays


class CantileverConfig(_Section):
    """[plant] type = "cantilever": a clamped-free Euler-Bernoulli beam (length m, elements,
    bending_stiffness N m^2, mass_per_length kg/m, stiffness_coefficient s); node k's
    deflection is dof 2 (k - 1); optional [plant.reduce]."""

    type: Literal["cantilever"]
    length: Positive
    elements: Annotated[int, Field(ge=1)]
    bending_stiffness: Positive
    mass_per_length: Positive
    stiffness_coefficient: NonNegative = 0.0
    reduce: ReduceConfig | None = None

    def build(self, folder: Path | None = None):
        from .models import cantilever_beam

        beam = cantilever_beam(
            self.length,
            self.elements,
            self.bending_stiffness,
            self.mass_per_length,
            self.stiffness_coefficient,
        )
        return beam if self.reduce is None else self.reduce.apply(beam)


Plant = Annotated[
    OscillatorConfig | RotaryConfig | ChainConfig | StructureConfig | CantileverConfig,
    Field(discriminator="type"),
]


# --- contacts -----------------------------------------------------------------------------------
class CoulombConfig(_Section):
    """[contact] type = "coulomb": a rigid slider."""

    type: Literal["coulomb"]
    friction_coefficient: Positive
    dof: Dof = 0
    other_dof: Dof | None = None
    static_friction_coefficient: Positive | None = None

    def build(self):
        from .models import Coulomb

        return Coulomb(**{k: v for k, v in self.model_dump().items() if k != "type"})


class JenkinsConfig(_Section):
    """[contact] type = "jenkins": tangential spring (N/m) in series with a slider."""

    type: Literal["jenkins"]
    friction_coefficient: Positive
    tangential_stiffness: Positive
    dof: Dof = 0
    other_dof: Dof | None = None
    static_friction_coefficient: Positive | None = None

    def build(self):
        from .models import Jenkins

        return Jenkins(**{k: v for k, v in self.model_dump().items() if k != "type"})


Contact = Annotated[CoulombConfig | JenkinsConfig, Field(discriminator="type")]


# --- laws ------------------------------------------------------------------------------------
class LawConfig(_Section):
    """[law] name = one of the registry names; [law.parameters] its keyword arguments."""

    name: Literal["passive", "case-a", "case-b", "case-c", "case-d", "schedule"]
    parameters: dict[str, float | int | str | bool] = Field(default_factory=dict)

    def build(self, folder: Path | None = None):
        from .laws import REGISTRY

        if self.name == "schedule":
            return self._schedule(folder)
        kind = REGISTRY[self.name]
        accepted = set(inspect.signature(kind).parameters)
        unknown = sorted(set(self.parameters) - accepted)
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {unknown} for law {self.name!r}; it takes {sorted(accepted)}"
            )
        return kind(**self.parameters)

    def _schedule(self, folder: Path | None):
        """name = "schedule": a normal-force record replayed (fricdamp.identify.schedule_from);
        parameters file (relative to the config; columns time from 0 and normal_force, or
        ``column``, uniformly sampled: the law's sample period) and scale."""
        from .identify import read_measurements, schedule_from

        accepted = {"file", "column", "scale"}
        unknown = sorted(set(self.parameters) - accepted)
        if unknown or "file" not in self.parameters:
            raise ParameterError(
                f"law 'schedule' replays a normal-force record: it takes file (required), "
                f"column (default 'normal_force') and scale (default 1); got "
                f"{sorted(self.parameters)}"
            )
        column = self.parameters.get("column", "normal_force")
        scale = self.parameters.get("scale", 1.0)
        if not isinstance(column, str) or isinstance(scale, (bool, str)):
            raise ParameterError(
                f"law 'schedule': column must be a column name and scale a number, got "
                f"column = {column!r}, scale = {scale!r}"
            )
        path = _relative_to(self.parameters["file"], folder)
        try:
            record = read_measurements(path, required=("time", column))
            return schedule_from(record["time"], record[column], scale=float(scale))
        except (OSError, ValueError) as error:
            raise ParameterError(f"law.parameters.file: {error}") from None


def _relative_to(name, folder: Path | None) -> Path:
    """A file named in a config, relative to the config's folder unless absolute."""
    path = Path(str(name))
    if folder is not None and not path.is_absolute():
        path = Path(folder) / path
    return path


# --- excitations ----------------------------------------------------------------------------
class HarmonicConfig(_Section):
    """[excitation] type = "harmonic": amplitude*cos(omega t + phase) on dof (N, rad/s, rad)."""

    type: Literal["harmonic"]
    amplitude: Real
    omega: Positive
    phase: Real = 0.0
    dof: Dof = 0

    def build(self, folder: Path | None = None):
        from .models import Harmonic

        return Harmonic(self.amplitude, self.omega, self.phase, self.dof)


class BaseMotionConfig(_Section):
    """[excitation] type = "base_motion": support displacement amplitude*cos(omega t + phase)."""

    type: Literal["base_motion"]
    amplitude: NonNegative
    omega: Positive
    phase: Real = 0.0

    def build(self, folder: Path | None = None):
        from .models import BaseMotion

        return BaseMotion(self.amplitude, self.omega, self.phase)


class GroundAccelerationConfig(_Section):
    """[excitation] type = "ground_acceleration": an accelerogram from a measurement file
    (CSV, HDF5 or UFF as ``fricdamp identify`` reads them; columns time and acceleration,
    units in the header, e.g. m/s^2 or g), its path relative to the config, times ``scale``.
    The results are then relative to the ground (see fricdamp.GroundAcceleration)."""

    type: Literal["ground_acceleration"]
    file: str
    scale: Positive = 1.0

    def build(self, folder: Path | None = None):
        from .identify import read_measurements
        from .models import GroundAcceleration

        try:
            record = read_measurements(
                _relative_to(self.file, folder), required=("time", "acceleration")
            )
        except (OSError, ValueError) as error:
            raise ParameterError(f"{self._where()}: {error}") from None
        return GroundAcceleration(record["time"], self.scale * record["acceleration"])

    def _where(self) -> str:
        return "excitation.file"


class ForceSeriesConfig(_Section):
    """[excitation] type = "force_series": a force (or torque) record from a measurement file
    (CSV, HDF5 or UFF; columns time and ``column``, default force), its path relative to the
    config, times ``scale``, on ``dof``: linearly interpolated, zero outside its span (see
    fricdamp.ForceSeries)."""

    type: Literal["force_series"]
    file: str
    column: str = "force"
    scale: Real = 1.0
    dof: Dof = 0

    def build(self, folder: Path | None = None):
        from .identify import read_measurements
        from .models import ForceSeries

        try:
            record = read_measurements(
                _relative_to(self.file, folder), required=("time", self.column)
            )
            return ForceSeries(record["time"], self.scale * record[self.column], self.dof)
        except (OSError, ValueError) as error:
            raise ParameterError(f"excitation.file: {error}") from None


class NoExcitation(_Section):
    """[excitation] type = "none": a free response from x0, v0."""

    type: Literal["none"]

    def build(self, folder: Path | None = None):
        return None


Excitation = Annotated[
    HarmonicConfig | BaseMotionConfig | GroundAccelerationConfig | ForceSeriesConfig | NoExcitation,
    Field(discriminator="type"),
]


# --- commands --------------------------------------------------------------------------------
class SimulationConfig(_Section):
    """[simulation]: step and length (s), method, initial state."""

    dt: Positive
    duration: Positive
    method: Literal["exact", "lu2006"] = "exact"
    x0: Real | list[Real] = 0.0
    v0: Real | list[Real] = 0.0
    save_every: Annotated[int, Field(ge=1)] = 1


class SweepConfig(_Section):
    """[sweep]: the excitation (force_amplitude in N, or base_amplitude in m for harmonic
    support motion), frequencies (rad/s) by start/stop/count or an explicit list, and the
    solver."""

    force_amplitude: Positive | None = None
    base_amplitude: Positive | None = None
    omega_start: Positive | None = None
    omega_stop: Positive | None = None
    count: Annotated[int, Field(ge=1, le=100_000)] | None = None
    spacing: Literal["linear", "log"] = "linear"
    omegas: list[Positive] | None = None
    direction: Literal["up", "down", "both"] = "up"
    #: after a frequency without a periodic orbit: from rest, or where its window ended
    after_irregular: Literal["rest", "continue"] = "rest"
    steps_per_period: Annotated[int, Field(ge=8, le=100_000)] = 100
    tolerance: Positive = 1e-10
    solver: Literal["auto", "shooting", "marching"] = "auto"
    max_periods: Annotated[int, Field(ge=1)] = 2000
    stagnation_periods: Annotated[int, Field(ge=1)] = 300
    window_periods: Annotated[int, Field(ge=0)] = 20
    fresh_monodromy: bool = False
    dof: Dof = 0
    excitation_dof: Dof = 0
    #: also write sweep.uff (universal file, dataset 58, for modal-analysis software;
    #: needs pyuff: pip install 'fricdamp[io]')
    universal_file: bool = False

    @model_validator(mode="after")
    def _frequencies(self):
        if (self.force_amplitude is None) == (self.base_amplitude is None):
            raise ValueError(
                "give exactly one of force_amplitude (N, a harmonic force: receptance) and "
                "base_amplitude (m, harmonic support motion: transmissibility)"
            )
        if self.base_amplitude is not None and self.excitation_dof != 0:
            raise ValueError("excitation_dof is for force sweeps; base_amplitude moves the support")
        by_range = (self.omega_start, self.omega_stop, self.count)
        if self.omegas is not None:
            if any(v is not None for v in by_range):
                raise ValueError("give omegas or omega_start/omega_stop/count, not both")
        elif any(v is None for v in by_range):
            raise ValueError("give omegas, or all of omega_start, omega_stop and count")
        elif not self.omega_start < self.omega_stop:
            raise ValueError("omega_start must be below omega_stop")
        return self

    def amplitude(self) -> dict:
        """The excitation keyword of frequency_sweep / parameter_study."""
        if self.base_amplitude is not None:
            return {"base_amplitude": self.base_amplitude}
        return {"force_amplitude": self.force_amplitude}

    def frequencies(self) -> np.ndarray:
        """The sweep's frequencies, rad/s."""
        if self.omegas is not None:
            return np.array(self.omegas, dtype=float)
        if self.spacing == "log":
            return np.geomspace(self.omega_start, self.omega_stop, self.count)
        return np.linspace(self.omega_start, self.omega_stop, self.count)


class _Model(_Section):
    title: str = ""
    seed: Annotated[int, Field(ge=0)] = 0
    plant: Plant
    #: one [contact] table or several [[contact]] tables (one law per contact)
    contact: list[Contact] = Field(min_length=1)
    law: list[LawConfig] = Field(min_length=1)

    @field_validator("contact", "law", mode="before")
    @classmethod
    def _as_list(cls, value):
        return [value] if isinstance(value, dict) else value

    def build_model(self, folder: Path | None = None):
        """Plant, contact(s) and law(s); files named in the config are relative to folder."""
        plant = self.plant.build(folder)
        contact = [c.build() for c in self.contact]
        law = [item.build(folder) for item in self.law]
        if len(contact) != len(law):
            raise ParameterError(
                f"[[contact]] and [[law]]: {len(contact)} contacts but {len(law)} laws; give "
                "one law per contact"
            )
        return plant, contact[0] if len(contact) == 1 else contact, law[0] if len(law) == 1 else law


#: [grid] keys of a sweep config (config paths) and the model fields they set
_GRID_KEY = re.compile(r"^(law|contact)(\[\d+\])?\.(.+)$")
_PLANT_GRID_FIELDS = ("mass", "stiffness", "damping")


def _flatten(table: dict, prefix: str = "") -> dict:
    """Nested TOML tables as dotted keys ({"law": {"parameters": {"gain": v}}} ->
    {"law.parameters.gain": v})."""
    flat = {}
    for key, value in table.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            flat.update(_flatten(value, path))
        else:
            flat[path] = value
    return flat


def _grid_key(key: str) -> str:
    """The model field (a key of fricdamp.parameter_study's grid) a [grid] key sets."""
    if key in ("sweep.force_amplitude", "sweep.base_amplitude"):
        return key.removeprefix("sweep.")
    if key.startswith("plant."):
        field = key[len("plant.") :]
        if field in _PLANT_GRID_FIELDS:
            return key
        raise ValueError(
            f"{key}: the plant keys a grid can vary are {', '.join(_PLANT_GRID_FIELDS)} (the "
            "model's own: damping in N s/m, for an oscillator)"
        )
    match = _GRID_KEY.match(key)
    if match:
        which, index, rest = match.groups()
        index = index or ""
        name = rest.removeprefix("parameters.")
        if which == "law" and name != rest and "." not in name:
            return f"law{index}.{name}"
        if which == "contact" and "." not in rest and rest != "type":
            return f"contact{index}.{rest}"
    raise ValueError(
        f"{key}: not a key a grid can vary; use law.parameters.<name>, contact.<field>, "
        f"plant.{{{','.join(_PLANT_GRID_FIELDS)}}}, sweep.force_amplitude or "
        "sweep.base_amplitude (law[k]. and "
        "contact[k]. for one of several)"
    )


class _Grid(_Section):
    """A [grid] table: a study over model fields (see SweepFile and SimulateFile)."""

    #: [grid]: key -> list of values (every combination), keys as config paths in nested
    #: tables ([grid.law.parameters] gain = [...]) or quoted ("law.parameters.gain" =
    #: [...]); or [[grid]] tables, one combination each (key = value, the same keys in each)
    grid: dict[str, Any] | list[dict[str, Any]] | None = None

    @field_validator("grid")
    @classmethod
    def _grid_lists(cls, value):
        if value is None:
            return None
        scalar = (int, float, str, bool)
        if isinstance(value, list):
            if not value:
                raise ValueError("give at least one [[grid]] table")
            keys = list(_flatten(value[0]))
            if not keys:
                raise ValueError("[[grid]] 1: give at least one key = value")
            for k, table in enumerate(value, start=1):
                flat = _flatten(table)
                if sorted(flat) != sorted(keys):
                    raise ValueError(
                        f"[[grid]] {k}: keys {sorted(flat)}, the first table's are "
                        f"{sorted(keys)} (every combination names the same keys)"
                    )
                for key, item in flat.items():
                    _grid_key(key)
                    if not isinstance(item, scalar):
                        raise ValueError(
                            f"[[grid]] {k}: {key}: expected one number, string or boolean "
                            f"(a [[grid]] table is one combination), got {item!r}"
                        )
            return value
        flat = _flatten(value)
        if not flat:
            raise ValueError("give at least one key with a list of values")
        for key, values in flat.items():
            _grid_key(key)
            if not isinstance(values, list) or not values:
                raise ValueError(f"{key}: expected a non-empty list of values, got {values!r}")
            if not all(isinstance(v, scalar) for v in values):
                raise ValueError(f"{key}: values must be numbers, strings or booleans")
            if len(set(map(repr, values))) != len(values):
                raise ValueError(f"{key}: a value is repeated")
        return value

    @model_validator(mode="after")
    def _plant_keys_fit_the_plant(self):
        plant = getattr(self, "plant", None)
        if self.grid is None or getattr(plant, "type", None) not in ("structure", "cantilever"):
            return self
        tables = self.grid if isinstance(self.grid, list) else [self.grid]
        keys = sorted({k for table in tables for k in _flatten(table) if k.startswith("plant.")})
        if keys:
            raise ValueError(
                f"grid: {', '.join(keys)}: a {plant.type} plant's matrices are not grid "
                "fields; vary contact and law keys here, and the plant with one config each"
            )
        return self

    def study_grid(self) -> dict | list:
        """The grid as fricdamp.parameter_study takes it (model fields -> values; a list of
        combinations for [[grid]] tables, their keys in the first table's order)."""
        if isinstance(self.grid, list):
            keys = list(_flatten(self.grid[0]))
            return [{_grid_key(k): _flatten(table)[k] for k in keys} for table in self.grid]
        return {_grid_key(k): v for k, v in _flatten(self.grid or {}).items()}


class OptimiseConfig(_Section):
    """[optimise]: a design search (fricdamp.optimise) instead of one sweep: ``bounds``
    (keys as a [grid]'s, nested or quoted: ``[optimise.bounds.law.parameters] gain = [5e4,
    5e6]``; each [low, high], both > 0), the ``metric`` (minimised; peak_reduction and
    energy_per_cycle_max maximised, or ``maximise``), ``limits`` (metric = largest value),
    the scan's values a key, the budget of evaluations (sweeps or suites of runs; the
    scan's included) and the periodic fraction a feasible sweep needs. In a ``fricdamp
    sweep`` config it searches sweep metrics; in a ``fricdamp simulate`` config those of
    the runs under [excitation] or the [[record]] suite, by ``aggregate``."""

    bounds: dict[str, Any]
    #: None: peak_receptance (a sweep), peak_displacement (records)
    metric: str | None = None
    maximise: bool | None = None
    #: records: each metric over the suite, "mean" or "max" (the worst record)
    aggregate: Literal["mean", "max"] = "mean"
    limits: dict[str, Real] = Field(default_factory=dict)
    #: a design to beat, evaluated first (keys as the bounds'; None: none)
    start: dict[str, Any] | None = None
    scan: Annotated[int, Field(ge=1, le=20)] = 3
    max_evaluations: Annotated[int, Field(ge=2, le=100_000)] = 80
    min_periodic: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0

    @field_validator("bounds")
    @classmethod
    def _bounds(cls, value):
        flat = _flatten(value)
        if not flat:
            raise ValueError("give at least one key = [low, high]")
        for key, pair in flat.items():
            _grid_key(key)
            if not (isinstance(pair, list) and len(pair) == 2):
                raise ValueError(f"{key}: expected [low, high], got {pair!r}")
        return value

    def search_bounds(self) -> dict:
        """The bounds as fricdamp.optimise takes them (model fields -> (low, high))."""
        return {_grid_key(k): tuple(v) for k, v in _flatten(self.bounds).items()}

    def search_start(self) -> dict | None:
        """The start as fricdamp.optimise takes it (model fields -> value), or None."""
        if self.start is None:
            return None
        return {_grid_key(k): v for k, v in _flatten(self.start).items()}


class SweepFile(_Model, _Grid):
    """A ``fricdamp sweep`` config; with a [grid] table, a parameter study (a sweep per
    combination of the grid's values); with an [optimise] table, a design search."""

    sweep: SweepConfig
    optimise: OptimiseConfig | None = None

    @model_validator(mode="after")
    def _one_study(self):
        if self.optimise is not None and self.grid is not None:
            raise ValueError("give [grid] (a parameter study) or [optimise] (a search), not both")
        return self


class ModeConfig(_Section):
    """[mode]: a nonlinear mode (fricdamp.analysis.nonlinear_mode or exact_nonlinear_mode)
    at modal amplitudes (m kg^0.5) by start/stop/count (log-spaced by default) or a list;
    method "exact" (shooting the exact integrator, any law; steps_per_period) or
    "harmonic-balance" (passive laws only; harmonics); optional resonance predictions at
    force amplitudes ``forces`` (N) on ``excitation_dof``, read at ``dof``."""

    method: Literal["exact", "harmonic-balance"] = "exact"
    amplitude_start: Positive | None = None
    amplitude_stop: Positive | None = None
    count: Annotated[int, Field(ge=1, le=100_000)] | None = None
    spacing: Literal["linear", "log"] = "log"
    amplitudes: list[Positive] | None = None
    mode: Dof = 0
    phase_dof: Dof | None = None
    harmonics: Annotated[int, Field(ge=1, le=200)] | None = None
    steps_per_period: Annotated[int, Field(ge=8, le=100_000)] = 800
    max_change: Positive | None = 0.02
    tolerance: Positive | None = None
    forces: list[Positive] | None = None
    excitation_dof: Dof = 0
    dof: Dof | None = None

    @model_validator(mode="after")
    def _amplitudes(self):
        by_range = (self.amplitude_start, self.amplitude_stop, self.count)
        if self.amplitudes is not None:
            if any(v is not None for v in by_range):
                raise ValueError(
                    "give amplitudes or amplitude_start/amplitude_stop/count, not both"
                )
            if any(b <= a for a, b in zip(self.amplitudes, self.amplitudes[1:], strict=False)):
                raise ValueError("amplitudes must ascend")
        elif any(v is None for v in by_range):
            raise ValueError("give amplitudes, or all of amplitude_start, amplitude_stop and count")
        elif not self.amplitude_start < self.amplitude_stop:
            raise ValueError("amplitude_start must be below amplitude_stop")
        if self.method == "harmonic-balance" and self.harmonics is None:
            raise ValueError("method = 'harmonic-balance' needs harmonics (no default)")
        return self

    def modal_amplitudes(self) -> np.ndarray:
        """The modal amplitudes, m kg^0.5."""
        if self.amplitudes is not None:
            return np.array(self.amplitudes, dtype=float)
        if self.spacing == "log":
            return np.geomspace(self.amplitude_start, self.amplitude_stop, self.count)
        return np.linspace(self.amplitude_start, self.amplitude_stop, self.count)


class ModeFile(_Model):
    """A ``fricdamp mode`` config: the model and its [mode] table."""

    mode: ModeConfig


class RecordConfig(GroundAccelerationConfig):
    """[[record]]: one accelerogram of a suite (name, file relative to the config, scale);
    as [excitation] type = "ground_acceleration" without the type."""

    type: Literal["ground_acceleration"] = "ground_acceleration"
    name: str = Field(min_length=1)

    def _where(self) -> str:
        return f"record {self.name!r}: file"


class SimulateFile(_Model, _Grid):
    """A ``fricdamp simulate`` config; with a [grid] table or [[record]] tables, a
    time-history study (a simulation per combination of the grid and record); with an
    [optimise] table, a design search over the runs' metrics."""

    excitation: Excitation = NoExcitation(type="none")
    simulation: SimulationConfig
    #: [[record]] tables: a suite of accelerograms (in place of [excitation])
    record: list[RecordConfig] | None = None
    optimise: OptimiseConfig | None = None

    @model_validator(mode="after")
    def _one_excitation(self):
        if self.optimise is not None and self.grid is not None:
            raise ValueError("give [grid] (a study) or [optimise] (a search), not both")
        if self.record is not None:
            if not self.record:
                raise ValueError("give at least one [[record]] table")
            if self.excitation.type != "none":
                raise ValueError(
                    "give [excitation] or [[record]] tables (a suite of accelerograms), not both"
                )
            names = [r.name for r in self.record]
            if len(set(names)) != len(names):
                raise ValueError(f"[[record]] names must differ, got {names}")
        return self

    def study(self) -> bool:
        """Whether the config asks for a time-history study ([grid] or [[record]])."""
        return self.grid is not None or self.record is not None


class IdentifyTestConfig(_Section):
    """[[identify.test]]: one measurement of a joint model fit, its file relative to the
    config. fit = "receptance_model": a receptance file (columns omega and receptance), the
    constant normal force it was measured at (N) and its force amplitude (N; default
    identify.force_amplitude); or, with ``base_amplitude`` (m, a shaker table's support
    motion), a transmissibility file (columns omega and transmissibility). fit =
    "time_history_model": a record (columns time from 0, force or torque, displacement or
    angle) at a constant ``normal_force`` (N), or without it its own normal_force column
    replayed; the model's start x0, v0, the fitted window (s) and the record's noise (its
    standard deviation; give every test's or none)."""

    file: str
    normal_force: NonNegative | None = None
    force_amplitude: Positive | None = None
    base_amplitude: Positive | None = None
    x0: Real | list[Real] = 0.0
    v0: Real | list[Real] = 0.0
    window: tuple[NonNegative, Positive] | None = None
    noise: Positive | None = None
    label: str = ""

    @model_validator(mode="after")
    def _one_excitation(self):
        if self.force_amplitude is not None and self.base_amplitude is not None:
            raise ValueError(
                "give force_amplitude (a receptance) or base_amplitude (a transmissibility), "
                "not both"
            )
        return self


#: [[identify.test]] keys that only one of the joint fits takes
_TEST_KEYS = {
    "receptance_model": ("x0", "v0", "window", "noise"),
    "time_history_model": ("force_amplitude", "base_amplitude"),
}


def _default(section: _Section, key: str) -> bool:
    """Whether a section's key holds its default (a resolved config writes defaults out)."""
    return getattr(section, key) == type(section).model_fields[key].default


class IdentifyConfig(_Section):
    """[identify]: which fit, on which file (relative to the config), with its options."""

    fit: Literal[
        "free_decay",
        "friction_line",
        "jenkins_loop",
        "receptance",
        "transmissibility",
        "compare_receptance",
        "compare_time_history",
        "time_history",
        "receptance_model",
        "time_history_model",
    ]
    #: the measurement file (every fit but the joint ones, which take [[identify.test]])
    file: str | None = None
    #: receptance_model, time_history_model: the measurements, fitted jointly
    test: list[IdentifyTestConfig] | None = None
    #: compare_receptance, receptance_model: the model ([plant], [contact], [law]) swept at
    #: this force, N
    force_amplitude: Positive | None = None
    #: compare_receptance: instead of a model, a force sweep saved earlier (a ``fricdamp
    #: sweep`` run's sweep.csv, relative to the config), read with FrequencySweep.load
    simulated: str | None = None
    mass: Positive | None = None
    normal_force: Positive | None = None
    intercept: bool = False
    exclude: list[tuple[Positive, Positive]] = Field(default_factory=list)
    band: tuple[NonNegative, Positive] | None = None
    #: time_history and the joint fits: the model fields fitted (grid keys: plant.damping,
    #: contact.friction_coefficient, ...), starting from the model sections' values
    parameters: list[str] | None = None
    #: compare_time_history, time_history: the model's start (per dof; the record's time
    #: starts at 0)
    x0: Real | list[Real] = 0.0
    v0: Real | list[Real] = 0.0
    #: compare_time_history, time_history: only the samples in (start, stop), s
    window: tuple[NonNegative, Positive] | None = None
    #: compare_time_history, time_history, time_history_model: the force's dof and the
    #: compared response's dof
    excitation_dof: Dof = 0
    dof: Dof = 0
    #: receptance_model: the sweeps' steps (and law samples) per period
    steps_per_period: Annotated[int, Field(ge=8, le=100_000)] = 100

    @model_validator(mode="after")
    def _files(self):
        if self.fit in _TEST_KEYS:
            if self.test is None or not self.test or self.file is not None:
                raise ValueError(
                    f"fit = {self.fit!r} takes its measurements as [[identify.test]] "
                    "tables (file, ...), not identify.file"
                )
            for k, test in enumerate(self.test, start=1):
                given = [key for key in _TEST_KEYS[self.fit] if not _default(test, key)]
                if given:
                    raise ValueError(
                        f"[[identify.test]] {k}: {', '.join(given)} is not for fit = {self.fit!r}"
                    )
            if self.fit == "receptance_model" and any(t.normal_force is None for t in self.test):
                k = next(k for k, t in enumerate(self.test, start=1) if t.normal_force is None)
                raise ValueError(
                    f"[[identify.test]] {k}: give the normal_force (N) it was measured at"
                )
            if self.fit == "time_history_model":
                shared = [k for k in ("x0", "v0", "window") if not _default(self, k)]
                if shared:
                    raise ValueError(
                        f"identify.{shared[0]}: time_history_model takes it per "
                        "[[identify.test]] (each record its own start and window)"
                    )
                noises = [t.noise is None for t in self.test]
                if any(noises) and not all(noises):
                    raise ValueError(
                        "[[identify.test]]: give every test's noise or none (one noise "
                        "level in every record)"
                    )
                return self
            missing = [
                k + 1
                for k, t in enumerate(self.test)
                if t.force_amplitude is None
                and t.base_amplitude is None
                and self.force_amplitude is None
            ]
            if missing:
                raise ValueError(
                    f"[[identify.test]] {missing[0]}: give its force_amplitude (N) or "
                    "identify.force_amplitude (or its base_amplitude, m, for a "
                    "transmissibility)"
                )
        elif self.file is None:
            raise ValueError(f"fit = {self.fit!r} needs identify.file")
        elif self.test is not None:
            raise ValueError(
                "[[identify.test]] tables are for fit = 'receptance_model' and 'time_history_model'"
            )
        return self


class IdentifyFile(_Section):
    """A ``fricdamp identify`` config; ``fit = "compare_receptance"`` also needs the model
    sections ([plant], [contact], [law]) and ``force_amplitude``, or ``simulated``: a
    saved force sweep to compare with instead; ``fit = "compare_time_history"`` and
    ``"time_history"`` the model sections (the record's force drives it, its response is
    compared; time_history fits the fields ``parameters`` names)."""

    title: str = ""
    seed: Annotated[int, Field(ge=0)] = 0
    identify: IdentifyConfig
    plant: Plant | None = None
    contact: list[Contact] | None = None
    law: list[LawConfig] | None = None

    @field_validator("contact", "law", mode="before")
    @classmethod
    def _as_list(cls, value):
        return [value] if isinstance(value, dict) else value

    @model_validator(mode="after")
    def _model_for_comparison(self):
        given = [n for n in ("plant", "contact", "law") if getattr(self, n) is not None]
        if self.identify.simulated is not None:
            if self.identify.fit != "compare_receptance":
                raise ValueError("identify.simulated is for fit = 'compare_receptance'")
            extra = given + (["identify.force_amplitude"] if self.identify.force_amplitude else [])
            if extra:
                raise ValueError(
                    f"compare_receptance takes a model or a saved sweep (identify.simulated), "
                    f"not both: remove {', '.join(extra)} or identify.simulated"
                )
        elif self.identify.fit == "compare_receptance":
            missing = [n for n in ("plant", "contact", "law") if n not in given]
            if self.identify.force_amplitude is None:
                missing.append("identify.force_amplitude")
            if missing:
                raise ValueError(
                    f"compare_receptance needs {', '.join(missing)} (or identify.simulated, "
                    "a saved sweep)"
                )
        elif self.identify.fit in ("compare_time_history", "time_history"):
            missing = [n for n in ("plant", "contact", "law") if n not in given]
            if missing:
                raise ValueError(
                    f"{self.identify.fit} simulates the model: it needs {', '.join(missing)} "
                    "(a law 'schedule' replays the record's normal force)"
                )
        elif self.identify.fit in _TEST_KEYS:
            missing = [n for n in ("plant", "contact") if n not in given]
            if missing or "law" in given:
                raise ValueError(
                    f"{self.identify.fit} runs [plant] and [contact] at each test's normal "
                    "force: " + (f"give {', '.join(missing)}" if missing else "remove [law]")
                )
        fitting = self.identify.fit in ("time_history", *_TEST_KEYS)
        if fitting != (self.identify.parameters is not None):
            raise ValueError(
                "identify.parameters (the model fields to fit) is for fit = 'time_history', "
                "'receptance_model' and 'time_history_model', which need it"
            )
        return self

    def build_model(self, folder: Path | None = None):
        return _Model.build_model(self, folder)


KINDS = {
    "simulate": SimulateFile,
    "sweep": SweepFile,
    "identify": IdentifyFile,
    "mode": ModeFile,
}


def _describe(error: dict) -> str:
    parts = []
    for part in error["loc"]:
        if isinstance(part, int):
            parts.append(f"[{part}]")
        elif part in _TAGS or "[" in part:  # union tags and validator names
            continue
        else:
            parts.append(("." if parts else "") + part)
    location = "".join(parts)
    kind = error["type"]
    if kind == "extra_forbidden":
        return f"{location}: unknown key (remove it or check its spelling)"
    if kind == "missing":
        return f"{location}: required key missing"
    value = error.get("input")
    shown = "" if isinstance(value, dict) else f" (got {value!r})"
    return f"{location or 'top level'}: {error['msg']}{shown}"


_TAGS = {
    "oscillator",
    "rotary",
    "chain",
    "coulomb",
    "jenkins",
    "harmonic",
    "base_motion",
    "ground_acceleration",
    "force_series",
    "none",
}


def load(path: str | Path, kind: str):
    """Read and validate a config file for command ``kind`` ("simulate", "sweep",
    "identify", "mode"); returns the validated config."""
    source = Path(path)
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {sorted(KINDS)}")
    try:
        text = source.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{source}: no such config file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{source}: not valid TOML: {error}") from None
    try:
        return KINDS[kind].model_validate(data)
    except ValidationError as error:
        problems = "\n  ".join(_describe(e) for e in error.errors())
        raise ConfigError(f"{source}: invalid {kind} config:\n  {problems}") from None


def build(config, source: str | Path):
    """Build the fricdamp objects of a model config, naming the section of a physics error."""
    try:
        return config.build_model(Path(source).parent)
    except ParameterError as error:
        raise ConfigError(f"{source}: {error}") from None
    except TypeError as error:
        raise ConfigError(f"{source}: [law.parameters]: {error}") from None


#: config keys that name a file relative to the config
_FILE_KEYS = ("file", "matrices", "simulated")


def resolved(config, folder: str | Path | None = None) -> dict:
    """The config with every default filled in, ready for TOML (None values left out);
    files it names relative to ``folder`` (the config's) made absolute, so the copy in a
    run folder runs as it is."""

    def clean(value):
        if isinstance(value, dict):
            return {
                k: _absolute(v, folder) if k in _FILE_KEYS else clean(v)
                for k, v in value.items()
                if v is not None
            }
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, float) and not math.isfinite(value):
            return str(value)
        return value

    return clean(config.model_dump())


#: a fitted model field (fricdamp.identify's grid keys) in a config's own terms
_FIELD = re.compile(r"^(plant|contact|law)(?:\[(\d+)\])?\.([A-Za-z_]\w*)$")
#: the config key of each plant model field, per plant type
_PLANT_KEYS = {
    "oscillator": {"mass": "mass", "stiffness": "stiffness", "damping": "damping"},
    "rotary": {
        "mass": "inertia",
        "stiffness": "torsional_stiffness",
        "damping": "torsional_damping",
    },
}


def with_estimates(resolved_config: dict, estimates: dict) -> dict:
    """A resolved config (see :func:`resolved`) with fitted model fields (grid keys ->
    values) written into its model sections, in the config's own keys (a rotary joint's
    mass is its inertia; a fitted damping replaces a damping_ratio), and fitted starts into
    identify's (or a test's) x0 and v0: the fitted model, to paste into a sweep or simulate
    config."""
    from .identify._fields import START_KEY

    config = copy.deepcopy(resolved_config)
    for name, value in estimates.items():
        start = START_KEY.match(name)
        if start is not None:  # a fitted start: identify's x0 / v0, or a test's
            test, which, dof = start.groups()
            table = config["identify"] if test is None else config["identify"]["test"][int(test)]
            if dof is None:
                table[which] = float(value)
            else:
                values = table.get(which, 0.0)
                values = list(values) if isinstance(values, list) else [values] * (int(dof) + 1)
                values += [values[-1]] * (int(dof) + 1 - len(values))
                values[int(dof)] = float(value)
                table[which] = [float(v) for v in values]
            continue
        match = _FIELD.match(name)
        if match is None:
            raise ParameterError(f"{name!r} is not a model field of a config")
        which, index, field = match.groups()
        k = int(index or 0)
        if which == "plant":
            plant = config["plant"]
            keys = _PLANT_KEYS.get(plant["type"], {})
            if field not in keys:
                raise ParameterError(f"{name}: a {plant['type']} plant has no config key for it")
            if field == "damping":
                plant.pop("damping_ratio", None)
            plant[keys[field]] = float(value)
        elif which == "contact":
            config["contact"][k][field] = float(value)
        else:
            config["law"][k].setdefault("parameters", {})[field] = float(value)
    return config


def _absolute(name, folder):
    if not isinstance(name, str) or folder is None or Path(name).is_absolute():
        return name
    return str((Path(folder) / name).resolve())


def study_options(path: str | Path, run_function) -> dict[str, Any]:
    """Keyword arguments for a study's ``run`` from a TOML file: every key must be one of
    its keyword parameters, with a value of the default's type."""
    source = Path(path)
    try:
        data = tomllib.loads(source.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{source}: no such config file") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{source}: not valid TOML: {error}") from None
    parameters = {
        name: p
        for name, p in inspect.signature(run_function).parameters.items()
        if name != "out_dir"
    }
    options = {}
    for key, value in data.items():
        if key not in parameters:
            raise ConfigError(f"{source}: {key}: unknown key; the study takes {sorted(parameters)}")
        default = parameters[key].default
        if isinstance(default, str):
            if not isinstance(value, str):
                raise ConfigError(f"{source}: {key}: expected a string, got {value!r}")
            options[key] = value
            continue
        if default is None or not isinstance(default, (bool, int, float, tuple)):
            if key == "jobs" and isinstance(value, int) and not isinstance(value, bool):
                if value < 1:
                    raise ConfigError(f"{source}: jobs: must be >= 1, got {value!r}")
                options[key] = value
                continue
            raise ConfigError(f"{source}: {key}: cannot be set from a config file")
        if isinstance(default, tuple):
            if not isinstance(value, list) or not all(isinstance(v, (int, float)) for v in value):
                raise ConfigError(f"{source}: {key}: expected a list of numbers, got {value!r}")
            value = tuple(float(v) for v in value)
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise ConfigError(f"{source}: {key}: expected true or false, got {value!r}")
        elif isinstance(default, (int, float)) and default is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{source}: {key}: expected a number, got {value!r}")
            if isinstance(default, int) and not isinstance(value, int):
                raise ConfigError(f"{source}: {key}: expected an integer, got {value!r}")
            if value < 0:
                raise ConfigError(f"{source}: {key}: must be >= 0, got {value!r}")
        options[key] = value
    return options
