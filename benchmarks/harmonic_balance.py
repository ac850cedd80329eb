"""Harmonic balance against the exact steady state: time and accuracy per harmonic count.

Run:  python benchmarks/harmonic_balance.py [--frequencies 200] [--normal-force 2.0]

The placeholder rig of the Coelho study (m = 1 kg, k = 2.5e4 N/m, zeta = 0.01, Jenkins
damper mu = 0.2, kt = 5e4 N/m) with a constant normal force, swept over 0.5-2 omega_n at
F0 = 1 N, in this process: fricdamp.frequency_sweep (exact shooting, jobs = 1, 400 steps a
period) is the baseline; fricdamp.analysis.harmonic_balance with H = 1, 3, 7 and 15
harmonics (the default grid bracketing the loop's transitions) is timed against it, and
its receptance compared with the exact one (largest relative difference over the sweep).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fricdamp as fd
from fricdamp.analysis import harmonic_balance


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frequencies", type=int, default=200)
    parser.add_argument("--normal-force", type=float, default=2.0)
    args = parser.parse_args()
    plant = fd.Oscillator.from_damping_ratio(1.0, 2.5e4, 0.01)
    damper = fd.Jenkins(0.2, 5e4)
    omegas = np.linspace(0.5, 2.0, args.frequencies) * np.sqrt(2.5e4)
    options = dict(force_amplitude=1.0, jobs=1, progress=False, steps_per_period=400)
    # compile (or load) before timing
    fd.frequency_sweep(plant, damper, fd.laws.Passive(args.normal_force), omegas[:3], **options)
    start = time.perf_counter()
    exact = fd.frequency_sweep(plant, damper, fd.laws.Passive(args.normal_force), omegas, **options)
    baseline = time.perf_counter() - start
    print(f"fricdamp {fd.__version__}: {args.frequencies} frequencies, N = {args.normal_force} N")
    print(
        f"   exact steady states (shooting, 400 steps a period): {baseline:.2f} s, "
        f"{int(exact.converged.sum())} converged"
    )
    for harmonics in (1, 3, 7, 15):
        start = time.perf_counter()
        balance = harmonic_balance(
            plant,
            damper,
            args.normal_force,
            omegas,
            force_amplitude=1.0,
            harmonics=harmonics,
        )
        elapsed = time.perf_counter() - start
        error = np.max(np.abs(balance.receptance / exact.receptance - 1))
        print(
            f"   harmonic balance H = {harmonics:2d} (grid {balance.samples}): {elapsed:.2f} s "
            f"(exact / balance time {baseline / elapsed:4.2f}), receptance within {error:.1e} "
            f"of the exact ({int(balance.converged.sum())} converged)"
        )


if __name__ == "__main__":
    main()
