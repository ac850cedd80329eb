"""Readers for measured data: CSV with units in the header, HDF5, and UFF dataset 58.

Every reader validates the whole file before returning (nothing is half-loaded) and converts
values to SI. Errors name the file, the column and the row (or dataset) at fault.

CSV layout::

    # comment lines start with '#', anywhere before the header
    time [s],displacement [mm],force [N]
    0.000,0.12,1.5
    ...

HDF5 layout: one 1-D dataset per column (at the root, or in ``group``), each with a string
attribute ``unit``. UFF: dataset 58 records (function type 4 FRFs, 9 transmissibilities or
1 time responses), read with the pyuff library.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._files import partial_path
from ..errors import ParameterError

#: unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
    "m": ("length", 1.0),
    "mm": ("length", 1e-3),
    "um": ("length", 1e-6),
    "rad": ("angle", 1.0),
    "deg": ("angle", math.pi / 180.0),
    "m/s": ("speed", 1.0),
    "mm/s": ("speed", 1e-3),
    "rad/s": ("angular speed", 1.0),
    "deg/s": ("angular speed", math.pi / 180.0),
    "m/s^2": ("acceleration", 1.0),
    "g": ("acceleration", 9.80665),  # standard gravity (accelerograms)
    "cm/s^2": ("acceleration", 1e-2),
    "N": ("force", 1.0),
    "kN": ("force", 1e3),
    "N m": ("torque", 1.0),
    "Nm": ("torque", 1.0),
    "N mm": ("torque", 1e-3),
    "V": ("voltage", 1.0),
    "counts": ("count", 1.0),
    "Hz": ("frequency", 1.0),
    "m/N": ("receptance", 1.0),
    "mm/N": ("receptance", 1e-3),
    "rad/(N m)": ("angular receptance", 1.0),
    "": ("dimensionless", 1.0),
    "-": ("dimensionless", 1.0),
    "1": ("dimensionless", 1.0),
}

#: known column -> dimensions it may have (SI unit of each follows from UNITS)
COLUMNS: dict[str, tuple[str, ...]] = {
    "time": ("time",),
    "displacement": ("length", "angle"),
    "deformation": ("length", "angle"),
    "deformation_rate": ("speed", "angular speed"),
    "angle": ("angle",),
    "velocity": ("speed", "angular speed"),
    "angular_velocity": ("angular speed",),
    "acceleration": ("acceleration",),
    "force": ("force", "torque"),
    "friction_force": ("force", "torque"),
    "friction": ("force", "torque"),
    "normal_force": ("force",),
    "torque": ("torque",),
    "load_cell": ("force",),
    "encoder": ("count",),
    "command": ("voltage",),
    "frequency": ("frequency",),
    "omega": ("angular speed",),
    "receptance": ("receptance", "angular receptance"),  # complex (HDF5 only)
    "receptance_real": ("receptance", "angular receptance"),
    "receptance_imag": ("receptance", "angular receptance"),
    "transmissibility": ("dimensionless",),  # complex (HDF5 only)
    "transmissibility_real": ("dimensionless",),
    "transmissibility_imag": ("dimensionless",),
    # controller signals of fricdamp.rig loop logs
    "estimate": ("dimensionless",),
    "correction": ("dimensionless",),
    "force_demand": ("force",),
    "force_saturated": ("dimensionless",),
}

#: complex FRF columns: given as <name>_real and <name>_imag (or complex HDF5 datasets)
COMPLEX_COLUMNS = ("receptance", "transmissibility")

#: columns that must be strictly increasing (an abscissa)
ABSCISSAE = ("time", "frequency", "omega")


@dataclass(frozen=True)
class Measurements:
    """Measured columns in SI units, validated.

    ``columns`` maps names to arrays (``receptance`` is complex when the file gives an FRF);
    ``units`` gives each column's SI unit; ``metadata`` holds comments and file attributes.
    """

    columns: dict[str, np.ndarray]
    units: dict[str, str]
    source: Path
    metadata: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(
                f"{self.source}: no column {name!r}; columns are {list(self.columns)}"
            ) from None

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def __len__(self) -> int:
        return len(next(iter(self.columns.values())))


def _si_unit(dimension: str, unit: str) -> str:
    for name, (dim, factor) in UNITS.items():
        if dim == dimension and factor == 1.0:
            return name
    return unit  # pragma: no cover - every dimension has an SI entry


def _column_spec(source: Path, entry: str, allow_unknown: bool) -> tuple[str, str]:
    text = entry.strip()
    if "[" in text:
        if not text.endswith("]"):
            raise ParameterError(f"{source}: header entry {entry!r} must look like 'name [unit]'")
        name, unit = text[:-1].split("[", 1)
        name, unit = name.strip(), unit.strip()
    else:
        name, unit = text, ""
    if not name:
        raise ParameterError(f"{source}: empty column name in header entry {entry!r}")
    if unit not in UNITS:
        raise ParameterError(
            f"{source}: column {name!r} has unknown unit {unit!r}; known units: "
            f"{', '.join(repr(u) for u in UNITS if u)}"
        )
    if name not in COLUMNS and not allow_unknown:
        raise ParameterError(
            f"{source}: unknown column {name!r}; known columns: {', '.join(COLUMNS)} "
            "(pass allow_unknown=True to keep others)"
        )
    dimension = UNITS[unit][0]
    if name in COLUMNS and dimension not in COLUMNS[name]:
        raise ParameterError(
            f"{source}: column {name!r} in {unit!r} ({dimension}) must be a "
            f"{' or '.join(COLUMNS[name])}"
        )
    return name, unit


def _finish(
    source: Path,
    raw: dict[str, np.ndarray],
    units: dict[str, str],
    required,
    metadata: dict,
) -> Measurements:
    """Validate lengths, finiteness and abscissae; convert to SI; build the record."""
    if not raw:
        raise ParameterError(f"{source}: no columns")
    lengths = {name: values.shape[0] for name, values in raw.items()}
    if len(set(lengths.values())) > 1:
        raise ParameterError(f"{source}: columns have different lengths: {lengths}")
    if next(iter(lengths.values())) < 2:
        raise ParameterError(f"{source}: needs at least 2 rows, got {next(iter(lengths.values()))}")
    for name in COMPLEX_COLUMNS:
        if name in raw:
            raise ParameterError(
                f"{source}: a real {name!r} column is ambiguous; give {name}_real and "
                f"{name}_imag (or a complex HDF5 dataset)"
            )
    columns, si_units = {}, {}
    for name, values in raw.items():
        if values.ndim != 1:
            raise ParameterError(f"{source}: column {name!r} must be 1-D, got {values.shape}")
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ParameterError(
                f"{source}: column {name!r} has a non-finite value at row {int(bad[0])} "
                f"({float(values[bad[0]])!r}); remove or fill it"
            )
        dimension, factor = UNITS[units[name]]
        columns[name] = values * factor if factor != 1.0 else values.copy()
        si_units[name] = _si_unit(dimension, units[name])
    for name in ABSCISSAE:
        if name in columns:
            steps = np.diff(columns[name])
            bad = np.flatnonzero(steps <= 0.0)
            if bad.size:
                i = int(bad[0])
                what = "repeated" if steps[i] == 0.0 else "not increasing (unsorted)"
                raise ParameterError(
                    f"{source}: {name} is {what} at rows {i} and {i + 1} "
                    f"({float(columns[name][i])!r}, {float(columns[name][i + 1])!r}); "
                    f"{name} must be strictly increasing"
                )
    for name in COMPLEX_COLUMNS:
        real, imag = f"{name}_real", f"{name}_imag"
        if real in columns or imag in columns:
            if not {real, imag} <= set(columns):
                raise ParameterError(f"{source}: an FRF needs both {real} and {imag} columns")
            columns[name] = columns[real] + 1j * columns[imag]
            si_units[name] = si_units[real]
    if "frequency" in columns and "omega" not in columns:
        columns["omega"] = 2.0 * math.pi * columns["frequency"]
        si_units["omega"] = "rad/s"
    missing = [name for name in (required or ()) if name not in columns]
    if missing:
        raise ParameterError(f"{source}: missing column(s) {missing}; the file has {list(columns)}")
    for values in columns.values():
        values.setflags(write=False)
    return Measurements(columns, si_units, source, metadata)


def _read_csv(source: Path, required, allow_unknown: bool) -> Measurements:
    comments, header, rows = [], None, []
    with open(source, newline="") as handle:
        for line_number, row in enumerate(csv.reader(handle), start=1):
            if not row or all(not cell.strip() for cell in row):
                continue
            if row[0].lstrip().startswith("#"):
                if header is None:
                    comments.append(",".join(row).lstrip()[1:].strip())
                continue
            if header is None:
                if len(row) == 1 and ";" in row[0]:
                    raise ParameterError(
                        f"{source}: the header {row[0]!r} is separated by ';'; "
                        "read_measurements reads comma-separated CSV (with '.' decimals): "
                        "export with commas"
                    )
                header = [
                    (_column_spec(source, entry, allow_unknown), line_number) for entry in row
                ]
                continue
            if len(row) != len(header):
                raise ParameterError(
                    f"{source}: line {line_number} has {len(row)} values, the header {len(header)}"
                )
            values = []
            for cell, ((name, _), _) in zip(row, header, strict=True):
                try:
                    values.append(float(cell))
                except ValueError:
                    raise ParameterError(
                        f"{source}: line {line_number}, column {name!r}: {cell!r} is not a number"
                    ) from None
            rows.append(values)
    if header is None:
        raise ParameterError(f"{source}: no header line ('name [unit],...') found")
    names = [name for (name, _), _ in header]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ParameterError(f"{source}: repeated column(s) {duplicates}")
    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    raw = {name: data[:, i] for i, name in enumerate(names)}
    units = {name: unit for (name, unit), _ in header}
    return _finish(source, raw, units, required, {"comments": comments})


def _read_hdf5(source: Path, required, allow_unknown: bool, group: str | None) -> Measurements:
    try:
        import h5py
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("reading HDF5 needs h5py: pip install 'fricdamp[io]'") from error
    raw, units, metadata = {}, {}, {}
    with h5py.File(source, "r") as handle:
        node = handle if group is None else handle.get(group)
        if node is None:
            groups = [name for name in handle if isinstance(handle[name], h5py.Group)]
            raise ParameterError(f"{source}: no group {group!r}; groups: {groups}")
        metadata = {key: _attribute(value) for key, value in node.attrs.items()}
        for name, item in node.items():
            if not isinstance(item, h5py.Dataset):
                continue
            unit = _attribute(item.attrs.get("unit", ""))
            key, unit = _column_spec(source, f"{name} [{unit}]", allow_unknown)
            values = item[()]
            if values.dtype.kind not in "fiuc":
                raise ParameterError(f"{source}: dataset {name!r} is not numeric ({values.dtype})")
            if key in COMPLEX_COLUMNS and values.dtype.kind == "c":
                raw[f"{key}_real"], raw[f"{key}_imag"] = values.real, values.imag
                units[f"{key}_real"] = units[f"{key}_imag"] = unit
                continue
            raw[key] = np.asarray(values, dtype=float)
            units[key] = unit
    return _finish(source, raw, units, required, metadata)


def _attribute(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


#: UFF 58 ordinate types (specific data type codes) and their response names
_UFF_RESPONSES = {8: "displacement", 11: "velocity", 12: "acceleration", 13: "force"}


def _read_uff(source: Path, required, dataset: int) -> Measurements:
    try:
        import pyuff
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("reading UFF needs pyuff: pip install 'fricdamp[io]'") from error
    try:
        sets = pyuff.UFF(str(source)).read_sets()
    except Exception as error:  # pyuff raises bare exceptions on malformed files
        raise ParameterError(f"{source}: not a readable UFF file ({error})") from error
    sets = [sets] if isinstance(sets, dict) else list(sets)
    records = [s for s in sets if int(s.get("type", 0)) == 58]
    if not records:
        raise ParameterError(
            f"{source}: no dataset 58 records (found types {[s.get('type') for s in sets]})"
        )
    if not 0 <= dataset < len(records):
        raise ParameterError(f"{source}: dataset {dataset} requested, the file has {len(records)}")
    record = records[dataset]
    x = np.asarray(record["x"], dtype=float)
    data = np.asarray(record["data"])
    function = int(record["func_type"])
    ordinate = int(record.get("ordinate_spec_data_type", 0))
    metadata = {
        "id1": str(record.get("id1", "")).strip(),
        "function_type": function,
        "response_node": int(record.get("rsp_node", 0)),
        "response_direction": int(record.get("rsp_dir", 0)),
        "reference_node": int(record.get("ref_node", 0)),
        "reference_direction": int(record.get("ref_dir", 0)),
        "records_in_file": len(records),
    }
    if function == 4:  # frequency response function, abscissa in Hz
        if ordinate not in (8, 11, 12):
            raise ParameterError(
                f"{source}: FRF ordinate type {ordinate} is not displacement (8), velocity (11) "
                "or acceleration (12) over force"
            )
        frequency = x
        if np.any(frequency <= 0.0) and ordinate != 8:
            raise ParameterError(f"{source}: mobility/accelerance at 0 Hz cannot be converted")
        s = 2j * math.pi * frequency
        receptance = data / {8: 1.0, 11: s, 12: s * s}[ordinate]
        raw = {
            "frequency": frequency,
            "receptance_real": np.real(receptance).astype(float),
            "receptance_imag": np.imag(receptance).astype(float),
        }
        units = {"frequency": "Hz", "receptance_real": "m/N", "receptance_imag": "m/N"}
        metadata["converted_from"] = _UFF_RESPONSES[ordinate]
    elif function == 9:  # transmissibility, abscissa in Hz
        denominator = int(record.get("orddenom_spec_data_type", 0))
        if ordinate not in (8, 11, 12) or denominator != ordinate:
            raise ParameterError(
                f"{source}: a transmissibility must be a motion over the same kind of motion "
                f"(8/8, 11/11 or 12/12), got ordinate {ordinate} over {denominator}"
            )
        raw = {
            "frequency": x,
            "transmissibility_real": np.real(data).astype(float),
            "transmissibility_imag": np.imag(data).astype(float),
        }
        units = {"frequency": "Hz", "transmissibility_real": "1", "transmissibility_imag": "1"}
        metadata["converted_from"] = _UFF_RESPONSES[ordinate]
    elif function == 1:  # time response
        name = _UFF_RESPONSES.get(ordinate)
        if name is None or np.iscomplexobj(data):
            raise ParameterError(
                f"{source}: time response of ordinate type {ordinate} not supported"
            )
        unit = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2", "force": "N"}[name]
        raw = {"time": x, name: np.asarray(data, dtype=float)}
        units = {"time": "s", name: unit}
    else:
        raise ParameterError(
            f"{source}: UFF function type {function} not supported (1 = time response, 4 = FRF, "
            "9 = transmissibility)"
        )
    return _finish(source, raw, units, required, metadata)


#: PEER strong-motion record headers: units line, NGA-West2 and older NGA count lines
_PEER_UNITS = {"G": "g", "CM/S/S": "cm/s^2", "CM/SEC/SEC": "cm/s^2", "CM/S^2": "cm/s^2"}
_PEER_COUNT_NEW = re.compile(r"NPTS\s*=\s*(\d+)\s*,\s*DT\s*=\s*([-+0-9.EeDd]+)")
_PEER_COUNT_OLD = re.compile(r"^\s*(\d+)\s+([-+0-9.EeDd]+)\s+NPTS\s*,\s*DT", re.I)


def _read_peer(source: Path, required) -> Measurements:
    """A PEER NGA strong-motion record (.AT2): four header lines (database, event and
    station, 'ACCELERATION TIME SERIES IN UNITS OF G', 'NPTS= n, DT= dt SEC' or the older
    'n dt NPTS, DT'), then the n samples, several a line."""
    lines = source.read_text(errors="replace").splitlines()
    if len(lines) < 5:
        raise ParameterError(f"{source}: a PEER record needs 4 header lines and data")
    kind = lines[2].upper()
    if "ACCELERATION" not in kind:
        raise ParameterError(
            f"{source}: line 3 says {lines[2].strip()!r}; only acceleration records (.AT2) are read"
        )
    match = re.search(r"UNITS OF\s+(\S+)", kind)
    unit = _PEER_UNITS.get(match.group(1).rstrip(".")) if match else None
    if unit is None:
        raise ParameterError(
            f"{source}: line 3 gives no known units ({lines[2].strip()!r}); expected UNITS OF G"
            " or CM/S/S"
        )
    count = _PEER_COUNT_NEW.search(lines[3].upper()) or _PEER_COUNT_OLD.search(lines[3])
    if count is None:
        raise ParameterError(
            f"{source}: line 4 ({lines[3].strip()!r}) gives no sample count and step: expected "
            "'NPTS= n, DT= dt SEC'"
        )
    n, dt = int(count.group(1)), float(count.group(2).upper().replace("D", "E"))
    if dt <= 0.0:
        raise ParameterError(f"{source}: line 4 gives a time step DT = {dt!r}; it must be > 0")
    try:
        values = np.array(" ".join(lines[4:]).replace("D", "E").split(), dtype=float)
    except ValueError as error:
        raise ParameterError(f"{source}: a sample is not a number ({error})") from None
    if values.size != n:
        raise ParameterError(
            f"{source}: the header says NPTS = {n} but the file holds {values.size} samples"
        )
    metadata = {"database": lines[0].strip(), "record": lines[1].strip(), "time_step": dt}
    raw = {"time": np.arange(n) * dt, "acceleration": values}
    return _finish(source, raw, {"time": "s", "acceleration": unit}, required, metadata)


def read_measurements(
    path: str | os.PathLike,
    *,
    required=None,
    allow_unknown: bool = False,
    group: str | None = None,
    dataset: int = 0,
) -> Measurements:
    """Read a measurement file into SI units, by suffix: .csv/.txt, .h5/.hdf5, .uff/.unv,
    or .at2 (a PEER NGA strong-motion acceleration record: columns time and acceleration).

    Parameters
    ----------
    path : path
        The file.
    required : sequence of str, optional
        Columns that must be present (for example ``("time", "displacement")``).
    allow_unknown : bool
        Keep columns whose names are not in :data:`COLUMNS` instead of refusing them.
    group : str, optional
        HDF5 group holding the datasets (default: the root).
    dataset : int
        Which dataset 58 record of a UFF file (default the first).
    """
    source = Path(path)
    if not source.exists():
        raise FileNotFoundError(f"no measurement file at {source}")
    suffix = source.suffix.lower()
    if suffix in (".csv", ".txt"):
        return _read_csv(source, required, allow_unknown)
    if suffix in (".h5", ".hdf5"):
        return _read_hdf5(source, required, allow_unknown, group)
    if suffix in (".uff", ".unv"):
        return _read_uff(source, required, dataset)
    if suffix == ".at2":
        return _read_peer(source, required)
    raise ParameterError(
        f"{source}: unknown file type {suffix!r}; use .csv, .txt, .h5, .hdf5, .uff, .unv or .at2"
    )


def write_csv(path: str | os.PathLike, columns: dict, units: dict, comments=()) -> Path:
    """Write columns (SI) as a CSV that :func:`read_measurements` reads back, atomically.

    A complex column (``receptance``, ``transmissibility``) is written as ``<name>_real`` /
    ``<name>_imag``.
    """
    target = Path(path)
    names, arrays, labels = [], [], []
    for name, values in columns.items():
        values = np.asarray(values)
        if np.iscomplexobj(values):
            for part, array in (("real", values.real), ("imag", values.imag)):
                names.append(f"{name}_{part}")
                arrays.append(array)
                labels.append(f"{name}_{part} [{units[name]}]")
        else:
            names.append(name)
            arrays.append(values)
            labels.append(f"{name} [{units[name]}]" if units.get(name) else name)
    partial = partial_path(target)
    with open(partial, "w", newline="") as handle:
        for line in comments:
            handle.write(f"# {line}\n")
        writer = csv.writer(handle)
        writer.writerow(labels)
        for row in zip(*arrays, strict=True):
            writer.writerow([repr(float(v)) for v in row])
    os.replace(partial, target)
    return target
