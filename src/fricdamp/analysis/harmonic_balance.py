"""Multi-harmonic balance for passive Jenkins dampers: the frequency-domain method of the
turbomachinery friction-damping literature, beside the exact time-domain steady state.

The response is sought as a truncated Fourier series x(t) = a_0 + sum_k (a_k cos k w t +
b_k sin k w t), k = 1..H. The linear structure is balanced harmonic by harmonic; the
contacts' friction forces are computed in the time domain from the series and projected
back onto the harmonics (alternating frequency-time, AFT: Cameron and Griffin 1989), here
without sampling error: each Jenkins element's hysteresis loop under the truncated
series is resolved exactly (its stick-slip transitions located on the series) and the
force's Fourier coefficients are integrated in closed form, with their exact Jacobian (the
analytical friction elements of Petrov and Ewins 2003; sim.aft). So the balance is the
Galerkin solution of the H harmonics to rounding, and its residual is smooth except where
the loop's pattern of stick and slip phases changes (a slip phase appearing or vanishing:
there the Jacobian jumps, a corner of a response curve). Newton's method is MINPACK's
hybrj through scipy.optimize.root.

It approximates what :func:`fricdamp.steady_state` solves exactly: with one harmonic it is
the describing-function (equivalent stiffness and damping) solution of Griffin (1980); the
truncation error falls as harmonics are added. Constant normal forces only (the laws of
cases A-D change the normal force within the cycle from a memory, which the exact
solver handles); a harmonic force or a harmonic support motion (as frequency_sweep's
force_amplitude and base_amplitude).

References: J. H. Griffin, J. Eng. Power 102 (1980) 329-333; T. M. Cameron and J. H.
Griffin, J. Appl. Mech. 56 (1989) 149-154; E. P. Petrov and D. J. Ewins, J. Turbomach.
125 (2003) 364-371.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import root

from .. import __version__
from .._records import unit as _unit
from .._validate import array_1d, dof_index, positive
from ..errors import ParameterError
from ..laws import Law, Passive
from ..models import GROUND, Chain, Jenkins, Oscillator, Structure
from ..sim.aft import jenkins_loops


@dataclass(frozen=True)
class HarmonicBalance:
    """Harmonic-balance steady states over forcing frequencies (one row per frequency)."""

    omega: np.ndarray = _unit("rad/s", "forcing frequencies, ascending")
    coefficients: np.ndarray = _unit(
        "m", "Fourier coefficients per frequency and dof: [a0, a1, b1, ..., aH, bH]"
    )
    receptance: np.ndarray = _unit(
        "m/N", "complex first harmonic (a1 - i b1) / F0 of dof; NaN under base motion"
    )
    transmissibility: np.ndarray = _unit(
        "1", "complex first harmonic / Y of dof (absolute); NaN under a force"
    )
    amplitude: np.ndarray = _unit("m", "max |x| of dof over the reconstructed period")
    phase: np.ndarray = _unit("rad", "angle of the receptance or transmissibility")
    friction_force_max: np.ndarray = _unit("N", "largest |friction force|, per contact")
    energy_per_cycle: np.ndarray = _unit("J", "friction work per period, per contact")
    stick_fraction: np.ndarray = _unit("1", "fraction of the period stuck, per contact")
    converged: np.ndarray = _unit("", "the balance residual is below the tolerance")
    residual: np.ndarray = _unit("1", "largest residual over the forcing's force scale")
    iterations: np.ndarray = _unit("1", "residual evaluations")
    harmonics: int = _unit("1", "harmonics H kept")
    samples: int = _unit("1", "grid angles per period that bracket the loop's transitions")
    force_amplitude: float = _unit("N", "NaN under base motion")
    base_amplitude: float = _unit("m", "NaN under a force")
    dof: int = _unit("", "the response dof of receptance and amplitude")
    parameters: dict = _unit("", "what produced the result")
    version: str = _unit("", "fricdamp version")

    @property
    def excitation(self) -> str:
        """ "force" or "base" (support motion)."""
        return "force" if np.isnan(self.base_amplitude) else "base"

    @property
    def frequency_response(self) -> np.ndarray:
        """The receptance (force) or the transmissibility (base motion)."""
        return self.receptance if self.excitation == "force" else self.transmissibility

    def displacement(self, index: int, samples: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """(time s, displacement (samples, dofs) m) over one period at frequency row index."""
        omega = self.omega[index]
        time = np.linspace(0.0, 2 * np.pi / omega, samples, endpoint=False)
        basis = _basis(self.harmonics, omega * time)
        return time, basis @ self.coefficients[index].T

    def plot(self, *, title: str | None = None):
        """|receptance| and phase against frequency (matplotlib Figure)."""
        from ..plotting import plot_harmonic_balance

        return plot_harmonic_balance(self, title=title)


def harmonic_balance(
    plant,
    contact,
    normal_force,
    omegas,
    *,
    force_amplitude: float | None = None,
    base_amplitude: float | None = None,
    harmonics: int,
    samples: int | None = None,
    excitation_dof: int = 0,
    dof: int = 0,
    tolerance: float = 1e-10,
    max_evaluations: int = 400,
) -> HarmonicBalance:
    """Steady states of a structure with passive Jenkins dampers by harmonic balance,
    continued from one frequency to the next (each solve starts from the previous one).

    Parameters
    ----------
    plant : Oscillator, Chain or Structure
    contact : Jenkins or list of Jenkins
        The dampers (a rigid Coulomb slider has no finite-stiffness force history for the
        AFT; model it as a Jenkins element with a large kt).
    normal_force : float or list of float
        Constant normal force per contact, N (>= 0).
    omegas : array of float
        Forcing frequencies, rad/s (> 0; solved in the order given).
    force_amplitude : float
        Harmonic force F0 cos(omega t) on ``excitation_dof``, N; or
    base_amplitude : float
        Harmonic support motion Y cos(omega t), m (absolute coordinates: the structure is
        loaded by K r y + C r y', a contact to ground slides against r_dof y; r the plant's
        ground_influence); exactly one of the two.
    harmonics : int
        Harmonics H kept (>= 1; 1 is the describing-function solution). No default: the
        truncation sets the accuracy.
    samples : int, optional
        Grid angles per period on which the loop's stick-slip transitions are bracketed
        before they are located on the series (default 64 H, at least 128; at least 4 H);
        the forces are integrated exactly whatever it is. Only a phase that ends and
        begins again inside one grid interval, unseen at its ends (a stick phase shorter
        than the interval inside a slip, say), can be missed, as a sampled AFT misses it. Until
        session 19 the loop was sampled here, which put an error of about 1 / samples^2 on
        the harmonics (6e-4 at 128 samples on the Coelho-type oscillator).
    dof : int
        Response dof of ``receptance`` and ``amplitude``.
    tolerance : float
        Largest residual (N) relative to F0 to count as converged.
    max_evaluations : int
        Residual evaluations per frequency.
    """
    omegas = np.array(array_1d("omegas", omegas, strictly_positive=True))  # rad/s
    if omegas.size == 0:
        raise ParameterError("omegas must hold at least one frequency (rad/s)")
    problem = _problem(
        plant,
        contact,
        normal_force,
        force_amplitude=force_amplitude,
        base_amplitude=base_amplitude,
        harmonics=harmonics,
        samples=samples,
        excitation_dof=excitation_dof,
        dof=dof,
        omegas=omegas,
    )
    tolerance = positive("tolerance", tolerance)
    rows = []
    start = None
    for omega in omegas:
        x, evaluations = problem.solve(
            omega,
            problem.linear_start(omega) if start is None else start,
            tolerance,
            max_evaluations,
        )
        rows.append((x, evaluations))
        start = x
    return problem.record(omegas, rows, tolerance)


@dataclass(frozen=True)
class _Problem:
    """One harmonic-balance problem (structure, dampers, excitation, truncation): its
    residual at any frequency and its results as a HarmonicBalance record."""

    plant: object
    contacts: list
    normals: np.ndarray  # N per contact
    h: int
    samples: int
    basis: np.ndarray  # (samples, width): x(theta_j) = basis[j] @ a
    connection: np.ndarray
    kt: np.ndarray
    limit: np.ndarray
    offset: np.ndarray  # (contacts, width): a ground contact's support motion
    force: float | None  # N
    base: float | None  # m
    excitation_dof: int
    dof: int
    scale: float  # N: the forcing's force scale of the residual

    @property
    def width(self) -> int:
        return 2 * self.h + 1

    def loading(self, omega) -> np.ndarray:
        """The forcing's harmonics on every dof (n width), N."""
        plant, width = self.plant, self.width
        load = np.zeros((plant.n_dof, width))
        if self.base is None:
            load[self.excitation_dof, 1] = self.force  # the cos coefficient of harmonic 1
        else:  # K r y + C r y' with y = Y cos(omega t)
            influence = np.asarray(plant.ground_influence, dtype=float)
            load[:, 1] = plant.stiffness_matrix() @ influence * self.base
            load[:, 2] = -omega * (plant.damping_matrix() @ influence) * self.base
        return load.reshape(-1)

    def matrix(self, omega) -> np.ndarray:
        """The linear structure's balance matrix at omega (n width x n width)."""
        plant = self.plant
        return _balance_matrix(
            plant.mass_matrix(), plant.stiffness_matrix(), plant.damping_matrix(), omega, self.h
        )

    def residual(self, x, omega) -> tuple[np.ndarray, np.ndarray]:
        """The balance residual (N) at dof coefficients x (m) and its Jacobian (N/m)."""
        forces, jacobian, *_ = self.friction(x)
        matrix = self.matrix(omega)
        return matrix @ x - self.loading(omega) + forces, matrix + jacobian

    def worst(self, x, omega) -> float:
        """The largest residual at x over the force scale."""
        value, _ = self.residual(x, omega)
        return float(np.max(np.abs(value)) / self.scale)

    def solve(self, omega, start, tolerance, max_evaluations=400) -> tuple[np.ndarray, int]:
        """(coefficients, residual evaluations) at omega from start: MINPACK's hybrj; where
        it stalls (the friction Jacobian is only piecewise constant), hybrj again from the
        one-harmonic solution lifted to these harmonics, the describing-function start of
        multi-harmonic codes (at 0.5 omega_n, a normal force of 2 N and H = 3 on the lightly damped
        Coelho-type oscillator hybrj alone stalls at 0.32 of F0)."""
        evaluations = 0
        best, best_value = None, np.inf
        starts = [start]
        for attempt in range(2):
            solution = root(
                self.residual,
                starts[attempt],
                args=(omega,),
                jac=True,
                method="hybr",
                options={"maxfev": max_evaluations, "xtol": 1e-13},
            )
            evaluations += int(solution.nfev)
            value = self.worst(solution.x, omega)
            if value < best_value:
                best, best_value = solution.x, value
            if best_value <= tolerance or self.h == 1 or attempt == 1:
                break
            coarse = self.with_harmonics(1)
            low, more = coarse.solve(omega, coarse.linear_start(omega), tolerance, max_evaluations)
            evaluations += more
            lifted = np.zeros((self.plant.n_dof, self.width))
            lifted[:, :3] = low.reshape(self.plant.n_dof, 3)
            starts.append(lifted.reshape(-1))
        return best, evaluations

    def with_harmonics(self, h: int) -> _Problem:
        """This problem truncated to h harmonics (the AFT samples kept)."""
        width = 2 * h + 1
        basis = _basis(h, 2 * np.pi * np.arange(self.samples) / self.samples)
        return replace(self, h=h, basis=basis, offset=self.offset[:, :width])

    def omega_derivative(self, x, omega) -> np.ndarray:
        """d residual / d omega at x (N s/rad): the balance matrix and the loading are
        polynomials of degree 2 in omega, so a central difference is exact to rounding."""
        step = 1e-3 * omega
        upper = self.matrix(omega + step) @ x - self.loading(omega + step)
        lower = self.matrix(omega - step) @ x - self.loading(omega - step)
        return (upper - lower) / (2 * step)

    def friction(self, x):
        """_friction of these dampers at dof coefficients x."""
        return _friction(x, self.connection, self.offset, self.basis, self.kt, self.limit)

    def linear_start(self, omega) -> np.ndarray:
        """The solution with every damper stuck at omega."""
        return _linear_start(
            self.matrix(omega),
            self.loading(omega),
            self.connection,
            self.kt,
            self.width,
            self.offset,
        )

    def record(self, omegas, rows, tolerance) -> HarmonicBalance:
        """The HarmonicBalance of solutions rows ((coefficients, evaluations) per omega)."""
        n, width = self.plant.n_dof, self.width
        solved = []
        for omega, (x, evaluations) in zip(omegas, rows, strict=True):
            value, _ = self.residual(x, omega)
            worst = float(np.max(np.abs(value)) / self.scale)
            loops = self.friction(x)[5:]  # work, stuck fraction, largest force per contact
            solved.append((x.reshape(n, width), worst, evaluations, *loops))
        rows = solved
        dof, force, base = self.dof, self.force, self.base
        coefficients = np.array([r[0] for r in rows]).reshape(len(rows), n, width)
        first = coefficients[:, dof, 1] - 1j * coefficients[:, dof, 2]
        nan = np.full(first.shape, complex(np.nan, np.nan))
        receptance = first / force if base is None else nan
        transmissibility = first / base if base is not None else nan
        response = receptance if base is None else transmissibility
        fine = _basis(self.h, np.linspace(0.0, 2 * np.pi, 16 * width + 200, endpoint=False))
        amplitude = [float(np.max(np.abs(fine @ r[0][dof]))) for r in rows]
        contacts = len(self.contacts)
        return HarmonicBalance(
            omega=np.asarray(omegas, dtype=float),
            coefficients=coefficients,
            receptance=receptance,
            transmissibility=transmissibility,
            amplitude=np.array(amplitude),
            phase=np.angle(response),
            friction_force_max=np.array([r[5] for r in rows]).reshape(len(rows), contacts),
            energy_per_cycle=np.array([r[3] for r in rows]).reshape(len(rows), contacts),
            stick_fraction=np.array([r[4] for r in rows]).reshape(len(rows), contacts),
            converged=np.array([r[1] <= tolerance for r in rows], dtype=bool),
            residual=np.array([r[1] for r in rows], dtype=float),
            iterations=np.array([r[2] for r in rows], dtype=int),
            harmonics=self.h,
            samples=int(self.samples),
            force_amplitude=float("nan") if force is None else force,
            base_amplitude=float("nan") if base is None else base,
            dof=dof,
            parameters={
                "plant": self.plant,
                "contacts": tuple(self.contacts),
                "normal_force": self.normals.tolist(),
                "excitation_dof": self.excitation_dof,
                "tolerance": tolerance,
            },
            version=__version__,
        )


