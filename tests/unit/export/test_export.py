"""Controllers exported as C: the compiled code against the simulation's own laws, open loop
(test vectors through the generated check program), in the loop (fd.simulate and the
simulated VPDA rig) and on refusals."""

import json
import math
import pickle
import subprocess

import numpy as np
import pytest

import fricdamp as fd
from fricdamp import export
from fricdamp.errors import ParameterError
from fricdamp.laws.base import Observation
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import SimulatedRig, run_loop

pytestmark = pytest.mark.skipif(
    not any(__import__("shutil").which(c) for c in ("cc", "gcc", "clang")),
    reason="no C compiler on this machine",
)

CONTACT = fd.Jenkins(friction_coefficient=0.2, tangential_stiffness=5e4)
PERIOD = 2e-4
LAWS = {
    "passive": fd.laws.Passive(normal_force=3.0, sample_period=PERIOD),
    "case-a": fd.laws.PeakOptimal(sample_period=PERIOD, maximum_force=200.0),
    "case-b": fd.laws.SmartSpring(off_force=0.5, on_factor=1.0, sample_period=PERIOD),
    "case-c": fd.laws.BoundaryLayer(
        eta=0.01, sample_period=PERIOD, time_constant=1e-3, rate_limit=2e4, peak_band=2e-6
    ),
    "case-d-linear": fd.laws.PredictiveBoundaryLayer(
        eta=0.02, sample_period=PERIOD, extra_gain=1.3, minimum_force=0.2
    ),
    "case-d-harmonic": fd.laws.PredictiveBoundaryLayer(
        eta=0.02,
        gain=2e4,
        sample_period=PERIOD,
        predictor="harmonic",
        omega=158.0,
        horizon=1e-3,
        phi="saturation",
        maximum_force=40.0,
    ),
}


def _check(paths, folder):
    """Compile and run the generated check program; (exit code, its line)."""
    program = folder / "check"
    strict = ("-Wall", "-Wextra", "-pedantic", "-Werror")  # warning-free for target toolchains
    command = [export.find_compiler(), *export.COMPILE_FLAGS, *strict, str(paths["check"])]
    compiled = subprocess.run(
        [*command, str(paths["source"]), "-lm", "-o", str(program)],
        capture_output=True,
        text=True,
    )
    assert compiled.returncode == 0, compiled.stderr
    ran = subprocess.run([str(program), str(paths["vectors"])], capture_output=True, text=True)
    return ran.returncode, ran.stdout.strip()


@pytest.mark.parametrize("label", sorted(LAWS))
def test_check_program_agrees_with_the_simulation_and_catches_a_change(label, tmp_path):
    code = export.controller_c(LAWS[label], contact=CONTACT, name="law")
    inputs = export.sample_inputs(code, 4000, seed=3)
    expected = export.reference_outputs(code, inputs)
    # the inputs reach the law's branches: varying output, and for B both levels
    assert np.ptp(expected) > 0.0 or label == "passive"
    if label == "case-b":
        assert np.any(expected == 0.5) and np.any(expected > 1.0)
    paths = export.write(code, tmp_path, inputs)
    status, line = _check(paths, tmp_path)
    assert status == 0 and "4000 samples" in line and "agree" in line, line
    # a vector one part in 1e9 off is caught
    rows = paths["vectors"].read_text().splitlines()
    cells = rows[2500].split(",")
    cells[-1] = repr(float(cells[-1]) * (1 + 1e-9) + 1e-9)
    rows[2500] = ",".join(cells)
    paths["vectors"].write_text("\n".join(rows) + "\n")
    status, line = _check(paths, tmp_path)
    assert status == 1 and "DISAGREE" in line and "(sample 2499)" in line, line


@pytest.mark.parametrize("label", sorted(LAWS))
def test_the_loaded_library_steps_as_the_simulation(label, tmp_path):
    code = export.controller_c(LAWS[label], contact=CONTACT, name="law_" + label.replace("-", "_"))
    inputs = export.sample_inputs(code, 3000, seed=1)
    expected = export.reference_outputs(code, inputs)
    exported = export.build(code, tmp_path)
    state = exported.initial_state()
    np.testing.assert_array_equal(
        state, np.atleast_1d(LAWS[label].initial_state()) if label != "passive" else [0.0]
    )
    outputs = []
    for u, rate in zip(inputs["deformation"], inputs["deformation_rate"], strict=True):
        command, state = exported.step(Observation(0.0, u, rate, 0.0, 0.0, 0.0, 0.0), state)
        outputs.append(command)
    # the same arithmetic; libm's tanh against numpy's may differ in the last bit
    np.testing.assert_allclose(outputs, expected, rtol=0, atol=1e-13 * np.max(np.abs(expected)))
    # the state after the run, through a pickle (process pools)
    again = pickle.loads(pickle.dumps(exported))
    np.testing.assert_array_equal(
        again.step(Observation(0, 1e-4, 0.1, 0, 0, 0, 0), state)[1],
        exported.step(Observation(0, 1e-4, 0.1, 0, 0, 0, 0), state)[1],
    )


