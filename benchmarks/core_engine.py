"""Core-engine speed: fricdamp against a scipy events reference and a hand-written ceiling.

Run:  python benchmarks/core_engine.py [--repeats N]

Problems (issue 2, section 6): m = 1, k = (2 pi)^2, Coulomb contact, force 1.0 cos(omega t),
100 s from rest:
  stops     c = 0.1, mu N = 0.5, omega = pi        (the mass stops twice a cycle)
  no-stops  c = 0,   mu N = 0.1, omega = 0.8 2 pi  (continuous motion)

Printed, per problem:
  * accuracy of fricdamp (exact method, dt = T/50) and of the scipy reference at several
    tolerances, as the largest displacement error at the fricdamp sample times against a
    scipy run at rtol = 1e-13 (DOP853) taken as the exact answer;
  * speed per run: scipy at the loosest tolerance that is at least as accurate as fricdamp,
    divided by fricdamp's time (target >= 300), with fricdamp saving every step of T/50,
    and of T/20 (the exact method is exact at any step; the step only sets the output grid);
  * throughput (steps per second) of fricdamp's compiled loop over that of a minimal
    hand-written numba loop doing the same arithmetic (ceiling.py), with dt = 1e-4 s
    (1e6 steps), both saving every step (target >= 0.5).
Timings are the best of --repeats runs (10 times as many for the short fricdamp runs) in this
process, after a warm-up (compilation).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from ceiling import run_ceiling
from problems import DURATION, MASS, PROBLEMS, STIFFNESS, fricdamp_args
from scipy_reference import simulate_reference

import fricdamp as fd


def best_time(function, repeats):
    times = []
    result = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"fricdamp {fd.__version__}; best of {args.repeats} runs each\n")
    for name, p in PROBLEMS.items():
        period = 2 * np.pi / p["omega"]
        dt = period / 50
        problem = fricdamp_args(name)

        # fresh model objects every run, so the timing includes building the step matrices
        # (repeated runs of the very same objects would reuse them)
        def run_fricdamp(name=name, dt=dt):
            return fd.simulate(*fricdamp_args(name), dt=dt, duration=DURATION)

        run_fricdamp()  # warm-up
        t_fd, result = best_time(run_fricdamp, 10 * args.repeats)
        samples = result.time

        def run_scipy(rtol, atol, samples=samples, p=p):
            return simulate_reference(
                MASS,
                STIFFNESS,
                p["damping"],
                p["slip_force"],
                1.0,
                p["omega"],
                DURATION,
                samples,
                rtol=rtol,
                atol=atol,
            )

        truth, _ = run_scipy(1e-13, 1e-15)
        error_fd = np.max(np.abs(result.displacement - truth))
        print(
            f"[{name}] {samples.size - 1} steps of T/50; fricdamp exact: {t_fd * 1e3:.2f} ms, "
            f"max error {error_fd:.2e} m (stops: {result.statistics.stick_events[0]})"
        )
        chosen = None
        for rtol in (1e-8, 1e-10, 1e-11, 1e-12, 1e-13):
            t_sp, (x, restarts) = best_time(
                lambda r=rtol: run_scipy(r, r * 1e-2), 1 if rtol < 1e-12 else args.repeats
            )
            error = np.max(np.abs(x - truth)) if rtol != 1e-13 else 0.0
            mark = ""
            if chosen is None and (error <= error_fd or rtol == 1e-13):
                chosen = (rtol, t_sp)
                mark = "  <- at least as accurate as fricdamp"
            label = f"{error:.2e}" if rtol != 1e-13 else "(reference)"
            print(
                f"   scipy DOP853 rtol {rtol:.0e}: {t_sp * 1e3:9.1f} ms, error {label}, "
                f"{restarts} restarts{mark}"
            )
        print(f"   speed-up per run at T/50: {chosen[1] / t_fd:.0f}x (scipy rtol {chosen[0]:.0e})")
        # the exact method's accuracy does not depend on the step: a coarser output grid
        coarse = period / 20

        def run_coarse(name=name, coarse=coarse):
            return fd.simulate(*fricdamp_args(name), dt=coarse, duration=DURATION)

        run_coarse()
        t_coarse, result_coarse = best_time(run_coarse, 10 * args.repeats)
        truth_coarse, _ = run_scipy(1e-13, 1e-15, samples=result_coarse.time)
        error_coarse = np.max(np.abs(result_coarse.displacement - truth_coarse))
        print(
            f"   at T/20 ({result_coarse.time.size - 1} steps): {t_coarse * 1e3:.2f} ms, max error "
            f"{error_coarse:.2e} m, speed-up {chosen[1] / t_coarse:.0f}x"
        )

        # throughput against the ceiling
        dt_fine = 1e-4
        n_steps = int(round(DURATION / dt_fine))

        def run_fine(problem=problem, dt_fine=dt_fine):
            return fd.simulate(*problem, dt=dt_fine, duration=DURATION)

        def run_top(problem=problem, p=p, dt_fine=dt_fine):
            return run_ceiling(problem[0], p["slip_force"], p["omega"], dt_fine, DURATION)

        run_fine()
        run_top()
        t_fine, fine = best_time(run_fine, args.repeats)
        t_top, (x_top, _) = best_time(run_top, args.repeats)
        same = np.max(np.abs(fine.displacement - x_top))
        print(
            f"   throughput: fricdamp {n_steps / t_fine / 1e6:.2f} M steps/s, ceiling "
            f"{n_steps / t_top / 1e6:.2f} M steps/s, ratio {t_top / t_fine:.2f} "
            f"(results differ by {same:.1e} m)\n"
        )


if __name__ == "__main__":
    main()
