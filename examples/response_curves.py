"""Forced response curves by continuation, with the exact orbits' stability.

    python examples/response_curves.py [OUT_DIR] [--harmonics 7]

The oscillator of the Coelho study's placeholder rig with light damping (m = 1 kg,
k = 2.5e4 N/m, 0.2 % damping, Jenkins damper mu = 0.2, kt = 5e4 N/m, F0 = 1 N) at five
normal forces, each curve traced by ``fd.analysis.response_curve`` from 0.6 to 1.9
omega_n (arclength continuation of the harmonic balance: the steps follow the curve, and
a fold would be passed and marked), every point's exact orbit shot from the balance for
its Floquet multiplier. Beside it, the N = 8 N curve with exact sweeps up and down at its
frequencies: their max |x| differs where the damper is stuck (a stuck orbit is one of a
family of offsets, set by the history), their receptances do not (the curve is
single-valued). Writes response_curves.csv and response_curves.png to OUT_DIR (default
runs/response_curves) and prints, per normal force, the points, corners, folds, the
largest multiplier and the time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.plotting import _pyplot
from fricdamp.runs import save_figure, write_table

MASS, STIFFNESS, DAMPING_RATIO = 1.0, 2.5e4, 0.002  # kg, N/m, 1
MU, TANGENTIAL = 0.2, 5e4  # 1, N/m
FORCE = 1.0  # N
NORMAL_FORCES = (0.5, 2.0, 4.0, 8.0, 16.0)  # N


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out_dir", nargs="?", default="runs/response_curves")
    parser.add_argument("--harmonics", type=int, default=7)
    arguments = parser.parse_args()
    out = Path(arguments.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, DAMPING_RATIO)
    contact = fd.Jenkins(MU, TANGENTIAL)
    wn = np.sqrt(STIFFNESS / MASS)
    curves = {}
    rows = []
    for normal_force in NORMAL_FORCES:
        start = time.perf_counter()
        curve = fd.analysis.response_curve(
            plant,
            contact,
            normal_force,
            (0.6 * wn, 1.9 * wn),
            force_amplitude=FORCE,
            harmonics=arguments.harmonics,
        )
        elapsed = time.perf_counter() - start
        curves[normal_force] = curve
        known = curve.stability_known
        print(
            f"N = {normal_force:5.1f} N: {curve.omega.size:4d} points, "
            f"{curve.parameters['corners']} corners, {curve.fold_omega.size} folds, "
            f"exact orbits {known.sum()}/{known.size} solved, {curve.stable.sum()} stable, "
            f"largest multiplier {np.nanmax(curve.floquet_multiplier):.4f}, "
            f"peak {curve.amplitude.max():.4e} m, {elapsed:.2f} s"
        )
        for i in range(curve.omega.size):
            rows.append(
                (
                    normal_force,
                    curve.omega[i],
                    curve.amplitude[i],
                    curve.exact_amplitude[i],
                    abs(curve.balance.receptance[i]),
                    abs(curve.exact_response[i]),
                    curve.floquet_multiplier[i],
                    int(curve.stable[i]),
                )
            )
    write_table(
        out / "response_curves.csv",
        [
            "normal_force (N)",
            "omega (rad/s)",
            "amplitude (m)",
            "exact_amplitude (m)",
            "|receptance| balance (m/N)",
            "|receptance| exact (m/N)",
            "floquet_multiplier (1)",
            "stable (bool)",
        ],
        rows,
    )

    # the N = 8 N curve against exact sweeps up and down at its frequencies
    curve = curves[8.0]
    sweep = fd.frequency_sweep(
        plant,
        contact,
        fd.laws.Passive(8.0),
        curve.omega,
        force_amplitude=FORCE,
        direction="both",
        jobs=1,
        progress=False,
    )
    offset = np.abs(sweep.amplitude - sweep.down.amplitude) / sweep.amplitude
    apart = np.abs(sweep.receptance - sweep.down.receptance) / np.abs(sweep.receptance)
    to_curve = np.abs(sweep.receptance - curve.exact_response) / np.abs(curve.exact_response)
    print(
        f"N = 8 N, sweeps up and down at the curve's {curve.omega.size} frequencies: max |x| "
        f"apart by up to {offset.max():.1%}, receptances by {apart.max():.1e}, the up "
        f"sweep's from the curve's exact orbits by {to_curve.max():.1e}"
    )

    plt = _pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(13, 5), layout="constrained")
    for index, (normal_force, item) in enumerate(curves.items()):
        f = item.omega / wn
        color = f"C{index}"
        axes[0].semilogy(
            f, np.abs(item.balance.receptance), "-", color=color, label=f"N = {normal_force:g} N"
        )
        unstable = item.stability_known & ~item.stable
        if unstable.any():
            axes[0].semilogy(f[unstable], np.abs(item.balance.receptance[unstable]), "rx")
        axes[0].semilogy(f, np.abs(item.exact_response), ".", color=color, ms=3)
    axes[0].set_xlabel("omega / omega_n")
    axes[0].set_ylabel("|X / F| (m/N)")
    axes[0].set_title(
        f"continued curves (H = {arguments.harmonics}, lines) and exact orbits (dots): all "
        "stable, no fold"
    )
    axes[0].legend()
    f = curve.omega / wn
    axes[1].plot(f, curve.amplitude, "-", color="C3", label="curve (harmonic balance)")
    axes[1].plot(f, sweep.amplitude, "^", color="C0", ms=4, label="exact sweep up")
    axes[1].plot(f, sweep.down.amplitude, "v", color="C1", ms=4, label="exact sweep down")
    axes[1].plot(f, np.abs(sweep.receptance) * FORCE, "k:", label="|first harmonic| (both)")
    axes[1].set_xlabel("omega / omega_n")
    axes[1].set_ylabel("max |x| (m)")
    axes[1].set_title("N = 8 N: the sweeps part where the damper is stuck (offsets), not in X/F")
    axes[1].legend()
    figure.suptitle(
        f"fricdamp {fd.__version__}: m = {MASS:g} kg, k = {STIFFNESS:g} N/m, zeta = "
        f"{DAMPING_RATIO:g}, mu = {MU:g}, kt = {TANGENTIAL:g} N/m, F0 = {FORCE:g} N"
    )
    save_figure(figure, out, "response_curves")
    print(f"wrote {out / 'response_curves.csv'} and {out / 'response_curves.png'}")


if __name__ == "__main__":
    main()
