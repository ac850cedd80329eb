"""Parameter study: case C's gain and boundary layer against its resonance peak and force level.

    python examples/parameter_study.py [OUT_DIR] [--frequencies 60] [--jobs N]

On the placeholder rig of the Coelho et al. study (spec/equations.md 3.2, normalised axes),
case C (N = g |P[u]| |tanh(u' / eta)|) is swept over a grid of gains g (as multiples of the
case-A gain kt / (2 mu)) and boundary layers eta (m/s). Each combination is a receptance
sweep over 0.5-2 omega_n; the metrics are the resonance peak reduction against the free
damper (N = 0) in dB, the largest friction force and the largest normal force over the
sweep, and how many frequencies have a periodic orbit. Writes parameter_study.csv and
parameter_study.png (the reduction as a map over the grid) to OUT_DIR (default
runs/parameter_study).

The grid runs one sweep per combination on a process pool (``--jobs``, default all cores);
each sweep runs serially so its continuation from frequency to frequency is intact.
"""

from __future__ import annotations

import argparse
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.analysis import peak_reduction
from fricdamp.studies.coelho2014 import Rig

GAIN_FACTORS = (0.5, 1.0, 2.0, 4.0, 8.0)
ETAS = (1e-4, 1e-3, 1e-2, 1e-1)  # m/s
STEPS_PER_PERIOD = 400


def sweep_rig(law, omegas, steps_per_period: int):
    """One serial receptance sweep of ``law`` on the placeholder rig."""
    rig = Rig()
    return fd.frequency_sweep(
        rig.plant,
        rig.contact,
        law,
        omegas,
        force_amplitude=rig.force_amplitude,
        jobs=1,
        progress=False,
        steps_per_period=steps_per_period,
    )


def sweep_case_c(gain_factor: float, eta: float, omegas, steps_per_period: int):
    """Case C's sweep at one (gain factor, eta)."""
    rig = Rig()
    gain = gain_factor * rig.contact.tangential_stiffness / (2 * rig.friction_coefficient)
    return sweep_rig(fd.laws.BoundaryLayer(gain=gain, eta=eta), omegas, steps_per_period)


def study(
    gain_factors=GAIN_FACTORS,
    etas=ETAS,
    *,
    frequencies: int = 60,
    steps_per_period: int = STEPS_PER_PERIOD,
    jobs: int | None = None,
) -> list[dict]:
    """One row of metrics per (gain factor, eta), in grid order (gain factors outer)."""
    rig = Rig()
    omegas = np.linspace(0.5, 2.0, frequencies) * rig.natural_frequency
    free = sweep_rig(fd.laws.Passive(0.0), omegas, steps_per_period)
    grid = [(g, e) for g in gain_factors for e in etas]
    workers = jobs or os.cpu_count() or 1
    arguments = ([g for g, _ in grid], [e for _, e in grid])
    extra = ([omegas] * len(grid), [steps_per_period] * len(grid))
    if workers > 1 and len(grid) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            sweeps = list(pool.map(sweep_case_c, *arguments, *extra))
    else:
        sweeps = [sweep_case_c(*item) for item in zip(*arguments, *extra, strict=True)]
    rows = []
    for (gain_factor, eta), sweep in zip(grid, sweeps, strict=True):
        rows.append(
            {
                "gain_factor": gain_factor,
                "eta_m_per_s": eta,
                "peak_reduction_dB": peak_reduction(sweep, free),
                "peak_receptance_m_per_N": float(np.nanmax(np.abs(sweep.receptance))),
                "friction_force_max_N": float(np.nanmax(sweep.friction_force_max)),
                "normal_force_max_N": float(np.nanmax(sweep.normal_force_max)),
                "converged": int(sweep.converged.sum()),
                "frequencies": int(omegas.size),
            }
        )
    return rows


def main(
    out: Path,
    *,
    frequencies: int = 60,
    jobs: int | None = None,
    gain_factors=GAIN_FACTORS,
    etas=ETAS,
) -> list[dict]:
    """Run the study, write its CSV and figure to out, print a line per combination."""
    out.mkdir(parents=True, exist_ok=True)
    rows = study(gain_factors, etas, frequencies=frequencies, jobs=jobs)
    header = list(rows[0])
    lines = [",".join(header)] + [",".join(repr(row[k]) for k in header) for row in rows]
    (out / "parameter_study.csv").write_text("\n".join(lines) + "\n")
    _figure(rows, out / "parameter_study.png")
    for row in rows:
        print(
            f"gain {row['gain_factor']:4.1f} x kt/(2 mu), eta {row['eta_m_per_s']:7.1e} m/s: "
            f"peak -{row['peak_reduction_dB']:5.1f} dB, friction max "
            f"{row['friction_force_max_N']:5.2f} N, N max {row['normal_force_max_N']:6.1f} N, "
            f"{row['converged']}/{row['frequencies']} periodic"
        )
    return rows


def _figure(rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gains = sorted({row["gain_factor"] for row in rows})
    etas = sorted({row["eta_m_per_s"] for row in rows})
    values = np.full((len(gains), len(etas)), np.nan)
    labels = np.full((len(gains), len(etas)), "", dtype=object)
    for row in rows:
        i, j = gains.index(row["gain_factor"]), etas.index(row["eta_m_per_s"])
        values[i, j] = row["peak_reduction_dB"]
        labels[i, j] = (
            f"{row['peak_reduction_dB']:.1f} dB\n{row['converged']}/{row['frequencies']} periodic"
        )
    figure, axis = plt.subplots(figsize=(7.0, 4.6), constrained_layout=True)
    image = axis.imshow(values, origin="lower", cmap="viridis", aspect="auto")
    middle = np.nanmean([np.nanmin(values), np.nanmax(values)])
    for i in range(len(gains)):
        for j in range(len(etas)):
            colour = "k" if values[i, j] > middle else "w"
            axis.text(j, i, labels[i, j], ha="center", va="center", color=colour, fontsize=8)
    axis.set_xticks(range(len(etas)), [f"{e:g}" for e in etas])
    axis.set_yticks(range(len(gains)), [f"{g:g}" for g in gains])
    axis.set_xlabel("boundary layer eta (m/s)")
    axis.set_ylabel("gain / (kt / 2 mu)")
    axis.set_title(
        "Case C: resonance peak reduction against N = 0, and frequencies with a periodic\n"
        "orbit (placeholder rig (spec 3.2), not the paper's numbers)",
        fontsize=10,
    )
    figure.colorbar(image, ax=axis, label="dB")
    figure.savefig(path, dpi=110)
    plt.close(figure)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/parameter_study", type=Path)
    parser.add_argument("--frequencies", type=int, default=60)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    main(args.out, frequencies=args.frequencies, jobs=args.jobs)
