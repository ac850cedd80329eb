"""Control laws that set a contact's normal force from what sensors would measure."""

from .base import (
    OBSERVATION_FIELDS,
    CompiledLaw,
    Law,
    Observation,
    Passive,
    Schedule,
)
from .coelho import (
    BoundaryLayer,
    PeakOptimal,
    PredictiveBoundaryLayer,
    SemiActiveLaw,
    SmartSpring,
)

#: Registry of law names for configs and the command line ("schedule": a config builds it
#: from a normal-force record file, see fricdamp.identify.schedule_from).
REGISTRY: dict[str, type[Law]] = {
    "passive": Passive,
    "case-a": PeakOptimal,
    "case-b": SmartSpring,
    "case-c": BoundaryLayer,
    "case-d": PredictiveBoundaryLayer,
    "schedule": Schedule,
}

__all__ = [
    "OBSERVATION_FIELDS",
    "REGISTRY",
    "BoundaryLayer",
    "CompiledLaw",
    "Law",
    "Observation",
    "Passive",
    "PeakOptimal",
    "PredictiveBoundaryLayer",
    "Schedule",
    "SemiActiveLaw",
    "SmartSpring",
]
