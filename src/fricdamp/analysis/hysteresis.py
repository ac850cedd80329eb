"""Force-deformation hysteresis loops of a contact over one cycle."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._records import unit as _unit
from .._validate import positive
from ..errors import ParameterError
from ..models import Jenkins
from ..sim.result import model_of


@dataclass(frozen=True)
class HysteresisLoop:
    """One cycle of a contact's friction force against its deformation (for a subharmonic
    steady state, the orbit's cycle of ``periods`` forcing periods)."""

    deformation: np.ndarray = _unit("m", "u over the cycle (first sample repeated at the end)")
    force: np.ndarray = _unit("N", "friction force f over the cycle")
    amplitude: float = _unit("m", "U = max |u| over the cycle")
    energy: float = _unit("J", "friction energy dissipated over the cycle (exact)")
    tangential_stiffness: float | None = _unit("N/m", "kt of a Jenkins contact, else None")
    periods: int = field(
        default=1,
        metadata={"unit": "1", "doc": "forcing periods the loop spans (n for an n-period orbit)"},
    )

    @property
    def normalised_deformation(self) -> np.ndarray:
        """u / U (the paper's Fig. 2 abscissa)."""
        return self.deformation / self.amplitude

    @property
    def normalised_force(self) -> np.ndarray:
        """f / (kt U) (the paper's Fig. 2 ordinate); needs a Jenkins contact."""
        if self.tangential_stiffness is None:
            raise ParameterError("normalised_force needs a Jenkins contact (kt)")
        return self.force / (self.tangential_stiffness * self.amplitude)

    @property
    def energy_ratio(self) -> float:
        """W / (kt U^2) per forcing period: 1 for the optimal Jenkins loop (case A), 0 for a
        stuck element."""
        if self.tangential_stiffness is None:
            raise ParameterError("energy_ratio needs a Jenkins contact (kt)")
        return self.energy / self.periods / (self.tangential_stiffness * self.amplitude**2)

    def equivalent_damping_ratio(self, stiffness: float, amplitude: float | None = None) -> float:
        """zeta_eq = W / (4 pi E_s), E_s = k X^2 / 2: the viscous damping ratio dissipating the
        same energy per forcing period (W: the loop's energy over its periods) at amplitude X
        (default the contact's U) on stiffness k (N/m)."""
        stiffness = positive("stiffness", stiffness)
        x = self.amplitude if amplitude is None else positive("amplitude", amplitude)
        return self.energy / self.periods / (4 * np.pi * 0.5 * stiffness * x * x)

    def plot(self, *, normalised: bool = True, axis=None, label: str | None = None):
        """The loop (normalised as in Coelho et al. Fig. 2 when kt is known)."""
        from ..plotting import plot_loop

        return plot_loop(self, normalised=normalised, axis=axis, label=label)


def _forcing_period(result) -> float:
    """2 pi / omega of a run whose excitation is harmonic at one frequency (s)."""
    if "excitation" not in result.parameters and "forcing_omega" in result.parameters:
        return 2.0 * np.pi / result.parameters["forcing_omega"]  # a record read from a file
    excitation = result.parameters.get("excitation")
    items = excitation if isinstance(excitation, (list, tuple)) else [excitation]
    omegas = {getattr(item, "omega", None) for item in items}
    if len(omegas) != 1 or None in omegas:
        raise ParameterError(
            "hysteresis_loop of a SimulationResult needs period= (s) unless the run's "
            f"excitation is harmonic at one frequency; it is {excitation!r}"
        )
    return 2.0 * np.pi / omegas.pop()


def hysteresis_loop(source, *, contact: int = 0, period: float | None = None) -> HysteresisLoop:
    """The last full cycle of contact ``contact`` in a SteadyState or SimulationResult.

    For a SimulationResult give ``period`` (s, a multiple of its sample spacing), or let
    a run under harmonic excitation of one frequency take its forcing period; a
    SteadyState uses its orbit (all of it for an orbit of several periods; the last
    period of an irregular response's window).
    """
    orbit = getattr(source, "orbit", source)
    time = orbit.time
    periods = 1
    if period is None and orbit is source:
        period = _forcing_period(orbit)
    if period is None:
        # the orbit's `order` periods (of an irregular response's window: the last one)
        count = (time.size - 1) * source.order // source.orbit_periods
        periods = source.order
    else:
        period = positive("period", period)
        spacing = time[1] - time[0]
        count = int(round(period / spacing))
        if count < 2 or abs(count * spacing - period) > 1e-9 * period or count >= time.size:
            raise ParameterError(
                f"period = {period:.9g} s must be a multiple of the sample spacing "
                f"{float(spacing):.9g} s and shorter than the record "
                f"({float(time[-1] - time[0]):.9g} s)"
            )
    if "contacts" in orbit.parameters:
        stiffnesses = [
            item.tangential_stiffness if isinstance(item, Jenkins) else None
            for item in orbit.parameters["contacts"]
        ]
    else:  # a record read from a file keeps the contacts' stiffnesses (NaN: Coulomb)
        stiffnesses = [
            None if np.isnan(k) else float(k)
            for k in np.atleast_1d(model_of(orbit, "tangential_stiffness"))
        ]
    if not 0 <= contact < len(stiffnesses):
        raise ParameterError(f"contact must be in [0, {len(stiffnesses)}), got {contact!r}")

    def column(a):
        return a if a.ndim == 1 else a[:, contact]

    u = column(orbit.deformation)[-count - 1 :]
    f = column(orbit.friction_force)[-count - 1 :]
    dissipated = column(orbit.friction_dissipation)
    energy = float(dissipated[-1] - dissipated[-count - 1])
    kt = stiffnesses[contact]
    amplitude = float(np.max(np.abs(u)))
    if amplitude == 0.0:
        raise ParameterError("the contact does not deform over the cycle (U = 0)")
    return HysteresisLoop(
        deformation=u.copy(),
        force=f.copy(),
        amplitude=amplitude,
        energy=energy,
        tangential_stiffness=kt,
        periods=periods,
    )
