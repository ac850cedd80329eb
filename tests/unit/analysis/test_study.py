"""Parameter studies: grid combinations, metrics against closed forms and homogeneity,
parallel and resumed runs, tables and figures."""

import numpy as np
import pytest
from conftest import linear_receptance
from hypothesis import given, settings
from hypothesis import strategies as st

import fricdamp as fd
from fricdamp.analysis import grid_combinations
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1.0, 2.5e4
DAMPING = 2 * 0.01 * np.sqrt(STIFFNESS * MASS)
TANGENTIAL = 5e4
WN = np.sqrt(STIFFNESS / MASS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
CONTACT = fd.Jenkins(0.2, TANGENTIAL)


@pytest.fixture(autouse=True)
def _close_figures():
    """The figures these tests draw are closed after each (pyplot keeps them open)."""
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def study_of(law, omegas, grid, **options):
    """parameter_study of the oscillator and Jenkins contact above, serial and quiet."""
    options = {"force_amplitude": 1.0, "jobs": 1, "progress": False, **options}
    return fd.parameter_study(PLANT, CONTACT, law, omegas, grid=grid, **options)


def test_grid_combinations_in_grid_order_with_the_named_fields_replaced():
    names, combinations = grid_combinations(
        PLANT,
        CONTACT,
        fd.laws.BoundaryLayer(gain=1e5, eta=1e-3),
        {"law.gain": [1e5, 2e5], "contact.friction_coefficient": [0.1, 0.2, 0.3]},
        force_amplitude=1.0,
    )
    assert names == ["law.gain", "contact.friction_coefficient"]
    assert len(combinations) == 6
    # the last key varies fastest
    assert [c.values["contact.friction_coefficient"] for c in combinations[:3]] == [0.1, 0.2, 0.3]
    assert [c.law.gain for c in combinations] == [1e5] * 3 + [2e5] * 3
    assert [c.contact.friction_coefficient for c in combinations] == [0.1, 0.2, 0.3] * 2
    for c in combinations:  # nothing else changes
        assert c.law.eta == 1e-3 and c.contact.tangential_stiffness == TANGENTIAL
        assert c.plant is PLANT and c.force_amplitude == 1.0


def test_grid_keys_for_lists_plant_and_force():
    contacts = [fd.Jenkins(0.2, TANGENTIAL), fd.Jenkins(0.3, TANGENTIAL)]
    laws = [fd.laws.Passive(1.0), fd.laws.Passive(2.0)]
    _, combinations = grid_combinations(
        PLANT,
        contacts,
        laws,
        {
            "contact[1].friction_coefficient": [0.5],
            "law.normal_force": [7.0],
            "plant.damping": [3.0],
            "force_amplitude": [4.0],
        },
        force_amplitude=1.0,
    )
    (only,) = combinations
    assert [c.friction_coefficient for c in only.contact] == [0.2, 0.5]
    assert [law.normal_force for law in only.law] == [7.0, 7.0]  # law. sets every entry
    assert only.plant.damping == 3.0 and only.plant.stiffness == STIFFNESS
    assert only.force_amplitude == 4.0


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ({}, "non-empty dict"),
        ({"sweep.tolerance": [1e-8]}, "expected force_amplitude, base_amplitude or plant"),
        ({"law.gain": 3.0}, "non-empty list"),
        ({"law.gain": []}, "non-empty list"),
        ({"law.gian": [1.0]}, "has no field 'gian'; its fields are"),
        ({"contact[2].friction_coefficient": [0.1]}, "the model has one contact"),
        ({"law.eta": [1e-3, -1.0]}, r"combination \{'law.eta': -1.0\}: law.eta: eta must be > 0"),
        (
            {"law.gain": list(range(1, 101)), "law.eta": list(range(1, 1002))},
            "100 x 1001 = 100100 combinations, more than 100000",
        ),
    ],
)
def test_bad_grids_are_refused_naming_the_key(grid, message):
    with pytest.raises(ParameterError, match=message):
        grid_combinations(
            PLANT, CONTACT, fd.laws.BoundaryLayer(gain=1e5, eta=1e-3), grid, force_amplitude=1.0
        )


