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


def _forced_from_rest(mass, stiffness, damping, amplitude, omega, time):
    """A linear oscillator's displacement under F0 sin(omega t) from rest, in closed form
    (particular and homogeneous solutions)."""
    wn = np.sqrt(stiffness / mass)
    zeta = damping / (2.0 * np.sqrt(stiffness * mass))
    wd = wn * np.sqrt(1.0 - zeta**2)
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
    return (
        a * np.sin(omega * time)
        + b * np.cos(omega * time)
        + np.exp(-zeta * wn * time) * (c1 * np.cos(wd * time) + c2 * np.sin(wd * time))
    )


def _linear_record(path: Path, start: float = 0.0) -> dict:
    """A linear oscillator forced by F0 sin(omega t) from rest: its displacement in closed
    form, sampled 2 000 times a forcing period."""
    mass, stiffness, damping, amplitude, omega = 2.0, 800.0, 1.2, 3.0, 17.0
    dt = 2 * np.pi / omega / 2000
    time = np.arange(int(round(3.0 / dt)) + 1) * dt
    displacement = _forced_from_rest(mass, stiffness, damping, amplitude, omega, time)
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
    # a window keeps its samples only
    text = config.read_text().replace(
        'file = "record.csv"', 'file = "record.csv"\nwindow = [1.0, 2.0]'
    )
    config.write_text(text)
    assert main(["identify", str(config), "--out", str(tmp_path / "window"), "--quiet"]) == 0
    table = np.loadtxt(tmp_path / "window" / "comparison.csv", delimiter=",", skiprows=1)
    assert 1.0 <= table[0, 0] < 1.001 and 1.999 < table[-1, 0] <= 2.0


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


def test_a_fit_recovers_a_linear_oscillator_from_its_closed_form_response(tmp_path):
    model = _linear_record(tmp_path / "record.csv")
    record = fd.read_measurements(tmp_path / "record.csv")
    start = fd.Oscillator(1.1 * model["mass"], 0.9 * model["stiffness"], 1.3 * model["damping"])
    names = ["plant.mass", "plant.stiffness", "plant.damping"]
    fit = identify.fit_time_history(
        start,
        fd.Jenkins(0.3, 5000.0),
        fd.laws.Passive(0.0),
        fd.ForceSeries(record["time"], record["force"]),
        record["time"],
        record["displacement"],
        names,
    )
    # the force a sine interpolated linearly between samples 2 000 a period: 1e-6 of it
    for name, field in zip(names, ("mass", "stiffness", "damping"), strict=True):
        assert fit.estimates[name] == pytest.approx(model[field], rel=1e-4), name
        assert fit.initial[name] == getattr(start, field)
    assert fit.comparison.normalised_rms_error < 1e-5
    assert fit.model[0].stiffness == fit.estimates["plant.stiffness"]
    # with N = 0 the contact carries no force: its stiffness is not determined at all
    free = identify.fit_time_history(
        fd.Oscillator(model["mass"], model["stiffness"], model["damping"]),
        fd.Jenkins(0.3, 5000.0),
        fd.laws.Passive(0.0),
        fd.ForceSeries(record["time"], record["force"]),
        record["time"],
        record["displacement"],
        ["plant.damping", "contact.tangential_stiffness"],
    )
    assert free.standard_errors["contact.tangential_stiffness"] == np.inf
    assert free.estimates["contact.tangential_stiffness"] == 5000.0
    assert np.isfinite(free.standard_errors["plant.damping"])


