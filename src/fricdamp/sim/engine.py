"""simulate(): validate, pack, run the compiled loop, unpack into a SimulationResult."""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import warnings

import numpy as np

from .. import __version__
from .._validate import positive
from ..errors import FricdampWarning, ParameterError, SimulationError
from ..laws.base import KIND_PYTHON, KIND_USER_COMPILED, Law, Observation
from ..models import (
    Chain,
    Coulomb,
    ForceSeries,
    GroundAcceleration,
    Harmonic,
    Jenkins,
    Oscillator,
    Structure,
)
from . import kernel as compiled_kernel
from ._jit import load_pure
from .kernel import (
    C_EVENTS,
    C_MAX_EVENTS,
    C_ZENO,
    S_MAX_FORCE,
    S_SLIDING_DISTANCE,
    S_SLIP_EVENTS,
    S_STICK_EVENTS,
    S_STUCK_TIME,
)
from .packing import ground_inertia, pack, retune, split_excitation
from .result import SimulationResult, SimulationStatistics

METHODS = {"exact": compiled_kernel.METHOD_EXACT, "lu2006": compiled_kernel.METHOD_LU2006}
DEFAULT_MAX_OUTPUT_BYTES = 4 * 2**30
_OPTIONS = (
    "save_every",
    "save_at",
    "max_output_bytes",
    "compiled",
    "initial_state",
    "slider_position",
    "law_state",
)
_PREPARE_OPTIONS = ("save_every", "save_at", "max_output_bytes", "compiled")
_START_OPTIONS = ("initial_state", "slider_position", "law_state")
_USER_RUNS: dict[tuple[int, bool], object] = {}


def _as_list(name: str, value, kinds) -> list:
    if value is None:
        return []
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    for i, item in enumerate(items):
        if not isinstance(item, kinds):
            names = " or ".join(k.__name__ for k in kinds)
            hint = ""
            if isinstance(item, type) and issubclass(item, kinds):
                hint = f"; pass an instance, {item.__name__}(...)"
            elif isinstance(item, str) and Law in kinds:
                from ..laws import REGISTRY

                if item in REGISTRY:
                    hint = (
                        f"; a registry name is for configs: pass fd.laws.REGISTRY[{item!r}](...)"
                        f" or fd.laws.{REGISTRY[item].__name__}(...)"
                    )
            raise ParameterError(f"{name}[{i}] must be a {names}, got {item!r}{hint}")
    return items


def _steps(name: str, period: float, dt: float) -> int:
    count = round(period / dt)
    if count < 1 or abs(count * dt - period) > 1e-9 * period:
        nearest = period / max(count, 1)
        rounded = _round_step(period, dt)
        choice = f"dt = {nearest:.12g}"
        if rounded is not None and rounded != nearest:
            choice = f"dt = {rounded:.12g} (or {nearest:.12g}, the nearest)"
        raise ParameterError(
            f"{name} = {period!r} s must be a positive integer multiple of dt = {dt!r} s; "
            f"choose {choice}, or {name} = {max(count, 1) * dt:.12g}"
        )
    return count


def _round_step(period: float, dt: float) -> float | None:
    """The largest step of the form 1, 2, 2.5 or 5 times a power of ten, at most dt and
    at least dt / 1000, that divides period; None if there is none."""
    top = math.floor(math.log10(dt))
    for power in range(top, top - 4, -1):
        for mantissa in (5.0, 2.5, 2.0, 1.0):
            step = float(f"{mantissa}e{power}")
            if step > dt * (1 + 1e-12) or step < dt / 1000:
                continue
            count = round(period / step)
            if count >= 1 and abs(count * step - period) <= 1e-9 * period:
                return step
    return None


