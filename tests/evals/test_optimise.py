"""fd.optimise against a closed form (Den Hartog's tuned-mass damper) and against a dense
parameter scan (the passive normal force of the Coelho rig), with limits and refusals."""

import json
from pathlib import Path

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.studies.coelho2014 import Rig


def test_a_tuned_mass_damper_reaches_den_hartogs_optimum():
    # an undamped 1 kg / 1e4 N/m structure with a 5 % absorber: Den Hartog's fixed points
    # bound every design's peak below by sqrt(1 + 2 / mu) k^-1, reached at the tuning
    # 1 / (1 + mu) (the exact H-infinity tuning, Asami and Nishihara 2002: 0.95237); the
    # absorber's damping ratio is flat there (Den Hartog's 0.127, the exact optimum's about
    # 0.135): the sweep metric, a peak on a 0.5 rad/s grid, finds all three
    mass_ratio = 0.05
    plant = fd.Chain(
        [1.0, mass_ratio], [400.0], [1.0], ground_stiffness=[1e4, 0.0], ground_damping=[0.0, 0.0]
    )
    found = fd.optimise(
        plant,
        fd.Jenkins(0.3, 1e3),
        fd.laws.Passive(0.0),  # the damper carries nothing: the linear structure
        np.linspace(70.0, 130.0, 121),
        force_amplitude=1.0,
        bounds={"plant.coupling_stiffness": (300.0, 800.0), "plant.coupling_damping": (0.2, 5.0)},
        progress=False,
        jobs=1,
    )
    bound = np.sqrt(1.0 + 2.0 / mass_ratio) / 1e4
    assert bound * (1 - 1e-4) <= found.best_metrics["peak_receptance"] <= bound * 1.002
    absorber = np.sqrt(found.best["plant.coupling_stiffness"] / mass_ratio)
    assert absorber / 100.0 == pytest.approx(1.0 / (1.0 + mass_ratio), rel=2e-4)
    zeta = found.best["plant.coupling_damping"] / (2.0 * mass_ratio * absorber)
    assert 0.125 < zeta < 0.14
    assert found.metric_values.size <= 80 and found.scanned == 9
    assert found.runs == found.metric_values.size + 9  # each scanned structure's free damper
    assert found.feasible.all()


def _rig_search(**options):
    rig = Rig()
    omegas = np.linspace(0.5, 2.5, 81) * rig.natural_frequency
    arguments = dict(force_amplitude=1.0, progress=False, jobs=1, steps_per_period=100) | options
    return rig, omegas, arguments


def test_the_passive_normal_force_optimum_is_the_dense_scans():
    rig, omegas, arguments = _rig_search()
    found = fd.optimise(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        bounds={"law.normal_force": (0.1, 50.0)},
        scan=5,
        max_evaluations=40,
        **arguments,
    )
    forces = np.geomspace(5.0, 11.0, 41)  # 2 % apart around the optimum
    scan = fd.parameter_study(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        grid={"law.normal_force": list(forces)},
        **arguments,
    )
    least = int(np.argmin(scan.peak_receptance))
    assert found.best_metrics["peak_receptance"] <= scan.peak_receptance[least] * (1 + 1e-4)
    assert found.best["law.normal_force"] == pytest.approx(forces[least], rel=0.05)
    assert found.metric_values.size < 40 and "terminated successfully" in found.message
    # the free damper's peak, far above: a normal force of the scan's lower end
    assert found.metric_values[0] > 20 * found.best_metrics["peak_receptance"]


