"""Compiled time-domain half of the harmonic balance's alternating frequency-time method:
the periodic force histories of Jenkins elements under sampled periodic deformations."""

from __future__ import annotations

from ._jit import jit as _jit

jit = _jit(globals())


@jit
def jenkins_histories(u, kt, limit, basis, forces, jacobian, stuck):
    """Fill forces (contacts, samples), jacobian (contacts, samples, width) and stuck for
    deformations u (contacts, samples); see analysis.harmonic_balance._jenkins."""
    contacts, count = u.shape
    width = basis.shape[1]
    for c in range(contacts):
        for j in range(count):
            forces[c, j] = 0.0
            stuck[c, j] = False
            for w in range(width):
                jacobian[c, j, w] = 0.0
        if limit[c] == 0.0:
            continue
        low, high, mean = u[c, 0], u[c, 0], 0.0
        first = 0
        for j in range(count):
            mean += u[c, j] / count
            if u[c, j] > high:
                high, first = u[c, j], j
            low = min(low, u[c, j])
        if kt[c] * (high - low) <= 2.0 * limit[c]:
            for w in range(width):
                average = 0.0
                for i in range(count):
                    average += basis[i, w] / count
                for j in range(count):
                    jacobian[c, j, w] = kt[c] * (basis[j, w] - average)
            for j in range(count):
                forces[c, j] = kt[c] * (u[c, j] - mean)
                stuck[c, j] = True
            continue
        force, onset = limit[c], first
        for step in range(1, count + 1):
            j = (first + step) % count
            trial = force + kt[c] * (u[c, j] - u[c, j - 1])
            if trial > limit[c] or trial < -limit[c]:
                force = limit[c] if trial > 0.0 else -limit[c]
                onset = j
            else:
                force = trial
                stuck[c, j] = True
                for w in range(width):
                    jacobian[c, j, w] = kt[c] * (basis[j, w] - basis[onset, w])
            forces[c, j] = force
