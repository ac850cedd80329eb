"""Frequency sweeps: linear limit, both directions, failures recorded, parallel == serial."""

import sys

import numpy as np
import pytest
from conftest import linear_receptance

import fricdamp as fd
from fricdamp.errors import ParameterError

SWEEP = sys.modules["fricdamp.analysis.sweep"]

MASS, STIFFNESS = 1.0, 2.5e4
DAMPING = 2 * 0.01 * np.sqrt(STIFFNESS * MASS)
WN = np.sqrt(STIFFNESS / MASS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
OMEGAS = np.linspace(0.6, 1.6, 9) * WN


def test_open_contact_sweep_is_the_linear_receptance():
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(0.0),
        OMEGAS,
        force_amplitude=2.0,
        jobs=1,
        progress=False,
    )
    assert sweep.converged.all() and all(e == "" for e in sweep.errors)
    expected = linear_receptance(MASS, STIFFNESS, DAMPING, OMEGAS)
    np.testing.assert_allclose(sweep.receptance, expected, rtol=1e-9)
    np.testing.assert_allclose(sweep.phase, np.angle(expected), atol=1e-9)
    assert np.all(sweep.friction_force_max == 0.0)
    # the largest of 100 samples a period of omega^2 F0 |H| cos(...)
    acceleration = OMEGAS**2 * 2.0 * np.abs(expected)
    assert np.all(sweep.acceleration_max <= acceleration * (1 + 1e-8))
    assert np.all(sweep.acceleration_max >= acceleration * np.cos(np.pi / 100))


def test_both_directions_and_parallel_blocks_agree_for_an_isolated_branch():
    args = (PLANT, fd.Jenkins(0.2, 2 * STIFFNESS), fd.laws.Passive(2.0), OMEGAS)
    serial = fd.frequency_sweep(
        *args, force_amplitude=1.0, jobs=1, progress=False, direction="both"
    )
    parallel = fd.frequency_sweep(*args, force_amplitude=1.0, jobs=2, progress=False)
    assert serial.down is not None and serial.down.direction == "down"
    np.testing.assert_allclose(serial.amplitude, serial.down.amplitude, rtol=1e-7)
    np.testing.assert_allclose(parallel.amplitude, serial.amplitude, rtol=1e-7)
    assert np.all(serial.energy_per_cycle > 0.0)


class _Recorder:
    """A progress bar that keeps its updates."""

    def __init__(self, *args, **kwargs):
        self.updates = []
        self.closed = False

    def update(self, n):
        self.updates.append(n)

    def close(self):
        self.closed = True


@pytest.mark.parametrize("jobs", [1, 2])
def test_the_progress_bar_moves_at_every_frequency(monkeypatch, jobs):
    # until session 21 it moved once per block: with jobs = 1 a sweep sat at 0 % until it
    # ended; with jobs = 2 it jumped by half
    bars = []
    monkeypatch.setattr(SWEEP, "_progress", lambda *a, **k: bars.append(_Recorder()) or bars[-1])
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(2.0),
        OMEGAS,
        force_amplitude=1.0,
        jobs=jobs,
        direction="both",
    )
    (bar,) = bars
    assert bar.updates == [1] * (2 * OMEGAS.size) and bar.closed
    assert sweep.converged.all() and sweep.down.converged.all()


class _BreaksAbove(fd.laws.Law):
    """Returns a negative force when driven fast: a law bug the sweep must survive."""

    def step(self, observation, state):
        return (-1.0 if abs(observation.deformation_rate) > 0.01 else 1.0), state


def test_a_failure_at_one_frequency_is_recorded_not_fatal():
    omegas = np.array([0.2, 1.0]) * WN
    sweep = fd.frequency_sweep(
        PLANT, fd.Coulomb(0.2), _BreaksAbove(), omegas, force_amplitude=1.0, jobs=1, progress=False
    )
    assert not sweep.converged[1] and "negative or non-finite" in sweep.errors[1]
    assert np.isnan(sweep.amplitude[1])
    assert sweep.solver[1] == "failed" and sweep.monodromy[1] == "none"


