"""fit_receptance_model: model fields fitted to receptances by sweeping the model, against
closed forms (the free and the stuck damper are linear) and the synthesised Fig. 8 tests."""

from pathlib import Path

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import identify
from fricdamp.errors import ParameterError

DATA = Path(__file__).resolve().parents[2] / "examples" / "data"
MASS, STIFFNESS, DAMPING, KT = 1.0, 2.5e4, 3.2, 5e4


def _linear(omega, stiffness):
    return 1.0 / (stiffness - MASS * omega**2 + 1j * DAMPING * omega)


def test_the_free_and_the_stuck_damper_are_fitted_to_their_closed_forms():
    wn = np.sqrt(STIFFNESS / MASS)
    omega = wn * np.linspace(0.6, 2.2, 25)
    free = identify.ReceptanceTest(fd.laws.Passive(0.0), omega, _linear(omega, STIFFNESS), 1.0)
    fit = identify.fit_receptance_model(
        fd.Oscillator(1.1 * MASS, 0.9 * STIFFNESS, 1.3 * DAMPING),
        fd.Jenkins(0.2, KT),
        [free],
        ["plant.mass", "plant.stiffness", "plant.damping", "contact.tangential_stiffness"],
    )
    for name, value in (("mass", MASS), ("stiffness", STIFFNESS), ("damping", DAMPING)):
        assert fit.estimates[f"plant.{name}"] == pytest.approx(value, rel=1e-6), name
    # at N = 0 the contact carries no force: no test determines its stiffness
    assert fit.standard_errors["contact.tangential_stiffness"] == np.inf
    assert fit.comparisons[0].rms_error_db < 1e-6
    # a normal force no excitation here can overcome: the contact always stuck, a spring kt
    stuck = identify.ReceptanceTest(
        fd.laws.Passive(1e5), omega, _linear(omega, STIFFNESS + KT), 1.0
    )
    fit = identify.fit_receptance_model(
        fd.Oscillator(MASS, STIFFNESS, DAMPING),
        fd.Jenkins(0.2, 0.7 * KT),
        [stuck],
        ["contact.tangential_stiffness", "contact.friction_coefficient"],
    )
    assert fit.estimates["contact.tangential_stiffness"] == pytest.approx(KT, rel=1e-6)
    # ... nor its friction coefficient, which never acts
    assert fit.standard_errors["contact.friction_coefficient"] == np.inf


def test_a_transmissibility_fit_to_its_closed_form_and_what_it_cannot_tell():
    # the free damper on a moving support: X / Y = (k + i c w) / (k - m w^2 + i c w)
    wn = np.sqrt(STIFFNESS / MASS)
    omega = wn * np.linspace(0.5, 2.0, 25)
    closed = (STIFFNESS + 1j * DAMPING * omega) / (
        STIFFNESS - MASS * omega**2 + 1j * DAMPING * omega
    )
    test = identify.TransmissibilityTest(fd.laws.Passive(0.0), omega, closed, 1e-3, "shaker")
    fit = identify.fit_receptance_model(
        fd.Oscillator(MASS, 0.9 * STIFFNESS, 1.3 * DAMPING),
        fd.Jenkins(0.2, KT),
        [test],
        ["plant.stiffness", "plant.damping"],
    )
    assert fit.estimates["plant.stiffness"] == pytest.approx(STIFFNESS, rel=1e-6)
    assert fit.estimates["plant.damping"] == pytest.approx(DAMPING, rel=1e-6)
    assert fit.comparisons[0].label == "shaker" and fit.comparisons[0].rms_error_db < 1e-6
    # a transmissibility depends on k / m and c / m only: m, k and c together are not
    # determined (their common scale is free): the ratios come out, and the estimates'
    # correlations say so (+1 to 1e-5; with data this clean the standard errors, which
    # scale with the residuals, do not: the finite differences' noise, 1e-10 / 1e-6,
    # hides the null direction from the singular-value test)
    scaled = identify.fit_receptance_model(
        fd.Oscillator(1.2 * MASS, 0.9 * STIFFNESS, 1.3 * DAMPING),
        fd.Jenkins(0.2, KT),
        [test],
        ["plant.mass", "plant.stiffness", "plant.damping"],
    )
    mass = scaled.estimates["plant.mass"]
    assert scaled.estimates["plant.stiffness"] / mass == pytest.approx(STIFFNESS / MASS, rel=1e-6)
    assert scaled.estimates["plant.damping"] / mass == pytest.approx(DAMPING / MASS, rel=1e-6)
    assert np.all(scaled.estimate_correlation > 1.0 - 1e-5)


