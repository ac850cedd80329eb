"""How far a periodic orbit draws the response back: perturb it and march.

A largest Floquet multiplier below 1 says that perturbations small enough die out. With the
peak-based laws of cases A-D the period map has kinks and discrete decisions (a peak
detected, a switch at a sample), and "small enough" can be very small: in the Coelho
study's case A at 0.55 omega_n an orbit with multiplier 0.6 keeps perturbations of 1e-6
to 1e-5 of its amplitude within its family but goes to another orbit, about twice as
large, after some of 1e-4; an experiment's noise would not keep it. ``basin_check``
measures this: it displaces the orbit's start in displacement or velocity by a ladder of
relative sizes, marches each perturbed start (``steady_state(..., solver="marching")``,
the sliders and the laws' memory left as on the orbit) and says what each reached (see
OUTCOMES).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import write_table
from .._records import unit as _unit
from .._validate import array_1d, positive
from ..errors import ParameterError, SimulationError
from .steady_state import SteadyState, _forcing, steady_state

#: the perturbed starts: every displacement up or down by size x max |x| of the orbit's
#: dof, or every velocity by size x omega x max |x|
DIRECTIONS = ("+x", "-x", "+v", "-v")
#: what marching from a perturbed start reached: the orbit itself (to `agreement`); a
#: periodic orbit of the same order within `nearby` x size of it (a neighbour in a family of
#: orbits: case A's homogeneity and a stuck damper's offsets make such families, whose
#: members perturbations move between); another periodic orbit; no periodic orbit (an
#: irregular response); or a run that failed (SimulationError)
OUTCOMES = ("returned", "nearby", "elsewhere", "irregular", "failed")


@dataclass(frozen=True)
class BasinCheck:
    """What marching from perturbed starts of a periodic orbit reached."""

    omega: float = _unit("rad/s", "the orbit's forcing frequency")
    sizes: np.ndarray = _unit("1", "perturbation sizes (ascending), relative to max |x|")
    directions: tuple = _unit("", "what each column perturbs (see DIRECTIONS)")
    outcome: np.ndarray = _unit("", "(sizes, directions): one of OUTCOMES")
    periods: np.ndarray = _unit("1", "(sizes, directions): periods marched")
    difference: np.ndarray = _unit(
        "1",
        "(sizes, directions): largest difference, relative to the orbit's, of the first "
        "harmonic and of max |x| of the response reached (inf where the run failed)",
    )
    parameters: dict = _unit("", "agreement, nearby, tolerance, max_periods, steps_per_period")
    version: str = _unit("", "fricdamp version")

    @property
    def returned(self) -> np.ndarray:
        """(sizes, directions): came back to the orbit itself."""
        return self.outcome == "returned"

    @property
    def stayed(self) -> np.ndarray:
        """(sizes, directions): came back to the orbit or to a neighbour in its family."""
        return (self.outcome == "returned") | (self.outcome == "nearby")

    @property
    def largest_returning_size(self) -> float:
        """The largest size at and below which every perturbation returned (0: not even
        the smallest did)."""
        return _reach(self.sizes, self.returned)

    @property
    def largest_staying_size(self) -> float:
        """The same for returned or nearby (the orbit's family held the response)."""
        return _reach(self.sizes, self.stayed)

    def plot(self, **kwargs):
        """The outcome per size and direction (matplotlib Figure)."""
        from ..plotting import plot_basin_check

        return plot_basin_check(self, **kwargs)

    def save(self, path: str | os.PathLike) -> Path:
        """Write a row per perturbation as CSV (``.csv`` added if missing); the path."""
        path = Path(path)
        if path.suffix != ".csv":
            path = path.with_name(path.name + ".csv")
        rows = [
            (size, direction, self.outcome[i, j], self.periods[i, j], self.difference[i, j])
            for i, size in enumerate(self.sizes)
            for j, direction in enumerate(self.directions)
        ]
        columns = ["size (1)", "direction", "outcome", "periods (1)", "difference (1)"]
        return write_table(path, columns, rows)


def _check_same_problem(plant, contact, law, excitation, orbit) -> None:
    """ParameterError unless (plant, contact, law) are the orbit's and the excitation its
    own but for the frequency (checked apart); perturbing an orbit of another problem
    reported outcomes that meant nothing."""
    solved = orbit.orbit.parameters
    contacts = (
        ()
        if contact is None
        else tuple(contact)
        if isinstance(contact, (list, tuple))
        else (contact,)
    )
    laws = tuple(law) if isinstance(law, (list, tuple)) else (law,) * len(contacts)
    given = {"plant": plant, "contacts": contacts, "laws": laws}
    for name, value in given.items():
        if not _same(value, solved[name]):
            raise ParameterError(
                f"{name} {value!r} is not the orbit's ({solved[name]!r}): pass the problem "
                "the orbit was solved for"
            )
    items = excitation if isinstance(excitation, (list, tuple)) else (excitation,)
    own = solved["excitation"]
    own = own if isinstance(own, (list, tuple)) else (own,)
    if not _same(tuple(items), tuple(own), ignore=("omega",)):
        raise ParameterError(
            f"excitation {excitation!r} is not the orbit's ({solved['excitation']!r}): pass "
            "the orbit's own excitation"
        )


def _same(a, b, ignore=()) -> bool:
    """Equal models: dataclasses field by field (but the fields named in ``ignore``),
    arrays element by element."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y, ignore) for x, y in zip(a, b, strict=True))
    if type(a) is not type(b):
        return False
    if dataclasses.is_dataclass(a):
        return all(
            _same(getattr(a, field.name), getattr(b, field.name), ignore)
            for field in dataclasses.fields(a)
            if field.name not in ignore
        )
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and bool(np.array_equal(a, b))
    if isinstance(a, (bool, int, float, complex, str, np.generic)) or a is None:
        return bool(a == b)
    return True  # another kind of object (a user law's own): its type has to do


def _reach(sizes: np.ndarray, good: np.ndarray) -> float:
    """The largest size below which every row of good is all True (0 if the first is not)."""
    failed = np.flatnonzero(~good.all(axis=1))
    reach = failed[0] if failed.size else sizes.size
    return float(sizes[reach - 1]) if reach else 0.0


def basin_check(
    plant,
    contact,
    law,
    excitation,
    orbit: SteadyState,
    *,
    sizes=(1e-4, 1e-3, 1e-2, 1e-1),
    agreement: float = 1e-6,
    nearby: float = 5.0,
    tolerance: float = 1e-10,
    max_periods: int = 2000,
) -> BasinCheck:
    """March perturbed starts of a periodic orbit and say which came back.

    Parameters
    ----------
    plant, contact, law, excitation
        The orbit's own, as given to ``steady_state``.
    orbit : SteadyState
        A converged steady state of them (any order); its steps per period are reused.
    sizes : sequence of float
        Relative perturbation sizes (> 0): each displaces every dof's displacement by
        +-size x max |x| of that dof, or its velocity by +-size x omega x max |x|.
    agreement : float
        Largest relative difference (first harmonic, max |x|) of a response that counts as
        the orbit itself ("returned").
    nearby : float
        A periodic orbit of the same order within nearby x size (relative) is a neighbour
        in the orbit's family ("nearby"); farther, "elsewhere". Case A's orbits move by
        1-3 times the perturbation's size (its law is homogeneous: a family).
    tolerance, max_periods
        As ``steady_state``'s marching: convergence and the periods allowed per start.
    """
    if not isinstance(orbit, SteadyState):
        raise ParameterError(f"orbit must be a SteadyState, got {type(orbit).__name__}")
    if not orbit.converged:
        raise ParameterError(
            "orbit must be a converged steady state (a periodic orbit); this one ended without one"
        )
    _check_same_problem(plant, contact, law, excitation, orbit)
    omega = _forcing(excitation)[0]
    if not np.isclose(omega, orbit.omega, rtol=1e-12, atol=0.0):
        raise ParameterError(
            f"excitation is at {omega:g} rad/s but the orbit at {orbit.omega:g} rad/s: pass "
            "the orbit's own excitation"
        )
    sizes = np.unique(array_1d("sizes", sizes, strictly_positive=True))  # sorted
    agreement = positive("agreement", agreement)
    nearby = positive("nearby", nearby)
    steps_per_period = (orbit.orbit.time.size - 1) // orbit.orbit_periods
    x, v, slider, memory = (np.asarray(a, dtype=float) for a in orbit.state["state"])
    amplitude = np.asarray(orbit.amplitude, dtype=float)
    first = np.asarray(orbit.first_harmonic)
    first_scale = float(np.max(np.abs(first)))
    amplitude_scale = float(np.max(amplitude))
    outcome = np.full((sizes.size, len(DIRECTIONS)), "failed", dtype=object)
    periods = np.zeros((sizes.size, len(DIRECTIONS)), dtype=np.int64)
    difference = np.full((sizes.size, len(DIRECTIONS)), np.inf)
    for i, size in enumerate(sizes):
        for j, direction in enumerate(DIRECTIONS):
            sign = 1.0 if direction[0] == "+" else -1.0
            start_x, start_v = x.copy(), v.copy()
            if direction[1] == "x":
                start_x += sign * size * amplitude
            else:
                start_v += sign * size * omega * amplitude
            try:
                reached = steady_state(
                    plant,
                    contact,
                    law,
                    excitation,
                    steps_per_period=steps_per_period,
                    tolerance=tolerance,
                    max_periods=max_periods,
                    warmup_periods=0,
                    window_periods=0,
                    start={"state": (start_x, start_v, slider.copy(), memory.copy())},
                    solver="marching",
                )
            except SimulationError:
                continue
            periods[i, j] = reached.periods_integrated
            gap = max(
                float(np.max(np.abs(reached.first_harmonic - first))) / first_scale,
                float(np.max(np.abs(reached.amplitude - amplitude))) / amplitude_scale,
            )
            difference[i, j] = gap
            if not reached.converged:
                outcome[i, j] = "irregular"
            elif reached.order == orbit.order and gap <= agreement:
                outcome[i, j] = "returned"
            elif reached.order == orbit.order and gap <= nearby * size:
                outcome[i, j] = "nearby"
            else:
                outcome[i, j] = "elsewhere"
    return BasinCheck(
        omega=float(orbit.omega),
        sizes=sizes,
        directions=DIRECTIONS,
        outcome=outcome.astype(str),
        periods=periods,
        difference=difference,
        parameters={
            "agreement": agreement,
            "nearby": nearby,
            "tolerance": float(tolerance),
            "max_periods": int(max_periods),
            "steps_per_period": int(steps_per_period),
        },
        version=__version__,
    )
