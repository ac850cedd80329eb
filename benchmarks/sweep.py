"""Sweep speed: shooting against time marching, and per point against a scipy stepped sine.

Run:  python benchmarks/sweep.py [--frequencies 400] [--points 6] [--steps-per-period 800]

1. The set of Coelho et al. Fig. 6 (passive N = 0 and cases A-D, the placeholder rig of the
   study, its laws sampled --steps-per-period times a period, by default as the study does)
   swept over --frequencies frequencies from 0.5 to 2 omega_n, in this process (jobs=1):
   fricdamp.frequency_sweep with solver="auto" (shooting, marching only where shooting fails
   or finds an unstable orbit) against solver="marching" (iterating the period map, in one
   compiled loop, until the cycle-to-cycle change is below the same tolerance, 1e-10; auto's
   fallback marches the same way), both continued from the
   previous frequency's orbit with the same secant predictor. Printed: time, converged
   points, and the time (of the steady_state calls, timed one by one) on the points both
   solvers converge, where the ratio is the target's (>= 10); the totals include the points
   where neither finds a periodic orbit (both march until the change stagnates). Last, the
   periods each solver integrated on the points both converge, priced at each law's
   compiled cost per period (kernel.final_states, measured here): the ratio those periods
   would allow with no per-point work at all; and the ceiling of any solver that marches
   where shooting (Newton, then Anderson's iteration) fails: the points auto solved by
   shooting free (then at one period each, the orbit itself; then at 2 + z.size each, the
   fewest periods of a point whose orbit gets a finite-difference monodromy), those where
   it marched at marching's own priced periods.
2. Per frequency point against a stepped-sine sweep built on the scipy events reference of
   benchmarks/scipy_reference.py (Coulomb contact, which that reference supports): at each of
   --points frequencies scipy integrates from rest for 10, 20, 40, ... periods until the
   displacement at the last two period ends agrees to 1e-8 of the amplitude (looser than
   fricdamp's 1e-10); fricdamp.steady_state solves the same point. Printed: time per point and
   ratio (target >= 100).
"""

from __future__ import annotations

import argparse
import inspect
import time

import numpy as np
from scipy_reference import simulate_reference

import fricdamp as fd
from fricdamp.analysis import sweep as _sweep_module
from fricdamp.sim import prepare
from fricdamp.studies import coelho2014
from fricdamp.studies.coelho2014 import Rig, laws

#: the study's own steps (and law samples) per period, the Fig. 6 set's default here
STUDY_STEPS = inspect.signature(coelho2014.run).parameters["steps_per_period"].default


