"""Identify every example data set and compare measured with simulated receptances.

    python examples/identify_examples.py [OUT_DIR]

The data in examples/data are synthesised (see make_example_data.py): the true values are
in each file's header, so the printout shows how close each fit comes. The last step is the
numerical-against-experimental overlay of Coelho et al. Fig. 8: the model identified from
the N = 0 receptance and the Jenkins loop, simulated at constant normal force, against the
"measured" receptances at N = 2 N and 10 N, with an error figure per curve; the contact fitted
to both receptances by sweeping the model; and the model driven by a rig record's force and
normal force against its displacement.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import fricdamp as fd  # noqa: E402
from fricdamp import identify  # noqa: E402

DATA = Path(__file__).parent / "data"


def main(out: Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    results = {}

    decay = fd.read_measurements(DATA / "free_decay.csv", required=("time", "displacement"))
    fit = identify.free_decay(decay["time"], decay["displacement"], mass=0.0342)
    results["free_decay"] = {
        "damping": fit.damping,
        "damping_ratio": fit.damping_ratio,
        "decrement_damping_ratio": fit.decrement_damping_ratio,
        "coulomb_torque": fit.coulomb_force,
    }
    fit.plot().savefig(out / "free_decay.png", dpi=110)

    line_data = fd.read_measurements(DATA / "friction_line.csv")
    line = identify.friction_line(line_data["normal_force"], line_data["friction"], intercept=True)
    results["friction_line"] = {"coefficient": line.coefficient, "intercept": line.intercept}
    line.plot().savefig(out / "friction_line.png", dpi=110)

    loop_data = fd.read_measurements(DATA / "jenkins_loop.csv")
    loop = identify.jenkins_loop(loop_data["displacement"], loop_data["force"], normal_force=20.0)
    results["jenkins_loop"] = {
        "friction_coefficient": loop.friction_coefficient,
        "tangential_stiffness": loop.tangential_stiffness,
    }
    loop.plot().savefig(out / "jenkins_loop.png", dpi=110)

    frf = fd.read_measurements(DATA / "receptance_N0.uff")
    linear = identify.receptance(frf["omega"], frf["receptance"])
    results["receptance"] = {
        "mass": linear.mass,
        "stiffness": linear.stiffness,
        "damping": linear.damping,
    }
    linear.plot().savefig(out / "receptance_fit.png", dpi=110)

    broadband = fd.read_measurements(DATA / "broadband.h5")
    estimate = identify.h1(
        broadband["time"], broadband["force"], broadband["displacement"], segment_duration=2.0
    )
    results["h1_segments"] = estimate.segments

    # numerical against experimental (Fig. 8 style)
    plant = fd.Oscillator(linear.mass, linear.stiffness, linear.damping)
    damper = fd.Jenkins(loop.friction_coefficient, loop.tangential_stiffness)
    comparisons = []
    for normal in (2.0, 10.0):
        measured = fd.read_measurements(DATA / f"receptance_N{normal:g}.csv")
        sweep = fd.frequency_sweep(
            plant,
            damper,
            fd.laws.Passive(normal),
            measured["omega"],
            force_amplitude=1.0,
            jobs=1,
            progress=False,
        )
        comparisons.append(
            identify.compare_receptance(
                measured["omega"],
                measured["receptance"],
                sweep.omega,
                sweep.receptance,
                label=f"N = {normal:g} N",
            )
        )
    from fricdamp.plotting import plot_comparisons

    plot_comparisons(comparisons).savefig(out / "numerical_vs_experimental.png", dpi=110)
    results["comparison"] = {
        c.label: {"rms_error_db": c.rms_error_db, "peak_frequency_error": c.peak_frequency_error}
        for c in comparisons
    }

    # the contact fitted to both receptances at once by sweeping the model, from 20 % off
    # (the Jenkins loop's values are the alternative start)
    tests = [
        identify.ReceptanceTest(
            fd.laws.Passive(normal),
            measured["omega"],
            measured["receptance"],
            force_amplitude=1.0,
            label=f"N = {normal:g} N",
        )
        for normal in (2.0, 10.0)
        for measured in [fd.read_measurements(DATA / f"receptance_N{normal:g}.csv")]
    ]
    model_fit = identify.fit_receptance_model(
        plant,
        fd.Jenkins(0.8 * loop.friction_coefficient, 1.2 * loop.tangential_stiffness),
        tests,
        ["contact.friction_coefficient", "contact.tangential_stiffness"],
    )
    model_fit.plot().savefig(out / "receptance_model_fit.png", dpi=110)
    results["receptance_model_fit"] = {
        name: {"estimate": model_fit.estimates[name], "error": model_fit.standard_errors[name]}
        for name in model_fit.names
    }
    # ... and in the time domain: the rig record's force and normal force (replayed as a
    # schedule) drive the identified model; its displacement against the record's
    record = fd.read_measurements(DATA / "rig_record.csv")
    replayed = fd.simulate(
        plant,
        damper,
        identify.schedule_from(record["time"], record["normal_force"]),
        fd.ForceSeries(record["time"], record["force"]),
        dt=record["time"][1] - record["time"][0],
        duration=record["time"][-1],
    )
    history = identify.compare_time_history(
        record["time"],
        record["displacement"],
        replayed.time,
        replayed.displacement,
        label="rig record, case C",
    )
    history.plot().savefig(out / "time_history_comparison.png", dpi=110)
    results["time_history_comparison"] = {
        "normalised_rms_error": history.normalised_rms_error,
        "correlation": history.correlation,
    }
    # ... and the identified model fitted to both rig records at once, each run with its own
    # normal force: the case C record's replayed, the clamped run's constant 5 N (a dead
    # weight, known exactly: it pins the damping the load cell's noise biases)
    clamped = fd.read_measurements(DATA / "rig_record_clamped.csv")
    records = [
        identify.TimeHistoryTest(
            identify.schedule_from(record["time"], record["normal_force"]),
            fd.ForceSeries(record["time"], record["force"]),
            record["time"],
            record["displacement"],
            label="case C",
        ),
        identify.TimeHistoryTest(
            fd.laws.Passive(5.0),
            fd.ForceSeries(clamped["time"], clamped["force"]),
            clamped["time"],
            clamped["displacement"],
            label="clamped at 5 N",
        ),
    ]
    joint = identify.fit_time_history_model(
        plant,
        damper,
        records,
        [
            "plant.mass",
            "plant.stiffness",
            "plant.damping",
            "contact.friction_coefficient",
            "contact.tangential_stiffness",
        ],
    )
    joint.plot().savefig(out / "time_history_model_fit.png", dpi=110)
    results["time_history_model_fit"] = {
        name: {"estimate": joint.estimates[name], "error": joint.standard_errors[name]}
        for name in joint.names
    } | {f"normalised_rms_error ({c.label})": c.normalised_rms_error for c in joint.comparisons}
    (out / "identification.json").write_text(json.dumps(results, indent=2))
    return results


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs/identify_examples")
    print(json.dumps(main(target), indent=2))