def test_sweep_rejects_bad_arguments():
    with pytest.raises(ParameterError, match="direction"):
        fd.frequency_sweep(PLANT, None, [], OMEGAS, force_amplitude=1.0, direction="sideways")
    with pytest.raises(ParameterError, match="omegas"):
        fd.frequency_sweep(PLANT, None, [], [1.0, 1.0], force_amplitude=1.0)
    with pytest.raises(ParameterError, match="unknown options"):
        fd.frequency_sweep(PLANT, None, [], OMEGAS, force_amplitude=1.0, steps=10)
    with pytest.raises(ParameterError, match="did you mean 'steps_per_period'"):
        fd.frequency_sweep(PLANT, None, [], OMEGAS, force_amplitude=1.0, steps_per_perod=10)
    with pytest.raises(ParameterError, match="1-D"):
        fd.frequency_sweep(PLANT, None, [], np.ones((2, 2)), force_amplitude=1.0)


@pytest.mark.parametrize(
    "name, value",
    [
        ("steps_per_period", 3),
        ("tolerance", -1e-9),
        ("max_periods", -1),
        ("solver", "newton"),
        ("fresh_monodromy", "yes"),
    ],
)
def test_sweep_refuses_a_bad_option_value_before_its_first_point(name, value, monkeypatch):
    # a value steady_state would refuse at every point is refused once, up front (it was
    # recorded as the same failure at every frequency of the sweep)
    calls = []
    monkeypatch.setattr(SWEEP, "steady_state", lambda *a, **k: calls.append(1))
    with pytest.raises(ParameterError, match=name):
        fd.frequency_sweep(
            PLANT, None, [], OMEGAS, force_amplitude=1.0, jobs=1, progress=False, **{name: value}
        )
    assert not calls


def test_sweep_plot_returns_a_figure():
    import matplotlib

    matplotlib.use("Agg")
    sweep = fd.frequency_sweep(
        PLANT, None, [], OMEGAS[:3], force_amplitude=1.0, jobs=1, progress=False, direction="both"
    )
    figure = sweep.plot()
    assert len(figure.axes) == 2
    assert len(figure.axes[0].lines) >= 2


def test_up_and_down_sweeps_are_both_reported_and_differ_only_by_a_stuck_offset():
    # light damping and a Jenkins damper at N = 8 N: below about 1.32 omega_n the damper
    # is stuck, and a stuck orbit is one of a family (the slider may sit anywhere within
    # its limit: the mean displacement is set by the history). The up sweep, from rest,
    # and the down sweep, from slipping orbits, end on different members: max |x| differs
    # by up to 50 %, the receptance (first harmonic) not at all. Until session 15 this test
    # read the difference as two coexisting branches and a jump; the continued response
    # curve (test_response_curve.py) is single-valued here, with no fold.
    plant = fd.Oscillator(MASS, STIFFNESS, 2 * 0.002 * np.sqrt(STIFFNESS * MASS))
    omegas = np.linspace(1.2, 1.4, 9) * WN
    sweep = fd.frequency_sweep(
        plant,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(8.0),
        omegas,
        force_amplitude=1.0,
        direction="both",
        jobs=1,
        progress=False,
    )
    assert sweep.direction == "up" and sweep.down.direction == "down"
    assert sweep.converged.all() and sweep.down.converged.all()
    difference = np.abs(sweep.amplitude - sweep.down.amplitude) / sweep.amplitude
    assert difference.max() > 0.05
    assert (sweep.stick_fraction[difference > 1e-6] > 1 - 1e-9).all()  # only stuck orbits
    np.testing.assert_allclose(sweep.down.receptance, sweep.receptance, rtol=1e-6)
    assert difference[-1] < 1e-6  # slipping orbits: one orbit


def test_coexisting_responses_are_the_bands_where_up_and_down_differ():
    from dataclasses import replace

    omegas = np.linspace(0.6, 1.6, 8) * WN
    sweep = fd.frequency_sweep(
        PLANT, None, [], omegas, force_amplitude=1.0, jobs=1, progress=False, direction="both"
    )
    with pytest.raises(ParameterError, match="direction='both'"):
        replace(sweep, down=None).coexisting_responses()
    down = replace(
        sweep.down,
        receptance=np.ones(8, complex),
        converged=np.array([1, 1, 1, 1, 0, 1, 1, 1], bool),
    )
    both = replace(
        sweep,
        receptance=np.array([1, 1.5, 1.2, 1, 1.3, 1.005, 2, 2], complex),
        converged=np.array([1, 0, 1, 1, 0, 1, 1, 0], bool),
        down=down,
    )
    # points 1-2 differ (up irregular at 1, both periodic at 2); 4 differs but neither is
    # periodic there (two irregular windows: not two responses); 5 differs by 0.5 % only;
    # 6-7 differ (both periodic, then down only)
    assert both.coexisting_responses() == [
        {
            "from_omega": omegas[1],
            "to_omega": omegas[2],
            "points": 2,
            "periodic_orbit_in": ["both", "down"],
            "largest_difference": pytest.approx(0.5),
        },
        {
            "from_omega": omegas[6],
            "to_omega": omegas[7],
            "points": 2,
            "periodic_orbit_in": ["both", "down"],
            "largest_difference": pytest.approx(1.0),
        },
    ]
    assert len(both.coexisting_responses(tolerance=0.001)) == 2  # 5 joins: 1-2, 5-7
    assert both.coexisting_responses(tolerance=0.001)[1]["from_omega"] == omegas[5]
    assert sweep.coexisting_responses() == []  # the linear oscillator: one response


