"""Periodic steady state under harmonic excitation: shooting, with time marching as fallback.

The one-period map P takes the continuous state z = (x, v, Jenkins slider positions, the
laws' continuous memory) at t = 0 to its value at t = T = 2 pi / omega, integrated with the
exact method. The periodic orbit solves P(z) = z; Newton's method finds it in a few periods
where a lightly damped transient would take hundreds. Its monodromy matrix (dP/dz) is a
finite-difference one, or in a sweep the neighbour's updated by Broyden's formula along the
Newton steps; a sweep starts each point from the secant extrapolation of the two previous
orbits. Where the two previous orbits are subharmonics of n periods, the map is P^n. The
largest multiplier of the monodromy classifies the orbit's stability (from a
finite-difference monodromy when the updated one is near 1 or old: taken at the predicted
orbit, where it also gives Newton its exact first step, and taken again at the orbit unless
the map was linear on the way and z holds no law memory). If Newton does not converge,
the map is iterated with Anderson's acceleration from Newton's best iterate (one map an
iterate and no derivatives, so the kinks of the peak-based laws' maps, a law decision
moving to the next sample, cost it a restart rather than a misleading Jacobian), and the
orbit it finds is differentiated afresh; where the neighbour's orbit came from it, it goes
first (Newton only where it fails). If that does not converge either, or the orbit
found is unstable, the map is iterated (time marching) until the cycle-to-cycle
change is below the tolerance. Newton's loop, Anderson's and marching's each run in one
compiled call (kernel.newton, kernel.anderson, kernel.march); for plain-Python laws they run
in Python, with the same steps.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import __version__
from .._records import unit as _unit
from .._validate import positive
from ..errors import ParameterError, SimulationError
from ..models import Jenkins
from ..sim.engine import prepare
from ..sim.kernel import (
    FULL_STEP_GAIN,
    MARCH_FAILED,
    MARCH_RETURNS,
    MARCH_SAMPLE,
    NEWTON_MAP_FAILED,
    RETURN_STEADINESS,
)
from ..sim.linalg import (
    anderson_iterate,
    anderson_push,
    largest_moving_eigenvalue,
    newton_step,
)
from ..sim.packing import split_excitation

MAX_ORDER = 12
SOLVERS = ("auto", "shooting", "marching")
#: largest Newton step, in units of the orbit's scale
MAX_STEP = 4.0
#: multipliers within this of 1 are neutral directions (a family of orbits, memory a law
#: never changes; a finite-difference monodromy gives them as 1 +- 1e-7): Newton leaves
#: the quantities they conserve alone (linalg.newton_step, with this relative cut-off),
#: Anderson's iteration does not extrapolate along them (linalg.anderson_iterate) and
#: stability ignores them
NEUTRAL = 1e-5
#: a Broyden-updated monodromy classifies stability only if its largest multiplier is below
#: STABILITY_MARGIN (its error was measured up to 0.17 on a smooth sweep) and below 1 by
#: ESTIMATE_SAFETY times its error at the last check against a finite-difference one, and it
#: descends from a finite-difference one at most MAX_MONODROMY_AGE orbits back
STABILITY_MARGIN = 0.8
ESTIMATE_SAFETY = 3.0
MAX_MONODROMY_AGE = 4
#: nor is a Broyden estimate trusted that descends from finite differences at an iterate of
#: the same solve (from rest, or after a failed step) and mispredicted the map along a Newton
#: step since by more than this (relative): on case C from rest one read 0.73 for an orbit
#: whose perturbations grow (finite differences: above 1)
TRUST_DEPARTURE = 0.1
#: a finite-difference monodromy taken on the way to the orbit is the orbit's when it
#: predicted the map along every Newton step since to within this (relative, scaled units):
#: the map is that close to linear between there and the orbit
LINEAR_ENOUGH = 1e-3
#: the residual's displacement scale is at least this fraction of the forcing's own
#: displacement scale (_rest_scale): an orbit at rest (a Coulomb contact that holds the
#: structure) is measured against it, not against its own rounding noise (1e-21 m on a
#: response of 0 measured a residual of 0.27 before)
REST_SCALE = 1e-6
#: times the law state outside z is taken from the orbit's image and the orbit solved again
#: before auto marches (see steady_state's discrete-state check)
MAX_DISCRETE_FIXES = 2
#: where shooting fails from the secant predictor's start, solve again from the neighbour's
#: orbit before marching
RETRY_UNEXTRAPOLATED = True
#: an orbit shot on the n-period map whose x and v come back to within this (relative, as
#: the residual) after a divisor k of n periods is checked, and if need be solved, as an
#: orbit of k periods
NEAR_RETURN = 1e-6
#: from rest, periods a run is followed after the warm-up at most to find where the contacts
#: a stuck orbit holds stick for good (see steady_state; beyond it the warm-up's member
#: stands)
SETTLE_PERIODS = 200
#: ... and periods in a row without slip after which a candidate is taken where the run's
#: future can not be bounded (a law, a Coulomb contact, base motion)
SETTLE_CONFIRM = 10
#: periods of an irregular response (no periodic orbit found by marching) that its record
#: describes, by default
WINDOW_PERIODS = 20
#: where Newton fails, Anderson-accelerated iteration of the shooting map (_anderson): the
#: maps it may spend, the earlier images it combines, the maps without a new best residual
#: after which it gives up, and the growth of the residual in one map that clears its
#: history (the map's kinks: a combination that crossed one)
ANDERSON_MAPS = 120
ANDERSON_DEPTH = 6
ANDERSON_STALL = 30
ANDERSON_RESTART = 3.0


@dataclass(frozen=True)
class SteadyState:
    """Periodic response at one forcing frequency (one orbit period, sampled every step).

    Where several periodic solutions coexist, the one reached from ``start`` (the previous
    frequency's orbit in a sweep, or rest) is returned. Where marching finds none (not
    ``converged``), the record describes a window of the irregular response instead (see
    ``window_periods``).
    """

    omega: float = _unit("rad/s")
    converged: bool = _unit("", "the periodicity residual is below the tolerance")
    solver: str = _unit(
        "",
        "'shooting' (Newton on the period map, or where it failed Anderson-accelerated "
        "iteration of it) or 'marching'",
    )
    order: int = _unit(
        "1",
        "periods of forcing in one period of the orbit (1, or n for a "
        "subharmonic: found by marching, or by shooting on the n-period map where the "
        "start and its predecessor are both n-period orbits)",
    )
    periods_integrated: int = _unit(
        "1", "periods simulated in all, warm-up and the window of an irregular response included"
    )
    orbit_periods: int = _unit(
        "1",
        "forcing periods the orbit record spans: `order` for a periodic orbit; where "
        "marching ended without one, the window_periods of the irregular response (`order` "
        "if that is 0, or after a shooting-only solve)",
    )
    floquet_multiplier: float = _unit(
        "1",
        "largest |eigenvalue| of the monodromy matrix (see monodromy) at the orbit, over "
        "its `order` periods, neutral directions (eigenvalue 1) left out (< 1: stable "
        "orbit); NaN after marching",
    )
    monodromy: str = _unit(
        "",
        "where floquet_multiplier comes from: 'finite-difference' (at this orbit, or at the "
        "predicted orbit of a memoryless law's solve where the map was linear to 1e-3 on the "
        "way), 'broyden' "
        "(a neighbour's finite-difference monodromy updated along the Newton steps; used only "
        "when below 0.8 and clear of 1 by three times its error at the last check, and, "
        "descending from finite differences at an iterate of the solve, it predicted the "
        "Newton steps since to 10 %; an "
        "estimate, measured up to 20 % off on smooth maps: use fresh_monodromy for values) or "
        "'none'",
    )
    residual: float = _unit("1", "max |P(z) - z| / scale at the returned orbit")
    amplitude: np.ndarray = _unit("m", "max |x| over the orbit record, per dof")
    first_harmonic: np.ndarray = _unit(
        "m",
        "complex amplitude X1 of x = Re(X1 e^{i w t}) over the orbit record (an irregular "
        "response's: the mean over its window, as a stepped-sine measurement averages)",
    )
    receptance: np.ndarray = _unit(
        "m/N",
        "X1 / F1, F1 = F0 e^{i phase} the first harmonic force's complex amplitude (per dof; "
        "NaN without a harmonic force)",
    )
    transmissibility: np.ndarray = _unit(
        "1",
        "X1 / Y1 of the absolute displacement, Y1 = Y0 e^{i phase} the base motion's complex "
        "amplitude (per dof; NaN without a BaseMotion); also the ratio of absolute "
        "accelerations",
    )
    stick_fraction: np.ndarray = _unit("1", "fraction of the orbit record stuck, per contact")
    stops_per_cycle: np.ndarray = _unit(
        "1", "slip-to-stick changes per forcing period (mean over the record), per contact"
    )
    energy_per_cycle: np.ndarray = _unit(
        "J", "friction dissipation per forcing period (mean over the record), per contact"
    )
    orbit: object = _unit(
        "",
        "SimulationResult of the orbit (its `order` periods, every step), or of the "
        "window of an irregular response (orbit_periods periods)",
    )
    state: dict = _unit("", "z and the discrete memory, to start a neighbour frequency")
    version: str = _unit("", "fricdamp version")

    def plot(self, **kwargs):
        """Time response over the period (see SimulationResult.plot)."""
        return self.orbit.plot(**kwargs)


def _forcing(excitation) -> tuple[float, complex, complex]:
    """(omega, F1, Y1) of a periodic excitation: the complex amplitudes F0 e^{i phase} of
    its first harmonic force and Y0 e^{i phase} of its base motion (NaN where absent or
    zero: no ratio to it)."""
    harmonics, series, base = split_excitation(excitation)
    if series:
        raise ParameterError(
            "steady_state needs a harmonic excitation; a sampled series (ForceSeries, "
            "GroundAcceleration) is not periodic"
        )
    omegas = {h.omega for h in harmonics} | ({base.omega} if base else set())
    if len(omegas) != 1:
        raise ParameterError(
            f"steady_state needs one forcing frequency, got {sorted(omegas) or 'none'}"
        )
    omega = omegas.pop()
    force = harmonics[0].amplitude * np.exp(1j * harmonics[0].phase) if harmonics else 0.0
    motion = base.amplitude * np.exp(1j * base.phase) if base else 0.0
    return omega, complex(force or np.nan), complex(motion or np.nan)


def _check_start(start, problem) -> None:
    """ParameterError unless ``start`` is a steady state's ``state`` of this problem (the
    dofs, contacts and law memory of ``problem``, a PreparedSimulation)."""
    expected = (
        (problem.plant.n_dof,),
        (problem.plant.n_dof,),
        (len(problem.contacts),),
        problem.initial_law_state.shape,
    )
    try:
        shapes = tuple(np.shape(np.asarray(a, dtype=float)) for a in start["state"])
    except (KeyError, TypeError, ValueError):
        raise ParameterError(
            "start must be a SteadyState's .state (a dict whose 'state' holds x, v, the "
            f"sliders and the law memory), got {type(start).__name__} "
            f"{sorted(start) if isinstance(start, dict) else start!r}"
        ) from None
    if shapes != expected:
        raise ParameterError(
            "start is the state of another problem: this one needs x and v of shape "
            f"{expected[0]}, sliders {expected[2]} and law memory {expected[3]}, the start "
            f"has {', '.join(str(shape) for shape in shapes)}; start a problem from its own "
            "neighbour's .state (or from rest: start=None)"
        )


def check_options(**options) -> None:
    """Raise ParameterError for a bad value among the given keyword options of
    :func:`steady_state` (a sweep checks its options once, before its first point)."""
    if "solver" in options and options["solver"] not in SOLVERS:
        raise ParameterError(f"solver must be one of {SOLVERS}, got {options['solver']!r}")
    steps = options.get("steps_per_period", 4)
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 4:
        raise ParameterError(f"steps_per_period must be an integer >= 4, got {steps!r}")
    if "tolerance" in options:
        positive("tolerance", options["tolerance"])
    for name in (
        "max_newton",
        "max_periods",
        "stagnation_periods",
        "warmup_periods",
        "window_periods",
    ):
        value = options.get(name, 0)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ParameterError(f"{name} must be an integer >= 0, got {value!r}")
    if not isinstance(options.get("fresh_monodromy", False), (bool, np.bool_)):
        raise ParameterError(
            f"fresh_monodromy must be True or False, got {options['fresh_monodromy']!r}"
        )


def check_periodic(law) -> None:
    """Refuse a law (or list of laws) whose state never repeats: no periodic steady state."""
    for item in law if isinstance(law, (list, tuple)) else [law]:
        if not getattr(item, "periodic", True):
            raise ParameterError(
                f"{type(item).__name__} is not periodic (a schedule plays its table once): "
                "no periodic steady state; run fricdamp.simulate over the table instead"
            )


def steady_state(
    plant,
    contact,
    law,
    excitation,
    *,
    steps_per_period: int = 100,
    tolerance: float = 1e-10,
    max_newton: int = 60,
    max_periods: int = 2000,
    stagnation_periods: int = 300,
    warmup_periods: int = 3,
    window_periods: int = WINDOW_PERIODS,
    start: dict | None = None,
    solver: str = "auto",
    fresh_monodromy: bool = False,
) -> SteadyState:
    """Periodic steady state of a friction-damped structure under harmonic excitation.

    Parameters
    ----------
    plant, contact, law, excitation
        As for :func:`fricdamp.simulate`; the excitation must be harmonic at one frequency.
    steps_per_period : int
        Simulation steps (and output samples) per period; law sample periods must divide
        the period. The exact method's accuracy does not depend on it, but a law without a
        ``sample_period`` of its own samples and updates every step, so its behaviour does:
        that is the controller's rate. For the peak-based laws of cases A-D, 100 a period
        is coarse (the Coelho study uses 800: at 100 the whole number of samples a law
        spends slipping puts a sawtooth of up to 10 % on its receptance).
    tolerance : float
        Convergence on max |P(z) - z| relative to the orbit's scale.
    max_newton, max_periods : int
        Newton iterations, and periods of time marching in the fallback. Continued
        from a neighbour Newton needs far fewer (the five 400-point sweeps of the Coelho
        Fig. 6 set integrate the same periods with a limit of 25 and of 60); from rest, a
        lightly damped structure's orbit can lie hundreds of one-period responses out and
        the steps creep there before Newton takes hold (a 20-mass chain at resonance with
        a slipping damper: about 35 iterations, which the earlier default of 25 cut off).
    stagnation_periods : int
        Marching also stops when the cycle-to-cycle change has not halved in this many
        periods (no periodic attractor within reach: a chaotic or very long response). A
        lightly damped orbit approached by marching halves its change every
        ln 2 / (2 pi zeta omega_n / omega) periods, which must stay well below this.
    warmup_periods : int
        Periods simulated from ``start`` (or rest) before shooting. From rest, shooting
        finds *a* periodic orbit, not necessarily the response a run from rest settles on
        where attractors coexist (see the README, "Periodic steady state"): where that
        response matters, use ``solver="marching"`` or check with ``basin_check`` or
        ``simulate``. Where the orbit found holds a contact stuck all along (its stuck
        orbits form a family: any position of a Jenkins slider, or of a Coulomb contact,
        that keeps it stuck) and it slipped in the warm-up, the run from rest is followed
        period by period (at most 200) to where that contact sticks for good (proved by a
        bound on the stuck transient's energy for Jenkins contacts under constant normal
        forces and a force; elsewhere taken after 10 periods in a row without slip), and
        the orbit shot from there: the member of the family that run settles on, not the
        one the warm-up left; where Newton's
        iterates moved the held contact (another contact slipping beside it), the orbit is
        marched from there instead (solver "auto").
    window_periods : int
        Where marching ends without a periodic orbit (an irregular response: chaotic,
        quasi-periodic or very slow), this many further periods are simulated and the
        record describes them: amplitude is the largest |x| over the window, the first
        harmonic (and receptance) its mean over the window, energy, stops and stick
        fraction their means per period; ``orbit`` is the window and
        ``orbit_periods`` its length. 0: the last period alone. The continuation state
        (``state["state"]``) stays where marching ended; ``state["end"]`` is where the
        window ends.
    start : dict, optional
        ``SteadyState.state`` of a nearby solution (continuation in frequency). With
        ``"previous"`` (the ``state`` of the solution before it) both solvers start from
        the linear extrapolation of the two orbits to this frequency (a secant predictor;
        one-period orbits only). Where both are orbits of ``n > 1`` periods (their
        ``"order"``), shooting solves on the n-period map (a subharmonic branch
        continued); an orbit it finds whose x and v come back to within 1e-6 after fewer
        periods k is checked on the k-period map, solved on it if not yet periodic to the
        tolerance (kept as found if that orbit is unstable), and reported with order k,
        the multiplier then that map's. Where the neighbour's orbit was found by
        Anderson's iteration (``state["anderson"]``), that iteration goes first.
    solver : {"auto", "shooting", "marching"}
        "auto": shooting: Newton, and where it fails Anderson-accelerated iteration of the
        map from its best iterate (its orbit's multiplier from a finite-difference
        monodromy); where both fail from the secant predictor's start, Newton once more
        from the neighbour's orbit itself; if none converges, march from the best
        iterate; if the orbit is unstable (largest Floquet multiplier > 1, one an
        experiment would not see), march from the warm-up state instead. "shooting" never
        marches; "marching" never shoots.
    fresh_monodromy : bool
        True: the Floquet multiplier always comes from a finite-difference monodromy at the
        orbit (one period more per entry of z). False (default): when Newton ends with a
        Broyden-updated monodromy whose largest multiplier is below 0.8 (and, in a sweep,
        below 1 by three times its error at the last check against a finite-difference
        monodromy; and, if it descends from finite differences at an iterate of this solve,
        from rest or after a failed step, predicted the map along every Newton step since
        to within 10 %), that estimate is reported and classifies the orbit as stable. It is an
        estimate: on a smooth sweep (passive Jenkins) it was up to 20 % below the
        finite-difference value, so ask for fresh monodromies where the value matters;
        ``SteadyState.monodromy`` says which was used. Where a check is due, the
        finite-difference monodromy is taken at the predicted orbit (it gives Newton its
        exact step) and kept as the orbit's if z holds no law memory and the map was
        linear to 1e-3 (relative) along the Newton steps to the orbit; otherwise it is
        taken again at the orbit.
        Where the orbit sits on a kink of the period map (the peak-based laws of cases A-D
        often do: a law decision or mode change pinned to a sample instant, a slider that
        jumps to its new slip limit when the normal force drops), derivatives are one-sided
        and a monodromy describes one side only: with True, both one-sided monodromies are
        taken at the orbit and the larger multiplier reported (one period more per entry
        of z again), so an orbit that perturbations on one side leave counts as unstable
        (and auto marches); without, the forward one alone (on random Coelho laws about
        one orbit in a hundred was such, reported stable).
    """
    check_options(
        solver=solver,
        steps_per_period=steps_per_period,
        tolerance=tolerance,
        max_newton=max_newton,
        max_periods=max_periods,
        stagnation_periods=stagnation_periods,
        warmup_periods=warmup_periods,
        window_periods=window_periods,
        fresh_monodromy=fresh_monodromy,
    )
    requested = solver
    check_periodic(law)
    omega, force_phasor, base_phasor = _forcing(excitation)
    tolerance = float(tolerance)
    period = 2 * np.pi / omega
    dt = period / steps_per_period
    contacts = (
        list(contact)
        if isinstance(contact, (list, tuple))
        else ([] if contact is None else [contact])
    )
    n = plant.n_dof
    jenkins = [c for c, item in enumerate(contacts) if isinstance(item, Jenkins)]
    # one period, packed once: its final_state is the map (nothing saved but the end), its
    # run the orbit (every step saved)
    one_period = prepare(plant, contact, law, excitation, dt=dt, duration=period)
    # shooting's map: shoot_order periods where the neighbour and the one before it are both
    # orbits of that many periods (a subharmonic branch being continued; after one
    # subharmonic neighbour alone, case B measured more periods than marching at once)
    shoot_order = 1
    if start is not None:
        _check_start(start, one_period)
        given = start.get("order", 1)
        if (
            isinstance(given, bool)
            or not isinstance(given, (int, np.integer))
            or not 1 <= given <= MAX_ORDER
        ):
            raise ParameterError(
                f"start['order'] must be an integer from 1 to {MAX_ORDER} (a SteadyState's "
                f"order), got {given!r}"
            )
        before = (start.get("previous") or {}).get("order", 1)
        if requested != "marching" and given > 1 and before == given:
            shoot_order = int(given)
    shooting_problem = (
        one_period
        if shoot_order == 1
        else prepare(plant, contact, law, excitation, dt=dt, duration=shoot_order * period)
    )

    def solve_from(new_start, new_solver):
        """This steady state solved again from new_start (no warm-up), with new_solver."""
        return steady_state(
            plant,
            contact,
            law,
            excitation,
            steps_per_period=steps_per_period,
            tolerance=tolerance,
            max_newton=max_newton,
            max_periods=max_periods,
            stagnation_periods=stagnation_periods,
            warmup_periods=0,
            window_periods=window_periods,
            start=new_start,
            solver=new_solver,
            fresh_monodromy=fresh_monodromy,
        )

    def run(z_state, periods):
        x0, v0, slider, law_state = z_state
        problem = (
            one_period
            if periods == 1
            else shooting_problem
            if periods == shoot_order
            else prepare(plant, contact, law, excitation, dt=dt, duration=periods * period)
        )
        return problem.run(
            x0, v0, slider_position=slider if contacts else None, law_state=law_state
        )

    # law state entries that shooting may perturb
    laws = list(law) if isinstance(law, (list, tuple)) else [law] * len(contacts)
    continuous = []
    for c, item in enumerate(laws):
        indices = item.continuous_state
        size = len(item.initial_state())
        for i in range(size) if indices is None else indices:
            if i < size:
                continuous.append((c, i))

    memory = (
        np.array([c for c, _ in continuous], dtype=np.int64),
        np.array([i for _, i in continuous], dtype=np.int64),
    )
    # the law state entries outside z that the laws read (discrete memory)
    read = []
    for c, item in enumerate(laws):
        size = len(item.initial_state())
        indices = item.discrete_state
        for i in range(size) if indices is None else indices:
            if i < size and (c, i) not in continuous:
                read.append((c, i))
    discrete = (
        np.array([c for c, _ in read], dtype=np.int64),
        np.array([i for _, i in read], dtype=np.int64),
    )
    sliders = np.array(jenkins, dtype=np.int64)

    def pack_z(state):
        x0, v0, slider, law_state = state
        return np.concatenate((x0, v0, slider[sliders], law_state[memory]))

    def unpack_z(z, template):
        x0, v0, slider, law_state = (a.copy() for a in template)
        x0[:] = z[:n]
        v0[:] = z[n : 2 * n]
        slider[sliders] = z[2 * n : 2 * n + sliders.size]
        law_state[memory] = z[2 * n + sliders.size :]
        return x0, v0, slider, law_state

    extrapolated = False  # whether the start is the secant predictor's (not a neighbour's)
    if start is not None:
        current = tuple(np.array(a, dtype=float).copy() for a in start["state"])
        previous = start.get("previous")
        # the secant predictor for one-period orbits (a subharmonic's neighbours measured no
        # better with it: case B's orders change from point to point)
        if (
            previous is not None
            and "omega" in start
            and "omega" in previous
            and start.get("order", 1) == 1
        ):
            neighbour = current
            current = _secant(current, previous, start["omega"], omega, pack_z, unpack_z, discrete)
            extrapolated = current is not neighbour
    else:
        zeros = np.zeros(n)
        law_state = one_period.initial_law_state.copy()
        current = (zeros, zeros.copy(), np.zeros(len(contacts)), law_state)
    periods = 0
    for _ in range(warmup_periods):
        current = one_period.final_state(*current)
        periods += 1
    warmed = current  # where shooting starts (a run from rest continues from here)

    # the orbit run (every step saved) of the state whose image is closest to it
    orbit = None

    def period_map(state, sample=False):
        """P(state); with sample=True the period is saved step by step (a candidate orbit)."""
        nonlocal periods, orbit
        periods += 1
        if not sample:
            return one_period.final_state(*state)
        result = run(state, 1)
        orbit = (state, result)
        return _end(result, n)

    def shooting_map(state):
        """P^shoot_order(state): shooting's map, nothing saved."""
        nonlocal periods
        periods += shoot_order
        return shooting_problem.final_state(*state)

    z = pack_z(current)
    mapped = shooting_map(current)
    residual_vector = pack_z(mapped) - z
    rest = _rest_scale(plant, contacts, excitation, omega)
    scales = _scales(z, pack_z(mapped), n, omega, contacts, laws, continuous, jenkins, plant, rest)
    residual = np.max(np.abs(residual_vector) / scales)
    # what the record says found the orbit: marching when asked for, even where the first
    # period already closed it
    solver = "marching" if requested == "marching" else "shooting"
    warm = (z, current, mapped, residual_vector, residual)
    if start is not None and start.get("march_from") is not None:
        # a re-solve of this steady state: its marching goes on from the first solve's start
        w_current, w_mapped = start["march_from"]
        w_z = pack_z(w_current)
        w_vector = pack_z(w_mapped) - w_z
        warm = (w_z, w_current, w_mapped, w_vector, np.max(np.abs(w_vector) / scales))
    newton = 0
    multiplier = np.nan

    def finite_difference_jacobian(side=1.0):
        """dP/dz by forward differences (side -1: backward): the z.size perturbed periods in
        one compiled call."""
        nonlocal periods
        steps = side * 1e-6 * (np.abs(z) + scales)
        perturbed = np.repeat(z[None], z.size, axis=0)
        perturbed[np.arange(z.size), np.arange(z.size)] += steps
        x0, v0, slider, law_state = (np.repeat(a[None], z.size, axis=0) for a in current)
        x0[:] = perturbed[:, :n]
        v0[:] = perturbed[:, n : 2 * n]
        slider[:, sliders] = perturbed[:, 2 * n : 2 * n + sliders.size]
        law_state[:, memory[0], memory[1]] = perturbed[:, 2 * n + sliders.size :]
        x0, v0, slider, law_state = shooting_problem.final_states(x0, v0, slider, law_state)
        periods += shoot_order * z.size
        images = np.concatenate(
            (x0, v0, slider[:, sliders], law_state[:, memory[0], memory[1]]), axis=1
        )
        return (images - pack_z(mapped)[None]).T / steps[None]

    # a neighbour's monodromy (continuation) starts Newton without finite differences;
    # Broyden updates keep it current, and a fresh finite-difference one replaces it when a
    # step fails
    jacobian = None
    fresh = False
    age = 0  # orbits since this monodromy was a finite-difference one (Broyden-updated)
    # the Broyden estimate's largest multiplier minus the finite-difference one, the last
    # time both were known (None: not yet)
    estimate_error = None if start is None else start.get("multiplier_error")
    given = None if start is None else start.get("jacobian")
    if given is not None and np.shape(given) == (z.size, z.size) and np.all(np.isfinite(given)):
        jacobian = np.array(given, dtype=float)
        age = int(start.get("monodromy_age", 0)) + 1
    # an updated (Broyden) estimate is accurate only along the steps taken: it classifies
    # stability only when it is clear of 1 by several times the error it had the last time
    # it was checked against a finite-difference one, and is not old
    margin = (
        1.0 - STABILITY_MARGIN
        if estimate_error is None
        else max(ESTIMATE_SAFETY * estimate_error, 1.0 - STABILITY_MARGIN)
    )

    def needs_check(estimate):
        return fresh_monodromy or estimate + margin >= 1.0 or age >= MAX_MONODROMY_AGE

    # the last finite-difference monodromy of this solve and its largest multiplier (None:
    # not yet computed)
    differentiated = None
    # the largest relative error of the current Jacobian's linear prediction of the map along
    # this solve's Newton steps since it was last differentiated (a neighbour's: since start)
    departure = 0.0
    # whether the Jacobian descends from finite differences at an iterate of this solve
    # (from rest, or after a failed step) rather than at or near an orbit
    from_iterate = False
    accelerated = False  # whether Anderson's iteration found the orbit
    # a retry from the neighbour's orbit (below) is Newton's alone
    anderson_tried = bool((start or {}).get("retry", False))

    def accelerate():
        """Anderson's iteration of the shooting map from the current iterate (see below)."""
        nonlocal z, current, mapped, residual_vector, residual, jacobian, fresh
        nonlocal accelerated, anderson_tried, periods
        anderson_tried = True
        compiled = shooting_problem.compiled_loops
        if compiled is None:
            found = _anderson(shooting_map, z, current, mapped, scales, pack_z, unpack_z, tolerance)
        else:
            found, maps, _ = _compiled_anderson(
                compiled, z, current, mapped, scales, (sliders, *memory), tolerance
            )
            periods += shoot_order * maps  # the kernel counts maps
            found = (*found[:3], pack_z(found[2]) - found[0], found[4])
        if found[4] < residual:
            z, current, mapped, residual_vector, residual = found
        if residual <= tolerance:
            jacobian, fresh, accelerated = None, False, True

    if (
        start is not None
        and start.get("anderson") is True
        and not anderson_tried
        and residual > tolerance
        and requested != "marching"
        and start.get("order", 1) == shoot_order
    ):
        # the neighbour's orbit took Anderson's iteration (Newton failed there: the
        # kinked maps come in stretches of frequency), so it goes first here, Newton only
        # where it fails
        accelerate()
    if jacobian is not None and residual > tolerance and requested != "marching":
        estimate = _largest_multiplier(jacobian)
        if not fresh_monodromy and needs_check(estimate):
            # the orbit will need a fresh monodromy: take it now, at the predicted orbit,
            # where it also serves Newton (one or two steps instead of several)
            jacobian, fresh, age = finite_difference_jacobian(), True, 0
            differentiated = [jacobian.copy(), _largest_multiplier(jacobian)]
            estimate_error = abs(differentiated[1] - estimate)
    # Newton in one compiled call (kernel.newton), the Python loop's steps; in Python below
    # for plain-Python laws
    loops = shooting_problem.compiled_loops
    outcome = None
    if (
        loops is not None
        and residual > tolerance
        and newton < max_newton
        and requested != "marching"
    ):
        outcome = _compiled_newton(
            loops,
            z,
            current,
            mapped,
            residual_vector,
            scales,
            jacobian,
            (sliders, *memory),
            (tolerance, max_newton, MAX_STEP, NEUTRAL),
            (residual, departure),
            (newton, 0, fresh, age, from_iterate),
        )
    if outcome is not None:
        code, z, current, mapped, residual_vector, jacobian, numbers, counts, in_loop = outcome
        residual, departure = numbers
        newton, maps, fresh, age, from_iterate = counts
        periods += shoot_order * maps  # the kernel counts maps
        fresh, from_iterate = bool(fresh), bool(from_iterate)
        if in_loop is not None:
            differentiated = [in_loop, None]
        if code == NEWTON_MAP_FAILED:
            finite_difference_jacobian()  # raises the failed period's SimulationError
    radius = MAX_STEP  # Newton's trust region (scales), grown below
    while (
        outcome is None and residual > tolerance and newton < max_newton and requested != "marching"
    ):
        newton += 1
        if jacobian is None:
            jacobian, fresh, age = finite_difference_jacobian(), True, 0
            differentiated, departure, from_iterate = [jacobian.copy(), None], 0.0, True
        matrix = jacobian - np.eye(z.size)
        # least squares: a neutral direction (eigenvalue 1 of the monodromy) makes the matrix
        # singular; the step leaves the quantity the map conserves alone (newton_step)
        try:
            step = (
                newton_step(
                    matrix / scales[:, None] * scales[None, :], -residual_vector / scales, NEUTRAL
                )
                * scales
            )
        except np.linalg.LinAlgError:
            break
        # trust region: a step far beyond the orbit's own size is not a Newton step to
        # trust, unless a fresh Jacobian's whole step at least halves the residual (tried
        # first; kernel.newton, the same steps)
        length = float(np.max(np.abs(step) / scales))
        full = step.copy()
        try_full = length > radius and fresh
        clipped = length > radius
        if clipped:
            step *= radius / length
            length = radius
        accepted = False
        factor = 1.0
        for attempt in range((6 if fresh else 2) + (1 if try_full else 0)):
            whole = try_full and attempt == 0
            trial_z = z + (full if whole else factor * step)
            trial = unpack_z(trial_z, current)
            try:
                trial_mapped = shooting_map(trial)
            except SimulationError:
                if not whole:
                    factor *= 0.5  # a trial state the engine refuses is a failed trial
                continue
            trial_residual_vector = pack_z(trial_mapped) - trial_z
            trial_residual = np.max(np.abs(trial_residual_vector) / scales)
            if trial_residual < (FULL_STEP_GAIN * residual if whole else residual):
                # Broyden's update in scaled coordinates
                change = (trial_z - z) / scales
                image = (pack_z(trial_mapped) - pack_z(mapped)) / scales
                scaled = jacobian * scales[None, :] / scales[:, None]
                mismatch = image - scaled @ change
                departure = max(departure, np.max(np.abs(mismatch)) / np.max(np.abs(change)))
                scaled += np.outer(mismatch, change) / (change @ change)
                jacobian = scaled * scales[:, None] / scales[None, :]
                z, current, mapped = trial_z, trial, trial_mapped
                residual_vector, residual = trial_residual_vector, trial_residual
                accepted = True
                fresh = False
                # the region grows while whole clipped steps succeed, shrinks to a clipped
                # step that had to be halved, and is reset where an unclipped one had to be
                # (kernel.newton, the same)
                if clipped and not whole and factor == 1.0:
                    radius *= 2.0
                elif clipped and not whole:
                    radius *= factor
                elif not whole:
                    radius = MAX_STEP
                break
            if not whole:
                factor *= 0.5
        if not accepted:
            if fresh:
                break
            jacobian = None  # the reused or updated Jacobian misled: differentiate afresh
    # where Newton failed (the peak-based laws' period maps are piecewise smooth, with a
    # kink wherever a law decision moves to the next sample: Newton's finite-difference
    # steps then land on other pieces), iterate the map with Anderson's acceleration from
    # Newton's best iterate; its orbit is differentiated afresh below (stability). After a
    # subharmonic neighbour too: skipping it there saved case B 2 % of its periods and cost
    # case C two of its 120 orbits (one-period orbits after four-period neighbours)
    if residual > tolerance and requested != "marching" and not anderson_tried:
        accelerate()
    # z holds the law memory shooting perturbs; the discrete memory (the peak detector's
    # direction, start flags) rides along from the first iterate. An orbit needs
    # it periodic too: where the image's differs, start from the image's and map again (a
    # stale direction once gave a fixed point of z that the next period left by 1e-4)
    if residual <= tolerance and requested != "marching":
        for _ in range(MAX_DISCRETE_FIXES):
            closed = _with_image_discrete(current, mapped, discrete)
            if closed is None:
                break
            current, mapped = closed, shooting_map(closed)
            residual_vector = pack_z(mapped) - z
            residual = np.max(np.abs(residual_vector) / scales)
            if residual > tolerance:
                # the discrete state mattered: solve again from the corrected one
                if (start or {}).get("discrete_fixes", 0) >= MAX_DISCRETE_FIXES:
                    break
                fixes = (start or {}).get("discrete_fixes", 0) + 1
                again = solve_from(
                    {"state": current, "discrete_fixes": fixes, "march_from": warm[1:3]}, requested
                )
                return replace(again, periods_integrated=periods + again.periods_integrated)
    if residual > tolerance and requested != "marching" and extrapolated and RETRY_UNEXTRAPOLATED:
        # where the orbit changes fast between the neighbours (a stick pattern turning over)
        # the secant predictor's start can lie where Newton and Anderson stall: try again
        # from the neighbour's orbit itself before marching (a two-mass chain's Jenkins
        # orbit with multiplier 0.996: from the prediction shooting stalled at 1e-5 and
        # marching ran out of periods; from the neighbour Newton converged in 45 periods)
        # (shooting only: if that fails too, marching goes on from this solve's best iterate)
        unextrapolated = {key: value for key, value in start.items() if key != "previous"}
        unextrapolated["retry"] = True
        again = solve_from(unextrapolated, "shooting")
        periods += again.periods_integrated
        if again.converged and (
            requested == "shooting" or not again.floquet_multiplier > 1.0 + 1e-6
        ):
            return replace(again, periods_integrated=periods)
    monodromy = "none"
    if jacobian is None and residual <= tolerance and requested != "marching":
        # the first period closed the orbit and no neighbour's monodromy came with it (from
        # rest at rest, or a start on the orbit): differentiate at the orbit
        jacobian, fresh, age = finite_difference_jacobian(), True, 0
    if jacobian is not None:
        multiplier = _largest_multiplier(jacobian)
        monodromy = "finite-difference" if fresh else "broyden"
        if (
            not fresh
            and residual <= tolerance
            and (needs_check(multiplier) or (from_iterate and departure > TRUST_DEPARTURE))
        ):
            if (
                differentiated is not None
                and not fresh_monodromy
                and not continuous
                and departure <= LINEAR_ENOUGH
            ):
                # differentiated in this solve where the map was linear to the orbit, and
                # no law memory is part of z (its decisions put kinks into the map, where a
                # monodromy taken beside the orbit can describe the other side: on case A
                # one gave 0.97 where perturbations of the orbit decay as 0.57 a period)
                matrix, known = differentiated
                multiplier = _largest_multiplier(matrix) if known is None else known
            else:
                # a fresh monodromy, which also starts the next frequency
                estimate = multiplier
                jacobian, fresh, age = finite_difference_jacobian(), True, 0
                multiplier = _largest_multiplier(jacobian)
                estimate_error = abs(multiplier - estimate)
            monodromy = "finite-difference"
    if fresh_monodromy and monodromy == "finite-difference" and residual <= tolerance:
        # the other side of a kink (see fresh_monodromy): the larger of the two one-sided
        # multipliers (a case A orbit read 0.89 forward where perturbations below it grow
        # by 1.13 a period)
        multiplier = max(multiplier, _largest_multiplier(finite_difference_jacobian(-1.0)))
    unstable = residual <= tolerance and multiplier > 1.0 + 1e-6
    order = shoot_order
    if requested != "shooting" and (residual > tolerance or unstable):
        if unstable:
            z, current, mapped, residual_vector, residual = warm
        if shoot_order > 1:
            # marching iterates the one-period map
            mapped = period_map(current)
            residual_vector = pack_z(mapped) - z
            residual = np.max(np.abs(residual_vector) / scales)
        order = 1
        loops = one_period.compiled_loops
        solver = "marching"
        monodromy, multiplier = "none", np.nan
        # the z of the last MAX_ORDER periods, newest first
        recent = np.empty((MAX_ORDER, z.size))
        recent[0] = z
        filled = 1
        mapped_z = pack_z(mapped)
        best, best_at = residual, periods
        last = np.inf
        while residual > tolerance and periods < max_periods:
            # the periods not to be saved run in one compiled loop (kernel.march), the same
            # steps as this loop's; it hands back a period to save, and the end
            if loops is not None:
                loop = _compiled_march(
                    loops,
                    current,
                    mapped,
                    z,
                    mapped_z,
                    recent,
                    memory,
                    sliders,
                    scales,
                    (tolerance, max_periods, stagnation_periods),
                    (residual, best, last, periods, best_at, filled),
                )
                code, current, mapped, z, mapped_z, (residual, best, last), counts = loop
                periods, best_at, filled, returned, _ = counts
                if code == MARCH_FAILED:
                    run(current, 1)  # raises the run's SimulationError, samples attached
                if code == MARCH_RETURNS:
                    order = returned
                if code != MARCH_SAMPLE:
                    break
            # no periodic attractor within reach (chaotic or very long orbit): stop early
            if residual < 0.5 * best:
                best, best_at = residual, periods
            elif periods - best_at > stagnation_periods:
                break
            # the change contracts by about residual / last a period: when the next one is
            # expected below the tolerance, save that period in passing (it is the orbit)
            sample = residual * min(residual / last, 1.0) <= tolerance
            last = residual
            current, z = mapped, mapped_z
            mapped = period_map(current, sample=sample)
            mapped_z = pack_z(mapped)
            residual_vector = mapped_z - z
            residual = np.max(np.abs(residual_vector) / scales)
            # an orbit of several periods (subharmonic): z returns after `order` periods
            recent[1:] = recent[:-1]
            recent[0] = z
            filled = min(filled + 1, MAX_ORDER)
            if filled > 2:
                # z against z 2, 3, ... periods back, all at once; a return counts where the
                # step z -> P(z) is also the one that many periods back (RETURN_STEADINESS)
                back = np.max(np.abs(recent[2:filled] - z) / scales, axis=1)
                steps = recent[1 : filled - 1] - recent[2:filled]
                change = np.max(np.abs(residual_vector - steps) / scales, axis=1)
                returns = (back <= tolerance) & (change <= RETURN_STEADINESS * residual)
                if returns.any():
                    first = int(returns.argmax())
                    order, residual = first + 2, float(back[first])
                    break
    record = order  # forcing periods the record below spans
    if residual > tolerance and solver == "marching" and window_periods > 0:
        # no periodic orbit within reach: describe the irregular response over a window
        record = int(window_periods)
        result = run(current, record)
        periods += record
    elif order == 1 and orbit is not None and orbit[0] is current:
        result = orbit[1]  # the period already saved from this state
    else:
        result = run(current, order)
        periods += order
        if solver == "shooting" and order > 1 and residual <= tolerance:
            # a fixed point of the order-period map may be an orbit of fewer periods
            fewer = _returns_after(result, z, scales, order, steps_per_period, n, NEAR_RETURN)
            if fewer < order:
                shorter = run(current, fewer)
                periods += fewer
                if np.max(np.abs(pack_z(_end(shorter, n)) - z) / scales) <= tolerance:
                    # its monodromy is this one's (order / fewer)-th root
                    multiplier = multiplier ** (fewer / order)
                    order, jacobian, result = fewer, None, shorter
                    record = order
                else:
                    # near an orbit of fewer periods, not to the tolerance (a multiplier near
                    # a root of unity leaves the longer map's fixed point loose): solve on
                    # the shorter map from here
                    polished = solve_from(
                        {"state": current, "order": fewer, "previous": {"order": fewer}},
                        "shooting",
                    )
                    if polished.converged and not polished.floquet_multiplier > 1.0 + 1e-6:
                        return replace(
                            polished, periods_integrated=periods + polished.periods_integrated
                        )
    stats = result.statistics
    sticking = np.asarray(result.sticking).reshape(result.time.size, -1)
    # stuck all along (the record's first sample is the start's, before any step decides)
    held = [c for c in range(len(contacts)) if np.all(sticking[1:, c])]
    if (
        start is None
        and warmup_periods > 0
        and solver == "shooting"
        and order == 1
        and residual <= tolerance
        and np.any(_held_positions(contacts, held, warmed) != 0.0)  # slipped from rest
    ):
        # the orbit holds a contact stuck all along that slipped in the warm-up: its stuck
        # orbits form a family (where it sticks, a Jenkins slider's position or a Coulomb
        # contact's, is free), and Newton keeps the position the warm-up left. A run from
        # rest may slip on after the warm-up: follow it (_settle) to where the held
        # contacts stick for good, and shoot from there (that run's member of the family)
        def shoot(state):
            again = solve_from({"state": state}, requested)
            if not again.converged:
                return None
            # Newton's iterates may slide along the family where another contact slips (a
            # held Coulomb contact's position moved 1.9e-5 m beside a slipping Jenkins
            # one): where the held positions moved, march from the state instead
            moved = _held_positions(contacts, held, again.state["state"])
            moved -= _held_positions(contacts, held, state)
            if requested != "auto" or np.max(np.abs(moved)) <= tolerance * np.max(
                np.abs(again.amplitude)
            ):
                return again
            marched = solve_from({"state": state}, "marching")
            if not marched.converged:
                return again
            total = again.periods_integrated + marched.periods_integrated
            return replace(marched, periods_integrated=total)

        def no_slip_ahead(state, found):
            return _no_slip_ahead(plant, contacts, laws, held, state, found, base_phasor)

        settled, marched = _settle(run, warmed, held, shoot, no_slip_ahead)
        periods += marched
        if settled is not None:
            return replace(settled, periods_integrated=periods + settled.periods_integrated)
    x = result.displacement if result.displacement.ndim == 2 else result.displacement[:, None]
    t = result.time[:-1]
    first = 2.0 / t.size * (x[:-1] * np.exp(-1j * omega * t)[:, None]).sum(axis=0)
    energy = result.friction_dissipation
    energy = (energy[-1] - energy[0]) / record
    return SteadyState(
        omega=omega,
        converged=bool(residual <= tolerance),
        solver=solver,
        order=order,
        floquet_multiplier=multiplier,
        monodromy=monodromy,
        periods_integrated=periods,
        orbit_periods=record,
        residual=float(residual),
        amplitude=np.max(np.abs(x), axis=0),
        first_harmonic=first,
        receptance=_ratio(first, force_phasor),
        transmissibility=_ratio(first, base_phasor),
        stick_fraction=stats.stuck_fraction.copy(),
        stops_per_cycle=stats.stick_events / record,
        energy_per_cycle=np.atleast_1d(energy),
        orbit=result,
        state={
            "state": current,
            "omega": omega,
            "jacobian": jacobian if solver == "shooting" else None,
            "order": order,
            "monodromy_age": age,
            "multiplier_error": estimate_error,
            # Anderson's iteration found this orbit (it goes first at the next frequency)
            "anderson": accelerated and solver == "shooting",
            # where the record ends (an irregular response's window: where a stepped-sine
            # experiment would go on from)
            "end": _end(result, n),
        },
        version=__version__,
    )


