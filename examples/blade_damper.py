"""A friction damper at a blade's tip: a finite-element model reduced by Craig-Bampton.

    python examples/blade_damper.py [OUT_DIR] [--frequencies 60] [--jobs N]

A blade-like steel cantilever (150 x 30 x 3 mm; first bending mode 111 Hz, 0.2 %
stiffness-proportional damping) of 10 Euler-Bernoulli elements (20 dofs, consistent mass)
with a friction damper at its tip (a Jenkins element, kt = 2e4 N/m, mu = 0.5: a tip shroud
or an underplatform damper pressed against a stiff neighbour) and a 1 N harmonic tip force.
The full model's highest mode lies at 1.2e6 rad/s, three and a half decades above the
first, so the exact method would sub-step every step ~700 times and lose accuracy to the
spread of scales (see the README); ``fricdamp.craig_bampton`` keeps the tip's deflection
and 3 fixed-interface modes (5 dofs with the clamp's support mode).

Printed: the first three natural frequencies of the full model, the reduced one and
Euler-Bernoulli's closed form; one steady state on the full and on the reduced model
(amplitude, energy per cycle, time). Swept on the reduced model: the free damper (N = 0,
with its closed-form receptance [(K - w^2 M + i w C)^-1]_tip of the full model), the
stuck damper (closed form with kt added at the tip), passive normal forces, case A and
case C. Writes blade_damper.csv and blade_damper.png to OUT_DIR (default
runs/blade_damper). The command-line form of the case A sweep is ``fricdamp sweep
examples/sweep_blade_damper.toml``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.runs import save_figure, write_table

LENGTH, ELEMENTS = 0.15, 10  # m, 1
BENDING_STIFFNESS = 210e9 * 0.03 * 0.003**3 / 12  # N m^2: E I
MASS_PER_LENGTH = 7850 * 0.03 * 0.003  # kg/m
STIFFNESS_COEFFICIENT = 5.7e-6  # s: C = beta K, 0.2 % in mode 1
TANGENTIAL, MU = 2e4, 0.5  # N/m, 1
FORCE = 1.0  # N at the tip
MODES = 3
STEPS_PER_PERIOD = 400
#: beta_r L of a clamped-free beam, roots of cos(x) cosh(x) = -1
ROOTS = np.array([1.875104068711961, 4.694091132974175, 7.854757438237613])


def model():
    """The full beam, its reduction, the tip dof of each, the damper and the laws."""
    beam = fd.models.cantilever_beam(
        LENGTH, ELEMENTS, BENDING_STIFFNESS, MASS_PER_LENGTH, STIFFNESS_COEFFICIENT
    )
    tip = 2 * (ELEMENTS - 1)
    reduction = fd.craig_bampton(beam, [tip], MODES)
    case_a_gain = TANGENTIAL / (2 * MU)
    laws = {
        "free damper (N = 0)": fd.laws.Passive(0.0),
        "passive, N = 1 N": fd.laws.Passive(1.0),
        "passive, N = 5 N": fd.laws.Passive(5.0),
        "case A (peak-based)": fd.laws.PeakOptimal(),
        "case C (g = 2 kt/(2 mu), eta = 0.01 m/s)": fd.laws.BoundaryLayer(
            gain=2 * case_a_gain, eta=1e-2
        ),
    }
    return beam, tip, reduction, laws


def closed_form(beam, tip, omegas, extra_stiffness=0.0):
    """Tip receptance (m/N) of the full linear beam, with extra_stiffness (N/m) to ground
    at the tip (the stuck damper)."""
    k = beam.stiffness.copy()
    k[tip, tip] += extra_stiffness
    return np.array(
        [
            np.linalg.solve(k - w * w * beam.mass + 1j * w * beam.damping, np.eye(k.shape[0])[tip])[
                tip
            ]
            for w in omegas
        ]
    )


def compare_full_and_reduced(beam, tip, reduction, omega) -> dict:
    """One steady state (passive N = 1 N at omega) on the full and the reduced model."""
    out = {}
    for name, plant, dof in (("full", beam, tip), ("reduced", reduction.structure, 0)):
        start = time.perf_counter()
        state = fd.steady_state(
            plant,
            fd.Jenkins(MU, TANGENTIAL, dof=dof),
            fd.laws.Passive(1.0),
            fd.Harmonic(FORCE, omega, dof=dof),
            steps_per_period=STEPS_PER_PERIOD,
        )
        out[name] = {
            "amplitude": float(state.amplitude[dof]),
            "energy_per_cycle": float(state.energy_per_cycle[0]),
            "seconds": time.perf_counter() - start,
            "converged": state.converged,
        }
    return out


def main(out: Path, *, frequencies: int = 60, jobs: int | None = None, full: bool = True):
    """Run everything, write the table and figure; returns (sweeps, comparison or None)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    beam, tip, reduction, laws = model()
    exact = ROOTS**2 * np.sqrt(BENDING_STIFFNESS / MASS_PER_LENGTH) / LENGTH**2
    print("natural frequencies (Hz): full, reduced, Euler-Bernoulli")
    for values in zip(
        beam.natural_frequencies()[:3],
        reduction.structure.natural_frequencies()[:3],
        exact,
        strict=True,
    ):
        print("   " + "  ".join(f"{v / (2 * np.pi):9.3f}" for v in values))
    wn = beam.natural_frequencies()[0]
    comparison = None
    if full:
        comparison = compare_full_and_reduced(beam, tip, reduction, 1.2 * wn)
        for name, item in comparison.items():
            print(
                f"{name:8s} model at 1.2 omega_1, N = 1 N: amplitude {item['amplitude'] * 1e6:.4f}"
                f" um, energy {item['energy_per_cycle'] * 1e6:.5f} uJ per cycle, "
                f"{item['seconds']:.2f} s"
            )
    omegas = np.linspace(0.6, 1.9, frequencies) * wn
    sweeps = {
        name: fd.frequency_sweep(
            reduction.structure,
            fd.Jenkins(MU, TANGENTIAL),
            law,
            omegas,
            force_amplitude=FORCE,
            jobs=jobs,
            progress=False,
            steps_per_period=STEPS_PER_PERIOD,
        )
        for name, law in laws.items()
    }
    free = sweeps["free damper (N = 0)"]
    for name, sweep in sweeps.items():
        print(
            f"{name:42s} peak {np.abs(sweep.receptance).max() * 1e6:8.2f} um/N, "
            f"{fd.analysis.peak_reduction(sweep, free):5.1f} dB below the free damper"
        )
    rows = [
        [name, w, abs(h), np.angle(h), f, n, bool(ok)]
        for name, s in sweeps.items()
        for w, h, f, n, ok in zip(
            s.omega,
            s.receptance,
            s.friction_force_max,
            s.normal_force_max,
            s.converged,
            strict=True,
        )
    ]
    write_table(
        out / "blade_damper.csv",
        [
            "law",
            "omega [rad/s]",
            "|receptance| [m/N]",
            "phase [rad]",
            "friction_force_max [N]",
            "normal_force_max [N]",
            "converged",
        ],
        rows,
    )
    save_figure(figure(beam, tip, sweeps, omegas), out, "blade_damper")
    return sweeps, comparison


