"""A rig on real I/O: any data-acquisition driver behind the :class:`~fricdamp.rig.Rig`
interface, paced by the wall clock.

The driver is any object with three methods (wrap the vendor's library in them):

* ``read_encoder() -> int``: the encoder's counts;
* ``read_analog(channel: str) -> float``: volts on channel ``"torque"`` or ``"load_cell"``;
* ``write_analog(channel: str, volts: float)``: the amplifier command on ``"command"``.

Volts become SI through :class:`Calibration` (gain and offset per channel).
"""

from __future__ import annotations

import time as wallclock
from dataclasses import dataclass

from .._validate import finite, positive
from ..errors import ParameterError
from .interface import SensorReading


@dataclass(frozen=True)
class Calibration:
    """Sensor scaling: value = gain * (volts - offset_volts). SI per volt."""

    torque_gain: float = 1.0  # N m / V
    torque_offset_volts: float = 0.0
    load_cell_gain: float = 1.0  # N / V
    load_cell_offset_volts: float = 0.0

    def __post_init__(self) -> None:
        for name in ("torque_gain", "load_cell_gain"):
            value = finite(name, getattr(self, name))
            if value == 0.0:
                raise ParameterError(f"{name} must be non-zero, got {value!r}")
        for name in ("torque_offset_volts", "load_cell_offset_volts"):
            finite(name, getattr(self, name))


class DaqRig:
    """A real rig: reads and writes through ``driver``, ``wait()`` paces to ``sample_rate``.

    ``wait()`` sleeps until shortly before the next tick and spins for the rest (sleep alone
    overshoots by ~0.1 ms on a general-purpose OS); a tick already missed is skipped, not
    caught up, and counted in ``missed_ticks``.
    """

    realtime = True

    def __init__(self, driver, *, sample_rate: float = 1000.0, calibration=None) -> None:
        for method in ("read_encoder", "read_analog", "write_analog"):
            if not callable(getattr(driver, method, None)):
                raise ParameterError(f"driver must have a {method}() method, got {driver!r}")
        self.driver = driver
        self.sample_period = 1.0 / positive("sample_rate", sample_rate)
        self.calibration = calibration or Calibration()
        self._start: float | None = None
        self._tick = 0
        self.missed_ticks = 0

    def read(self) -> SensorReading:
        """Sample the sensors now (time from the first read, s)."""
        now = wallclock.perf_counter()
        if self._start is None:
            self._start = now
        c = self.calibration
        torque = c.torque_gain * (self.driver.read_analog("torque") - c.torque_offset_volts)
        load = c.load_cell_gain * (self.driver.read_analog("load_cell") - c.load_cell_offset_volts)
        return SensorReading(
            time=now - self._start,
            encoder=int(self.driver.read_encoder()),
            torque=torque,
            load_cell=load,
        )

    def write(self, command: float) -> None:
        """Write the amplifier command, V."""
        self.driver.write_analog("command", float(command))

    def wait(self) -> None:
        """Block until the next tick of the sample clock."""
        if self._start is None:
            self._start = wallclock.perf_counter()
        self._tick += 1
        target = self._start + self._tick * self.sample_period
        now = wallclock.perf_counter()
        if now > target:  # overrun: skip to the next tick that is still ahead
            behind = int((now - target) / self.sample_period) + 1
            self.missed_ticks += behind
            self._tick += behind
            target = self._start + self._tick * self.sample_period
        spin = 2e-4
        if target - now > spin:
            wallclock.sleep(target - now - spin)
        while wallclock.perf_counter() < target:
            pass
