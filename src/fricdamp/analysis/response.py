"""Quantities derived from a simulation's saved samples: the absolute acceleration."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..models import GROUND, BaseMotion, ForceSeries, GroundAcceleration, Harmonic
from ..sim.result import model_of


def absolute_acceleration(result) -> np.ndarray:
    """Absolute acceleration of every dof at the saved samples, m/s^2 (rad/s^2 for a rotary
    joint): shape (samples,) for one dof, else (samples, dofs).

    From Newton's law at each sample, M a = F(t) - K x - C x' - B f, with F the harmonic and
    sampled forces, f the contacts' friction forces (-f on a contact's dof, +f on its other
    dof) and the springs and dashpots to the support stretched by the support's motion:
    under a GroundAcceleration (x relative to the ground) the inertial forces -M r a_g and
    the ground's acceleration cancel, so this is x'' + r a_g (r the plant's
    ground_influence), what an accelerometer on the
    structure reads; under a BaseMotion (x absolute) the support's y, y' enter the ground
    elements. A sample at a stick-slip instant takes the friction force saved there.
    """
    plant, contacts = model_of(result, "plant"), model_of(result, "contacts")
    excitation = model_of(result, "excitation")
    items = list(excitation) if isinstance(excitation, (list, tuple)) else [excitation]
    n = plant.n_dof
    t = result.time
    x = result.displacement.reshape(t.size, n)
    v = result.velocity.reshape(t.size, n)
    force = -x @ plant.stiffness_matrix().T - v @ plant.damping_matrix().T
    for item in items:
        if isinstance(item, Harmonic):
            force[:, item.dof] += item.amplitude * np.cos(item.omega * t + item.phase)
        elif isinstance(item, ForceSeries):
            force[:, item.dof] += item.sample(t)
        elif isinstance(item, BaseMotion):
            y = item.amplitude * np.cos(item.omega * t + item.phase)
            dy = -item.amplitude * item.omega * np.sin(item.omega * t + item.phase)
            # the springs and dashpots to the support stretched by r y (Structure docs)
            influence = np.asarray(plant.ground_influence, dtype=float)
            force += np.outer(y, plant.stiffness_matrix() @ influence)
            force += np.outer(dy, plant.damping_matrix() @ influence)
        elif not (item is None or isinstance(item, GroundAcceleration)):
            raise ParameterError(f"unknown excitation in the result: {item!r}")
    friction = np.asarray(result.friction_force).reshape(t.size, len(contacts))
    for c, contact in enumerate(contacts):
        force[:, contact.dof] -= friction[:, c]
        if contact.other_dof is not None and contact.other_dof != GROUND:
            force[:, contact.other_dof] += friction[:, c]
    acceleration = np.linalg.solve(plant.mass_matrix(), force.T).T
    return acceleration[:, 0] if n == 1 else acceleration
