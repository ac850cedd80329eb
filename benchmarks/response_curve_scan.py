"""Response-curve continuation over random two-mass chains: where each curve ends, and why.

Run:  python benchmarks/response_curve_scan.py [--chains 150] [--seed 2026] [--harmonics 9]
                                              [--max-points 1500] [--show N]

Each chain: a 1 kg mass on a 1e4 N/m ground spring, with 0.05-1 % damping (of that spring
alone) on it, and a second mass of 0.03-3 kg coupled to it by 3e2-1e5 N/m; a Jenkins damper
(mu = 0.2, kt 1e3-3e5 N/m, N 0.1-30 N) grounding the first mass, grounding the second or
between the two; a 1 N force on either mass. Every range is drawn log-uniformly, the rest
uniformly, from numpy's default_rng(seed). fricdamp.analysis.response_curve traces each from
0.5 of the lower linear mode to min(1.5 sqrt((k1 + k2 + kt) / min m), 6 x the upper mode),
without stability (the harmonic balance only). Printed: how many curves leave the range at
its end, stop where no step converges (a kink, a branch point), reach max_points, leave
through the start, or end otherwise; how many mark folds; the median and total points; the
time. With --show N the first N curves that stop early are listed with their parameters, to
take one apart.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import numpy as np

import fricdamp as fd


def draw(rng) -> dict:
    """One chain's parameters (see the module docstring)."""

    def log_uniform(low, high):
        return float(np.exp(rng.uniform(np.log(low), np.log(high))))

    return {
        "mass": log_uniform(0.03, 3.0),
        "coupling": log_uniform(3e2, 1e5),
        "tangential": log_uniform(1e3, 3e5),
        "zeta": log_uniform(5e-4, 1e-2),
        "normal_force": log_uniform(0.1, 30.0),
        "damper": ["first", "second", "between"][int(rng.integers(3))],
        "driven": int(rng.integers(2)),
    }


def curve_of(parameters: dict, harmonics: int, max_points: int):
    """(response curve, its frequency range) of one chain."""
    p = parameters
    chain = fd.Chain(
        masses=[1.0, p["mass"]],
        coupling_stiffness=[p["coupling"]],
        coupling_damping=[0.0],
        ground_stiffness=[1e4, 0.0],
        ground_damping=[2 * p["zeta"] * np.sqrt(1e4), 0.0],
    )
    contact = {
        "first": fd.Jenkins(0.2, p["tangential"], dof=0),
        "second": fd.Jenkins(0.2, p["tangential"], dof=1),
        "between": fd.Jenkins(0.2, p["tangential"], dof=1, other_dof=0),
    }[p["damper"]]
    stiffness = np.array([[1e4 + p["coupling"], -p["coupling"]], [-p["coupling"], p["coupling"]]])
    modes = np.sqrt(np.linalg.eigvals(stiffness / np.array([[1.0], [p["mass"]]])).real)
    low = 0.5 * modes.min()
    top = min(
        1.5 * np.sqrt((1e4 + p["coupling"] + p["tangential"]) / min(p["mass"], 1.0)),
        6 * modes.max(),
    )
    curve = fd.analysis.response_curve(
        chain,
        contact,
        p["normal_force"],
        (low, top),
        force_amplitude=1.0,
        excitation_dof=p["driven"],
        harmonics=harmonics,
        max_points=max_points,
        stability=False,
    )
    return curve, (low, top)


def outcome(curve, low, top) -> str:
    status = curve.status
    if status.startswith(f"left the range at {top:g}"):
        return "end of the range"
    if status.startswith(f"left the range at {low:g}"):
        return "left through the start"
    if status.startswith("stopped at"):
        return "stopped: no step converged"
    if status.startswith("reached max_points"):
        return "max_points"
    return "other: " + status.split(":")[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chains", type=int, default=150)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--harmonics", type=int, default=9)
    parser.add_argument("--max-points", type=int, default=1500)
    parser.add_argument("--show", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    outcomes, folds, points, early = Counter(), 0, [], []
    start = time.perf_counter()
    for index in range(args.chains):
        parameters = draw(rng)
        try:
            curve, (low, top) = curve_of(parameters, args.harmonics, args.max_points)
        except (ValueError, RuntimeError, ArithmeticError) as error:
            outcomes[f"error: {type(error).__name__}"] += 1
            early.append((index, parameters, f"{type(error).__name__}: {error}"))
            continue
        kind = outcome(curve, low, top)
        outcomes[kind] += 1
        folds += curve.fold_omega.size > 0
        points.append(curve.omega.size)
        if kind != "end of the range":
            early.append((index, parameters, curve.status))
    elapsed = time.perf_counter() - start
    print(
        f"fricdamp {fd.__version__}: {args.chains} two-mass chains (seed {args.seed}, "
        f"H = {args.harmonics}, max_points {args.max_points}), {elapsed:.0f} s"
    )
    for kind, count in outcomes.most_common():
        print(f"   {kind}: {count}")
    print(f"   curves that mark folds: {folds}")
    if points:
        print(f"   points: median {int(np.median(points))}, total {int(np.sum(points))}")
    for index, parameters, status in early[: args.show]:
        print(f"   chain {index}: {parameters} -> {status}")


if __name__ == "__main__":
    main()