def fig6_set(n_frequencies: int, steps_per_period: int = STUDY_STEPS) -> None:
    rig = Rig()
    omegas = np.linspace(0.5, 2.0, n_frequencies) * rig.natural_frequency
    totals = {"auto": 0.0, "marching": 0.0}
    both_totals = {"auto": 0.0, "marching": 0.0}
    print(
        f"1. Fig. 6 set, {n_frequencies} frequencies per law, {steps_per_period} steps (law "
        "samples) per period, jobs = 1"
    )
    # compile (or load from numba's cache) everything both solvers call, for every law of
    # the set, before timing: a short sweep each, so that the continuation's paths (a
    # neighbour's Jacobian, the secant predictor) compile too (with a cold cache the
    # passive sweep, the first timed, once included 10-16 s of compilation)
    for law in laws(rig).values():
        for solver in ("auto", "marching"):
            fd.frequency_sweep(
                rig.plant,
                rig.contact,
                law,
                omegas[:4],
                force_amplitude=rig.force_amplitude,
                jobs=1,
                progress=False,
                solver=solver,
                steps_per_period=steps_per_period,
            )
    priced = {"auto": 0.0, "marching": 0.0}  # periods on the points both converge, priced
    # marching's periods, priced, on the points both converge where auto marched too (its
    # shooting failed or found an unstable orbit; NaN multiplier): what those points cost any
    # solver that marches where shooting fails, if its shooting points cost nothing at all
    fallback_priced = 0.0
    shot_points = 0.0  # one period, priced, per point auto solved by shooting
    # 2 + z.size periods, priced, per point auto solved by shooting: the fewest a shot point
    # costs where its orbit's monodromy is a finite-difference one (one map to see the
    # residual at the orbit, z.size perturbed maps, the orbit's record)
    differentiated_points = 0.0
    for name, law in laws(rig).items():
        cost = _period_cost(rig, law, steps_per_period)
        line = [f"   {name:12s}"]
        runs = {}
        for solver in ("auto", "marching"):
            point_times = _timed_points()
            start = time.perf_counter()
            sweep = fd.frequency_sweep(
                rig.plant,
                rig.contact,
                law,
                omegas,
                force_amplitude=rig.force_amplitude,
                jobs=1,
                progress=False,
                solver=solver,
                steps_per_period=steps_per_period,
            )
            elapsed = time.perf_counter() - start
            _sweep_module.steady_state = fd.steady_state
            totals[solver] += elapsed
            runs[solver] = (sweep, np.array(point_times))
            line.append(
                f"{solver}: {elapsed:6.2f} s ({int(sweep.converged.sum())}/{omegas.size} converged)"
            )
        both = runs["auto"][0].converged & runs["marching"][0].converged
        spent = {solver: float(runs[solver][1][both].sum()) for solver in runs}
        for solver in runs:
            both_totals[solver] += spent[solver]
            priced[solver] += cost * int(runs[solver][0].periods_integrated[both].sum())
        marched = both & np.isnan(runs["auto"][0].floquet_multiplier)
        fallback_priced += cost * int(runs["marching"][0].periods_integrated[marched].sum())
        shot_points += cost * int((both & ~marched).sum())
        differentiated_points += cost * (2 + _z_size(law)) * int((both & ~marched).sum())
        line.append(
            f"| both converged ({int(both.sum())}): auto {spent['auto']:5.2f} s, marching "
            f"{spent['marching']:5.2f} s, {spent['marching'] / spent['auto']:4.1f}x"
        )
        print("  ".join(line))
    print(
        f"   all laws: auto {totals['auto']:.1f} s, marching {totals['marching']:.1f} s, "
        f"ratio {totals['marching'] / totals['auto']:.1f}x (every point, those without a "
        "periodic orbit included)"
    )
    print(
        f"   points both solvers converge: auto {both_totals['auto']:.1f} s, marching "
        f"{both_totals['marching']:.1f} s, ratio "
        f"{both_totals['marching'] / both_totals['auto']:.1f}x (target >= 10)"
    )
    print(
        f"   the same points' periods priced at each law's compiled cost per period (no "
        f"per-point work at all): auto {priced['auto']:.2f} s, marching "
        f"{priced['marching']:.2f} s, ratio {priced['marching'] / priced['auto']:.1f}x (the "
        "ratio these periods allow)"
    )
    print(
        f"   ceiling for shooting that marches where it fails: the points auto shot free, "
        f"those it marched at marching's own priced periods ({fallback_priced:.2f} s): "
        f"ratio {priced['marching'] / fallback_priced:.1f}x; with one period for each shot "
        f"point (the orbit itself, {shot_points:.2f} s): "
        f"{priced['marching'] / (fallback_priced + shot_points):.1f}x; with 2 + z.size "
        f"periods for each (a finite-difference monodromy at every orbit and no other map, "
        f"{differentiated_points:.2f} s): "
        f"{priced['marching'] / (fallback_priced + differentiated_points):.1f}x"
    )