def test_case_a_output_is_the_closed_form_gain_times_the_last_peak(tmp_path):
    """Under u = U sin(w t) sampled, case A commands kt / (2 mu) times the last extremum's
    magnitude: the peak detector's closed form, not the simulation's output."""
    code = export.controller_c(fd.laws.PeakOptimal(sample_period=1e-3), contact=CONTACT)
    exported = export.build(code, tmp_path)
    time = np.arange(2000) * 1e-3
    amplitude = 1e-3 * (1.0 + time)  # growing, so each extremum differs
    u = amplitude * np.sin(2 * np.pi * 5.0 * time)
    state, commands = exported.initial_state(), []
    for value in u:
        command, state = exported.step(Observation(0, value, 0.0, 0, 0, 0, 0), state)
        commands.append(command)
    gain = CONTACT.tangential_stiffness / (2 * CONTACT.friction_coefficient)
    # the sampled extrema: a sample larger (smaller) than both neighbours
    extrema = [k for k in range(1, u.size - 1) if (u[k] - u[k - 1]) * (u[k + 1] - u[k]) < 0]
    assert len(extrema) >= 18
    for first, second in zip(extrema, extrema[1:], strict=False):
        # confirmed one sample after the extremum, held until the next is confirmed
        np.testing.assert_allclose(
            commands[first + 1 : second + 1], gain * abs(u[first]), rtol=1e-15
        )
    assert np.all(np.array(commands[: extrema[0] + 1]) == 0.0)  # homogeneous start


@pytest.mark.parametrize(
    "label", ["case-a", "case-b", "case-c", "case-d-linear", "case-d-harmonic"]
)
def test_exported_law_in_the_loop_reproduces_the_simulation(label, tmp_path):
    """The compiled C law driving the exact simulation (software in the loop) gives the
    built-in law's response: a plant at resonance through the start-up transient."""
    plant = fd.Oscillator(mass=1.0, stiffness=2.5e4, damping=3.16)
    excitation = fd.Harmonic(amplitude=1.0, omega=158.11)
    law = LAWS[label]
    exported = export.build(export.controller_c(law, contact=CONTACT, name="loop"), tmp_path)
    runs = [
        fd.simulate(plant, CONTACT, which, excitation, dt=PERIOD, duration=0.4)
        for which in (law, exported)
    ]
    # the plain-Python kernel calls the C step through ctypes instead of its address
    interpreted = fd.simulate(
        plant, CONTACT, exported, excitation, dt=PERIOD, duration=0.05, compiled=False
    )
    scale = np.max(np.abs(runs[0].displacement))
    assert scale > 1e-5
    for run in (runs[1], interpreted):
        samples = run.time.size  # the last's normal force is the next step's, in a longer run
        np.testing.assert_allclose(
            run.displacement, runs[0].displacement[:samples], rtol=0, atol=1e-9 * scale
        )
        np.testing.assert_allclose(
            run.normal_force[: samples - 1],
            runs[0].normal_force[: samples - 1],
            rtol=0,
            atol=1e-9 * np.max(np.abs(runs[0].normal_force)),
        )
    assert np.max(runs[0].normal_force) > 0.0