def test_case_c_sweeps_up_and_down_jump_between_coexisting_responses():
    # the Coelho study's case C (gain 4 kt / (2 mu), eta 1 mm/s, F0 = 1 N, 800 samples a
    # period) below resonance: a stable one-period orbit coexists with an irregular
    # response (no periodic orbit; max |x| 2-5 times the orbit's, a wandering mean). The
    # up sweep, from rest, is on the irregular response and jumps to the orbit between
    # 0.73 and 0.74 omega_n; the down sweep stays on the orbit down to 0.62 at least
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    law = laws(rig)["case C"]
    omegas = np.linspace(0.62, 0.80, 19) * rig.natural_frequency
    sweep = fd.frequency_sweep(
        rig.plant,
        rig.contact,
        law,
        omegas,
        force_amplitude=1.0,
        direction="both",
        jobs=1,
        progress=False,
        steps_per_period=800,
    )
    down = sweep.down
    assert down.converged.all() and (down.order == 1).all()
    assert (down.floquet_multiplier[np.isfinite(down.floquet_multiplier)] < 1).all()
    below, above = omegas < 0.735 * rig.natural_frequency, omegas > 0.735 * rig.natural_frequency
    # below the jump the up sweep is not on the orbit: larger peaks and first harmonics
    assert (sweep.amplitude[below] > 2 * down.amplitude[below]).all()
    assert (np.abs(sweep.receptance[below]) > 1.03 * np.abs(down.receptance[below])).all()
    assert sweep.converged[below].sum() <= 2  # irregular, bar an occasional long orbit
    # above it both sweeps are on the one orbit
    assert sweep.converged[above].all()
    np.testing.assert_allclose(sweep.receptance[above], down.receptance[above], rtol=1e-8)
    (band,) = sweep.coexisting_responses()
    assert band["from_omega"] == omegas[0] and band["to_omega"] == omegas[below][-1]
    assert "down" in band["periodic_orbit_in"]  # the orbit; up: irregular (bar one)
    import matplotlib

    matplotlib.use("Agg")
    figure = sweep.plot()  # the band shaded
    (shade,) = figure.axes[0].patches
    assert shade.get_label() == "up and down differ"

    # both responses are there without the sweeps: at 0.65 omega_n the orbit (continued
    # down from 0.80) draws back perturbations of +-1 % and +-10 % when marched, and the
    # response from rest (either integrator, 400 periods) is far from it and not periodic
    omega = 0.65 * rig.natural_frequency

    def solve(frequency, start, **options):
        excitation = fd.Harmonic(1.0, frequency)
        return fd.steady_state(
            rig.plant, rig.contact, law, excitation, steps_per_period=800, start=start, **options
        )

    state = None
    for step in np.linspace(0.80, 0.65, 16) * rig.natural_frequency:
        orbit = solve(step, state, warmup_periods=0 if state else 3)
        state = orbit.state
    assert orbit.converged and orbit.order == 1
    x, v, slider, memory = state["state"]
    for scale in (1.01, 0.99, 1.1, 0.9):
        perturbed = {"state": (x * scale, v * scale, slider, memory)}
        back = solve(omega, perturbed, solver="marching", warmup_periods=0)
        assert back.converged
        np.testing.assert_allclose(back.receptance, orbit.receptance, rtol=1e-8)
    period = 2 * np.pi / omega
    for method in ("exact", "lu2006"):
        response = fd.simulate(
            rig.plant,
            rig.contact,
            law,
            fd.Harmonic(1.0, omega),
            dt=period / 800,
            duration=400 * period,
            method=method,
        )
        displacement = response.displacement.ravel()
        last, before = displacement[-801:], displacement[-1601:-800]
        assert np.abs(last).max() > 1.5 * orbit.amplitude[0]
        assert np.abs(last - before).max() > 0.5 * orbit.amplitude[0]


