"""Parameter-study speed: fricdamp.parameter_study against the loop a user would write.

Run:  python benchmarks/study.py [--gains 6] [--etas 6] [--frequencies 20] [--jobs 2]

Case C of the Coelho study's placeholder rig over a grid of gains (0.5-8 x kt / (2 mu)) and
boundary layers (1e-3-1e-1 m/s), --frequencies frequencies over 0.5-2 omega_n at the default
100 samples a period, in this process:

1. fricdamp.parameter_study(..., jobs=--jobs): the combinations on a process pool, each
   sweep serial, plus the free damper's sweep;
2. the same study with jobs=1 (no pool);
3. the loop a user would write: frequency_sweep(..., jobs=--jobs) per combination (each
   sweep split into frequency blocks on a pool of its own), plus the free damper's.

All three give the same metrics where their sweeps are serial (1 and 2: checked, bit for
bit); the loop's block-parallel sweeps start their second blocks from rest, so its
receptances may differ where orbits coexist. Printed: each time and the ratios.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fricdamp as fd
from fricdamp.studies.coelho2014 import Rig


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gains", type=int, default=6)
    parser.add_argument("--etas", type=int, default=6)
    parser.add_argument("--frequencies", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    rig = Rig()
    case_a_gain = rig.contact.tangential_stiffness / (2 * rig.friction_coefficient)
    grid = {
        "law.gain": list(np.geomspace(0.5, 8.0, args.gains) * case_a_gain),
        "law.eta": list(np.geomspace(1e-3, 1e-1, args.etas)),
    }
    omegas = np.linspace(0.5, 2.0, args.frequencies) * rig.natural_frequency
    base = (rig.plant, rig.contact, fd.laws.BoundaryLayer(gain=case_a_gain, eta=1e-3), omegas)
    options = {"force_amplitude": rig.force_amplitude, "progress": False}
    combinations = args.gains * args.etas
    print(
        f"fricdamp {fd.__version__}: case C, {args.gains} gains x {args.etas} boundary layers "
        f"= {combinations} sweeps of {args.frequencies} frequencies (and the free damper's)"
    )
    # compile (or load from numba's cache) before timing
    fd.parameter_study(*base[:3], omegas[:2], grid={"law.gain": [case_a_gain]}, jobs=1, **options)

    start = time.perf_counter()
    pooled = fd.parameter_study(*base, grid=grid, jobs=args.jobs, **options)
    t_pooled = time.perf_counter() - start
    start = time.perf_counter()
    serial = fd.parameter_study(*base, grid=grid, jobs=1, **options)
    t_serial = time.perf_counter() - start
    assert np.array_equal(pooled.peak_reduction, serial.peak_reduction, equal_nan=True)

    start = time.perf_counter()
    free = fd.frequency_sweep(
        rig.plant, rig.contact, fd.laws.Passive(0.0), omegas, jobs=args.jobs, **options
    )
    loop = [
        fd.analysis.peak_reduction(
            fd.frequency_sweep(
                rig.plant,
                rig.contact,
                fd.laws.BoundaryLayer(gain=gain, eta=eta),
                omegas,
                jobs=args.jobs,
                **options,
            ),
            free,
        )
        for gain in grid["law.gain"]
        for eta in grid["law.eta"]
    ]
    t_loop = time.perf_counter() - start
    differ = int(np.sum(~np.isclose(loop, pooled.peak_reduction, rtol=1e-9)))
    points = (combinations + 1) * args.frequencies
    print(
        f"   parameter_study, jobs={args.jobs}: {t_pooled:6.2f} s "
        f"({t_pooled / points * 1e3:.2f} ms a point)"
    )
    print(
        f"   parameter_study, jobs=1: {t_serial:6.2f} s (pool speed-up "
        f"{t_serial / t_pooled:.2f}x on {args.jobs} processes)"
    )
    print(
        f"   loop of frequency_sweep(jobs={args.jobs}): {t_loop:6.2f} s (parameter_study "
        f"{t_loop / t_pooled:.2f}x faster; {differ} of {combinations} peak reductions differ "
        "beyond 1e-9, block-parallel sweeps starting from rest)"
    )


if __name__ == "__main__":
    main()
