"""simulate() refuses bad input with clear errors and loses nothing."""

import dataclasses
import warnings

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.errors import FricdampWarning, ParameterError, SimulationError

PLANT = fd.Oscillator(1.0, 100.0, 0.1)
CONTACT = fd.Coulomb(0.3)
LAW = fd.laws.Passive(1.0)


def _simulate(**overrides):
    kwargs = dict(dt=0.01, duration=1.0)
    kwargs.update(overrides)
    return fd.simulate(PLANT, CONTACT, LAW, fd.Harmonic(1.0, 5.0), **kwargs)


@pytest.mark.parametrize(
    "overrides, pattern",
    [
        (dict(dt=0.0), "dt"),
        (dict(dt=-0.1), "dt"),
        (dict(dt=np.nan), "dt"),
        (
            dict(duration=1.005),
            r"multiple of dt = 0.01 s; choose dt = 0.005 \(or 0.01005, the nearest\)",
        ),
        (dict(duration=np.inf), "duration"),
        (dict(method="rk4"), "method"),
        (dict(x0=np.nan), "x0"),
        (dict(v0=[1.0, 2.0]), "v0"),
        (dict(save_every=0), "save_every"),
        (dict(save_at=[0.005]), r"save_at time 0.005 s is not a step time"),
        (dict(save_at=[0.5], save_every=2), "save_every or save_at, not both"),
        (dict(dtt=0.1), "did you mean 'dt'"),
        (dict(save_evry=2), "save_every"),
    ],
)
def test_bad_simulate_arguments(overrides, pattern):
    with pytest.raises(ParameterError, match=pattern):
        _simulate(**overrides)


def test_law_period_must_be_a_multiple_of_dt():
    with pytest.raises(ParameterError, match="sample_period"):
        fd.simulate(
            PLANT, CONTACT, fd.laws.Passive(1.0, sample_period=0.015), None, dt=0.01, duration=1.0
        )


def test_dof_out_of_range():
    with pytest.raises(ParameterError, match="dof"):
        fd.simulate(PLANT, fd.Coulomb(0.3, dof=1), LAW, None, dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="dof"):
        fd.simulate(PLANT, CONTACT, LAW, fd.Harmonic(1.0, 1.0, dof=2), dt=0.01, duration=1.0)


def test_output_that_would_not_fit_is_refused_before_running():
    with pytest.raises(ParameterError, match="save_every"):
        _simulate(dt=1e-6, duration=1000.0, max_output_bytes=1e6)
    # 1e10 steps at the default limit: refused by arithmetic, before even the saved steps'
    # index (75 GiB) is allocated (it raised numpy's MemoryError)
    with pytest.raises(ParameterError, match="10000000001 samples"):
        _simulate(dt=1e-6, duration=1e4)


def test_wrong_types_are_named():
    with pytest.raises(ParameterError, match="plant"):
        fd.simulate("oscillator", CONTACT, LAW, None, dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="contact"):
        fd.simulate(PLANT, "coulomb", LAW, None, dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="law"):
        fd.simulate(PLANT, [CONTACT, CONTACT], [LAW, LAW, LAW], None, dt=0.01, duration=1.0)
    with pytest.raises(ParameterError, match="excitation"):
        fd.simulate(PLANT, CONTACT, LAW, 3.0, dt=0.01, duration=1.0)


def test_redundant_coulomb_contacts_are_refused():
    with pytest.raises(ParameterError, match="merge"):
        fd.simulate(PLANT, [fd.Coulomb(0.1), fd.Coulomb(0.2)], LAW, None, dt=0.01, duration=1.0)


class _NegativeLaw(fd.laws.Law):
    def step(self, observation, state):
        return (-1.0 if observation.time >= 0.5 else 1.0), state


def test_a_law_returning_a_negative_force_stops_the_run_and_keeps_the_samples():
    with pytest.raises(SimulationError, match=r"law\[0\].*-1\.0") as info:
        fd.simulate(PLANT, CONTACT, _NegativeLaw(), fd.Harmonic(1.0, 5.0), dt=0.01, duration=1.0)
    partial = info.value.result
    assert partial.time.size == 50 and partial.time[-1] == pytest.approx(0.49)