def _problem(
    plant,
    contact,
    normal_force,
    *,
    force_amplitude,
    base_amplitude,
    harmonics,
    samples,
    excitation_dof,
    dof,
    omegas,
) -> _Problem:
    """The validated _Problem; omegas (rad/s) bound a base motion's force scale."""
    contacts, normals = _dampers(plant, contact, normal_force)
    if (force_amplitude is None) == (base_amplitude is None):
        raise ParameterError(
            "give exactly one of force_amplitude (N, a harmonic force) and base_amplitude "
            f"(m, harmonic support motion), got {force_amplitude!r} and {base_amplitude!r}"
        )
    base = None if base_amplitude is None else positive("base_amplitude", base_amplitude)
    force = None if force_amplitude is None else positive("force_amplitude", force_amplitude)
    h, samples = _harmonic_settings(harmonics, samples)
    n = plant.n_dof
    excitation_dof = dof_index("excitation_dof", excitation_dof)
    dof = dof_index("dof", dof)
    for name, value in (("excitation_dof", excitation_dof), ("dof", dof)):
        if value >= n:
            raise ParameterError(f"{name} must be < {n} (the plant's dofs), got {value}")
    width = 2 * h + 1
    theta = 2 * np.pi * np.arange(samples) / samples
    basis = _basis(h, theta)
    connection, kt, limit = _connection(contacts, normals, n)
    influence = np.asarray(plant.ground_influence, dtype=float)
    # a contact to ground slides against r_dof y: its deformation's cos-1 harmonic less r Y
    offset = np.zeros((len(contacts), width))
    if base is not None:
        for c, item in enumerate(contacts):
            if item.other_dof is None or item.other_dof == GROUND:
                offset[c, 1] = influence[item.dof] * base
    problem = _Problem(
        plant=plant,
        contacts=contacts,
        normals=normals,
        h=h,
        samples=samples,
        basis=basis,
        connection=connection,
        kt=kt,
        limit=limit,
        offset=offset,
        force=force,
        base=base,
        excitation_dof=excitation_dof,
        dof=dof,
        scale=1.0,
    )
    scale = (
        force
        if base is None
        else max(float(np.max(np.abs(problem.loading(omega)))) for omega in omegas)
    )
    return replace(problem, scale=scale)


