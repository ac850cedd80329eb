"""Result records of simulations."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import partial_path
from .._records import unit as _unit


@dataclass(frozen=True)
class SimulationStatistics:
    """Statistics accumulated over every step (not only the saved ones).

    Per-dof arrays have one value per degree of freedom, per-contact arrays one per contact.
    """

    max_abs_displacement: np.ndarray = _unit("m", "largest |x| at step ends, per dof")
    max_abs_velocity: np.ndarray = _unit("m/s", "largest |v| at step ends, per dof")
    stuck_fraction: np.ndarray = _unit("1", "fraction of the duration spent stuck, per contact")
    stick_events: np.ndarray = _unit("1", "slip-to-stick changes, per contact")
    slip_events: np.ndarray = _unit("1", "stick-to-slip changes, per contact")
    max_abs_friction_force: np.ndarray = _unit("N", "largest |friction force|, per contact")
    sliding_distance: np.ndarray = _unit(
        "m",
        "total slip of each contact (a Jenkins slider's jump when its normal force drops "
        "below the holding force included)",
    )
    mode_changes: int = _unit("1", "mode changes located inside steps (exact method)")
    max_mode_changes_per_step: int = _unit("1", "most mode changes inside one step")
    zeno_resolutions: int = _unit("1", "accumulations of ever-shorter slips resolved to stick")


@dataclass(frozen=True)
class SimulationResult:
    """Time response of a friction-damped structure.

    Arrays have one row per saved sample. Per-dof fields are 1-D for a single degree of
    freedom, else (n_samples, n_dof); per-contact fields are 1-D for a single contact, else
    (n_samples, n_contacts). Energies are cumulative from t = 0 (J; N m rad for rotary).
    """

    time: np.ndarray = _unit("s")
    displacement: np.ndarray = _unit("m", "absolute displacement (rad for rotary)")
    velocity: np.ndarray = _unit("m/s")
    friction_force: np.ndarray = _unit(
        "N",
        "force of each contact resisting its positive deformation rate; it acts as -f on the dof",
    )
    deformation: np.ndarray = _unit(
        "m",
        "contact deformation u = x[dof] - x[other] (the support's position for ground contacts)",
    )
    normal_force: np.ndarray = _unit("N", "normal force held during the following step")
    sticking: np.ndarray = _unit("bool", "contact stuck at the sample")
    input_work: np.ndarray = _unit("J", "work done by the excitation since t = 0")
    viscous_dissipation: np.ndarray = _unit("J")
    friction_dissipation: np.ndarray = _unit("J", "per contact")
    stored_energy: np.ndarray = _unit("J", "kinetic + springs + contact springs")
    statistics: SimulationStatistics = _unit("", "accumulated over all steps")
    parameters: dict = _unit("", "what produced the result (models, laws, dt, method ...)")
    final_state: dict = _unit("", "engine state at the end, for continuing a run")
    status: str = _unit("", "'ok' or the reason the run stopped")
    version: str = _unit("", "fricdamp version")

    @property
    def total_friction_dissipation(self) -> np.ndarray:
        """Friction dissipation summed over contacts, J."""
        f = self.friction_dissipation
        return f if f.ndim == 1 else f.sum(axis=1)

    @property
    def energy_balance_residual(self) -> np.ndarray:
        """Change since the first sample of input - stored - viscous - friction, J.

        Zero for an exact balance. (Energy released by a law acting at t = 0 is already in
        the first sample's friction dissipation, hence the differences.)
        """

        def change(a: np.ndarray) -> np.ndarray:
            return a - a[0]

        return (
            change(self.input_work)
            - change(self.stored_energy)
            - change(self.viscous_dissipation)
            - change(self.total_friction_dissipation)
        )

    def save(self, path: str | Path) -> Path:
        """Save arrays and parameters to a compressed .npz file (atomically); returns the path."""
        import os

        path = Path(path)
        if not path.name.endswith(".npz"):
            path = path.with_name(path.name + ".npz")
        partial = partial_path(path, ".npz")
        arrays = {
            name: getattr(self, name)
            for name in (
                "time",
                "displacement",
                "velocity",
                "friction_force",
                "deformation",
                "normal_force",
                "sticking",
                "input_work",
                "viscous_dissipation",
                "friction_dissipation",
                "stored_energy",
            )
        }
        np.savez_compressed(
            partial,
            **arrays,
            parameters=np.array(repr(self.parameters)),
            status=np.array(self.status),
            version=np.array(self.version),
        )
        os.replace(partial, path)
        return path

    def plot(self, **kwargs):
        """Displacement, friction force and normal force against time (matplotlib Figure)."""
        from ..plotting import plot_time_response

        return plot_time_response(self, **kwargs)