def test_a_fit_with_the_records_exact_normal_force_is_unbiased():
    # a case C run through a chirp (boundary layer 1e-2 m/s: regular at 1 kHz), its
    # displacement with 1 % white noise; the fit replays the run's normal force and starts
    # from a model 4-12 % off: every estimate within 4 standard errors of the truth
    rig = Rig()
    dt, steps = 1e-3, 3000
    time = np.arange(steps + 1) * dt
    wn = rig.natural_frequency
    force = np.sin(0.5 * wn * time + 0.25 * wn * time**2)
    excitation = fd.ForceSeries(time, force)
    truth = fd.simulate(
        rig.plant,
        rig.contact,
        study_laws(rig, eta=1e-2)["case C"],
        excitation,
        dt=dt,
        duration=steps * dt,
    )
    scale = np.sqrt(np.mean(truth.displacement**2))
    noise = np.random.default_rng(11).normal(0.0, 0.01 * scale, time.size)
    true = {
        "plant.mass": rig.plant.mass,
        "plant.stiffness": rig.plant.stiffness,
        "plant.damping": rig.plant.damping,
        "contact.friction_coefficient": rig.contact.friction_coefficient,
        "contact.tangential_stiffness": rig.contact.tangential_stiffness,
    }
    fit = identify.fit_time_history(
        fd.Oscillator(1.04 * rig.plant.mass, 0.95 * rig.plant.stiffness, 1.12 * rig.plant.damping),
        fd.Jenkins(0.92 * rig.contact.friction_coefficient, 1.1 * rig.contact.tangential_stiffness),
        identify.schedule_from(time, truth.normal_force),
        excitation,
        time,
        truth.displacement + noise,
        list(true),
    )
    for name, value in true.items():
        error = fit.standard_errors[name]
        assert 0.0 < error < 0.05 * value, name
        assert abs(fit.estimates[name] - value) < 4.0 * error, name
    # the fitted model explains the record to its noise
    assert fit.comparison.normalised_rms_error == pytest.approx(0.01, rel=0.1)


