"""identify.time_domain: compare_time_history, schedule_from and fit_time_history's refusals."""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import identify
from fricdamp.errors import ParameterError


def test_figures_of_a_constant_offset_on_the_same_grid():
    time = np.linspace(0.0, 2 * np.pi, 1001)
    measured = np.sin(time)
    comparison = identify.compare_time_history(time, measured, time, measured + 0.01)
    rms_measured = np.sqrt(np.mean(measured**2))  # 1 / sqrt(2) up to the grid's ends
    assert comparison.rms_error == pytest.approx(0.01, rel=1e-12)
    assert comparison.max_error == pytest.approx(0.01, rel=1e-12)
    assert comparison.normalised_rms_error == pytest.approx(0.01 / rms_measured, rel=1e-12)
    assert comparison.correlation == pytest.approx(1.0, abs=1e-12)
    assert comparison.peak_error == pytest.approx(0.01, rel=1e-6)  # (1 + 0.01) / 1 - 1
    assert (comparison.quantity, comparison.unit) == ("displacement", "m")


def test_a_coarser_simulation_is_interpolated_and_the_rest_left_out():
    # a linear record interpolates exactly; measured samples beyond the simulation are left out
    measured_time = np.linspace(0.0, 3.0, 301)
    simulated_time = np.linspace(0.0, 2.0, 5)
    comparison = identify.compare_time_history(
        measured_time, 2.0 * measured_time - 1.0, simulated_time, 2.0 * simulated_time - 1.0
    )
    assert comparison.time[0] == 0.0 and comparison.time[-1] == pytest.approx(2.0)
    assert comparison.time.size == 201
    assert comparison.rms_error < 1e-14
    # a sign error reads as a correlation of -1
    flipped = identify.compare_time_history(
        measured_time, np.sin(measured_time), measured_time, -np.sin(measured_time)
    )
    assert flipped.correlation == pytest.approx(-1.0, abs=1e-12)
    assert flipped.normalised_rms_error == pytest.approx(2.0, rel=1e-12)


@pytest.mark.parametrize(
    "arguments, message",
    [
        (([0, 1, 2], [1, 2], [0, 1, 2], [1, 2, 3]), "measured 2 values at 3 times"),
        (([0, 2, 1], [1, 2, 3], [0, 1, 2], [1, 2, 3]), "measured_time must be strictly increasing"),
        (([0, 1, 2], [1, np.nan, 3], [0, 1, 2], [1, 2, 3]), r"measured\[1\] must be finite"),
        (([5, 6, 7], [1, 2, 3], [0, 1, 2], [1, 2, 3]), "only 0 measured samples lie inside"),
        (([0, 1, 2], [0, 0, 0], [0, 1, 2], [1, 2, 3]), "zero throughout"),
    ],
)
def test_bad_records_are_refused(arguments, message):
    with pytest.raises(ParameterError, match=message):
        identify.compare_time_history(*arguments)


def test_a_schedule_from_a_record_holds_each_sample_over_its_interval():
    time = np.arange(0.0, 0.1 + 1e-12, 0.01)
    normal = np.linspace(0.0, 5.0, time.size)
    law = identify.schedule_from(time, normal, scale=2.0)
    assert law.sample_period == pytest.approx(0.01, rel=1e-12)
    np.testing.assert_array_equal(law.values, 2.0 * normal)
    result = fd.simulate(
        fd.Oscillator(1.0, 100.0), fd.Coulomb(0.3), law, None, dt=0.005, duration=0.2
    )
    # steps 2k and 2k + 1 hold sample k; the last sample is held beyond the record
    expected = np.concatenate([np.repeat(2.0 * normal, 2)[: result.time.size - 1], [10.0]])
    np.testing.assert_array_equal(result.normal_force[: expected.size], expected)
    np.testing.assert_array_equal(result.normal_force[expected.size :], 10.0)


@pytest.mark.parametrize(
    "time, normal, message",
    [
        (
            [0.0, 0.01, 0.03],
            [1.0, 1.0, 1.0],
            "not uniformly sampled: interval 0 is 0.01 s against a mean of 0.015 s",
        ),
        ([0.5, 0.51, 0.52], [1.0, 1.0, 1.0], "it starts at 0.5 s: subtract its first time"),
        ([0.0, 0.01, 0.02], [1.0, -0.02, 1.0], r"normal_force\[1\] is -0.02 N"),
        ([0.0, 0.01, 0.02], [1.0, 1.0], "2 samples for 3 times"),
        ([0.0], [1.0], "at least two samples"),
    ],
)
def test_bad_normal_force_records_are_refused(time, normal, message):
    with pytest.raises(ParameterError, match=message):
        identify.schedule_from(time, normal)