def test_a_point_without_periodic_attractor_says_why():
    # case B (on/off) at resonance: the switching and the peak memory keep the response
    # wandering (cycle-to-cycle changes of a few per cent for hundreds of periods), while
    # well above resonance it settles on a one-period orbit
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    sweep = fd.frequency_sweep(
        rig.plant,
        rig.contact,
        fd.laws.SmartSpring(),
        np.array([1.02, 1.6]) * rig.natural_frequency,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
    )
    assert sweep.converged[1] and sweep.errors[1] == ""
    assert not sweep.converged[0]
    # each point says what found it and where its multiplier comes from: the one-period
    # orbit was shot (a finite-difference or Broyden multiplier), the wandering one marched
    assert sweep.solver == ("marching", "shooting")
    assert sweep.monodromy[0] == "none" and np.isnan(sweep.floquet_multiplier[0])
    assert sweep.monodromy[1] in ("finite-difference", "broyden")
    assert np.isfinite(sweep.floquet_multiplier[1])
    assert "no periodic orbit" in sweep.errors[0]
    # the change is a real wandering of the orbit, not an artefact of a vanishing scale
    assert 1e-3 < float(sweep.errors[0].split("change ")[1].split(" ")[0]) < 1.0
    assert np.isfinite(sweep.amplitude[0])  # the last orbit is still reported


def test_sweep_reports_floquet_multipliers_and_classifies_stability_like_fresh_ones():
    # a passive Jenkins contact (smooth period map): where the sweep trusts a Broyden
    # estimate (below 0.8) the finite-difference monodromy agrees that the orbit is stable;
    # the estimate's value is only an estimate (here up to 20 % below), and every orbit is
    # the same as with fresh monodromies
    plant = fd.Oscillator(1.0, 2.5e4, 3.16)
    omegas = np.linspace(0.7, 1.3, 12) * np.sqrt(2.5e4)
    runs = {
        fresh: fd.frequency_sweep(
            plant,
            fd.Jenkins(0.2, 5e4),
            fd.laws.Passive(0.5),
            omegas,
            force_amplitude=1.0,
            jobs=1,
            progress=False,
            fresh_monodromy=fresh,
        )
        for fresh in (False, True)
    }
    estimate, exact = runs[False].floquet_multiplier, runs[True].floquet_multiplier
    assert runs[False].converged.all() and runs[True].converged.all()
    assert np.all((exact > 0.3) & (exact < 1.0))
    trusted = estimate < 0.8
    assert trusted.any() and (~trusted).any()  # both kinds of point occur in this sweep
    assert np.all(exact[trusted] < 1.0)
    # (fresh ones are the larger of the forward and backward differences: on this smooth
    # map 2e-6 apart, the differences' own truncation)
    np.testing.assert_allclose(estimate[~trusted], exact[~trusted], rtol=1e-5)
    np.testing.assert_allclose(estimate, exact, rtol=0.25)
    np.testing.assert_allclose(runs[False].receptance, runs[True].receptance, rtol=1e-8)
    assert runs[False].periods_integrated.sum() < runs[True].periods_integrated.sum()
    # and the sweep says which multipliers are estimates
    assert set(runs[True].monodromy) == {"finite-difference"}
    assert "broyden" in runs[False].monodromy


def test_a_monodromy_taken_at_the_predicted_orbit_serves_where_the_map_is_linear():
    # an open contact (N = 0): the period map is affine, its largest multiplier (the slider's
    # neutral one left out) exp(-c T / 2 m) in closed form, above 0.8, so every point needs a
    # finite-difference monodromy. Taken at the predicted orbit, it also gives Newton its
    # exact step, and the map is linear on the way, so it is the orbit's: the initial map,
    # three differentiated periods, one or two Newton steps and the orbit run, no second
    # monodromy (three periods more)
    omegas = np.linspace(0.9, 1.1, 12) * WN
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(0.0),
        omegas,
        force_amplitude=1.0,
        jobs=1,
        progress=False,
    )
    period = 2 * np.pi / omegas
    expected = np.exp(-DAMPING * period / (2 * MASS))
    assert np.all(expected > 0.8)
    np.testing.assert_allclose(sweep.floquet_multiplier, expected, rtol=1e-7)
    assert np.all(sweep.periods_integrated[1:] <= 7)