def _dampers(plant, contact, normal_force) -> tuple[list, np.ndarray]:
    """The validated Jenkins dampers on ``plant`` and their normal forces (one per damper)."""
    if not isinstance(plant, (Oscillator, Chain, Structure)):
        raise ParameterError(f"plant must be an Oscillator, a Chain or a Structure, got {plant!r}")
    contacts = list(contact) if isinstance(contact, (list, tuple)) else [contact]
    if not contacts or not all(isinstance(c, Jenkins) for c in contacts):
        raise ParameterError(
            f"contact must be a Jenkins element or a list of them, got {contact!r}; the "
            "harmonic balance marches each element's spring and slider"
        )
    refuse_laws(normal_force)
    normals = np.atleast_1d(np.asarray(normal_force, dtype=float))
    if normals.size == 1 and len(contacts) > 1:
        normals = np.full(len(contacts), normals[0])
    if normals.size != len(contacts) or not np.all(np.isfinite(normals)) or np.any(normals < 0):
        raise ParameterError(
            f"normal_force must give one finite value >= 0 (N) per contact, got {normal_force!r}"
        )
    n = plant.n_dof
    for index, item in enumerate(contacts):
        for name in ("dof", "other_dof"):
            value = getattr(item, name)
            if value is not None and value != GROUND and value >= n:
                raise ParameterError(f"contact[{index}].{name} must be < {n}, got {value}")
    return contacts, normals


