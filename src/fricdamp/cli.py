"""Command line: thin; parses, calls the library, prints. Nothing imports it."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__


def _demo(out: Path, quiet: bool) -> int:
    """Den Hartog check, then both papers' key figures on reduced settings."""
    import fricdamp as fd

    out.mkdir(parents=True, exist_ok=True)
    say = (lambda *a: None) if quiet else print
    plant = fd.Oscillator(mass=1.0, stiffness=1.0, damping=0.0)
    ratio, slip = 0.8, 0.3
    omega = ratio * plant.natural_frequency
    period = 2 * np.pi / omega
    excitation = fd.Harmonic(amplitude=1.0, omega=omega)
    start = time.perf_counter()
    contact, law = fd.Coulomb(1.0), fd.laws.Passive(slip)

    def run(**kwargs):
        return fd.simulate(plant, contact, law, excitation, **kwargs)

    settle = run(dt=period / 50, duration=200 * period, save_every=50)
    last = run(dt=period / 20000, duration=period, initial_state=settle.final_state)
    lu = run(dt=period / 50, duration=200 * period, method="lu2006")
    elapsed = time.perf_counter() - start
    u = np.sin(np.pi / ratio) / (ratio * (1 + np.cos(np.pi / ratio)))
    den_hartog = np.sqrt(1 / (1 - ratio**2) ** 2 - (slip * u) ** 2)
    x = last.displacement
    i = int(np.argmax(x))
    a, b, c = x[max(i - 1, 0)], x[i], x[min(i + 1, x.size - 1)]
    # peak between output samples: vertex of the parabola through the top three samples
    amplitude = b - 0.125 * (c - a) ** 2 / (a - 2 * b + c) if a - 2 * b + c < 0 else b
    x_lu = lu.displacement[-50:]
    amplitude_lu = 0.5 * (x_lu.max() - x_lu.min())
    say(f"fricdamp {__version__} demo: forced Coulomb oscillator, r = {ratio}, Ff/F0 = {slip}")
    say(f"  Den Hartog closed form    X k/F0 = {den_hartog:.9f}")
    say(
        f"  exact method (dt = T/50)  X k/F0 = {amplitude:.9f}  "
        f"(relative difference {amplitude / den_hartog - 1:+.1e})"
    )
    say(
        f"  lu2006       (dt = T/50)  X k/F0 = {amplitude_lu:.9f}  "
        f"(relative difference {amplitude_lu / den_hartog - 1:+.1e})"
    )
    say(f"  ({elapsed:.2f} s; the first run after installing also compiles the kernel, ~30 s)")
    from .plotting import _pyplot

    plt = _pyplot()
    figure = last.plot(title="Steady state of the forced Coulomb oscillator (exact method)")
    path = out / "coulomb_steady_state.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    say(f"  figure: {path}")

    from .studies import coelho2014, laffranchi2010

    start = time.perf_counter()
    coelho = coelho2014.run(out / "coelho2014", n_frequencies=30, progress=False)
    say(
        f"coelho2014 (30 frequencies; full study: fricdamp reproduce coelho2014), "
        f"{time.perf_counter() - start:.0f} s: Figs. 2, 6, 8 in {out / 'coelho2014'}/"
    )
    for law, values in coelho["metrics"].items():
        if law.startswith("case"):
            say(f"  {law}: peak {values['peak_reduction_vs_passive_dB']:.1f} dB below passive N=0")
    start = time.perf_counter()
    laffranchi = laffranchi2010.run(out / "laffranchi2010", **DEMO_LAFFRANCHI)
    say(
        f"laffranchi2010 (reduced; full study: fricdamp reproduce laffranchi2010), "
        f"{time.perf_counter() - start:.0f} s: Figs. 4-6, 9, 10 in {out / 'laffranchi2010'}/"
    )
    for row in laffranchi["free_response"]:
        say(
            f"  zeta desired {row['zeta_desired']:.2f} -> achieved {row['zeta_achieved']:.3f} "
            f"(without force sensor {row['sensorless_zeta_achieved']:.3f})"
        )
    for row in laffranchi["damping_regulation"]:
        say(
            f"  damping desired {row['c_desired']:.2f} -> fitted {row['c_fitted']:.3f} N m s/rad "
            f"(force saturated {100 * row['force_saturated_fraction']:.0f} % of the time)"
        )
    return 0


#: the demo's reduced VPDA study (the full one is ``fricdamp reproduce laffranchi2010``)
DEMO_LAFFRANCHI = {
    "damping_targets": (0.8, 4.0, 10.0),
    "damping_ratio_targets": (0.2, 0.4, 0.7),
    "friction_normal_forces": (30.0, 60.0, 90.0),
    "force_loop_frequencies": (5.0, 20.0, 100.0, 300.0),
}


def _reproduce(args) -> int:
    import json

    from .studies import coelho2014, laffranchi2010

    out = args.out or Path("runs") / args.study
    start = time.perf_counter()
    if args.study == "laffranchi2010":
        summary = laffranchi2010.run(out)
        if not args.quiet:
            print(f"laffranchi2010 re-created in {time.perf_counter() - start:.0f} s: {out}/")
            print(json.dumps(summary["targets"], indent=2))
        return 0
    if args.frequencies < 2:
        print("fricdamp: --frequencies must be at least 2", file=sys.stderr)
        return 2
    summary = coelho2014.run(
        out, n_frequencies=args.frequencies, jobs=args.jobs, progress=not args.quiet
    )
    if not args.quiet:
        print(f"coelho2014 re-created in {time.perf_counter() - start:.0f} s: {out}/")
        print(json.dumps(summary["paper_claims"], indent=2))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="fricdamp",
        description="Exact simulation of structures with semi-active friction dampers.",
        epilog="example: fricdamp demo --out runs/demo",
    )
    parser.add_argument("--version", action="version", version=f"fricdamp {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the demonstration (example: fricdamp demo)")
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("runs/demo"),
        help="folder for the figures (default runs/demo)",
    )
    demo.add_argument("--quiet", action="store_true", help="print nothing")
    reproduce = commands.add_parser(
        "reproduce", help="re-create a paper's figures (example: fricdamp reproduce coelho2014)"
    )
    reproduce.add_argument("study", choices=["coelho2014", "laffranchi2010"], help="which paper")
    reproduce.add_argument(
        "--out", type=Path, default=None, help="output folder (default runs/<study>)"
    )
    reproduce.add_argument(
        "--frequencies",
        type=int,
        default=120,
        help="frequencies per receptance curve (coelho2014; default 120)",
    )
    reproduce.add_argument(
        "--jobs", type=int, default=None, help="parallel processes (default: all cores)"
    )
    reproduce.add_argument("--quiet", action="store_true", help="no progress bars or output")
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo(args.out, args.quiet)
    if args.command == "reproduce":
        return _reproduce(args)
    return 2  # pragma: no cover


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