def test_a_limit_holds_the_search_at_it(tmp_path):
    # the unconstrained optimum clamps at about 7.4 N; with the normal force held to 4 N
    # the peak falls all the way to the limit, so the best lies on it
    rig, omegas, arguments = _rig_search()
    found = fd.optimise(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        bounds={"law.normal_force": (0.1, 50.0)},
        limits={"normal_force_max": 4.0},
        scan=5,
        max_evaluations=40,
        **arguments,
    )
    assert found.best_metrics["normal_force_max"] <= 4.0
    assert found.best["law.normal_force"] == pytest.approx(4.0, rel=0.02)
    assert not found.feasible.all()  # the search stepped over the limit and came back
    paths = found.save(tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "optimisation.json").read_text())
    assert summary["best"] == found.best and summary["limits"] == {"normal_force_max": 4.0}
    lines = (tmp_path / "out" / "evaluations.csv").read_text().splitlines()
    assert lines[0] == "law.normal_force,peak_receptance,feasible,scan"
    assert len(lines) == 1 + found.metric_values.size
    assert all(path.exists() for path in paths)
    figure = found.plot()
    assert len(figure.axes) == 2


@pytest.mark.parametrize(
    "change, message",
    [
        ({"bounds": {"law.normal_force": (0.0, 5.0)}}, "need 0 < low < high"),
        ({"bounds": {"law.normal_force": 5.0}}, "must be \\(low, high\\)"),
        ({"bounds": {}}, "at least one grid key"),
        ({"metric": "converged"}, "metric 'converged': choose one of"),
        ({"limits": {"colour": 1.0}}, "'colour' is not a metric"),
        ({"limits": {"normal_force_max": float("nan")}}, "a limit is a finite number"),
        ({"scan": 9, "max_evaluations": 9}, "the scan alone takes 9 evaluations"),
        ({"min_periodic": 1.5}, "min_periodic must be a fraction"),
        ({"bounds": {"law.colour": (1.0, 2.0)}}, "colour"),
    ],
)
def test_bad_searches_are_refused(change, message):
    rig, omegas, arguments = _rig_search()
    options = {"bounds": {"law.normal_force": (0.1, 50.0)}} | change
    with pytest.raises(fd.ParameterError, match=message):
        fd.optimise(rig.plant, rig.contact, fd.laws.Passive(1.0), omegas, **arguments, **options)


def test_a_base_motion_search_optimises_the_transmissibility():
    rig, omegas, arguments = _rig_search()
    arguments.pop("force_amplitude")
    with pytest.raises(fd.ParameterError, match="metric 'peak_receptance': choose one of"):
        fd.optimise(
            rig.plant,
            rig.contact,
            fd.laws.Passive(1.0),
            omegas,
            base_amplitude=1e-4,
            bounds={"law.normal_force": (0.1, 50.0)},
            metric="peak_receptance",
            **arguments,
        )
    found = fd.optimise(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        base_amplitude=1e-4,
        bounds={"law.normal_force": (0.1, 50.0)},  # the metric: peak_transmissibility
        scan=3,
        max_evaluations=14,
        **arguments,
    )
    assert found.sweep.excitation == "base" and found.metric == "peak_transmissibility"
    assert found.best_metrics["peak_transmissibility"] == np.min(found.metric_values)
    assert found.best_metrics["peak_transmissibility"] < 0.5 * found.metric_values[:3].max()


def _search_config(tmp_path, extra=""):
    text = (Path(__file__).resolve().parents[2] / "examples" / "optimise_case_c.toml").read_text()
    text = text.replace("count = 30", "count = 10").replace(
        "max_evaluations = 60", "max_evaluations = 16"
    )
    text = text.replace("scan = 4 ", "scan = 2 ")
    config = tmp_path / "search.toml"
    config.write_text(text + extra)
    return config


