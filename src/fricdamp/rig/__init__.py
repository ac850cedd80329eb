"""Run controllers against a simulated or a real test rig.

A rig is anything with the :class:`Rig` methods: ``read()`` the sensors, ``write()`` the
actuator command, ``wait()`` until the next sample. :class:`SimulatedRig` implements it on
the exact simulator; a real rig implements the same three methods on its I/O driver, and
:func:`run_loop` runs the same controller on either, logging every sample.
"""

from .hardware import Calibration, DaqRig
from .interface import Rig, SensorReading
from .runner import LoopLog, TimingStatistics, read_log, run_loop
from .simulated import SimulatedRig

__all__ = [
    "Calibration",
    "DaqRig",
    "LoopLog",
    "Rig",
    "SensorReading",
    "SimulatedRig",
    "TimingStatistics",
    "read_log",
    "run_loop",
]