def figure(beam, tip, sweeps, omegas):
    import matplotlib.pyplot as plt

    fig, axis = plt.subplots(figsize=(8, 5), layout="constrained")
    hertz = omegas / (2 * np.pi)
    for name, sweep in sweeps.items():
        response = np.abs(sweep.receptance)
        axis.semilogy(hertz, response, label=name)
        bad = ~sweep.converged
        if bad.any():
            axis.semilogy(hertz[bad], response[bad], "rx")
    for label, extra, style in (
        ("free damper, full model's closed form", 0.0, ":"),
        ("stuck damper, full model's closed form", TANGENTIAL, "--"),
    ):
        axis.semilogy(
            hertz,
            np.abs(closed_form(beam, tip, omegas, extra)),
            style,
            color="k",
            lw=1,
            label=label,
        )
    axis.set_xlabel("frequency (Hz)")
    axis.set_ylabel("|tip receptance| (m/N)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(fontsize=8)
    axis.set_title(
        f"fricdamp {fd.__version__}: friction damper at a cantilever blade's tip\n"
        f"{ELEMENTS} elements reduced to tip + {MODES} modes (red x: no periodic orbit)",
        fontsize=9,
    )
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/blade_damper", type=Path)
    parser.add_argument("--frequencies", type=int, default=60)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    main(args.out, frequencies=args.frequencies, jobs=args.jobs)
    print(f"wrote {args.out}/blade_damper.csv and blade_damper.png")