def test_exported_law_in_steady_states_and_in_another_process(tmp_path):
    """Shooting with the C law's memory as part of the state gives the built-in law's
    orbits (at forcing periods of a whole number of law samples, as a sampled law's orbit
    needs); and a worker process, which loads the library again with its function at
    another address, runs the law as this one does."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    plant = fd.Oscillator(mass=1.0, stiffness=2.5e4, damping=3.16)
    law = LAWS["case-c"]
    exported = export.build(export.controller_c(law, contact=CONTACT, name="orbit"), tmp_path)
    for samples in (190, 200, 215):
        excitation = fd.Harmonic(amplitude=1.0, omega=2 * math.pi / (samples * PERIOD))
        states = [
            fd.steady_state(plant, CONTACT, which, excitation, steps_per_period=samples)
            for which in (law, exported)
        ]
        assert states[0].converged and states[1].converged
        assert states[1].solver == states[0].solver
        np.testing.assert_allclose(states[1].receptance, states[0].receptance, rtol=1e-9)
        np.testing.assert_allclose(
            states[1].energy_per_cycle, states[0].energy_per_cycle, rtol=1e-9
        )
    run = {"dt": PERIOD, "duration": 0.2}
    excitation = fd.Harmonic(amplitude=1.0, omega=158.11)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(fd.simulate, plant, CONTACT, exported, excitation, **run).result()
    here = fd.simulate(plant, CONTACT, law, excitation, **run)
    np.testing.assert_array_equal(remote.displacement, here.displacement)


def test_a_rate_independent_law_sampled_every_step_sweeps_as_the_built_in_law(tmp_path):
    """Case C without lag or rate limit, sampled every step (as the Coelho study runs its
    laws): its C code holds no constant of the rate, so the ExportedLaw samples every step
    too, and a parallel sweep (worker processes loading the library) gives the built-in
    law's receptances; a lagged law keeps the rate its lag was computed for."""
    plant = fd.Oscillator(mass=1.0, stiffness=2.5e4, damping=3.16)
    law = fd.laws.BoundaryLayer(eta=0.01, maximum_force=50.0)
    code = export.controller_c(law, contact=CONTACT, sample_period=1e-4, name="every_step")
    assert code.rate_independent
    exported = export.build(code, tmp_path)
    assert exported.sample_period is None
    omegas = np.linspace(130.0, 190.0, 8)
    options = {"force_amplitude": 1.0, "progress": False, "steps_per_period": 200}
    sweeps = [
        fd.frequency_sweep(plant, CONTACT, which, omegas, jobs=jobs, **options)
        for which, jobs in ((law, 1), (exported, 2))
    ]
    assert np.all(sweeps[0].converged)
    np.testing.assert_array_equal(sweeps[1].converged, sweeps[0].converged)
    np.testing.assert_allclose(sweeps[1].receptance, sweeps[0].receptance, rtol=1e-9, atol=0)
    lagged = fd.laws.PeakOptimal(time_constant=1e-3)
    code = export.controller_c(lagged, contact=CONTACT, sample_period=1e-4, name="lagged")
    assert not code.rate_independent
    assert export.build(code, tmp_path / "lagged").sample_period == 1e-4
    linear = fd.laws.PredictiveBoundaryLayer(eta=0.02)
    assert not export.controller_c(linear, contact=CONTACT, sample_period=1e-4).rate_independent


@pytest.mark.parametrize(
    ("mode", "target", "force_loop"),
    [("damping-ratio", 0.4, True), ("damping-ratio", 0.7, False), ("damping", 2.0, True)],
)
def test_exported_vpda_controller_on_the_simulated_rig(mode, target, force_loop, tmp_path):
    """The C controller in the loop with the simulated rig logs what the Python controller
    logs (same seed): command, encoder, sensors and every internal signal."""
    device = vpda2010(stop_angle=None)
    if mode == "damping":
        device = device.without_spring()
    controller = VpdaController(device, target=target, mode=mode, force_loop=force_loop)
    code = export.controller_c(controller, name="vpda")
    exported = export.build(code, tmp_path)
    assert exported.sample_period == controller.sample_period

    def torque(t):
        return 2.0 * np.sin(2 * np.pi * 1.2 * t) if mode == "damping" else 0.0 * t

    logs = [
        run_loop(SimulatedRig(device, initial_angle=0.35, external_torque=torque, seed=4), c, 1.5)
        for c in (controller, exported)
    ]
    assert np.max(logs[0]["command"]) > 1.0 and np.ptp(logs[0]["estimate"]) > 0.0
    for name in ("encoder", "torque", "load_cell", "command", *controller.signal_names):
        np.testing.assert_allclose(
            logs[1][name], logs[0][name], rtol=1e-12, atol=1e-12, err_msg=name
        )
    # a loop log is a set of test vectors: its readings replayed give its commands
    np.testing.assert_array_equal(export.reference_outputs(code, logs[0]), logs[0]["command"])


@pytest.mark.parametrize(
    ("device", "mode", "target", "force_loop"),
    [
        (vpda2010(), "damping-ratio", 0.4, True),
        (vpda2010().without_spring(), "damping", 2.0, False),
    ],
)
def test_vpda_check_program(device, mode, target, force_loop, tmp_path):
    controller = VpdaController(device, target=target, mode=mode, force_loop=force_loop)
    code = export.controller_c(controller, name="vpda_controller")
    inputs = export.sample_inputs(code, 3000)
    expected = export.reference_outputs(code, inputs)
    low, high = device.piezo.voltage_range
    assert np.any(expected == 0.0) and np.any((expected > low) & (expected < high))
    paths = export.write(code, tmp_path, inputs)
    status, line = _check(paths, tmp_path)
    assert status == 0 and "agree" in line, line
    result = export.check(paths)  # the library's own compile and run
    assert result.agree and result.line == line


