"""Exported controllers: the C step's cost a sample, and software in the loop's price.

Run:  python benchmarks/export.py [--samples 200000] [--seconds 2]

1. The VPDA controller (fricdamp.laws.laffranchi.VpdaController at a desired damping
   ratio of 0.4, force loop on) and the case C law (g = 1.6e6 N/m, eta = 9.85e-3 m/s,
   N <= 30 N, 10 kHz) exported by fricdamp.export.controller_c, stepped over --samples
   synthetic readings (fricdamp.export.sample_inputs) three ways in this process:
   the generated C code in a C loop (a harness compiled with the generated source, called
   once through ctypes: what a sample costs a CPU, the part the target pays); the C code
   one ctypes call a sample (fricdamp.export.ExportedVpdaController.step, what run_loop
   pays, and ExportedLaw.step with an Observation a sample); and the simulation's own
   Python step (VpdaController.step with a SensorReading a sample; for the law, the
   interpreted law kernel fricdamp.export.reference_outputs replays). All three give the
   same commands (checked here, to 0 for the VPDA and the passes of the law, libm's
   rounding of tanh aside).
2. Software in the loop: fd.simulate of the Coelho study's placeholder rig at resonance for
   --seconds with the built-in case C law (stepped inside the compiled kernel) and with
   the same law's ExportedLaw (the compiled kernel calling the C step function through its
   address every sample, fricdamp.sim.c_call), dt = 1e-4 s; the responses compared.

Printed: ns a sample of each, the ratios against the Python step, and the simulation
times. Needs a C compiler (cc, gcc or clang; $CC).
"""

from __future__ import annotations

import argparse
import ctypes
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import fricdamp as fd
from fricdamp.export.build import find_compiler
from fricdamp.export.c_source import COMPILE_FLAGS
from fricdamp.laws.base import Observation
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig.interface import SensorReading
from fricdamp.studies.coelho2014 import Rig

HARNESS = {
    "vpda": """#include "{name}.h"
void bench_run(long count, const long long *encoder, const double *torque,
               const double *load_cell, double *command)
{{
    {name}_state state;
    {name}_init(&state);
    for (long k = 0; k < count; k++) {{
        command[k] = {name}_step(&state, encoder[k], torque[k], load_cell[k]);
    }}
}}
""",
    "law": """#include "{name}.h"
void bench_run(long count, const double *deformation, const double *deformation_rate,
               double *normal_force)
{{
    {name}_state state;
    {name}_init(&state);
    for (long k = 0; k < count; k++) {{
        normal_force[k] = {name}_step(&state, deformation[k], deformation_rate[k]);
    }}
}}
""",
}


def c_loop(code, folder: Path):
    """The generated code with a C loop over arrays, compiled and loaded: a function of the
    input arrays returning the outputs."""
    fd.export.write(code, folder)
    (folder / "bench.c").write_text(HARNESS[code.kind].format(name=code.name))
    library = folder / "libbench.so"
    subprocess.run(
        [
            find_compiler(),
            *COMPILE_FLAGS,
            "-shared",
            "-fPIC",
            "-o",
            str(library),
            str(folder / "bench.c"),
            str(folder / f"{code.name}.c"),
            "-lm",
        ],
        check=True,
    )
    run = ctypes.CDLL(str(library)).bench_run
    run.restype = None

    def outputs(*columns):
        arrays = [
            np.ascontiguousarray(c, dtype=np.int64 if n == "encoder" else float)
            for n, c in zip(code.inputs, columns, strict=True)
        ]
        out = np.empty(arrays[0].size)
        pointers = [a.ctypes.data_as(ctypes.c_void_p) for a in (*arrays, out)]
        run(ctypes.c_long(out.size), *pointers)
        return out

    return outputs


def timed(function, *arguments):
    start = time.perf_counter()
    value = function(*arguments)
    return value, time.perf_counter() - start


def vpda_rows(samples: int, folder: Path) -> list[tuple[str, float, np.ndarray]]:
    device = vpda2010(stop_angle=None)
    controller = VpdaController(device, target=0.4)
    code = fd.export.controller_c(controller, name="vpda_bench")
    inputs = fd.export.sample_inputs(code, samples=samples)
    columns = [inputs[n] for n in code.inputs]
    loop = c_loop(code, folder / "vpda_loop")
    compiled = fd.export.build(code, folder / "vpda_ctypes")
    period = code.sample_period
    readings = [
        SensorReading(k * period, int(e), float(t), float(c))
        for k, (e, t, c) in enumerate(zip(*columns, strict=True))
    ]

    def stepped(stepper):
        state = stepper.initial_state()
        out = np.empty(len(readings))
        for k, reading in enumerate(readings):
            out[k], state = stepper.step(reading, state)
        return out

    loop(*[c[:100] for c in columns])  # warm
    stepped(controller)
    c_out, c_time = timed(loop, *columns)
    ctypes_out, ctypes_time = timed(stepped, compiled)
    python_out, python_time = timed(stepped, controller)
    return [
        ("C loop", c_time / samples, c_out),
        ("ExportedVpdaController.step", ctypes_time / samples, ctypes_out),
        ("Python VpdaController.step", python_time / samples, python_out),
    ]