def _held_positions(contacts, held, state) -> np.ndarray:
    """Where the contacts ``held`` stick in ``state``: a Jenkins contact's slider, a Coulomb
    contact's relative displacement (m)."""
    positions = []
    for c in held:
        contact = contacts[c]
        if isinstance(contact, Jenkins):
            positions.append(state[2][c])
        else:
            other = contact.other_dof
            ground = other is None or other < 0
            positions.append(state[0][contact.dof] - (0.0 if ground else state[0][other]))
    return np.array(positions, dtype=float)


def _settle(run, state, held, shoot, no_slip_ahead):
    """Follow the run from ``state`` period by period (at most SETTLE_PERIODS) to where the
    contacts ``held`` stick for good: after each slip, the orbit shot (``shoot``) from the
    start of the next period they stay stuck through is a candidate, accepted once
    ``no_slip_ahead`` proves that the run can not slip again (True), or, where it can not
    tell (None), after SETTLE_CONFIRM periods in a row without slip. Returns (the orbit or
    None, periods run)."""
    n = state[0].size
    found = None
    stuck_for = 0
    for marched in range(1, SETTLE_PERIODS + 1):
        period = run(state, 1)
        sticking = np.asarray(period.sticking).reshape(period.time.size, -1)
        if not np.all(sticking[1:, held]):
            found, stuck_for = None, 0  # slipped: where the contacts stick has moved
            state = _end(period, n)
            continue
        stuck_for += 1
        if found is None:
            found = shoot(state)
            if found is None:
                return None, marched
        verdict = no_slip_ahead(state, found)
        if verdict or (verdict is None and stuck_for >= SETTLE_CONFIRM):
            return found, marched
        state = _end(period, n)
    return found, SETTLE_PERIODS