@pytest.mark.parametrize("compiled", [True, False])
def test_the_statistics_include_the_start(compiled):
    # a damped free decay from x0 at rest: |x| < x0 and |v| < the closed form's peak after
    # t = 0, so the largest |x| is x0 itself (until session 22 only step ends counted:
    # a free decay reported less than its own start); from v0, |v| peaks at the start
    x0, v0 = 0.01, 0.3
    decay = fd.simulate(PLANT, None, [], None, dt=0.01, duration=2.0, x0=x0, compiled=compiled)
    assert decay.statistics.max_abs_displacement[0] == x0
    assert np.abs(decay.displacement[1:]).max() < x0
    kick = fd.simulate(PLANT, None, [], None, dt=0.01, duration=2.0, v0=v0, compiled=compiled)
    assert kick.statistics.max_abs_velocity[0] == v0
    assert kick.statistics.max_abs_displacement[0] == np.abs(kick.displacement).max()


def test_saving_every_nth_step_and_at_given_times():
    full = _simulate()
    every = _simulate(save_every=10)
    np.testing.assert_array_equal(every.displacement, full.displacement[::10])
    assert every.statistics.max_abs_displacement == full.statistics.max_abs_displacement
    chosen = _simulate(save_at=[0.0, 0.25, 1.0])
    np.testing.assert_array_equal(chosen.time, [0.0, 0.25, 1.0])
    np.testing.assert_array_equal(chosen.displacement, full.displacement[[0, 25, 100]])


def test_continuing_from_a_final_state_equals_one_long_run():
    whole = _simulate(duration=2.0)
    first = _simulate(duration=1.0)
    # the exosystem restarts at t = 0, so continue with the phase advanced by 5 rad/s * 1 s
    second = fd.simulate(
        PLANT,
        CONTACT,
        LAW,
        fd.Harmonic(1.0, 5.0, phase=5.0),
        dt=0.01,
        duration=1.0,
        initial_state=first.final_state,
    )
    np.testing.assert_allclose(second.displacement, whole.displacement[100:], rtol=0, atol=1e-12)


def test_result_saves_to_npz(tmp_path):
    result = _simulate()
    path = result.save(tmp_path / "run")
    loaded = np.load(path)
    # every array of the record (until session 21 the deformation was left out)
    arrays = [
        f.name
        for f in dataclasses.fields(result)
        if isinstance(getattr(result, f.name), np.ndarray)
    ]
    assert "deformation" in arrays
    for name in arrays:
        np.testing.assert_array_equal(loaded[name], getattr(result, name), err_msg=name)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]  # no temporary left


def test_a_saved_run_loads_back_whole_and_continues_as_one_long_run(tmp_path):
    from fricdamp.analysis import absolute_acceleration, hysteresis_loop

    # a Jenkins case A run under a harmonic force: law memory in the final state
    model = (fd.Oscillator(1.0, 1e4, 2.0), fd.Jenkins(0.2, 2e4), fd.laws.PeakOptimal())
    omega = 100.0
    first = fd.simulate(*model, fd.Harmonic(1.0, omega), dt=1e-3, duration=0.5)
    first.save(tmp_path / "first")
    loaded = fd.SimulationResult.load(tmp_path / "first")  # .npz added, as save does
    for field in dataclasses.fields(first):
        value = getattr(first, field.name)
        if isinstance(value, np.ndarray):
            read = getattr(loaded, field.name)
            assert read.dtype == value.dtype, field.name
            np.testing.assert_array_equal(read, value, err_msg=field.name)
    for field in dataclasses.fields(first.statistics):
        np.testing.assert_array_equal(
            getattr(loaded.statistics, field.name), getattr(first.statistics, field.name)
        )
    assert type(loaded.statistics.mode_changes) is int
    assert loaded.status == first.status and loaded.version == first.version
    assert loaded.parameters["dt"] == 1e-3 and loaded.parameters["method"] == "exact"
    assert "PeakOptimal" in loaded.parameters["model"]
    # continued in another process from the file: the second half of one long run
    whole = fd.simulate(*model, fd.Harmonic(1.0, omega), dt=1e-3, duration=1.0)
    second = fd.simulate(
        *model,
        fd.Harmonic(1.0, omega, phase=omega * 0.5),
        dt=1e-3,
        duration=0.5,
        initial_state=loaded.final_state,
    )
    np.testing.assert_allclose(second.displacement, whole.displacement[500:], rtol=0, atol=1e-15)
    # the loops need only what the file keeps; the accelerations need the model
    period = 2 * np.pi / omega
    run = fd.simulate(*model, fd.Harmonic(1.0, omega), dt=period / 100, duration=20 * period)
    read = fd.SimulationResult.load(run.save(tmp_path / "loop.npz"))
    # saved again from what was read: the same record (the model text and loop figures kept)
    again = fd.SimulationResult.load(read.save(tmp_path / "again.npz"))
    assert again.parameters["model"] == read.parameters["model"]
    assert hysteresis_loop(again).energy == hysteresis_loop(run).energy
    loop, expected = hysteresis_loop(read), hysteresis_loop(run)
    np.testing.assert_array_equal(loop.force, expected.force)
    assert (loop.energy, loop.tangential_stiffness) == (expected.energy, 2e4)
    assert loop.equivalent_damping_ratio(1e4) == expected.equivalent_damping_ratio(1e4)
    with pytest.raises(ParameterError, match="keeps the model only as text"):
        absolute_acceleration(read)