def _fit_arguments():
    time = np.arange(0.0, 0.5 + 1e-9, 1e-3)
    excitation = fd.Harmonic(1.0, 150.0)
    plant, contact = fd.Oscillator(1.0, 2.5e4, 3.0), fd.Jenkins(0.2, 5e4)
    record = fd.simulate(
        plant, contact, fd.laws.Passive(2.0), excitation, dt=1e-3, duration=time[-1]
    )
    return plant, contact, fd.laws.Passive(2.0), excitation, time, record.displacement


@pytest.mark.parametrize(
    "change, message",
    [
        ({"parameters": []}, "at least one field"),
        ({"parameters": ["plant.mass", "plant.mass"]}, "names a field twice"),
        ({"parameters": ["plant.colour"]}, "Oscillator has no field 'colour'"),
        ({"parameters": ["mass"]}, "'mass' is not a model field"),
        ({"parameters": ["plant.inertia"]}, "inertia is the oscillator's mass: name plant.mass"),
        ({"parameters": ["contact[1].friction_coefficient"]}, "the model has one contact"),
        ({"dof": 2}, "dof 2: the plant has 1 dof"),
        ({"dof": -1}, "dof -1: the plant has 1 dof"),
        ({"plant": fd.Oscillator(1.0, 2.5e4, 0.0)}, "plant.damping starts at 0.0"),
        ({"time_shift": 0.25}, "starts at 0.25 s"),
        ({"measured": np.zeros(501)}, "zero throughout"),
        ({"measured": np.ones(40)}, "40 samples for 501 times"),
    ],
)
def test_bad_fits_are_refused(change, message):
    plant, contact, law, excitation, time, measured = _fit_arguments()
    arguments = {
        "plant": plant,
        "contact": contact,
        "law": law,
        "excitation": excitation,
        "time": time + change.pop("time_shift", 0.0),
        "measured": measured,
        "parameters": ["plant.damping"],
    } | change
    with pytest.raises(ParameterError, match=message):
        identify.fit_time_history(**arguments)


def test_a_window_keeps_only_its_samples():
    time = np.linspace(0.0, 2.0, 201)
    measured = np.sin(time)
    simulated = measured + np.where(time < 1.0, 0.5, 0.01)
    comparison = identify.compare_time_history(time, measured, time, simulated, window=(1.0, 2.0))
    assert comparison.time[0] == 1.0 and comparison.time[-1] == 2.0
    assert comparison.rms_error == pytest.approx(0.01, rel=1e-12)
    with pytest.raises(ParameterError, match="start < stop"):
        identify.compare_time_history(time, measured, time, simulated, window=(1.0, 0.5))
    with pytest.raises(ParameterError, match="inside the simulated span 0-2 s and the window"):
        identify.compare_time_history(time, measured, time, simulated, window=(5.0, 6.0))


def test_a_fit_leaves_out_a_corrupted_stretch_outside_its_window():
    # the record's first 0.1 s saturated (clipped at a tenth of the peak): fitted whole the
    # damping comes out wrong; with the window after it, exact
    plant, contact, law, excitation, time, measured = _fit_arguments()
    corrupted = np.array(measured)
    early = time < 0.1
    corrupted[early] = np.clip(corrupted[early], -0.1 * np.ptp(measured), 0.1 * np.ptp(measured))
    start = fd.Oscillator(1.0, 2.5e4, 4.0)
    arguments = (start, contact, law, excitation, time, corrupted, ["plant.damping"])
    whole = identify.fit_time_history(*arguments)
    windowed = identify.fit_time_history(*arguments, window=(0.1, 0.5))
    assert windowed.estimates["plant.damping"] == pytest.approx(3.0, rel=1e-6)
    assert abs(whole.estimates["plant.damping"] / 3.0 - 1.0) > 1e-3
    assert windowed.comparison.time[0] == pytest.approx(0.1)


