"""Writing, checking and loading an exported controller.

* :func:`write`: the two files, and with ``inputs`` a table of test vectors (the inputs and
  the simulation's own outputs) and a C program that replays them through the generated
  step function, for the target's compiler: ``cc NAME_check.c NAME.c -lm && ./a.out``.
* :func:`reference_outputs`: what the simulation's own code commands for a sequence of
  inputs (the vectors' expected column).
* :func:`build`: compiles the code with this machine's C compiler into a shared library
  and loads it: an :class:`ExportedLaw` (a law that ``fd.simulate`` and the steady-state
  solvers run, software in the loop) or an :class:`ExportedVpdaController` (a controller
  for ``fricdamp.rig.run_loop``).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError, SimulationError
from ..laws.base import KIND_EXPORTED_C, OBSERVATION_FIELDS, Law
from ..laws.laffranchi import VpdaController
from .c_source import COMPILE_FLAGS, UNITS, CSource

#: the check program's relative tolerance on the output, over the largest expected |output|
CHECK_TOLERANCE = 1e-12


def reference_outputs(code: CSource, inputs: dict) -> np.ndarray:
    """What the simulation's code commands for ``inputs`` (arrays named as ``code.inputs``;
    other columns are ignored), sample by sample from the start-up state: normal forces (N)
    or amplifier volts (V)."""
    columns = _input_columns(code, inputs)
    count = columns[0].size
    outputs = np.empty(count)
    if code.kind == "law":
        from ..sim._jit import load_pure

        law = load_pure("law_kernels").builtin_law
        parameters = np.asarray(code.parameters, dtype=float)
        state = np.asarray(code.controller.initial_state(), dtype=float).copy()
        observation = np.zeros(len(OBSERVATION_FIELDS))
        for k in range(count):
            observation[0] = k * code.sample_period
            observation[1] = columns[0][k]
            observation[2] = columns[1][k]
            outputs[k] = law(code.controller.kind, parameters, state, observation)
        return outputs
    from ..rig.interface import SensorReading

    controller = code.controller
    state = controller.initial_state()
    for k in range(count):
        reading = SensorReading(
            k * code.sample_period, int(columns[0][k]), float(columns[1][k]), float(columns[2][k])
        )
        outputs[k], state = controller.step(reading, state)
    return outputs


def _input_columns(code: CSource, inputs: dict) -> list[np.ndarray]:
    columns = []
    for name in code.inputs:
        try:
            columns.append(np.asarray(inputs[name], dtype=float).ravel())
        except (KeyError, TypeError, IndexError):
            raise ParameterError(
                f"inputs must hold the arrays {list(code.inputs)} (a dict, or measurements such "
                f"as a rig loop log); {name!r} is missing from {type(inputs).__name__}"
            ) from None
    sizes = {column.size for column in columns}
    if len(sizes) != 1 or 0 in sizes:
        raise ParameterError(
            f"inputs {list(code.inputs)} must be non-empty and of one length, got "
            f"{[column.size for column in columns]}"
        )
    for name, column in zip(code.inputs, columns, strict=True):
        if not np.all(np.isfinite(column)):
            raise ParameterError(f"inputs[{name!r}] has non-finite values")
        if name == "encoder" and not np.array_equal(column, np.round(column)):
            raise ParameterError("inputs['encoder'] must be whole counts")
    return columns


def simulated_inputs(
    code: CSource, plant, contact, excitation, *, dt: float, duration: float, **options
) -> dict[str, np.ndarray]:
    """The readings the law sees at its samples in a simulation of ``plant`` with ``contact``
    under ``excitation`` (``fd.simulate``'s arguments and keywords): test vectors from the
    run the law was designed on. A law of kind "law" only."""
    if code.kind != "law":
        raise ParameterError("simulated_inputs is for a law; for the VPDA log a run_loop")
    from ..sim import simulate

    recorder = _Recorder(code)
    result = simulate(plant, contact, recorder, excitation, dt=dt, duration=duration, **options)
    if result.status != "ok":
        raise SimulationError(f"the simulation for the test vectors stopped: {result.status}")
    return {
        "deformation": np.array(recorder.readings[0]),
        "deformation_rate": np.array(recorder.readings[1]),
    }


class _Recorder(Law):
    """The simulation's own law (interpreted), noting what it reads at every sample."""

    def __init__(self, code: CSource) -> None:
        from ..sim._jit import load_pure

        law = code.controller
        self._law = load_pure("law_kernels").builtin_law
        self._kind = law.kind
        self._parameters = np.asarray(code.parameters, dtype=float)
        self._initial = np.atleast_1d(np.asarray(law.initial_state(), dtype=float))
        self.sample_period = code.sample_period
        self.readings: tuple[list, list] = ([], [])

    def initial_state(self) -> np.ndarray:
        return self._initial.copy()

    def step(self, observation, state) -> tuple[float, np.ndarray]:
        self.readings[0].append(observation.deformation)
        self.readings[1].append(observation.deformation_rate)
        values = np.array([getattr(observation, name) for name in OBSERVATION_FIELDS])
        new_state = np.array(state, dtype=float)
        return float(self._law(self._kind, self._parameters, new_state, values)), new_state


def sample_inputs(code: CSource, samples: int = 4000, seed: int = 0) -> dict[str, np.ndarray]:
    """Inputs that exercise every branch of ``code``: a decaying then growing oscillation
    through several amplitudes with measurement noise (for a law: deformation, m, and its
    rate, m/s, at 5 Hz; for the VPDA: encoder counts, torque N m and load cell N of a joint
    swinging at 1.5 Hz). Deterministic for a seed."""
    if samples < 2:
        raise ParameterError(f"samples must be >= 2, got {samples!r}")
    generator = np.random.default_rng(seed)
    time = np.arange(samples) * code.sample_period
    duration = samples * code.sample_period
    envelope = 0.2 + np.abs(np.sin(np.pi * time / duration * 2.5))
    if code.kind == "law":
        omega = 2.0 * np.pi * 5.0
        scale = 1e-3  # m
        deformation = scale * envelope * np.sin(omega * time)
        rate = scale * envelope * omega * np.cos(omega * time)
        deformation = deformation + 1e-3 * scale * generator.standard_normal(samples)
        rate = rate + 1e-3 * scale * omega * generator.standard_normal(samples)
        return {"deformation": deformation, "deformation_rate": rate}
    device = code.controller.device
    omega = 2.0 * np.pi * 1.5
    angle = 0.4 * envelope * np.sin(omega * time)
    velocity = 0.4 * envelope * omega * np.cos(omega * time)
    counts = np.array([device.encoder.read(value) for value in angle], dtype=float)
    damping = 2.0 * code.controller.damping_command
    torque = (
        device.stiffness * angle + damping * velocity + 0.01 * generator.standard_normal(samples)
    )
    load_cell = 50.0 * envelope + 0.05 * generator.standard_normal(samples)
    return {"encoder": counts, "torque": torque, "load_cell": load_cell}


def write(code: CSource, folder, inputs: dict | None = None) -> dict[str, Path]:
    """Write NAME.h and NAME.c into ``folder``; with ``inputs`` also NAME_vectors.csv (the
    inputs and the simulation's outputs, headers ``name [unit]`` as fricdamp's measurement
    files) and NAME_check.c, which replays the vectors through
    the step function and exits non-zero where the C code and the simulation disagree.
    Returns the paths by role ("header", "source", "vectors", "check")."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"header": folder / f"{code.name}.h", "source": folder / f"{code.name}.c"}
    texts = {"header": code.header, "source": code.source}
    if inputs is not None:
        columns = _input_columns(code, inputs)
        expected = reference_outputs(code, inputs)
        lines = [",".join(f"{n} [{UNITS[n]}]" for n in (*code.inputs, code.output))]
        for row in zip(*columns, expected, strict=True):
            cells = [
                str(int(v)) if name == "encoder" else repr(float(v))
                for name, v in zip((*code.inputs, code.output), row, strict=True)
            ]
            lines.append(",".join(cells))
        paths["vectors"] = folder / f"{code.name}_vectors.csv"
        paths["check"] = folder / f"{code.name}_check.c"
        texts["vectors"] = "\n".join(lines) + "\n"
        texts["check"] = _check_program(code)
    for role, path in paths.items():
        partial = path.with_name(path.name + ".partial")
        partial.write_text(texts[role])
        os.replace(partial, path)
    return paths


def _check_program(code: CSource) -> str:
    name = code.name
    if code.kind == "law":
        parse = (
            "        const double a = strtod(line, &end);\n"
            "        const double b = strtod(end + 1, &end);\n"
            "        const double expected = strtod(end + 1, &end);\n"
            f"        const double got = {name}_step(&state, a, b);"
        )
    else:
        parse = (
            "        const long long counts = strtoll(line, &end, 10);\n"
            "        const double torque = strtod(end + 1, &end);\n"
            "        const double load_cell = strtod(end + 1, &end);\n"
            "        const double expected = strtod(end + 1, &end);\n"
            f"        const double got = {name}_step(&state, counts, torque, load_cell);"
        )
    return f"""/* Replays {name}_vectors.csv (inputs and the fricdamp simulation's outputs) through
 * {name}_step; prints the largest difference and exits 1 if it exceeds {CHECK_TOLERANCE!r}
 * of the largest |output|. Build and run on the target or the host:
 *     cc {" ".join(COMPILE_FLAGS)} {name}_check.c {name}.c -lm -o {name}_check
 *     ./{name}_check [{name}_vectors.csv]
 * Generated by fricdamp (fricdamp.export.write). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "{name}.h"

int main(int argc, char **argv)
{{
    const char *path = argc > 1 ? argv[1] : "{name}_vectors.csv";
    FILE *file = fopen(path, "r");
    if (file == NULL) {{
        fprintf(stderr, "cannot open %s\\n", path);
        return 2;
    }}
    char line[512];
    if (fgets(line, sizeof line, file) == NULL) {{
        fprintf(stderr, "%s is empty\\n", path);
        return 2;
    }}
    {name}_state state;
    {name}_init(&state);
    long rows = 0;
    long worst_row = -1;
    double worst = -1.0;
    double largest = 0.0;
    while (fgets(line, sizeof line, file) != NULL) {{
        char *end;
{parse}
        const double difference = fabs(got - expected);
        if (!(difference <= worst)) {{
            worst = difference;
            worst_row = rows;
        }}
        if (fabs(expected) > largest) {{
            largest = fabs(expected);
        }}
        rows++;
    }}
    fclose(file);
    const double allowed = {CHECK_TOLERANCE!r} * (largest > 0.0 ? largest : 1.0);
    printf("%ld samples, largest difference %.3g (sample %ld) of largest |output| %.6g: %s\\n",
           rows, worst, worst_row, largest, worst <= allowed ? "agree" : "DISAGREE");
    return rows > 0 && worst <= allowed ? 0 : 1;
}}
"""


@dataclass(frozen=True)
class CheckResult:
    """What the check program said: ``agree`` (exit 0), its summary ``line``, the compile
    ``command`` it was built with and its ``program`` path."""

    agree: bool
    line: str
    command: tuple[str, ...]
    program: Path


def check(paths: dict, *, compiler: str | None = None) -> CheckResult:
    """Compile the check program that :func:`write` wrote (``paths``, with vectors) with this
    machine's C compiler and run it on the vectors: does the C code command what the
    simulation does? A compile error raises a SimulationError with the compiler's message."""
    if "check" not in paths:
        raise ParameterError("paths has no check program: call write(code, folder, inputs)")
    program = Path(paths["check"]).with_suffix("")
    command = (
        find_compiler(compiler),
        *COMPILE_FLAGS,
        str(paths["check"]),
        str(paths["source"]),
        "-lm",
        "-o",
        str(program),
    )
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SimulationError(f"compiling the check program failed:\n{done.stderr.strip()}")
    ran = subprocess.run(
        [str(program), str(paths["vectors"])], capture_output=True, text=True, check=False
    )
    line = (ran.stdout.strip() or ran.stderr.strip()).splitlines()[-1:] or [""]
    return CheckResult(ran.returncode == 0, line[0], command, program)


# --- building and loading --------------------------------------------------------------------
def find_compiler(compiler: str | None = None) -> str:
    """The C compiler to use: ``compiler``, else $CC, else cc, gcc or clang on PATH."""
    if compiler is not None:
        if shutil.which(compiler) is None:
            raise ParameterError(f"compiler={compiler!r}: no such C compiler on PATH")
        return shutil.which(compiler)
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    raise ParameterError(
        "no C compiler found (tried compiler=, $CC, cc, gcc, clang): install one (Debian: "
        "apt install gcc) or pass compiler="
    )


def build(code: CSource, folder, *, compiler: str | None = None):
    """Compile ``code`` into a shared library in ``folder`` and load it.

    Returns an :class:`ExportedLaw` (kind "law") or an :class:`ExportedVpdaController`
    (kind "vpda") that calls the compiled C step function. Compiler errors raise a
    SimulationError with the compiler's message.
    """
    executable = find_compiler(compiler)
    paths = write(code, folder)
    library = Path(folder) / f"lib{code.name}.so"
    command = [
        executable,
        *COMPILE_FLAGS,
        "-shared",
        "-fPIC",
        "-o",
        str(library),
        str(paths["source"]),
        "-lm",
    ]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SimulationError(
            f"compiling {paths['source']} failed ({' '.join(command)}):\n{done.stderr.strip()}"
        )
    if code.kind == "law":
        return ExportedLaw(code, library)
    return ExportedVpdaController(code, library)


class _Library:
    """The loaded library and its state struct (reloaded by path when unpickled, so laws
    cross process pools)."""

    def __init__(self, code: CSource, library: Path) -> None:
        self.code = code
        self.library = Path(library)
        self._load()

    def _load(self) -> None:
        self._handle = ctypes.CDLL(str(self.library))
        # the state struct is its members, doubles in order: this buffer is one, and the
        # array over it reads and writes it without a conversion a member
        self._buffer = (ctypes.c_double * len(self.code.state_fields))()
        self._view = np.frombuffer(self._buffer, dtype=float)
        self._init = getattr(self._handle, f"{self.code.name}_init")
        self._init.restype = None
        self._init.argtypes = [ctypes.c_void_p]
        self._step = getattr(self._handle, f"{self.code.name}_step")
        self._step.restype = ctypes.c_double
        inputs = [
            ctypes.c_longlong if n == "encoder" else ctypes.c_double for n in self.code.inputs
        ]
        self._step.argtypes = [ctypes.c_void_p, *inputs]

    def __getstate__(self) -> dict:
        return {"code": self.code, "library": self.library}

    def __setstate__(self, state: dict) -> None:
        self.code, self.library = state["code"], state["library"]
        self._load()

    def _initial(self) -> np.ndarray:
        self._init(ctypes.byref(self._buffer))
        return self._view.copy()

    def _call(self, state, *inputs) -> tuple[float, np.ndarray]:
        values = np.asarray(state, dtype=float)
        if values.shape != self._view.shape:
            raise ParameterError(
                f"state must hold {len(self.code.state_fields)} values "
                f"{list(self.code.state_fields)}, got shape {values.shape}"
            )
        self._view[:] = values
        output = self._step(ctypes.byref(self._buffer), *inputs)
        return output, self._view.copy()


class ExportedLaw(_Library, Law):
    """A law whose every sample runs the compiled C step function (software in the loop):
    simulate it, sweep it, and compare with the law it was generated from.

    The stepping loop calls the C function itself, through its address (kind
    KIND_EXPORTED_C, fricdamp.sim.c_call), at about the built-in law's speed; ``step`` calls
    it through ctypes. The address is this process's: the law pickles by its library's
    path and finds the function again when loaded.
    """

    kind = KIND_EXPORTED_C

    def __init__(self, code: CSource, library: Path) -> None:
        super().__init__(code, library)

    def _load(self) -> None:
        super()._load()
        self._address = ctypes.cast(self._step, ctypes.c_void_p).value
        if not self._address or self._address >= 2**53:
            raise SimulationError(
                f"the step function of {self.library} is at {self._address!r}, which a "
                "float64 parameter cannot hold exactly"
            )
        law = self.code.controller
        every_step = law.sample_period is None and self.code.rate_independent
        self.sample_period = None if every_step else self.code.sample_period
        self.constant = bool(getattr(law, "constant", False))
        self.continuous_state = law.continuous_state if self.code.state_fields[0] == "peak" else ()
        self.discrete_state = law.discrete_state if self.code.state_fields[0] == "peak" else ()

    def __repr__(self) -> str:
        return f"ExportedLaw({self.code.name!r}, from {self.code.controller!r}, {self.library})"

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        """The C step function's address (the law's own parameters are in its code)."""
        return np.array([float(self._address)])

    def initial_state(self) -> np.ndarray:
        return self._initial()

    def step(self, observation, state) -> tuple[float, np.ndarray]:
        """One sample through the C code: (normal force N, new state)."""
        return self._call(state, observation.deformation, observation.deformation_rate)


#: the state members holding the VPDA's signals, in VpdaController.signal_names' order
_SIGNAL_FIELDS = ("velocity", "estimate", "correction", "force_demand", "saturated")


class ExportedVpdaController(_Library):
    """The VPDA controller running the compiled C step function, with VpdaController's
    interface (``initial_state``, ``step(reading, state)``, ``signals``) for
    fricdamp.rig.run_loop."""

    signal_names = VpdaController.signal_names
    signal_units = VpdaController.signal_units

    def __repr__(self) -> str:
        return (
            f"ExportedVpdaController({self.code.name!r}, from {self.code.controller!r}, "
            f"{self.library})"
        )

    @property
    def sample_period(self) -> float:
        return self.code.sample_period

    def initial_state(self) -> np.ndarray:
        return self._initial()

    def step(self, reading, state) -> tuple[float, np.ndarray]:
        """One sample through the C code: (amplifier command V, new state)."""
        counts = int(reading.encoder)
        return self._call(state, counts, float(reading.torque), float(reading.load_cell))

    def signals(self, state) -> tuple[float, ...]:
        """This sample's signals, in the order of ``signal_names``."""
        index = {member: k for k, member in enumerate(self.code.state_fields)}
        return tuple(float(state[index[member]]) for member in _SIGNAL_FIELDS)
