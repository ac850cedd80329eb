"""Time-history study speed: fricdamp.time_history_study against the loop a user would write.

Run:  python benchmarks/time_history.py [--gains 6] [--etas 6] [--records 3] [--jobs 2]

The frame of examples/seismic.py (1000 kg, 2 Hz; a case-C Jenkins brace) over a grid of
gains and boundary layers, each under --records synthetic accelerograms (20 s, dt = 2 ms:
10 000 steps a run), in this process:

1. fricdamp.time_history_study(..., jobs=--jobs): the runs on a process pool, each reduced
   to its figures in its worker;
2. the same study with jobs=1;
3. the loop a user would write: fricdamp.simulate per combination and record, keeping each
   SimulationResult, and the same figures computed from it afterwards (peak drift here).

1 and 2 give the same figures (checked, bit for bit), and 3 the same peak drifts. Printed:
each time, the time per run and the ratios.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

import fricdamp as fd

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gains", type=int, default=6)
    parser.add_argument("--etas", type=int, default=6)
    parser.add_argument("--records", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    spec = importlib.util.spec_from_file_location("seismic", EXAMPLES / "seismic.py")
    seismic = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(seismic)
    plant = fd.Oscillator.from_damping_ratio(seismic.MASS, seismic.STIFFNESS, 0.02)
    contact = fd.Jenkins(seismic.MU, seismic.TANGENTIAL)
    suite = {f"seed {k}": seismic.ground_motion(k, 3.0) for k in range(args.records)}
    case_a_gain = seismic.TANGENTIAL / (2 * seismic.MU)
    gains = list(np.geomspace(0.5, 8.0, args.gains) * case_a_gain)
    etas = list(np.geomspace(1e-2, 2e-1, args.etas))
    grid = {"law.gain": gains, "law.eta": etas}
    law = fd.laws.BoundaryLayer(gain=case_a_gain, eta=5e-2)
    options = {"dt": seismic.DT, "duration": seismic.DURATION, "progress": False}
    runs = (args.gains * args.etas + 1) * args.records
    print(
        f"fricdamp {fd.__version__}: {args.gains} gains x {args.etas} boundary layers x "
        f"{args.records} records = {runs} runs of {round(seismic.DURATION / seismic.DT)} steps "
        "(the free brace's included)"
    )
    # compile (or load from numba's cache) before timing
    fd.time_history_study(plant, contact, law, suite, jobs=1, **options)

    start = time.perf_counter()
    pooled = fd.time_history_study(plant, contact, law, suite, grid=grid, jobs=args.jobs, **options)
    t_pooled = time.perf_counter() - start
    start = time.perf_counter()
    serial = fd.time_history_study(plant, contact, law, suite, grid=grid, jobs=1, **options)
    t_serial = time.perf_counter() - start
    for name in serial.metrics:
        assert np.array_equal(getattr(pooled, name), getattr(serial, name), equal_nan=True)

    start = time.perf_counter()
    results = [
        [
            fd.simulate(
                plant,
                contact,
                fd.laws.BoundaryLayer(gain=gain, eta=eta),
                record,
                dt=seismic.DT,
                duration=seismic.DURATION,
            )
            for record in suite.values()
        ]
        for gain in gains
        for eta in etas
    ]
    free = [
        fd.simulate(
            plant, contact, fd.laws.Passive(0.0), r, dt=seismic.DT, duration=seismic.DURATION
        )
        for r in suite.values()
    ]
    peaks = np.array([[np.abs(r.displacement).max() for r in row] for row in results])
    t_loop = time.perf_counter() - start
    assert len(free) == args.records
    assert np.array_equal(peaks, serial.peak_displacement)

    for label, seconds in (
        (f"time_history_study, {args.jobs} processes", t_pooled),
        ("time_history_study, 1 process", t_serial),
        ("loop of simulate, results kept", t_loop),
    ):
        print(f"{label:40s} {seconds:6.2f} s ({1e3 * seconds / runs:.2f} ms a run)")
    print(f"ratios: pool / serial {t_serial / t_pooled:.2f}x, pool / loop {t_loop / t_pooled:.2f}x")


if __name__ == "__main__":
    main()
