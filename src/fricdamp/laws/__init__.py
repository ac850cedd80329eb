"""Control laws that set a contact's normal force from what sensors would measure."""

from .base import (
    OBSERVATION_FIELDS,
    CompiledLaw,
    Law,
    Observation,
    Passive,
)

#: Registry of law names for configs and the command line.
REGISTRY: dict[str, type[Law]] = {"passive": Passive}

__all__ = ["OBSERVATION_FIELDS", "REGISTRY", "CompiledLaw", "Law", "Observation", "Passive"]
