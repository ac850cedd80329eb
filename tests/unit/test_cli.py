"""The command line as a newcomer uses it: version, demo, a bad argument."""

import subprocess
import sys

import matplotlib
import pytest

from fricdamp import __version__
from fricdamp.cli import main

matplotlib.use("Agg")


def test_version():
    completed = subprocess.run(
        [sys.executable, "-m", "fricdamp", "--version"], capture_output=True, text=True, check=True
    )
    assert completed.stdout.strip() == f"fricdamp {__version__}"


def test_demo_compares_with_den_hartog_and_writes_its_figure(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Den Hartog closed form" in out
    exact = [line for line in out.splitlines() if "exact method" in line][0]
    difference = float(exact.split("relative difference")[1].strip(" ()"))
    assert abs(difference) < 1e-6
    assert (tmp_path / "coulomb_steady_state.png").stat().st_size > 1000
    assert (tmp_path / "report.html").exists() and (tmp_path / "config.toml").exists()
    # both papers' key figures, each from its study
    assert (tmp_path / "coelho2014" / "fig6_receptance.png").stat().st_size > 1000
    assert (tmp_path / "laffranchi2010" / "fig10_free_response_damping_ratio.png").exists()
    # each law's peak reduction, and where its up and down sweeps differ (from the summary)
    import json

    summary = json.loads((tmp_path / "coelho2014" / "summary.json").read_text())
    for law, bands in summary["coexisting_responses"].items():
        (line,) = [text for text in out.splitlines() if text.startswith(f"  {law}: peak")]
        assert ("up and down sweeps differ" in line) == bool(bands), line
        for band in bands:
            assert f"{band['from_omega_over_wn']:.2f}" in line
            assert f"{band['to_omega_over_wn']:.2f}" in line
    achieved = [line for line in out.splitlines() if "zeta desired" in line]
    for line in achieved:  # the target: within 10 % of the desired damping ratio
        desired = float(line.split("desired")[1].split("->")[0])
        value = float(line.split("achieved")[1].split("(")[0])
        assert abs(value / desired - 1) <= 0.10, line


def test_unknown_study_is_refused():
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "nobody2099"])
    assert info.value.code == 2


def test_fitted_values_are_written_in_a_configs_own_keys():
    from fricdamp.config import with_estimates
    from fricdamp.errors import ParameterError

    resolved = {
        "plant": {"type": "rotary", "inertia": 0.03, "torsional_stiffness": 9.0},
        "contact": [{"type": "coulomb", "friction_coefficient": 3e-3}],
        "law": [{"name": "passive", "parameters": {"normal_force": 10.0}}],
    }
    fitted = with_estimates(
        resolved,
        {
            "plant.mass": 0.0342,
            "plant.damping": 0.12,
            "contact.friction_coefficient": 3.3e-3,
            "law.normal_force": 12.0,
        },
    )
    assert fitted["plant"] == {
        "type": "rotary",
        "inertia": 0.0342,
        "torsional_stiffness": 9.0,
        "torsional_damping": 0.12,
    }
    assert fitted["contact"][0]["friction_coefficient"] == 3.3e-3
    assert fitted["law"][0]["parameters"]["normal_force"] == 12.0
    assert resolved["plant"]["inertia"] == 0.03  # the input left as it was
    ratio = with_estimates(
        {"plant": {"type": "oscillator", "mass": 1.0, "stiffness": 4.0, "damping_ratio": 0.1}},
        {"plant.damping": 0.5},
    )
    assert ratio["plant"] == {"type": "oscillator", "mass": 1.0, "stiffness": 4.0, "damping": 0.5}
    with pytest.raises(ParameterError, match="a chain plant has no config key"):
        with_estimates({"plant": {"type": "chain"}}, {"plant.mass": 1.0})


def test_identify_help_names_every_fit(capsys):
    from typing import get_args

    from fricdamp.config import IdentifyConfig

    with pytest.raises(SystemExit):
        main(["identify", "--help"])
    printed = capsys.readouterr().out
    for fit in get_args(IdentifyConfig.model_fields["fit"].annotation):
        assert fit in printed, fit
    assert "time_history_model" in printed
