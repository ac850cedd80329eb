"""Performance metrics of a control law: peak reduction, force level, wear, actuator effort.

The measures of Coelho et al. (2014) section 5 for comparing laws: how far a law lowers the
resonance peak against a reference damper (the passive one with N = 0, the stuck one), and,
at one steady state, the friction force it needs, the wear it causes (friction work and
sliding distance per cycle) and what it asks of the actuator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._records import unit as _unit
from ..errors import ParameterError


@dataclass(frozen=True)
class CycleMetrics:
    """Force level, wear and actuator effort of a steady state, per forcing period.

    Forces are summed over contacts for the friction force (the force on the structure)
    and taken as the largest over contacts for the normal force, as in a frequency sweep;
    work, sliding distance and actuator travel are summed over contacts.
    """

    friction_force_max: float = _unit("N", "largest |friction force| over the record")
    friction_force_rms: float = _unit("N", "RMS friction force over the record")
    friction_work: float = _unit("J", "friction dissipation per forcing period (wear)")
    sliding_distance: float = _unit("m", "slip distance per forcing period (wear)")
    normal_force_max: float = _unit("N", "largest normal force over the record")
    normal_force_rms: float = _unit("N", "RMS normal force over the record")
    actuator_travel: float = _unit(
        "N", "total variation of the normal force per forcing period (actuator effort)"
    )
    converged: bool = _unit(
        "", "the steady state is a periodic orbit (else a window of an irregular response)"
    )
    orbit_periods: int = _unit("1", "forcing periods the record spans")


def cycle_metrics(steady) -> CycleMetrics:
    """Force level, wear and actuator effort of a :class:`SteadyState` (its orbit, or the
    window of an irregular response), per forcing period."""
    orbit = getattr(steady, "orbit", None)
    periods = getattr(steady, "orbit_periods", None)
    if orbit is None or periods is None:
        raise ParameterError(f"cycle_metrics needs a SteadyState, got {type(steady).__name__}")
    friction = orbit.friction_force
    friction = friction if friction.ndim == 1 else friction.sum(axis=1)
    normal = orbit.normal_force
    normal_each = normal if normal.ndim == 2 else normal[:, None]
    # no contact at all (a bare structure): no normal force
    normal = normal_each.max(axis=1) if normal_each.shape[1] else np.zeros(len(normal_each))
    # the record's samples are uniform and its last one starts the next period: RMS over
    # the others (a periodic signal's mean square over whole periods)
    return CycleMetrics(
        friction_force_max=float(np.max(np.abs(friction))) if friction.size else 0.0,
        friction_force_rms=float(np.sqrt(np.mean(friction[:-1] ** 2))) if friction.size else 0.0,
        friction_work=float(np.sum(steady.energy_per_cycle)),
        sliding_distance=float(np.sum(orbit.statistics.sliding_distance)) / periods,
        normal_force_max=float(np.max(normal)) if normal.size else 0.0,
        normal_force_rms=float(np.sqrt(np.mean(normal[:-1] ** 2))) if normal.size else 0.0,
        actuator_travel=float(np.sum(np.abs(np.diff(normal_each, axis=0)))) / periods,
        converged=bool(steady.converged),
        orbit_periods=int(periods),
    )


def peak_reduction(sweep, reference, *, converged_only: bool = False) -> float:
    """How far ``sweep``'s resonance peak lies below ``reference``'s, in dB:
    20 log10(max |H_reference| / max |H_sweep|) over the same frequencies, H the
    receptance of force sweeps or the transmissibility of base-motion sweeps.

    Both are :class:`FrequencySweep` results of the same excitation at identical
    frequencies (the branch each
    holds: for direction="both" the up branch; pass ``.down`` for the other).
    Frequencies where a point failed (NaN) are left out; with ``converged_only`` so are
    the points without a periodic orbit (by default those count with the values of their
    window, see ``steady_state(window_periods=...)``).
    """
    for name, item in (("sweep", sweep), ("reference", reference)):
        if not hasattr(item, "frequency_response") or not hasattr(item, "omega"):
            raise ParameterError(f"{name} must be a FrequencySweep, got {type(item).__name__}")
    if sweep.excitation != reference.excitation:
        raise ParameterError(
            f"peak_reduction compares sweeps of one excitation; sweep is a {sweep.excitation} "
            f"sweep ({sweep.frequency_response_name}), reference a {reference.excitation} "
            f"sweep ({reference.frequency_response_name})"
        )
    if sweep.omega.shape != reference.omega.shape or not np.array_equal(
        sweep.omega, reference.omega
    ):
        raise ParameterError("peak_reduction needs two sweeps over the same frequencies")
    peaks = []
    for name, item in (("sweep", sweep), ("reference", reference)):
        magnitude = np.abs(item.frequency_response)
        usable = np.isfinite(magnitude) & (item.converged if converged_only else True)
        if not usable.any() or not np.max(magnitude[usable]) > 0.0:
            raise ParameterError(f"{name} has no usable point (all failed or not converged)")
        peaks.append(float(np.max(magnitude[usable])))
    return 20.0 * math.log10(peaks[1] / peaks[0])