def law_rows(samples: int, folder: Path, rig: Rig, law) -> list[tuple[str, float, np.ndarray]]:
    code = fd.export.controller_c(law, contact=rig.contact, name="case_c_bench")
    inputs = fd.export.sample_inputs(code, samples=samples)
    columns = [inputs[n] for n in code.inputs]
    loop = c_loop(code, folder / "law_loop")
    compiled = fd.export.build(code, folder / "law_ctypes")

    observations = [  # made before the clock starts, as the VPDA's readings are
        Observation(k * code.sample_period, float(a), float(b), 0.0, 0.0, 0.0, 0.0)
        for k, (a, b) in enumerate(zip(*columns, strict=True))
    ]

    def ctypes_steps():
        state = compiled.initial_state()
        out = np.empty(len(observations))
        for k, observation in enumerate(observations):
            out[k], state = compiled.step(observation, state)
        return out

    loop(*[c[:100] for c in columns])
    fd.export.reference_outputs(code, {n: inputs[n][:100] for n in code.inputs})
    c_out, c_time = timed(loop, *columns)
    ctypes_out, ctypes_time = timed(ctypes_steps)
    python_out, python_time = timed(fd.export.reference_outputs, code, inputs)
    return [
        ("C loop", c_time / samples, c_out),
        ("ExportedLaw.step", ctypes_time / samples, ctypes_out),
        ("Python law kernel (interpreted)", python_time / samples, python_out),
    ]


def print_rows(title: str, rows) -> None:
    reference = rows[-1][2]
    scale = max(float(np.max(np.abs(reference))), 1.0)
    print(title)
    for name, seconds, out in rows:
        difference = float(np.max(np.abs(out - reference)))
        print(
            f"  {name:32s} {seconds * 1e9:9.1f} ns a sample  {rows[-1][1] / seconds:7.1f}x "
            f"the Python step   largest difference {difference:.2g} (of {scale:.3g})"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--seconds", type=float, default=2.0)
    options = parser.parse_args()
    rig = Rig()
    law = fd.laws.BoundaryLayer(gain=1.60e6, eta=9.85e-3, maximum_force=30.0, sample_period=1e-4)
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        print_rows(
            f"VPDA controller, zeta 0.4, force loop, {options.samples} samples:",
            vpda_rows(options.samples, folder),
        )
        print_rows(
            f"case C law, 10 kHz, {options.samples} samples:",
            law_rows(options.samples, folder, rig, law),
        )
        code = fd.export.controller_c(law, contact=rig.contact, name="case_c_sil")
        exported = fd.export.build(code, folder / "sil")
        force = fd.Harmonic(rig.force_amplitude, rig.natural_frequency)
        arguments = (rig.plant, rig.contact)
        keywords = {"dt": 1e-4, "duration": options.seconds}
        fd.simulate(*arguments, law, force, dt=1e-4, duration=0.01)  # compile, load
        fd.simulate(*arguments, exported, force, dt=1e-4, duration=0.01)
        built_in, built_in_time = timed(lambda: fd.simulate(*arguments, law, force, **keywords))
        in_loop, in_loop_time = timed(lambda: fd.simulate(*arguments, exported, force, **keywords))
    difference = float(np.max(np.abs(in_loop.displacement - built_in.displacement)))
    print(
        f"fd.simulate, case C at resonance, {options.seconds} s at dt = 1e-4 s "
        f"({round(options.seconds / 1e-4)} law samples):"
    )
    print(f"  built-in law (compiled kernel)   {built_in_time:.3f} s")
    print(
        f"  ExportedLaw (C step, same loop)  {in_loop_time:.3f} s   "
        f"{in_loop_time / built_in_time:.1f}x the built-in law's time; largest displacement "
        f"difference {difference:.2g} m (of {float(np.max(np.abs(built_in.displacement))):.3g})"
    )


if __name__ == "__main__":
    main()
