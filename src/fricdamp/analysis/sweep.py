"""Frequency sweeps: steady-state response over a list of forcing frequencies.

Each frequency's periodic orbit starts from the previous frequency's (continuation), so the
sweep direction decides which branch is followed where several coexist; "both" sweeps up and
down and keeps both, which exposes jumps. With jobs > 1 the frequency list is split into
contiguous blocks run in parallel processes, each continued from its own start.
"""

from __future__ import annotations

import difflib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import partial_path, write_table
from .._pool import process_pool
from .._records import unit as _unit
from .._validate import array_1d, finite, positive
from ..errors import ParameterError
from ..models import BaseMotion, Harmonic
from .metrics import cycle_metrics
from .response import absolute_acceleration
from .steady_state import check_options, check_periodic, steady_state

DIRECTIONS = ("up", "down", "both")
#: where a sweep goes on after a frequency without a periodic orbit: from rest, or from the
#: end of the irregular response's window (the path of a stepped-sine experiment)
AFTER_IRREGULAR = ("rest", "continue")
#: what drives a sweep: a harmonic force on a dof, or harmonic motion of the support
EXCITATIONS = ("force", "base")
#: what a checkpoint's saved points mean; raised when their meaning changes, so an older
#: checkpoint is refused rather than mixed in (2: points without a periodic orbit describe
#: a window of the response, energies are per forcing period, sliding includes slider jumps;
#: 3: each point records its solver and monodromy; 4: the response ratio is stored as
#: "response", the receptance or the transmissibility as the sweep's excitation says)
POINT_FORMAT = 4


