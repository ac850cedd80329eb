"""The command line end to end, as a newcomer uses it: every example config, bad configs,
run folders, and a sweep killed with SIGKILL and resumed."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import __version__
from fricdamp.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "fricdamp", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_simulate_writes_a_complete_run_folder_and_repeats_bit_for_bit(tmp_path):
    out = tmp_path / "run"
    assert (
        main(["simulate", str(EXAMPLES / "simulate_case_a.toml"), "--out", str(out), "--quiet"])
        == 0
    )
    for name in (
        "config.toml",
        "run.json",
        "summary.json",
        "timeseries.npz",
        "statistics.csv",
        "time_response.png",
        "time_response.svg",
        "report.html",
    ):
        assert (out / name).stat().st_size > 0, name
    info = json.loads((out / "run.json").read_text())
    assert info["fricdamp_version"] == __version__ and info["status"] == "finished"
    assert info["command"] == "simulate" and info["seed"] == 0
    report = (out / "report.html").read_text()
    assert "data:image/png;base64," in report and "statistics" in report
    summary = json.loads((out / "summary.json").read_text())
    assert summary["energy_balance_residual_J"] < 1e-9 * max(summary["input_work_J"], 1.0)
    # the resolved config reproduces the run exactly
    again = tmp_path / "again"
    assert main(["simulate", str(out / "config.toml"), "--out", str(again), "--quiet"]) == 0
    first, second = np.load(out / "timeseries.npz"), np.load(again / "timeseries.npz")
    for name in ("time", "displacement", "friction_force", "normal_force"):
        np.testing.assert_array_equal(first[name], second[name])
    # and reads back whole in Python: its statistics are the summary's
    loaded = fd.SimulationResult.load(out / "timeseries.npz")
    assert loaded.status == "ok" and loaded.time.size == first["time"].size
    assert float(np.abs(loaded.displacement).max()) == pytest.approx(
        float(loaded.statistics.max_abs_displacement.max()), rel=1e-12
    )


@pytest.mark.parametrize(
    "name, expected",
    [
        ("identify_free_decay.toml", {"damping": (0.12, 0.03)}),
        ("identify_friction_line.toml", {"coefficient": (3.3e-3, 0.02)}),
        (
            "identify_jenkins_loop.toml",
            {"friction_coefficient": (0.2, 0.02), "tangential_stiffness": (5e4, 0.05)},
        ),
        ("identify_receptance.toml", {"mass": (1.0, 0.02), "stiffness": (2.5e4, 0.02)}),
        ("identify_compare_receptance.toml", {"rms_error_db": (0.0, 0.5)}),
        (
            "identify_transmissibility.toml",
            {
                "natural_frequency": (np.sqrt(1.579e5 / 1000.0), 0.003),
                "damping_ratio": (0.02, 0.05),
                "stiffness": (1.579e5, 0.006),
            },
        ),
    ],
)
def test_identify_examples(tmp_path, name, expected):
    out = tmp_path / "fit"
    assert main(["identify", str(EXAMPLES / name), "--out", str(out), "--quiet"]) == 0
    estimates = json.loads((out / "summary.json").read_text())["estimates"]
    for key, (value, tolerance) in expected.items():
        if value == 0.0:  # an error figure: below the tolerance, in its own unit
            assert abs(estimates[key]) < tolerance
        else:
            assert estimates[key] == pytest.approx(value, rel=tolerance)
    assert (out / "fit.svg").exists() and (out / "estimates.csv").exists()


def test_identify_prints_each_estimate_with_its_standard_error(tmp_path, capsys):
    assert (
        main(["identify", str(EXAMPLES / "identify_friction_line.toml"), "--out", str(tmp_path)])
        == 0
    )
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    error = summary["standard_errors"]["coefficient"]
    assert f"coefficient = {summary['estimates']['coefficient']:.6g} +- {error:.2g}," in printed
    # a figure without a standard error is printed bare
    r_squared = printed.split("r_squared = ", 1)[1].splitlines()[0].split(",")[0]
    assert "+-" not in r_squared and float(r_squared) > 0.99


def test_comparison_config_without_its_model_is_refused(tmp_path, capsys):
    path = tmp_path / "compare.toml"
    path.write_text('[identify]\nfit = "compare_receptance"\nfile = "x.csv"\n')
    assert main(["identify", str(path)]) == 2
    error = capsys.readouterr().err
    assert "compare_receptance needs plant, contact, law, identify.force_amplitude" in error


def test_a_comparison_with_a_saved_sweep_equals_the_one_that_sweeps_the_model(tmp_path, capsys):
    # the example's model swept at the measured frequencies and saved (as a fricdamp sweep
    # run writes it): compared from the file, the same figures as sweeping the model
    from fricdamp import config as configs

    config = EXAMPLES / "identify_compare_receptance.toml"
    settings = configs.load(config, "identify")
    data = (EXAMPLES / settings.identify.file).resolve()
    measured = fd.read_measurements(data)
    plant, contact, law = configs.build(settings, config)
    sweep = fd.frequency_sweep(
        plant,
        contact,
        law,
        measured["omega"],
        force_amplitude=settings.identify.force_amplitude,
        jobs=1,
        progress=False,
    )
    sweep.save(tmp_path / "model_sweep.csv")
    path = tmp_path / "saved.toml"
    path.write_text(
        f'[identify]\nfit = "compare_receptance"\nfile = "{data}"\nsimulated = "model_sweep.csv"\n'
    )
    assert main(["identify", str(path), "--out", str(tmp_path / "saved"), "--quiet"]) == 0
    assert main(["identify", str(config), "--out", str(tmp_path / "model"), "--quiet"]) == 0
    saved, model = (
        json.loads((tmp_path / name / "summary.json").read_text())["estimates"]
        for name in ("saved", "model")
    )
    assert saved == model
    # the resolved config names the sweep by its absolute path
    assert str(tmp_path / "model_sweep.csv") in (tmp_path / "saved" / "config.toml").read_text()
    # a model and a saved sweep at once, or a base-motion sweep, are refused
    path.write_text(path.read_text() + "force_amplitude = 1.0\n")
    assert main(["identify", str(path), "--out", str(tmp_path / "both")]) == 2
    assert "a model or a saved sweep (identify.simulated), not both" in capsys.readouterr().err
    base = fd.frequency_sweep(
        plant,
        contact,
        law,
        measured["omega"][:3],
        base_amplitude=1e-4,
        jobs=1,
        progress=False,
    )
    base.save(tmp_path / "model_sweep.csv")
    path.write_text(path.read_text().replace("force_amplitude = 1.0\n", ""))
    assert main(["identify", str(path), "--out", str(tmp_path / "base")]) == 2
    assert "is a base-motion sweep" in capsys.readouterr().err


BAD = {
    "unknown key": (
        '[plant]\ntype = "oscillator"\nmass = 1.0\nstiffness = 1.0\ncolour = 3\n',
        "plant.colour: unknown key",
    ),
    "wrong type": (
        '[plant]\ntype = "oscillator"\nmass = "heavy"\nstiffness = 1.0\n',
        "plant.mass: Input should be a valid number",
    ),
    "out of range": (
        '[plant]\ntype = "oscillator"\nmass = -1.0\nstiffness = 1.0\n',
        "plant.mass: Input should be greater than 0",
    ),
}
REST = (
    '[contact]\ntype = "coulomb"\nfriction_coefficient = 0.3\n[law]\nname = "passive"\n'
    "[law.parameters]\nnormal_force = 1.0\n[simulation]\ndt = 0.01\nduration = 1.0\n"
)


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_names_file_key_and_expectation(tmp_path, case, capsys):
    text, message = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text + REST)
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err
    assert str(path) in error and message in error
    assert not (tmp_path / "out").exists()  # nothing written for a refused config


def test_bad_law_parameter_and_physics_errors(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(
        REST.replace("normal_force = 1.0", "normal_farce = 1.0").replace(
            "[contact]", '[plant]\ntype = "oscillator"\nmass = 1.0\nstiffness = 1.0\n[contact]'
        )
    )
    assert main(["simulate", str(path), "--quiet"]) == 2
    assert "normal_farce" in capsys.readouterr().err


def _sweep_config(tmp_path, count=60):
    text = (EXAMPLES / "sweep_case_c.toml").read_text().replace("count = 24", f"count = {count}")
    path = tmp_path / "sweep.toml"
    path.write_text(text)
    return path


def test_sweep_killed_with_sigkill_resumes_without_loss_or_recomputation(tmp_path):
    config = _sweep_config(tmp_path)
    reference = tmp_path / "reference"
    done = run_cli("sweep", config, "--out", reference, "--jobs", "1", "--quiet")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "interrupted"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fricdamp",
            "sweep",
            str(config),
            "--out",
            str(out),
            "--jobs",
            "1",
            "--quiet",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    points = out / "points"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        if points.exists() and len(list(points.glob("*.npz"))) >= 5:
            break
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    finished = {p.name: p.stat().st_mtime_ns for p in points.glob("*.npz")}
    assert 5 <= len(finished) < 60, "the sweep was not interrupted in the middle"
    for path in points.glob("*.npz"):  # every finished file is whole
        np.load(path)
    refused = run_cli("sweep", config, "--out", out, "--jobs", "1")
    assert refused.returncode == 2 and "--resume" in refused.stderr
    resumed = run_cli("sweep", config, "--out", out, "--jobs", "2", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert f"resuming: {len(finished)} finished points" in resumed.stdout
    for name, stamp in finished.items():  # none recomputed
        assert (points / name).stat().st_mtime_ns == stamp
    assert len(list(points.glob("*.npz"))) == 60
    assert (out / "sweep.csv").read_text() == (reference / "sweep.csv").read_text()


def test_example_study_configs(tmp_path):
    from fricdamp.config import study_options
    from fricdamp.studies import coelho2014, laffranchi2010

    assert study_options(EXAMPLES / "coelho2014.toml", coelho2014.run)["n_frequencies"] == 40
    options = study_options(EXAMPLES / "laffranchi2010.toml", laffranchi2010.run)
    assert options["damping_ratio_targets"] == (0.2, 0.4, 0.7)
    bad = tmp_path / "bad.toml"
    bad.write_text("n_frequencies = 'many'\n")
    with pytest.raises(ValueError, match="n_frequencies: expected a number"):
        study_options(bad, coelho2014.run)
    bad.write_text("rig = 3\n")
    with pytest.raises(ValueError, match="cannot be set"):
        study_options(bad, coelho2014.run)


@pytest.mark.slow
def test_reproduce_with_example_configs_writes_reports(tmp_path):
    for study in ("coelho2014", "laffranchi2010"):
        out = tmp_path / study
        done = run_cli(
            "reproduce", study, "--config", EXAMPLES / f"{study}.toml", "--out", out, "--quiet"
        )
        assert done.returncode == 0, done.stderr
        assert (out / "report.html").stat().st_size > 10_000
        assert json.loads((out / "run.json").read_text())["status"] == "finished"
        import tomllib

        resolved = tomllib.loads((out / "config.toml").read_text())
        given = tomllib.loads((EXAMPLES / f"{study}.toml").read_text())
        assert all(resolved[key] == value for key, value in given.items())  # and defaults too
        assert len(resolved) > len(given)
    shutil.rmtree(tmp_path)


def test_sweep_config_period_budgets_reach_the_solver(tmp_path):
    import csv

    text = (EXAMPLES / "sweep_case_c.toml").read_text().replace("count = 24", "count = 3")
    path = tmp_path / "budget.toml"
    path.write_text(
        text.replace('solver = "auto"', 'solver = "marching"')
        .replace("max_periods = 2000", "max_periods = 6")
        .replace("stagnation_periods = 300", "stagnation_periods = 2")
        .replace("window_periods = 20", "window_periods = 4")
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    assert len(rows) == 3
    for row in rows:  # marching stops at the budgets instead of converging
        assert row["converged"] == "False" and "(marching)" in row["error"]
        periods = int(row["error"].split(" periods")[0].rsplit(" ", 1)[1])
        assert periods <= 6 + 2
        assert "the 4 periods after" in row["error"]  # the window reached the solver too
    summary = json.loads((out / "summary.json").read_text())["up"]
    assert summary["not_converged_rad_s"] == [float(row["omega [rad/s]"]) for row in rows]
    # the command line's table is a sweep to Python: every row as written
    loaded = fd.FrequencySweep.load(out / "sweep.csv")
    assert loaded.errors == tuple(row["error"] for row in rows) and not loaded.converged.any()
    assert loaded.periods_integrated.tolist() == [int(row["periods_integrated"]) for row in rows]
    assert summary["failed_rad_s"] == [] and summary["converged"] == 0
    path.write_text(text.replace("stagnation_periods = 300", "stagnation_periods = 0"))
    assert main(["sweep", str(path), "--out", str(tmp_path / "refused"), "--quiet"]) == 2


def test_sweep_config_can_write_a_universal_file_beside_the_csv(tmp_path):
    import csv

    pytest.importorskip("pyuff")
    text = (EXAMPLES / "sweep_case_c.toml").read_text().replace("count = 24", "count = 3")
    path = tmp_path / "uff.toml"
    path.write_text(text.replace("[sweep]\n", "[sweep]\nuniversal_file = true\n", 1))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    assert json.loads((out / "summary.json").read_text())["universal_file"] == "sweep.uff"
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    converged = [row for row in rows if row["converged"] == "True"]
    data = fd.read_measurements(out / "sweep.uff")
    assert data["frequency"].size == len(converged) > 0
    expected = [
        complex(float(row["receptance_real [m/N]"]), float(row["receptance_imag [m/N]"]))
        for row in converged
    ]
    np.testing.assert_allclose(data["receptance"], expected, rtol=1e-10)


def test_sweep_with_a_grid_is_a_parameter_study_and_resumes(tmp_path, capsys):
    import csv
    import tomllib

    text = (EXAMPLES / "study_case_c.toml").read_text().replace("count = 30", "count = 5")
    path = tmp_path / "study.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "2", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "study.csv").read_text().splitlines()))
    assert len(rows) == 9  # 3 gains x 3 boundary layers, the last key fastest
    assert [float(r["law.eta"]) for r in rows[:3]] == [1e-4, 1e-3, 1e-2]
    assert [float(r["law.gain"]) for r in rows[::3]] == [1.25e5, 5e5, 2e6]
    summary = json.loads((out / "summary.json").read_text())
    reductions = [c["peak_reduction"] for c in summary["combinations"]]
    assert summary["largest_peak_reduction"]["peak_reduction"] == max(reductions)
    assert summary["units"]["peak_reduction"] == "dB"
    for name in ("study.png", "receptances.png", "report.html"):
        assert (out / name).stat().st_size > 1000
    resolved = tomllib.loads((out / "config.toml").read_text())
    assert resolved["grid"] == {
        "law": {"parameters": {"gain": [1.25e5, 5e5, 2e6], "eta": [1e-4, 1e-3, 1e-2]}}
    }
    sweeps = sorted((out / "sweeps").glob("*.csv"))
    assert len(sweeps) == 9
    sweep_rows = list(csv.DictReader(sweeps[4].read_text().splitlines()))
    peak = max(float(r["amplitude [m]"]) for r in sweep_rows)
    assert peak == pytest.approx(float(rows[4]["peak_amplitude [m]"]), rel=1e-12)
    # resumed: every point read back, none recomputed, the same table
    points = sorted((out / "points").rglob("*.npz"))
    assert len(points) == 50  # 9 sweeps and the free damper's, 5 frequencies each
    stamps = {p: p.stat().st_mtime_ns for p in points}
    study_table = (out / "study.csv").read_text()
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["sweep", str(path), "--out", str(out), "--resume", "--quiet"]) == 0
    assert all(p.stat().st_mtime_ns == stamp for p, stamp in stamps.items())
    assert (out / "study.csv").read_text() == study_table


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ("[grid.plant]\ndamping_ratio = [0.01, 0.02]\n", "plant keys a grid can vary"),
        ("[grid.sweep]\ntolerance = [1e-8]\n", "sweep.tolerance: not a key a grid can vary"),
        ("[grid.law.parameters]\ngian = [1.0, 2.0]\n", "has no field 'gian'"),
        ("[grid.law.parameters]\neta = [1e-3, -1e-3]\n", "law.eta: eta must be > 0"),
        ("[grid.contact]\nfriction_coefficient = 0.3\n", "expected a non-empty list"),
        ("[grid.contact]\nfriction_coefficient = [0.3, 0.3]\n", "a value is repeated"),
    ],
)
def test_bad_grids_are_refused_before_anything_is_written(tmp_path, capsys, grid, message):
    text = (EXAMPLES / "sweep_case_c.toml").read_text() + "\n" + grid
    path = tmp_path / "study.toml"
    path.write_text(text)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert str(path) in error and message in error
    assert not (tmp_path / "out").exists()


def test_grid_tables_are_a_list_of_combinations(tmp_path, capsys):
    import csv

    base = (EXAMPLES / "sweep_case_c.toml").read_text().replace("count = 24", "count = 4")
    tables = "".join(
        f"\n[[grid]]\nlaw.parameters.gain = {gain}\ncontact.friction_coefficient = {mu}\n"
        for gain, mu in ((5e5, 0.2), (1.25e5, 0.3), (2e6, 0.1))
    )
    path = tmp_path / "sample.toml"
    path.write_text(base + tables)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "study.csv").read_text().splitlines()))
    assert [(float(r["law.gain"]), float(r["contact.friction_coefficient"])) for r in rows] == [
        (5e5, 0.2),
        (1.25e5, 0.3),
        (2e6, 0.1),
    ]
    assert (out / "study.png").stat().st_size > 1000
    bad = tmp_path / "bad.toml"
    bad.write_text(base + tables + "\n[[grid]]\nlaw.parameters.gain = 1e5\n")
    assert main(["sweep", str(bad), "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    assert "[[grid]] 4: keys" in capsys.readouterr().err
    bad.write_text(base + "\n[[grid]]\nlaw.parameters.gain = [1e5, 2e5]\n")
    assert main(["sweep", str(bad), "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    assert "a [[grid]] table is one combination" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_a_base_motion_sweep_writes_transmissibility(tmp_path, capsys):
    import csv

    text = (EXAMPLES / "sweep_base_motion.toml").read_text().replace("count = 40", "count = 4")
    path = tmp_path / "base.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "sweep.csv").read_text().splitlines()))
    assert len(rows) == 4 and "transmissibility_real [1]" in rows[0]
    assert not any("receptance" in name for name in rows[0])
    # far below resonance the frame moves with the ground: |X / Y| near 1
    first = complex(
        float(rows[0]["transmissibility_real [1]"]), float(rows[0]["transmissibility_imag [1]"])
    )
    assert 0.9 < abs(first) < 1.5
    assert (out / "transmissibility.png").stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())["up"]
    peak = max(
        abs(complex(float(r["transmissibility_real [1]"]), float(r["transmissibility_imag [1]"])))
        for r in rows
    )
    assert summary["peak_transmissibility"] == pytest.approx(peak, rel=1e-12)
    assert summary["stroke_max_m"] == max(float(r["stroke [m]"]) for r in rows)
    both = tmp_path / "both.toml"
    both.write_text(text.replace("[sweep]\n", "[sweep]\nforce_amplitude = 1.0\n"))
    assert main(["sweep", str(both), "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert str(both) in error and "exactly one of force_amplitude" in error
    assert not (tmp_path / "bad").exists()


def test_simulate_with_a_ground_acceleration_record(tmp_path, capsys):
    # the config's record file (in g) is the seismic example's record: the same drift as
    # a Python run with that record
    import importlib.util

    out = tmp_path / "out"
    config = EXAMPLES / "simulate_seismic.toml"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    spec = importlib.util.spec_from_file_location("seismic", EXAMPLES / "seismic.py")
    seismic = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(seismic)
    plant = fd.Oscillator.from_damping_ratio(seismic.MASS, seismic.STIFFNESS, 0.02)
    law = fd.laws.BoundaryLayer(gain=1.05e6, eta=5e-2)  # the config's (about 2 kt / (2 mu))
    direct = fd.simulate(
        plant,
        fd.Jenkins(seismic.MU, seismic.TANGENTIAL),
        law,
        seismic.ground_motion(3, 3.0),
        dt=seismic.DT,
        duration=seismic.DURATION,
    )
    drift = summary["statistics"]["max_abs_displacement"][0]
    assert drift == pytest.approx(np.max(np.abs(direct.displacement)), rel=1e-9)
    assert abs(summary["energy_balance_residual_J"]) < 1e-9 * summary["input_work_J"]
    missing = tmp_path / "missing.toml"
    missing.write_text(config.read_text().replace("data/ground_record.csv", "data/nothing.csv"))
    assert main(["simulate", str(missing), "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert str(missing) in error and "excitation.file" in error and "nothing.csv" in error


def test_simulate_with_a_grid_and_records_is_a_time_history_study(tmp_path, capsys):
    import csv

    out = tmp_path / "out"
    config = EXAMPLES / "study_seismic.toml"
    assert main(["simulate", str(config), "--out", str(out), "--jobs", "2", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "runs.csv").read_text().splitlines()))
    assert len(rows) == 3 * 2 * 2  # gains x boundary layers x records
    assert [r["record"] for r in rows[:2]] == ["synthetic", "synthetic x 1.5"]
    means = list(csv.DictReader((out / "study.csv").read_text().splitlines()))
    assert len(means) == 6
    summary = json.loads((out / "summary.json").read_text())
    assert summary["records"] == ["synthetic", "synthetic x 1.5"] and summary["failed_runs"] == 0
    best = summary["largest_mean_peak_reduction"]
    assert best["mean_peak_reduction"] == max(
        c["mean_peak_reduction"] for c in summary["combinations"]
    )
    for name in ("study.png", "report.html"):
        assert (out / name).stat().st_size > 1000
    # the same study from Python: the record read as the config reads it
    record = fd.read_measurements(EXAMPLES / "data" / "ground_record.csv")
    suite = {
        "synthetic": fd.GroundAcceleration(record["time"], record["acceleration"]),
        "synthetic x 1.5": fd.GroundAcceleration(record["time"], 1.5 * record["acceleration"]),
    }
    study = fd.time_history_study(
        fd.Oscillator.from_damping_ratio(1000.0, 1.579e5, 0.02),
        fd.Jenkins(0.3, 3.158e5),
        fd.laws.BoundaryLayer(gain=1.05e6, eta=5e-2),
        suite,
        dt=2e-3,
        duration=20.0,
        grid={"law.gain": [2.5e5, 1e6, 4e6], "law.eta": [1e-2, 5e-2]},
        jobs=1,
        progress=False,
    )
    np.testing.assert_array_equal(
        [c["mean_peak_displacement"] for c in summary["combinations"]],
        study.mean("peak_displacement"),
    )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda t: t + '\n[excitation]\ntype = "harmonic"\namplitude = 1.0\nomega = 10.0\n',
            "not both",
        ),
        (
            lambda t: t.replace('file = "data/ground_record.csv"', 'file = "data/none.csv"', 1),
            "record 'synthetic': file",
        ),
        (lambda t: t.replace('"synthetic x 1.5"', '"synthetic"'), "names must differ"),
        (lambda t: t + "\n[grid.sweep]\nforce_amplitude = [1.0, 2.0]\n", "no amplitude"),
    ],
)
def test_bad_time_history_studies_are_refused_before_anything_is_written(
    tmp_path, capsys, change, message
):
    path = tmp_path / "study.toml"
    shutil.copytree(EXAMPLES / "data", tmp_path / "data")
    path.write_text(change((EXAMPLES / "study_seismic.toml").read_text()))
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert str(path) in error and message in error
    assert not (tmp_path / "out").exists()


def test_a_base_motion_study_from_the_command_line(tmp_path):
    import csv

    text = (EXAMPLES / "sweep_base_motion.toml").read_text().replace("count = 40", "count = 3")
    text += "\n[grid.sweep]\nbase_amplitude = [2e-3, 5e-3]\n"
    path = tmp_path / "study.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "study.csv").read_text().splitlines()))
    assert [float(r["base_amplitude"]) for r in rows] == [2e-3, 5e-3]
    assert all(float(r["peak_transmissibility [1]"]) > 0.5 for r in rows)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["units"]["peak_transmissibility"] == "1"
    assert "peak_receptance" not in summary["units"]


def test_simulate_with_a_grid_and_one_excitation(tmp_path):
    import csv

    text = (
        (EXAMPLES / "simulate_case_a.toml").read_text().replace("duration = 2.0", "duration = 0.5")
    )
    text += "\n[grid.law.parameters]\ngain = [6.25e4, 1.25e5, 2.5e5]\n"
    path = tmp_path / "grid.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    rows = list(csv.DictReader((out / "runs.csv").read_text().splitlines()))
    assert [r["record"] for r in rows] == ["excitation"] * 3
    assert [float(r["law.gain"]) for r in rows] == [6.25e4, 1.25e5, 2.5e5]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["records"] == ["excitation"] and summary["failed_runs"] == 0
    # case A's peak falls as its gain rises towards the optimum kt / (2 mu) = 1.25e5 N/m
    drifts = [float(r["peak_displacement [m]"]) for r in rows]
    assert drifts[1] < drifts[0]


def test_the_blade_damper_sweep_is_the_python_apis_reduced_cantilever(tmp_path):
    text = (EXAMPLES / "sweep_blade_damper.toml").read_text().replace("count = 40", "count = 5")
    config = tmp_path / "blade.toml"
    config.write_text(text)
    out = tmp_path / "run"
    assert main(["sweep", str(config), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    beam = fd.models.cantilever_beam(0.15, 10, 14.18, 0.7065, 5.7e-6)
    reduced = fd.craig_bampton(beam, [18], 3).structure
    sweep = fd.frequency_sweep(
        reduced,
        fd.Jenkins(0.5, 2e4),
        fd.laws.PeakOptimal(),
        np.linspace(400.0, 1300.0, 5),
        force_amplitude=1.0,
        steps_per_period=400,
        jobs=1,
        progress=False,
    )
    table = np.genfromtxt(out / "sweep.csv", delimiter=",", names=True)
    np.testing.assert_allclose(table["amplitude_m"], sweep.amplitude, rtol=1e-12)


def _structure_config(tmp_path, plant: str) -> Path:
    path = tmp_path / "structure.toml"
    path.write_text(
        plant
        + """
