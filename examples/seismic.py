"""Seismic time history: a frame with a semi-active friction brace under an accelerogram.

    python examples/seismic.py [OUT_DIR] [--seed 3] [--pga 3.0]

The one-storey frame of examples/transmissibility.py (1000 kg, 2 Hz, 2 % damping; a Jenkins
brace with kt = 2 k, mu = 0.3) under a synthetic ground acceleration: white noise through
a Kanai-Tajimi filter (ground 2.5 Hz, damping 0.6) under a trapezoidal envelope, 20 s at
100 samples/s, scaled to the peak ground acceleration --pga (m/s^2). The record is synthetic
(seeded), not a measured earthquake; pass your own as ``fd.GroundAcceleration(time,
acceleration)``. Every run is ``fricdamp.simulate`` with that excitation, so displacements
are relative to the ground (the storey drift, also the brace's stroke);
``fd.analysis.absolute_acceleration`` gives the mass's absolute acceleration. Writes
seismic.csv (one row per law: peak and RMS drift, peak absolute acceleration, peak friction
and normal forces, the share of the input energy the brace dissipated) and seismic.png to
OUT_DIR (default runs/seismic).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import signal

import fricdamp as fd
from fricdamp.runs import save_figure, write_table

MASS, STIFFNESS, DAMPING_RATIO = 1000.0, 1.579e5, 0.02  # kg, N/m (2 Hz), 1
TANGENTIAL, MU = 2 * STIFFNESS, 0.3  # N/m, 1
DURATION, SAMPLE = 20.0, 0.01  # s
DT = 0.002  # s, the simulation step and the laws' sample period


def ground_motion(seed: int = 3, pga: float = 3.0) -> fd.GroundAcceleration:
    """Kanai-Tajimi filtered white noise under a trapezoidal envelope, peak |a| = pga."""
    time = np.arange(0.0, DURATION + SAMPLE / 2, SAMPLE)
    noise = np.random.default_rng(seed).normal(0.0, 1.0, time.size)
    wg, zg = 2 * np.pi * 2.5, 0.6
    kanai_tajimi = signal.lti([2 * zg * wg, wg**2], [1.0, 2 * zg * wg, wg**2])
    _, filtered, _ = signal.lsim(kanai_tajimi, noise, time)
    envelope = np.clip(np.minimum(time / 2.0, (DURATION - time) / 6.0), 0.0, 1.0)
    acceleration = filtered * envelope
    return fd.GroundAcceleration(time, acceleration * pga / np.max(np.abs(acceleration)))


def laws() -> dict:
    """The braces compared (name -> law)."""
    case_a_gain = TANGENTIAL / (2 * MU)
    return {
        "free brace (N = 0)": fd.laws.Passive(0.0),
        "passive, N = 2 kN": fd.laws.Passive(2e3),
        "case A (peak-based)": fd.laws.PeakOptimal(),
        "case C (g = 2 kt/(2 mu), eta = 0.05 m/s)": fd.laws.BoundaryLayer(
            gain=2 * case_a_gain, eta=5e-2
        ),
    }


def main(out: Path, *, seed: int = 3, pga: float = 3.0) -> dict:
    """Run every brace under the record; returns name -> (SimulationResult, metrics)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plant = fd.Oscillator.from_damping_ratio(MASS, STIFFNESS, DAMPING_RATIO)
    contact = fd.Jenkins(MU, TANGENTIAL)
    ground = ground_motion(seed, pga)
    results = {}
    for name, law in laws().items():
        run = fd.simulate(plant, contact, law, ground, dt=DT, duration=DURATION)
        force = run.friction_force
        absolute = fd.analysis.absolute_acceleration(run)
        metrics = {
            "peak_drift [m]": float(np.max(np.abs(run.displacement))),
            "rms_drift [m]": float(np.sqrt(np.mean(run.displacement**2))),
            "peak_absolute_acceleration [m/s^2]": float(np.max(np.abs(absolute))),
            "peak_friction_force [N]": float(np.max(np.abs(force))),
            "peak_normal_force [N]": float(np.max(run.normal_force)),
            "friction_share_of_input_energy": float(
                run.friction_dissipation[-1] / run.input_work[-1]
            ),
        }
        results[name] = (run, metrics)
    header = ["law", *next(iter(results.values()))[1]]
    rows = [[name, *metrics.values()] for name, (_, metrics) in results.items()]
    write_table(out / "seismic.csv", header, rows)
    save_figure(figure(ground, results), out, "seismic")
    return results


def figure(ground, results):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 7.5), layout="constrained")
    grid = fig.add_gridspec(3, 3)
    axes = [fig.add_subplot(grid[0, :2])]
    axes += [fig.add_subplot(grid[k, :2], sharex=axes[0]) for k in (1, 2)]
    loops = fig.add_subplot(grid[:, 2])
    axes[0].plot(ground.time, ground.acceleration, color="0.3", lw=0.8)
    axes[0].set_ylabel("ground acceleration (m/s^2)")
    for name, (run, _) in results.items():
        axes[1].plot(run.time, 1e3 * run.displacement, lw=0.9, label=name)
        axes[2].plot(run.time, 1e-3 * run.friction_force, lw=0.9)
        # the brace's force against its stroke (the drift, for a brace to the ground)
        loops.plot(1e3 * run.deformation, 1e-3 * run.friction_force, lw=0.6)
    axes[1].set_ylabel("storey drift (mm)")
    axes[1].legend(fontsize=8, ncol=2)
    axes[2].set_ylabel("brace force (kN)")
    axes[2].set_xlabel("time (s)")
    loops.set_xlabel("brace stroke = drift (mm)")
    loops.set_ylabel("brace force (kN)")
    loops.set_title("hysteresis over the record", fontsize=9)
    for axis in [*axes, loops]:
        axis.grid(True, alpha=0.3)
    axes[0].set_title(
        f"fricdamp {fd.__version__}: frame with a friction brace, synthetic record "
        f"(Kanai-Tajimi, PGA {np.max(np.abs(ground.acceleration)):.1f} m/s^2)",
        fontsize=10,
    )
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/seismic", type=Path)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--pga", type=float, default=3.0, help="peak ground acceleration, m/s^2")
    arguments = parser.parse_args()
    outcome = main(arguments.out, seed=arguments.seed, pga=arguments.pga)
    for name, (_, m) in outcome.items():
        print(
            f"{name:42s} drift {1e3 * m['peak_drift [m]']:5.1f} mm peak, "
            f"{1e3 * m['rms_drift [m]']:4.1f} mm rms; "
            f"|a| {m['peak_absolute_acceleration [m/s^2]']:4.1f} m/s^2; "
            f"N {1e-3 * m['peak_normal_force [N]']:5.1f} kN; "
            f"brace {100 * m['friction_share_of_input_energy']:3.0f} % of the input energy"
        )
    print(f"wrote {arguments.out}/seismic.csv and .png")