def _no_slip_ahead(plant, contacts, laws, held, state, orbit, base_phasor):
    """Whether a run from ``state`` (a period's start, the contacts ``held`` stuck where
    ``orbit`` holds them) can never slip again: True where every contact is a held Jenkins
    contact under a constant normal force and a force excitation, and the transient's
    energy E (in the stuck structure's energy norm: x' Ks x / 2 + v' M v / 2, which a damped
    linear structure never gains) can not take any contact's friction force to its limit:
    kt sqrt(2 E r' Ks^-1 r) below mu_s N - max |f| on the orbit (Cauchy-Schwarz); False
    where it can; None where this can not be told (a law, a Coulomb contact, base motion,
    a contact slipping on the orbit, a free structure)."""
    from .metrics import _Linear  # the stuck structure's matrices

    if (
        len(held) != len(contacts)
        or np.isfinite(base_phasor)
        or not all(isinstance(c, Jenkins) for c in contacts)
        or not all(getattr(law, "constant", False) for law in laws)
    ):
        return None
    try:
        stuck = _Linear(plant, contacts, "force", 0, 0)
        factor = np.linalg.cholesky(stuck.stiffness)
    except (ParameterError, np.linalg.LinAlgError):
        return None
    orbit_start = orbit.orbit
    x = state[0] - np.atleast_1d(orbit_start.displacement[0])
    v = state[1] - np.atleast_1d(orbit_start.velocity[0])
    energy = 0.5 * x @ stuck.stiffness @ x + 0.5 * v @ stuck.mass @ v
    friction = np.asarray(orbit_start.friction_force).reshape(orbit_start.time.size, -1)
    normal = np.asarray(orbit_start.normal_force).reshape(orbit_start.time.size, -1)
    for c, contact in enumerate(contacts):
        row = np.zeros(x.size)
        row[contact.dof] = 1.0
        if contact.other_dof is not None and contact.other_dof >= 0:
            row[contact.other_dof] = -1.0
        flexibility = np.sum(np.linalg.solve(factor, row) ** 2)  # r' Ks^-1 r
        limit = contact.static_friction_coefficient * float(np.min(normal[:, c]))
        margin = limit - float(np.max(np.abs(friction[:, c])))
        reach = contact.tangential_stiffness * np.sqrt(2.0 * max(energy, 0.0) * flexibility)
        if not reach < margin:
            return False
    return True


