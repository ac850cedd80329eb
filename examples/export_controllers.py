"""The tuned case C law and the VPDA controller as C code for a real-time target, each
checked against the simulation.

    python examples/export_controllers.py [OUT_DIR]

1. Case C as tuned by examples/optimise_case_c.py (g = 1.60e6 N/m, eta = 9.85e-3 m/s,
   N <= 30 N) on the placeholder rig of the Coelho et al. study, sampled at 10 kHz: the C
   code, test vectors from a run through resonance (what the law reads and commands there),
   the check program compiled and run.
2. The VPDA controller of Laffranchi et al. at a desired damping ratio of 0.4: the C code,
   test vectors from a simulated rig's loop log (the Python controller's free response),
   then the compiled C controller in the loop with the same simulated rig (software in
   the loop): the free response against the Python controller's, and its damping ratio.

Writes OUT_DIR/case_c/ and OUT_DIR/vpda/ (default runs/export) and prints the checks. Needs
a C compiler (cc, gcc or clang; $CC).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.identify import free_decay
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import SimulatedRig, run_loop
from fricdamp.studies.coelho2014 import Rig

INITIAL_ANGLE = 0.35  # rad


def case_c(out: Path) -> fd.export.CheckResult:
    rig = Rig()
    law = fd.laws.BoundaryLayer(gain=1.60e6, eta=9.85e-3, maximum_force=30.0, sample_period=1e-4)
    code = fd.export.controller_c(law, contact=rig.contact, name="case_c")
    chirp = fd.Harmonic(rig.force_amplitude, rig.natural_frequency)  # at resonance
    inputs = fd.export.simulated_inputs(code, rig.plant, rig.contact, chirp, dt=1e-4, duration=1.0)
    paths = fd.export.write(code, out, inputs)
    return fd.export.check(paths)


def vpda(out: Path) -> dict:
    device = vpda2010(stop_angle=None)
    controller = VpdaController(device, target=0.4)
    code = fd.export.controller_c(controller, name="vpda_controller")
    python = run_loop(SimulatedRig(device, initial_angle=INITIAL_ANGLE, seed=7), controller, 2.0)
    paths = fd.export.write(code, out, python)  # the loop log's readings and commands
    checked = fd.export.check(paths)
    compiled = fd.export.build(code, out)
    in_loop = run_loop(SimulatedRig(device, initial_angle=INITIAL_ANGLE, seed=7), compiled, 2.0)
    angle = in_loop["encoder"]
    angle = np.array([device.encoder.angle(int(c)) for c in angle])
    fit = free_decay(
        in_loop["time"],
        angle,
        mass=device.inertia,
        natural_frequency=device.natural_frequency,
        coulomb=False,
    )
    return {
        "check": checked,
        "largest_command_difference": float(np.max(np.abs(in_loop["command"] - python["command"]))),
        "damping_ratio": float(fit.damping_ratio),
    }


def main(out: Path) -> None:
    checked = case_c(out / "case_c")
    print(f"case C, check against its simulation through resonance: {checked.line}")
    result = vpda(out / "vpda")
    print(f"VPDA, check against the Python controller's loop log: {result['check'].line}")
    print(
        "VPDA, the C controller in the loop with the simulated rig: largest command "
        f"difference to the Python controller {result['largest_command_difference']:.3g} V, "
        f"damping ratio achieved {result['damping_ratio']:.3f} (desired 0.4)"
    )
    print(f"files in {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs/export"))
