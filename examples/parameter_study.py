"""Parameter study: case C's gain and boundary layer against its resonance peak and force level.

    python examples/parameter_study.py [OUT_DIR] [--frequencies 60] [--jobs N]

On the placeholder rig of the Coelho et al. study (spec/equations.md 3.2, normalised axes),
case C (N = g |P[u]| |tanh(u' / eta)|) is swept over a grid of gains g (0.5-8 times the
case-A gain kt / (2 mu)) and boundary layers eta (m/s) with ``fricdamp.parameter_study``:
a receptance sweep over 0.5-2 omega_n per combination, on a process pool (``--jobs``,
default all cores). Writes parameter_study.csv (per combination: the resonance peak and its
reduction against the free damper N = 0 in dB, the largest friction and normal forces and
energy per cycle, the frequencies with a periodic orbit), parameter_study.png (the
reduction as a map over the grid) and parameter_study_receptances.png to OUT_DIR (default
runs/parameter_study). The command-line form of the same study is
``fricdamp sweep examples/study_case_c.toml``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.runs import save_figure, write_table
from fricdamp.studies.coelho2014 import Rig

GAIN_FACTORS = (0.5, 1.0, 2.0, 4.0, 8.0)  # times kt / (2 mu)
ETAS = (1e-4, 1e-3, 1e-2, 1e-1)  # m/s
STEPS_PER_PERIOD = 400


def main(
    out: Path,
    *,
    frequencies: int = 60,
    jobs: int | None = None,
    gain_factors=GAIN_FACTORS,
    etas=ETAS,
) -> fd.ParameterStudy:
    """Run the study, write its CSV and figures to out, print a line per combination."""
    rig = Rig()
    case_a_gain = rig.contact.tangential_stiffness / (2 * rig.friction_coefficient)
    study = fd.parameter_study(
        rig.plant,
        rig.contact,
        fd.laws.BoundaryLayer(gain=case_a_gain, eta=1e-3),
        np.linspace(0.5, 2.0, frequencies) * rig.natural_frequency,
        force_amplitude=rig.force_amplitude,
        grid={"law.gain": [f * case_a_gain for f in gain_factors], "law.eta": list(etas)},
        jobs=jobs,
        progress=False,
        steps_per_period=STEPS_PER_PERIOD,
    )
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "parameter_study.csv", *study.table())
    note = "placeholder rig (spec 3.2), not the paper's numbers"
    save_figure(
        study.plot(title=f"Case C: resonance peak reduction against N = 0\n({note})"),
        out,
        "parameter_study",
    )
    save_figure(
        study.plot_receptances(title=f"Case C ({note})"), out, "parameter_study_receptances"
    )
    for k, (gain, eta) in enumerate(study.values):
        print(
            f"gain {gain / case_a_gain:4.1f} x kt/(2 mu), eta {eta:7.1e} m/s: peak "
            f"-{study.peak_reduction[k]:5.1f} dB, friction max "
            f"{study.friction_force_max[k]:5.2f} N, N max {study.normal_force_max[k]:6.1f} N, "
            f"{study.converged[k]}/{frequencies} periodic"
        )
    return study


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/parameter_study", type=Path)
    parser.add_argument("--frequencies", type=int, default=60)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    main(args.out, frequencies=args.frequencies, jobs=args.jobs)