def test_free_and_stuck_dampers_against_their_closed_forms():
    # N = 0: the bare oscillator; N = 1e6 N: the Jenkins spring never slips (kt |x| stays far
    # below mu N), a linear oscillator of stiffness k + kt. Both receptances, their peaks and
    # the stuck spring's force are closed forms the sweeps did not produce.
    omegas = np.linspace(0.5, 2.0, 31) * WN
    study = study_of(
        fd.laws.Passive(0.0), omegas, {"law.normal_force": [0.0, 1e6]}, force_amplitude=2.0
    )
    free = linear_receptance(MASS, STIFFNESS, DAMPING, omegas)
    stuck = linear_receptance(MASS, STIFFNESS + TANGENTIAL, DAMPING, omegas)
    np.testing.assert_allclose(study.sweeps[0].receptance, free, rtol=1e-8)
    np.testing.assert_allclose(study.sweeps[1].receptance, stuck, rtol=1e-8)
    np.testing.assert_allclose(study.references[1].receptance, free, rtol=1e-8)
    assert study.references[0] is study.references[1]  # one free damper: only law keys vary
    np.testing.assert_allclose(study.peak_receptance, [np.abs(free).max(), np.abs(stuck).max()])
    assert study.peak_omega[1] == omegas[np.argmax(np.abs(stuck))]
    expected = 20 * np.log10(np.abs(free).max() / np.abs(stuck).max())
    np.testing.assert_allclose(study.peak_reduction, [0.0, expected], atol=1e-7)
    # amplitude and force: the largest of 100 samples a period (within 1 - cos(pi / 100))
    np.testing.assert_allclose(study.peak_amplitude, 2.0 * study.peak_receptance, rtol=5e-4)
    np.testing.assert_allclose(
        study.friction_force_max[1], TANGENTIAL * 2.0 * np.abs(stuck).max(), rtol=5e-4
    )
    np.testing.assert_allclose(study.normal_force_max, [0.0, 1e6])
    # a grounded damper's stroke is the displacement: F0 |H| at the peak
    np.testing.assert_allclose(study.stroke_max, 2.0 * study.peak_receptance, rtol=5e-4)
    assert np.all(study.energy_per_cycle_max < 1e-12)  # neither slips
    assert list(study.converged) == [31, 31]


def test_case_a_receptance_does_not_depend_on_the_force():
    # case A is homogeneous of degree one: 3 F0 gives 3 times the response, so the same
    # receptance; a force key gives each force its own free damper
    from fricdamp.studies.coelho2014 import Rig

    rig = Rig()
    omegas = np.linspace(0.9, 1.5, 6) * rig.natural_frequency
    study = fd.parameter_study(
        rig.plant,
        rig.contact,
        fd.laws.PeakOptimal(),
        omegas,
        force_amplitude=1.0,
        grid={"force_amplitude": [1.0, 3.0]},
        jobs=1,
        progress=False,
    )
    one, three = study.sweeps
    assert one.converged.all() and three.converged.all()
    np.testing.assert_allclose(three.receptance, one.receptance, rtol=1e-9)
    # max |x| to 1e-6: case A's orbits form a family along a mean offset, neutral (multiplier
    # 1), that the first harmonic does not see; continuation places each sweep's orbits on
    # it to within what the periodicity tolerance fixes (2e-7 of the amplitude here)
    np.testing.assert_allclose(three.amplitude, 3.0 * one.amplitude, rtol=1e-6)
    assert study.references[0] is not study.references[1]
    np.testing.assert_allclose(study.peak_reduction[1], study.peak_reduction[0], rtol=1e-9)
    assert study.peak_reduction[0] > 10.0  # case A lowers the free damper's peak


