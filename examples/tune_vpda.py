"""The VPDA's damping-ratio loop tuned: the outer loop's integral gain and the estimator's
cutoff that make the free responses' damping ratios closest to the ones asked for.

    python examples/tune_vpda.py [OUT_DIR] [--zetas 0.2 0.5] [--seconds 1.5]
                                 [--max-evaluations 30]

The paper sets the outer loop by hand. Here ``fricdamp.analysis.search`` tunes it on the
simulated rig of the Laffranchi study (12-bit encoder, noisy sensors, the piezo with
Bouc-Wen hysteresis, 1 kHz): each evaluation releases the link from 0.35 rad with the
controller asked for each damping ratio of ``--zetas`` (``fricdamp.rig.run_loop``, the
controller as on the real rig) and scores how far the damping ratio fitted to the
encoder's angle (``fricdamp.identify.free_decay``, as the study reports it) lies from the
one asked for, the mean over the ratios (also the RMS difference from the decay of the
viscous joint asked for, the paper's Eq. 4 reference); the force demand may saturate the
piezo in at most 5 % of the samples. Searched:
the outer PID's integral gain ki (0.2-20, the study's 2) and the estimate's low-pass
cutoff (1-20 Hz, the study's 5). Writes evaluations.csv, optimisation.json and
optimisation.png to OUT_DIR (default runs/tune_vpda) and prints the tuned values against
the study's.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.identify import coulomb_viscous_decay, free_decay
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import SimulatedRig, run_loop
from fricdamp.runs import save_figure

RELEASE = 0.35  # rad, the paper's release angle


def free_response_error(ki: float, cutoff: float, zetas, seconds: float, seed: int = 7) -> dict:
    """The free responses' RMS angle error against the viscous joints asked for (rad, the
    mean over ``zetas``) and the largest fraction of samples with the piezo saturated."""
    device = replace(vpda2010(), stop_angle=None)  # the stops: the study leaves them out
    errors, ratio_errors, saturated = [], [], []
    for k, zeta in enumerate(zetas):
        rig = SimulatedRig(device, initial_angle=RELEASE, seed=seed + k)
        controller = VpdaController(
            device, target=zeta, outer_gains=(0.0, ki, 0.0), estimator_cutoff_hz=cutoff
        )
        log = run_loop(rig, controller, seconds)
        angle = np.array([device.encoder.angle(c) for c in log["encoder"]])
        reference = coulomb_viscous_decay(
            log["time"] - log["time"][0], 0.0, RELEASE, device.natural_frequency, zeta, 0.0
        )
        fit = free_decay(
            log["time"],
            angle,
            mass=device.inertia,
            natural_frequency=device.natural_frequency,
            coulomb=False,
        )
        errors.append(float(np.sqrt(np.mean((angle - reference) ** 2))))
        ratio_errors.append(abs(fit.damping_ratio / zeta - 1.0))
        saturated.append(float(np.mean(log["force_saturated"])))
    return {
        "rms_error": float(np.mean(errors)),
        "damping_ratio_error": float(np.mean(ratio_errors)),
        "saturated_fraction": max(saturated),
    }


def main(
    out: Path,
    *,
    zetas=(0.2, 0.5),
    seconds: float = 1.5,
    max_evaluations: int = 30,
    scan: int = 3,
) -> fd.Optimisation:
    """Run the search, write its tables and figure to out, print the tuned values."""
    found = fd.analysis.search(
        lambda values: free_response_error(values["ki"], values["cutoff_hz"], zetas, seconds),
        {"ki": (0.2, 20.0), "cutoff_hz": (1.0, 20.0)},
        metric="damping_ratio_error",
        limits={"saturated_fraction": 0.05},
        scan=scan,
        max_evaluations=max_evaluations,
        progress=False,
    )
    found.save(out)
    figure = found.plot()
    figure.suptitle(
        f"VPDA outer loop tuned: free responses at zeta {', '.join(map(str, zetas))} against "
        "the viscous joints asked for (simulated rig)",
        fontsize=10,
    )
    save_figure(figure, out, "optimisation")
    study = free_response_error(2.0, 5.0, zetas, seconds)
    values = found.metric_values[found.feasible]
    print(
        f"ki {found.best['ki']:.3g}, cutoff {found.best['cutoff_hz']:.3g} Hz: damping ratio "
        f"{found.best_metrics['damping_ratio_error']:.2%} off the target on average, angle "
        f"{found.best_metrics['rms_error'] * 1e3:.2f} mrad RMS off the viscous joint's (the "
        f"study's ki 2, 5 Hz: {study['damping_ratio_error']:.2%}, "
        f"{study['rms_error'] * 1e3:.2f} mrad; over the whole box "
        f"{values.min():.2%}-{values.max():.2%}); {found.metric_values.size} evaluations"
    )
    return found


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", type=Path, default=Path("runs/tune_vpda"))
    parser.add_argument("--zetas", type=float, nargs="+", default=[0.2, 0.5])
    parser.add_argument("--seconds", type=float, default=1.5)
    parser.add_argument("--max-evaluations", type=int, default=30)
    args = parser.parse_args()
    main(args.out, zetas=args.zetas, seconds=args.seconds, max_evaluations=args.max_evaluations)