def test_the_command_line_fit_of_the_rig_record(tmp_path, capsys):
    out = tmp_path / "out"
    config = EXAMPLES / "identify_time_history.toml"
    assert main(["identify", str(config), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    estimates, errors = summary["estimates"], summary["standard_errors"]
    # the record's true values (its header); the replayed load-cell noise biases the
    # damping, which the record feels least (see the README), so it is left loose
    for name, value, tolerance in (
        ("plant.mass", 1.0, 0.005),
        ("plant.stiffness", 2.5e4, 0.005),
        ("plant.damping", 3.1623, 0.3),
        ("contact.friction_coefficient", 0.2, 0.01),
        ("contact.tangential_stiffness", 5e4, 0.01),
    ):
        assert estimates[name] == pytest.approx(value, rel=tolerance), name
        assert f"{name} = {estimates[name]:.6g} +- {errors[name]:.2g}" in printed
    assert estimates["normalised_rms_error"] < 0.025
    fitted = fd.SimulationResult.load(out / "timeseries.npz")
    table = np.loadtxt(out / "comparison.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 2], fitted.displacement, rtol=0, atol=1e-18)
    # fitted.toml: the config with the estimates in its model sections
    from fricdamp import config as configs

    again = configs.load(out / "fitted.toml", "identify")
    plant, contact, _ = configs.build(again, out / "fitted.toml")
    assert (plant.mass, plant.stiffness, plant.damping) == (
        estimates["plant.mass"],
        estimates["plant.stiffness"],
        estimates["plant.damping"],
    )
    assert contact.friction_coefficient == estimates["contact.friction_coefficient"]
    assert contact.tangential_stiffness == estimates["contact.tangential_stiffness"]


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


@pytest.mark.parametrize(
    "fit, extra",
    [("time_history", ""), ("compare_time_history", 'parameters = ["plant.damping"]\n')],
)
def test_parameters_go_with_a_time_history_fit_only(tmp_path, capsys, fit, extra):
    model = _linear_record(tmp_path / "record.csv")
    config = _comparison_config(
        tmp_path, model, '[law]\nname = "passive"\n[law.parameters]\nnormal_force = 0.0'
    )
    text = config.read_text().replace('fit = "compare_time_history"\n', f'fit = "{fit}"\n{extra}')
    config.write_text(text)
    assert main(["identify", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "identify.parameters (the model fields to fit) is for fit = 'time_history'" in (
        capsys.readouterr().err
    )
    assert not (tmp_path / "out").exists()


# --- one model fitted to several records (fit_time_history_model) ----------------------------
def _closed_form_test(stiffness, normal_force, omega, label):
    """A record of the oscillator m = 2 kg, c = 1.2 N s/m with a Jenkins damper (kt = 400
    N/m, mu = 0.3) that never slips (normal_force 0: it carries nothing; 1e4 N: it stays
    stuck, the oscillator's stiffness k + kt): the linear closed form from rest."""
    mass, damping, amplitude = 2.0, 1.2, 3.0
    dt = 2 * np.pi / omega / 2000
    time = np.arange(int(round(3.0 / dt)) + 1) * dt
    effective = stiffness + (400.0 if normal_force > 0.0 else 0.0)
    displacement = _forced_from_rest(mass, effective, damping, amplitude, omega, time)
    return identify.TimeHistoryTest(
        fd.laws.Passive(normal_force),
        fd.ForceSeries(time, amplitude * np.sin(omega * time)),
        time,
        displacement,
        label=label,
    )


def test_two_records_determine_what_neither_does_alone():
    # the free damper's record feels k only, the stuck damper's k + kt only: alone each
    # leaves kt (or the split of k + kt) undetermined; together they give both, against
    # the closed forms, to the 1e-6 of the sampled force's interpolation
    free = _closed_form_test(800.0, 0.0, 17.0, "free damper")
    stuck = _closed_form_test(800.0, 1e4, 23.0, "stuck damper")
    start = fd.Oscillator(2.0, 700.0, 1.2)
    contact = fd.Jenkins(0.3, 500.0)
    names = ["plant.stiffness", "contact.tangential_stiffness"]
    alone = identify.fit_time_history_model(start, contact, [free], names)
    assert alone.estimates["plant.stiffness"] == pytest.approx(800.0, rel=1e-5)
    assert alone.standard_errors["contact.tangential_stiffness"] == np.inf
    stuck_alone = identify.fit_time_history_model(start, contact, [stuck], names)
    total = sum(stuck_alone.estimates.values())
    assert total == pytest.approx(1200.0, rel=1e-5)  # k + kt, split anyhow
    joint = identify.fit_time_history_model(start, contact, [free, stuck], names)
    assert joint.estimates["plant.stiffness"] == pytest.approx(800.0, rel=1e-5)
    assert joint.estimates["contact.tangential_stiffness"] == pytest.approx(400.0, rel=1e-5)
    assert all(np.isfinite(e) and e > 0 for e in joint.standard_errors.values())
    assert [c.label for c in joint.comparisons] == ["free damper", "stuck damper"]
    assert all(c.normalised_rms_error < 1e-5 for c in joint.comparisons)
    plant, fitted_contact = joint.model
    assert plant.stiffness == joint.estimates["plant.stiffness"]
    assert fitted_contact.tangential_stiffness == joint.estimates["contact.tangential_stiffness"]
    # each record ran with its own law, two runs an evaluation
    assert joint.simulations % 2 == 0 and joint.simulations >= 4


def _passive_records(noises, seed=5):
    """Rig records at N = 2 and 10 N through a chirp, with white noise of the given
    standard deviations (m)."""
    rig = Rig()
    dt, steps = 1e-3, 3000
    time = np.arange(steps + 1) * dt
    wn = rig.natural_frequency
    excitation = fd.ForceSeries(time, np.sin(0.5 * wn * time + 0.25 * wn * time**2))
    generator = np.random.default_rng(seed)
    tests = []
    for normal, noise in zip((2.0, 10.0), noises, strict=True):
        law = fd.laws.Passive(normal)
        run = fd.simulate(rig.plant, rig.contact, law, excitation, dt=dt, duration=steps * dt)
        measured = run.displacement + generator.normal(0.0, noise, time.size)
        tests.append(identify.TimeHistoryTest(law, excitation, time, measured, label=f"{normal}"))
    return rig, tests


def test_a_joint_fit_of_noisy_records_is_unbiased_and_pools_their_information():
    rig, tests = _passive_records((2e-7, 2e-7))
    names = ["contact.friction_coefficient", "contact.tangential_stiffness"]
    true = {"contact.friction_coefficient": 0.2, "contact.tangential_stiffness": 5e4}
    start = fd.Jenkins(0.16, 6e4)
    joint = identify.fit_time_history_model(rig.plant, start, tests, names)
    singles = [identify.fit_time_history_model(rig.plant, start, [t], names) for t in tests]
    for name, value in true.items():
        assert abs(joint.estimates[name] - value) < 4.0 * joint.standard_errors[name], name
        for single in singles:
            assert abs(single.estimates[name] - value) < 4.0 * single.standard_errors[name]
        # information adds: the joint estimate is at least as sure as the surer record's
        # (the residual variance estimated from each fit: 10 % leeway)
        surest = min(single.standard_errors[name] for single in singles)
        assert joint.standard_errors[name] <= 1.1 * surest, name


def test_each_records_noise_weighs_its_errors():
    # the N = 10 N record a hundred times noisier: weighed by the noise it is nearly left
    # out (the estimates' errors those of the clean record alone); weighed alike it
    # spoils the fit (the pooled variance is the noisy record's)
    import dataclasses

    noises = (2e-7, 2e-5)
    rig, tests = _passive_records(noises)
    names = ["contact.friction_coefficient", "contact.tangential_stiffness"]
    start = fd.Jenkins(0.16, 6e4)
    clean = identify.fit_time_history_model(rig.plant, start, tests[:1], names)
    alike = identify.fit_time_history_model(rig.plant, start, tests, names)
    weighed = identify.fit_time_history_model(
        rig.plant,
        start,
        [dataclasses.replace(t, noise=n) for t, n in zip(tests, noises, strict=True)],
        names,
    )
    for name in names:
        assert weighed.standard_errors[name] == pytest.approx(
            clean.standard_errors[name], rel=0.1
        ), name
        assert alike.standard_errors[name] > 5.0 * weighed.standard_errors[name], name
        assert (
            abs(weighed.estimates[name] - clean.estimates[name]) < (weighed.standard_errors[name])
        ), name


def test_the_command_line_joint_fit_of_the_two_rig_records(tmp_path, capsys):
    out = tmp_path / "out"
    config = EXAMPLES / "identify_time_history_model.toml"
    assert main(["identify", str(config), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    estimates, errors = summary["estimates"], summary["standard_errors"]
    # the records' true values (their headers); the clamped run pins the damping the case
    # C record alone biases by 23 % (test_the_command_line_fit_of_the_rig_record)
    for name, value, tolerance in (
        ("plant.mass", 1.0, 1e-3),
        ("plant.stiffness", 2.5e4, 1e-3),
        ("plant.damping", 3.1623, 0.01),
        ("contact.friction_coefficient", 0.2, 1e-3),
        ("contact.tangential_stiffness", 5e4, 1e-3),
    ):
        assert estimates[name] == pytest.approx(value, rel=tolerance), name
        assert f"{name} = {estimates[name]:.6g} +- {errors[name]:.2g}" in printed
    assert estimates["normalised_rms_error (clamped at 5 N)"] < 0.005
    assert estimates["normalised_rms_error (case C)"] < 0.025
    assert summary["file"][1].endswith("rig_record_clamped.csv")
    with open(out / "comparison.csv") as handle:
        header = handle.readline().strip().split(",")
        labels = {line.split(",")[0] for line in handle}
    assert header == ["record", "time_s", "measured_m", "simulated_m"]
    assert labels == {"case C", "clamped at 5 N"}
    assert (out / "fit.png").stat().st_size > 1000
    # fitted.toml refits to where it is
    assert main(["identify", str(out / "fitted.toml"), "--out", str(tmp_path / "again")]) == 0
    again = json.loads((tmp_path / "again" / "summary.json").read_text())["estimates"]
    for name in errors:
        assert again[name] == pytest.approx(estimates[name], abs=0.1 * errors[name]), name


_JOINT_MODEL = """
[plant]
type = "oscillator"
mass = 2.0
stiffness = 800.0
damping = 1.2
[contact]
type = "jenkins"
friction_coefficient = 0.3
tangential_stiffness = 400.0
"""


@pytest.mark.parametrize(
    "identify_table, message",
    [
        (
            '[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0\nforce_amplitude = 1.0',
            "[[identify.test]] 1: force_amplitude is not for fit = 'time_history_model'",
        ),
        (
            '[[identify.test]]\nfile = "record.csv"',
            "give its normal_force (N), or a normal_force column to replay",
        ),
        (
            '[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0\nnoise = 1e-6\n'
            '[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0',
            "give every test's noise or none",
        ),
        (
            'window = [0.5, 1.0]\n[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0',
            "identify.window: time_history_model takes it per [[identify.test]]",
        ),
        (
            '[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0\n'
            '[[identify.test]]\nfile = "angles.csv"\nnormal_force = 0.0',
            "the records measure different things",
        ),
        (
            'file = "record.csv"\n[[identify.test]]\nfile = "record.csv"\nnormal_force = 0.0',
            "takes its measurements as [[identify.test]] tables",
        ),
    ],
)
def test_bad_joint_fits_are_refused(tmp_path, capsys, identify_table, message):
    _linear_record(tmp_path / "record.csv")
    record = fd.read_measurements(tmp_path / "record.csv")
    identify.write_csv(
        tmp_path / "angles.csv",
        {"time": record["time"], "angle": record["displacement"]},
        {"time": "s", "angle": "rad"},
    )
    config = tmp_path / "joint.toml"
    config.write_text(
        '[identify]\nfit = "time_history_model"\nparameters = ["plant.damping"]\n'
        + identify_table
        + _JOINT_MODEL
    )
    assert main(["identify", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_receptance_model_test_refuses_a_time_records_keys(tmp_path, capsys):
    config = tmp_path / "joint.toml"
    config.write_text(
        '[identify]\nfit = "receptance_model"\nparameters = ["plant.damping"]\n'
        'force_amplitude = 1.0\n[[identify.test]]\nfile = "r.csv"\nnormal_force = 2.0\n'
        "window = [0.0, 1.0]\n" + _JOINT_MODEL
    )
    assert main(["identify", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "[[identify.test]] 1: window is not for fit = 'receptance_model'" in (
        capsys.readouterr().err
    )


# --- a record's unknown start fitted with the model ------------------------------------------
def _free_response(mass, stiffness, damping, x0, v0, time):
    """A linear oscillator's free response from x0, v0, in closed form."""
    wn = np.sqrt(stiffness / mass)
    zeta = damping / (2.0 * np.sqrt(stiffness * mass))
    wd = wn * np.sqrt(1.0 - zeta**2)
    return np.exp(-zeta * wn * time) * (
        x0 * np.cos(wd * time) + (v0 + zeta * wn * x0) / wd * np.sin(wd * time)
    )


def test_a_records_unknown_start_is_fitted_with_the_model():
    # a free response from x0 = 13 mm, v0 = -0.25 m/s, fitted from a start at rest and a
    # model 5-30 % off: the closed form back to rounding (the response of a free run is
    # exact, nothing interpolated)
    time = np.arange(3001) * 1e-3
    measured = _free_response(2.0, 800.0, 1.2, 0.013, -0.25, time)
    fit = identify.fit_time_history(
        fd.Oscillator(2.0, 760.0, 1.56),
        fd.Jenkins(0.3, 5000.0),
        fd.laws.Passive(0.0),
        None,
        time,
        measured,
        ["plant.stiffness", "plant.damping", "x0", "v0"],
    )
    for name, value in (
        ("plant.stiffness", 800.0),
        ("plant.damping", 1.2),
        ("x0", 0.013),
        ("v0", -0.25),
    ):
        assert fit.estimates[name] == pytest.approx(value, rel=1e-9), name
    assert fit.initial["x0"] == 0.0 and fit.initial["v0"] == 0.0
    assert fit.x0 == pytest.approx([0.013], rel=1e-9) and fit.v0 == pytest.approx([-0.25], rel=1e-9)
    assert fit.comparison.normalised_rms_error < 1e-9


def test_each_records_start_is_fitted_in_a_joint_fit():
    # a free damper released from 10 mm at rest (its velocity known), a stuck one struck to
    # 0.2 m/s from its rest position (its velocity unknown): k, kt and both unknown starts
    time = np.arange(3001) * 1e-3
    free = identify.TimeHistoryTest(
        fd.laws.Passive(0.0),
        None,
        time,
        _free_response(2.0, 800.0, 1.2, 0.01, 0.0, time),
        x0=0.008,
        label="released",
    )
    stuck = identify.TimeHistoryTest(
        fd.laws.Passive(1e4),
        None,
        time,
        _free_response(2.0, 1200.0, 1.2, 0.0, 0.2, time),
        v0=0.1,
        label="struck",
    )
    names = ["plant.stiffness", "contact.tangential_stiffness", "test[0].x0", "test[1].v0"]
    fit = identify.fit_time_history_model(
        fd.Oscillator(2.0, 700.0, 1.2), fd.Jenkins(0.3, 500.0), [free, stuck], names
    )
    for name, value in zip(names, (800.0, 400.0, 0.01, 0.2), strict=True):
        assert fit.estimates[name] == pytest.approx(value, rel=1e-8), name
    assert fit.starts[0][0] == pytest.approx([0.01], rel=1e-8) and fit.starts[0][1] == [0.0]
    assert fit.starts[1][0] == [0.0] and fit.starts[1][1] == pytest.approx([0.2], rel=1e-8)
    assert all(c.normalised_rms_error < 1e-8 for c in fit.comparisons)


def test_the_command_line_fits_a_records_start_and_writes_it_to_the_fitted_config(tmp_path):
    time = np.arange(2001) * 1e-3
    measured = _free_response(2.0, 800.0, 1.2, 0.0, 0.3, time)
    identify.write_csv(
        tmp_path / "struck.csv",
        {"time": time, "displacement": measured},
        {"time": "s", "displacement": "m"},
    )
    config = tmp_path / "start.toml"
    config.write_text(
        '[identify]\nfit = "time_history"\nfile = "struck.csv"\n'
        'parameters = ["plant.stiffness", "v0"]\nv0 = 0.25\n'
        '[law]\nname = "passive"\n[law.parameters]\nnormal_force = 0.0\n'
        + _JOINT_MODEL.replace("stiffness = 800.0", "stiffness = 780.0")
    )
    out = tmp_path / "out"
    assert main(["identify", str(config), "--out", str(out), "--quiet"]) == 0
    estimates = json.loads((out / "summary.json").read_text())["estimates"]
    assert estimates["v0"] == pytest.approx(0.3, rel=1e-9)
    assert estimates["plant.stiffness"] == pytest.approx(800.0, rel=1e-9)
    # the run written is the fitted one, from the fitted start: the closed form
    table = np.loadtxt(out / "comparison.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 2], measured, rtol=0, atol=1e-12 * np.max(measured))
    from fricdamp import config as configs

    again = configs.load(out / "fitted.toml", "identify")
    assert again.identify.v0 == estimates["v0"]


# --- standard errors that allow for correlated residuals -------------------------------------
@pytest.mark.parametrize("memory, white_low", [(0.0, None), (0.9, 1.8)])
def test_robust_standard_errors_match_the_spread_of_estimates_under_correlated_noise(
    memory, white_low
):
    # a linear oscillator's chirp response with AR(1) noise (1 % of its RMS), fitted 40
    # times with 40 noise draws: the robust standard errors (Newey-West) match the
    # estimates' spread whether the noise is white or correlated; the plain ones match it
    # for white noise and are optimistic (here 2.5 times) for correlated noise
    import scipy.signal

    dt, steps = 1e-3, 3000
    time = np.arange(steps + 1) * dt
    wn = np.sqrt(2.5e4)
    excitation = fd.ForceSeries(time, np.sin(0.5 * wn * time + 0.25 * wn * time**2))
    plant, contact, law = (
        fd.Oscillator(1.0, 2.5e4, 3.16),
        fd.Jenkins(0.2, 5e4),
        fd.laws.Passive(0.0),
    )
    truth = fd.simulate(plant, contact, law, excitation, dt=dt, duration=steps * dt).displacement
    names = ["plant.stiffness", "plant.damping"]
    estimates, plain, robust = [], [], []
    for seed in range(40):
        draws = np.random.default_rng(seed).normal(0.0, 1.0, time.size)
        noise = scipy.signal.lfilter([1.0], [1.0, -memory], draws)
        noise *= 0.01 * np.sqrt(np.mean(truth**2)) / np.std(noise)
        fit = identify.fit_time_history(
            fd.Oscillator(1.0, 2.55e4, 3.5), contact, law, excitation, time, truth + noise, names
        )
        estimates.append([fit.estimates[n] for n in names])
        plain.append([fit.standard_errors[n] for n in names])
        robust.append([fit.robust_standard_errors[n] for n in names])
    spread = np.std(estimates, axis=0, ddof=1)  # 40 draws: itself within about 11 %
    assert np.all(
        (0.75 < spread / np.mean(robust, axis=0)) & (spread / np.mean(robust, axis=0) < 1.35)
    )
    ratio = spread / np.mean(plain, axis=0)
    if white_low is None:
        assert np.all((0.75 < ratio) & (ratio < 1.35))
    else:
        assert np.all(ratio > white_low)


def test_robust_covariance_of_white_residuals_is_the_plain_one():
    from fricdamp.identify._fields import robust_covariance

    generator = np.random.default_rng(1)
    jacobian = generator.normal(size=(400, 2))
    residuals = generator.normal(size=400)
    plain = np.linalg.inv(jacobian.T @ jacobian) * (residuals @ residuals) / 398
    for segments in ([400], [200, 200]):  # white: segments hardly matter
        robust = robust_covariance(jacobian, residuals, segments)
        np.testing.assert_allclose(np.diag(robust), np.diag(plain), rtol=0.2)
    # segments must cover the residuals exactly
    with pytest.raises(ValueError, match="segments cover 300 residuals of 400"):
        robust_covariance(jacobian, residuals, [100, 200])
