"""Frequency sweeps: steady-state response over a list of forcing frequencies.

Each frequency's periodic orbit starts from the previous frequency's (continuation), so the
sweep direction decides which branch is followed where several coexist; "both" sweeps up and
down and keeps both, which exposes jumps. With jobs > 1 the frequency list is split into
contiguous blocks run in parallel processes, each continued from its own start.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from .. import __version__
from .._records import unit as _unit
from .._validate import array_1d, finite
from ..errors import ParameterError
from ..models import Harmonic
from .steady_state import steady_state

DIRECTIONS = ("up", "down", "both")


@dataclass(frozen=True)
class FrequencySweep:
    """Steady-state response per forcing frequency, in ascending omega order."""

    omega: np.ndarray = _unit("rad/s")
    amplitude: np.ndarray = _unit("m", "max |x| of the response dof over the orbit")
    receptance: np.ndarray = _unit("m/N", "complex first-harmonic X1 / F0")
    phase: np.ndarray = _unit("rad", "angle of the receptance")
    friction_force_max: np.ndarray = _unit("N", "largest |friction force| (sum over contacts)")
    friction_force_rms: np.ndarray = _unit("N")
    normal_force_max: np.ndarray = _unit("N", "largest normal force over contacts")
    normal_force_rms: np.ndarray = _unit("N")
    energy_per_cycle: np.ndarray = _unit("J", "friction dissipation per forcing period")
    stick_fraction: np.ndarray = _unit("1", "mean over contacts")
    converged: np.ndarray = _unit("bool")
    order: np.ndarray = _unit("1", "orbit period in forcing periods")
    periods_integrated: np.ndarray = _unit("1")
    errors: tuple = _unit("", "error message per frequency ('' where it worked)")
    direction: str = _unit("", "'up' or 'down'")
    force_amplitude: float = _unit("N")
    parameters: dict = _unit("")
    version: str = _unit("")
    down: FrequencySweep | None = _unit("", "the down sweep when direction='both'")

    def plot(self, **kwargs):
        """Receptance magnitude against frequency (matplotlib Figure)."""
        from ..plotting import plot_sweep

        return plot_sweep(self, **kwargs)


_FIELDS = (
    "amplitude",
    "receptance",
    "friction_force_max",
    "friction_force_rms",
    "normal_force_max",
    "normal_force_rms",
    "energy_per_cycle",
    "stick_fraction",
    "converged",
    "order",
    "periods_integrated",
)


def _point(ss, dof) -> dict:
    orbit = ss.orbit
    friction = orbit.friction_force
    friction = friction if friction.ndim == 1 else friction.sum(axis=1)
    normal = orbit.normal_force
    normal = normal if normal.ndim == 1 else normal.max(axis=1)
    return {
        "amplitude": float(ss.amplitude[dof]),
        "receptance": complex(ss.receptance[dof]),
        "friction_force_max": float(np.max(np.abs(friction))) if friction.size else 0.0,
        "friction_force_rms": float(np.sqrt(np.mean(friction**2))) if friction.size else 0.0,
        "normal_force_max": float(np.max(normal)) if normal.size else 0.0,
        "normal_force_rms": float(np.sqrt(np.mean(normal**2))) if normal.size else 0.0,
        "energy_per_cycle": float(np.sum(ss.energy_per_cycle)) / ss.order,
        "stick_fraction": float(np.mean(ss.stick_fraction)) if ss.stick_fraction.size else 0.0,
        "converged": bool(ss.converged),
        "order": int(ss.order),
        "periods_integrated": int(ss.periods_integrated),
        "error": "",
    }


def _failed(message: str) -> dict:
    return {
        "amplitude": np.nan,
        "receptance": complex(np.nan, np.nan),
        "friction_force_max": np.nan,
        "friction_force_rms": np.nan,
        "normal_force_max": np.nan,
        "normal_force_rms": np.nan,
        "energy_per_cycle": np.nan,
        "stick_fraction": np.nan,
        "converged": False,
        "order": 0,
        "periods_integrated": 0,
        "error": message,
    }


def _continuation(plant, contact, law, omegas, force_amplitude, excitation_dof, dof, options):
    """Steady states along omegas in the given order, each started from the previous one."""
    out = []
    start = None
    for omega in omegas:
        try:
            ss = steady_state(
                plant,
                contact,
                law,
                Harmonic(force_amplitude, float(omega), dof=excitation_dof),
                start=start,
                warmup_periods=0 if start else 3,
                **options,
            )
            out.append(_point(ss, dof))
            start = ss.state if ss.converged else None
        except (ValueError, RuntimeError, ArithmeticError) as error:
            out.append(_failed(f"{type(error).__name__}: {error}"))
            start = None
    return out


def frequency_sweep(
    plant,
    contact,
    law,
    omegas,
    *,
    force_amplitude: float,
    direction: str = "up",
    jobs: int | None = None,
    excitation_dof: int = 0,
    dof: int = 0,
    progress: bool = True,
    **options,
) -> FrequencySweep:
    """Steady-state receptance of a friction-damped structure over forcing frequencies.

    Parameters
    ----------
    plant, contact, law
        As for :func:`fricdamp.simulate`.
    omegas : array of float
        Forcing frequencies, rad/s (> 0, distinct); returned in ascending order.
    force_amplitude : float
        Harmonic force amplitude, N, applied to ``excitation_dof``.
    direction : {"up", "down", "both"}
        Continuation direction; "both" also returns the down sweep as ``.down``.
    jobs : int or None
        Parallel processes (None = all cores, 1 = in this process). Blocks of neighbouring
        frequencies are continued independently.
    dof : int
        Degree of freedom whose response is reported.
    progress : bool
        Show a progress bar (tqdm) on stderr.
    **options
        Passed to :func:`fricdamp.steady_state` (steps_per_period, tolerance, ...).
    """
    omegas = np.sort(array_1d("omegas", omegas, strictly_positive=True))
    if omegas.size == 0 or np.any(np.diff(omegas) == 0.0):
        raise ParameterError("omegas must hold at least one frequency, without repeats")
    force_amplitude = finite("force_amplitude", force_amplitude)
    if direction not in DIRECTIONS:
        raise ParameterError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    unknown = set(options) - {
        "steps_per_period",
        "tolerance",
        "max_newton",
        "max_periods",
        "solver",
    }
    if unknown:
        raise ParameterError(f"unknown options for frequency_sweep: {sorted(unknown)}")
    if dof >= plant.n_dof or excitation_dof >= plant.n_dof:
        raise ParameterError(f"dof and excitation_dof must be < {plant.n_dof}")
    jobs = os.cpu_count() or 1 if jobs is None else int(jobs)
    if jobs < 1:
        raise ParameterError(f"jobs must be >= 1 or None, got {jobs!r}")
    branches = ["up", "down"] if direction == "both" else [direction]
    tasks = []
    for branch in branches:
        ordered = omegas if branch == "up" else omegas[::-1]
        blocks = max(1, min(jobs // len(branches) or 1, ordered.size))
        for block in np.array_split(ordered, blocks):
            if block.size:
                tasks.append((branch, block))
    args = (plant, contact, law)
    results: dict[str, dict[float, dict]] = {b: {} for b in branches}
    bar = _progress(omegas.size * len(branches), progress)
    if jobs == 1 or len(tasks) == 1:
        for branch, block in tasks:
            for omega, point in zip(
                block,
                _continuation(*args, block, force_amplitude, excitation_dof, dof, options),
                strict=True,
            ):
                results[branch][float(omega)] = point
            bar.update(block.size)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            futures = {
                pool.submit(
                    _continuation, *args, block, force_amplitude, excitation_dof, dof, options
                ): (branch, block)
                for branch, block in tasks
            }
            for future in _as_completed(futures):
                branch, block = futures[future]
                for omega, point in zip(block, future.result(), strict=True):
                    results[branch][float(omega)] = point
                bar.update(block.size)
    bar.close()
    parameters = {
        "plant": plant,
        "contact": contact,
        "law": law,
        "jobs": jobs,
        "excitation_dof": excitation_dof,
        "dof": dof,
        **options,
    }
    records = {}
    for branch in branches:
        points = [results[branch][float(w)] for w in omegas]
        values = {name: np.array([p[name] for p in points]) for name in _FIELDS}
        records[branch] = FrequencySweep(
            omega=omegas.copy(),
            phase=np.angle(values["receptance"]),
            errors=tuple(p["error"] for p in points),
            direction=branch,
            force_amplitude=force_amplitude,
            parameters=parameters,
            version=__version__,
            down=None,
            **values,
        )
    if direction == "both":
        up = records["up"]
        return FrequencySweep(**{**up.__dict__, "down": records["down"]})
    return records[branches[0]]


def _as_completed(futures):
    from concurrent.futures import as_completed

    return as_completed(futures)


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc="sweep", unit="freq", leave=False)
