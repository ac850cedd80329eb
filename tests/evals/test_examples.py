"""The shipped example data sets and the identification example script.

The data are synthesised with known parameters (in each file's header); the script must give
them back within the issue's tolerances and its measured-against-simulated comparison must
agree to a fraction of a dB.
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

import fricdamp as fd

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_file_says_it_is_synthesised():
    for path in (EXAMPLES / "data").glob("*.csv"):
        assert "SYNTHESISED" in path.read_text().splitlines()[0], path


def test_identification_example_recovers_the_synthesis_parameters(tmp_path):
    results = load("identify_examples").main(tmp_path)
    assert results["free_decay"]["damping"] == pytest.approx(0.12, rel=0.03)
    assert results["free_decay"]["coulomb_torque"] == pytest.approx(0.03, abs=0.005)
    assert results["friction_line"]["coefficient"] == pytest.approx(3.3e-3, rel=0.02)
    assert results["jenkins_loop"]["friction_coefficient"] == pytest.approx(0.2, rel=0.02)
    assert results["jenkins_loop"]["tangential_stiffness"] == pytest.approx(5e4, rel=0.05)
    linear = results["receptance"]
    assert linear["mass"] == pytest.approx(1.0, rel=0.02)
    assert linear["stiffness"] == pytest.approx(2.5e4, rel=0.02)
    assert linear["damping"] == pytest.approx(3.1623, rel=0.03)  # 2 zeta sqrt(k m), zeta 1 %
    for values in results["comparison"].values():
        assert values["rms_error_db"] < 0.5
    assert (tmp_path / "numerical_vs_experimental.png").stat().st_size > 1000
    # the rig record against the identified model: its noise (0.2 um of 31 um RMS) and the
    # identified parameters' errors, no misalignment (one sample late reads above 10 %)
    for name, value in (("friction_coefficient", 0.2), ("tangential_stiffness", 5e4)):
        fitted = results["receptance_model_fit"][f"contact.{name}"]
        assert abs(fitted["estimate"] - value) < 4.0 * fitted["error"], name
    history = results["time_history_comparison"]
    assert 0.005 < history["normalised_rms_error"] < 0.06
    assert history["correlation"] > 0.998
    # both rig records fitted at once: the clamped run's exactly known normal force pins
    # the damping (the case C record alone: 3.89 +- 0.13 against 3.16)
    joint = results["time_history_model_fit"]
    for name, value in (
        ("plant.mass", 1.0),
        ("plant.stiffness", 2.5e4),
        ("plant.damping", 3.1623),
        ("contact.friction_coefficient", 0.2),
        ("contact.tangential_stiffness", 5e4),
    ):
        assert joint[name]["estimate"] == pytest.approx(value, rel=0.01), name
    assert joint["normalised_rms_error (clamped at 5 N)"] < 0.005
    assert (tmp_path / "time_history_model_fit.png").stat().st_size > 1000
    assert json.loads((tmp_path / "identification.json").read_text()) == json.loads(
        json.dumps(results)
    )


def test_parameter_study_example(tmp_path):
    # case C with gain 0 commands N = 0 at every sample: exactly the free damper, so its
    # peak reduction against N = 0 is 0 dB and its normal force never rises; with the
    # study's gain and boundary layer the peak falls far below the free damper's
    module = load("parameter_study")
    study = module.main(tmp_path, frequencies=12, jobs=1, gain_factors=(0.0, 4.0), etas=(1e-3,))
    assert study.peak_reduction[0] == pytest.approx(0.0, abs=1e-6)
    assert study.normal_force_max[0] == 0.0
    assert study.peak_reduction[1] > 25.0
    assert study.normal_force_max[1] > 1.0
    lines = (tmp_path / "parameter_study.csv").read_text().splitlines()
    assert lines[0].startswith("law.gain,law.eta,peak_receptance [m/N]") and len(lines) == 3
    for name in ("parameter_study", "parameter_study_receptances"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_transmissibility_example(tmp_path):
    # the free brace is the linear frame: its sweep is the closed form; the laws lower the
    # resonance far below it
    module = load("transmissibility")
    sweeps = module.main(tmp_path, frequencies=12, jobs=1)
    plant, _, _ = module.model()
    free = sweeps["free brace (N = 0)"]
    expected = module.closed_form(plant, module.STIFFNESS, free.omega)
    np.testing.assert_allclose(free.transmissibility, expected, rtol=1e-8)
    case_c = next(s for name, s in sweeps.items() if name.startswith("case C"))
    assert case_c.converged.all()
    # (on 12 frequencies the grid misses the free frame's sharp peak: 10 dB here, 25 dB on
    # the script's 80)
    assert fd.analysis.peak_reduction(case_c, free) > 8.0
    lines = (tmp_path / "transmissibility.csv").read_text().splitlines()
    assert len(lines) == 1 + 4 * 12
    assert (tmp_path / "transmissibility.png").stat().st_size > 1000


def test_seismic_example(tmp_path):
    # the free brace is the linear frame under -m a(t): scipy's simulation of the same
    # record (exact for its piecewise-linear samples); the laws' braces cut the drift
    from scipy import signal

    module = load("seismic")
    results = module.main(tmp_path, seed=3, pga=3.0)
    ground = module.ground_motion(3, 3.0)
    assert np.max(np.abs(ground.acceleration)) == pytest.approx(3.0, rel=1e-12)
    plant = fd.Oscillator.from_damping_ratio(module.MASS, module.STIFFNESS, module.DAMPING_RATIO)
    system = signal.lti(
        [[0, 1], [-plant.stiffness / plant.mass, -plant.damping / plant.mass]],
        [[0], [-1]],
        [[1, 0]],
        0,
    )
    free, free_metrics = results["free brace (N = 0)"]
    _, expected, _ = signal.lsim(system, ground.acceleration, ground.time, interp=True)
    on_record = np.interp(ground.time, free.time, free.displacement)
    assert np.max(np.abs(on_record - expected)) <= 1e-9 * np.max(np.abs(expected))
    for name, (_, metrics) in results.items():
        assert 0.0 <= metrics["friction_share_of_input_energy"] <= 1.0
        if name.startswith("case"):
            assert metrics["peak_drift [m]"] < 0.7 * free_metrics["peak_drift [m]"]
    lines = (tmp_path / "seismic.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[0].startswith("law,peak_drift [m]")
    assert (tmp_path / "seismic.png").stat().st_size > 1000


def test_vpda_forced_response_example(tmp_path):
    # the damping-ratio loop on the simulated rig (sensors, piezo, inner force loop) against
    # the closed-form receptance of the viscous joint it is asked to be
    module = load("vpda_forced_response")
    rows = module.main(tmp_path, zetas=(0.4,), ratios=(0.8, 1.0, 1.2), duration=4.0, settle=2.5)
    assert len(rows) == 3
    for row in rows:
        assert abs(row["magnitude_ratio"] - 1.0) < 0.05, row
        assert abs(row["phase_difference"]) < 5.0, row
        assert row["force_saturated_fraction"] == 0.0
        # the deviation is a delay of the damping torque (measured 2.0-2.6 ms over the band)
        assert 0.5e-3 < row["delay"] < 5e-3, row
    # and far from the joint's own damping (zeta 0.107): the loop really adds damping
    device = module.replace(fd.presets.vpda2010(), stop_angle=None)
    resonance = rows[1]
    own = module.ideal_receptance(device, 0.107, resonance["omega"])
    assert abs(resonance["measured"]) < 0.4 * abs(own)
    assert (tmp_path / "vpda_forced_response.png").stat().st_size > 1000
    assert len((tmp_path / "vpda_forced_response.csv").read_text().splitlines()) == 4


def test_seismic_spectrum_example(tmp_path):
    # the free brace's spectrum is the elastic one: scipy's lsim of each frame (its
    # stiffness and damping set together by the list grid); the braces lower the drift
    from scipy import signal

    module = load("seismic_spectrum")
    studies = module.main(tmp_path, periods=4, records=1, jobs=1)
    free = studies["free brace (N = 0)"]
    record = module._seismic().ground_motion(0, 3.0)
    time = np.arange(0.0, 20.0 + 1e-9, 0.002)
    acceleration = np.interp(time, record.time, record.acceleration, right=0.0)
    for i, stiffness in enumerate(free.values[:, 0]):
        damping = 2 * module.DAMPING_RATIO * np.sqrt(stiffness * module.MASS)
        a = [[0, 1], [-stiffness / module.MASS, -damping / module.MASS]]
        _, x, _ = signal.lsim(signal.lti(a, [[0], [-1]], [[1, 0]], 0), acceleration, time)
        assert free.peak_displacement[i, 0] == pytest.approx(np.abs(x).max(), rel=1e-8)
    for name in ("passive, mu N = 0.05 m g", "case C"):
        assert np.all(studies[name].mean("peak_reduction") > 2.0)
    assert len((tmp_path / "seismic_spectrum.csv").read_text().splitlines()) == 5
    assert (tmp_path / "seismic_spectrum.png").stat().st_size > 1000


def test_blade_damper_example(tmp_path):
    # the free damper on the reduced blade is the full beam's closed form up to the
    # reduction's error (3 modes: the first mode 2e-5 high, which at its 0.2 % damped peak
    # moves the receptance by about a per cent); the dampers lower the peak
    module = load("blade_damper")
    sweeps, comparison = module.main(tmp_path, frequencies=8, jobs=1, full=False)
    assert comparison is None
    beam, tip, _, _ = module.model()
    free = sweeps["free damper (N = 0)"]
    expected = module.closed_form(beam, tip, free.omega)
    np.testing.assert_allclose(free.receptance, expected, rtol=2e-2)
    assert np.max(np.abs(free.receptance / expected - 1)) > 1e-8  # it is a reduction
    case_a = sweeps["case A (peak-based)"]
    # periodic everywhere but at 0.6 omega_1, where case A's response is irregular (the
    # figure's red crosses at 67-72 Hz)
    assert case_a.converged[1:].all()
    # (8 frequencies miss the free blade's sharp peak: 19 dB here, 36 dB on the script's 60)
    assert fd.analysis.peak_reduction(case_a, free) > 15.0
    lines = (tmp_path / "blade_damper.csv").read_text().splitlines()
    assert len(lines) == 1 + 5 * 8
    assert (tmp_path / "blade_damper.png").stat().st_size > 1000


def test_optimal_normal_force_example(tmp_path):
    # the chart's two ends are the linear oscillators' closed-form peaks; the harmonic
    # balance follows the exact peaks; the least peak lies in between, far below both
    module = load("optimal_normal_force")
    result = module.main(tmp_path, forces=7, frequencies=20, jobs=1)
    plant, _ = module.model()
    exact = result["exact"]
    free = module._linear_peak(module.MASS, module.STIFFNESS, plant.damping)
    stuck = module._linear_peak(module.MASS, module.STIFFNESS + module.TANGENTIAL, plant.damping)
    assert exact[0] == pytest.approx(free, rel=0.02)  # N = 0.05 N slips nearly freely
    assert exact[-1] == pytest.approx(stuck, rel=0.005)  # N = 500 N sticks
    assert exact.min() < 0.1 * min(free, stuck)
    np.testing.assert_allclose(result["balance H = 5"], exact, rtol=0.01)
    np.testing.assert_allclose(result["balance H = 1"], exact, rtol=0.05)
    # one mode scaled to each normal force: its peaks are the true maxima, a sweep's grid
    # maxima at or below them (measured within 1 % with the example's 130 frequencies; at
    # the 20 here the grid misses 5 % of the least peak); there, against the exact
    # steady state maximised over frequency
    from scipy.optimize import minimize_scalar

    mode_peaks = result["one nonlinear mode"]
    assert np.all(mode_peaks >= exact * (1 - 2e-3)) and np.all(mode_peaks <= exact * 1.1)
    least = int(np.argmin(mode_peaks))
    law = fd.laws.Passive(float(result["normal_force"][least]))

    def negative(omega):
        state = fd.steady_state(plant, damper, law, fd.Harmonic(1.0, omega), steps_per_period=200)
        return -abs(state.receptance[0])

    wn = np.sqrt(module.STIFFNESS / module.MASS)
    _, damper = module.model()
    found = minimize_scalar(negative, bounds=(0.8 * wn, 1.6 * wn), method="bounded")
    # measured 0.94 % above: single-mode theory is least accurate here, where the damping
    # is largest (the transition from microslip to gross slip)
    assert mode_peaks[least] == pytest.approx(-found.fun, rel=0.02)
    assert (tmp_path / "optimal_normal_force.png").stat().st_size > 1000


def test_blade_nonlinear_mode_example(tmp_path):
    # the resonance predicted from the nonlinear mode against the exact resonance (the
    # largest steady-state receptance over frequency) at three force levels; the sweeps'
    # points near the free resonance against the synthesis
    module = load("blade_nonlinear_mode")
    result = module.main(tmp_path, levels=3, frequencies=8, exact_amplitudes=4)
    mode = result["mode"]
    assert mode.converged.all()
    # the exact mode (shooting) at 1e-6, 2e-5, 5e-4 and 1e-2 m kg^0.5 against the balance's
    # 5 harmonics: measured within 3.7e-4 in frequency, 3.3e-3 in damping ratio (9 points)
    assert result["exact_mode"].converged.all()
    assert np.abs(result["mode_errors"]["frequency"]).max() < 1e-3
    assert np.abs(result["mode_errors"]["damping_ratio"]).max() < 1e-2
    assert mode.linear_frequency / (2 * np.pi) == pytest.approx(175.035, abs=1e-3)
    assert mode.free_frequency / (2 * np.pi) == pytest.approx(111.404, abs=1e-3)
    # measured 3.4e-5, 2.3e-4, 2.4e-5 (0.03, 0.3 and 3 N); frequencies 1e-4, 2e-3, 1e-7
    np.testing.assert_allclose(result["predicted"][:, 1], result["exact"][:, 1], rtol=2e-3)
    np.testing.assert_allclose(result["predicted"][:, 0], result["exact"][:, 0], rtol=5e-3)
    for name in ("nonlinear_mode.csv", "resonance_peaks.csv"):
        assert len((tmp_path / name).read_text().splitlines()) > 3
    assert (tmp_path / "blade_nonlinear_mode.png").stat().st_size > 1000


def test_law_modes_example(tmp_path):
    # the exact modes of the passive dampers meet the harmonic balance's; cases A and B
    # have one frequency and damping ratio at every amplitude
    module = load("law_modes")
    result = module.main(tmp_path, amplitudes=9)
    modes, balances = result["modes"], result["balances"]
    case_c = modes.pop("case C (boundary layer)")
    assert all(mode.converged.all() for mode in modes.values())
    # case C's thin boundary layer: damped up to zeta 0.45 where the velocity amplitude
    # exceeds the layer's eta, lightly below it. Every amplitude up to 1e-4 m kg^0.5 (the
    # layer's transition) converges; above it, which do depends on the start (the
    # appropriated forced orbit is often irregular there): 0-3 of the 4 above it on this
    # grid shifted by -5 to +5 % (measured: seven grids with steady_state's Anderson
    # stage, five without it; 3 on this one either way)
    requested = case_c.modal_amplitude[case_c.requested]
    assert case_c.converged[case_c.requested][requested <= 1.0001e-4].all()
    ok = case_c.converged
    assert case_c.damping_ratio[ok].max() > 0.4 and case_c.damping_ratio[ok][0] < 0.05
    for name, balance in balances.items():
        # measured within 2.2e-5
        np.testing.assert_allclose(modes[name].damping_ratio, balance.damping_ratio, rtol=1e-4)
        np.testing.assert_allclose(modes[name].frequency, balance.frequency, rtol=1e-4)
    for name in ("case A (peak-based)", "case B (smart spring)"):
        np.testing.assert_allclose(
            modes[name].damping_ratio, modes[name].damping_ratio[0], rtol=1e-8
        )
    rows = sum(mode.modal_amplitude.size for mode in [*modes.values(), case_c])
    assert all(mode.requested.sum() == 9 for mode in modes.values())
    assert len((tmp_path / "law_modes.csv").read_text().splitlines()) == 1 + rows
    assert (tmp_path / "law_modes.png").stat().st_size > 1000


def test_optimise_case_c_example(tmp_path, capsys):
    # a short search (12 frequencies, a 2 x 2 scan, 14 evaluations): every feasible evaluation
    # within the normal-force limit, the best beats the scan's best, the files written
    module = load("optimise_case_c")
    found = module.main(tmp_path, frequencies=12, max_evaluations=14, scan=2, jobs=1)
    assert found.metric_values.size <= 14
    values = found.metric_values
    assert found.best_metrics["peak_reduction"] == np.max(values[found.feasible])
    assert found.best_metrics["peak_reduction"] >= np.max(
        values[: found.scanned][found.feasible[: found.scanned]]
    )
    assert found.best_metrics["normal_force_max"] <= 30.0
    assert "peak reduction" in capsys.readouterr().out
    for name in ("evaluations.csv", "best_sweep.csv", "optimisation.json", "optimisation.png"):
        assert (tmp_path / name).stat().st_size > 100, name


def test_every_example_config_is_valid_for_the_command_its_first_line_names():
    from fricdamp import config as configs
    from fricdamp.studies import coelho2014, laffranchi2010

    studies = {"coelho2014": coelho2014.run, "laffranchi2010": laffranchi2010.run}
    seen = 0
    for path in sorted(EXAMPLES.glob("*.toml")):
        words = path.read_text().splitlines()[0].split()
        assert words[:2] == ["#", "fricdamp"], path
        command = words[2]
        if command == "reproduce":
            assert configs.study_options(path, studies[words[3]]), path
        else:
            settings = configs.load(path, command)
            if command != "identify":  # a model to build (identify's joint fits have no law)
                configs.build(settings, path)
        seen += 1
    assert seen >= 20


def test_tune_vpda_example(tmp_path, capsys):
    # a short search (one ratio, 0.8 s, a 2 x 2 scan and one more evaluation): the best is
    # the least of what it evaluated, within the bounds, and the error is the free decay
    # fit's against the ratio asked for
    module = load("tune_vpda")
    found = module.main(tmp_path, zetas=(0.4,), seconds=0.8, max_evaluations=5, scan=2)
    values = found.metric_values[found.feasible]
    assert found.best_metrics["damping_ratio_error"] == values.min()
    assert 0.2 <= found.best["ki"] <= 20.0 and 1.0 <= found.best["cutoff_hz"] <= 20.0
    again = module.free_response_error(found.best["ki"], found.best["cutoff_hz"], (0.4,), 0.8)
    assert again == found.best_metrics  # the rig is seeded: the same run
    assert found.best_metrics["damping_ratio_error"] < 0.1  # the loop holds the ratio
    assert "damping ratio" in capsys.readouterr().out
    assert (tmp_path / "optimisation.png").stat().st_size > 1000


def test_export_controllers_example(tmp_path, capsys):
    """The exported case C law and VPDA controller agree with the simulation, and the C
    controller in the loop damps the simulated rig as desired (zeta 0.4; the study's Python
    controller reached 0.415 in the study's free response)."""
    module = load("export_controllers")
    assert module.case_c(tmp_path / "case_c").agree
    result = module.vpda(tmp_path / "vpda")
    assert result["check"].agree and "2000 samples" in result["check"].line
    assert result["largest_command_difference"] == 0.0
    assert result["damping_ratio"] == pytest.approx(0.4, abs=0.03)
    assert (tmp_path / "vpda" / "vpda_controller.h").read_text().count("vpda_controller_step") == 1