@dataclass(frozen=True)
class FrequencySweep:
    """Steady-state response per forcing frequency, in ascending omega order.

    A force sweep (``excitation == "force"``) fills ``receptance``; a base-motion sweep
    (``"base"``) fills ``transmissibility``; the other is NaN. ``frequency_response`` is
    whichever the sweep has.
    """

    omega: np.ndarray = _unit("rad/s")
    amplitude: np.ndarray = _unit("m", "max |x| of the response dof over the orbit (absolute)")
    receptance: np.ndarray = _unit(
        "m/N", "complex first-harmonic X1 / F0 (force sweeps; NaN in a base-motion sweep)"
    )
    transmissibility: np.ndarray = _unit(
        "1",
        "complex first-harmonic X1 / Y0 of the absolute displacement over the support's "
        "(base-motion sweeps; NaN in a force sweep); also the ratio of absolute accelerations",
    )
    phase: np.ndarray = _unit("rad", "angle of the frequency response")
    friction_force_max: np.ndarray = _unit("N", "largest |friction force| (sum over contacts)")
    friction_force_rms: np.ndarray = _unit("N")
    normal_force_max: np.ndarray = _unit("N", "largest normal force over contacts")
    normal_force_rms: np.ndarray = _unit("N")
    energy_per_cycle: np.ndarray = _unit("J", "friction dissipation per forcing period")
    stick_fraction: np.ndarray = _unit("1", "mean over contacts")
    acceleration_max: np.ndarray = _unit(
        "m/s^2",
        "largest |absolute acceleration| of the response dof over the orbit (see "
        "fricdamp.analysis.absolute_acceleration: stick-slip harmonics included)",
    )
    stroke: np.ndarray = _unit(
        "m",
        "largest |contact deformation| over the orbit and the contacts (the damper's stroke; "
        "relative to the support for a grounded contact, so in a base-motion sweep the "
        "relative displacement); 0 without contacts",
    )
    floquet_multiplier: np.ndarray = _unit(
        "1",
        "largest |Floquet multiplier| of the orbit (< 1: stable; NaN where it was marched), "
        "see SteadyState.floquet_multiplier",
    )
    converged: np.ndarray = _unit("bool")
    order: np.ndarray = _unit("1", "orbit period in forcing periods")
    periods_integrated: np.ndarray = _unit("1")
    errors: tuple = _unit("", "why a frequency failed or did not converge ('' where it did)")
    solver: tuple = _unit(
        "",
        "what found each point: 'shooting', 'marching' (auto's fallback, or asked for) or "
        "'failed' (the solve raised), see SteadyState.solver",
    )
    monodromy: tuple = _unit(
        "",
        "where each floquet_multiplier comes from: 'finite-difference', 'broyden' (an "
        "estimate) or 'none', see SteadyState.monodromy",
    )
    direction: str = _unit("", "'up' or 'down'")
    excitation: str = _unit("", "'force' (a harmonic force) or 'base' (harmonic support motion)")
    force_amplitude: float = _unit("N", "the harmonic force's amplitude (NaN in a base sweep)")
    base_amplitude: float = _unit("m", "the support's motion amplitude (NaN in a force sweep)")
    parameters: dict = _unit("")
    version: str = _unit("")
    down: FrequencySweep | None = _unit("", "the down sweep when direction='both'")

    @property
    def frequency_response(self) -> np.ndarray:
        """The receptance (m/N) of a force sweep, the transmissibility (1) of a base sweep."""
        return self.receptance if self.excitation == "force" else self.transmissibility

    @property
    def frequency_response_name(self) -> str:
        """'receptance' or 'transmissibility' (what frequency_response holds)."""
        return "receptance" if self.excitation == "force" else "transmissibility"

    @property
    def frequency_response_unit(self) -> str:
        """'m/N' or '1' (frequency_response's unit)."""
        return "m/N" if self.excitation == "force" else "1"

    def coexisting_responses(self, tolerance: float = 0.01) -> list[dict]:
        """Frequency bands where a "both" sweep's up and down responses differ: at least
        one of the two is a periodic orbit there and their frequency responses differ by
        more than ``tolerance`` (relative to the down sweep's; two irregular windows are
        not counted). Per band: ``from_omega``, ``to_omega`` (rad/s, inclusive),
        ``points``, ``periodic_orbit_in`` (the sorted set of "up", "down", "both" over its
        points) and ``largest_difference`` (relative)."""
        if self.down is None:
            raise ParameterError("coexisting_responses needs a sweep with direction='both'")
        tolerance = positive("tolerance", tolerance)
        up, down = self.frequency_response, self.down.frequency_response
        gap = np.abs(up - down) / np.abs(down)
        differs = (self.converged | self.down.converged) & (gap > tolerance)
        bands = []
        edges = np.flatnonzero(np.diff(np.concatenate(([0], differs.astype(int), [0]))))
        for first, after in zip(edges[::2], edges[1::2], strict=True):
            span = slice(first, after)
            periodic = {
                "both" if a and b else ("up" if a else "down")
                for a, b in zip(self.converged[span], self.down.converged[span], strict=True)
            }
            bands.append(
                {
                    "from_omega": float(self.omega[first]),
                    "to_omega": float(self.omega[after - 1]),
                    "points": int(after - first),
                    "periodic_orbit_in": sorted(periodic),
                    "largest_difference": float(np.max(gap[span])),
                }
            )
        return bands

    def plot(self, **kwargs):
        """Frequency response magnitude and phase against frequency (matplotlib Figure)."""
        from ..plotting import plot_sweep

        return plot_sweep(self, **kwargs)

    def save(self, path: str | os.PathLike) -> list[Path]:
        """Write the sweep, atomically; returns the paths.

        ``.uff`` or ``.unv``: a universal file (dataset 58, complex double precision,
        frequency in Hz; pyuff, ``pip install 'fricdamp[io]'``) as modal-analysis software
        reads measured FRFs: a force sweep's receptance (function type 4, displacement
        over force, response node dof + 1, reference node excitation_dof + 1) or a base
        sweep's transmissibility (function type 9, displacement over displacement), the
        converged points only (uneven abscissa; the format keeps abscissae to 6
        significant digits, ordinates to 13), a down branch as a second record.
        ``fricdamp.read_measurements`` reads it back. Any other name: CSV (a row per
        frequency, units in the header; ``.csv`` added if missing), with a down branch
        that one to ``<name>_down.csv`` beside it."""
        path = Path(path)
        if path.suffix.lower() in (".uff", ".unv"):
            return [_save_uff(self, path)]
        if path.suffix != ".csv":
            path = path.with_name(path.name + ".csv")
        columns = csv_columns(self.excitation)
        paths = [write_table(path, columns, _rows(self))]
        if self.down is not None:
            down = path.with_name(path.stem + "_down.csv")
            paths.append(write_table(down, columns, _rows(self.down)))
        return paths

    @classmethod
    def load(cls, path: str | os.PathLike) -> FrequencySweep:
        """A sweep read back from the CSV that :meth:`save` wrote (a command-line sweep's
        ``sweep.csv`` too), every column as it was saved: plot it, compare it with
        measurements, or save it as a universal file. Where ``<name>_down.csv`` lies beside
        an up sweep's table, it is read as the ``down`` branch (a "both" sweep). The model
        is not in the table: ``parameters`` holds only ``dof``, ``excitation_dof`` and
        ``source`` (the file); ``version`` is the fricdamp that ran the sweep.
        Measured FRFs (and universal files) are :func:`fricdamp.read_measurements`'s."""
        path = Path(path)
        if path.suffix.lower() in (".uff", ".unv"):
            raise ParameterError(
                f"{path}: a universal file keeps only the converged frequency responses; read "
                "it with fricdamp.read_measurements (FrequencySweep.load reads the CSV)"
            )
        if path.suffix != ".csv":
            path = path.with_name(path.name + ".csv")  # as save names it
        up = _load_csv(path)
        down_path = path.with_name(path.stem + "_down.csv")
        if up.direction == "down" or not down_path.exists():
            return up
        down = _load_csv(down_path)
        if down.direction != "down" or not np.array_equal(down.omega, up.omega):
            raise ParameterError(
                f"{down_path}: beside {path.name} but not its down sweep (direction "
                f"{down.direction!r}, or other frequencies); move it away to read the up sweep"
            )
        if down.excitation != up.excitation:
            raise ParameterError(
                f"{down_path}: a {down.excitation} sweep beside a {up.excitation} one"
            )
        return cls(**{**up.__dict__, "down": down})