def _anderson(period_map, z, current, mapped, scales, pack_z, unpack_z, tolerance):
    """Anderson-accelerated iteration of period_map from z (current's packed state, mapped
    its image): each new iterate is the image less the least-squares combination of the last
    ANDERSON_DEPTH changes of image and residual that best cancels the residual (in scaled
    units; Walker & Ni 2011, SIAM J. Numer. Anal. 49(4), "Anderson acceleration for
    fixed-point iterations", their type II with mixing 1). One map per iterate and no
    derivatives, so a kink between iterates costs a restart, not a misleading Jacobian.
    Returns the best iterate's (z, state, image, residual vector, residual): at most
    ANDERSON_MAPS maps, fewer where the residual falls below the tolerance or has not set a
    new best for ANDERSON_STALL maps. A SimulationError of a trial ends it."""
    image = pack_z(mapped)
    change = (image - z) / scales
    residual = float(np.max(np.abs(change)))
    best = (z, current, mapped, image - z, residual)
    # differences of scaled residuals and of scaled images, oldest first (the arithmetic
    # shared with kernel.anderson: linalg.anderson_push, anderson_iterate)
    changes = np.empty((ANDERSON_DEPTH, z.size))
    images = np.empty((ANDERSON_DEPTH, z.size))
    count = 0
    previous = None
    stalled = 0
    for _ in range(ANDERSON_MAPS):
        if residual <= tolerance or stalled >= ANDERSON_STALL:
            break
        scaled_image = image / scales
        if previous is not None:
            count = anderson_push(changes, images, count, change, scaled_image, *previous)
        previous = (change, scaled_image)
        if count:
            trial_z = np.empty(z.size)
            anderson_iterate(changes, images, count, change, scaled_image, scales, NEUTRAL, trial_z)
        else:
            trial_z = image
        # the discrete law memory rides along from the latest image, as in marching
        trial = unpack_z(trial_z, mapped)
        try:
            trial_mapped = period_map(trial)
        except SimulationError:
            break
        trial_image = pack_z(trial_mapped)
        trial_change = (trial_image - trial_z) / scales
        trial_residual = float(np.max(np.abs(trial_change)))
        if not np.isfinite(trial_residual):
            break
        if trial_residual > ANDERSON_RESTART * residual:
            count, previous = 0, None
        z, current, mapped = trial_z, trial, trial_mapped
        image, change, residual = trial_image, trial_change, trial_residual
        if residual < best[4]:
            best, stalled = (z, current, mapped, image - z, residual), 0
        else:
            stalled += 1
    return best