def test_a_schedule_has_no_periodic_steady_state():
    law = fd.laws.Schedule(np.linspace(0.0, 5.0, 50), sample_period=1e-3)
    plant, contact = fd.Oscillator(1.0, 2.5e4, 3.0), fd.Jenkins(0.2, 5e4)
    with pytest.raises(ParameterError, match="Schedule is not periodic"):
        fd.steady_state(plant, contact, law, fd.Harmonic(1.0, 150.0))
    with pytest.raises(ParameterError, match="Schedule is not periodic"):
        fd.frequency_sweep(plant, contact, [law], [150.0], force_amplitude=1.0, progress=False)


def test_fields_that_enter_only_as_a_product_are_undetermined_but_their_product_is_fitted():
    # mu and N act only as mu N: each is undetermined (inf, NaN correlations), their
    # product exact; the plant's fields correlate among themselves, symmetric, unit diagonal
    plant, contact, law, excitation, time, measured = _fit_arguments()
    fit = identify.fit_time_history(
        fd.Oscillator(1.05, 2.5e4, 3.5),  # the stiffness as in the record, not fitted
        fd.Jenkins(0.18, 5e4),
        fd.laws.Passive(2.3),
        excitation,
        time,
        measured,
        ["plant.mass", "plant.damping", "contact.friction_coefficient", "law.normal_force"],
    )
    product = fit.estimates["contact.friction_coefficient"] * fit.estimates["law.normal_force"]
    assert product == pytest.approx(0.2 * 2.0, rel=1e-6)
    assert fit.standard_errors["contact.friction_coefficient"] == np.inf
    assert fit.standard_errors["law.normal_force"] == np.inf
    matrix = fit.estimate_correlation
    assert np.all(np.isnan(matrix[2:, :])) and np.all(np.isnan(matrix[:, 2:]))
    np.testing.assert_allclose(matrix[:2, :2], matrix[:2, :2].T)
    np.testing.assert_allclose(np.diag(matrix)[:2], 1.0)
    assert abs(matrix[0, 1]) < 1.0


def test_a_candidate_run_that_fails_does_not_end_the_fit(monkeypatch):
    # the third run (a trial step) stops with a SimulationError, as a Zeno accumulation
    # would: the fit steps back and still reaches the record's damping
    import fricdamp.sim

    plant, contact, law, excitation, time, measured = _fit_arguments()
    original, calls = fricdamp.sim.simulate, {"count": 0}

    def flaky(*args, **kwargs):
        calls["count"] += 1
        if calls["count"] == 3:
            raise fd.SimulationError("too many stick-slip changes inside one step")
        return original(*args, **kwargs)

    monkeypatch.setattr(fricdamp.sim, "simulate", flaky)
    fit = identify.fit_time_history(
        fd.Oscillator(1.0, 2.5e4, 4.0), contact, law, excitation, time, measured, ["plant.damping"]
    )
    assert calls["count"] > 3
    assert fit.estimates["plant.damping"] == pytest.approx(3.0, rel=1e-6)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"time_shift": 0.25}, "test 'N = 2' .*starts at 0.25 s"),
        ({"measured": np.zeros(501)}, "zero throughout"),
        ({"measured": np.ones(40)}, "40 samples for 501 times"),
        ({"window": (0.1, 0.1005)}, "only 1 samples lie inside the window"),
        ({"window": (0.3, 0.2)}, "start < stop"),
        ({"noise": -1e-6}, "noise must be > 0"),
        (
            {
                "time": np.r_[
                    0.0, np.cumsum(np.full(500, 1e-3) * (1 + 0.01 * (-1) ** np.arange(500)))
                ]
            },
            "not uniformly sampled",
        ),
    ],
)
def test_bad_time_history_tests_are_refused(change, message):
    _, _, law, excitation, time, measured = _fit_arguments()
    arguments = {
        "law": law,
        "excitation": excitation,
        "time": time + change.pop("time_shift", 0.0),
        "measured": measured,
        "label": "N = 2",
    } | change
    with pytest.raises(ParameterError, match=message):
        identify.TimeHistoryTest(**arguments)


def test_a_time_history_tests_arrays_are_its_own_and_read_only():
    _, _, law, excitation, time, measured = _fit_arguments()
    test = identify.TimeHistoryTest(law, excitation, time, measured)
    measured[5] = 1.0  # the caller's array changes; the test's does not
    assert test.measured[5] != 1.0
    with pytest.raises(ValueError):
        test.time[0] = 1.0


