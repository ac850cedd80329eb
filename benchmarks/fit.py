"""Time-domain fit speed: fricdamp.identify.fit_time_history against the same fit on the scipy
events reference.

Run:  python benchmarks/fit.py [--periods 10] [--samples 50]

A "measured" record of the Coulomb oscillator of the core-engine benchmark (m = 1,
k = (2 pi)^2, c = 0.1, mu N = 0.5, force cos(pi t), from rest; the mass stops twice a
cycle), --periods forcing periods sampled --samples times a period, with 0.5 % white noise;
the damping and the slip force fitted from 30 % and 20 % off. Both fits are scipy's
least_squares on the log of each field, the Jacobian by forward differences of 1e-6 in
the log (fit_time_history's own, scipy's 2-point scheme for the baseline: the same steps
here); fricdamp's evaluations run the exact integrator (fd.simulate), the
baseline's the scipy events reference of benchmarks/scipy_reference.py at rtol 1e-10
(DOP853, restarted at each stop and release). Printed: each fit's time, evaluations and
estimates (which must agree), and the ratio of the times, in this process.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.optimize
from scipy_reference import simulate_reference

import fricdamp as fd
from fricdamp import identify

MASS, STIFFNESS, DAMPING, SLIP, OMEGA = 1.0, (2 * np.pi) ** 2, 0.1, 0.5, np.pi


def main(periods: int, samples: int) -> None:
    period = 2 * np.pi / OMEGA
    dt = period / samples
    time_grid = np.arange(periods * samples + 1) * dt
    duration = time_grid[-1]
    clean, _ = simulate_reference(
        MASS, STIFFNESS, DAMPING, SLIP, 1.0, OMEGA, duration, time_grid, rtol=1e-12, atol=1e-14
    )
    noise = np.random.default_rng(0).normal(0.0, 0.005 * np.sqrt(np.mean(clean**2)), clean.size)
    measured = clean + noise
    start = {"plant.damping": 1.3 * DAMPING, "law.normal_force": 0.8 * SLIP}
    print(
        f"Coulomb oscillator, {periods} periods at {samples} samples a period "
        f"({time_grid.size} samples); fitting damping and slip force from 30 % / 20 % off"
    )

    # warm-up (compilation) outside the timing
    plant = fd.Oscillator(MASS, STIFFNESS, start["plant.damping"])
    contact, law = fd.Coulomb(1.0), fd.laws.Passive(start["law.normal_force"])
    excitation = fd.Harmonic(1.0, OMEGA)
    identify.fit_time_history(
        plant, contact, law, excitation, time_grid[:50], measured[:50], ["plant.damping"]
    )

    began = time.perf_counter()
    fit = identify.fit_time_history(
        plant, contact, law, excitation, time_grid, measured, list(start)
    )
    fricdamp_time = time.perf_counter() - began

    # the same least squares, its model evaluated with the scipy reference
    scale = float(np.sqrt(np.mean(measured**2)))
    initial = np.array(list(start.values()))
    evaluations = {"count": 0}

    def residuals(theta):
        evaluations["count"] += 1
        damping, slip = initial * np.exp(theta)
        displacement, _ = simulate_reference(
            MASS, STIFFNESS, damping, slip, 1.0, OMEGA, duration, time_grid
        )
        return (displacement - measured) / scale

    began = time.perf_counter()
    reference = scipy.optimize.least_squares(residuals, np.zeros(2), diff_step=1e-6)
    scipy_time = time.perf_counter() - began
    reference_estimates = initial * np.exp(reference.x)

    print(
        f"  fricdamp: {fricdamp_time:.3f} s, {fit.simulations} runs, c = "
        f"{fit.estimates['plant.damping']:.6f} +- {fit.standard_errors['plant.damping']:.1g}, "
        f"mu N = {fit.estimates['law.normal_force']:.6f} "
        f"+- {fit.standard_errors['law.normal_force']:.1g}"
    )
    print(
        f"  scipy reference: {scipy_time:.3f} s, {evaluations['count']} runs, c = "
        f"{reference_estimates[0]:.6f}, mu N = {reference_estimates[1]:.6f}"
    )
    print(f"  (true c = {DAMPING}, mu N = {SLIP})")
    agreement = max(
        abs(fit.estimates["plant.damping"] / reference_estimates[0] - 1),
        abs(fit.estimates["law.normal_force"] / reference_estimates[1] - 1),
    )
    per_run = (scipy_time / evaluations["count"]) / (fricdamp_time / fit.simulations)
    print(
        f"  estimates agree to {agreement:.1e} (relative); ratio {scipy_time / fricdamp_time:.0f}x "
        f"a fit, {per_run:.0f}x a run"
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=10)
    parser.add_argument("--samples", type=int, default=50)
    arguments = parser.parse_args()
    main(arguments.periods, arguments.samples)
