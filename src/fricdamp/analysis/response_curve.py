"""Forced response curves traced through their folds: arclength continuation of the
harmonic balance, each point's stability from the exact integrator.

A sweep at fixed frequencies (``harmonic_balance``, ``frequency_sweep``) follows one branch
and jumps where that branch turns back (a fold), so between two folds it sees one of the
coexisting stable orbits and never the unstable one that separates them. Here the
frequency is an unknown too: pseudo-arclength continuation (Keller 1977) of the harmonic
balance residual R(a, omega) = 0, with the bordering equation t . (y - y_predicted) = 0
in scaled unknowns y = (a / a_scale, omega / omega_start) (a_scale the start's largest
coefficient, reset to the current point's wherever that has grown or shrunk by a factor of
4, so a resonance far above the start is climbed in as many steps as any other stretch;
t the unit tangent, from the
null vector of [dR/da, dR/domega], oriented along the previous one). Folds are where the
frequency turns back from point to point, each located at the extremum of the parabola
through the three points around it (over the arclength). Where the stick-slip pattern of
a damper's loop changes (a slip phase appears or vanishes; the loops are integrated
exactly, see harmonic_balance), the balance's Jacobian jumps: the curve has a corner there
(at a damper's onset of slip, the stuck branch ends at an angle). A turn of the tangent
that does not shrink over three halvings of the step is such a corner: it is turned in
one step, and the way on is oriented along the chord (away from the corner), not by the
old tangent, which beyond a corner says nothing of it; a corner whose way on would carry
the frequency back is not turned (a fold of these curves is a smooth turn). A corner
sharper than a right angle stops every corrector along the old tangent (the hyperplane
ahead never meets the way on): where no step converges, the path goes on along the
tangent beyond the kink if that carries the frequency on towards the end of the range
(steps of 1, 4, ... 4^6 times the smallest along it, the corrector at the predicted
frequency, kept where it lands within half the step of the prediction, further from the
path; forward only: a fold at a corner is not followed). Where even that fails, the
balance is solved at fixed frequencies 1e-5, 1e-4 and 1e-3 further on and the path goes
on from the first that converges near the point (``parameters["hops"]`` counts these; a
damper that stops slipping on a two-mass chain, where no step converges).

Stability is not a harmonic-balance result: each point is polished into the exact orbit
at its frequency (``steady_state`` by shooting, started from the balance's orbit with its
sliders where the AFT has them; where Newton does not converge from there, marched from
it and shot from the orbit reached) and the largest Floquet multiplier of that orbit, from
both one-sided finite-difference monodromies (the period map of a stick-slip orbit is
only piecewise smooth), decides it. A stuck slider's position (a family of orbits,
multiplier 1) is left out, as steady_state does.

Passive Jenkins dampers (constant normal forces), as ``harmonic_balance``.

Reference: H. B. Keller, in Applications of Bifurcation Theory, Academic Press (1977)
359-384; for harmonic balance with continuation in friction damping, M. Krack and J.
Gross, Harmonic Balance for Nonlinear Vibration Problems, Springer (2019), ch. 4.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import write_table
from .._records import unit as _unit
from .._validate import positive
from ..errors import ParameterError, SimulationError
from ..models import BaseMotion, Harmonic
from .harmonic_balance import HarmonicBalance, _basis, _problem

#: Newton iterations of one corrector before the step is halved
MAX_CORRECTIONS = 12
#: largest angle between successive tangents (rad) before the step is halved (a larger
#: turn may have jumped to another branch; it also keeps a plotted curve smooth)
MAX_TURN = 0.15
#: halvings in a row with a turn that does not shrink before a corner is turned
CORNER_HALVINGS = 3
#: the smallest step, relative to the first, before the continuation gives up
MIN_STEP_FACTOR = 1e-5
#: past a corner sharper than a right angle (_sharp_corner), steps of 4^k times the
#: smallest, k = 0 .. SHARP_TRIES, are tried along the way on
SHARP_TRIES = 6
#: the amplitude scale of the unknowns follows the curve: it is reset to the current
#: point's largest coefficient when that has grown or shrunk by more than this factor
RESCALE = 4.0
#: where no step converges, the balance is solved at these relative frequency steps ahead
#: (_hop), a solution accepted where its scaled coefficients moved at most HOP_REACH times
#: the scaled frequency step (a slope under 89 degrees, as a corrector must land within
#: 60 steps of its prediction)
HOP_STEPS = (1e-5, 1e-4, 1e-3)
HOP_REACH = 60.0
#: a step's frequency change (scaled by the start frequency) below which its direction is
#: not checked against the tangents' (rounding on a vertical branch)
REVERSAL_FLOOR = 1e-9


@dataclass(frozen=True)
class ResponseCurve:
    """A forced response curve traced by arclength (rows in path order, folds included)."""

    balance: HarmonicBalance = _unit(
        "", "the harmonic-balance solution at every point, in path order (omega not monotone)"
    )
    arclength: np.ndarray = _unit(
        "1",
        "scaled arclength of each point from the first (frequency over the start's; "
        "coefficients over the amplitude scale of each step, which follows the curve)",
    )
    omega_slope: np.ndarray = _unit(
        "1",
        "the unit tangent's frequency component per point, in the scaled unknowns of its "
        "step (changes sign at a fold, and may at a corner of the stick-slip pattern)",
    )
    fold_omega: np.ndarray = _unit("rad/s", "the folds' frequencies (turning points)")
    fold_amplitude: np.ndarray = _unit("m", "max |x| of dof at each fold (interpolated)")
    fold_index: np.ndarray = _unit("", "the point after which each fold lies")
    floquet_multiplier: np.ndarray = _unit(
        "1", "largest |Floquet multiplier| of the exact orbit at each point (NaN: not solved)"
    )
    stable: np.ndarray = _unit(
        "", "the exact orbit is stable (multiplier <= 1 + 1e-6); False where not solved"
    )
    exact_amplitude: np.ndarray = _unit(
        "m", "max |x| of dof over the exact orbit at each point (NaN: not solved)"
    )
    exact_response: np.ndarray = _unit(
        "m/N or 1",
        "the exact orbit's receptance (force) or transmissibility (base motion) at each "
        "point (NaN: not solved)",
    )
    status: str = _unit("", "why the continuation ended")
    parameters: dict = _unit("", "what produced the result")
    version: str = _unit("", "fricdamp version")

    @property
    def omega(self) -> np.ndarray:
        """rad/s, in path order"""
        return self.balance.omega

    @property
    def amplitude(self) -> np.ndarray:
        """m, max |x| of dof by harmonic balance, in path order"""
        return self.balance.amplitude

    @property
    def stability_known(self) -> np.ndarray:
        """Points whose exact orbit was solved (their multiplier is finite)."""
        return np.isfinite(self.floquet_multiplier)

    def plot(self, *, title: str | None = None):
        """max |x| against frequency, stable parts solid, unstable dashed, folds marked
        (matplotlib Figure)."""
        from ..plotting import plot_response_curve

        return plot_response_curve(self, title=title)

    def save(self, path: str | Path) -> Path:
        """A CSV row per point in path order (units in the header; ``.csv`` added if
        missing), atomically; returns the path."""
        path = Path(path)
        if path.suffix != ".csv":
            path = path.with_name(path.name + ".csv")
        response = self.balance.frequency_response
        header = [
            "arclength (1)",
            "omega (rad/s)",
            "frequency (Hz)",
            "amplitude (m)",
            f"|{'receptance' if self.balance.excitation == 'force' else 'transmissibility'}| "
            f"({'m/N' if self.balance.excitation == 'force' else '1'})",
            "phase (rad)",
            "omega_slope (1)",
            "floquet_multiplier (1)",
            "stable (bool)",
            "exact_amplitude (m)",
            "converged (bool)",
        ]
        rows = zip(
            self.arclength,
            self.omega,
            self.omega / (2 * np.pi),
            self.amplitude,
            np.abs(response),
            self.balance.phase,
            self.omega_slope,
            self.floquet_multiplier,
            self.stable.astype(int),
            self.exact_amplitude,
            self.balance.converged.astype(int),
            strict=True,
        )
        return write_table(path, header, rows)


def response_curve(
    plant,
    contact,
    normal_force,
    omega_range,
    *,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    harmonics: int,
    samples: int | None = None,
    excitation_dof: int = 0,
    dof: int = 0,
    step: float | None = None,
    max_step: float | None = None,
    max_points: int = 2000,
    tolerance: float = 1e-10,
    stability: bool = True,
    steps_per_period: int = 200,
) -> ResponseCurve:
    """The forced response of a structure with passive Jenkins dampers traced by
    arclength continuation from ``omega_range[0]`` until it leaves the range, through
    folds, with each point's stability from the exact orbit.

    Parameters
    ----------
    plant, contact, normal_force, force_amplitude, base_amplitude, harmonics, samples,
    excitation_dof, dof
        As ``harmonic_balance`` (the truncation sets the accuracy; no default).
    omega_range : (float, float)
        Start and end frequency, rad/s (> 0, different; the curve starts at the first and
        ends where it leaves the interval, at either bound).
    step : float, optional
        First arclength step in the scaled unknowns (frequency over the start frequency,
        coefficients over the amplitude scale: the start solution's largest, then the
        current point's wherever that has changed by a factor of 4); default 1/100 of the range's
        relative width. Steps grow (x1.5, up to ``max_step``, default 100 ``step``) after
        corrections of 3 iterations or fewer and are halved after failures or turns of
        the tangent above 0.15 rad.
    max_points : int
        Points at most (the continuation stops there and says so in ``status``).
    tolerance : float
        Largest residual relative to the forcing's force scale to accept a point.
    stability : bool
        Solve the exact orbit at every point for its Floquet multiplier (``steady_state``
        by shooting from the balance's orbit, ``steps_per_period`` steps a period, both
        one-sided monodromies; where Newton does not converge, marching from the
        balance's orbit and shooting from where marching ends): 8-10 ms a point in
        examples/response_curves.py, the balance included. False leaves them NaN.
    """
    lower, upper = _range(omega_range)
    start_omega, end_omega = float(omega_range[0]), float(omega_range[1])
    problem = _problem(
        plant,
        contact,
        normal_force,
        force_amplitude=force_amplitude,
        base_amplitude=base_amplitude,
        harmonics=harmonics,
        samples=samples,
        excitation_dof=excitation_dof,
        dof=dof,
        omegas=np.array([lower, upper]),
    )
    tolerance = positive("tolerance", tolerance)
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)):
        raise ParameterError(f"max_points must be an integer >= 2, got {max_points!r}")
    if max_points < 2:
        raise ParameterError(f"max_points must be an integer >= 2, got {max_points!r}")
    if isinstance(steps_per_period, bool) or not isinstance(steps_per_period, (int, np.integer)):
        raise ParameterError(f"steps_per_period must be an integer >= 8, got {steps_per_period!r}")
    if steps_per_period < 8:
        raise ParameterError(f"steps_per_period must be an integer >= 8, got {steps_per_period!r}")
    if not isinstance(stability, (bool, np.bool_)):
        raise ParameterError(f"stability must be True or False, got {stability!r}")
    width = (upper - lower) / start_omega
    step = positive("step", 0.01 * width if step is None else step)
    max_step = positive("max_step", 100 * step if max_step is None else max_step)
    if max_step < step:
        raise ParameterError(f"max_step must be >= step ({step:g}), got {max_step:g}")

    # the first point: the natural-parameter solution at the start frequency
    first, evaluations = problem.solve(start_omega, problem.linear_start(start_omega), tolerance)
    residual = problem.worst(first, start_omega)
    if not residual <= tolerance:
        raise SimulationError(
            f"the harmonic balance did not converge at the start frequency {start_omega:g} "
            f"rad/s (residual {residual:.3g} of the force scale, tolerance {tolerance:g}); "
            "start elsewhere, loosen the tolerance or raise harmonics / samples"
        )
    # scaled unknowns y = (a / a_scale, omega / omega_scale); a_scale follows the curve
    # (RESCALE)
    a_scale = max(float(np.max(np.abs(first))), 1e-300)
    omega_scale = start_omega
    size = first.size

    def unknowns(x, omega):
        return np.append(x / a_scale, omega / omega_scale)

    def jacobian(y):
        """[dR/da, dR/domega] in the scaled unknowns, over the force scale."""
        x, omega = y[:size] * a_scale, y[size] * omega_scale
        value, matrix = problem.residual(x, omega)
        derivative = problem.omega_derivative(x, omega)
        full = np.column_stack((matrix * a_scale, derivative * omega_scale)) / problem.scale
        return value / problem.scale, full

    def tangent(full, previous):
        """The unit null vector of full (size x size + 1) oriented along previous."""
        bordered = np.vstack((full, previous))
        right = np.zeros(size + 1)
        right[-1] = 1.0
        vector = np.linalg.solve(bordered, right)
        return vector / np.linalg.norm(vector)

    direction = 1.0 if end_omega > start_omega else -1.0
    y = unknowns(first, start_omega)
    _, full = jacobian(y)
    seed = np.zeros(size + 1)
    seed[-1] = direction
    t = tangent(full, seed)

    def unscaled(y):
        return np.append(y[:size] * a_scale, y[size] * omega_scale)

    # (coefficients and frequency, unscaled; the tangent's frequency component; iterations)
    points = [(unscaled(y), t[size], evaluations)]
    arclength = [0.0]
    h = step
    status = f"reached max_points = {max_points}"
    corners = 0
    hops = 0  # fixed-frequency solves past a point no step got beyond (_hop)
    # the turn and length of the last rejected step, and how many rejections in a row had
    # a turn that did not shrink with the step (kept across the shorter steps accepted on
    # the way to a corner: those land before it, and the next longer step meets it again)
    rejected_turn, rejected_step = None, np.inf
    steady_turns = 0
    while len(points) < max_points:
        predicted = y + h * t
        corrected = _correct(jacobian, predicted, t, tolerance)
        if corrected is not None and np.linalg.norm(corrected[0] - predicted) > 60 * h:
            # corrected further than even a corner of 89 degrees needs (tan 89 = 57):
            # another branch, maybe
            corrected = None
        accepted = False
        if corrected is not None:
            y_new, iterations = corrected
            _, full = jacobian(y_new)
            t_new = tangent(full, t)
            turn = np.arccos(np.clip(t_new @ t, -1.0, 1.0))
            # a step goes the way its tangents say: where both ends' tangents carry the
            # frequency one way and the step moved it the other, the corrector landed on
            # another part of the curve (past a sharp resonance, below the peak: 110.7 -> 96
            # rad/s on a two-mass chain, with both tangents rising and a small turn; 360 ->
            # 349 rad/s as a "corner")
            # (backwards: further than the old tangent would have carried it on; at a fold
            # the new tangent turns with the step, and a corner has no new tangent to ask)
            chord_omega = y_new[size] - y[size]
            backwards = chord_omega * t[size] < 0 and abs(chord_omega) > max(
                h * abs(t[size]), REVERSAL_FLOOR
            )
            reverses = (
                chord_omega * t[size] < 0
                and chord_omega * t_new[size] < 0
                and abs(chord_omega) > REVERSAL_FLOOR
            )
            # a step whose tangents carry the frequency opposite ways (a fold between its
            # ends) moves it less than the old tangent would: moving it further, it crossed
            # a sharp peak to the far flank, whose tangent, nearly parallel to the near
            # one's in scaled units, went on back up the peak (the 0.2 %-damped rig at N =
            # 4 N, H = 7: 1.001 -> 1.047 omega_n, then back down to 1.029, a fold marked
            # that exact sweeps up and down do not have)
            # (not a smooth step; a corner may still turn the frequency's way)
            overshoots = t_new[size] * t[size] < 0 and abs(chord_omega) > max(
                h * abs(t[size]), REVERSAL_FLOOR
            )
            # a smooth step lands near its prediction (a far correction with a small turn
            # would have crossed to a parallel branch)
            accepted = (
                turn <= MAX_TURN
                and np.linalg.norm(y_new - predicted) <= h
                and not reverses
                and not overshoots
            )
            if not accepted and (turn <= MAX_TURN or reverses or backwards):
                # far with a small turn, or backwards: no evidence of a corner
                rejected_turn, rejected_step, steady_turns = None, np.inf, 0
            elif not accepted:
                steady = rejected_turn is not None and turn > 0.7 * rejected_turn
                steady_turns = steady_turns + 1 if steady else 0
                rejected_turn, rejected_step = turn, h
            elif h > rejected_step:
                # past the place of the last rejection on a longer step: forget it
                rejected_turn, rejected_step, steady_turns = None, np.inf, 0
            # beyond a corner the old tangent says nothing of the way on: away from the
            # corner, along the chord
            onward = t_new if t_new @ (y_new - y) >= 0 else -t_new
            if (
                not accepted
                and steady_turns >= CORNER_HALVINGS
                and not backwards
                and onward[size] * t[size] > 0
            ):
                # the turn did not shrink as the step was halved, as a smooth curve's
                # would: a corner (a damper's onset of slip ends the stuck, linear branch
                # at an angle), turned in one step, the frequency going on the way it went
                # (a corner that turned it back, at a kink of the sampled AFT's stick
                # pattern, sent a two-mass chain's path back down its own curve to the
                # start; a fold of these curves is a smooth turn, not a corner)
                accepted = True
                corners += 1
                rejected_turn, rejected_step, steady_turns = None, np.inf, 0
                t_new = onward
        if not accepted:
            h *= 0.5
            if h < MIN_STEP_FACTOR * step and len(points) > 1 and t[size] * direction > 0:
                # a corner sharper than a right angle: the hyperplane across the old tangent
                # ahead of the point never meets the way on, so no corrector along it
                # converges at any step (on a two-mass chain the corrector cycled between
                # the kink's two sides, the tangent beyond it 99 degrees from the old one).
                # Go on along the tangent beyond the kink, forward in frequency (towards the
                # end of the range: past a fold, running back, a path once ran on to its
                # start)
                before = points[-2][0]  # the point before y, unscaled
                sharp = _sharp_corner(
                    jacobian, tangent, y, t, unknowns(before[:size], before[size]), 2 * h, tolerance
                )
                if sharp is not None:
                    y_new, t_new, iterations = sharp
                    corners += 1
                    rejected_turn, rejected_step, steady_turns = None, np.inf, 0
                    h = 2 * h
                    accepted = True
        if not accepted and h < MIN_STEP_FACTOR * step:
            hop = _hop(
                problem, jacobian, tangent, y, size, a_scale, omega_scale, direction, tolerance
            )
            if hop is not None:
                y_new, t_new, iterations = hop
                hops += 1
                rejected_turn, rejected_step, steady_turns = None, np.inf, 0
                h = step
                accepted = True
        if not accepted:
            if h < MIN_STEP_FACTOR * step:
                omega_here = y[size] * omega_scale
                status = (
                    f"stopped at {omega_here:g} rad/s: no step down to {h:.1e} converged "
                    "(a kink of the stick-slip pattern, or a branch point)"
                )
                break
            continue
        omega_new = y_new[size] * omega_scale
        if not lower <= omega_new <= upper:
            # left the range: the last point on the bound, at fixed frequency
            bound = upper if omega_new > upper else lower
            x_bound = _on_bound(problem, y, y_new, size, a_scale, omega_scale, bound, tolerance)
            if x_bound is not None:
                y_bound = unknowns(x_bound, bound)
                _, full = jacobian(y_bound)
                points.append((unscaled(y_bound), tangent(full, t)[size], 0))
                arclength.append(arclength[-1] + float(np.linalg.norm(y_bound - y)))
            status = f"left the range at {bound:g} rad/s"
            break
        arclength.append(arclength[-1] + float(np.linalg.norm(y_new - y)))
        y, t = y_new, t_new
        points.append((unscaled(y), t[size], iterations))
        h = min(1.5 * h, max_step) if iterations <= 3 else (0.7 * h if iterations > 6 else h)
        largest = float(np.max(np.abs(y[:size])))
        if largest > RESCALE or 0.0 < largest < 1.0 / RESCALE:
            # a resonance far above the start's amplitude (or a tail far below it): in
            # units of the start's amplitude its climb would take thousands of steps and
            # the corrector's 1e-6 would be far below rounding of its coefficients
            # (zeta 1e-4: 3000 points did not reach the peak's far side); in units of the
            # current amplitude the curve is traced as the start was
            y[:size] /= largest
            t[:size] /= largest
            t /= np.linalg.norm(t)
            a_scale *= largest
            rejected_turn, rejected_step, steady_turns = None, np.inf, 0

    ys = np.array([p[0] for p in points])
    slopes = np.array([p[1] for p in points])
    omegas = ys[:, size]
    coefficients = ys[:, :size]
    balance = problem.record(
        omegas, [(x, p[2]) for x, p in zip(coefficients, points, strict=True)], tolerance
    )
    fold_index, fold_omega, fold_amplitude = _folds(np.array(arclength), omegas, balance.amplitude)
    multipliers = np.full(omegas.size, np.nan)
    exact = np.full(omegas.size, np.nan)
    exact_response = np.full(omegas.size, complex(np.nan, np.nan))
    if stability:
        for index, (omega, x) in enumerate(zip(omegas, coefficients, strict=True)):
            multipliers[index], exact[index], exact_response[index] = _exact_orbit(
                problem, x, omega, steps_per_period, tolerance
            )
    return ResponseCurve(
        balance=balance,
        arclength=np.array(arclength),
        omega_slope=slopes,
        fold_omega=fold_omega,
        fold_amplitude=fold_amplitude,
        fold_index=fold_index,
        floquet_multiplier=multipliers,
        stable=np.isfinite(multipliers) & (multipliers <= 1.0 + 1e-6),
        exact_amplitude=exact,
        exact_response=exact_response,
        status=status,
        parameters={
            **balance.parameters,
            "omega_range": (start_omega, end_omega),
            "step": step,
            "max_step": max_step,
            "max_points": int(max_points),
            "stability": bool(stability),
            "steps_per_period": int(steps_per_period),
            "corners": corners,
            "hops": hops,
        },
        version=__version__,
    )


def _range(omega_range) -> tuple[float, float]:
    """(lower, upper) of a (start, end) pair of distinct positive frequencies (rad/s)."""
    try:
        pair = [float(value) for value in omega_range]
    except (TypeError, ValueError) as error:
        raise ParameterError(
            f"omega_range must be (start, end) in rad/s, got {omega_range!r}"
        ) from error
    if len(pair) != 2 or not all(np.isfinite(pair)) or min(pair) <= 0 or pair[0] == pair[1]:
        raise ParameterError(
            f"omega_range must be two different finite frequencies > 0 (rad/s), got {omega_range!r}"
        )
    return min(pair), max(pair)


def _correct(jacobian, predicted, t, tolerance):
    """Newton on [R(y); t . (y - predicted)] = 0 from predicted: (y, iterations) or None."""
    y = predicted.copy()
    for iteration in range(1, MAX_CORRECTIONS + 1):
        value, full = jacobian(y)
        bordered = np.vstack((full, t))
        right = np.append(value, t @ (y - predicted))
        try:
            change = np.linalg.solve(bordered, right)
        except np.linalg.LinAlgError:
            return None
        y = y - change
        if not np.all(np.isfinite(y)):
            return None
        value, _ = jacobian(y)
        if np.max(np.abs(value)) <= tolerance and np.max(np.abs(change)) <= 1e-6:
            return y, iteration
    return None


def _sharp_corner(jacobian, tangent, y, t, previous, h, tolerance):
    """A step past a corner the corrector along t cannot turn: along the unit tangent t2 of
    the residual beyond it (at y + h t), oriented to carry the frequency on the way t does;
    (y_new, its tangent, iterations) for the first step of h, 4 h, ... 4^SHARP_TRIES h
    whose corrector at the predicted frequency converges within half the step of the
    prediction, with a tangent there within 60 degrees of t2 and further from the point
    before y (previous, in y's scaled unknowns) than y is; else None. Only forward in
    frequency: turned the other way (a fold at the corner), a two-mass chain's path ran back
    to its start frequency, which no forced response curve of these dampers was seen to do.
    """
    size = y.size - 1
    _, full = jacobian(y + h * t)
    direction = tangent(full, t)
    if direction[size] * t[size] <= 0:
        direction = -direction
    if direction[size] * t[size] <= 0:
        return None
    # at the predicted frequency (the way on carries it forward, so the curve is a graph
    # over it there); a hyperplane across the way on also cuts the way in a few steps
    # back, where the corrector landed (a two-mass chain, a turn of 98 degrees), and so
    # may the frequency's plane near the corner (landing on the way in, tangent reversed):
    # the step grows until the corrector meets the prediction
    frequency = np.zeros(size + 1)
    frequency[size] = 1.0
    for tries in range(SHARP_TRIES + 1):
        length = h * 4.0**tries
        predicted = y + length * direction
        corrected = _correct(jacobian, predicted, frequency, tolerance)
        if corrected is None or np.linalg.norm(corrected[0] - predicted) > 0.5 * length:
            continue
        y_new = corrected[0]
        if np.linalg.norm(y_new - previous) <= np.linalg.norm(y - previous):
            continue
        _, full = jacobian(y_new)
        t_new = tangent(full, direction)
        # on beyond the corner: the frequency carried on by the step and by the tangent
        # there, the tangent the way on's
        if (y_new[size] - y[size]) * t[size] <= 0 or t_new[size] * t[size] <= 0:
            continue
        if t_new @ direction < 0.5:
            continue
        return y_new, t_new, corrected[1]
    return None


def _hop(problem, jacobian, tangent, y, size, a_scale, omega_scale, direction, tolerance):
    """Past a point no arclength step gets beyond: the balance solved at fixed frequencies
    HOP_STEPS ahead (relative, towards the end of the range; nearest first) from the
    point's coefficients; (y_new, its tangent carrying the frequency on, evaluations) for
    the first that converges and moved the scaled coefficients at most HOP_REACH times the
    scaled frequency step (a slope of under 89 degrees: the same branch, not the far side
    of a fold), else None. On a two-mass chain whose damper stops slipping at 131.1 rad/s
    no corrector converged past that point (with the sampled AFT of session 18 one of 288
    samples slipped there and the Jacobian was singular to 6e-7; with exact loops still no
    step converges), while a fixed-frequency solve 1e-5 further on lands on the stuck
    branch."""
    x = y[:size] * a_scale
    omega = y[size] * omega_scale
    for relative in HOP_STEPS:
        target = omega * (1.0 + direction * relative)
        solution, evaluations = problem.solve(target, x, tolerance)
        if not problem.worst(solution, target) <= tolerance:
            continue
        y_new = np.append(solution / a_scale, target / omega_scale)
        if np.max(np.abs(y_new[:size] - y[:size])) > HOP_REACH * abs(y_new[size] - y[size]):
            continue
        _, full = jacobian(y_new)
        seed = np.zeros(size + 1)
        seed[size] = direction
        return y_new, tangent(full, seed), evaluations
    return None


def _on_bound(problem, y, y_new, size, a_scale, omega_scale, bound, tolerance):
    """The solution at the bound frequency, started from the chord's point there."""
    fraction = (bound / omega_scale - y[size]) / (y_new[size] - y[size])
    guess = (y[:size] + fraction * (y_new[:size] - y[:size])) * a_scale
    x, _ = problem.solve(bound, guess, tolerance)
    return x if problem.worst(x, bound) <= tolerance else None


def _folds(arclength, omegas, amplitudes):
    """Where the frequency turns back along the curve (successive differences of omegas
    change sign): the point before each fold, the fold's frequency (in the unit of
    omegas: the extremum of the parabola through the three points around it, over the
    arclength) and its max |x| (amplitudes interpolated linearly to that arclength). The
    tangent's frequency component alone is not used: at a corner of the stick-slip
    pattern it can change sign while the frequency goes on."""
    steps = np.diff(omegas)
    turns = np.flatnonzero(np.sign(steps[:-1]) * np.sign(steps[1:]) < 0) + 1  # middle point
    index, fold_omega, fold_amplitude = [], [], []
    for k in turns:
        s3, w3 = arclength[k - 1 : k + 2], omegas[k - 1 : k + 2]
        a, b, c = np.polyfit(s3 - s3[1], w3, 2)
        at = -b / (2 * a) if a != 0 else 0.0
        at = float(np.clip(at, s3[0] - s3[1], s3[2] - s3[1]))
        fold_omega.append(c + b * at + a * at**2)
        before = k - 1 if at < 0 else k
        fraction = (s3[1] + at - arclength[before]) / (arclength[before + 1] - arclength[before])
        fold_amplitude.append(
            amplitudes[before] + fraction * (amplitudes[before + 1] - amplitudes[before])
        )
        index.append(before)
    # two neighbouring folds at the same frequency (to 1e-6) are an S of no width: a
    # corner of the stick-slip pattern (with the sampled AFT, one sample's stick flag
    # changing), not two folds
    keep = np.ones(len(fold_omega), dtype=bool)
    for k in range(len(fold_omega) - 1):
        if keep[k] and abs(fold_omega[k + 1] - fold_omega[k]) <= 1e-6 * abs(fold_omega[k]):
            keep[k] = keep[k + 1] = False
    return (
        np.array(index, dtype=int)[keep],
        np.array(fold_omega, dtype=float)[keep],
        np.array(fold_amplitude, dtype=float)[keep],
    )


def _exact_orbit(problem, x, omega, steps_per_period, tolerance) -> tuple[float, float, complex]:
    """(largest Floquet multiplier, max |x| of dof, receptance or transmissibility) of the
    exact orbit shot from the balance's orbit x at omega; NaNs where shooting does not
    converge."""
    from ..laws import Passive
    from .steady_state import steady_state

    n, width = problem.plant.n_dof, problem.width
    coefficients = x.reshape(n, width)
    at_zero = _basis(problem.h, np.array([0.0]))[0]
    k = np.arange(1, problem.h + 1)
    x0 = coefficients @ at_zero
    v0 = omega * (coefficients[:, 2::2] @ k)  # d/dt of b_k sin(k w t) at t = 0
    _, _, u, forces, *_ = problem.friction(x)
    # f = kt (u - s): the slider where the AFT has it at theta = 0
    sliders = u[:, 0] - forces[:, 0] / problem.kt
    laws = [Passive(float(value)) for value in problem.normals]
    initial = [np.asarray(law.initial_state(), dtype=float) for law in laws]
    law_state = np.zeros((len(laws), max([1] + [a.size for a in initial])))  # as prepare's
    for row, values in zip(law_state, initial, strict=True):
        row[: values.size] = values
    if problem.base is None:
        excitation = Harmonic(problem.force, omega, dof=problem.excitation_dof)
    else:
        excitation = BaseMotion(problem.base, omega)
    contacts = problem.contacts

    def solve(start, solver):
        try:
            return steady_state(
                problem.plant,
                contacts if len(contacts) > 1 else contacts[0],
                laws if len(laws) > 1 else laws[0],
                excitation,
                steps_per_period=steps_per_period,
                tolerance=tolerance,
                warmup_periods=0,
                start=start,
                solver=solver,
                fresh_monodromy=True,
            )
        except (ValueError, RuntimeError, ArithmeticError):
            return None

    start = {"state": (x0, v0, sliders, law_state), "omega": omega, "order": 1}
    orbit = solve(start, "shooting")
    if orbit is None or not orbit.converged:
        # Newton did not converge from the balance's orbit: march from it, and shoot from
        # where marching ends on a one-period response, converged or not (at 1.0001
        # omega_n, N = 2 N in examples/response_curves.py, marching stalled 1.3e-9 from an
        # orbit that Newton then reached in 12 periods); an orbit neither reaches stays
        # unsolved: NaN
        marched = solve(start, "marching")
        if marched is None or marched.order != 1:
            return np.nan, np.nan, complex(np.nan, np.nan)
        orbit = solve(dict(marched.state, order=1), "shooting")
        if orbit is None or not orbit.converged:
            return np.nan, np.nan, complex(np.nan, np.nan)
    response = orbit.receptance if problem.base is None else orbit.transmissibility
    return (
        float(orbit.floquet_multiplier),
        float(orbit.amplitude[problem.dof]),
        complex(response[problem.dof]),
    )
