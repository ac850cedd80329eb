"""Result records of simulations."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import partial_path
from .._records import unit as _unit
from ..errors import ParameterError


@dataclass(frozen=True)
class SimulationStatistics:
    """Statistics accumulated over every step (not only the saved ones).

    Per-dof arrays have one value per degree of freedom, per-contact arrays one per contact.
    """

    max_abs_displacement: np.ndarray = _unit("m", "largest |x| at the start and step ends, per dof")
    max_abs_velocity: np.ndarray = _unit("m/s", "largest |v| at the start and step ends, per dof")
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
        """Save the record to a compressed .npz file (atomically; ``.npz`` added if missing);
        returns the path. Every array, the statistics, the final state (to continue the run
        in another process), status, version and the parameters: dt, duration, method,
        n_steps and saved_steps as values, the model objects (plant, contacts, laws,
        excitation) as their repr text, and of them what the loops need (see :meth:`load`),
        which reads it back."""
        import os

        path = Path(path)
        if not path.name.endswith(".npz"):
            path = path.with_name(path.name + ".npz")
        partial = partial_path(path, ".npz")
        arrays = {name: getattr(self, name) for name in ARRAYS}
        statistics = {
            f"statistics.{name}": np.asarray(getattr(self.statistics, name))
            for name in self.statistics.__dataclass_fields__
        }
        final = {f"final_state.{name}": np.asarray(v) for name, v in self.final_state.items()}
        values = {
            f"parameters.{name}": np.asarray(self.parameters[name])
            for name in (*SAVED_PARAMETERS, *MODEL_FIGURES)
            if name in self.parameters
        }
        # the model as text (a record read from a file already holds it so)
        model = self.parameters.get("model")
        if not isinstance(model, str):
            model = repr(
                {
                    name: repr(value)
                    for name, value in self.parameters.items()
                    if f"parameters.{name}" not in values
                }
            )
        # what a record's loops need of the model (hysteresis_loop): each contact's
        # tangential stiffness (NaN for a Coulomb contact), the forcing frequency
        contacts = self.parameters.get("contacts")
        if contacts is not None:
            values["parameters.tangential_stiffness"] = np.array(
                [getattr(item, "tangential_stiffness", np.nan) for item in contacts], dtype=float
            )
        excitation = self.parameters.get("excitation")
        items = excitation if isinstance(excitation, (list, tuple)) else [excitation]
        omegas = {getattr(item, "omega", None) for item in items}
        if len(omegas) == 1 and None not in omegas:
            values["parameters.forcing_omega"] = np.asarray(float(omegas.pop()))
        np.savez_compressed(
            partial,
            **arrays,
            **statistics,
            **final,
            **values,
            parameters=np.array(model),
            status=np.array(self.status),
            version=np.array(self.version),
        )
        os.replace(partial, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """A record written by :meth:`save`, every array, the statistics and the final state
        as they were (continue the run with ``simulate(..., initial_state=r.final_state)``).
        The model objects are not restored: ``parameters`` holds dt, duration, method,
        n_steps, saved_steps, each contact's ``tangential_stiffness`` (NaN for Coulomb) and
        the harmonic ``forcing_omega`` (rad/s, if one), ``model`` (the objects' repr text)
        and ``source`` (the file). ``hysteresis_loop`` works on it; what needs the model
        itself (``absolute_acceleration``) says so."""
        path = Path(path)
        if not path.name.endswith(".npz"):
            path = path.with_name(path.name + ".npz")  # as save names it
        try:
            archive = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise ParameterError(f"{path}: no such file") from None
        except (ValueError, OSError) as error:
            raise ParameterError(f"{path}: not an .npz record ({error})") from None
        with archive:
            names = set(archive.files)
            statistics_fields = SimulationStatistics.__dataclass_fields__
            missing = [n for n in ARRAYS if n not in names] + [
                f"statistics.{n}" for n in statistics_fields if f"statistics.{n}" not in names
            ]
            if missing:
                raise ParameterError(
                    f"{path}: not a whole simulation record (missing {missing[:4]}"
                    f"{' ...' if len(missing) > 4 else ''}); a record saved before "
                    "SimulationResult.load existed holds only the arrays: read it with numpy.load"
                )
            statistics = {}
            for name, item in statistics_fields.items():
                value = archive[f"statistics.{name}"]
                statistics[name] = int(value) if item.type == "int" else value
            final = {
                name.split(".", 1)[1]: _scalar(archive[name])
                for name in archive.files
                if name.startswith("final_state.")
            }
            parameters = {
                name.split(".", 1)[1]: _scalar(archive[name])
                for name in archive.files
                if name.startswith("parameters.")
            }
            parameters["model"] = str(archive["parameters"])
            parameters["source"] = str(path)
            return cls(
                **{name: archive[name] for name in ARRAYS},
                statistics=SimulationStatistics(**statistics),
                parameters=parameters,
                final_state=final,
                status=str(archive["status"]),
                version=str(archive["version"]),
            )

    def plot(self, **kwargs):
        """Displacement, friction force and normal force against time (matplotlib Figure)."""
        from ..plotting import plot_time_response

        return plot_time_response(self, **kwargs)


#: SimulationResult's arrays, one row per saved sample (what save writes and load reads)
ARRAYS = (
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
#: parameters saved as values (the rest, model objects, as their repr text)
SAVED_PARAMETERS = ("dt", "duration", "method", "n_steps", "saved_steps")
#: what save keeps of the model as values (the loops' needs), derived from the model
MODEL_FIGURES = ("tangential_stiffness", "forcing_omega")


def _scalar(value: np.ndarray):
    """A 0-d array read from an .npz as a Python scalar; others as they are."""
    return value.item() if value.ndim == 0 else value


def model_of(result, name: str):
    """``result.parameters[name]`` (plant, contacts, laws, excitation), or a clear error for
    a record read from a file, which carries the model only as text."""
    parameters = getattr(result, "parameters", None)
    if isinstance(parameters, dict) and name in parameters:
        return parameters[name]
    if isinstance(parameters, dict) and "source" in parameters:
        raise ParameterError(
            f"this result was read from {parameters['source']}, which keeps the model only as "
            f"text ({name} is not restored): run the simulation again for what needs the "
            f"{name}"
        )
    raise ParameterError(f"result must be a SimulationResult, got {type(result).__name__}")
