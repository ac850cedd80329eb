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

from .._records import unit
from .._validate import array_1d, increasing
from ..errors import ParameterError

#: how far a record's sample spacing may wander (relative) and still count as uniform
UNIFORM_SPACING = 1e-6


@dataclass(frozen=True)
class TimeHistoryComparison:
    """A measured time history against a simulated one, on the measured samples.

    ``quantity`` and ``unit`` name what is compared (displacement in m, an angle in rad).
    """

    label: str
    quantity: str
    unit: str
    time: np.ndarray = unit("s", "measured sample times inside the simulated span")
    measured: np.ndarray = unit("", "measured values (in ``unit``)")
    simulated: np.ndarray = unit("", "simulated values, interpolated onto the measured times")
    rms_error: float = unit("", "RMS of simulated - measured (in ``unit``)")
    normalised_rms_error: float = unit("", "rms_error over the RMS of the measured values")
    peak_error: float = unit("", "max |simulated| / max |measured| - 1")
    correlation: float = unit("", "Pearson correlation of simulated and measured")
    max_error: float = unit("", "largest |simulated - measured| (in ``unit``)")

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
) -> TimeHistoryComparison:
    """Compare a measured time history with a simulated one (times in s, values in ``unit``).

    The simulated record is interpolated linearly onto the measured times inside its span
    (an exact simulation saved on the measured grid is used as it is); measured samples
    outside it are left out. Refused: records of different lengths than their times,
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
    if inside.sum() < 2:
        raise ParameterError(
            f"only {int(inside.sum())} measured samples lie inside the simulated span "
            f"{sim_time[0]:g}-{sim_time[-1]:g} s; need 2"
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


def schedule_from(time, normal_force, *, scale: float = 1.0):
    """A :class:`fricdamp.laws.Schedule` replaying a uniformly sampled normal-force record
    (time in s from 0, force in N): ``normal_force[k]`` held from ``time[k]``, the last value
    held after the record. Negative readings (a load cell's noise about zero) are refused:
    clip them yourself if they are noise."""
    from ..laws import Schedule

    spacing = uniform_spacing("time", time)
    start = float(np.asarray(time, dtype=float).reshape(-1)[0])
    if abs(start) > UNIFORM_SPACING * spacing:
        raise ParameterError(
            f"a normal-force record replayed as a schedule starts at t = 0 (the simulation's "
            f"start), this one at {start:g} s; subtract its first time"
        )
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