def refuse_laws(normal_force) -> None:
    """Refuse a control law given where constant normal forces (N) are expected, saying
    what to pass instead."""
    given = list(normal_force) if isinstance(normal_force, (list, tuple)) else [normal_force]
    if any(isinstance(item, Law) for item in given):
        passive = all(isinstance(item, Passive) for item in given)
        raise ParameterError(
            f"normal_force is a number (N) per contact, got {normal_force!r}; "
            + (
                "pass the passive law's normal_force (law.normal_force)"
                if passive
                else "a law whose normal force follows the motion (cases A-D) is the exact "
                "solver's: fricdamp.steady_state or fricdamp.frequency_sweep"
            )
        )


def _harmonic_settings(harmonics, samples) -> tuple[int, int]:
    """Harmonics H (>= 1) and AFT samples per period (default 64 H, at least 128)."""
    if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)) or harmonics < 1:
        raise ParameterError(f"harmonics must be an integer >= 1, got {harmonics!r}")
    h = int(harmonics)
    samples = max(128, 64 * h) if samples is None else samples
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 4 * h:
        raise ParameterError(
            f"samples must be an integer >= 4 harmonics ({4 * h}), got {samples!r}"
        )
    need = samples * (2 * h + 1) * 8
    if need > BASIS_MEMORY:
        raise ParameterError(
            f"harmonics={h} with {samples} samples a period needs {need / 2**30:.1f} GiB for "
            f"the series at the grid angles alone (samples x (2 harmonics + 1) floats; fricdamp "
            f"refuses more than {BASIS_MEMORY / 2**30:.0f} GiB): choose fewer harmonics or "
            "samples (the exact solver, fricdamp.steady_state, has no truncation at all)"
        )
    return h, int(samples)


