"""The hardware rig with a driver backed by the simulated rig: the same controller runs on
it, the calibration turns volts into SI, and the wall clock paces the loop."""

import numpy as np
import pytest

from fricdamp.errors import ParameterError
from fricdamp.laws.laffranchi import VpdaController
from fricdamp.presets import vpda2010
from fricdamp.rig import Calibration, DaqRig, SimulatedRig, run_loop


class SimulatedDriver:
    """A 'DAQ card' whose physics is the simulated rig: volts out of the sensors, a command
    in, the model advanced by one sample at the first read after a write."""

    def __init__(self, rig, calibration):
        self.rig, self.calibration = rig, calibration
        self.reading = rig.read()
        self.pending = False

    def _refresh(self):
        if self.pending:
            self.rig.wait()
            self.reading = self.rig.read()
            self.pending = False

    def read_encoder(self):
        self._refresh()
        return self.reading.encoder

    def read_analog(self, channel):
        self._refresh()
        c = self.calibration
        if channel == "torque":
            return self.reading.torque / c.torque_gain + c.torque_offset_volts
        return self.reading.load_cell / c.load_cell_gain + c.load_cell_offset_volts

    def write_analog(self, channel, volts):
        assert channel == "command"
        self.rig.write(volts)
        self.pending = True


def test_same_controller_on_the_daq_rig_gives_the_simulated_result():
    device = vpda2010(stop_angle=None)
    calibration = Calibration()  # volts = SI: the two loops see identical numbers
    controller = VpdaController(device, target=0.4)
    direct = run_loop(SimulatedRig(device, initial_angle=0.3, seed=2), controller, 0.2)
    driver = SimulatedDriver(SimulatedRig(device, initial_angle=0.3, seed=2), calibration)
    paced = run_loop(DaqRig(driver, calibration=calibration), controller, 0.2)
    for name in ("encoder", "torque", "load_cell", "command"):
        np.testing.assert_array_equal(paced[name], direct[name])
    timing = paced.timing
    assert timing.realtime
    # paced by the wall clock: never faster than the period (unpaced, a sample takes tens of
    # microseconds); no upper bound, which a loaded machine would break
    assert timing.achieved_period >= 0.95e-3


def test_driver_without_the_methods_is_refused():
    with pytest.raises(ParameterError, match="read_encoder"):
        DaqRig(object())
    with pytest.raises(ParameterError, match="non-zero"):
        Calibration(torque_gain=0.0)


def test_calibration_turns_volts_into_si():
    class Fixed:
        def read_encoder(self):
            return 2100

        def read_analog(self, channel):
            return {"torque": 1.6, "load_cell": 2.5}[channel]

        def write_analog(self, channel, volts):
            self.written = (channel, volts)

    driver = Fixed()
    rig = DaqRig(driver, calibration=Calibration(2.0, 0.1, 50.0, 0.5))
    reading = rig.read()
    assert reading.torque == pytest.approx(3.0) and reading.load_cell == pytest.approx(100.0)
    assert reading.encoder == 2100
    rig.write(12.5)
    assert driver.written == ("command", 12.5)