def test_the_synthesised_fig8_tests_are_fitted_jointly_within_their_standard_errors():
    # the example receptances at N = 2 and 10 N (the placeholder rig, 1 % noise in magnitude
    # and phase; true mu = 0.2, kt = 5e4), from a contact 20 % off
    tests = []
    for normal in (2.0, 10.0):
        data = fd.read_measurements(DATA / f"receptance_N{normal:g}.csv")
        tests.append(
            identify.ReceptanceTest(
                fd.laws.Passive(normal), data["omega"], data["receptance"], 1.0, f"N = {normal:g}"
            )
        )
    fit = identify.fit_receptance_model(
        fd.Oscillator.from_damping_ratio(1.0, 2.5e4, 0.01),
        fd.Jenkins(0.16, 6e4),
        tests,
        ["contact.friction_coefficient", "contact.tangential_stiffness"],
    )
    for name, value in (("friction_coefficient", 0.2), ("tangential_stiffness", 5e4)):
        error = fit.standard_errors[f"contact.{name}"]
        assert 0.0 < error < 0.01 * value
        assert abs(fit.estimates[f"contact.{name}"] - value) < 4.0 * error, name
    assert [c.label for c in fit.comparisons] == ["N = 2", "N = 10"]
    assert all(c.rms_error_db < 0.15 for c in fit.comparisons)  # the 1 % noise: 0.087 dB
    assert fit.model[1].friction_coefficient == fit.estimates["contact.friction_coefficient"]


@pytest.mark.parametrize(
    "tests, parameters, options, message",
    [
        (None, ["law.normal_force"], {}, "fits plant and contact fields; each test gives"),
        ([], ["plant.damping"], {}, "non-empty sequence of fricdamp.identify.ReceptanceTest or"),
        (None, ["plant.damping"], {"jobs": 2}, "jobs is set by fit_receptance_model"),
        (None, "plant.damping", {}, "a list of field names"),
    ],
)
def test_bad_receptance_fits_are_refused(tests, parameters, options, message):
    omega = np.linspace(100.0, 200.0, 5)
    test = identify.ReceptanceTest(fd.laws.Passive(0.0), omega, _linear(omega, STIFFNESS), 1.0)
    with pytest.raises(ParameterError, match=message):
        identify.fit_receptance_model(
            fd.Oscillator(MASS, STIFFNESS, DAMPING),
            fd.Jenkins(0.2, KT),
            [test] if tests is None else tests,
            parameters,
            **options,
        )


@pytest.mark.parametrize(
    "omega, receptance, message",
    [
        ([2.0, 1.0], [1.0, 1.0], "strictly increasing"),
        ([1.0, 2.0], [1.0], "1 values for 2 frequencies"),
        ([1.0, 2.0], [1.0, np.nan], r"receptance\[1\] is \(nan\+0j\)"),
    ],
)
def test_bad_receptance_tests_are_refused(omega, receptance, message):
    with pytest.raises(ParameterError, match=message):
        identify.ReceptanceTest(fd.laws.Passive(0.0), omega, receptance, 1.0)