def _save_uff(sweep: FrequencySweep, path: Path) -> Path:
    """FrequencySweep.save's universal file (see there)."""
    try:
        import pyuff
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("writing UFF needs pyuff: pip install 'fricdamp[io]'") from error
    force = sweep.excitation == "force"
    parameters = sweep.parameters
    records = []
    for branch in (sweep,) if sweep.down is None else (sweep, sweep.down):
        kept = branch.converged & np.isfinite(branch.omega)
        if not kept.any():
            raise ParameterError(
                f"the {branch.direction} sweep has no converged point to write to {path}"
            )
        response = branch.receptance if force else branch.transmissibility
        level = (
            f"F0 = {branch.force_amplitude:g} N" if force else f"Y = {branch.base_amplitude:g} m"
        )
        left_out = int((~kept).sum())
        records.append(
            pyuff.prepare_58(
                id1=f"fricdamp {branch.version} {'receptance' if force else 'transmissibility'}",
                id2=(
                    f"{type(parameters['law']).__name__} law, sweep {branch.direction}"
                    if "law" in parameters
                    else f"sweep {branch.direction}, read from {parameters.get('source')}"
                ),
                id3=f"{level}; {left_out} of {branch.omega.size} points not converged, left out",
                id4="simulated steady states (exact stick-slip integration)",
                id5="NONE",
                func_type=4 if force else 9,
                rsp_node=int(parameters.get("dof", 0)) + 1,
                rsp_dir=1,
                ref_node=int(parameters.get("excitation_dof", 0)) + 1 if force else 0,
                ref_dir=1,
                ord_data_type=6,  # complex, double precision
                num_pts=int(kept.sum()),
                abscissa_spacing=0,  # uneven: the converged frequencies
                abscissa_spec_data_type=18,  # frequency, Hz
                ordinate_spec_data_type=8,  # displacement
                orddenom_spec_data_type=13 if force else 8,  # over force / displacement
                x=branch.omega[kept] / (2 * np.pi),
                data=np.asarray(response[kept], dtype=complex),
            )
        )
    partial = partial_path(path)
    partial.unlink(missing_ok=True)
    writer = pyuff.UFF(str(partial))
    for record in records:
        writer.write_sets(record, mode="add")
    os.replace(partial, path)
    return path


def csv_columns(excitation: str = "force") -> list[str]:
    """FrequencySweep.save's columns: CSV_COLUMNS, with the transmissibility's in place of
    the receptance's for a base-motion sweep."""
    if excitation == "force":
        return list(CSV_COLUMNS)
    return [
        name.replace("receptance", "transmissibility").replace("[m/N]", "[1]")
        for name in CSV_COLUMNS
    ]


#: FrequencySweep.save's columns (a force sweep's; see csv_columns)
CSV_COLUMNS = (
    "omega [rad/s]",
    "amplitude [m]",
    "receptance_real [m/N]",
    "receptance_imag [m/N]",
    "phase [rad]",
    "friction_force_max [N]",
    "friction_force_rms [N]",
    "normal_force_max [N]",
    "normal_force_rms [N]",
    "energy_per_cycle [J]",
    "stick_fraction",
    "acceleration_max [m/s^2]",
    "stroke [m]",
    "floquet_multiplier",
    "monodromy",
    "converged",
    "order",
    "solver",
    "error",
    "periods_integrated",
    "direction",
    "force_amplitude [N]",
    "base_amplitude [m]",
    "dof",
    "excitation_dof",
    "version",
)


