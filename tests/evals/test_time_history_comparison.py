"""Numerical against experimental in the time domain: records replayed through a model
(a force record as the excitation, a normal-force record as a schedule), from Python and
from the command line, against a closed form and against the run that made the record."""

import json
from pathlib import Path

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import identify
from fricdamp.cli import main
from fricdamp.studies.coelho2014 import Rig
from fricdamp.studies.coelho2014 import laws as study_laws

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _case_c_record(steps: int = 1500, dt: float = 1e-3):
    rig = Rig()
    time = np.arange(steps + 1) * dt
    force = np.random.default_rng(7).normal(0.0, 1.0, time.size)
    result = fd.simulate(
        rig.plant,
        rig.contact,
        study_laws(rig)["case C"],
        fd.ForceSeries(time, force),
        dt=dt,
        duration=steps * dt,
    )
    return rig, time, force, result


def test_a_record_replayed_through_the_model_that_made_it_comes_back():
    # the normal force a case C run applied, replayed as a schedule with the run's force,
    # gives the run's displacement: each sample is held over the interval the law held it
    rig, time, force, original = _case_c_record()
    assert np.ptp(original.normal_force) > 1.0  # the law moved the normal force
    replayed = fd.simulate(
        rig.plant,
        rig.contact,
        identify.schedule_from(time, original.normal_force),
        fd.ForceSeries(time, force),
        dt=time[1],
        duration=time[-1],
    )
    scale = np.max(np.abs(original.displacement))
    assert np.max(np.abs(replayed.displacement - original.displacement)) <= 1e-12 * scale
    comparison = identify.compare_time_history(
        time, original.displacement, replayed.time, replayed.displacement
    )
    assert comparison.normalised_rms_error < 1e-12
    # the same record one sample late is far off: the comparison sees a misalignment
    late = identify.schedule_from(time, np.concatenate([[0.0], original.normal_force[:-1]]))
    shifted = fd.simulate(
        rig.plant, rig.contact, late, fd.ForceSeries(time, force), dt=time[1], duration=time[-1]
    )
    off = identify.compare_time_history(
        time, original.displacement, shifted.time, shifted.displacement
    )
    assert off.normalised_rms_error > 1e-3


def _linear_record(path: Path, start: float = 0.0) -> dict:
    """A linear oscillator forced by F0 sin(omega t) from rest: its displacement in closed
    form (particular and homogeneous solutions), sampled 2 000 times a forcing period."""
    mass, stiffness, damping, amplitude, omega = 2.0, 800.0, 1.2, 3.0, 17.0
    wn = np.sqrt(stiffness / mass)
    zeta = damping / (2.0 * np.sqrt(stiffness * mass))
    wd = wn * np.sqrt(1.0 - zeta**2)
    dt = 2 * np.pi / omega / 2000
    time = np.arange(int(round(3.0 / dt)) + 1) * dt
    # (k - m w^2) a - c w b = F0, c w a + (k - m w^2) b = 0 for x_p = a sin + b cos
    matrix = np.array(
        [
            [stiffness - mass * omega**2, -damping * omega],
            [damping * omega, stiffness - mass * omega**2],
        ]
    )
    a, b = np.linalg.solve(matrix, [amplitude, 0.0])
    c1 = -b  # x(0) = 0
    c2 = (zeta * wn * c1 - omega * a) / wd  # v(0) = 0
    displacement = (
        a * np.sin(omega * time)
        + b * np.cos(omega * time)
        + np.exp(-zeta * wn * time) * (c1 * np.cos(wd * time) + c2 * np.sin(wd * time))
    )
    identify.write_csv(
        path,
        {
            "time": time + start,
            "force": amplitude * np.sin(omega * time),
            "displacement": displacement,
        },
        {"time": "s", "force": "N", "displacement": "m"},
    )
    return {"mass": mass, "stiffness": stiffness, "damping": damping}


def _comparison_config(folder: Path, model: dict, law: str, record="record.csv") -> Path:
    path = folder / "compare.toml"
    path.write_text(
        f"""title = "closed form"
[identify]
fit = "compare_time_history"
file = "{record}"
[plant]
type = "oscillator"
mass = {model["mass"]}
stiffness = {model["stiffness"]}
damping = {model["damping"]}
[contact]
type = "jenkins"
friction_coefficient = 0.3
tangential_stiffness = 5000.0
{law}
"""
    )
    return path