def test_parallel_and_resumed_studies_equal_the_serial_one(tmp_path):
    omegas = np.linspace(0.7, 1.5, 7) * WN
    law = fd.laws.Passive(1.0)
    grid = {"law.normal_force": [0.5, 2.0, 8.0]}
    serial = study_of(law, omegas, grid)
    parallel = study_of(law, omegas, grid, jobs=2, checkpoint=tmp_path)
    resumed = study_of(law, omegas, grid, jobs=2, checkpoint=tmp_path)
    for value, sweep in zip(grid["law.normal_force"], serial.sweeps, strict=True):
        alone = fd.frequency_sweep(
            PLANT,
            CONTACT,
            fd.laws.Passive(value),
            omegas,
            force_amplitude=1.0,
            jobs=1,
            progress=False,
        )
        np.testing.assert_array_equal(sweep.receptance, alone.receptance)
    for study in (parallel, resumed):
        for a, b in zip(serial.sweeps, study.sweeps, strict=True):
            np.testing.assert_array_equal(a.receptance, b.receptance)
        np.testing.assert_array_equal(serial.peak_reduction, study.peak_reduction)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "combination-0000",
        "combination-0001",
        "combination-0002",
        "reference-0000",
    ]
    # the message names the one entry that differs (the law), not the whole model
    with pytest.raises(ParameterError, match=r"different sweep \(model\[2\] differs: .Passive"):
        study_of(law, omegas, {"law.normal_force": [0.7, 2.0, 8.0]}, checkpoint=tmp_path)


def test_table_save_and_figures(tmp_path):
    omegas = np.linspace(0.8, 1.4, 4) * WN
    study = study_of(
        fd.laws.Passive(1.0),
        omegas,
        {"law.normal_force": [1.0, 2.0], "contact.friction_coefficient": [0.2, 0.4]},
        steps_per_period=50,
    )
    header, rows = study.table()
    paths = study.save(tmp_path / "study")
    assert [p.name for p in paths] == ["study.csv"] + [f"combination-{k:04d}.csv" for k in range(4)]
    assert paths[0].read_text().splitlines()[0] == ",".join(header)
    assert len(paths[0].read_text().splitlines()) == 5
    assert header[:3] == [
        "law.normal_force",
        "contact.friction_coefficient",
        "peak_receptance [m/N]",
    ]
    assert header[-1] == "converged [of 4]" and len(rows) == 4
    assert rows[1][:2] == [1.0, 0.4] and rows[1][-1] == 4
    # mu N is what the contact sees: (1 N, 0.4) and (2 N, 0.2) are the same damper (all
    # but the normal force alike)
    same = [
        i for i, name in enumerate(header) if not name.startswith(("law.", "contact.", "normal"))
    ]
    assert [rows[1][i] for i in same] == pytest.approx([rows[2][i] for i in same], rel=1e-9)
    figure = study.plot()  # two keys: a map with a colour bar
    assert figure.axes[0].get_xlabel() == "contact.friction_coefficient"
    assert figure.axes[1].get_ylabel() == "peak reduction (dB)"
    one_key = study_of(
        fd.laws.Passive(1.0), omegas, {"law.normal_force": [0.5, 1.0, 2.0]}, steps_per_period=50
    )
    (curve,) = one_key.plot("friction_force_max").axes[0].get_lines()
    np.testing.assert_array_equal(curve.get_xdata(), [0.5, 1.0, 2.0])
    np.testing.assert_array_equal(curve.get_ydata(), one_key.friction_force_max)
    # 4 sweeps and a free damper per friction coefficient (the keys outside law), one legend
    # entry for those
    receptances = study.plot_receptances().axes[0]
    assert len(receptances.get_lines()) == 6
    labels = [text.get_text() for text in receptances.get_legend().get_texts()]
    assert labels.count("free damper (N = 0)") == 1 and len(labels) == 5
    with pytest.raises(ParameterError, match="metric must be one of"):
        study.plot("sweeps")


