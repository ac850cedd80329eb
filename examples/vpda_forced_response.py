"""The VPDA in forced vibration: does the damping-ratio loop make a viscous joint?

    python examples/vpda_forced_response.py [OUT_DIR] [--zetas 0.2 0.4 0.7] [--points 9]
                                            [--sensorless]

Laffranchi et al. (2010) test the damping-ratio controller on free responses only. Here the
simulated rig (``fricdamp.rig.SimulatedRig``: the exact joint, the piezo stack and its
inner force loop, a 12-bit encoder and noisy torque sensor and load cell, the controller at
1 kHz) is driven by a sinusoidal torque T0 sin(omega t) on the link (a stepped-sine test,
no mechanical stops), and the link's first harmonic over the settled part of each record
(``fd.identify.stepped_sine``) is compared with the receptance of the linear joint the
controller is asked to be: 1 / (K - J omega^2 + i 2 zeta sqrt(K J) omega). Writes
vpda_forced_response.csv (per desired damping ratio and frequency: the measured and ideal
receptance, their ratio and phase difference, the force loop's saturation, and what the
rig adds to the viscous joint's dynamic stiffness: a stiffness, a damping and the delay of
the damping torque that stiffness amounts to, c omega^2 tau) and
vpda_forced_response.png to OUT_DIR (default runs/vpda_forced_response). About 2 s of
computing a frequency (the controller runs in Python, sample by sample).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.rig import SimulatedRig, run_loop
from fricdamp.runs import save_figure, write_table

TORQUE = 0.8  # N m, the drive's amplitude (0.27 rad at resonance for zeta = 0.2)
ZETAS = (0.2, 0.4, 0.7)


def ideal_receptance(device, zeta: float, omega):
    """The linear joint with damping ratio zeta, rad/(N m)."""
    damping = 2.0 * zeta * math.sqrt(device.stiffness * device.inertia)
    return 1.0 / (device.stiffness - device.inertia * omega**2 + 1j * damping * omega)


def forced_point(
    device,
    zeta: float,
    omega: float,
    *,
    duration: float,
    settle: float,
    seed: int,
    force_loop: bool = True,
):
    """One stepped-sine point: (measured FirstHarmonic, saturated fraction of samples);
    ``force_loop=False`` drives the piezo open loop (the paper's sensorless variant)."""

    def torque(t):
        return TORQUE * np.sin(omega * np.atleast_1d(np.asarray(t, dtype=float)))

    rig = SimulatedRig(device, external_torque=torque, seed=seed)
    log = run_loop(rig, VpdaController(device, target=zeta, force_loop=force_loop), duration)
    angle = np.array([device.encoder.angle(count) for count in log["encoder"]])
    settled = log["time"] >= settle
    first = fd.identify.stepped_sine(
        log["time"][settled], torque(log["time"][settled]), angle[settled], omega
    )
    return first, float(np.mean(log["force_saturated"][settled]))


def main(
    out: Path,
    *,
    zetas=ZETAS,
    ratios=None,
    duration: float = 5.0,
    settle: float = 3.0,
    seed: int = 11,
    force_loop: bool = True,
) -> list[dict]:
    """Run the stepped-sine tests; write the table and the figure; returns the rows."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    device = replace(fd.presets.vpda2010(), stop_angle=None)
    ratios = np.linspace(0.5, 1.5, 9) if ratios is None else np.asarray(ratios, dtype=float)
    rows = []
    for i, zeta in enumerate(zetas):
        for j, ratio in enumerate(ratios):
            omega = float(ratio * device.natural_frequency)
            first, saturated = forced_point(
                device,
                zeta,
                omega,
                duration=duration,
                settle=settle,
                seed=seed + 100 * i + j,
                force_loop=force_loop,
            )
            ideal = ideal_receptance(device, zeta, omega)
            # what the rig adds to the viscous joint's dynamic stiffness 1 / H: a real part
            # (stiffness, N m/rad) and an imaginary one (damping times omega); a delay tau
            # of the damping torque c theta' adds c omega^2 tau of stiffness to first order
            added = 1.0 / first.receptance - 1.0 / ideal
            damping = 2.0 * zeta * math.sqrt(device.stiffness * device.inertia)
            rows.append(
                {
                    "zeta_desired": float(zeta),
                    "omega": omega,
                    "frequency_ratio": float(ratio),
                    "measured": complex(first.receptance),
                    "ideal": complex(ideal),
                    "magnitude_ratio": float(abs(first.receptance) / abs(ideal)),
                    "phase_difference": float(np.degrees(np.angle(first.receptance / ideal))),
                    "distortion": float(first.distortion),
                    "force_saturated_fraction": saturated,
                    "added_stiffness": float(added.real),
                    "added_damping": float(added.imag / omega),
                    "delay": float(added.real / (damping * omega**2)),
                }
            )
    write_table(
        out / "vpda_forced_response.csv",
        [
            "zeta_desired",
            "omega [rad/s]",
            "omega / omega_n",
            "|measured| [rad/(N m)]",
            "|ideal| [rad/(N m)]",
            "magnitude_ratio",
            "phase_difference [deg]",
            "distortion",
            "force_saturated_fraction",
            "added_stiffness [N m/rad]",
            "added_damping [N m s/rad]",
            "equivalent_delay [s]",
        ],
        [
            [
                r["zeta_desired"],
                r["omega"],
                r["frequency_ratio"],
                abs(r["measured"]),
                abs(r["ideal"]),
                r["magnitude_ratio"],
                r["phase_difference"],
                r["distortion"],
                r["force_saturated_fraction"],
                r["added_stiffness"],
                r["added_damping"],
                r["delay"],
            ]
            for r in rows
        ],
    )
    save_figure(figure(device, rows, zetas), out, "vpda_forced_response")
    return rows


def figure(device, rows, zetas):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
    fine = np.linspace(0.45, 1.55, 300) * device.natural_frequency
    for k, zeta in enumerate(zetas):
        colour = f"C{k}"
        ideal = ideal_receptance(device, zeta, fine)
        ratio = fine / device.natural_frequency
        axes[0].semilogy(
            ratio, np.abs(ideal), color=colour, lw=1, label=f"viscous, zeta = {zeta:g}"
        )
        axes[1].plot(ratio, np.degrees(np.angle(ideal)), color=colour, lw=1)
        mine = [r for r in rows if r["zeta_desired"] == zeta]
        x = [r["frequency_ratio"] for r in mine]
        measured = np.array([r["measured"] for r in mine])
        label = "VPDA on the simulated rig" if k == 0 else None
        axes[0].semilogy(x, np.abs(measured), "o", color=colour, ms=5, label=label)
        axes[1].plot(x, np.degrees(np.angle(measured)), "o", color=colour, ms=5)
    axes[0].set_ylabel("|theta / T| (rad/(N m))")
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("omega / omega_n")
    axes[0].legend(fontsize=8, ncol=2)
    for axis in axes:
        axis.grid(True, which="both", alpha=0.3)
    axes[0].set_title(
        f"fricdamp {fd.__version__}: VPDA damping-ratio loop, stepped sine T0 = {TORQUE:g} N m "
        "(lines: the viscous joint asked for)",
        fontsize=9,
    )
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/vpda_forced_response", type=Path)
    parser.add_argument("--zetas", type=float, nargs="+", default=list(ZETAS))
    parser.add_argument("--points", type=int, default=9, help="frequencies over 0.5-1.5 omega_n")
    parser.add_argument(
        "--sensorless",
        action="store_true",
        help="drive the piezo open loop (no load cell; the paper's future-work variant)",
    )
    arguments = parser.parse_args()
    results = main(
        arguments.out,
        zetas=arguments.zetas,
        ratios=np.linspace(0.5, 1.5, arguments.points),
        force_loop=not arguments.sensorless,
    )
    for zeta in arguments.zetas:
        mine = [r for r in results if r["zeta_desired"] == zeta]
        worst = max(mine, key=lambda r: abs(r["magnitude_ratio"] - 1.0))
        phase = max(abs(r["phase_difference"]) for r in mine)
        print(
            f"zeta {zeta:g}: |measured| / |viscous| {min(r['magnitude_ratio'] for r in mine):.3f}"
            f"-{max(r['magnitude_ratio'] for r in mine):.3f} (worst at "
            f"{worst['frequency_ratio']:.2f} omega_n), phase within {phase:.1f} deg"
        )
        device = fd.presets.vpda2010()
        stiffness = max(abs(r["added_stiffness"]) for r in mine) / device.stiffness
        damping = max(abs(r["added_damping"]) for r in mine)
        share = damping / (2 * zeta * math.sqrt(device.stiffness * device.inertia))
        delays = [r["delay"] * 1e3 for r in mine]
        print(
            f"   the rig adds up to {stiffness:.1%} of K in stiffness and {share:.1%} of c in "
            f"damping: an equivalent delay of the damping torque of "
            f"{min(delays):.1f}-{max(delays):.1f} ms"
        )
    print(f"wrote {arguments.out}/vpda_forced_response.csv and .png")
