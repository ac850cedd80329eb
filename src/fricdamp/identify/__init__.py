"""Identification from measured data: readers and fits of the papers' parameters.

Readers: :func:`read_measurements` (CSV with units, HDF5, UFF 58). Fits: :func:`free_decay`,
:func:`friction_line`, :func:`jenkins_loop`, :func:`receptance`, :func:`transmissibility`.
FRFs from time records: :func:`stepped_sine`, :func:`h1`. Numerical against experimental:
:func:`compare_receptance` (frequency domain), :func:`compare_time_history` (a record against
the model driven by its own force, its normal force replayed with :func:`schedule_from`), and
:func:`fit_time_history` (model fields fitted to a record by simulating it),
:func:`fit_time_history_model` (to several records at once, each its own law and excitation);
:func:`fit_receptance_model` fits them to measured receptances or transmissibilities by
sweeping the model.
"""

from .fits import (
    FreeDecayFit,
    FrictionLineFit,
    JenkinsLoopFit,
    coulomb_viscous_decay,
    free_decay,
    friction_line,
    jenkins_loop,
    jenkins_response,
)
from .frf import (
    FirstHarmonic,
    FrfEstimate,
    ReceptanceComparison,
    ReceptanceFit,
    ReceptanceModelFit,
    ReceptanceTest,
    TransmissibilityFit,
    TransmissibilityTest,
    compare_receptance,
    fit_receptance_model,
    h1,
    receptance,
    stepped_sine,
    transmissibility,
)
from .readers import Measurements, read_measurements, write_csv
from .time_domain import (
    TimeHistoryComparison,
    TimeHistoryFit,
    TimeHistoryModelFit,
    TimeHistoryTest,
    compare_time_history,
    fit_time_history,
    fit_time_history_model,
    schedule_from,
)

__all__ = [
    "FirstHarmonic",
    "FreeDecayFit",
    "FrfEstimate",
    "FrictionLineFit",
    "JenkinsLoopFit",
    "Measurements",
    "ReceptanceComparison",
    "ReceptanceFit",
    "ReceptanceModelFit",
    "ReceptanceTest",
    "TimeHistoryComparison",
    "TimeHistoryFit",
    "TimeHistoryModelFit",
    "TimeHistoryTest",
    "TransmissibilityFit",
    "TransmissibilityTest",
    "compare_receptance",
    "compare_time_history",
    "fit_receptance_model",
    "fit_time_history",
    "fit_time_history_model",
    "coulomb_viscous_decay",
    "free_decay",
    "friction_line",
    "h1",
    "jenkins_loop",
    "jenkins_response",
    "read_measurements",
    "receptance",
    "schedule_from",
    "stepped_sine",
    "transmissibility",
    "write_csv",
]