@given(
    sizes=st.lists(st.integers(1, 4), min_size=1, max_size=4),
    keys=st.permutations(["law.gain", "law.eta", "contact.friction_coefficient", "plant.damping"]),
)
@settings(max_examples=60, deadline=None)
def test_every_combination_once_in_grid_order(sizes, keys):
    # the combinations are the cartesian product, the last key fastest, each model holding
    # exactly its combination's values
    import itertools

    keys = keys[: len(sizes)]
    grid = {
        key: [0.1 * (k + 1) * (i + 1) for i in range(n)]
        for k, (key, n) in enumerate(zip(keys, sizes, strict=True))
    }
    names, combinations = grid_combinations(
        PLANT, CONTACT, fd.laws.BoundaryLayer(gain=1e5, eta=1e-3), grid, force_amplitude=1.0
    )
    assert names == keys
    expected = list(itertools.product(*grid.values()))
    assert [tuple(c.values[k] for k in keys) for c in combinations] == expected
    for c in combinations:
        read = {
            "law.gain": c.law.gain,
            "law.eta": c.law.eta,
            "contact.friction_coefficient": c.contact.friction_coefficient,
            "plant.damping": c.plant.damping,
        }
        for key in keys:
            assert read[key] == c.values[key]
        for key in set(read) - set(keys):  # the others as in the base model
            base = {"law.gain": 1e5, "law.eta": 1e-3, "contact.friction_coefficient": 0.2}
            assert read[key] == base.get(key, DAMPING)


def test_three_keys_plot_a_curve_per_combination_of_the_others():
    omegas = np.linspace(0.8, 1.4, 3) * WN
    study = study_of(
        fd.laws.Passive(1.0),
        omegas,
        {
            "law.normal_force": [0.5, 1.0, 2.0],
            "contact.friction_coefficient": [0.2, 0.4],
            "force_amplitude": [1.0, 2.0],
        },
        steps_per_period=50,
    )
    axis = study.plot("peak_receptance").axes[0]
    curves = axis.get_lines()
    assert len(curves) == 4  # (mu, F0) pairs, each against N
    for curve in curves:
        np.testing.assert_array_equal(curve.get_xdata(), [0.5, 1.0, 2.0])
    labels = [t.get_text() for t in axis.get_legend().get_texts()]
    assert labels[1] == "contact.friction_coefficient = 0.2, force_amplitude = 2"
    assert len(study.references) == 12 and len({id(r) for r in study.references}) == 4


def test_a_chain_grid_over_its_masses(tmp_path):
    # list-valued keys (a chain's masses) become text in the table and categories in the
    # figures
    plant = fd.Chain(
        masses=[1.0, 0.5],
        coupling_stiffness=[1e4],
        ground_stiffness=[2.5e4, 0.0],
        ground_damping=[3.0, 0.0],
    )
    study = fd.parameter_study(
        plant,
        fd.Jenkins(0.2, 5e4, dof=1),
        fd.laws.Passive(0.0),
        np.linspace(50.0, 300.0, 6),
        force_amplitude=1.0,
        grid={"plant.masses": [[1.0, 0.5], [1.0, 2.0]]},
        jobs=1,
        progress=False,
        steps_per_period=50,
    )
    masses = [list(sweep.parameters["plant"].masses) for sweep in study.sweeps]
    assert masses == [[1.0, 0.5], [1.0, 2.0]]
    _, rows = study.table()
    assert [row[0] for row in rows] == ["[1.0, 0.5]", "[1.0, 2.0]"]
    assert study.save(tmp_path)[0].read_text().splitlines()[1].startswith('"[1.0, 0.5]"')
    (points,) = study.plot("peak_receptance").axes[0].get_lines()
    np.testing.assert_array_equal(points.get_ydata(), study.peak_receptance)
    assert len(study.plot_receptances().axes[0].get_lines()) == 4


