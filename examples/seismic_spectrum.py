"""Response spectra of friction-braced frames: for which structures does the brace help?

    python examples/seismic_spectrum.py [OUT_DIR] [--periods 30] [--records 3] [--jobs N]

One-storey frames of 1000 kg and 2 % damping with natural periods 0.1-3 s, each braced by a
Jenkins damper scaled to it (kt = 2 k, mu = 0.3): free (the frame's own elastic spectrum),
passive (slip force 5 % of the weight, mu N = 0.05 m g) and case C (g = 2 kt / (2 mu),
eta = 0.05 m/s), under a suite of synthetic Kanai-Tajimi records (examples/seismic.py's,
seeds 0, 1, ...; not measured earthquakes). One ``fricdamp.time_history_study`` with a list
grid (each combination sets the frame's stiffness and the brace's together) gives the mean
over the records of the peak drift, absolute acceleration and drift reduction against the
free brace per period and brace. Writes
seismic_spectrum.csv and seismic_spectrum.png to OUT_DIR (default runs/seismic_spectrum).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.runs import save_figure, write_table

MASS, DAMPING_RATIO, MU, GRAVITY = 1000.0, 0.02, 0.3, 9.80665
SEISMIC = Path(__file__).parent / "seismic.py"


def _seismic():
    spec = importlib.util.spec_from_file_location("seismic", SEISMIC)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(
    out: Path, *, periods: int = 30, records: int = 3, jobs: int | None = None
) -> dict[str, fd.TimeHistoryStudy]:
    """Run the spectra; write the table and the figure; returns brace -> study."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    seismic = _seismic()
    suite = {f"record {k}": seismic.ground_motion(k, 3.0) for k in range(records)}
    natural_periods = np.geomspace(0.1, 3.0, periods)
    stiffnesses = MASS * (2 * np.pi / natural_periods) ** 2
    base = fd.Oscillator.from_damping_ratio(MASS, float(stiffnesses[0]), DAMPING_RATIO)
    braces = {
        "free brace (N = 0)": fd.laws.Passive(0.0),
        "passive, mu N = 0.05 m g": fd.laws.Passive(0.05 * MASS * GRAVITY / MU),
        "case C": fd.laws.BoundaryLayer(gain=1.0, eta=5e-2),
    }
    studies = {}
    for name, law in braces.items():
        grid = [
            {
                "plant.stiffness": float(k),
                # the frame's damping ratio kept at 2 % as k changes
                "plant.damping": float(2 * DAMPING_RATIO * math.sqrt(k * MASS)),
                "contact.tangential_stiffness": float(2 * k),
            }
            | ({"law.gain": float(2 * (2 * k) / (2 * MU))} if name == "case C" else {})
            for k in stiffnesses
        ]
        studies[name] = fd.time_history_study(
            base,
            fd.Jenkins(MU, float(2 * stiffnesses[0])),
            law,
            suite,
            dt=seismic.DT,
            duration=seismic.DURATION,
            grid=grid,
            jobs=jobs,
            progress=False,
        )
    rows = []
    for i, period in enumerate(natural_periods):
        row = [float(period)]
        for study in studies.values():
            row += [
                float(study.mean("peak_displacement")[i]),
                float(study.mean("peak_absolute_acceleration")[i]),
                float(study.mean("peak_reduction")[i]),
            ]
        rows.append(row)
    header = ["period [s]"]
    for name in studies:
        header += [f"{name}: drift [m]", f"{name}: |a| [m/s^2]", f"{name}: reduction [dB]"]
    write_table(out / "seismic_spectrum.csv", header, rows)
    save_figure(figure(natural_periods, studies), out, "seismic_spectrum")
    return studies


def figure(periods, studies):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    for name, study in studies.items():
        style = "k-" if name.startswith("free") else "o-"
        label = f"{name}: the elastic spectrum" if name.startswith("free") else name
        drift = 1e3 * study.mean("peak_displacement")
        axes[0].loglog(periods, drift, style, ms=3, label=label)
        axes[1].loglog(periods, study.mean("peak_absolute_acceleration"), style, ms=3, label=name)
    axes[0].set_ylabel("mean peak drift (mm)")
    axes[1].set_ylabel("mean peak absolute acceleration (m/s^2)")
    for axis in axes:
        axis.set_xlabel("natural period of the frame (s)")
        axis.grid(True, which="both", alpha=0.3)
        axis.legend(fontsize=8)
    fig.suptitle(
        f"fricdamp {fd.__version__}: friction-braced frames (kt = 2 k), mean over "
        f"{len(next(iter(studies.values())).records)} synthetic records",
        fontsize=10,
    )
    return fig


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/seismic_spectrum", type=Path)
    parser.add_argument("--periods", type=int, default=30)
    parser.add_argument("--records", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=None)
    arguments = parser.parse_args()
    result = main(
        arguments.out, periods=arguments.periods, records=arguments.records, jobs=arguments.jobs
    )
    for name, study in result.items():
        if name.startswith("free"):
            continue
        reduction = study.mean("peak_reduction")
        print(
            f"{name:26s} drift reduction {reduction.min():5.1f} to {reduction.max():5.1f} dB "
            f"(median {np.median(reduction):4.1f} dB) over periods 0.1-3 s"
        )
    print(f"wrote {arguments.out}/seismic_spectrum.csv and .png")
