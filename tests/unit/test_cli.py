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


def test_unknown_study_is_refused():
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "nobody2099"])
    assert info.value.code == 2