def test_bad_joint_fits_are_refused():
    plant, contact, law, excitation, time, measured = _fit_arguments()
    test = identify.TimeHistoryTest(law, excitation, time, measured)
    noisy = identify.TimeHistoryTest(law, excitation, time, measured, noise=1e-6, label="b")
    for tests, parameters, message in (
        ([test], ["law.normal_force"], "each test gives its own law"),
        ([], ["plant.damping"], "non-empty sequence of fricdamp.identify.TimeHistoryTest"),
        ([(law, excitation, time, measured)], ["plant.damping"], "TimeHistoryTest"),
        ([test, noisy], ["plant.damping"], r"tests \['record 1'\] give no noise"),
        ([test], ["plant.colour"], "Oscillator has no field 'colour'"),
    ):
        with pytest.raises(ParameterError, match=message):
            identify.fit_time_history_model(plant, contact, tests, parameters)
    # one test on its own is taken as a sequence of one
    fit = identify.fit_time_history_model(plant, contact, test, ["plant.damping"])
    assert fit.estimates["plant.damping"] == pytest.approx(3.0, rel=1e-9)
    assert len(fit.comparisons) == 1


def test_a_joint_fits_failing_candidate_run_does_not_end_it(monkeypatch):
    # the second record's run of the first trial step stops with a SimulationError: the
    # whole evaluation counts as failed, the fit steps back and reaches the damping
    import fricdamp.sim

    plant, contact, law, excitation, time, measured = _fit_arguments()
    tests = [identify.TimeHistoryTest(law, excitation, time, measured, label=k) for k in "ab"]
    original, calls = fricdamp.sim.simulate, {"count": 0}

    def flaky(*args, **kwargs):
        calls["count"] += 1
        if calls["count"] == 4:
            raise fd.SimulationError("too many stick-slip changes inside one step")
        return original(*args, **kwargs)

    monkeypatch.setattr(fricdamp.sim, "simulate", flaky)
    start = fd.Oscillator(1.0, 2.5e4, 4.0)
    fit = identify.fit_time_history_model(start, contact, tests, ["plant.damping"])
    assert calls["count"] > 4
    assert fit.estimates["plant.damping"] == pytest.approx(3.0, rel=1e-6)


def test_bad_start_names_are_refused():
    plant, contact, law, excitation, time, measured = _fit_arguments()
    single = {"excitation": excitation, "time": time, "measured": measured}
    for parameters, message in (
        (["test[0].x0"], "test\\[k\\]. names a record of fit_time_history_model; here .* x0"),
        (["x0[1]"], "the plant has 1 dofs"),
    ):
        with pytest.raises(ParameterError, match=message):
            identify.fit_time_history(plant, contact, law, **single, parameters=parameters)
    chain = fd.Chain([1.0, 1.0], [1e4], [1.0], ground_stiffness=[2.5e4, 0.0])
    with pytest.raises(ParameterError, match="the plant has 2 dofs; name one, v0\\[d\\]"):
        identify.fit_time_history(chain, contact, law, **single, parameters=["v0"])
    tests = [identify.TimeHistoryTest(law, excitation, time, measured) for _ in range(2)]
    for parameters, message in (
        (["x0"], "name the record whose start is fitted, test\\[k\\].x0"),
        (["test[2].v0"], "there are 2 tests"),
    ):
        with pytest.raises(ParameterError, match=message):
            identify.fit_time_history_model(plant, contact, tests, parameters)


def test_fitted_starts_go_into_the_configs_start_keys():
    from fricdamp.config import with_estimates

    config = {
        "identify": {"x0": 0.0, "v0": [0.0, 0.1], "test": [{"x0": 0.0}, {"v0": 0.5}]},
        "plant": {"type": "oscillator", "mass": 1.0, "stiffness": 1.0, "damping": 0.1},
    }
    fitted = with_estimates(
        config, {"x0": 0.2, "v0[1]": 0.3, "test[1].v0": 0.7, "test[0].x0[2]": 0.4}
    )
    assert fitted["identify"]["x0"] == 0.2
    assert fitted["identify"]["v0"] == [0.0, 0.3]
    assert fitted["identify"]["test"][1]["v0"] == 0.7
    assert fitted["identify"]["test"][0]["x0"] == [0.0, 0.0, 0.4]
    assert config["identify"]["x0"] == 0.0  # the resolved config itself is left as it was