def test_simulated_inputs_are_what_the_law_reads_in_the_run():
    """Replayed through the law, the recorded readings give the commands of the compiled
    simulation (sampled every second step)."""
    plant = fd.Oscillator(mass=1.0, stiffness=2.5e4, damping=3.16)
    excitation = fd.Harmonic(amplitude=1.0, omega=158.11)
    law = fd.laws.BoundaryLayer(eta=0.01, sample_period=2 * PERIOD, time_constant=1e-3)
    code = export.controller_c(law, contact=CONTACT)
    inputs = export.simulated_inputs(code, plant, CONTACT, excitation, dt=PERIOD, duration=0.2)
    run = fd.simulate(plant, CONTACT, law, excitation, dt=PERIOD, duration=0.2)
    commands = export.reference_outputs(code, inputs)
    assert commands.size == 500 and np.max(commands) > 1.0
    np.testing.assert_allclose(commands, run.normal_force[::2][:500], rtol=0, atol=1e-12)
    with pytest.raises(ParameterError, match="for a law"):
        vpda = export.controller_c(VpdaController(vpda2010(), target=0.4))
        export.simulated_inputs(vpda, plant, CONTACT, excitation, dt=PERIOD, duration=0.2)


def test_command_line_export(tmp_path):
    from fricdamp.cli import main

    out = tmp_path / "case_a"
    assert main(["export", "examples/simulate_case_a.toml", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "run.json").read_text())
    assert summary["status"] == "finished"
    vectors = np.loadtxt(out / "fricdamp_controller_vectors.csv", delimiter=",", skiprows=1)
    assert vectors.shape == (10_000, 3)  # every law sample of the config's 2 s at 2e-4 s
    assert np.max(vectors[:, 2]) > 1.0
    # measured readings as the vectors' inputs, under another name
    record = tmp_path / "readings.csv"
    record.write_text(
        "deformation [m],deformation_rate [m/s]\n1e-4,0.0\n2e-4,0.1\n1e-4,-0.1\n0,0\n"
    )
    args = ["export", "examples/simulate_case_a.toml", "--out", str(tmp_path / "measured")]
    assert main([*args, "--inputs", str(record), "--name", "case_a", "--quiet"]) == 0
    lines = (tmp_path / "measured" / "case_a_vectors.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[-1].endswith(",25.0")  # 1.25e5 N/m times the 2e-4 m peak
    assert main([*args, "--name", "not a name", "--quiet"]) == 2


def test_literals_round_trip():
    for value in (0.1, 1e-300, 5e-324, 2.5e4, -3.0, 1.0 / 3.0, 2.0**60):
        assert float(export.c_source.literal(value)) == value
    assert export.c_source.literal(math.inf) == "INFINITY"
    with pytest.raises(ParameterError, match="NaN"):
        export.c_source.literal(math.nan)


def test_refusals(tmp_path):
    with pytest.raises(ParameterError, match="C identifier"):
        export.controller_c(LAWS["case-a"], contact=CONTACT, name="2law")
    with pytest.raises(ParameterError, match="sample_period="):
        export.controller_c(fd.laws.PeakOptimal(), contact=CONTACT)
    with pytest.raises(ParameterError, match="samples every"):
        export.controller_c(LAWS["case-a"], contact=CONTACT, sample_period=1e-3)
    with pytest.raises(ParameterError, match="kt / \\(2 mu\\)"):
        export.controller_c(fd.laws.PeakOptimal(sample_period=1e-3))
    with pytest.raises(ParameterError, match="schedule replays a record"):
        export.controller_c(fd.laws.Schedule([1.0, 2.0], 1e-3), sample_period=1e-3)
    with pytest.raises(ParameterError, match="device's rate"):
        export.controller_c(VpdaController(vpda2010(), target=0.4), sample_period=1e-4)
    with pytest.raises(ParameterError, match="a fricdamp law or a VpdaController"):
        export.controller_c(object())
    code = export.controller_c(LAWS["case-c"], contact=CONTACT)
    with pytest.raises(ParameterError, match="'deformation_rate' is missing"):
        export.reference_outputs(code, {"deformation": [0.0]})
    with pytest.raises(ParameterError, match="one length"):
        export.write(code, tmp_path, {"deformation": [0.0, 1.0], "deformation_rate": [0.0]})
    with pytest.raises(ParameterError, match="non-finite"):
        export.write(code, tmp_path, {"deformation": [0.0, np.nan], "deformation_rate": [0, 0]})
    assert not (tmp_path / "fricdamp_controller.c").exists()  # nothing written on a refusal
    with pytest.raises(ParameterError, match="no such C compiler"):
        export.build(code, tmp_path, compiler="no-such-compiler-here")
    exported = export.build(code, tmp_path / "built")
    state = exported.initial_state()
    with pytest.raises(ParameterError, match="state must hold"):
        exported.step(Observation(0, 1e-4, 0.1, 0, 0, 0, 0), state[:1])  # not broadcast
    command, after = exported.step(Observation(0, 1e-4, 0.1, 0, 0, 0, 0), state)
    assert after is not state and np.all(state == exported.initial_state())  # state kept