[contact]
type = "jenkins"
friction_coefficient = 0.3
tangential_stiffness = 500.0
dof = 2

[law]
name = "passive"
[law.parameters]
normal_force = 2.0

[excitation]
type = "harmonic"
amplitude = 3.0
omega = 15.0
dof = 1

[simulation]
dt = 0.01
duration = 3.0
"""
    )
    return path


def _structure_run(plant):
    """What _structure_config's model does in Python with this plant."""
    return fd.simulate(
        plant,
        fd.Jenkins(0.3, 500.0, dof=2),
        fd.laws.Passive(2.0),
        fd.Harmonic(3.0, 15.0, dof=1),
        dt=0.01,
        duration=3.0,
    )


MATRICES = {
    "mass": np.array([[2.0, 0.4, 0.1], [0.4, 1.5, 0.3], [0.1, 0.3, 1.0]]),
    "stiffness": np.array([[900.0, -300.0, 0.0], [-300.0, 700.0, -250.0], [0.0, -250.0, 400.0]]),
}


def test_a_structure_with_modal_damping_from_a_config_is_the_python_apis(tmp_path):
    rows = ", ".join(f"[{', '.join(map(str, row))}]" for row in MATRICES["stiffness"])
    masses = ", ".join(f"[{', '.join(map(str, row))}]" for row in MATRICES["mass"])
    config = _structure_config(
        tmp_path,
        f'[plant]\ntype = "structure"\nmass = [{masses}]\nstiffness = [{rows}]\n'
        "damping_ratios = [0.02, 0.05]\n",
    )
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    plant = fd.Structure.modal(MATRICES["mass"], MATRICES["stiffness"], [0.02, 0.05])
    expected = _structure_run(plant)
    saved = np.load(out / "timeseries.npz")
    np.testing.assert_array_equal(saved["displacement"], expected.displacement)


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_a_structure_from_a_matrices_file_is_the_python_apis(tmp_path, suffix):
    from scipy.io import savemat

    if suffix == ".npz":
        np.savez(tmp_path / "model.npz", **MATRICES)
    else:
        savemat(tmp_path / "model.mat", MATRICES)
    config = _structure_config(
        tmp_path,
        f'[plant]\ntype = "structure"\nmatrices = "model{suffix}"\n'
        "mass_coefficient = 0.05\nstiffness_coefficient = 2e-3\n",
    )
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    plant = fd.Structure.rayleigh(MATRICES["mass"], MATRICES["stiffness"], 0.05, 2e-3)
    expected = _structure_run(plant)
    saved = np.load(out / "timeseries.npz")
    np.testing.assert_array_equal(saved["displacement"], expected.displacement)
    # the run folder's config names the matrices file absolutely, so it runs from there
    again = tmp_path / "again"
    assert main(["simulate", str(out / "config.toml"), "--out", str(again), "--quiet"]) == 0
    np.testing.assert_array_equal(
        np.load(again / "timeseries.npz")["displacement"], expected.displacement
    )


