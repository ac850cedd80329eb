"""The rig interface shared by simulated and real rigs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable


@dataclass(frozen=True)
class SensorReading:
    """One sample of the VPDA's sensors, as the controller sees them.

    time in s, encoder in counts, torque in N m (torque sensor), load_cell in N.
    """

    time: float
    encoder: int
    torque: float
    load_cell: float


@runtime_checkable
class Rig(Protocol):
    """What a controller loop needs from a rig."""

    #: sample period of the loop, s
    sample_period: float

    def read(self) -> SensorReading:
        """Sample all sensors now."""
        ...

    def write(self, command: float) -> None:
        """Set the actuator command (amplifier voltage, V); held until the next write."""
        ...

    def wait(self) -> None:
        """Block until the next sample instant (a simulated rig advances its model)."""
        ...
