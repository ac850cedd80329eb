"""Steady states from rest over random chains, against simulate from rest.

Run:  python benchmarks/from_rest_scan.py [--chains 100] [--seed 2026] [--contacts 1]
                                          [--laws passive,case-a,case-c] [--base]
                                          [--options lag,minimum,band] [--show N]

Each chain: 1-3 masses (0.5-2 kg) in a line on a ground spring, springs 1e3-1e4 N/m, the
dashpots damping each spring alone by 1e-3-5e-2 (log-uniform); ``--contacts`` friction
contacts: the first on a random mass to the ground, a second (with ``--contacts 2``, at
least two masses) between a mass and the one before it; each Jenkins (kt 0.5-3 x the
ground spring) or, one in four, Coulomb; mu 0.1-0.5; a law drawn from ``--laws``
(passive: N 0.05-3 N; cases A-D act on Jenkins contacts only, the others passive; C and D
with a boundary layer of 1e-3-1e-1 m/s); ``--options`` gives each case A-D law, with
probability 1/2 each, an actuator lag (0.01-0.3 of the ground spring's period), a minimum
normal force (0.01-0.5 N) and a peak-detector band (1e-6-1e-4 m); at 0.4-2 times the
ground spring's frequency, a force of 0.5-5 N on a random mass or, with ``--base``, a
support motion of 1e-4-3e-3 m. Every draw is numpy's default_rng(seed); the options off,
the draws are those of the script's first version.

fricdamp.steady_state solves each from rest (200 steps a period). Every converged orbit
(any order) is run again from its reported state (law memory included) for its periods
with fricdamp.sim.prepare(...).final_state: it must come back to within 1e-9 of its
largest |x| (and omega times that for v). Where the orbit is stable (multiplier below
0.99; marching's orbits, which have none, count as 0.9 and get at least twice the
periods marching took), fricdamp.simulate runs from rest for as many periods as the
multiplier needs to take a transient to 1e-9 (300-20 000, a multiple of the order), and
the period start nearest the orbit's among its last ``order`` is compared with the orbit's
(relative to the orbit's largest |x|): the orbit a run from rest settles on is the one a
user means by "the steady state". Printed: how many
were solved, closed, simulated, and agree to 1e-6; with --show N the first N that do not
(their parameters, to take one apart). Where orbits coexist (case A's and B's families
and coexisting responses, a stable orbit beside an irregular response), a difference is
not an error of the solver: see the README, "Periodic steady state".
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fricdamp as fd
from fricdamp.sim import prepare

STEPS = 200
AGREE = 1e-6
CLOSE = 1e-9
LAWS = ("passive", "case-a", "case-b", "case-c", "case-d")
OPTIONS = ("lag", "minimum", "band")


def law_options(rng, chosen: set[str], ground_period: float) -> dict:
    """Actuator lag, minimum force and peak band for a case A-D law, each with probability
    1/2 where chosen (no draws where none is)."""
    extras = {}
    if "lag" in chosen and rng.random() < 0.5:
        extras["time_constant"] = float(rng.uniform(0.01, 0.3)) * ground_period
    if "minimum" in chosen and rng.random() < 0.5:
        extras["minimum_force"] = float(rng.uniform(0.01, 0.5))
    if "band" in chosen and rng.random() < 0.5:
        extras["peak_band"] = float(rng.uniform(1e-6, 1e-4))
    return extras


def draw(rng, contacts: int, laws: list[str], options: set[str], base: bool):
    """(plant, contacts, laws, excitation, description) of one random chain."""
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
    ground_frequency = float(np.sqrt(springs[0] / masses[0]))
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
        if name == "passive" or not isinstance(items[-1], fd.Jenkins):
            rules.append(fd.laws.Passive(normal))
            continue
        eta = float(rng.uniform(1e-3, 1e-1)) if name in ("case-c", "case-d") else None
        extras = law_options(rng, options, 2 * np.pi / ground_frequency)
        if name == "case-a":
            rules.append(fd.laws.PeakOptimal(**extras))
        elif name == "case-b":
            rules.append(fd.laws.SmartSpring(**extras))
        elif name == "case-c":
            rules.append(fd.laws.BoundaryLayer(eta=eta, **extras))
        else:
            rules.append(fd.laws.PredictiveBoundaryLayer(eta=eta, **extras))
    omega = ground_frequency * float(rng.uniform(0.4, 2.0))
    if base:
        excitation = fd.BaseMotion(float(rng.uniform(1e-4, 3e-3)), omega)
    else:
        amplitude = float(rng.uniform(0.5, 5.0))
        excitation = fd.Harmonic(amplitude, omega, dof=int(rng.integers(0, n)))
    description = (
        f"masses {np.round(masses, 4).tolist()}, springs {np.round(springs, 1).tolist()}, "
        f"zeta {zeta:.2e}, {items}, {rules}, {excitation}"
    )
    return plant, items, rules, excitation, description


def closure(plant, contacts, rules, excitation, ss) -> float:
    """How far the reported state is from its image after the orbit's periods (relative to
    the orbit's largest |x|, velocities to omega times it)."""
    x0, v0, sliders, memory = ss.state["state"]
    period = 2 * np.pi / excitation.omega
    problem = prepare(
        plant, contacts, rules, excitation, dt=period / STEPS, duration=ss.order * period
    )
    x, v, _, _ = problem.final_state(x0, v0, sliders, memory)
    scale = max(float(np.max(np.abs(ss.orbit.displacement))), 1e-300)
    return max(
        float(np.max(np.abs(x - x0))) / scale,
        float(np.max(np.abs(v - v0))) / (excitation.omega * scale),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--chains", type=int, default=100)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--contacts", type=int, choices=(1, 2), default=1)
    parser.add_argument("--laws", default="passive,case-a,case-c")
    parser.add_argument("--base", action="store_true", help="support motion, not a force")
    parser.add_argument("--options", default="", help=f"of {','.join(OPTIONS)}")
    parser.add_argument("--show", type=int, default=0)
    options = parser.parse_args()
    laws = options.laws.split(",")
    unknown = set(laws) - set(LAWS)
    if unknown:
        parser.error(f"--laws: unknown {sorted(unknown)} ({', '.join(LAWS)})")
    extras = set(filter(None, options.options.split(",")))
    if extras - set(OPTIONS):
        parser.error(f"--options: unknown {sorted(extras - set(OPTIONS))} ({', '.join(OPTIONS)})")
    rng = np.random.default_rng(options.seed)
    solved = closed = simulated = agree = 0
    differ, open_orbits = [], []
    start = time.perf_counter()
    for _ in range(options.chains):
        plant, contacts, rules, excitation, description = draw(
            rng, options.contacts, laws, extras, options.base
        )
        ss = fd.steady_state(plant, contacts, rules, excitation, steps_per_period=STEPS)
        if not ss.converged:
            continue
        solved += 1
        gap = closure(plant, contacts, rules, excitation, ss)
        if gap <= CLOSE:
            closed += 1
        else:
            open_orbits.append((gap, ss.solver, description))
        multiplier = ss.floquet_multiplier if np.isfinite(ss.floquet_multiplier) else 0.9
        if not multiplier < 0.99:
            continue
        periods = int(min(20000, max(300, 1.5 * np.log(1e-9) / np.log(max(multiplier, 0.5)))))
        if not np.isfinite(ss.floquet_multiplier):
            # marching's orbit: at least twice the periods marching took to it
            periods = min(20000, max(periods, 2 * ss.periods_integrated))
        periods -= periods % ss.order
        period = 2 * np.pi / excitation.omega
        run = fd.simulate(
            plant,
            contacts,
            rules,
            excitation,
            dt=period / STEPS,
            duration=periods * period,
            save_every=STEPS,
        )
        simulated += 1
        scale = max(float(np.max(np.abs(ss.amplitude))), 1e-300)
        # the last `order` period starts, against the orbit's
        ends = np.reshape(run.displacement, (run.time.size, -1))[-ss.order :]
        first = np.atleast_1d(ss.orbit.displacement[0])
        gap = float(np.min(np.max(np.abs(ends - first), axis=1))) / scale
        if gap <= AGREE:
            agree += 1
        else:
            differ.append((gap, periods, ss.solver, ss.order, description))
    elapsed = time.perf_counter() - start
    print(
        f"{options.chains} chains ({options.contacts} contact(s), laws {options.laws}, "
        f"{'support motion' if options.base else 'force'}, options "
        f"{','.join(sorted(extras)) or 'none'}, seed {options.seed}): {solved} converged, "
        f"{closed} close over their periods to {CLOSE:g}, {simulated} stable orbits "
        f"simulated from rest, {agree} agree to {AGREE:g}, {len(differ)} do not; "
        f"{elapsed:.1f} s"
    )
    for gap, solver, description in open_orbits[: options.show]:
        print(f"  open by {gap:.1e} ({solver}): {description}")
    for gap, periods, solver, order, description in differ[: options.show]:
        print(
            f"  differs {gap:.1e} after {periods} periods ({solver}, order {order}): {description}"
        )


if __name__ == "__main__":
    main()