def test_the_command_line_search_writes_a_config_that_sweeps_its_best(tmp_path):
    from fricdamp.cli import main

    out = tmp_path / "out"
    assert (
        main(["sweep", str(_search_config(tmp_path)), "--out", str(out), "--quiet", "--jobs", "1"])
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["evaluations"] <= 16 and summary["optimised_config"] == "optimised.toml"
    search = json.loads((out / "optimisation.json").read_text())
    assert search["start"] == {"law.gain": 5e5, "law.eta": 1e-3}  # the config's start
    for name in ("evaluations.csv", "best_sweep.csv", "optimisation.json", "optimisation.png"):
        assert (out / name).exists(), name
    # the optimised config is the model at the best values: swept, the same peak
    again = tmp_path / "again"
    assert (
        main(["sweep", str(out / "optimised.toml"), "--out", str(again), "--quiet", "--jobs", "1"])
        == 0
    )
    swept = json.loads((again / "summary.json").read_text())["up"]["peak_receptance_m_per_N"]
    assert swept == pytest.approx(summary["best_metrics"]["peak_receptance"], rel=1e-9)
    assert summary["best_metrics"]["normal_force_max"] <= 30.0


@pytest.mark.parametrize(
    "extra, arguments, message",
    [
        (
            "[grid.law.parameters]\ngain = [1e5, 2e5]\n",
            [],
            "give [grid] (a parameter study) or [optimise]",
        ),
        ("", ["--resume"], "an [optimise] search does not resume"),
    ],
)
def test_bad_command_line_searches_are_refused(tmp_path, capsys, extra, arguments, message):
    from fricdamp.cli import main

    out = tmp_path / "out"
    assert (
        main(
            [
                "sweep",
                str(_search_config(tmp_path, extra)),
                "--out",
                str(out),
                "--quiet",
                *arguments,
            ]
        )
        == 2
    )
    assert message in capsys.readouterr().err


def test_bad_search_bounds_in_a_config_are_refused(tmp_path, capsys):
    from fricdamp.cli import main

    config = _search_config(tmp_path)
    for old, new, message in (
        ("gain = [5e4, 5e6]", "gain = 5e4", "expected [low, high]"),
        ("[optimise.bounds.law.parameters]", "[optimise.bounds.law]", "not a key a grid can vary"),
        ("eta = [1e-4, 1e-1]", "eta = [1e-1, 1e-4]", "need 0 < low < high"),
    ):
        text = _search_config(tmp_path).read_text().replace(old, new)
        config.write_text(text)
        assert main(["sweep", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
        assert message in capsys.readouterr().err, message


def _absorber_under_noise(seconds=100.0, seeds=(0,)):
    mass_ratio = 0.05
    plant = fd.Chain(
        [1.0, mass_ratio], [400.0], [1.0], ground_stiffness=[1e4, 0.0], ground_damping=[0.0, 0.0]
    )
    time = np.arange(int(round(seconds / 1e-3)) + 1) * 1e-3
    records = {
        f"noise {seed}": fd.ForceSeries(time, np.random.default_rng(seed).normal(0, 1, time.size))
        for seed in seeds
    }
    return mass_ratio, plant, records


def test_an_absorber_under_white_noise_reaches_warburtons_optimum():
    # the 5 % absorber under a white-noise force (100 s at 1 kHz, one record), searched for
    # the least RMS displacement of the structure: Warburton's (1982) closed-form optimum,
    # tuning sqrt(1 + mu / 2) / (1 + mu) and damping ratio
    # sqrt(mu (1 + 3 mu / 4) / (4 (1 + mu) (1 + mu / 2))); one finite record's RMS is an
    # estimate (about 2 % here), the optimum flat: within 1 % and 10 %
    mass_ratio, plant, records = _absorber_under_noise()
    found = fd.optimise(
        plant,
        fd.Jenkins(0.3, 1e3),
        fd.laws.Passive(0.0),
        excitations=records,
        dt=1e-3,
        duration=100.0,
        bounds={"plant.coupling_stiffness": (300.0, 800.0), "plant.coupling_damping": (0.2, 5.0)},
        metric="rms_displacement",
        max_evaluations=40,
        progress=False,
        jobs=1,
    )
    absorber = np.sqrt(found.best["plant.coupling_stiffness"] / mass_ratio)
    tuning = np.sqrt(1.0 + mass_ratio / 2.0) / (1.0 + mass_ratio)
    assert absorber / 100.0 == pytest.approx(tuning, rel=0.01)
    zeta = found.best["plant.coupling_damping"] / (2.0 * mass_ratio * absorber)
    optimum = np.sqrt(
        mass_ratio * (1 + 0.75 * mass_ratio) / (4 * (1 + mass_ratio) * (1 + mass_ratio / 2))
    )
    assert zeta == pytest.approx(optimum, rel=0.1)
    assert found.sweep is None
    assert list(found.records["rms_displacement"]) == ["noise 0"]
    assert found.best_metrics["rms_displacement"] == found.records["rms_displacement"]["noise 0"]
    assert len(found.plot().axes) == 2


def test_a_suites_worst_record_is_its_max():
    mass_ratio, plant, records = _absorber_under_noise(seconds=10.0, seeds=(1, 2))
    arguments = dict(
        excitations=records,
        dt=1e-3,
        duration=10.0,
        bounds={"plant.coupling_damping": (0.2, 5.0)},
        metric="peak_displacement",
        scan=3,
        max_evaluations=6,
        progress=False,
        jobs=1,
    )
    common = (plant, fd.Jenkins(0.3, 1e3), fd.laws.Passive(0.0))
    mean = fd.optimise(*common, **arguments)
    worst = fd.optimise(*common, **arguments, aggregate="max")
    for found, reduce in ((mean, np.mean), (worst, np.max)):
        per_record = list(found.records["peak_displacement"].values())
        assert found.best_metrics["peak_displacement"] == pytest.approx(reduce(per_record))


@pytest.mark.parametrize(
    "change, message",
    [
        ({"omegas": [100.0, 110.0]}, "give omegas .* or excitations .*, not both or neither"),
        ({"excitations": None}, "not both or neither"),
        ({"dt": None}, "a suite of records needs dt and duration"),
        ({"force_amplitude": 1.0}, "force_amplitude and base_amplitude are for sweeps"),
        ({"aggregate": "median"}, "aggregate must be 'mean' or 'max'"),
        ({"metric": "peak_receptance"}, "metric 'peak_receptance': choose one of"),
    ],
)
def test_bad_suite_searches_are_refused(change, message):
    mass_ratio, plant, records = _absorber_under_noise(seconds=1.0)
    arguments = (
        dict(
            excitations=records,
            dt=1e-3,
            duration=1.0,
            bounds={"plant.coupling_damping": (0.2, 5.0)},
        )
        | change
    )
    with pytest.raises(fd.ParameterError, match=message):
        fd.optimise(plant, fd.Jenkins(0.3, 1e3), fd.laws.Passive(0.0), **arguments)


def test_the_command_line_search_under_records_writes_a_config_that_runs_its_best(tmp_path):
    # examples/optimise_seismic.toml cut to a short budget: the worst record's drift at the
    # best, under the normal-force limit; optimised.toml, run as the time-history study it
    # is, gives each record's figures back exactly
    import csv

    from fricdamp.cli import main

    example = Path(__file__).resolve().parents[2] / "examples" / "optimise_seismic.toml"
    text = example.read_text().replace("max_evaluations = 30", "max_evaluations = 12")
    config = tmp_path / "search.toml"
    config.write_text(text.replace('file = "data/', f'file = "{example.parent}/data/'))
    out = tmp_path / "out"
    assert main(["simulate", str(config), "--out", str(out), "--quiet", "--jobs", "1"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    best, metrics = summary["best"], summary["best_metrics"]
    assert 1e5 <= best["law.gain"] <= 1e7 and 1e-3 <= best["law.eta"] <= 1e-1
    assert metrics["peak_normal_force"] <= 6e4 and summary["evaluations"] <= 12
    records = json.loads((out / "optimisation.json").read_text())["records"]
    assert metrics["peak_stroke"] == max(records["peak_stroke"].values())  # the worst
    again = tmp_path / "again"
    assert main(["simulate", str(out / "optimised.toml"), "--out", str(again), "--quiet"]) == 0
    with open(again / "runs.csv") as handle:
        rows = {row["record"]: row for row in csv.DictReader(handle)}
    for name, value in records["peak_stroke"].items():
        assert float(rows[name]["peak_stroke [m]"]) == pytest.approx(value, rel=1e-12), name


def _banana(values):
    """Rosenbrock's function of the keys' logarithms (its least value 1 at a = b = 10)."""
    x, y = np.log10(values["a"]), np.log10(values["b"])
    return {"value": (1 - x) ** 2 + 100 * (y - x * x) ** 2 + 1.0, "b": values["b"]}


def test_a_search_of_a_function_finds_its_minimum_and_its_constrained_one():
    bounds = {"a": (0.1, 100.0), "b": (0.1, 100.0)}
    found = fd.analysis.search(
        _banana, bounds, metric="value", scan=4, max_evaluations=200, progress=False
    )
    assert found.best == pytest.approx({"a": 10.0, "b": 10.0}, rel=1e-3)
    assert found.best_metrics["value"] == pytest.approx(1.0, abs=1e-6)
    # b <= 5 (log10 5 = y): the least of (1 - x)^2 + 100 (y - x^2)^2 on the bound, where
    # x^2 = y to first order: x = sqrt(log10 5), value 1 + (1 - x)^2
    held = fd.analysis.search(
        _banana,
        bounds,
        metric="value",
        limits={"b": 5.0},
        scan=4,
        max_evaluations=200,
        progress=False,
    )
    x = np.sqrt(np.log10(5.0))
    assert held.best["b"] == pytest.approx(5.0, rel=1e-3) and held.best["b"] <= 5.0
    assert np.log10(held.best["a"]) == pytest.approx(x, abs=5e-3)
    assert held.best_metrics["value"] == pytest.approx(1.0 + (1.0 - x) ** 2, rel=1e-3)
    assert found.sweep is None and found.records is None
    assert len(found.plot().axes) == 3  # the search, where it looked, its colour bar


def test_a_functions_failures_are_infeasible_points_and_its_names_are_checked():
    def failing(values):
        if values["a"] > 10.0:
            raise fd.SimulationError("diverged")
        return {"value": (np.log10(values["a"]) - 2.0) ** 2}

    found = fd.analysis.search(
        failing, {"a": (0.1, 100.0)}, metric="value", max_evaluations=30, progress=False
    )
    assert found.best["a"] == pytest.approx(10.0, rel=1e-2)  # against the failures' edge
    assert not found.feasible.all()
    with pytest.raises(fd.ParameterError, match=r"evaluate returned no \['colour'\]"):
        fd.analysis.search(failing, {"a": (0.1, 1.0)}, metric="colour", progress=False)
    with pytest.raises(fd.ParameterError, match="evaluate must be a function"):
        fd.analysis.search(3.0, {"a": (0.1, 1.0)}, metric="value")


def test_a_start_is_evaluated_first_and_reported():
    # the design to beat: evaluation 0, its metrics those of its own sweep (a parameter
    # study of that one combination: the same sweep)
    rig, omegas, arguments = _rig_search()
    found = fd.optimise(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        bounds={"law.normal_force": (0.1, 50.0)},
        start={"law.normal_force": 2.0},
        scan=3,
        max_evaluations=20,
        **arguments,
    )
    alone = fd.parameter_study(
        rig.plant,
        rig.contact,
        fd.laws.Passive(1.0),
        omegas,
        grid=[{"law.normal_force": 2.0}],
        **arguments,
    )
    assert found.start == {"law.normal_force": 2.0} and found.evaluations[0, 0] == 2.0
    assert found.start_metrics["peak_receptance"] == alone.peak_receptance[0]
    assert found.best_metrics["peak_receptance"] < 0.2 * found.start_metrics["peak_receptance"]
    for start, message in (
        ({"law.gain": 2.0}, "start must give a value for each of"),
        ({"law.normal_force": 80.0}, "lies outside"),
    ):
        with pytest.raises(fd.ParameterError, match=message):
            fd.optimise(
                rig.plant,
                rig.contact,
                fd.laws.Passive(1.0),
                omegas,
                bounds={"law.normal_force": (0.1, 50.0)},
                start=start,
                **arguments,
            )