def test_a_list_of_combinations_runs_those_in_their_order():
    # a sample rather than a grid: (mu, N) pairs with the same slip force mu N = 0.4 N give
    # the same damper, whatever the pair; the fourth doubles it
    pairs = [(0.4, 1.0), (0.1, 4.0), (0.2, 2.0), (0.2, 4.0)]
    sample = [{"contact.friction_coefficient": mu, "law.normal_force": n} for mu, n in pairs]
    omegas = np.linspace(0.7, 1.5, 6) * WN
    study = study_of(fd.laws.Passive(1.0), omegas, sample, steps_per_period=50)
    assert [tuple(row) for row in study.values.tolist()] == pairs
    for sweep in study.sweeps[1:3]:
        np.testing.assert_allclose(sweep.receptance, study.sweeps[0].receptance, rtol=1e-12)
    assert not np.allclose(study.sweeps[3].receptance, study.sweeps[0].receptance, rtol=1e-3)
    figure = study.plot()  # not a full grid: a scatter of the two keys, coloured
    (points,) = figure.axes[0].collections
    np.testing.assert_array_equal(points.get_offsets(), np.array(pairs))
    np.testing.assert_array_equal(points.get_array(), study.peak_reduction)
    assert figure.axes[1].get_ylabel() == "peak reduction (dB)"
    assert study.parameters["grid"] == sample


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ([], "non-empty list of dicts"),
        ([{}], "name no key"),
        ([{"law.gain": 1e5}, {"law.eta": 1e-3}], "combination 1: keys"),
        ([{"law.gain": 1e5}, 3.0], "non-empty list of dicts"),
        ([{"law.gian": 1e5}], "has no field 'gian'"),
        ([{"law.gain": 1e5}, {"law.gain": -1.0}], "gain"),
    ],
)
def test_bad_lists_of_combinations_are_refused(grid, message):
    with pytest.raises(ParameterError, match=message):
        grid_combinations(
            PLANT, CONTACT, fd.laws.BoundaryLayer(gain=1e5, eta=1e-3), grid, force_amplitude=1.0
        )


def test_a_base_motion_study_reports_transmissibility_peaks():
    # free (N = 0) and stuck (N = 1e7 N) dampers on a moving support: the linear
    # transmissibilities (k_total + i c w) / (k_total - m w^2 + i c w), k_total = k or k + kt
    omegas = np.linspace(0.6, 2.0, 15) * WN
    study = study_of(
        fd.laws.Passive(0.0),
        omegas,
        {"law.normal_force": [0.0, 1e7]},
        force_amplitude=None,
        base_amplitude=1e-3,
    )
    assert study.excitation == "base" and "peak_transmissibility" in study.metrics
    for k, total in enumerate((STIFFNESS, STIFFNESS + TANGENTIAL)):
        expected = (total + 1j * DAMPING * omegas) * linear_receptance(MASS, total, DAMPING, omegas)
        assert study.peak_transmissibility[k] == pytest.approx(np.abs(expected).max(), rel=1e-8)
        assert study.peak_omega[k] == omegas[np.argmax(np.abs(expected))]
    assert np.isnan(study.peak_receptance).all()
    assert study.peak_reduction[0] == pytest.approx(0.0, abs=1e-9)
    header, _ = study.table()
    assert "peak_transmissibility [1]" in header and not any("receptance" in h for h in header)
    figure = study.plot_receptances()
    assert figure.axes[0].get_ylabel() == "|transmissibility| (1)"
    with pytest.raises(ParameterError, match="metric must be one of"):
        study.plot("peak_receptance")


def test_a_study_is_driven_by_one_excitation():
    law = fd.laws.Passive(0.0)
    with pytest.raises(ParameterError, match="exactly one of force_amplitude"):
        study_of(law, [WN], {"law.normal_force": [0.0]}, force_amplitude=None)
    with pytest.raises(ParameterError, match="a time-history study has no amplitude"):
        grid_combinations(PLANT, CONTACT, law, {"force_amplitude": [1.0]})
    with pytest.raises(ParameterError, match="grid key 'force_amplitude'"):
        grid_combinations(PLANT, CONTACT, law, {"force_amplitude": [1.0, 2.0]}, base_amplitude=1e-3)
    with pytest.raises(ParameterError, match="base_amplitude must be > 0"):
        grid_combinations(
            PLANT, CONTACT, law, {"base_amplitude": [1e-3, -1e-3]}, base_amplitude=1e-3
        )
    _, combinations = grid_combinations(
        PLANT, CONTACT, law, {"base_amplitude": [1e-3, 2e-3]}, base_amplitude=5e-3
    )
    assert [c.amplitude for c in combinations] == [
        {"base_amplitude": 1e-3},
        {"base_amplitude": 2e-3},
    ]
