"""Devices: actuators (piezo stacks) and sensors (encoder, analog sensors)."""

from .piezo import BoucWen, PiezoActuator
from .sensors import AnalogSensor, Encoder

__all__ = ["AnalogSensor", "BoucWen", "Encoder", "PiezoActuator"]
