"""A fixed-rate loop runner that records every sample like a real experiment's log."""

from __future__ import annotations

import csv
import math
import os
import time as wallclock
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import partial_path
from .._records import unit
from ..errors import ParameterError, SimulationError
from .interface import Rig

#: Columns of a loop log: name and unit, in file order.
LOG_COLUMNS = (
    ("time", "s"),
    ("encoder", "counts"),
    ("torque", "N m"),
    ("load_cell", "N"),
    ("command", "V"),
)


@dataclass(frozen=True)
class TimingStatistics:
    """Wall-clock timing of a loop.

    For a real (or ``realtime``) rig the achieved period and jitter are those of the loop;
    for a simulated rig run as fast as possible they measure the computation instead.
    """

    sample_period: float = unit("s", "requested period")
    achieved_period: float = unit("s", "mean wall-clock time between sample starts")
    jitter: float = unit("s", "standard deviation of that time")
    maximum_period: float = unit("s", "longest wall-clock time between sample starts")
    overruns: int = unit("", "samples whose computation (read to write) exceeded the period")
    compute_time: float = unit("s", "mean time from read to write")
    realtime: bool = unit("", "whether the rig paced the loop to the wall clock")


@dataclass(frozen=True)
class LoopLog:
    """Every sample of a loop: the log columns, the controller's internal signals and timing.

    ``columns`` maps each name of :data:`LOG_COLUMNS` (and each controller signal) to an array.
    """

    columns: dict[str, np.ndarray]
    units: dict[str, str]
    timing: TimingStatistics | None
    path: Path | None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns: {list(self.columns)}") from None


def run_loop(
    rig: Rig,
    controller,
    duration: float,
    *,
    log_path: str | os.PathLike | None = None,
) -> LoopLog:
    """Run ``controller`` on ``rig`` at the rig's sample period for ``duration`` seconds.

    Each sample: read the sensors, ``command, state = controller.step(reading, state)``,
    write the command, wait for the next sample. The controller's internal signals
    (``controller.signal_names`` / ``controller.signals(state)``) are recorded too.

    With ``log_path`` the samples are streamed to a CSV file (header ``name [unit]``) written
    as ``<path>.partial`` and renamed when the loop ends, so a complete file is never confused
    with an interrupted one.

    A command that is not a finite number is never written: the loop stops with a
    SimulationError. Whenever the loop stops on an error (the controller's, the rig's, that
    one, or Ctrl-C) it first writes the rig's ``safe_command`` (default 0 V: the piezo
    released) so the actuator is not left holding the last command, then re-raises. A loop
    that ends normally leaves the last command held (a next loop continues from it).
    """
    if not isinstance(rig, Rig):
        raise ParameterError(f"rig must implement read(), write(), wait(), got {rig!r}")
    period = float(rig.sample_period)
    if not duration > 0.0:
        raise ParameterError(f"duration must be > 0 s, got {duration!r}")
    count = int(round(duration / period))
    if count < 1:
        raise ParameterError(f"duration {duration!r} s is shorter than one sample ({period} s)")
    signal_names = tuple(getattr(controller, "signal_names", ()))
    signal_units = tuple(getattr(controller, "signal_units", ("",) * len(signal_names)))
    names = tuple(name for name, _ in LOG_COLUMNS) + signal_names
    units = dict(LOG_COLUMNS) | dict(zip(signal_names, signal_units, strict=True))
    rows = np.empty((count, len(names)))
    starts = np.empty(count)
    compute = np.empty(count)
    state = controller.initial_state()
    handle = writer = None
    partial = None
    if log_path is not None:
        path = Path(log_path)
        partial = partial_path(path)
        handle = open(partial, "w", newline="")
        writer = csv.writer(handle)
        writer.writerow([f"{name} [{units[name]}]" if units[name] else name for name in names])
    try:
        for index in range(count):
            starts[index] = wallclock.perf_counter()
            reading = rig.read()
            command, state = controller.step(reading, state)
            try:
                value = float(command)
            except (TypeError, ValueError):
                value = math.nan
            if not math.isfinite(value):
                raise SimulationError(
                    f"the controller returned the command {command!r} at sample {index} (t = "
                    f"{reading.time:.6g} s): not written; a command must be a finite number (V)"
                )
            rig.write(command)
            compute[index] = wallclock.perf_counter() - starts[index]
            signals = controller.signals(state) if signal_names else ()
            row = (reading.time, reading.encoder, reading.torque, reading.load_cell, command)
            rows[index] = row + tuple(signals)
            if writer is not None:
                writer.writerow(
                    [repr(float(v)) if i != 1 else int(v) for i, v in enumerate(rows[index])]
                )
            rig.wait()
    except BaseException:
        try:
            rig.write(float(getattr(rig, "safe_command", 0.0)))
        except Exception:  # the rig itself failed: the original error is the one to see
            pass
        raise
    finally:
        if handle is not None:
            handle.close()
    if partial is not None:
        os.replace(partial, path)
    gaps = np.diff(starts)
    realtime = bool(getattr(rig, "realtime", True))
    timing = TimingStatistics(
        sample_period=period,
        achieved_period=float(gaps.mean()) if gaps.size else period,
        jitter=float(gaps.std()) if gaps.size else 0.0,
        maximum_period=float(gaps.max()) if gaps.size else period,
        overruns=int(np.count_nonzero(compute > period)),
        compute_time=float(compute.mean()),
        realtime=realtime,
    )
    columns = {name: rows[:, i].copy() for i, name in enumerate(names)}
    columns["encoder"] = columns["encoder"].astype(np.int64)
    return LoopLog(columns, units, timing, None if log_path is None else Path(log_path))


def read_log(path: str | os.PathLike) -> LoopLog:
    """Read a log written by :func:`run_loop` (or by a real rig in the same format)."""
    path = Path(path)
    if not path.exists():
        partial = path.with_name(path.name + ".partial")
        hint = f" (an interrupted run left {partial.name})" if partial.exists() else ""
        raise FileNotFoundError(f"no loop log at {path}{hint}")
    with open(path, newline="") as handle:
        header = next(csv.reader(handle))
    names, units = [], {}
    for entry in header:
        name, _, rest = entry.partition(" [")
        names.append(name.strip())
        units[name.strip()] = rest.rstrip("]") if rest else ""
    missing = [name for name, _ in LOG_COLUMNS if name not in names]
    if missing:
        raise ParameterError(f"{path}: loop log lacks column(s) {missing}; header {header}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(names):
        raise ParameterError(f"{path}: rows have {data.shape[1]} values, header {len(names)}")
    columns = {name: data[:, i].copy() for i, name in enumerate(names)}
    columns["encoder"] = columns["encoder"].astype(np.int64)
    return LoopLog(columns, units, None, path)