def test_loading_a_run_refuses_what_is_not_a_whole_record(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        fd.SimulationResult.load(tmp_path / "none.npz")
    np.savez(tmp_path / "arrays.npz", time=np.arange(3.0))
    with pytest.raises(ParameterError, match="not a whole simulation record .* numpy.load"):
        fd.SimulationResult.load(tmp_path / "arrays.npz")
    (tmp_path / "text.npz").write_text("time,x\n")
    with pytest.raises(ParameterError, match="not an .npz record"):
        fd.SimulationResult.load(tmp_path / "text.npz")


@pytest.mark.parametrize("name", ["run", "sweep.csv", "sweep.uff"])
def test_saving_into_a_missing_folder_names_the_folder(tmp_path, name):
    # the error is about the folder the user named, not the temporary file an atomic
    # write goes through (it said "No such file or directory: '.../sweep.csv.partial'")
    missing = tmp_path / "not_there"
    if name == "run":
        record = _simulate()
    else:
        record = fd.frequency_sweep(
            fd.Oscillator(1.0, 100.0, 0.1),
            None,
            [],
            [9.0, 10.0],
            force_amplitude=1.0,
            progress=False,
            jobs=1,
        )
    with pytest.raises(FileNotFoundError, match="not_there does not exist"):
        record.save(missing / name)
    assert not missing.exists()


def test_a_sampled_excitation_the_step_grid_cannot_follow_is_run_with_a_warning():
    # a 50 Hz force sampled at 1 kHz is zero at every step of dt = 10 ms: the run saw no
    # force at all and said nothing until session 21
    time = np.arange(0.0, 1.0, 1e-3)
    force = fd.ForceSeries(time, np.sin(2 * np.pi * 50 * time))
    ground = fd.GroundAcceleration(time, np.sin(2 * np.pi * 50 * time))
    for excitation in (force, ground):
        with pytest.warns(FricdampWarning, match="departs from it by up to 100% of its peak"):
            silent = fd.simulate(
                PLANT, CONTACT, fd.laws.Passive(0.0), excitation, dt=1e-2, duration=0.9
            )
        assert np.abs(silent.input_work).max() < 1e-20  # what the warning is about
        # on the series' own grid, or a step dividing its interval: no warning
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for dt in (1e-3, 5e-4):
                run = fd.simulate(
                    PLANT, CONTACT, fd.laws.Passive(0.0), excitation, dt=dt, duration=0.9
                )
                assert np.abs(run.input_work).max() > 1e-6
    # a coarser step over a slow series follows it within 1 %: no warning
    slow = fd.ForceSeries(time, np.sin(2 * np.pi * time))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fd.simulate(PLANT, CONTACT, fd.laws.Passive(0.0), slow, dt=3e-2, duration=0.9)


def test_a_law_given_as_a_name_or_a_class_says_what_to_pass():
    with pytest.raises(
        ParameterError, match=r"pass fd.laws.REGISTRY\['case-a'\]\(...\) or fd.laws.PeakOptimal"
    ):
        fd.simulate(PLANT, fd.Jenkins(0.3, 50.0), "case-a", None, dt=0.01, duration=0.1)
    with pytest.raises(ParameterError, match=r"pass an instance, PeakOptimal\(...\)"):
        fd.simulate(PLANT, fd.Jenkins(0.3, 50.0), fd.laws.PeakOptimal, None, dt=0.01, duration=0.1)
    with pytest.raises(ParameterError, match=r"pass an instance, Jenkins\(...\)"):
        fd.simulate(PLANT, fd.Jenkins, LAW, None, dt=0.01, duration=0.1)