def test_the_command_line_fit_of_the_example_receptances(tmp_path, capsys):
    import json

    from fricdamp.cli import main

    config = DATA.parent / "identify_receptance_model.toml"
    out = tmp_path / "out"
    assert main(["identify", str(config), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    estimates, errors = summary["estimates"], summary["standard_errors"]
    for name, value in (("friction_coefficient", 0.2), ("tangential_stiffness", 5e4)):
        key = f"contact.{name}"
        assert abs(estimates[key] - value) < 4.0 * errors[key], key
        assert f"{key} = {estimates[key]:.6g} +- {errors[key]:.2g}" in printed
    assert estimates["rms_error_db (N = 2 N)"] < 0.15
    matrix = summary["estimate_correlation"]
    mu, kt = "contact.friction_coefficient", "contact.tangential_stiffness"
    assert matrix[mu][mu] == pytest.approx(1.0)
    assert matrix[mu][kt] == pytest.approx(matrix[kt][mu], abs=1e-12)
    assert -1.0 < matrix[mu][kt] < 1.0
    assert summary["file"] == [str(DATA / "receptance_N2.csv"), str(DATA / "receptance_N10.csv")]
    assert (out / "fit.png").exists()
    # fitted.toml: the config with the estimates, which fits again to where it starts
    fitted = config.read_text()
    text = (out / "fitted.toml").read_text()
    assert f"friction_coefficient = {estimates['contact.friction_coefficient']!r}" in text
    assert "friction_coefficient = 0.16" in fitted  # the example's own start is untouched
    again = tmp_path / "again"
    assert main(["identify", str(out / "fitted.toml"), "--out", str(again), "--quiet"]) == 0
    refit = json.loads((again / "summary.json").read_text())["estimates"]
    for key in ("contact.friction_coefficient", "contact.tangential_stiffness"):
        assert refit[key] == pytest.approx(estimates[key], rel=1e-6)


@pytest.mark.parametrize(
    "change, message",
    [
        (
            ("normal_force = 10.0\n", 'normal_force = 10.0\n[law]\nname = "passive"\n'),
            "remove [law]",
        ),
        (
            ('fit = "receptance_model"', 'fit = "receptance_model"\nfile = "x.csv"'),
            "not identify.file",
        ),
        (("force_amplitude = 1.0", "mass = 1.0"), "[[identify.test]] 1: give its force_amplitude"),
        (
            ('parameters = ["contact.friction_coefficient", "contact.tangential_stiffness"]', ""),
            "identify.parameters (the model fields to fit) is for",
        ),
        (
            ("data/receptance_N10.csv", "data/nothing.csv"),
            "[[identify.test]] 2: no measurement file",
        ),
    ],
)
def test_bad_receptance_model_configs_are_refused(tmp_path, capsys, change, message):
    from fricdamp.cli import main

    text = (DATA.parent / "identify_receptance_model.toml").read_text()
    assert change[0] in text
    config = tmp_path / "bad.toml"
    config.write_text(text.replace(change[0], change[1]).replace('"data/', f'"{DATA}/'))
    assert main(["identify", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert message in error, error


def test_a_starting_model_without_steady_states_is_refused_with_the_frequencies():
    # an undamped oscillator with the free damper has no periodic orbit at omega_n
    omega = np.array([80.0, 100.0, 120.0])
    plant = fd.Oscillator(1.0, 1e4, 0.0)
    test = identify.ReceptanceTest(
        fd.laws.Passive(0.0), omega, 1.0 / (1e4 - omega**2 + 1j * 0.1 * omega), 1.0, "free"
    )
    with pytest.raises(ParameterError, match="test free: the starting model has no periodic"):
        identify.fit_receptance_model(
            plant,
            fd.Jenkins(0.2, KT),
            [test],
            ["plant.stiffness"],
            max_periods=40,
            stagnation_periods=10,
        )


def test_the_command_line_fits_a_shaker_tables_transmissibility(tmp_path):
    # the example shaker-table file (the frame of examples/transmissibility.py, brace free,
    # 1 % noise; true k = 1.579e5 N/m, c = 2 zeta sqrt(k m) = 502.6 N s/m with m known)
    import json

    from fricdamp.cli import main

    config = tmp_path / "shaker.toml"
    config.write_text(
        f"""[identify]
fit = "receptance_model"
parameters = ["plant.stiffness", "plant.damping"]
[[identify.test]]
file = "{DATA / "transmissibility.csv"}"
normal_force = 0.0
base_amplitude = 5e-3
[plant]
type = "oscillator"
mass = 1000.0
stiffness = 1.4e5
damping = 700.0
[contact]
type = "jenkins"
friction_coefficient = 0.3
tangential_stiffness = 3.158e5
"""
    )
    out = tmp_path / "out"
    assert main(["identify", str(config), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for name, value in (("stiffness", 1.579e5), ("damping", 2 * 0.02 * np.sqrt(1.579e8))):
        key = f"plant.{name}"
        error = summary["standard_errors"][key]
        assert abs(summary["estimates"][key] - value) < 4.0 * error < 0.05 * value, key
