"""Base excitation: transmissibility of a frame with a semi-active friction brace.

    python examples/transmissibility.py [OUT_DIR] [--frequencies 80] [--jobs N]

A one-storey frame (1000 kg, 2 Hz, 2 % damping) on a ground that moves as Y cos(omega t)
(Y = 5 mm), braced by a friction damper (a Jenkins element: kt twice the frame's stiffness,
mu = 0.3) whose clamping force is passive or set by Coelho et al.'s laws. Every curve is a
``fricdamp.frequency_sweep(..., base_amplitude=Y)``: the first harmonic of the frame's
absolute displacement over the ground's, X / Y, which is also the ratio of absolute
accelerations a sensor on the frame and one on the ground would give. The free (N = 0) and
stuck brace are linear and drawn with their closed forms (k_total + i c w) / (k_total -
m w^2 + i c w) beside the sweeps. Writes transmissibility.csv (one row per frequency and
law) and transmissibility.png to OUT_DIR (default runs/transmissibility). The
command-line form of the case C sweep is ``fricdamp sweep examples/sweep_base_motion.toml``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.runs import save_figure, write_table

MASS, STIFFNESS, DAMPING_RATIO = 1000.0, 1.579e5, 0.02  # kg, N/m (2 Hz), 1
TANGENTIAL, MU = 2 * STIFFNESS, 0.3  # N/m, 1
GROUND = 5e-3  # m
STEPS_PER_PERIOD = 200


def model():
    """The frame, its brace and the laws compared (name -> law)."""
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, DAMPING_RATIO)
    contact = fd.Jenkins(MU, TANGENTIAL)
    case_a_gain = TANGENTIAL / (2 * MU)
    laws = {
        "free brace (N = 0)": fd.laws.Passive(0.0),
        "passive, N = 2 kN": fd.laws.Passive(2e3),
        "case A (peak-based)": fd.laws.PeakOptimal(),
        "case C (g = 2 kt/(2 mu), eta = 0.05 m/s)": fd.laws.BoundaryLayer(
            gain=2 * case_a_gain, eta=5e-2
        ),
    }
    return plant, contact, laws


def closed_form(plant, stiffness, omegas):
    """X / Y of the linear frame with total stiffness ``stiffness`` (N/m)."""
    c = plant.damping
    return (stiffness + 1j * c * omegas) / (stiffness - plant.mass * omegas**2 + 1j * c * omegas)


def main(out: Path, *, frequencies: int = 80, jobs: int | None = None) -> dict:
    """Run the sweeps, write the table and the figure; returns name -> FrequencySweep."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plant, contact, laws = model()
    wn = np.sqrt(STIFFNESS / MASS)
    omegas = np.linspace(0.4, 3.0, frequencies) * wn
    sweeps = {
        name: fd.frequency_sweep(
            plant,
            contact,
            law,
            omegas,
            base_amplitude=GROUND,
            jobs=jobs,
            progress=False,
            steps_per_period=STEPS_PER_PERIOD,
        )
        for name, law in laws.items()
    }
    rows = [
        [name, w, abs(t), np.angle(t), a, f, n, bool(ok)]
        for name, s in sweeps.items()
        for w, t, a, f, n, ok in zip(
            s.omega,
            s.transmissibility,
            s.amplitude,
            s.friction_force_max,
            s.normal_force_max,
            s.converged,
            strict=True,
        )
    ]
    write_table(
        out / "transmissibility.csv",
        [
            "law",
            "omega [rad/s]",
            "|transmissibility| [1]",
            "phase [rad]",
            "amplitude [m]",
            "friction_force_max [N]",
            "normal_force_max [N]",
            "converged",
        ],
        rows,
    )
    save_figure(figure(plant, sweeps, omegas, wn), out, "transmissibility")
    return sweeps


def figure(plant, sweeps, omegas, wn):
    import matplotlib.pyplot as plt

    fig, axis = plt.subplots(figsize=(8, 5), layout="constrained")
    ratio = omegas / wn
    for name, sweep in sweeps.items():
        response = np.abs(sweep.transmissibility)
        axis.semilogy(ratio, response, label=name)
        bad = ~sweep.converged
        if bad.any():
            axis.semilogy(ratio[bad], response[bad], "rx")
    # drawn over the sweeps: the free brace's sweep lies under its closed form
    for label, stiffness, style in (
        ("free brace, closed form", STIFFNESS, ":"),
        ("stuck brace, closed form", STIFFNESS + TANGENTIAL, "--"),
    ):
        axis.semilogy(
            ratio,
            np.abs(closed_form(plant, stiffness, omegas)),
            style,
            color="k",
            lw=1,
            label=label,
        )
    axis.set_xlabel("omega / omega_n (frame alone)")
    axis.set_ylabel("|X / Y| (absolute displacement or acceleration)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(fontsize=8)
    axis.set_title(
        f"fricdamp {fd.__version__}: frame on a moving ground, Y = {GROUND * 1e3:g} mm "
        f"(red x: no periodic orbit)",
        fontsize=10,
    )
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/transmissibility", type=Path)
    parser.add_argument("--frequencies", type=int, default=80)
    parser.add_argument("--jobs", type=int, default=None)
    arguments = parser.parse_args()
    results = main(arguments.out, frequencies=arguments.frequencies, jobs=arguments.jobs)
    free = results["free brace (N = 0)"]
    for name, sweep in results.items():
        reduction = fd.analysis.peak_reduction(sweep, free)
        print(
            f"{name:45s} peak |X/Y| {np.nanmax(np.abs(sweep.transmissibility)):7.3f}  "
            f"{reduction:5.1f} dB below the free brace  "
            f"({int(sweep.converged.sum())}/{sweep.omega.size} periodic)"
        )
    print(f"wrote {arguments.out}/transmissibility.csv and .png")