def test_save_writes_every_point_back_exactly(tmp_path):
    import csv

    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(2.0),
        OMEGAS[:4],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        direction="both",
    )
    up, down = sweep.save(tmp_path / "curve")  # .csv added
    assert up.name == "curve.csv" and down.name == "curve_down.csv"
    for path, branch in ((up, sweep), (down, sweep.down)):
        rows = list(csv.DictReader(path.read_text().splitlines()))
        assert len(rows) == 4
        np.testing.assert_array_equal([float(r["omega [rad/s]"]) for r in rows], branch.omega)
        received = [
            complex(float(r["receptance_real [m/N]"]), float(r["receptance_imag [m/N]"]))
            for r in rows
        ]
        np.testing.assert_array_equal(received, branch.receptance)
        assert [r["converged"] for r in rows] == ["True"] * 4
        assert {r["solver"] for r in rows} <= {"shooting", "marching"}


def _assert_same_sweep(loaded, sweep):
    """Every field of a sweep read back equals the original's (NaN where it was NaN)."""
    import dataclasses

    for field in dataclasses.fields(sweep):
        if field.name in ("parameters", "down"):
            continue
        original, read = getattr(sweep, field.name), getattr(loaded, field.name)
        if isinstance(original, np.ndarray):
            assert read.dtype == original.dtype, field.name
            np.testing.assert_array_equal(read, original, err_msg=field.name)
        elif isinstance(original, float) and np.isnan(original):
            assert np.isnan(read), field.name
        else:
            assert read == original, field.name
    for key in ("dof", "excitation_dof"):
        assert loaded.parameters[key] == sweep.parameters[key]


def test_a_saved_sweep_loads_back_field_for_field(tmp_path):
    # a "both" force sweep with a failed point (NaN values, the error message)
    omegas = np.array([0.2, 0.5, 1.0]) * WN
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Coulomb(0.2),
        _BreaksAbove(),
        omegas,
        force_amplitude=1.5,
        jobs=1,
        progress=False,
        direction="both",
    )
    assert sweep.solver[2] == "failed" and "negative" in sweep.errors[2]
    up_path, down_path = sweep.save(tmp_path / "sweep.csv")
    loaded = fd.FrequencySweep.load(up_path)
    _assert_same_sweep(loaded, sweep)
    assert loaded.down is not None
    _assert_same_sweep(loaded.down, sweep.down)
    assert loaded.parameters["source"] == str(up_path)
    # what the sweep's methods read works on the loaded one; saved again, the same tables
    assert loaded.coexisting_responses() == sweep.coexisting_responses()
    again = loaded.save(tmp_path / "again.csv")
    assert [p.read_text() for p in again] == [up_path.read_text(), down_path.read_text()]
    # the down table alone is a down sweep
    assert fd.FrequencySweep.load(tmp_path / "sweep").down is not None  # .csv added, as save does
    alone = fd.FrequencySweep.load(down_path)
    assert alone.direction == "down" and alone.down is None
    # a base-motion sweep on a two-dof chain, the second dof reported, marching cut short
    # (points that did not converge, with their windows)
    chain = fd.Chain(
        [1.0, 0.5],
        coupling_stiffness=[STIFFNESS],
        coupling_damping=[DAMPING],
        ground_stiffness=[STIFFNESS, 0.0],
        ground_damping=[DAMPING, 0.0],
    )
    base = fd.frequency_sweep(
        chain,
        fd.Jenkins(0.2, STIFFNESS),
        fd.laws.Passive(0.5),
        OMEGAS[:3],
        base_amplitude=1e-3,
        dof=1,
        jobs=1,
        progress=False,
        solver="marching",
        max_periods=4,
        stagnation_periods=2,
        window_periods=2,
    )
    assert not base.converged.any()
    (path,) = base.save(tmp_path / "base")
    loaded = fd.FrequencySweep.load(path)
    _assert_same_sweep(loaded, base)
    assert loaded.excitation == "base" and loaded.frequency_response_name == "transmissibility"


