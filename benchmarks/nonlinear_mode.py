"""Resonance peaks at many force levels: from one nonlinear mode against the exact solver.

Run:  python benchmarks/nonlinear_mode.py [--levels 20] [--harmonics 5]

The reduced blade of examples/blade_nonlinear_mode.py (tip damper, N = 1 N). What a
designer asks: the tip's resonance peak at each of ``--levels`` force levels (0.03-3 N).
Baseline, in this process: for each level, the exact resonance (the largest steady-state
receptance over frequency: fricdamp.steady_state, 400 steps a period, maximised by
scipy's bounded Brent search within 3 % of the predicted peak frequency, as the example
does; the prediction only brackets it). Timed against it: fricdamp.analysis.nonlinear_mode
(100 amplitudes over seven decades, rows added where the properties change by 2 %) plus
``forced_response`` at every level; and the accuracy of the predicted peaks.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import fricdamp as fd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from blade_nonlinear_mode import DAMPER, NORMAL, exact_peak, model  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", type=int, default=20)
    parser.add_argument("--harmonics", type=int, default=5)
    args = parser.parse_args()
    plant = model()
    forces = np.geomspace(0.03, 3.0, args.levels)
    # compile (or load) before timing
    fd.analysis.nonlinear_mode(plant, DAMPER, NORMAL, [1e-6, 1e-5], harmonics=args.harmonics)
    exact_peak(plant, 0.3, 2 * np.pi * 150.0)
    start = time.perf_counter()
    mode = fd.analysis.nonlinear_mode(
        plant, DAMPER, NORMAL, np.geomspace(1e-7, 2e-2, 100), harmonics=args.harmonics
    )
    syntheses = [mode.forced_response(force) for force in forces]
    predicted_seconds = time.perf_counter() - start
    start = time.perf_counter()
    exact = [exact_peak(plant, f, s.peak_omega) for f, s in zip(forces, syntheses, strict=True)]
    exact_seconds = time.perf_counter() - start
    errors = np.array([s.peak_receptance / e[1] - 1 for s, e in zip(syntheses, exact, strict=True)])
    print(f"fricdamp {fd.__version__}: resonance peaks at {args.levels} force levels (0.03-3 N)")
    print(f"   exact (steady states maximised over frequency): {exact_seconds:.2f} s")
    print(
        f"   nonlinear mode (H = {args.harmonics}, {mode.modal_amplitude.size} rows) and "
        f"synthesis: {predicted_seconds:.2f} s, {exact_seconds / predicted_seconds:.1f}x faster"
    )
    print(
        f"   predicted peaks against the exact: median |error| {np.median(np.abs(errors)):.1e}, "
        f"largest {np.max(np.abs(errors)):.1e} at F0 = {forces[np.argmax(np.abs(errors))]:.3f} N"
    )


if __name__ == "__main__":
    main()
