"""Case C tuned: the gain and boundary layer that lower the resonance most under a
normal-force limit (the paper's closing "future works ... optimize the friction damper
behavior").

    python examples/optimise_case_c.py [OUT_DIR] [--frequencies 60] [--limit 30]
                                       [--max-evaluations 80] [--jobs N]

On the placeholder rig of the Coelho et al. study (spec/equations.md 3.2), case C
(N = g |P[u]| |tanh(u' / eta)|) is searched with ``fricdamp.optimise`` over gains g of
5e4-5e6 N/m and boundary layers eta of 1e-4-1e-1 m/s for the largest peak reduction
against the free damper (N = 0) over 0.5-2 omega_n, starting from the study's own (4 kt /
(2 mu), 1e-3 m/s), with the largest normal force held to ``--limit`` N and every
frequency periodic (an irregular response's points are left
out of a sweep's metrics, so a search would otherwise seek them): a 4 x 4 scan of the box
(on the process pool), then Nelder-Mead from its best feasible point. Writes
evaluations.csv, best_sweep.csv, optimisation.json and optimisation.png to OUT_DIR
(default runs/optimise_case_c) and prints the optimum.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.runs import save_figure
from fricdamp.studies.coelho2014 import Rig

STEPS_PER_PERIOD = 400


def main(
    out: Path,
    *,
    frequencies: int = 60,
    limit: float = 30.0,
    max_evaluations: int = 80,
    scan: int = 4,
    jobs: int | None = None,
) -> fd.Optimisation:
    """Run the search, write its tables and figure to out, print the optimum."""
    rig = Rig()
    found = fd.optimise(
        rig.plant,
        rig.contact,
        fd.laws.BoundaryLayer(gain=5e5, eta=1e-3),
        np.linspace(0.5, 2.0, frequencies) * rig.natural_frequency,
        force_amplitude=rig.force_amplitude,
        bounds={"law.gain": (5e4, 5e6), "law.eta": (1e-4, 1e-1)},
        metric="peak_reduction",
        limits={"normal_force_max": limit},
        start={"law.gain": 5e5, "law.eta": 1e-3},  # the study's case C: 4 kt / (2 mu), 1 mm/s
        scan=scan,
        max_evaluations=max_evaluations,
        jobs=jobs,
        progress=False,
        steps_per_period=STEPS_PER_PERIOD,
    )
    found.save(out)
    figure = found.plot()
    figure.suptitle(
        "Case C tuned for the largest peak reduction, normal force <= "
        f"{limit:g} N (placeholder rig, spec 3.2)",
        fontsize=10,
    )
    save_figure(figure, out, "optimisation")
    metrics, study = found.best_metrics, found.start_metrics
    print(
        f"gain {found.best['law.gain']:.4g} N/m, eta {found.best['law.eta']:.4g} m/s: "
        f"peak reduction {metrics['peak_reduction']:.1f} dB, largest normal force "
        f"{metrics['normal_force_max']:.1f} N ({found.runs} sweeps; {found.message}); the "
        f"study's 5e5 N/m, 1e-3 m/s: {study['peak_reduction']:.1f} dB, "
        f"{study['normal_force_max']:.1f} N, {study['converged']} of {frequencies} "
        f"frequencies periodic{'' if found.feasible[0] else ' (not feasible)'}"
    )
    return found


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", type=Path, default=Path("runs/optimise_case_c"))
    parser.add_argument("--frequencies", type=int, default=60)
    parser.add_argument("--limit", type=float, default=30.0, help="largest normal force, N")
    parser.add_argument("--max-evaluations", type=int, default=80)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    main(
        args.out,
        frequencies=args.frequencies,
        limit=args.limit,
        max_evaluations=args.max_evaluations,
        jobs=args.jobs,
    )