#: the largest Fourier basis at the grid angles (samples x (2 H + 1) floats) a balance may
#: build, bytes: harmonics=10000 (12.8e9 floats) had the machine kill the process
BASIS_MEMORY = 2 * 2**30


def _connection(contacts, normals, n) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each damper's deformation as a row over the dofs (contacts, n), kt (N/m) and slip
    limit mu N (N)."""
    connection = np.zeros((len(contacts), n))
    for c, item in enumerate(contacts):
        connection[c, item.dof] = 1.0
        if item.other_dof is not None and item.other_dof != GROUND:
            connection[c, item.other_dof] = -1.0
    kt = np.array([c.tangential_stiffness for c in contacts])
    limit = np.array([c.friction_coefficient for c in contacts]) * normals
    return connection, kt, limit


def _balance_matrix(mass, stiffness, damping, omega, h) -> np.ndarray:
    """The linear structure's balance matrix (n width x n width, width = 2 H + 1) at omega:
    harmonic k's cos and sin rows of K - (k omega)^2 M and k omega C."""
    width = 2 * h + 1
    matrix = np.kron(stiffness, np.eye(width))
    for k in range(1, h + 1):
        block = np.zeros((width, width))
        block[2 * k - 1, 2 * k - 1] = block[2 * k, 2 * k] = 1.0
        matrix -= (k * omega) ** 2 * np.kron(mass, block)
        matrix += np.kron(damping, _rotation(k, omega, width))
    return matrix


