"""Simulated VPDA rig speed: a loop's simulated samples against the engine called back.

Run:  python benchmarks/rig.py [--seconds 5] [--substeps 10]

The damping regulation of the Laffranchi study (fricdamp.laws.laffranchi.VpdaController in
damping mode, target 2 N m s/rad, on the VPDA without its spring, the study's hand pushing
the link: fricdamp.studies.laffranchi2010.hand_pushes) run through
fricdamp.rig.run_loop for --seconds at 1 kHz, in this process, on

1. fricdamp.rig.SimulatedRig: each sample's piezo forces computed first and played back
   by a compiled fricdamp.laws.Schedule, one problem packed per rig, the torque samples
   swapped in (PreparedSimulation.with_force_samples);
2. the rig as it was until session 25 (the reference of tests/unit/rig/
   test_simulated_rig.py, loaded from there): a plain-Python law the engine calls back at
   every sub-step for the piezo force, and each sample validated and packed by simulate.

Both give the same joint, bit for bit (checked here on the ground truth). Printed: the
time per simulated sample of each (the whole loop: sensors, controller, log) and the
ratio.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import SimulatedRig, run_loop
from fricdamp.studies.laffranchi2010 import hand_pushes

TESTS = Path(__file__).resolve().parents[1] / "tests" / "unit" / "rig"


def reference_rig():
    """The callback rig of the tests (the rig until session 25)."""
    spec = importlib.util.spec_from_file_location("rig_tests", TESTS / "test_simulated_rig.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module._CallbackRig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--substeps", type=int, default=10)
    options = parser.parse_args()
    device = vpda2010().without_spring()
    target = 2.0  # N m s/rad
    hand = hand_pushes(options.seconds, target, 0)

    rigs = {"compiled playback": SimulatedRig, "engine called back": reference_rig()}
    for cls in rigs.values():  # compile and load before timing
        run_loop(
            cls(device, external_torque=hand, substeps=options.substeps),
            VpdaController(device, target=target, mode="damping"),
            0.05,
        )
    times, truths = {}, {}
    samples = round(options.seconds * device.sample_rate)
    for name, cls in rigs.items():
        rig = cls(device, external_torque=hand, substeps=options.substeps)
        start = time.perf_counter()
        run_loop(rig, VpdaController(device, target=target, mode="damping"), options.seconds)
        times[name] = (time.perf_counter() - start) / samples
        truths[name] = rig.truth()
    first, second = (truths[name] for name in rigs)
    same = all(np.array_equal(first[key], second[key]) for key in first)
    print(
        f"{samples} samples of {options.substeps} sub-steps, damping regulation under a hand's "
        f"torque; the joints {'the same bit for bit' if same else 'DIFFER'}"
    )
    for name, seconds in times.items():
        print(f"  {name:20s} {seconds * 1e3:.3f} ms a sample")
    print(f"  ratio {times['engine called back'] / times['compiled playback']:.2f}x")


if __name__ == "__main__":
    main()
