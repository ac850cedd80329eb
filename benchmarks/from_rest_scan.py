"""Steady states from rest over random chains, against simulate from rest.

Run:  python benchmarks/from_rest_scan.py [--chains 100] [--seed 2026] [--contacts 1]
                                          [--laws passive,case-a,case-c] [--show N]

Each chain: 1-3 masses (0.5-2 kg) in a line on a ground spring, springs 1e3-1e4 N/m, the
dashpots damping each spring alone by 1e-3-5e-2 (log-uniform); ``--contacts`` friction
contacts: the first on a random mass to the ground, a second (with ``--contacts 2``, at
least two masses) between a mass and the one before it; each Jenkins (kt 0.5-3 x the
ground spring) or, one in four, Coulomb; mu 0.1-0.5; a law drawn from ``--laws`` (passive:
N 0.05-3 N; case A and case C act on Jenkins contacts only, the others passive); a force
of 0.5-5 N on a random mass at 0.4-2 times the ground spring's frequency. Every draw is
numpy's default_rng(seed).

fricdamp.steady_state solves each from rest (200 steps a period). Where it finds a stable
one-period orbit (multiplier below 0.99), fricdamp.simulate runs from rest for as many
periods as the multiplier needs to take a transient to 1e-9 (300-20 000), and its last
period start is compared with the orbit's (relative to the orbit's largest |x|): the
orbit a run from rest settles on is the one a user means by "the steady state". Printed:
how many were solved, simulated, and agree to 1e-6; with --show N the first N that do not
(their parameters, to take one apart). Where orbits coexist (case A's families and
coexisting responses), a difference is not an error of the solver: see the README,
"Periodic steady state".
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fricdamp as fd

STEPS = 200
AGREE = 1e-6


def draw(rng, contacts: int, laws: list[str]):
    """(plant, contacts, laws, force, description) of one random chain."""
    n = int(rng.integers(contacts, 4))
    masses = rng.uniform(0.5, 2.0, n)
    springs = rng.uniform(1e3, 1e4, n)
    zeta = float(10 ** rng.uniform(-3, np.log10(5e-2)))
    plant = fd.Chain(
        masses=masses,
        coupling_stiffness=springs[1:],
        coupling_damping=2 * zeta * np.sqrt(springs[1:] * masses[1:]),
        ground_stiffness=np.r_[springs[0], np.zeros(n - 1)],
        ground_damping=np.r_[2 * zeta * np.sqrt(springs[0] * masses[0]), np.zeros(n - 1)],
    )
    items, rules = [], []
    for index in range(contacts):
        dof = int(rng.integers(0, n)) if index == 0 else int(rng.integers(1, n))
        other = None if index == 0 else dof - 1
        mu = float(rng.uniform(0.1, 0.5))
        if rng.random() < 0.75:
            kt = float(rng.uniform(0.5, 3.0) * springs[0])
            items.append(fd.Jenkins(mu, kt, dof=dof, other_dof=other))
        else:
            items.append(fd.Coulomb(mu, dof=dof, other_dof=other))
        name = str(rng.choice(laws))
        normal = float(rng.uniform(0.05, 3.0))
        if name == "case-a" and isinstance(items[-1], fd.Jenkins):
            rules.append(fd.laws.PeakOptimal())
        elif name == "case-c" and isinstance(items[-1], fd.Jenkins):
            rules.append(fd.laws.BoundaryLayer(eta=float(rng.uniform(1e-3, 1e-1))))
        else:
            rules.append(fd.laws.Passive(normal))
    omega = float(np.sqrt(springs[0] / masses[0]) * rng.uniform(0.4, 2.0))
    force = fd.Harmonic(float(rng.uniform(0.5, 5.0)), omega, dof=int(rng.integers(0, n)))
    description = (
        f"masses {np.round(masses, 4).tolist()}, springs {np.round(springs, 1).tolist()}, "
        f"zeta {zeta:.2e}, {items}, {rules}, {force}"
    )
    return plant, items, rules, force, description


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--chains", type=int, default=100)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--contacts", type=int, choices=(1, 2), default=1)
    parser.add_argument("--laws", default="passive,case-a,case-c")
    parser.add_argument("--show", type=int, default=0)
    options = parser.parse_args()
    laws = options.laws.split(",")
    unknown = set(laws) - {"passive", "case-a", "case-c"}
    if unknown:
        parser.error(f"--laws: unknown {sorted(unknown)} (passive, case-a, case-c)")
    rng = np.random.default_rng(options.seed)
    solved = simulated = agree = 0
    differ = []
    start = time.perf_counter()
    for _ in range(options.chains):
        plant, contacts, rules, force, description = draw(rng, options.contacts, laws)
        ss = fd.steady_state(plant, contacts, rules, force, steps_per_period=STEPS)
        solved += bool(ss.converged)
        if not (ss.converged and ss.order == 1 and ss.floquet_multiplier < 0.99):
            continue
        multiplier = ss.floquet_multiplier if np.isfinite(ss.floquet_multiplier) else 0.9
        periods = int(min(20000, max(300, 1.5 * np.log(1e-9) / np.log(max(multiplier, 0.5)))))
        period = 2 * np.pi / force.omega
        run = fd.simulate(
            plant,
            contacts,
            rules,
            force,
            dt=period / STEPS,
            duration=periods * period,
            save_every=STEPS,
        )
        simulated += 1
        scale = max(float(np.max(np.abs(ss.amplitude))), 1e-300)
        gap = float(np.max(np.abs(run.displacement[-1] - ss.orbit.displacement[0]))) / scale
        if gap <= AGREE:
            agree += 1
        else:
            differ.append((gap, periods, ss.solver, description))
    elapsed = time.perf_counter() - start
    print(
        f"{options.chains} chains ({options.contacts} contact(s), laws {options.laws}, seed "
        f"{options.seed}): {solved} solved, {simulated} stable one-period orbits simulated from "
        f"rest, {agree} agree to {AGREE:g}, {len(differ)} do not; {elapsed:.1f} s"
    )
    for gap, periods, solver, description in differ[: options.show]:
        print(f"  differs {gap:.1e} after {periods} periods ({solver}): {description}")


if __name__ == "__main__":
    main()
