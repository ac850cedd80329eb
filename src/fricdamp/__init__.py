"""fricdamp: exact, fast simulation of structures with semi-active friction dampers.

Quick start::

    import fricdamp as fd
    plant = fd.Oscillator(mass=1.0, stiffness=(2 * 3.14159) ** 2, damping=0.1)
    result = fd.simulate(plant, fd.Coulomb(friction_coefficient=0.5),
                         fd.laws.Passive(normal_force=1.0), fd.Harmonic(1.0, 3.14159),
                         dt=0.01, duration=10.0)
"""

__version__ = "0.1.0"

from . import analysis, export, identify, laws, presets  # noqa: E402
from .analysis import (  # noqa: E402
    FrequencySweep,
    Optimisation,
    ParameterStudy,
    SteadyState,
    TimeHistoryStudy,
    frequency_sweep,
    optimise,
    parameter_study,
    steady_state,
    time_history_study,
)
from .errors import FricdampError, FricdampWarning, ParameterError, SimulationError  # noqa: E402
from .identify import read_measurements  # noqa: E402
from .models import (  # noqa: E402
    GROUND,
    BaseMotion,
    Chain,
    Coulomb,
    ForceSeries,
    GroundAcceleration,
    Harmonic,
    Jenkins,
    Oscillator,
    Structure,
    craig_bampton,
)
from .sim import SimulationResult, SimulationStatistics, simulate  # noqa: E402

__all__ = [
    "GROUND",
    "BaseMotion",
    "Chain",
    "Coulomb",
    "ForceSeries",
    "GroundAcceleration",
    "FrequencySweep",
    "FricdampError",
    "FricdampWarning",
    "Harmonic",
    "Jenkins",
    "Oscillator",
    "ParameterError",
    "ParameterStudy",
    "SimulationError",
    "SimulationResult",
    "SimulationStatistics",
    "SteadyState",
    "Structure",
    "TimeHistoryStudy",
    "__version__",
    "analysis",
    "craig_bampton",
    "export",
    "identify",
    "laws",
    "presets",
    "read_measurements",
    "frequency_sweep",
    "parameter_study",
    "optimise",
    "Optimisation",
    "simulate",
    "steady_state",
    "time_history_study",
]