def _compiled_anderson(loops, z, current, mapped, scales, indices, tolerance):
    """_anderson in one compiled call (kernel.anderson, the same steps; loops: the prepared
    problem's compiled_loops): (the best iterate's z, state, image, residual vector,
    residual), the maps taken and the status of a failed one (0: none)."""
    kernel, problem = loops
    z = np.array(z, dtype=float)
    current = tuple(np.array(a, dtype=float) for a in current)
    mapped = tuple(np.array(a, dtype=float) for a in mapped)
    numbers = np.array([np.inf])
    counts = np.zeros(2, dtype=np.int64)
    limits = (
        float(tolerance),
        float(ANDERSON_MAPS),
        float(ANDERSON_DEPTH),
        float(ANDERSON_STALL),
        float(ANDERSON_RESTART),
        float(NEUTRAL),
    )
    kernel.anderson(problem, z, current, mapped, scales, indices, limits, numbers, counts)
    return (z, current, mapped, None, float(numbers[0])), int(counts[0]), int(counts[1])


def _ratio(first: np.ndarray, phasor: complex) -> np.ndarray:
    """first / phasor, NaN where the excitation has no such input (phasor NaN)."""
    if np.isnan(phasor):
        return np.full(first.shape, complex(np.nan, np.nan))
    return first / phasor