def _rows(branch) -> list[list]:
    """CSV rows of one branch, in csv_columns order."""
    response = branch.frequency_response
    return [
        [
            branch.omega[i],
            branch.amplitude[i],
            response[i].real,
            response[i].imag,
            branch.phase[i],
            branch.friction_force_max[i],
            branch.friction_force_rms[i],
            branch.normal_force_max[i],
            branch.normal_force_rms[i],
            branch.energy_per_cycle[i],
            branch.stick_fraction[i],
            branch.acceleration_max[i],
            branch.stroke[i],
            branch.floquet_multiplier[i],
            branch.monodromy[i],
            bool(branch.converged[i]),
            int(branch.order[i]),
            branch.solver[i],
            branch.errors[i],
            int(branch.periods_integrated[i]),
            branch.direction,
            branch.force_amplitude,
            branch.base_amplitude,
            int(branch.parameters.get("dof", 0)),
            int(branch.parameters.get("excitation_dof", 0)),
            branch.version,
        ]
        for i in range(branch.omega.size)
    ]


def _load_csv(path: Path) -> FrequencySweep:
    """One branch written by FrequencySweep.save (see FrequencySweep.load)."""
    import csv

    try:
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such file") from None
    header = rows[0] if rows else []
    for excitation in EXCITATIONS:
        if header == csv_columns(excitation):
            break
    else:
        expected = csv_columns("force")
        missing = [name for name in expected if name not in header]
        raise ParameterError(
            f"{path}: not a sweep table written by FrequencySweep.save (its header should be "
            f"{', '.join(expected[:3])}, ...; missing: {missing or 'none, but in another order'})"
            " (a table from an older fricdamp lacks the last columns: save the sweep again)"
        )
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ParameterError(
                f"{path}: line {line} has {len(row)} values, the header {len(header)}"
            )
    columns = list(zip(*rows[1:], strict=True))
    if not columns:
        raise ParameterError(f"{path}: the sweep table has no rows")
    named = dict(zip((name.split(" [")[0] for name in header), columns, strict=True))
    response = "receptance" if excitation == "force" else "transmissibility"

    def numbers(name, kind=float):
        values = named[name]
        try:
            if kind is bool:
                flags = {"True": True, "False": False}
                return np.array([flags[value] for value in values])
            return np.array([kind(value) for value in values])
        except (KeyError, ValueError):
            bad = next(i for i, v in enumerate(values) if not _reads_as(v, kind))
            raise ParameterError(
                f"{path}: line {bad + 2}, column {name!r}: {values[bad]!r} is not a "
                f"{'True/False' if kind is bool else kind.__name__}"
            ) from None

    def constant(name, kind=float):
        values = numbers(name, kind)
        if not np.all((values == values[0]) | (np.isnan(values) & np.isnan(values[0]))):
            raise ParameterError(f"{path}: column {name!r} differs from row to row")
        return values[0].item()

    direction = _same_text(path, named, "direction")
    if direction not in ("up", "down"):
        raise ParameterError(
            f"{path}: column 'direction' must be 'up' or 'down', got {direction!r}"
        )
    omega = numbers("omega")
    if np.any(np.diff(omega) <= 0.0):
        raise ParameterError(f"{path}: omega must increase from row to row")
    values = numbers(f"{response}_real") + 1j * numbers(f"{response}_imag")
    missing = np.full(omega.size, complex(np.nan, np.nan))
    fields = {name: numbers(name) for name in ("phase", *_MEASURES)}
    return FrequencySweep(
        omega=omega,
        receptance=values if excitation == "force" else missing,
        transmissibility=missing if excitation == "force" else values,
        converged=numbers("converged", bool),
        order=numbers("order", int),
        periods_integrated=numbers("periods_integrated", int),
        errors=tuple(named["error"]),
        solver=tuple(named["solver"]),
        monodromy=tuple(named["monodromy"]),
        direction=direction,
        excitation=excitation,
        force_amplitude=constant("force_amplitude"),
        base_amplitude=constant("base_amplitude"),
        parameters={
            "dof": constant("dof", int),
            "excitation_dof": constant("excitation_dof", int),
            "source": str(path),
        },
        version=_same_text(path, named, "version"),
        down=None,
        **fields,
    )


def _same_text(path: Path, named: dict, name: str) -> str:
    """The one value a text column of a sweep table holds in every row."""
    values = set(named[name])
    if len(values) > 1:
        raise ParameterError(f"{path}: column {name!r} differs from row to row: {sorted(values)}")
    return values.pop()


def _reads_as(value: str, kind) -> bool:
    """Whether a CSV cell converts to kind (bool: 'True' or 'False')."""
    if kind is bool:
        return value in ("True", "False")
    try:
        kind(value)
    except ValueError:
        return False
    return True


#: a point's real-valued results (per frequency, a column each in the table)
_MEASURES = (
    "amplitude",
    "friction_force_max",
    "friction_force_rms",
    "normal_force_max",
    "normal_force_rms",
    "energy_per_cycle",
    "stick_fraction",
    "acceleration_max",
    "stroke",
    "floquet_multiplier",
)
#: what a point records (_point), the sweep's fields but its phase and strings
_FIELDS = ("response", *_MEASURES, "converged", "order", "periods_integrated")


