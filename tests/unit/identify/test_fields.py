"""What a model fit's field estimates carry: robust covariance and draws from it."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import identify
from fricdamp.errors import ParameterError
from fricdamp.identify._fields import FieldEstimates


def _estimates(names, estimates, covariance):
    covariance = np.asarray(covariance, dtype=float)
    errors = np.sqrt(np.diag(covariance))
    return FieldEstimates(
        names=tuple(names),
        initial=dict(zip(names, estimates, strict=True)),
        estimates=dict(zip(names, estimates, strict=True)),
        standard_errors=dict(zip(names, errors, strict=True)),
        estimate_correlation=covariance / np.outer(errors, errors),
        robust_standard_errors=dict(zip(names, errors, strict=True)),
        robust_covariance=covariance,
    )


def test_draws_follow_the_estimates_distribution():
    # a 1 % spread and a correlation of -0.8 between a stiffness and a damping, and a start
    # (drawn normally) of spread 2e-4 about 1e-4: 20 000 draws' mean, spread and
    # correlation against the covariance (log-normal to first order in the 1 % spread)
    names = ["plant.stiffness", "plant.damping", "x0"]
    errors = np.array([250.0, 0.0316, 2e-4])
    correlation = np.array([[1.0, -0.8, 0.0], [-0.8, 1.0, 0.3], [0.0, 0.3, 1.0]])
    fit = _estimates(names, [2.5e4, 3.16, 1e-4], correlation * np.outer(errors, errors))
    values = np.array([[d[n] for n in names] for d in fit.draws(20_000, seed=3)])
    assert np.all(np.abs(values.mean(axis=0) - [2.5e4, 3.16, 1e-4]) < 0.03 * errors)
    np.testing.assert_allclose(values.std(axis=0), errors, rtol=0.03)
    np.testing.assert_allclose(np.corrcoef(values.T), correlation, atol=0.03)
    assert np.any(values[:, 2] < 0.0)  # a start may cross zero
    assert fit.draws(5, seed=3) == fit.draws(5, seed=3)  # seeded: repeatable


def test_draws_keep_a_log_fitted_fields_sign():
    fit = _estimates(["contact.friction_coefficient"], [0.2], [[0.3**2]])  # 150 % spread
    values = [d["contact.friction_coefficient"] for d in fit.draws(2000)]
    assert min(values) > 0.0
    # log-normal: the median is the estimate
    assert np.median(values) == pytest.approx(0.2, rel=0.1)


def test_undetermined_fields_and_bad_counts_are_refused():
    fit = _estimates(["plant.damping"], [3.0], [[0.01]])
    with pytest.raises(ParameterError, match="count must be at least 1"):
        fit.draws(0)
    time = np.arange(0.0, 0.5 + 1e-9, 1e-3)
    plant = fd.Oscillator(1.0, 2.5e4, 3.0)
    run = fd.simulate(
        plant,
        fd.Jenkins(0.2, 5e4),
        fd.laws.Passive(0.0),
        fd.Harmonic(1.0, 150.0),
        dt=1e-3,
        duration=time[-1],
    )
    free = identify.fit_time_history(
        plant,
        fd.Jenkins(0.2, 5e4),
        fd.laws.Passive(0.0),
        fd.Harmonic(1.0, 150.0),
        time,
        run.displacement,
        ["plant.damping", "contact.tangential_stiffness"],
    )
    assert free.robust_standard_errors["contact.tangential_stiffness"] == np.inf
    assert np.isnan(free.robust_covariance[1]).all()
    with pytest.raises(
        ParameterError, match=r"\['contact.tangential_stiffness'\] are not determined"
    ):
        free.draws(10)


def test_fits_save_themselves_as_json(tmp_path):
    import json

    time = np.arange(0.0, 0.5 + 1e-9, 1e-3)
    plant, contact, law = fd.Oscillator(1.0, 2.5e4, 3.0), fd.Jenkins(0.2, 5e4), fd.laws.Passive(0.0)
    run = fd.simulate(plant, contact, law, fd.Harmonic(1.0, 150.0), dt=1e-3, duration=time[-1])
    fit = identify.fit_time_history(
        fd.Oscillator(1.0, 2.4e4, 3.0),
        contact,
        law,
        fd.Harmonic(1.0, 150.0),
        time,
        run.displacement,
        ["plant.stiffness", "contact.tangential_stiffness"],  # kt: undetermined at N = 0
    )
    saved = json.loads(fit.save(tmp_path / "out" / "fit.json").read_text())
    assert saved["type"] == "TimeHistoryFit" and saved["version"] == fd.__version__
    assert saved["estimates"] == fit.estimates
    assert saved["standard_errors"]["contact.tangential_stiffness"] is None  # inf
    assert saved["model"][0] == {"type": "Oscillator", "mass": 1.0, "damping": 3.0} | {
        "stiffness": fit.estimates["plant.stiffness"]
    }
    assert saved["model"][2]["type"] == "Passive"
    assert saved["comparison"]["measured"] == fit.comparison.measured.tolist()
    # a closed-form fit too; only .json
    decay = identify.free_decay(time, np.exp(-2.0 * time) * np.cos(60.0 * time))
    again = json.loads(decay.save(tmp_path / "decay.json").read_text())
    assert again["damping_ratio"] == decay.damping_ratio
    with pytest.raises(ParameterError, match="a fit saves as .json"):
        decay.save(tmp_path / "decay.csv")