def _with_image_discrete(current, mapped, discrete):
    """current with its discrete law memory (the entries `discrete`) taken from mapped, its
    image; None where they already agree."""
    if np.array_equal(current[3][discrete], mapped[3][discrete]):
        return None
    law_state = np.array(current[3], dtype=float, copy=True)
    law_state[discrete] = mapped[3][discrete]
    return (current[0], current[1], current[2], law_state)


def _end(result, n) -> tuple:
    """(x, v, slider positions, law state) at the end of a run's result."""
    final = result.final_state
    return (
        final["y"][:n].copy(),
        final["y"][n : 2 * n].copy(),
        final["slider_position"].copy(),
        final["law_state"].copy(),
    )


def _returns_after(result, z, scales, order, steps_per_period, n, tolerance) -> int:
    """The fewest periods k (a divisor of order) after which the orbit run's x and v come
    back to z's to within the tolerance (scaled as the residual); order if none does. A
    necessary condition only: the caller confirms on the whole of z."""
    x = result.displacement.reshape(result.time.size, -1)
    v = result.velocity.reshape(result.time.size, -1)
    for k in range(1, order):
        if order % k:
            continue
        row = k * steps_per_period
        change = np.concatenate((x[row] - z[:n], v[row] - z[n : 2 * n])) / scales[: 2 * n]
        if np.max(np.abs(change)) <= tolerance:
            return k
    return order