def _point(ss, dof, excitation) -> dict:
    level = cycle_metrics(ss)
    response = ss.receptance if excitation == "force" else ss.transmissibility
    return {
        "amplitude": float(ss.amplitude[dof]),
        "response": complex(response[dof]),
        "friction_force_max": level.friction_force_max,
        "friction_force_rms": level.friction_force_rms,
        "normal_force_max": level.normal_force_max,
        "normal_force_rms": level.normal_force_rms,
        "energy_per_cycle": level.friction_work,
        "stick_fraction": float(np.mean(ss.stick_fraction)) if ss.stick_fraction.size else 0.0,
        "acceleration_max": float(np.max(np.abs(_acceleration(ss.orbit, dof)))),
        "stroke": float(np.max(np.abs(ss.orbit.deformation))) if ss.orbit.deformation.size else 0.0,
        "floquet_multiplier": float(ss.floquet_multiplier),
        "converged": bool(ss.converged),
        "order": int(ss.order),
        "periods_integrated": int(ss.periods_integrated),
        "error": "" if ss.converged else _not_converged(ss),
        "solver": ss.solver,
        "monodromy": ss.monodromy,
    }


def _acceleration(orbit, dof: int) -> np.ndarray:
    """The response dof's absolute acceleration over an orbit record, m/s^2."""
    acceleration = absolute_acceleration(orbit)
    return acceleration if acceleration.ndim == 1 else acceleration[:, dof]


def _not_converged(ss) -> str:
    """Why a point has no periodic orbit, and what its values describe."""
    window = ss.orbit_periods > ss.order  # an irregular response's window was simulated
    searched = ss.periods_integrated - (ss.orbit_periods if window else 0)
    described = (
        f"its values are those of the {ss.orbit_periods} periods after (means per period; "
        "amplitude and force maxima the largest)"
        if window
        else "its values are those of the last period"
    )
    return (
        f"not converged: cycle-to-cycle change {ss.residual:.2g} of the orbit's scale after "
        f"{searched} periods ({ss.solver}); no periodic orbit of up to 12 periods within "
        "reach (a chaotic or very long response; see max_periods and stagnation_periods); "
        f"{described}"
    )


def _failed(message: str) -> dict:
    return {
        "amplitude": np.nan,
        "response": complex(np.nan, np.nan),
        "friction_force_max": np.nan,
        "friction_force_rms": np.nan,
        "normal_force_max": np.nan,
        "normal_force_rms": np.nan,
        "energy_per_cycle": np.nan,
        "stick_fraction": np.nan,
        "acceleration_max": np.nan,
        "stroke": np.nan,
        "floquet_multiplier": np.nan,
        "converged": False,
        "order": 0,
        "periods_integrated": 0,
        "error": message,
        "solver": "failed",
        "monodromy": "none",
    }


def _point_path(checkpoint, branch: str, index: int) -> Path:
    return Path(checkpoint) / f"{branch}-{index:05d}.npz"


def _save_point(path: Path, point: dict, state) -> None:
    """Write one finished point and its continuation state atomically (temp + rename)."""
    encoded = dict(point)
    value = encoded["response"]
    encoded["response"] = [value.real, value.imag]
    arrays = {"point": np.array(json.dumps(encoded))}
    if state is not None:
        for name, array in zip(("x0", "v0", "slider", "law_state"), state["state"], strict=True):
            arrays[name] = np.asarray(array)
        if state.get("jacobian") is not None:
            arrays["jacobian"] = np.asarray(state["jacobian"])
        arrays["omega"] = np.asarray(float(state["omega"]))
        arrays["monodromy_age"] = np.asarray(int(state.get("monodromy_age", 0)))
        if state.get("multiplier_error") is not None:
            arrays["multiplier_error"] = np.asarray(float(state["multiplier_error"]))
        if state.get("end") is not None:
            for name, array in zip(("x0", "v0", "slider", "law_state"), state["end"], strict=True):
                arrays[f"end_{name}"] = np.asarray(array)
    partial = path.with_name(path.name + ".partial")
    with open(partial, "wb") as handle:
        np.savez(handle, **arrays)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(partial, path)


def _load_point(path: Path) -> tuple[dict, dict | None]:
    with np.load(path, allow_pickle=False) as data:
        point = json.loads(str(data["point"]))
        state = None
        if "x0" in data:
            state = {"state": tuple(data[n].copy() for n in ("x0", "v0", "slider", "law_state"))}
            state["jacobian"] = data["jacobian"].copy() if "jacobian" in data else None
            state["omega"] = float(data["omega"])
            state["monodromy_age"] = int(data["monodromy_age"])
            state["multiplier_error"] = (
                float(data["multiplier_error"]) if "multiplier_error" in data else None
            )
            state["end"] = (
                tuple(data[f"end_{n}"].copy() for n in ("x0", "v0", "slider", "law_state"))
                if "end_x0" in data
                else None
            )
    point["response"] = complex(*point["response"])
    return point, state