@pytest.mark.parametrize(
    ("plant", "message"),
    [
        ('type = "structure"\nmass = [[1.0]]\n', "give mass and stiffness"),
        (
            'type = "structure"\nmatrices = "model.npz"\nmass = [[1.0]]\nstiffness = [[1.0]]\n',
            "inline (mass, stiffness) or in a file",
        ),
        ('type = "structure"\nmatrices = "missing.npz"\n', "cannot read"),
        ('type = "structure"\nmatrices = "extra.npz"\n', "holds ['extra']"),
        (
            'type = "structure"\nmass = [[1.0, 0.0], [0.0, 1.0]]\nstiffness = [[1.0, 2.0], '
            "[0.0, 1.0]]\n",
            "stiffness must be symmetric",
        ),
        (
            'type = "structure"\nmass = [[1.0]]\nstiffness = [[1.0]]\ndamping = [[0.1]]\n'
            "damping_ratios = [0.01]\n",
            "give one of a damping matrix",
        ),
        (
            'type = "cantilever"\nlength = 1.0\nelements = 4\nbending_stiffness = 1.0\n'
            "mass_per_length = 1.0\n[plant.reduce]\nboundary = [6]\nmodes = 9\n",
            "modes must be at most 7",
        ),
        (
            'type = "cantilever"\nlength = 1.0\nelements = 4\nbending_stiffness = 1.0\n'
            'mass_per_length = 1.0\n[grid]\n"plant.stiffness" = [1.0, 2.0]\n',
            "a cantilever plant's matrices are not grid fields",
        ),
    ],
)
def test_bad_structure_configs_are_refused_naming_the_problem(tmp_path, capsys, plant, message):
    np.savez(tmp_path / "extra.npz", extra=np.eye(2), **MATRICES)
    config = _structure_config(tmp_path, "[plant]\n" + plant)
    assert main(["simulate", str(config), "--out", str(tmp_path / "run"), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_a_ground_acceleration_from_a_peer_record_is_the_python_apis(tmp_path):
    from conftest import peer_record

    csv = fd.read_measurements(EXAMPLES / "data" / "ground_record.csv")
    values = csv["acceleration"][:501] / 9.80665  # in g, as PEER files give it
    record = peer_record(tmp_path / "RSN0_SYNTHETIC.AT2", values, dt=0.01)
    text = (EXAMPLES / "simulate_seismic.toml").read_text()
    text = text.replace('file = "data/ground_record.csv"', 'file = "RSN0_SYNTHETIC.AT2"')
    text = text.replace("duration = 20.0", "duration = 5.0")
    config = tmp_path / "peer.toml"
    config.write_text(text)
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    read = fd.read_measurements(record)
    expected = fd.simulate(
        fd.Oscillator.from_damping_ratio(1000.0, 1.579e5, 0.02),
        fd.Jenkins(0.3, 3.158e5),
        fd.laws.BoundaryLayer(gain=1.05e6, eta=5e-2),
        fd.GroundAcceleration(read["time"], read["acceleration"]),
        dt=2e-3,
        duration=5.0,
    )
    saved = np.load(out / "timeseries.npz")
    np.testing.assert_array_equal(saved["displacement"], expected.displacement)


def test_a_sparse_matlab_model_is_reduced_without_being_built_whole(tmp_path):
    # a .mat file holding MATLAB sparse matrices of a 400-element cantilever, reduced to its
    # tip and 4 modes by [plant.reduce]: the same run as the Python API's sparse reduction
    from scipy.io import savemat

    matrices = fd.models.cantilever_matrices(1.0, 400, 50.0, 2.0)
    savemat(
        tmp_path / "beam.mat",
        {
            "mass": matrices["mass"],
            "stiffness": matrices["stiffness"],
            "ground_influence": matrices["ground_influence"],
        },
    )
    tip = 2 * 399
    config = tmp_path / "beam.toml"
    config.write_text(
        f"""[plant]
type = "structure"
matrices = "beam.mat"
stiffness_coefficient = 1e-4
[plant.reduce]
boundary = [{tip}]
modes = 4

[contact]
type = "jenkins"
friction_coefficient = 0.3
tangential_stiffness = 200.0

[law]
name = "passive"
[law.parameters]
normal_force = 1.0

[excitation]
type = "harmonic"
amplitude = 1.0
omega = 17.0

[simulation]
dt = 0.002
duration = 2.0
"""
    )
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--out", str(out), "--quiet"]) == 0
    reduced = fd.craig_bampton(
        {**matrices, "damping": 1e-4 * matrices["stiffness"]}, [tip], 4
    ).structure
    expected = fd.simulate(
        reduced,
        fd.Jenkins(0.3, 200.0),
        fd.laws.Passive(1.0),
        fd.Harmonic(1.0, 17.0),
        dt=0.002,
        duration=2.0,
    )
    saved = np.load(out / "timeseries.npz")
    np.testing.assert_array_equal(saved["displacement"], expected.displacement)


def test_the_mode_example_is_the_python_apis_nonlinear_mode(tmp_path):
    text = (EXAMPLES / "mode_blade_damper.toml").read_text().replace("count = 100", "count = 12")
    config = tmp_path / "mode.toml"
    config.write_text(text)
    out = tmp_path / "run"
    assert main(["mode", str(config), "--out", str(out), "--quiet"]) == 0
    beam = fd.models.cantilever_beam(0.15, 10, 14.18, 0.7065, 5.7e-6)
    reduced = fd.craig_bampton(beam, [18], 3).structure
    mode = fd.analysis.nonlinear_mode(
        reduced, fd.Jenkins(0.5, 2e4), 1.0, np.geomspace(1e-7, 2e-2, 12), harmonics=5
    )
    table = np.genfromtxt(out / "mode.csv", delimiter=",", names=True)
    np.testing.assert_allclose(table["damping_ratio_1"], mode.damping_ratio, rtol=1e-12)
    rows = (out / "mode.csv").read_text().splitlines()[1:]
    requested = [row.rsplit(",", 1)[1] == "True" for row in rows]
    np.testing.assert_array_equal(requested, mode.requested)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] == mode.modal_amplitude.size
    peaks = [item["peak_receptance_m_per_N"] for item in summary["resonances"]]
    expected = [mode.forced_response(f, dof=0).peak_receptance for f in (0.03, 0.3, 1.0, 3.0)]
    np.testing.assert_allclose(peaks, expected, rtol=1e-12)
    for name in ("config.toml", "mode.csv", "resonance.csv", "mode.png", "report.html"):
        assert (out / name).exists(), name
    # the run folder's config runs again as it is
    assert (
        main(["mode", str(out / "config.toml"), "--out", str(tmp_path / "again"), "--quiet"]) == 0
    )


def test_mode_configs_are_checked(tmp_path, capsys):
    base = (EXAMPLES / "mode_blade_damper.toml").read_text().replace("count = 100", "count = 4")
    cases = [
        (
            base.replace(
                'name = "passive"\nparameters = { normal_force = 1.0 }', 'name = "case-a"'
            ),
            "harmonic-balance' takes passive laws",
        ),
        (base.replace("harmonics = 5\n", ""), "needs harmonics"),
        (base.replace("count = 4", "count = 4\namplitudes = [1e-6, 1e-5]"), "not both"),
        (base.replace("amplitude_stop = 2e-2", "amplitude_stop = 1e-8"), "below amplitude_stop"),
    ]
    for text, message in cases:
        config = tmp_path / "bad.toml"
        config.write_text(text)
        assert main(["mode", str(config), "--out", str(tmp_path / "bad"), "--quiet"]) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()
    # an exact mode of case A from the command line (on the oscillator of the README: on
    # the reduced blade the exact shooting does not converge, see exact_nonlinear_mode)
    config = tmp_path / "exact.toml"
    config.write_text(
        """
[plant]
type = "oscillator"
mass = 1.0
stiffness = 2.5e4
damping_ratio = 0.01

[contact]
type = "jenkins"
friction_coefficient = 0.2
tangential_stiffness = 5e4

[law]
name = "case-a"

[mode]
method = "exact"
steps_per_period = 800
amplitudes = [1e-5, 1e-4, 1e-3]
"""
    )
    out = tmp_path / "exact"
    assert main(["mode", str(config), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "exact" and summary["converged"] == 3
    mode = fd.analysis.exact_nonlinear_mode(
        fd.Oscillator.from_damping_ratio(1.0, 2.5e4, 0.01),
        fd.Jenkins(0.2, 5e4),
        fd.laws.PeakOptimal(),
        [1e-5, 1e-4, 1e-3],
        steps_per_period=800,
    )
    assert summary["largest_damping_ratio"] == pytest.approx(mode.damping_ratio.max(), rel=1e-12)