def test_the_command_line_comparison_of_a_linear_record_against_its_closed_form(tmp_path):
    model = _linear_record(tmp_path / "record.csv")
    config = _comparison_config(
        tmp_path, model, '[law]\nname = "passive"\n[law.parameters]\nnormal_force = 0.0'
    )
    out = tmp_path / "out"
    assert main(["identify", str(config), "--out", str(out), "--quiet"]) == 0
    estimates = json.loads((out / "summary.json").read_text())["estimates"]
    # the force is a sine sampled 2 000 times a period, interpolated linearly: 1e-6 of it
    assert estimates["normalised_rms_error"] < 1e-5
    assert estimates["correlation"] > 1.0 - 1e-9
    table = np.loadtxt(out / "comparison.csv", delimiter=",", skiprows=1)
    assert table.shape[1] == 3 and table[0, 0] == 0.0
    assert np.max(np.abs(table[:, 2] - table[:, 1])) == pytest.approx(
        estimates["max_error"], rel=1e-12
    )
    assert (out / "fit.png").exists() and (out / "timeseries.npz").exists()
    # a model 2 % stiffer is seen
    stiffer = dict(model, stiffness=1.02 * model["stiffness"])
    config = _comparison_config(
        tmp_path, stiffer, '[law]\nname = "passive"\n[law.parameters]\nnormal_force = 0.0'
    )
    assert main(["identify", str(config), "--out", str(tmp_path / "stiffer"), "--quiet"]) == 0
    off = json.loads((tmp_path / "stiffer" / "summary.json").read_text())["estimates"]
    assert off["normalised_rms_error"] > 1e-2


def test_the_example_comparison_replays_the_rig_records_normal_force(tmp_path):
    out = tmp_path / "out"
    config = EXAMPLES / "identify_compare_time_history.toml"
    assert main(["identify", str(config), "--out", str(out), "--quiet"]) == 0
    estimates = json.loads((out / "summary.json").read_text())["estimates"]
    # the identified model against the synthesised record (noise 0.2 um of about 31 um RMS)
    assert 0.005 < estimates["normalised_rms_error"] < 0.06
    assert estimates["correlation"] > 0.998
    result = fd.SimulationResult.load(out / "timeseries.npz")
    record = fd.read_measurements(EXAMPLES / "data" / "rig_record.csv")
    np.testing.assert_array_equal(result.normal_force[:-1], record["normal_force"][:-1])


@pytest.mark.parametrize(
    "law, record_start, message",
    [
        ('[law]\nname = "passive"\n[law.parameters]\nnormal_force = 0.0', 0.5, "starts at 0.5 s"),
        ("", 0.0, "compare_time_history simulates the model: it needs law"),
        (
            '[law]\nname = "schedule"\n[law.parameters]\nfile = "record.csv"\ngain = 2.0',
            0.0,
            "law 'schedule' replays a normal-force record: it takes file",
        ),
        (
            '[law]\nname = "schedule"\n[law.parameters]\nfile = "record.csv"',
            0.0,
            "missing column(s) ['normal_force']",
        ),
    ],
)
def test_bad_comparisons_are_refused(tmp_path, capsys, law, record_start, message):
    model = _linear_record(tmp_path / "record.csv", start=record_start)
    config = _comparison_config(tmp_path, model, law)
    assert main(["identify", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert message in error, error
    if "normal_force" in message:  # the config key that named the file
        assert "law.parameters.file: " in error


def test_simulate_with_a_force_record_is_the_python_apis_force_series(tmp_path):
    time = np.arange(0.0, 2.0 + 1e-9, 0.002)
    force = np.random.default_rng(3).normal(0.0, 2.0, time.size)
    identify.write_csv(
        tmp_path / "force.csv", {"time": time, "force": force}, {"time": "s", "force": "N"}
    )
    config = tmp_path / "simulate.toml"
    config.write_text(
        """[plant]
type = "oscillator"
mass = 1.0
stiffness = 2.5e4
damping_ratio = 0.01
[contact]
type = "jenkins"
friction_coefficient = 0.2
tangential_stiffness = 5e4
[law]
name = "case-c"
[law.parameters]
gain = 5e5
eta = 1e-3
[excitation]
type = "force_series"
file = "force.csv"
scale = 0.5
[simulation]
dt = 0.001
duration = 2.0
"""
    )
    out = tmp_path / "out"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    loaded = fd.SimulationResult.load(out / "timeseries.npz")
    direct = fd.simulate(
        fd.Oscillator.from_damping_ratio(1.0, 2.5e4, 0.01),
        fd.Jenkins(0.2, 5e4),
        fd.laws.BoundaryLayer(gain=5e5, eta=1e-3),
        fd.ForceSeries(time, 0.5 * force),
        dt=0.001,
        duration=2.0,
    )
    np.testing.assert_array_equal(loaded.displacement, direct.displacement)
    # the resolved config names the record by its absolute path, and runs again as it is
    resolved = (out / "config.toml").read_text()
    assert str((tmp_path / "force.csv").resolve()) in resolved
    again = tmp_path / "again"
    assert main(["simulate", str(out / "config.toml"), "--out", str(again), "--quiet"]) == 0
    np.testing.assert_array_equal(
        fd.SimulationResult.load(again / "timeseries.npz").displacement, direct.displacement
    )
