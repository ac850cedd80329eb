"""Design search speed: fricdamp.optimise against a dense grid of the same sweeps.

Run:  python benchmarks/optimise.py [--grids 17 65 257 513]

The optimal passive normal force of the Coelho placeholder rig (the resonance peak over
0.5-2.5 omega_n, 81 frequencies at 100 samples a period, N in 0.1-50 N): fd.optimise
(a 5-value scan, then Nelder-Mead) against fd.parameter_study over log-spaced grids of
--grids values in the same bounds, every sweep in this process (jobs = 1). Printed: each
one's time, sweeps and least peak, and the first grid whose least peak comes within
1e-4 of the search's (the accuracy a grid needs to match it), with the ratio of the
times. The grid's least peak is a point of the grid, the search's a point it evaluated:
both are sweeps of the same model.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fricdamp as fd
from fricdamp.studies.coelho2014 import Rig

BOUNDS = (0.1, 50.0)  # N


def main(grids) -> None:
    rig = Rig()
    omegas = np.linspace(0.5, 2.5, 81) * rig.natural_frequency
    options = {"force_amplitude": 1.0, "progress": False, "jobs": 1, "steps_per_period": 100}
    model = (rig.plant, rig.contact, fd.laws.Passive(1.0))
    fd.frequency_sweep(*model, omegas[:3], **options)  # compilation, outside the timing
    start = time.perf_counter()
    found = fd.optimise(
        *model, omegas, bounds={"law.normal_force": BOUNDS}, scan=5, max_evaluations=60, **options
    )
    searched = time.perf_counter() - start
    best = found.best_metrics["peak_receptance"]
    print(
        f"optimise: {searched:6.2f} s, {found.runs:4d} sweeps, least peak {best:.6e} m/N at "
        f"N = {found.best['law.normal_force']:.4f} N ({found.message})"
    )
    matched = None
    for count in grids:
        forces = list(np.geomspace(*BOUNDS, count))
        start = time.perf_counter()
        study = fd.parameter_study(*model, omegas, grid={"law.normal_force": forces}, **options)
        elapsed = time.perf_counter() - start
        least = int(np.nanargmin(study.peak_receptance))
        peak = float(study.peak_receptance[least])
        close = peak <= best * (1.0 + 1e-4)
        print(
            f"grid {count:4d}: {elapsed:6.2f} s, {count + 1:4d} sweeps, least peak {peak:.6e} m/N "
            f"at N = {forces[least]:.4f} N{'  (within 1e-4 of the search)' if close else ''}"
        )
        if close and matched is None:
            matched = (count, elapsed)
    if matched is None:
        print(f"no grid up to {max(grids)} values comes within 1e-4 of the search")
    else:
        count, elapsed = matched
        print(f"ratio: the {count}-value grid takes {elapsed / searched:.1f}x the search's time")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[17, 65, 257, 513])
    main(parser.parse_args().grids)