def _rotation(k, omega, width) -> np.ndarray:
    """d/dt on harmonic k's coefficients (width x width): cos row + k w b, sin row - k w a."""
    rotation = np.zeros((width, width))
    rotation[2 * k - 1, 2 * k] = k * omega
    rotation[2 * k, 2 * k - 1] = -k * omega
    return rotation


def _friction(coefficients, connection, offset, basis, kt, limit):
    """The dampers' force harmonics on the dofs (n width), their Jacobian on the dof
    harmonics (n width x n width), and per damper the deformations and forces at the grid
    angles of ``basis`` (contacts, samples), the stuck flags there, the friction work per
    cycle (J), the stuck fraction of the cycle and the largest |force| (N), for dof
    coefficients (n width) and each damper's deformation offset (contacts, width)."""
    width = basis.shape[1]
    deformation = connection @ coefficients.reshape(-1, width) - offset  # (contacts, width)
    loops = _jenkins(deformation, kt, limit, basis)
    harmonics, derivative = loops[0], loops[1]
    # each damper's force enters its dofs' balance with its connection row's signs
    vector = (connection.T @ harmonics).reshape(-1)
    matrix = np.einsum("ci,cj,cwv->iwjv", connection, connection, derivative)
    size = vector.size
    return (vector, matrix.reshape(size, size), deformation @ basis.T, *loops[2:])


def _basis(h: int, theta: np.ndarray) -> np.ndarray:
    """[1, cos theta, sin theta, ..., cos H theta, sin H theta] per angle (angles, 2H+1)."""
    columns = [np.ones_like(theta)]
    for k in range(1, h + 1):
        columns += [np.cos(k * theta), np.sin(k * theta)]
    return np.column_stack(columns)


def _jenkins(deformation, kt, limit, basis):
    """Exact periodic force of Jenkins elements under deformation series (contacts, width):
    (harmonics (contacts, width), their derivative on the deformation's (contacts, width,
    width), forces and stuck flags at the grid angles of basis (contacts, samples), work per
    cycle J, stuck fraction, largest |force| N, per contact). The hysteresis loop of the
    truncated series is resolved exactly (transitions located on the series, the force's
    Fourier integrals in closed form; Petrov and Ewins 2003); the grid only brackets the
    transitions. Compiled (sim.aft.jenkins_loops)."""
    contacts, width = deformation.shape
    count = basis.shape[0]
    harmonics = np.empty((contacts, width))
    derivative = np.empty((contacts, width, width))
    forces = np.empty((contacts, count))
    stuck = np.empty((contacts, count), dtype=np.bool_)
    work, fraction, largest = np.empty(contacts), np.empty(contacts), np.empty(contacts)
    jenkins_loops(
        np.ascontiguousarray(deformation, dtype=float),
        np.ascontiguousarray(kt, dtype=float),
        np.ascontiguousarray(limit, dtype=float),
        np.ascontiguousarray(basis),
        harmonics,
        derivative,
        forces,
        stuck,
        work,
        fraction,
        largest,
    )
    return harmonics, derivative, forces, stuck, work, fraction, largest


def _linear_start(matrix, load, connection, kt, width, offset):
    """The linear solution with every damper stuck (kt added between its dofs, and to the
    moving support for a ground contact: its force kt (u - offset))."""
    stuck = matrix.copy()
    load = load.copy()
    for c in range(connection.shape[0]):
        lift = np.kron(connection[c], np.eye(width))
        stuck += kt[c] * lift.T @ lift
        load += kt[c] * lift.T @ offset[c]
    return np.linalg.solve(stuck, load)
