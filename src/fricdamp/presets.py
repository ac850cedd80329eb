"""Ready-made devices from the papers.

``vpda2010()``: the Variable Physical Damping Actuator of Laffranchi, Tsagarakis & Caldwell
(2010), Table 1 and spec/equations.md section 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ._validate import non_negative, positive
from .devices import AnalogSensor, Encoder, PiezoActuator
from .errors import ParameterError
from .models import Coulomb, Oscillator


@dataclass(frozen=True)
class Vpda:
    """A compliant rotary joint with a piezo-clamped friction damper (SI units).

    Equation of motion (sign convention of spec 5.1)::

        J theta'' + C theta' + K theta + (mu_d F_piezo + T_bearing) sgn(theta') = T_ext

    with exact sticking. The torque sensor sits between the link and the joint and reads
    the joint torque K theta + C theta' + friction torque (= T_ext - J theta''); the ring load
    cell reads the piezo force F_piezo.

    Parameters
    ----------
    inertia : float
        Link inertia J, kg m^2.
    stiffness : float
        Torsion spring K, N m/rad (0 = spring removed).
    damping : float
        Viscous damping C of the assembly, N m s/rad.
    friction_coefficient : float
        Equivalent friction coefficient mu_d, m (friction torque per newton of normal force).
    bearing_friction_torque : float
        Coulomb friction torque of the bearings, N m (not in the paper's model; it blames
        the bearings for the link stopping after about 0.8 s).
    stop_angle : float or None
        Mechanical stops at +-stop_angle, rad (+-18 degrees); ``None`` = no stops.
    stop_restitution : float
        Coefficient of restitution at the stops (0 = the pin absorbs the impact).
    sample_rate : float
        Rate of the sensors and the controller, Hz.
    piezo, encoder, torque_sensor, load_cell
        The devices (see :mod:`fricdamp.devices`); noise levels are guesses (G).
    """

    inertia: float = 0.0342
    stiffness: float = 9.11
    damping: float = 0.12
    friction_coefficient: float = 3.3e-3
    bearing_friction_torque: float = 0.0
    stop_angle: float | None = math.radians(18.0)
    stop_restitution: float = 0.0
    sample_rate: float = 1000.0
    piezo: PiezoActuator = field(default_factory=PiezoActuator)
    encoder: Encoder = field(default_factory=Encoder)
    torque_sensor: AnalogSensor = field(default_factory=lambda: AnalogSensor(noise=0.005))
    load_cell: AnalogSensor = field(default_factory=lambda: AnalogSensor(noise=0.3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", positive("inertia", self.inertia))
        for name in ("stiffness", "damping", "bearing_friction_torque"):
            object.__setattr__(self, name, non_negative(name, getattr(self, name)))
        object.__setattr__(
            self,
            "friction_coefficient",
            positive("friction_coefficient", self.friction_coefficient),
        )
        if self.stop_angle is not None:
            object.__setattr__(self, "stop_angle", positive("stop_angle", self.stop_angle))
        restitution = non_negative("stop_restitution", self.stop_restitution)
        if restitution > 1.0:
            raise ParameterError(f"stop_restitution must be in [0, 1], got {restitution!r}")
        object.__setattr__(self, "stop_restitution", restitution)
        object.__setattr__(self, "sample_rate", positive("sample_rate", self.sample_rate))
        for name, kind in (
            ("piezo", PiezoActuator),
            ("encoder", Encoder),
            ("torque_sensor", AnalogSensor),
            ("load_cell", AnalogSensor),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ParameterError(
                    f"{name} must be a {kind.__name__}, got {getattr(self, name)!r}"
                )

    @property
    def plant(self) -> Oscillator:
        """The joint as a rotary :class:`Oscillator`."""
        return Oscillator.rotary(self.inertia, self.stiffness, self.damping)

    @property
    def contact(self) -> Coulomb:
        """The piezo-clamped contact (rigid Coulomb slider, torque = mu_d N)."""
        return Coulomb(self.friction_coefficient)

    @property
    def critical_damping(self) -> float:
        """2 sqrt(K J), N m s/rad (0 without the spring)."""
        return 2.0 * math.sqrt(self.stiffness * self.inertia)

    @property
    def natural_frequency(self) -> float:
        """sqrt(K / J), rad/s."""
        return math.sqrt(self.stiffness / self.inertia)

    @property
    def damping_ratio(self) -> float:
        """Natural damping ratio C / (2 sqrt(K J)) (inf without the spring)."""
        return self.damping / self.critical_damping if self.stiffness > 0 else math.inf

    def without_spring(self) -> Vpda:
        """The same joint with the torsion spring removed (and so no stops)."""
        return replace(self, stiffness=0.0, stop_angle=None)


def vpda2010(**changes) -> Vpda:
    """The VPDA of Laffranchi et al. 2010 (Table 1), with keyword changes to any field.

    Example: ``vpda2010(bearing_friction_torque=0.04).without_spring()``.
    """
    unknown = set(changes) - set(Vpda.__dataclass_fields__)
    if unknown:
        raise ParameterError(
            f"unknown Vpda field(s) {sorted(unknown)}; known: {sorted(Vpda.__dataclass_fields__)}"
        )
    return Vpda(**changes)