def excitation_of(force_amplitude, base_amplitude) -> tuple[str, float]:
    """("force", F0) or ("base", Y0) from a sweep's two amplitude keywords, exactly one of
    them given (F0 finite and non-zero, N: a negative one is a half-period phase shift, the
    receptance the same; Y0 > 0, m); ParameterError otherwise."""
    if (force_amplitude is None) == (base_amplitude is None):
        raise ParameterError(
            "give exactly one of force_amplitude (N, a harmonic force: receptance) and "
            "base_amplitude (m, harmonic support motion: transmissibility), got "
            f"force_amplitude={force_amplitude!r}, base_amplitude={base_amplitude!r}"
        )
    if force_amplitude is not None:
        force = finite("force_amplitude", force_amplitude)
        if force == 0.0:
            raise ParameterError(
                "force_amplitude must be non-zero: the receptance X / F0 of an unforced "
                "structure is undefined (for its free response use fd.simulate)"
            )
        return "force", force
    return "base", positive("base_amplitude", base_amplitude)


def _continuation(
    plant,
    contact,
    law,
    omegas,
    forcing,
    dof,
    options,
    checkpoint=None,
    branch="up",
    indices=None,
    after_irregular="rest",
    done=None,
):
    """Steady states along omegas in the given order, each started from the previous one.

    With ``checkpoint`` (a folder) every finished point is written as it completes and a
    point already there is read instead of computed, continuing from its stored state: a
    resumed block computes exactly what an uninterrupted one would. forcing: (excitation,
    amplitude, excitation_dof) as frequency_sweep checked them. ``done``: anything with
    ``put(1)`` (a progress bar's feed, a queue from a worker), told of every point.
    """
    excitation, amplitude, excitation_dof = forcing
    out = []
    start = None
    for position, omega in enumerate(omegas):
        path = None
        if checkpoint is not None:
            path = _point_path(checkpoint, branch, int(indices[position]))
            if path.exists():
                point, state = _load_point(path)
                out.append(point)
                start = _next_start(start, state, point, after_irregular)
                if done is not None:
                    done.put(1)
                continue
        state = None
        try:
            ss = steady_state(
                plant,
                contact,
                law,
                Harmonic(amplitude, float(omega), dof=excitation_dof)
                if excitation == "force"
                else BaseMotion(amplitude, float(omega)),
                start=start,
                warmup_periods=0 if start else 3,
                **options,
            )
            point = _point(ss, dof, excitation)
            state = ss.state
        except (ValueError, RuntimeError, ArithmeticError) as error:
            point = _failed(f"{type(error).__name__}: {error}")
        start = _next_start(start, state, point, after_irregular)
        out.append(point)
        if path is not None:
            _save_point(path, point, state)
        if done is not None:
            done.put(1)
    return out


def _next_start(start, state, point, after_irregular="rest"):
    """Where the next frequency starts: this orbit, with the one before it when both are
    converged orbits of the same order (for one period: the secant predictor; for n > 1:
    shooting on the n-period map); rest (None) after a failure, and after a point without
    a periodic orbit unless ``after_irregular == "continue"``: then where its window ended."""
    if state is None:
        return None
    if not point["converged"]:
        if after_irregular == "continue" and state.get("end") is not None:
            return {"state": state["end"], "omega": state["omega"], "order": 1}
        return None
    if start is None or point["order"] != start.get("order", 1):
        return dict(state, order=point["order"])
    before = {key: value for key, value in start.items() if key != "previous"}
    return dict(state, order=point["order"], previous=before)


def _manifest(checkpoint, description: dict, tasks) -> list:
    """Check or write the checkpoint's description; returns the blocks to run.

    A checkpoint belongs to one sweep: resuming with other settings is refused. The blocks
    (which frequencies continue from which) are those of the first run, whatever ``jobs``
    is now, so the resumed result is the uninterrupted one.
    """
    folder = Path(checkpoint)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "sweep.json"
    if path.exists():
        stored = json.loads(path.read_text())
        for key, value in description.items():
            there = stored.get(key)
            if there != value:
                if isinstance(there, list) and isinstance(value, list) and len(there) == len(value):
                    index = next(
                        i for i, (a, b) in enumerate(zip(there, value, strict=True)) if a != b
                    )
                    key, there, value = f"{key}[{index}]", there[index], value[index]
                raise ParameterError(
                    f"checkpoint {folder} was written by a different sweep ({key} differs: "
                    f"{there!r} there, {value!r} now); use another folder"
                )
        return [(branch, np.array(indices, dtype=int)) for branch, indices in stored["blocks"]]
    blocks = [(branch, [int(i) for i in indices]) for branch, indices in tasks]
    partial = path.with_name(path.name + ".partial")
    partial.write_text(json.dumps(description | {"blocks": blocks}, indent=1))
    os.replace(partial, path)
    return [(branch, np.array(indices, dtype=int)) for branch, indices in blocks]


