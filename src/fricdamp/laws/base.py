"""The control-law interface.

A law sets the normal force of one contact. It is sampled every ``sample_period`` seconds
(an integer multiple of the simulation step; ``None`` = every step) and its command is held
until the next sample (zero-order hold). What it sees is an :class:`Observation`; its memory
is an explicit state array that the engine carries, so a law is a pure function
``step(observation, state) -> (normal_force, new_state)``.

Four kinds of law run in the engine:

* built-in laws (``Passive`` and later the semi-active laws) are compiled into the engine;
* :class:`CompiledLaw` wraps a user function written in the numba-compatible subset of Python
  (``function(parameters, state, observation) -> normal_force``, mutating ``state`` in place);
  it is compiled once per process and runs inside the compiled stepping loop;
* any subclass of :class:`Law` that overrides :meth:`Law.step` in plain Python: the engine
  stops the compiled loop at each of its samples and calls it (slower, fully general);
* a law exported as C code and compiled (:class:`fricdamp.export.ExportedLaw`): the
  compiled loop calls its C step function through the address in its parameters.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validate import non_negative, positive
from ..errors import ParameterError

#: Index of each quantity in the observation array given to compiled laws.
OBSERVATION_FIELDS = (
    "time",  # s
    "deformation",  # contact deformation u = x[dof] - x[other], m
    "deformation_rate",  # du/dt, m/s
    "friction_force",  # friction force f of the contact (resists positive u'), N
    "normal_force",  # normal force currently applied, N
    "displacement",  # displacement of the contact's dof, m
    "velocity",  # velocity of the contact's dof, m/s
)
OBS_TIME, OBS_DEFORMATION, OBS_RATE, OBS_FRICTION, OBS_NORMAL, OBS_DISPLACEMENT, OBS_VELOCITY = (
    range(len(OBSERVATION_FIELDS))
)

#: Kind codes of laws run inside the compiled loop (see fricdamp.sim.law_kernels).
KIND_PYTHON = -1
KIND_USER_COMPILED = -2
KIND_PASSIVE = 0
KIND_SCHEDULE = 5
KIND_EXPORTED_C = 6  # a C step function's address in parameters[0] (fricdamp.export)


@dataclass(frozen=True)
class Observation:
    """What a sensor on one contact would see at a law sample (SI units)."""

    time: float
    deformation: float
    deformation_rate: float
    friction_force: float
    normal_force: float
    displacement: float
    velocity: float

    @classmethod
    def from_array(cls, values: np.ndarray) -> Observation:
        """Build from an array laid out as :data:`OBSERVATION_FIELDS`."""
        return cls(*(float(v) for v in values[: len(OBSERVATION_FIELDS)]))


class Law:
    """Base class of control laws; subclass and override :meth:`step` for a Python law.

    Attributes
    ----------
    sample_period : float or None
        Sample period, s; ``None`` samples every simulation step.
    """

    kind: int = KIND_PYTHON
    sample_period: float | None = None
    #: a constant law (its command never changes) is sampled only at t = 0
    constant: bool = False
    #: False for a law whose state never repeats (a schedule plays its table once): steady
    #: states, sweeps and modes refuse it
    periodic: bool = True
    #: indices of the state entries that vary continuously (shooting perturbs only these);
    #: None means all
    continuous_state: tuple[int, ...] | None = None
    #: indices of the other entries the law reads (discrete memory such as a peak detector's
    #: direction: a periodic orbit needs them periodic too); None means all the others.
    #: Entries in neither are overwritten before they are read.
    discrete_state: tuple[int, ...] | None = None

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        """Parameter array handed to the compiled law function.

        ``contact`` is the contact the law drives and ``period`` its sample period (s); laws
        whose defaults depend on them (such as the optimal gain kt / (2 mu)) use them.
        """
        return np.zeros(0)

    def initial_state(self) -> np.ndarray:
        """Initial value of the law's state: a 1-D array of floats.

        The engine keeps it in the law's row of ``law_state`` and carries it from run to run
        (``final_state["law_state"]``, ``initial_state=``, shooting), for Python laws as for
        compiled ones.
        """
        return np.zeros(0)

    def step(self, observation: Observation, state: np.ndarray) -> tuple[float, np.ndarray]:
        """Return (normal force in N, new state) for one sample; the new state has the size
        of ``initial_state()``."""
        raise NotImplementedError(f"{type(self).__name__} must implement step(observation, state)")


@dataclass(frozen=True)
class Passive(Law):
    """Constant normal force (a passive friction damper).

    Parameters
    ----------
    normal_force : float
        Normal force, N, >= 0.
    """

    normal_force: float
    sample_period: float | None = None
    kind = KIND_PASSIVE
    constant = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "normal_force", non_negative("normal_force", self.normal_force))
        if self.sample_period is not None:
            object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        return np.array([self.normal_force])

    def step(self, observation: Observation, state: np.ndarray) -> tuple[float, np.ndarray]:
        return self.normal_force, state


@dataclass(frozen=True, eq=False)
class Schedule(Law):
    """Normal force played back from a table, compiled into the stepping loop: an open-loop
    profile, a measured normal force replayed, or an actuator model's output computed
    beforehand (the simulated VPDA rig's piezo force over each sample).

    Parameters
    ----------
    values : array of float
        Normal forces, N (finite, >= 0): ``values[k]`` from sample k (t = k T, T the sample
        period) to the next; the last value is held once the table ends.
    sample_period : float or None
        T, s (a multiple of the simulation's dt); None samples every step.

    The table is the law's state after the index of the next sample, ``[k, *values]``, so a
    run continued from a ``final_state`` goes on through the table where the last one
    stopped, and a prepared problem (:func:`fricdamp.sim.prepare`) plays another table of
    the same length when given ``law_state=[[0, *other_values]]``, without packing again.
    """

    values: np.ndarray
    sample_period: float | None = None
    kind = KIND_SCHEDULE
    periodic = False
    continuous_state = ()  # the index and the table: nothing for shooting to perturb

    def __post_init__(self) -> None:
        try:
            values = np.array(self.values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(
                f"values must be an array of normal forces in N, got {self.values!r}"
            ) from None
        if values.size == 0 or not np.all(np.isfinite(values)) or np.any(values < 0.0):
            raise ParameterError(
                "values must hold at least one normal force, each finite and >= 0 N, got "
                f"{values!r}"
            )
        values.flags.writeable = False
        object.__setattr__(self, "values", values)
        if self.sample_period is not None:
            object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        return np.array([float(self.values.size)])

    def initial_state(self) -> np.ndarray:
        return np.concatenate(([0.0], self.values))

    def step(self, observation: Observation, state: np.ndarray) -> tuple[float, np.ndarray]:
        """One sample evaluated outside a simulation: (normal force N, new state); the same
        code as the compiled loop runs (interpreted)."""
        from ..sim._jit import load_pure

        values = np.array([getattr(observation, name) for name in OBSERVATION_FIELDS])
        new_state = np.array(state, dtype=float)
        law = load_pure("law_kernels").builtin_law
        return float(law(self.kind, self.parameters(), new_state, values)), new_state


@dataclass(frozen=True, eq=False)
class CompiledLaw(Law):
    """A user law compiled into the stepping loop.

    Parameters
    ----------
    function : callable
        ``function(parameters, state, observation) -> normal_force`` in the numba-compatible
        subset of Python; it may update ``state`` in place. ``observation`` is laid out as
        :data:`OBSERVATION_FIELDS`.
    parameters_array : array
        Constant parameters handed to ``function``.
    state_array : array
        Initial state.
    sample_period : float or None
        As for :class:`Law`.
    """

    function: Callable[[np.ndarray, np.ndarray, np.ndarray], float]
    parameters_array: np.ndarray = None  # type: ignore[assignment]
    state_array: np.ndarray = None  # type: ignore[assignment]
    sample_period: float | None = None
    kind = KIND_USER_COMPILED

    def __post_init__(self) -> None:
        if not callable(self.function):
            raise TypeError(f"function must be callable, got {self.function!r}")
        for name in ("parameters_array", "state_array"):
            value = getattr(self, name)
            object.__setattr__(
                self,
                name,
                np.zeros(0) if value is None else np.array(value, dtype=float).reshape(-1),
            )
        if self.sample_period is not None:
            object.__setattr__(self, "sample_period", positive("sample_period", self.sample_period))

    def parameters(self, contact=None, period: float | None = None) -> np.ndarray:
        return self.parameters_array.copy()

    def initial_state(self) -> np.ndarray:
        return self.state_array.copy()

    def step(self, observation: Observation, state: np.ndarray) -> tuple[float, np.ndarray]:
        new_state = np.array(state, dtype=float)
        values = np.array([getattr(observation, f) for f in OBSERVATION_FIELDS])
        return float(self.function(self.parameters_array, new_state, values)), new_state