def _compiled_newton(
    loops, z, current, mapped, residual_vector, scales, jacobian, indices, limits, numbers, counts
):
    """steady_state's Newton loop in one compiled call (kernel.newton; loops: the prepared
    problem's compiled_loops): (code, z, current, mapped, residual_vector, jacobian or None,
    (residual, departure), (newton, periods, fresh, age, from_iterate), the finite-difference
    Jacobian taken in the loop or None)."""
    kernel, problem = loops
    size = z.size
    z = z.copy()
    current = tuple(np.array(a, dtype=float) for a in current)
    mapped = tuple(np.array(a, dtype=float) for a in mapped)
    residual_vector = residual_vector.copy()
    matrix = np.zeros((size, size)) if jacobian is None else np.array(jacobian, dtype=float)
    numbers = np.array(numbers, dtype=float)
    counts = np.array([*counts, jacobian is not None, 0], dtype=np.int64)
    differentiated = np.empty((size, size))
    code = kernel.newton(
        problem,
        z,
        current,
        mapped,
        residual_vector,
        scales,
        matrix,
        indices,
        tuple(float(value) for value in limits),
        numbers,
        counts,
        differentiated,
    )
    newton, periods, fresh, age, from_iterate, has_jacobian, in_loop = counts.tolist()
    return (
        code,
        z,
        current,
        mapped,
        residual_vector,
        matrix if has_jacobian else None,
        tuple(numbers.tolist()),
        (newton, periods, fresh, age, from_iterate),
        differentiated if in_loop else None,
    )