def test_loading_a_sweep_refuses_what_is_not_one(tmp_path):
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(2.0),
        OMEGAS[:3],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
    )
    (path,) = sweep.save(tmp_path / "sweep.csv")
    with pytest.raises(ParameterError, match="no such file"):
        fd.FrequencySweep.load(tmp_path / "none.csv")
    with pytest.raises(ParameterError, match="read_measurements"):
        fd.FrequencySweep.load(tmp_path / "sweep.uff")
    measured = tmp_path / "measured.csv"
    measured.write_text("frequency [Hz],receptance_real [m/N],receptance_imag [m/N]\n1,0,0\n")
    with pytest.raises(ParameterError, match="not a sweep table.*missing: \\['omega"):
        fd.FrequencySweep.load(measured)
    text = path.read_text()
    edited = tmp_path / "edited.csv"
    edited.write_text(text.replace(",True,", ",yes,", 1))
    with pytest.raises(
        ParameterError, match="line 2, column 'converged': 'yes' is not a True/False"
    ):
        fd.FrequencySweep.load(edited)
    edited.write_text(text.replace(",True,", ",True,extra,", 1))
    with pytest.raises(ParameterError, match="line 2 has 27 values, the header 26"):
        fd.FrequencySweep.load(edited)
    lines = text.splitlines()
    edited.write_text("\n".join([lines[0], lines[2], lines[1], lines[3]]) + "\n")
    with pytest.raises(ParameterError, match="omega must increase"):
        fd.FrequencySweep.load(edited)
    # a table beside it named as its down sweep, of other frequencies
    other = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(2.0),
        OMEGAS[3:6],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        direction="down",
    )
    other.save(tmp_path / "sweep_down.csv")
    with pytest.raises(ParameterError, match="not its down sweep"):
        fd.FrequencySweep.load(path)


def test_a_sweep_saved_as_a_universal_file_is_read_back_by_pyuff_and_read_measurements(
    tmp_path,
):
    import dataclasses

    pyuff = pytest.importorskip("pyuff")
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(2.0),
        OMEGAS[:5],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        direction="both",
    )
    assert sweep.converged.all()
    # a point that did not converge is left out of the file (its row says so)
    unconverged = sweep.converged.copy()
    unconverged[2] = False
    sweep = dataclasses.replace(sweep, converged=unconverged)
    (path,) = sweep.save(tmp_path / "sweep.uff")
    records = pyuff.UFF(str(path)).read_sets()
    assert len(records) == 2  # up, then down
    up = records[0]
    assert (int(up["type"]), int(up["func_type"])) == (58, 4)  # an FRF
    assert (int(up["ordinate_spec_data_type"]), int(up["orddenom_spec_data_type"])) == (8, 13)
    kept = np.arange(5) != 2
    # the format keeps abscissae to 6 significant digits (E13.5), ordinates to 13 (E20.12)
    np.testing.assert_allclose(up["x"], OMEGAS[:5][kept] / (2 * np.pi), rtol=5e-6)
    np.testing.assert_allclose(up["data"], sweep.receptance[kept], rtol=1e-10)
    assert "1 of 5 points not converged" in up["id3"]
    np.testing.assert_allclose(records[1]["data"], sweep.down.receptance, rtol=1e-10)
    # and our reader, as a measured FRF (in Hz)
    data = fd.read_measurements(path)
    np.testing.assert_allclose(data["frequency"], OMEGAS[:5][kept] / (2 * np.pi), rtol=5e-6)
    np.testing.assert_allclose(data["receptance"], sweep.receptance[kept], rtol=1e-10)
    assert data.metadata["records_in_file"] == 2


def test_a_transmissibility_sweep_saved_as_a_universal_file_is_function_type_9(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    sweep = fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, 2 * STIFFNESS),
        fd.laws.Passive(0.0),
        OMEGAS[:4],
        base_amplitude=1e-3,
        jobs=1,
        progress=False,
    )
    (path,) = sweep.save(tmp_path / "sweep.unv")
    (record,) = [pyuff.UFF(str(path)).read_sets()]
    assert int(record["func_type"]) == 9 and int(record["orddenom_spec_data_type"]) == 8
    data = fd.read_measurements(path)
    np.testing.assert_allclose(data["transmissibility"], sweep.transmissibility, rtol=1e-10)
    # the free damper: the closed form 1 + omega^2 H(omega) of the base-driven oscillator
    expected = 1 + OMEGAS[:4] ** 2 * linear_receptance(MASS, STIFFNESS, DAMPING, OMEGAS[:4])
    np.testing.assert_allclose(data["transmissibility"], expected, rtol=1e-8)


