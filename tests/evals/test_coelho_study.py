"""The Coelho et al. study runs end to end and writes its figures, tables and summary."""

import json

import matplotlib
import pytest

from fricdamp.cli import main
from fricdamp.studies import coelho2014

matplotlib.use("Agg")


@pytest.mark.slow
def test_study_writes_everything_and_reports_the_claims(tmp_path):
    summary = coelho2014.run(tmp_path, n_frequencies=12, jobs=1, progress=False)
    for name in (
        "fig2_hysteresis.png",
        "fig6_receptance.png",
        "fig8_constant_normal_force.png",
        "receptance_cases.csv",
        "receptance_constant_normal_force.csv",
        "hysteresis_loops.csv",
        "metrics.csv",
        "summary.json",
    ):
        assert (tmp_path / name).stat().st_size > 100, name
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["metrics"].keys() == summary["metrics"].keys()
    # what the reconstruction must show whatever the gains: case A beats the bare system at
    # resonance, and is exactly the optimum-gain Jenkins loop there
    assert summary["metrics"]["case A"]["reduction_at_wn_vs_passive"] > 10
    assert len(summary["paper_claims"]) == 5
    assert "placeholder" in saved["note"]


@pytest.mark.slow
def test_reproduce_command(tmp_path, capsys):
    assert (
        main(
            ["reproduce", "coelho2014", "--out", str(tmp_path), "--frequencies", "4", "--jobs", "1"]
        )
        == 0
    )
    assert "paper_claims" not in capsys.readouterr().err
    assert (tmp_path / "summary.json").exists()