def frequency_sweep(
    plant,
    contact,
    law,
    omegas,
    *,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    direction: str = "up",
    jobs: int | None = None,
    excitation_dof: int = 0,
    dof: int = 0,
    progress: bool = True,
    checkpoint: str | os.PathLike | None = None,
    after_irregular: str = "rest",
    **options,
) -> FrequencySweep:
    """Steady-state receptance (or transmissibility) of a friction-damped structure over
    forcing frequencies.

    Give exactly one of ``force_amplitude`` (a force sweep: ``receptance``) and
    ``base_amplitude`` (the support moves: ``transmissibility``).

    Parameters
    ----------
    plant, contact, law
        As for :func:`fricdamp.simulate`.
    omegas : array of float
        Forcing frequencies, rad/s (> 0, distinct); returned in ascending order.
    force_amplitude : float
        Harmonic force amplitude, N, applied to ``excitation_dof``.
    base_amplitude : float
        Harmonic support displacement amplitude, m (> 0): every spring, dashpot and contact
        attached to the support moves with it (a seismic or motor-side input; see
        :class:`fricdamp.BaseMotion`). ``excitation_dof`` must then be 0 (unused).
    direction : {"up", "down", "both"}
        Continuation direction; "both" also returns the down sweep as ``.down``.
    jobs : int or None
        Parallel processes (None = all cores, 1 = in this process). Blocks of neighbouring
        frequencies are continued independently.
    dof : int
        Degree of freedom whose response is reported.
    progress : bool
        Show a progress bar (tqdm) on stderr.
    checkpoint : path, optional
        A folder where every finished point is written as it completes (atomically). Run
        again with the same folder and settings to resume: finished points are read, not
        recomputed, and the result equals an uninterrupted run's.
    after_irregular : {"rest", "continue"}
        Where the sweep goes on after a frequency without a periodic orbit: from rest (the
        default: the next point's solve does not inherit a wandering state), or from where
        that point's window of the irregular response ended, as a stepped-sine experiment
        carries its state on (compare with measurements this way).
    **options
        Passed to :func:`fricdamp.steady_state` (steps_per_period, tolerance, ...).
    """
    if np.ndim(omegas) > 1:
        raise ParameterError(
            f"omegas must be a scalar or a 1-D sequence of frequencies (rad/s), got an array "
            f"of shape {np.shape(omegas)}"
        )
    omegas = np.sort(array_1d("omegas", omegas, strictly_positive=True))
    if omegas.size == 0 or np.any(np.diff(omegas) == 0.0):
        raise ParameterError("omegas must hold at least one frequency, without repeats")
    check_periodic(law)
    excitation, amplitude = excitation_of(force_amplitude, base_amplitude)
    if excitation == "force":
        force_amplitude = amplitude
        forcing = ("force", force_amplitude, excitation_dof)
    else:
        base_amplitude = amplitude
        if excitation_dof != 0:
            raise ParameterError(
                f"excitation_dof is for force sweeps; a base_amplitude sweep moves the "
                f"support, got excitation_dof={excitation_dof!r}"
            )
        forcing = ("base", base_amplitude, 0)
    if direction not in DIRECTIONS:
        raise ParameterError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    if after_irregular not in AFTER_IRREGULAR:
        raise ParameterError(
            f"after_irregular must be one of {AFTER_IRREGULAR}, got {after_irregular!r}"
        )
    known = (
        "steps_per_period",
        "tolerance",
        "max_newton",
        "max_periods",
        "stagnation_periods",
        "window_periods",
        "solver",
        "fresh_monodromy",
    )
    unknown = sorted(set(options) - set(known))
    if unknown:
        close = difflib.get_close_matches(unknown[0], known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ParameterError(
            f"unknown options for frequency_sweep: {unknown}{hint}; steady-state options are "
            f"{', '.join(known)}"
        )
    check_options(**options)
    if dof >= plant.n_dof or excitation_dof >= plant.n_dof:
        raise ParameterError(f"dof and excitation_dof must be < {plant.n_dof}")
    jobs = os.cpu_count() or 1 if jobs is None else int(jobs)
    if jobs < 1:
        raise ParameterError(f"jobs must be >= 1 or None, got {jobs!r}")
    branches = ["up", "down"] if direction == "both" else [direction]
    tasks = []
    for branch in branches:
        order = np.arange(omegas.size) if branch == "up" else np.arange(omegas.size)[::-1]
        blocks = max(1, min(jobs // len(branches) or 1, order.size))
        for block in np.array_split(order, blocks):
            if block.size:
                tasks.append((branch, block))
    if checkpoint is not None:
        description = {
            "omegas": [repr(float(w)) for w in omegas],
            "direction": direction,
            "excitation": [forcing[0], repr(forcing[1])],
            "after_irregular": after_irregular,
            "model": [repr(plant), repr(contact), repr(law)],
            "excitation_dof": excitation_dof,
            "dof": dof,
            "options": {k: repr(v) for k, v in sorted(options.items())},
            "version": __version__,
            "point_format": POINT_FORMAT,
        }
        tasks = _manifest(checkpoint, description, tasks)
    args = (plant, contact, law)
    results: dict[str, dict[float, dict]] = {b: {} for b in branches}
    bar = _progress(omegas.size * len(branches), progress)

    def block_arguments(branch, block, done):
        return (
            *args,
            omegas[block],
            forcing,
            dof,
            options,
            checkpoint,
            branch,
            block,
            after_irregular,
            done,
        )

    if jobs == 1 or len(tasks) == 1:
        feed = _BarFeed(bar) if progress else None
        for branch, block in tasks:
            for index, point in zip(
                block, _continuation(*block_arguments(branch, block, feed)), strict=True
            ):
                results[branch][float(omegas[index])] = point
    else:
        for (branch, block), points in zip(
            tasks,
            _parallel_blocks(tasks, block_arguments, jobs, bar if progress else None),
            strict=True,
        ):
            for index, point in zip(block, points, strict=True):
                results[branch][float(omegas[index])] = point
    bar.close()
    parameters = {
        "plant": plant,
        "contact": contact,
        "law": law,
        "jobs": jobs,
        "excitation_dof": excitation_dof,
        "dof": dof,
        "after_irregular": after_irregular,
        **options,
    }
    records = {}
    for branch in branches:
        points = [results[branch][float(w)] for w in omegas]
        values = {name: np.array([p[name] for p in points]) for name in _FIELDS}
        response = values.pop("response")
        missing = np.full(omegas.size, complex(np.nan, np.nan))
        records[branch] = FrequencySweep(
            omega=omegas.copy(),
            receptance=response if forcing[0] == "force" else missing,
            transmissibility=missing if forcing[0] == "force" else response,
            phase=np.angle(response),
            errors=tuple(p["error"] for p in points),
            solver=tuple(p["solver"] for p in points),
            monodromy=tuple(p["monodromy"] for p in points),
            direction=branch,
            excitation=forcing[0],
            force_amplitude=np.nan if force_amplitude is None else force_amplitude,
            base_amplitude=np.nan if base_amplitude is None else base_amplitude,
            parameters=parameters,
            version=__version__,
            down=None,
            **values,
        )
    if direction == "both":
        up = records["up"]
        return FrequencySweep(**{**up.__dict__, "down": records["down"]})
    return records[branches[0]]


def _parallel_blocks(tasks, block_arguments, jobs, bar) -> list:
    """Each task's points, the blocks run on a pool of processes; with ``bar`` (a progress
    bar) the workers report every point through a queue, so the bar moves per frequency
    and not per block."""
    from concurrent.futures import FIRST_COMPLETED, wait

    manager = None
    queue = None
    if bar is not None:
        from multiprocessing import Manager

        manager = Manager()
        queue = manager.Queue()
    try:
        with process_pool(min(jobs, len(tasks))) as pool:
            futures = [
                pool.submit(_continuation, *block_arguments(branch, block, queue))
                for branch, block in tasks
            ]
            pending = set(futures)
            while pending:
                _, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(queue, bar)
            _drain(queue, bar)
            return [future.result() for future in futures]
    finally:
        if manager is not None:
            manager.shutdown()


def _drain(queue, bar) -> None:
    """Move the points the workers reported onto the bar."""
    if queue is None:
        return
    import queue as queues

    while True:
        try:
            bar.update(queue.get_nowait())
        except queues.Empty:
            return


class _BarFeed:
    """A progress bar as ``_continuation``'s ``done`` (``put(n)`` moves it by n)."""

    def __init__(self, bar):
        self.bar = bar

    def put(self, n):
        self.bar.update(n)


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool, description: str = "sweep", unit: str = "freq"):
    """A tqdm bar on stderr (or one that shows nothing)."""
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=description, unit=unit, leave=False)