def _compiled_march(
    loops, current, mapped, z, mapped_z, recent, memory, sliders, scales, limits, loop
):
    """steady_state's marching loop from this point in one compiled call (kernel.march;
    loops: the prepared problem's compiled_loops): (code, current, mapped, z, mapped_z,
    (residual, best, last), (periods, best_at, filled, order, status))."""
    kernel, problem = loops
    residual, best, last, periods, best_at, filled = loop
    tolerance, max_periods, stagnation_periods = limits
    current = tuple(np.array(a, dtype=float) for a in current)
    mapped = tuple(np.array(a, dtype=float) for a in mapped)
    z, mapped_z = z.copy(), mapped_z.copy()
    numbers = np.array([residual, best, last], dtype=float)
    counts = np.array([periods, best_at, filled, 1, 0], dtype=np.int64)
    code = kernel.march(
        problem,
        current,
        mapped,
        z,
        mapped_z,
        recent,
        (sliders, *memory),
        scales,
        float(tolerance),
        int(max_periods),
        int(stagnation_periods),
        numbers,
        counts,
    )
    return code, current, mapped, z, mapped_z, tuple(numbers.tolist()), tuple(counts.tolist())


def _largest_multiplier(jacobian) -> float:
    """Largest |eigenvalue| of a monodromy, leaving out eigenvalues 1 (to within NEUTRAL):
    memory the law never changes, or a family of orbits."""
    return float(largest_moving_eigenvalue(np.ascontiguousarray(jacobian), NEUTRAL))


def _secant(current, previous, omega_current, omega, pack_z, unpack_z, discrete):
    """The orbit extrapolated linearly from two neighbours (omega_previous, omega_current)
    to omega; the neighbour itself where their discrete memory (the law state entries
    `discrete`) differs."""
    before = tuple(np.asarray(a, dtype=float) for a in previous["state"])
    omega_before = float(previous["omega"])
    if omega_before == omega_current or any(
        a.shape != b.shape for a, b in zip(before, current, strict=True)
    ):
        return current
    z1, z0 = pack_z(current), pack_z(before)
    if not np.array_equal(before[3][discrete], current[3][discrete]):
        return current  # the laws' discrete memory (peak direction, start flags) differs
    ratio = (omega - omega_current) / (omega_current - omega_before)
    return unpack_z(z1 + ratio * (z1 - z0), current)


def _rest_scale(plant, contacts, excitation, omega) -> float:
    """REST_SCALE times the forcing's own displacement scale (m): the harmonic forces over
    the stiffest the structure can be at omega (largest spring, every Jenkins spring stuck,
    largest mass times omega^2, largest dashpot times omega), plus the support's amplitude.
    Below every response the forcing can drive, it measures an orbit at rest."""
    harmonics, _, base = split_excitation(excitation)
    force = sum(h.amplitude for h in harmonics)
    stiffest = (
        _largest(plant, "stiffness")
        + sum(getattr(c, "tangential_stiffness", 0.0) for c in contacts)
        + float(np.max(np.diag(plant.mass_matrix()))) * omega**2
        + _largest(plant, "damping") * omega
    )
    return REST_SCALE * (force / stiffest + (base.amplitude if base else 0.0))


def _scales(z, mapped, n, omega, contacts, laws, continuous, jenkins, plant, rest) -> np.ndarray:
    """Scale of each entry of z for the residual: displacements and sliders by the largest
    displacement (at least rest, see _rest_scale), velocities and rates by omega times it,
    normal forces (actuator output) by the force that slips a contact at that
    displacement."""
    scale_x = max(np.max(np.abs(np.concatenate([z[:n], mapped[:n]]))), rest, 1e-300)
    scale_v = max(np.max(np.abs(z[n : 2 * n])), omega * scale_x, 1e-300)
    scales = np.full(z.size, scale_x)
    scales[n : 2 * n] = scale_v
    stiffness = _largest(plant, "stiffness")
    offset = 2 * n + len(jenkins)
    for k, (c, i) in enumerate(continuous):
        if i == 4:  # actuator output (normal force)
            kt = getattr(contacts[c], "tangential_stiffness", 0.0)
            mu = contacts[c].friction_coefficient
            slip = max(stiffness, kt) * scale_x / (mu if mu > 0.0 else 1.0)
            scales[offset + k] = max(abs(z[offset + k]), abs(mapped[offset + k]), slip, 1e-300)
        elif i == 5:  # previous rate
            scales[offset + k] = scale_v
    return scales


def _largest(plant, attribute: str) -> float:
    """The plant's largest spring (N/m) or dashpot (N s/m): of its elements, or the largest
    diagonal entry of a matrix plant's K or C."""
    if hasattr(plant, "elements"):
        return max([getattr(e, attribute) for e in plant.elements] + [0.0])
    return max(float(np.max(np.diag(getattr(plant, attribute)))), 0.0)
