"""Time-history studies: figures against scipy's linear simulation, each run equal to its
combination alone, parallel equal to serial, tables, figures and refusals."""

import numpy as np
import pytest
from scipy import signal

import fricdamp as fd
from fricdamp.errors import ParameterError

MASS, STIFFNESS, TANGENTIAL = 1000.0, 1.579e5, 3.158e5  # kg, N/m, N/m
DAMPING = 2 * 0.02 * np.sqrt(MASS * STIFFNESS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
CONTACT = fd.Jenkins(0.3, TANGENTIAL)
DT, DURATION = 0.005, 6.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def record(seed):
    time = np.linspace(0.0, 5.0, 501)
    noise = np.random.default_rng(seed).normal(0.0, 2.0, time.size)
    return fd.GroundAcceleration(time, noise * np.sin(np.pi * time / 5.0))


SUITE = {"first": record(1), "second": record(2)}


def linear_response(stiffness, ground):
    """scipy's m r'' + c r' + k r = -m a(t) on the study's step grid (piecewise-linear input,
    exact), the record zero after its end: r and the absolute acceleration -(k r + c r')/m."""
    time = np.arange(0.0, DURATION + DT / 2, DT)
    acceleration = np.interp(time, ground.time, ground.acceleration, right=0.0)
    a = [[0, 1], [-stiffness / MASS, -DAMPING / MASS]]
    output = [[1, 0], [-stiffness / MASS, -DAMPING / MASS]]
    _, y, _ = signal.lsim(signal.lti(a, [[0], [-1]], output, [[0], [0]]), acceleration, time)
    return y[:, 0], y[:, 1]


def study(law, grid=None, **options):
    options = {"dt": DT, "duration": DURATION, "jobs": 1, "progress": False, **options}
    return fd.time_history_study(PLANT, CONTACT, law, SUITE, grid=grid, **options)


def test_free_and_stuck_dampers_give_scipys_linear_peaks():
    result = study(fd.laws.Passive(0.0), {"law.normal_force": [0.0, 1e9]})
    assert result.records == ("first", "second") and result.values.shape == (2, 1)
    for j, ground in enumerate(SUITE.values()):
        (free, free_a), (stuck, stuck_a) = (
            linear_response(STIFFNESS, ground),
            linear_response(STIFFNESS + TANGENTIAL, ground),
        )
        for i, (x, a) in enumerate(((free, free_a), (stuck, stuck_a))):
            assert result.peak_displacement[i, j] == pytest.approx(np.abs(x).max(), rel=1e-8)
            assert result.rms_displacement[i, j] == pytest.approx(np.sqrt(np.mean(x**2)), rel=1e-8)
            peak_a = result.peak_absolute_acceleration[i, j]
            assert peak_a == pytest.approx(np.abs(a).max(), rel=1e-7)
            # a grounded brace's stroke is the drift
            assert result.peak_stroke[i, j] == pytest.approx(np.abs(x).max(), rel=1e-8)
        reduction = 20 * np.log10(np.abs(free).max() / np.abs(stuck).max())
        assert result.peak_reduction[0, j] == pytest.approx(0.0, abs=1e-9)
        assert result.peak_reduction[1, j] == pytest.approx(reduction, rel=1e-7)
    assert np.all(result.friction_energy_share[0] == 0.0)
    assert np.all(result.errors == "")
    np.testing.assert_allclose(result.mean("peak_displacement"), result.peak_displacement.mean(1))


def test_each_run_is_its_combination_alone_and_parallel_is_serial():
    law = fd.laws.BoundaryLayer(gain=1e6, eta=0.05)
    grid = {"law.gain": [5e5, 2e6], "contact.friction_coefficient": [0.2, 0.4]}
    serial = study(law, grid)
    pooled = study(law, grid, jobs=2)
    for name in serial.metrics:
        np.testing.assert_array_equal(getattr(pooled, name), getattr(serial, name))
    # the last key varies fastest: combination 1 is gain 5e5 with mu 0.4
    alone = fd.simulate(
        PLANT,
        fd.Jenkins(0.4, TANGENTIAL),
        fd.laws.BoundaryLayer(gain=5e5, eta=0.05),
        SUITE["second"],
        dt=DT,
        duration=DURATION,
    )
    assert serial.peak_displacement[1, 1] == np.abs(alone.displacement).max()
    assert serial.peak_normal_force[1, 1] == alone.normal_force.max()
    assert serial.peak_stroke[1, 1] == np.abs(alone.deformation).max()
    share = alone.friction_dissipation[-1] / alone.input_work[-1]
    assert serial.friction_energy_share[1, 1] == pytest.approx(share, rel=1e-12)
    assert 0.5 < share <= 1.0
    assert np.all(serial.mean("peak_reduction") > 3.0)  # the brace helps, every combination


def test_tables_files_and_figures(tmp_path):
    result = study(fd.laws.PeakOptimal(), {"law.gain": [2.5e5, 5e5, 1e6]})
    header, rows = result.table()
    assert header[:2] == ["law.gain", "record"] and header[-1] == "error"
    assert "peak_reduction [dB]" in header and len(rows) == 3 * 2
    assert [row[1] for row in rows[:2]] == ["first", "second"]
    runs, means = result.save(tmp_path)
    assert len(runs.read_text().splitlines()) == 7
    lines = means.read_text().splitlines()
    assert lines[0].startswith("law.gain,mean peak_displacement [m]") and len(lines) == 4
    figure = result.plot("peak_displacement")
    assert "mean peak displacement over 2 records" in figure.axes[0].get_ylabel()
    with pytest.raises(ParameterError, match="metric must be one of"):
        result.plot("peak_receptance")


def test_one_excitation_and_no_grid():
    result = fd.time_history_study(
        PLANT,
        CONTACT,
        fd.laws.Passive(2e3),
        fd.Harmonic(1e3, 10.0),
        dt=DT,
        duration=2.0,
        progress=False,
    )
    assert result.records == ("excitation",) and result.peak_displacement.shape == (1, 1)
    assert result.names == () and result.peak_displacement[0, 0] > 0.0


def test_bad_studies_are_refused_before_anything_runs():
    law = fd.laws.Passive(0.0)
    with pytest.raises(ParameterError, match="no amplitude to vary"):
        study(law, {"force_amplitude": [1.0, 2.0]})
    with pytest.raises(ParameterError, match="save_every"):
        study(law, save_every=10)
    with pytest.raises(ParameterError, match="dof must be"):
        study(law, dof=1)
    with pytest.raises(ParameterError, match="suite is empty"):
        fd.time_history_study(PLANT, CONTACT, law, {}, dt=DT, duration=1.0, progress=False)
    bad = {"ok": record(1), "wrong dof": fd.ForceSeries([0.0, 1.0], [0.0, 1.0], dof=3)}
    with pytest.raises(ParameterError, match="dof"):
        fd.time_history_study(PLANT, CONTACT, law, bad, dt=DT, duration=1.0, progress=False)
    with pytest.raises(ParameterError, match="has no field"):
        study(law, {"law.gian": [1.0]})


def test_a_free_decay_study_gives_the_closed_form_decay_and_refuses_a_structure_at_rest():
    # no excitation, the damper free (N = 0) or stuck (N huge): the linear oscillator's
    # free decay from x0 about x = 0, x0 e^(-zeta w t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t)
    x0 = 0.01
    result = fd.time_history_study(
        PLANT,
        CONTACT,
        fd.laws.Passive(0.0),
        None,
        dt=DT,
        duration=2.0,
        grid={"law.normal_force": [0.0, 1e9]},
        x0=x0,
        slider_position=0.0,  # the stuck damper's spring relaxed at x = 0, not at x0
        jobs=1,
        progress=False,
    )
    time = np.arange(round(2.0 / DT) + 1) * DT
    for i, stiffness in enumerate((STIFFNESS, STIFFNESS + TANGENTIAL)):
        omega = np.sqrt(stiffness / MASS)
        zeta = DAMPING / (2 * np.sqrt(stiffness * MASS))
        damped = omega * np.sqrt(1 - zeta**2)
        envelope = x0 * np.exp(-zeta * omega * time)
        x = envelope * (np.cos(damped * time) + zeta / np.sqrt(1 - zeta**2) * np.sin(damped * time))
        v = (
            -x0
            * omega
            / np.sqrt(1 - zeta**2)
            * np.exp(-zeta * omega * time)
            * np.sin(damped * time)
        )
        assert result.peak_displacement[i, 0] == pytest.approx(x0, rel=1e-12)
        assert result.rms_displacement[i, 0] == pytest.approx(np.sqrt(np.mean(x * x)), rel=1e-7)
        assert result.peak_velocity[i, 0] == pytest.approx(np.abs(v).max(), rel=1e-7)
    with pytest.raises(ParameterError, match="nothing moves the structure"):
        fd.time_history_study(
            PLANT, CONTACT, fd.laws.Passive(0.0), None, dt=DT, duration=1.0, progress=False
        )


def test_a_brace_between_two_floors_reports_the_inter_storey_drift():
    frame = fd.Chain(
        [1000.0, 1000.0],
        coupling_stiffness=[1.5e5],
        coupling_damping=[300.0],
        ground_stiffness=[3e5, 0.0],
        ground_damping=[600.0, 0.0],
    )
    brace = fd.Jenkins(0.3, 2e5, dof=1, other_dof=0)  # between the floors
    result = fd.time_history_study(
        frame,
        brace,
        fd.laws.Passive(1e3),
        SUITE,
        dt=DT,
        duration=DURATION,
        dof=1,
        jobs=1,
        progress=False,
    )
    for j, ground in enumerate(SUITE.values()):
        run = fd.simulate(frame, brace, fd.laws.Passive(1e3), ground, dt=DT, duration=DURATION)
        drift = run.displacement[:, 1] - run.displacement[:, 0]
        assert result.peak_stroke[0, j] == pytest.approx(np.abs(drift).max(), rel=1e-12)
        assert result.peak_displacement[0, j] == np.abs(run.displacement[:, 1]).max()