def _period_cost(rig, law, steps_per_period) -> float:
    """Seconds per period of the compiled loop for this law (kernel.final_states over 200
    copies of the orbit at omega_n, best of 5): what one period of either solver costs."""
    omega = rig.natural_frequency
    excitation = fd.Harmonic(rig.force_amplitude, omega)
    orbit = fd.steady_state(
        rig.plant,
        rig.contact,
        law,
        excitation,
        solver="marching",
        steps_per_period=steps_per_period,
    )
    period = 2 * np.pi / omega
    problem = prepare(
        rig.plant, rig.contact, law, excitation, dt=period / steps_per_period, duration=period
    )
    rows = [np.repeat(np.atleast_1d(a)[None], 200, axis=0) for a in orbit.state["state"]]
    best = np.inf
    for _ in range(5):
        copies = [a.copy() for a in rows]
        start = time.perf_counter()
        problem.final_states(*copies)
        best = min(best, time.perf_counter() - start)
    return best / 200


def _z_size(law) -> int:
    """Size of shooting's state z on the study's rig (one dof, one Jenkins contact): x, v,
    the slider, and the law's continuous memory."""
    size = len(law.initial_state())
    memory = law.continuous_state
    return 3 + (size if memory is None else sum(1 for i in memory if i < size))


def _timed_points() -> list:
    """Time each frequency point of the next sweep (its steady_state call), in order."""
    times: list = []

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fd.steady_state(*args, **kwargs)
        finally:
            times.append(time.perf_counter() - start)

    _sweep_module.steady_state = timed
    return times


def per_point(points: int) -> None:
    mass, stiffness, damping, slip, force = 1.0, (2 * np.pi) ** 2, 0.1, 0.3, 1.0
    plant = fd.Oscillator(mass, stiffness, damping)
    omegas = np.linspace(0.6, 1.6, points) * 2 * np.pi
    print(
        f"2. per point, Coulomb oscillator (m = 1, k = (2 pi)^2, c = 0.1, mu N = 0.3, "
        f"F0 = 1), {points} frequencies"
    )
    for solver in ("auto", "marching"):  # compiled before timing
        fd.steady_state(
            plant, fd.Coulomb(1.0), fd.laws.Passive(slip), fd.Harmonic(force, 5.0), solver=solver
        )
    t_fd = t_sp = 0.0
    for omega in omegas:
        period = 2 * np.pi / omega
        start = time.perf_counter()
        ss = fd.steady_state(
            plant, fd.Coulomb(1.0), fd.laws.Passive(slip), fd.Harmonic(force, omega)
        )
        t_fd += time.perf_counter() - start
        start = time.perf_counter()
        periods = 10
        while True:
            ends = np.arange(periods + 1) * period
            x, _ = simulate_reference(
                mass,
                stiffness,
                damping,
                slip,
                force,
                omega,
                periods * period,
                ends,
                rtol=1e-10,
                atol=1e-12,
            )
            if abs(x[-1] - x[-2]) <= 1e-8 * ss.amplitude[0] or periods >= 2560:
                break
            periods *= 2
        t_sp += time.perf_counter() - start
        agree = abs(x[-1] - ss.orbit.displacement[0]) / ss.amplitude[0]
        print(
            f"   omega/2pi = {omega / 2 / np.pi:5.2f} Hz: fricdamp {ss.periods_integrated:4d} "
            f"periods, scipy {periods:5d} periods, difference {agree:.1e} of the amplitude"
        )
    print(
        f"   per point: fricdamp {t_fd / points * 1e3:.1f} ms, scipy stepped sine "
        f"{t_sp / points * 1e3:.1f} ms, ratio {t_sp / t_fd:.0f}x"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frequencies", type=int, default=400)
    parser.add_argument("--points", type=int, default=6)
    parser.add_argument(
        "--steps-per-period",
        type=int,
        default=STUDY_STEPS,
        help=f"steps (and law samples) per period in the Fig. 6 set (the study's: {STUDY_STEPS})",
    )
    args = parser.parse_args()
    print(f"fricdamp {fd.__version__}\n")
    per_point(args.points)
    print()
    fig6_set(args.frequencies, args.steps_per_period)


if __name__ == "__main__":
    main()