def _initial_vector(name: str, value, n: int) -> np.ndarray:
    array = np.array(value, dtype=float).reshape(-1)
    if array.size == 1:
        array = np.full(n, float(array[0]))
    if array.size != n:
        raise ParameterError(f"{name} must be a scalar or have {n} values, got {array.size}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return array


def simulate(
    plant,
    contact,
    law,
    excitation=None,
    *,
    dt: float,
    duration: float,
    x0=0.0,
    v0=0.0,
    method: str = "exact",
    **options,
) -> SimulationResult:
    """Simulate a structure with friction contacts whose normal forces are set by laws.

    Parameters
    ----------
    plant : Oscillator or Chain
        The linear structure.
    contact : Coulomb, Jenkins, a list of them, or None
        The friction contacts.
    law : Law or list of Law
        One control law per contact; a single law is used for every contact (each with its
        own state).
    excitation : Harmonic, ForceSeries, BaseMotion, GroundAcceleration, a list of them, or None
        ``None`` gives the free response from x0, v0. With a GroundAcceleration every
        displacement and velocity (x0, v0 and the results) is relative to the ground.
    dt : float
        Time step, s. The exact method is exact for any dt (it only sets the output grid and
        the law sample instants); lu2006 is first-order accurate in dt.
    duration : float
        Simulated time, s; an integer multiple of dt.
    x0, v0 : float or array
        Initial displacement (m) and velocity (m/s), per dof. Jenkins springs start unloaded.
    method : {"exact", "lu2006"}
        Integration method, see fricdamp.sim.kernel.
    save_every : int, optional
        Save every n-th step (default 1: every step): steps 0, n, 2n, ..., so the record
        ends at the last multiple of n (the run's end only where n divides the steps; the
        record stays evenly spaced). Statistics and the final state cover all steps.
    save_at : array of float, optional
        Save only at these times (s, on the step grid; not with save_every).
    max_output_bytes : float, optional
        Refuse runs whose saved output would exceed this (default 4 GiB).
    compiled : bool, optional
        False runs the plain-Python reference path of the same algorithm (slow).
    initial_state : dict, optional
        ``result.final_state`` of an earlier run, to continue it (time restarts at 0).
    law_state : array, optional
        Initial state of every law, shape (n_contacts, width) as in ``final_state``;
        default each law's ``initial_state()``.
    slider_position : float or array, optional
        Initial slider position s of each Jenkins contact (m, same coordinate as the
        deformation u); default: u at t = 0, so every tangential spring starts unloaded.

    Returns
    -------
    SimulationResult
    """
    unknown = [key for key in options if key not in _OPTIONS]
    if unknown:
        key = unknown[0]
        close = difflib.get_close_matches(
            key, _OPTIONS + ("dt", "duration", "x0", "v0", "method"), n=1
        )
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ParameterError(
            f"unknown keyword {key!r} for simulate(){hint} Valid options: "
            f"dt, duration, x0, v0, method, {', '.join(_OPTIONS)}"
        )
    prepared = prepare(
        plant,
        contact,
        law,
        excitation,
        dt=dt,
        duration=duration,
        method=method,
        **{key: options[key] for key in _PREPARE_OPTIONS if key in options},
    )
    return prepared.run(
        x0=x0,
        v0=v0,
        **{key: options[key] for key in _START_OPTIONS if key in options},
    )


def prepare(
    plant,
    contact,
    law,
    excitation=None,
    *,
    dt: float,
    duration: float,
    method: str = "exact",
    save_every: int = 1,
    save_at=None,
    max_output_bytes: float = DEFAULT_MAX_OUTPUT_BYTES,
    compiled: bool = True,
) -> PreparedSimulation:
    """Validate and pack one problem for repeated runs from different initial states.

    Arguments as for :func:`simulate`. ``simulate(...)`` is ``prepare(...).run(x0, v0,
    ...)``; keep the prepared object to run the same problem again (shooting, Monte Carlo
    over initial conditions) without validating and packing each time.
    """
    if not isinstance(plant, (Oscillator, Chain, Structure)):
        raise ParameterError(f"plant must be an Oscillator, a Chain or a Structure, got {plant!r}")
    contacts = _as_list("contact", contact, (Coulomb, Jenkins))
    laws = _as_list("law", law, (Law,))
    if len(laws) == 1 and len(contacts) > 1:
        laws = laws * len(contacts)
    if len(laws) != len(contacts):
        raise ParameterError(
            f"law must give one law per contact: got {len(laws)} laws for {len(contacts)} contacts"
        )
    dt = positive("dt", dt)
    duration = positive("duration", duration)
    if method not in METHODS:
        raise ParameterError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    n_steps = _steps("duration", duration, dt)
    n = plant.n_dof

    # saving
    if (
        isinstance(save_every, bool)
        or not isinstance(save_every, (int, np.integer))
        or save_every < 1
    ):
        raise ParameterError(f"save_every must be a positive integer, got {save_every!r}")
    if save_at is not None and save_every != 1:
        raise ParameterError(
            f"give save_every or save_at, not both (got save_every={save_every!r} and save_at)"
        )
    if save_at is not None:
        times = np.array(save_at, dtype=float).reshape(-1)
        if not np.all(np.isfinite(times)):
            raise ParameterError("save_at must hold finite times")
        steps = np.round(times / dt)
        off_grid = np.abs(steps * dt - times) > 1e-9 * max(dt, 1e-300) + 1e-12 * np.abs(times)
        if np.any(off_grid) or np.any(steps < 0) or np.any(steps > n_steps):
            bad = times[off_grid | (steps < 0) | (steps > n_steps)][0]
            raise ParameterError(
                f"save_at time {float(bad)!r} s is not a step time in [0, duration = "
                f"{duration!r} s]; times must be multiples of dt = {dt!r} s"
            )
        samples = np.unique(steps).size
    else:
        samples = n_steps // int(save_every) + 1
    nc = len(contacts)
    # the samples' rows, and the saved steps' indices (checked before either is allocated)
    row_bytes = 8 * (1 + 2 * n + 4 * nc + 2 + nc + 1) + 8
    limit = float(max_output_bytes)
    if samples * row_bytes > limit:
        raise ParameterError(
            f"saving {samples} samples would need {samples * row_bytes / 2**30:.1f}"
            f" GiB (max_output_bytes = {limit / 2**30:.1f} GiB); raise save_every (for example "
            f"save_every={math.ceil(samples * row_bytes / limit) * int(save_every)}) or "
            "pass save_at"
        )
    if save_at is not None:
        save_steps = np.unique(steps.astype(np.int64))
    else:
        save_steps = np.arange(0, n_steps + 1, int(save_every), dtype=np.int64)

    # laws
    every = np.ones(nc, dtype=np.int64)
    kinds = np.zeros(nc, dtype=np.int64)
    parameter_arrays, state_arrays = [], []
    user_functions = []
    for c, item in enumerate(laws):
        if item.sample_period is not None:
            every[c] = _steps(f"law[{c}].sample_period", float(item.sample_period), dt)
        elif getattr(item, "constant", False):
            every[c] = n_steps + 1  # a constant law is sampled once, at t = 0
        kinds[c] = item.kind
        if item.kind == KIND_USER_COMPILED:
            user_functions.append(item.function)
        period = float(every[c]) * dt if every[c] <= n_steps else dt
        parameter_arrays.append(
            np.asarray(item.parameters(contact=contacts[c], period=period), dtype=float)
        )
        initial = item.initial_state()
        try:
            initial = np.asarray(initial, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(
                f"law[{c}] ({type(item).__name__}).initial_state() must give an array of "
                f"floats (the law's state, carried from run to run), got {initial!r}"
            ) from None
        state_arrays.append(initial)
    if len({id(f) for f in user_functions}) > 1:
        raise ParameterError(
            "all CompiledLaw objects of one simulation must share one function; select "
            "behaviour through their parameters"
        )
    width_p = max([1] + [a.size for a in parameter_arrays])
    width_s = max([1] + [a.size for a in state_arrays])
    law_parameters = np.zeros((nc, width_p))
    law_state = np.zeros((nc, width_s))
    for c in range(nc):
        law_parameters[c, : parameter_arrays[c].size] = parameter_arrays[c]
        law_state[c, : state_arrays[c].size] = state_arrays[c]

    _warn_if_resampled(excitation, dt, n_steps)
    packed = _packed(plant, contacts, excitation, dt, n_steps, method)
    compiled = bool(compiled)
    if user_functions:
        key = (id(user_functions[0]), compiled)
        if key not in _USER_RUNS:
            _USER_RUNS[key] = compiled_kernel.make_user_run(user_functions[0], pure=not compiled)
        kernel = _USER_RUNS[key]
    else:
        kernel = compiled_kernel if compiled else load_pure("kernel")
    system = _system(n, packed)
    return PreparedSimulation(
        plant=plant,
        contacts=tuple(contacts),
        laws=tuple(laws),
        excitation=excitation,
        dt=dt,
        duration=duration,
        method=method,
        n_steps=n_steps,
        save_steps=save_steps,
        packed=packed,
        kinds=kinds,
        every=every,
        law_parameters=law_parameters,
        initial_law_state=law_state,
        kernel=kernel,
        system=system,
    )


def _system(n: int, packed) -> tuple:
    """The kernel's view of a packed problem of n dofs (what kernel.run steps)."""
    return (
        n,
        packed.offset_w,
        packed.offset_g,
        packed.mass_matrix,
        packed.is_jenkins,
        packed.mu_kinetic,
        packed.mu_static,
        packed.tangential_stiffness,
        packed.contact_dof,
        packed.deformation_rows,
        packed.rate_rows,
        packed.a_modes,
        packed.phi_modes,
        packed.force_rows,
        packed.force_rate_rows,
        packed.rate_rate_rows,
        packed.projection,
        packed.q_input,
        packed.q_viscous,
        packed.energy_factors,
        packed.w_input,
        packed.w_viscous,
        packed.phi_zoh,
        packed.force_rows_zoh,
        packed.w_input_zoh,
        packed.w_viscous_zoh,
        packed.harmonic_omegas,
        packed.n_series,
        packed.series_values,
        packed.element_rows,
        packed.element_stiffness,
        packed.substeps,
    )


@dataclasses.dataclass(frozen=True, eq=False)
class PreparedSimulation:
    """One validated, packed problem (see :func:`prepare`); run it with :meth:`run`."""

    plant: object
    contacts: tuple
    laws: tuple
    excitation: object
    dt: float
    duration: float
    method: str
    n_steps: int
    save_steps: np.ndarray = dataclasses.field(repr=False)
    packed: object = dataclasses.field(repr=False)
    kinds: np.ndarray = dataclasses.field(repr=False)
    every: np.ndarray = dataclasses.field(repr=False)
    law_parameters: np.ndarray = dataclasses.field(repr=False)
    initial_law_state: np.ndarray = dataclasses.field(repr=False)
    kernel: object = dataclasses.field(repr=False)  # the kernel module: run, final_states
    system: tuple = dataclasses.field(repr=False)

    def run(
        self, x0=0.0, v0=0.0, *, initial_state=None, slider_position=None, law_state=None
    ) -> SimulationResult:
        """Simulate from x0 (m), v0 (m/s) (or ``initial_state``); as :func:`simulate`."""
        n = self.plant.n_dof
        state, law_arrays = self._start(
            _initial_vector("x0", x0, n),
            _initial_vector("v0", v0, n),
            initial_state,
            slider_position,
            self._law_state(law_state),
        )
        outputs = _outputs(self.save_steps, n, len(self.contacts))
        status = self._execute(state, law_arrays, outputs)
        return self._finish(state, law_arrays, outputs, status)

    def with_force_samples(self, samples) -> PreparedSimulation:
        """This problem with other samples of its force series (ForceSeries and
        GroundAcceleration excitations), without validating and packing again: a Monte Carlo
        over excitation records of one length, or a loop that simulates sample by sample
        (the simulated VPDA rig).

        ``samples`` (N) has one row per step time 0, dt, ..., n_steps dt and one column
        per force series, in the excitation's order (a GroundAcceleration counts as its
        inertial forces -m_i a(t), one series per dof: ``sim.packing.split_excitation``);
        between the step times the force is linear, as a ForceSeries sampled there is.
        """
        packed = self.packed
        if packed.n_series == 0:
            raise ParameterError("this problem has no force series to give samples for")
        shape = (self.n_steps + 1, packed.n_series)
        try:
            values = np.array(samples, dtype=float)
        except (TypeError, ValueError):
            values = None
        if values is not None and values.ndim == 1 and packed.n_series == 1:
            values = values[:, None]  # one series: its samples as a vector
        if values is None or values.shape != shape:
            raise ParameterError(
                f"samples must be a float array of shape {shape} (steps + 1, series), got "
                f"{np.shape(samples) if values is not None else type(samples).__name__}"
            )
        if not np.all(np.isfinite(values)):
            raise ParameterError("samples must be finite")
        packed = dataclasses.replace(packed, series_values=values)
        return dataclasses.replace(self, packed=packed, system=_system(self.plant.n_dof, packed))

    def final_state(self, x0, v0, slider_position, law_state) -> tuple:
        """(x, v, slider positions, law state) at the end of a run from the given state.

        The repeated one-period map of shooting and time marching: nothing saved but the
        last sample and no result record. Arguments are float arrays shaped as in
        ``final_state`` (x0, v0 per dof, one slider position per contact); a run that fails
        raises SimulationError as :meth:`run` would.
        """
        n, nc = self.plant.n_dof, len(self.contacts)
        law_state = np.array(law_state, dtype=float)
        x0 = np.asarray(x0, dtype=float)
        v0 = np.asarray(v0, dtype=float)
        slider = np.asarray(slider_position, dtype=float)
        if (
            law_state.shape != self.initial_law_state.shape
            or x0.shape != (n,)
            or v0.shape != (n,)
            or slider.shape != (nc,)
        ):
            raise ParameterError(
                f"final_state needs x0, v0 of shape ({n},), slider_position of shape ({nc},) "
                f"and law_state of shape {self.initial_law_state.shape}, got {x0.shape}, "
                f"{v0.shape}, {slider.shape} and {law_state.shape}"
            )
        if not np.isfinite(slider).all():
            raise ParameterError(f"slider_position must be finite, got {slider_position!r}")
        if not self._layout["python_laws"]:
            # the compiled path of final_states, one row
            rows = (x0[None].copy(), v0[None].copy(), slider[None].copy(), law_state[None])
            self._final_rows(*rows)
            return tuple(row[0] for row in rows)
        state, law_arrays = self._start(x0, v0, None, slider, law_state, checked=True)
        # nothing saved: the loop writes no output row when save_steps is empty
        status = self._execute(state, law_arrays, self._layout["no_outputs"])
        if status != compiled_kernel.STATUS_OK:
            # run again with every sample saved: the error carries what was computed
            self.run(x0, v0, slider_position=slider_position, law_state=law_state)
        y = state[0]
        sliders = _sliders(self, y, _contact_forces(self, y, state[1]))
        return y[:n].copy(), y[n : 2 * n].copy(), sliders, law_arrays[3]

    def final_states(self, x0, v0, slider_position, law_state) -> tuple:
        """:meth:`final_state` of many initial states (rows) at once, in one compiled call.

        Arrays shaped (m, n_dof), (m, n_dof), (m, n_contacts) and (m, *law_state shape);
        returns new arrays of the same shapes with the final states. The rows of a Monte Carlo
        over initial conditions, or the perturbed states of a finite-difference Jacobian. A
        failed run raises SimulationError as :meth:`run` would for its row.
        """
        n, nc = self.plant.n_dof, len(self.contacts)
        x0 = np.array(x0, dtype=float)
        v0 = np.array(v0, dtype=float)
        slider = np.array(slider_position, dtype=float)
        law_state = np.array(law_state, dtype=float)
        m = x0.shape[0] if x0.ndim == 2 else -1
        if (
            x0.shape != (m, n)
            or v0.shape != (m, n)
            or slider.shape != (m, nc)
            or law_state.shape != (m, *self.initial_law_state.shape)
        ):
            raise ParameterError(
                f"final_states needs rows of x0, v0 shaped (m, {n}), slider_position (m, {nc}) "
                f"and law_state (m, {', '.join(map(str, self.initial_law_state.shape))}), got "
                f"{x0.shape}, {v0.shape}, {slider.shape} and {law_state.shape}"
            )
        if not np.isfinite(slider).all():
            raise ParameterError("slider_position must be finite")
        if self._layout["python_laws"]:
            # a plain-Python law is sampled by this process between compiled stretches
            for r in range(m):
                x0[r], v0[r], slider[r], law_state[r] = self.final_state(
                    x0[r], v0[r], slider[r], law_state[r]
                )
            return x0, v0, slider, law_state
        self._final_rows(x0, v0, slider, law_state)
        return x0, v0, slider, law_state

    @property
    def compiled_loops(self):
        """(kernel module, problem) for the kernel's loops that run whole periods of this
        problem (``kernel.final_states``, ``kernel.march``, ``kernel.newton``: the steady
        state's), or None where a plain-Python law must be sampled by this process."""
        if self._layout["python_laws"]:
            return None
        return self.kernel, self._layout["problem"]

    # -- internals -------------------------------------------------------------------------
    def _final_rows(self, x0, v0, slider, law_state) -> None:
        """Run rows of validated initial states to the end in place (kernel.final_states);
        a failed row is run again with every sample saved, to raise its SimulationError."""
        start = (x0.copy(), v0.copy(), slider.copy(), law_state.copy())
        statuses = self.kernel.final_states(self._layout["problem"], x0, v0, slider, law_state)
        failed = np.flatnonzero(statuses != compiled_kernel.STATUS_OK)
        if failed.size:
            # run the first failed row again with every sample saved: the error carries it
            r = failed[0]
            self.run(start[0][r], start[1][r], slider_position=start[2][r], law_state=start[3][r])

    @functools.cached_property
    def _layout(self) -> dict:
        """What every run starts from: the state vector at rest with the exosystem at t = 0,
        the Jenkins and Coulomb contact indices, whether any law is plain Python."""
        packed = self.packed
        y0 = np.zeros(packed.ny)
        for i in range(packed.harmonic_omegas.size):
            y0[packed.offset_w + 2 * i] = 1.0
        for j in range(packed.n_series):
            y0[packed.offset_w + 2 * packed.harmonic_omegas.size + 2 * j] = packed.series_values[
                0, j
            ]
        is_jenkins = np.array([isinstance(c, Jenkins) for c in self.contacts], dtype=bool)
        kt = packed.tangential_stiffness
        no_outputs = _outputs(np.zeros(0, dtype=np.int64), self.plant.n_dof, len(self.contacts))
        return {
            "y0": y0,
            "jenkins": np.flatnonzero(is_jenkins),
            "coulomb": np.flatnonzero(~is_jenkins),
            "python_laws": any(law.kind == KIND_PYTHON for law in self.laws),
            # each plain-Python law's state size (entries of its law_state row)
            "python_state_sizes": [
                np.asarray(law.initial_state(), dtype=float).size if law.kind == KIND_PYTHON else 0
                for law in self.laws
            ],
            # the exact method's force rows are indexed by the stuck flags as bits
            "mode_bits": 1 << np.arange(len(self.contacts)),
            # slider s = u - f / kt (kt = inf: a Coulomb contact, s = u)
            "slider_divisor": np.where(kt > 0, kt, np.inf),
            # the Jenkins contacts' spring-force entries of the state vector and stiffnesses
            "jenkins_rows": packed.offset_g + np.flatnonzero(is_jenkins),
            "jenkins_stiffness": kt[is_jenkins],
            # output arrays of a run that saves nothing (final_state): never written
            "no_outputs": no_outputs,
            # what kernel.final_states and kernel.march run
            "problem": (
                METHODS[self.method],
                self.n_steps,
                self.dt,
                self.system,
                (self.kinds, self.every, self.law_parameters),
                y0,
                no_outputs,
            ),
        }

    def _law_state(self, given) -> np.ndarray:
        law_state = self.initial_law_state.copy()
        if given is not None:
            given = np.array(given, dtype=float)
            if given.shape != law_state.shape or not np.all(np.isfinite(given)):
                raise ParameterError(
                    f"law_state must be a finite array of shape {law_state.shape} (as in "
                    f"final_state['law_state']), got shape {given.shape}"
                )
            law_state[:] = given
        return law_state

    def _start(self, x0, v0, initial_state, slider, law_state, checked=False) -> tuple:
        """Kernel state and law arrays at t = 0 (``checked``: slider already validated)."""
        packed, contacts = self.packed, self.contacts
        n, nc = self.plant.n_dof, len(contacts)
        y = self._layout["y0"].copy()  # exosystem at t = 0 (support position included)
        y[:n] = x0
        y[n : 2 * n] = v0
        stuck = np.zeros(nc, dtype=np.int64)
        sigma = np.ones(nc)
        normal = np.zeros(nc)
        if initial_state is not None:
            try:
                y[:] = initial_state["y"]
                stuck[:] = initial_state["stuck"]
                sigma[:] = initial_state["sigma"]
                normal[:] = initial_state["normal"]
                law_state[:] = initial_state["law_state"]
            except (KeyError, ValueError) as error:
                raise ParameterError(
                    f"initial_state must be the final_state of a run of the same problem: {error}"
                ) from None
        else:
            if slider is not None and not checked:
                slider = _initial_vector("slider_position", slider, nc)
            layout = self._layout
            jenkins, coulomb = layout["jenkins"], layout["coulomb"]
            if jenkins.size:
                stuck[jenkins] = 1
                s0 = packed.deformation_rows[jenkins] @ y if slider is None else slider[jenkins]
                y[layout["jenkins_rows"]] = layout["jenkins_stiffness"] * s0
            if coulomb.size:
                rate = packed.rate_rows[coulomb] @ y
                sigma[coulomb] = np.where(rate < 0.0, -1.0, 1.0)
                stuck[coulomb] = rate == 0.0
        state = (
            y,
            stuck,
            sigma,
            normal,
            np.zeros(2 + nc),
            np.zeros((nc, compiled_kernel.N_CONTACT_STATS)),
            # the largest |x| and |v| so far: the start's, then the step ends' (until
            # session 22 only step ends: a free decay's peak x0 was left out)
            np.abs(np.column_stack((y[:n], y[n : 2 * n]))),
            np.zeros(compiled_kernel.N_COUNTERS, dtype=np.int64),
        )
        law_arrays = (
            self.kinds,
            self.every,
            self.law_parameters,
            law_state,
            np.zeros(nc),
            np.zeros(nc, dtype=np.int64),
            np.zeros((nc, 8)),
        )
        return state, law_arrays

    def _execute(self, state, law_arrays, outputs) -> int:
        """Run the compiled loop, sampling plain-Python laws where it asks; the status."""
        counters = state[7]
        kinds, every, _, law_state, external_normal, external_ready, observation = law_arrays
        system = self.system
        method_code = METHODS[self.method]
        while True:
            # the plain-Python path keeps the compiled path's IEEE arithmetic (numba's
            # error_model="numpy": inf and NaN, no warnings; an overflowing ratio to a tiny
            # slip limit is a decision, not an error)
            with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                status = self.kernel.run(
                    method_code, self.n_steps, self.dt, system, state, law_arrays, outputs
                )
            if status != compiled_kernel.STATUS_NEEDS_LAW:
                return status
            k = int(counters[compiled_kernel.C_STEP])
            for c in range(len(self.laws)):
                if kinds[c] == KIND_PYTHON and k % every[c] == 0:
                    observed = Observation.from_array(observation[c])
                    # a Python law's state lives in its row of law_state, as a compiled
                    # law's does: it is carried from run to run (final_state, shooting)
                    # (a law without state may return any state, None say: it is not kept)
                    size = self._layout["python_state_sizes"][c]
                    value, new = self.laws[c].step(observed, law_state[c, :size].copy())
                    if size:
                        new = np.asarray(new, dtype=float).reshape(-1)
                        if new.size != size:
                            raise ParameterError(
                                f"law[{c}] ({type(self.laws[c]).__name__}).step returned a "
                                f"state of {new.size} values; its initial_state() has {size}"
                            )
                        law_state[c, :size] = new
                    external_normal[c] = float(value)
                    external_ready[c] = 1

    def _finish(self, state, law_arrays, outputs, status) -> SimulationResult:
        """The result record; raises SimulationError (result attached) on a failed run."""
        counters = state[7]
        nc = len(self.contacts)
        done = int(counters[compiled_kernel.C_SAVE])
        result = _unpack(self, outputs[0], outputs, done, state, law_arrays[3], status)
        if status != compiled_kernel.STATUS_OK:
            k = int(counters[compiled_kernel.C_STEP])
            observation = law_arrays[6]
            detail = compiled_kernel.STATUS_MESSAGES.get(status, f"status {status}")
            if status == compiled_kernel.STATUS_BAD_LAW_OUTPUT:
                bad = [
                    c
                    for c in range(nc)
                    if not (observation[c, 4] >= 0.0 and np.isfinite(observation[c, 4]))
                ]
                c = bad[0] if bad else 0
                detail += (
                    f": law[{c}] ({type(self.laws[c]).__name__}) returned "
                    f"{float(observation[c, 4])!r} N; normal forces must be finite and >= 0"
                )
            error = SimulationError(
                f"simulation stopped at t = {k * self.dt!r} s (step {k} of {self.n_steps}): "
                f"{detail}. The samples computed so far are in the exception's .result"
            )
            error.result = result
            raise error
        return result


def _outputs(save_steps, n, nc) -> tuple:
    """Output arrays for the saved steps; every row the loop reaches is written, and a result
    holds views of them (energy terms one per row, so that each is contiguous)."""
    n_save = save_steps.size
    return (
        save_steps,
        np.empty(n_save),
        np.empty((n_save, n)),
        np.empty((n_save, n)),
        np.empty((n_save, nc)),
        np.empty((n_save, nc)),
        np.empty((n_save, nc), dtype=bool),
        np.empty((2 + nc, n_save)),
        np.empty(n_save),
        np.empty((n_save, nc)),
    )


def _contact_forces(prepared, y, stuck) -> np.ndarray:
    """Friction force of each contact in state y with stuck flags ``stuck``, N."""
    packed = prepared.packed
    if stuck.size and prepared.method == "exact":
        return packed.force_rows[int(stuck @ prepared._layout["mode_bits"])] @ y
    return np.array([_lu_force(packed, stuck, y, c) for c in range(stuck.size)])


def _sliders(prepared, y, forces) -> np.ndarray:
    """Slider position s = u - f / kt of each contact (u for a Coulomb contact), m."""
    return prepared.packed.deformation_rows @ y - forces / prepared._layout["slider_divisor"]


def _lu_force(packed, stuck, y, c) -> float:
    mask = int(sum(1 << d for d in range(stuck.size) if stuck[d] and packed.is_jenkins[d]))
    return float(packed.force_rows_zoh[mask][c] @ y)


#: a sampled excitation whose values on the step grid depart from its own samples by more
#: than this share of its largest magnitude is run with a FricdampWarning
RESAMPLING_TOLERANCE = 0.01


def _warn_if_resampled(excitation, dt: float, n_steps: int) -> None:
    """Warn where a ForceSeries or GroundAcceleration has samples between the steps that
    the grid's linear interpolation does not follow (a 50 Hz force sampled at 1 kHz and run
    at dt = 10 ms is zero at every step: the run would see no force at all)."""
    items = excitation if isinstance(excitation, (list, tuple)) else [excitation]
    end = n_steps * dt
    for item in items:
        if isinstance(item, ForceSeries):
            values, name = item.force, f"ForceSeries on dof {item.dof}"
        elif isinstance(item, GroundAcceleration):
            values, name = item.acceleration, "GroundAcceleration"
        else:
            continue
        inside = (item.time >= 0.0) & (item.time <= end)
        if not inside.any():
            continue
        times, samples = item.time[inside], values[inside]
        grid = np.arange(n_steps + 1) * dt
        followed = np.interp(times, grid, np.interp(grid, item.time, values, 0.0, 0.0))
        departure = np.abs(followed - samples)
        worst = int(np.argmax(departure))
        peak = float(np.abs(values).max())
        if peak > 0.0 and departure[worst] > RESAMPLING_TOLERANCE * peak:
            interval = float(np.min(np.diff(item.time))) if item.time.size > 1 else dt
            warnings.warn(
                f"the {name} has samples between the steps (its sample interval "
                f"{interval:.4g} s, dt = {dt:.4g} s): the excitation the run integrates, "
                f"linear between the steps, departs from it by up to "
                f"{departure[worst] / peak:.0%} of its peak (at t = {times[worst]:.6g} s); "
                "use a dt that divides the sample interval",
                FricdampWarning,
                stacklevel=4,  # fd.simulate's caller
            )


_PACK_CACHE: list[tuple[tuple, object]] = []
_PACK_CACHE_SIZE = 8


def _packed(plant, contacts, excitation, dt, n_steps, method):
    """pack(), reusing the matrices of a recent call on the very same objects.

    Repeated runs of one problem (the period maps of shooting, a sweep's Newton steps) would
    otherwise rebuild identical matrices each call. Entries match by object identity (the
    models are frozen) and by dt, n_steps and method; the cache keeps its objects alive, so an
    identity can not be reused by another object while its entry exists.
    """
    items = excitation if isinstance(excitation, (list, tuple)) else [excitation]
    key = (plant, tuple(contacts), tuple(items), dt, n_steps, method)
    for cached_key, packed in _PACK_CACHE:
        if (
            cached_key[3:] == key[3:]
            and cached_key[0] is plant
            and len(cached_key[1]) == len(key[1])
            and all(a is b for a, b in zip(cached_key[1], key[1], strict=True))
            and len(cached_key[2]) == len(key[2])
            and all(_same_matrices(a, b) for a, b in zip(cached_key[2], key[2], strict=True))
        ):
            if all(a is b for a, b in zip(cached_key[2], key[2], strict=True)):
                return packed
            # force series on the same dofs (or ground accelerations): same matrices, only
            # the samples differ
            series = split_excitation(items, ground_inertia(plant))[1]
            grid = np.arange(n_steps + 1) * dt
            values = np.column_stack([s.sample(grid) for s in series])
            return dataclasses.replace(packed, series_values=values)
    packed = _retuned(key) or pack(plant, contacts, excitation, dt, n_steps, method)
    _PACK_CACHE.insert(0, (key, packed))
    del _PACK_CACHE[_PACK_CACHE_SIZE:]
    return packed


def _retuned(key):
    """A cached problem that differs only in its harmonic frequencies (and so dt), retuned
    (see packing.retune); None if there is none."""
    plant, contacts, items, dt, n_steps, method = key
    if method != "exact" or not items or not all(type(item) is Harmonic for item in items):
        return None
    pattern = _frequency_pattern(items)
    for (c_plant, c_contacts, c_items, _, c_steps, c_method), packed in _PACK_CACHE:
        if (
            c_plant is plant
            and c_steps == n_steps
            and c_method == method
            and len(c_contacts) == len(contacts)
            and all(a is b for a, b in zip(c_contacts, contacts, strict=True))
            and len(c_items) == len(items)
            and all(type(item) is Harmonic for item in c_items)
            and all(
                (a.amplitude, a.phase, a.dof) == (b.amplitude, b.phase, b.dof)
                for a, b in zip(c_items, items, strict=True)
            )
            and _frequency_pattern(c_items) == pattern
        ):
            omegas = list(dict.fromkeys(item.omega for item in items))
            return retune(packed, omegas, dt)
    return None


def _frequency_pattern(items) -> tuple:
    """Which distinct frequency (in order of first appearance) each harmonic has."""
    distinct = list(dict.fromkeys(item.omega for item in items))
    return tuple(distinct.index(item.omega) for item in items)


def _same_matrices(cached, item) -> bool:
    """Whether two excitation items give the same step matrices (identical objects, or
    force series on the same dof, whose samples are not part of the matrices)."""
    if cached is item:
        return True
    if isinstance(cached, GroundAcceleration) and isinstance(item, GroundAcceleration):
        return True  # the same inertial force series on every dof
    return (
        isinstance(cached, ForceSeries) and isinstance(item, ForceSeries) and cached.dof == item.dof
    )


def _squeeze(array: np.ndarray) -> np.ndarray:
    return array[:, 0] if array.ndim == 2 and array.shape[1] == 1 else array


def _unpack(prepared, save_steps, outputs, done, state, law_state, status) -> SimulationResult:
    (_, time, x, v, force, normal, stuck, energy, stored, deformation) = outputs
    y, stuck_now, sigma, normal_now, _, contact_stats, dof_stats, counters = state
    packed, dt = prepared.packed, prepared.dt
    forces = _contact_forces(prepared, y, stuck_now)
    simulated = max(int(counters[0]) * dt, 1e-300)
    statistics = SimulationStatistics(
        max_abs_displacement=dof_stats[:, 0].copy(),
        max_abs_velocity=dof_stats[:, 1].copy(),
        # at most 1: the stuck time sums the pieces of the steps, a few ulps over the
        # duration where a contact never slips
        stuck_fraction=np.minimum(contact_stats[:, S_STUCK_TIME] / simulated, 1.0),
        stick_events=contact_stats[:, S_STICK_EVENTS].astype(np.int64),
        slip_events=contact_stats[:, S_SLIP_EVENTS].astype(np.int64),
        max_abs_friction_force=contact_stats[:, S_MAX_FORCE].copy(),
        sliding_distance=contact_stats[:, S_SLIDING_DISTANCE].copy(),
        mode_changes=int(counters[C_EVENTS]),
        max_mode_changes_per_step=int(counters[C_MAX_EVENTS]),
        zeno_resolutions=int(counters[C_ZENO]),
    )
    parameters = {
        "plant": prepared.plant,
        "contacts": prepared.contacts,
        "laws": prepared.laws,
        "excitation": prepared.excitation,
        "dt": dt,
        "duration": prepared.duration,
        "method": prepared.method,
        "n_steps": prepared.n_steps,
        "saved_steps": save_steps[:done].copy(),
    }
    final_state = {
        "y": y.copy(),
        "stuck": stuck_now.copy(),
        "sigma": sigma.copy(),
        "normal": normal_now.copy(),
        "law_state": law_state.copy(),
        "time": int(counters[0]) * dt,
        # per contact at the end: deformation u (m), friction force f (N), slider s = u - f/kt
        "deformation": packed.deformation_rows @ y,
        "force": forces,
        "slider_position": _sliders(prepared, y, forces),
    }
    status_text = compiled_kernel.STATUS_MESSAGES.get(status, f"status {status}")
    return SimulationResult(
        time=time[:done],
        displacement=_squeeze(x[:done]),
        velocity=_squeeze(v[:done]),
        friction_force=_squeeze(force[:done]),
        deformation=_squeeze(deformation[:done]),
        normal_force=_squeeze(normal[:done]),
        sticking=_squeeze(stuck[:done]),
        input_work=energy[0, :done],
        viscous_dissipation=energy[1, :done],
        friction_dissipation=(
            energy[2, :done] if energy.shape[0] == 3 else np.ascontiguousarray(energy[2:, :done].T)
        ),
        stored_energy=stored[:done],
        statistics=statistics,
        parameters=parameters,
        final_state=final_state,
        status=status_text,
        version=__version__,
    )