@pytest.mark.parametrize("after", ["rest", "continue"])
def test_after_an_irregular_point_the_sweep_starts_from_rest_or_where_it_ended(after, tmp_path):
    # marching allowed 2 periods: no point converges, each describes a 3-period window;
    # "continue" starts the next frequency where that window ended (a stepped-sine test
    # carries its state on), "rest" from rest with the usual warm-up
    contact, law = fd.Jenkins(0.2, 2 * STIFFNESS), fd.laws.Passive(2.0)
    options = {"solver": "marching", "max_periods": 2, "window_periods": 3}
    result = fd.frequency_sweep(
        PLANT,
        contact,
        law,
        OMEGAS[:3],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        after_irregular=after,
        checkpoint=tmp_path / "points",
        **options,
    )
    assert not result.converged.any() and result.parameters["after_irregular"] == after
    first = fd.steady_state(PLANT, contact, law, fd.Harmonic(1.0, OMEGAS[0]), **options)
    start = (
        {"state": first.state["end"], "omega": OMEGAS[0], "order": 1}
        if after == "continue"
        else None
    )
    second = fd.steady_state(
        PLANT,
        contact,
        law,
        fd.Harmonic(1.0, OMEGAS[1]),
        start=start,
        warmup_periods=0 if start else 3,
        **options,
    )
    assert result.amplitude[1] == second.amplitude[0]
    assert result.receptance[1] == second.receptance[0]
    # the window's end is where its record ends
    np.testing.assert_array_equal(first.state["end"][0], first.orbit.final_state["y"][:1])
    # resumed from the checkpoint: the same (the window ends were stored with the points)
    again = fd.frequency_sweep(
        PLANT,
        contact,
        law,
        OMEGAS[:3],
        force_amplitude=1.0,
        jobs=1,
        progress=False,
        after_irregular=after,
        checkpoint=tmp_path / "points",
        **options,
    )
    np.testing.assert_array_equal(again.amplitude, result.amplitude)


def test_the_two_paths_differ_where_the_response_is_irregular():
    contact, law = fd.Jenkins(0.2, 2 * STIFFNESS), fd.laws.Passive(2.0)
    options = {"solver": "marching", "max_periods": 2, "window_periods": 3}
    runs = {
        after: fd.frequency_sweep(
            PLANT,
            contact,
            law,
            OMEGAS[:3],
            force_amplitude=1.0,
            jobs=1,
            progress=False,
            after_irregular=after,
            **options,
        )
        for after in ("rest", "continue")
    }
    assert runs["rest"].amplitude[0] == runs["continue"].amplitude[0]
    assert runs["rest"].amplitude[1] != runs["continue"].amplitude[1]
    with pytest.raises(ParameterError, match="after_irregular"):
        fd.frequency_sweep(
            PLANT, contact, law, OMEGAS[:2], force_amplitude=1.0, after_irregular="stay"
        )


def test_case_a_swept_up_follows_its_stable_branch_below_resonance():
    # the Coelho study's case A sweep (120 frequencies over 0.5-2 omega_n at 800 samples a
    # period, here its first 21): over 0.66-0.75 omega_n a branch of one-period orbits
    # (multiplier 0.61) coexists with larger responses. While Newton's trust region was
    # reset to 4 scales after a clipped step it had to halve, the sweep alternated between
    # them (|H| 2.76, 2.29, 3.57, 2.94, 2.72, 2.85, 2.86, 2.46 e-5 m/N, the study's files of
    # session 23); the region now shrinks to the step that succeeded, and every point
    # stays on the branch
    from fricdamp.studies.coelho2014 import Rig, laws

    rig = Rig()
    omegas = np.linspace(0.5, 2.0, 120)[:21] * rig.natural_frequency
    sweep = fd.frequency_sweep(
        rig.plant,
        rig.contact,
        laws(rig)["case A"],
        omegas,
        force_amplitude=rig.force_amplitude,
        jobs=1,
        progress=False,
        steps_per_period=800,
    )
    branch = slice(13, 21)
    assert np.all(sweep.converged[branch]) and np.all(sweep.floquet_multiplier[branch] < 0.7)
    receptance = np.abs(sweep.receptance[branch])
    steps = np.diff(receptance)  # a smooth rise: each step within 10 % of the one before
    assert np.all(steps > 0) and np.all(np.abs(np.diff(steps)) < 0.1 * steps[:-1])
