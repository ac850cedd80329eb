"""Compiled time-domain half of the harmonic balance: the periodic force of Jenkins elements
under deformations given as truncated Fourier series, integrated exactly.

The deformation u(theta) = d . B(theta), B = [1, cos theta, sin theta, ..., cos H theta,
sin H theta], is a trigonometric polynomial, so the element's hysteresis loop is resolved
exactly: slip ends where u' = 0 and stick ends where the force kt (u - u_onset) + f_onset
reaches a slip limit, both located on the closed-form series (Newton safeguarded by
bisection, bracketed on a grid of samples). The force is then piecewise a constant
(slipping, +-limit) or the constant plus kt u (stuck), whose Fourier coefficients are
integrated in closed form (products of sines and cosines), as in the analytical
multi-harmonic friction elements of Petrov and Ewins (2003). Since the force is continuous
at the transitions, the coefficients' derivatives take no terms from the moving
transition angles: kt times the integral of (B(theta) - B(theta_onset)) B(theta) over each
stuck piece.

What the grid does not resolve: a phase that ends and begins again inside one grid
interval while the interval's ends show the same phase (a stick phase shorter than
2 pi / samples inside a slip, say) is missed, as a sampled method misses it. Transitions
that the ends do show are found however many the interval holds (the first crossing of
each event function is sought over sub-intervals).

Reference: E. P. Petrov and D. J. Ewins, "Analytical formulation of friction interface
elements for analysis of nonlinear multi-harmonic vibrations of bladed disks", J.
Turbomach. 125 (2003) 364-371.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit as _jit

jit = _jit(globals())

TWO_PI = 2.0 * np.pi
#: relative excess over the slip limit that counts as reaching it (rounding of kt u)
LIMIT_TOLERANCE = 1e-13
#: sub-intervals of a grid interval searched for the first crossing of an event function
SUBDIVISIONS = 8
#: transitions resolved inside one grid interval before the rest of it is taken as it is
#: (a guard: the loops of a truncated series have a few a period)
MAX_EVENTS_PER_INTERVAL = 64


@jit
def _series(d, theta, order):
    """The order-th derivative (0, 1 or 2) of u(theta) = d . B(theta)."""
    h = (d.shape[0] - 1) // 2
    c1, s1 = np.cos(theta), np.sin(theta)
    ck, sk = 1.0, 0.0
    total = d[0] if order == 0 else 0.0
    for k in range(1, h + 1):
        ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
        a, b = d[2 * k - 1], d[2 * k]
        if order == 0:
            total += a * ck + b * sk
        elif order == 1:
            total += k * (b * ck - a * sk)
        else:
            total -= k * k * (a * ck + b * sk)
    return total


@jit
def _basis_at(theta, out):
    """out = B(theta)."""
    h = (out.shape[0] - 1) // 2
    out[0] = 1.0
    for k in range(1, h + 1):
        out[2 * k - 1] = np.cos(k * theta)
        out[2 * k] = np.sin(k * theta)


@jit
def _root(d, order, level, lo, hi, f_lo):
    """theta in [lo, hi] where the order-th derivative of u equals level, f_lo = its value
    minus level at lo (the value at hi has the other sign or is zero): Newton on the series,
    kept inside the bracket by bisection."""
    theta = 0.5 * (lo + hi)
    for _ in range(100):
        value = _series(d, theta, order) - level
        if value == 0.0:
            return theta
        if (value > 0.0) == (f_lo > 0.0):
            lo, f_lo = theta, value
        else:
            hi = theta
        if hi - lo <= 4e-16 * max(1.0, abs(hi)):
            break
        slope = _series(d, theta, order + 1)
        trial = theta - value / slope if slope != 0.0 else lo - 1.0
        if abs(trial - theta) <= 1e-15 * max(1.0, abs(theta)) and lo <= trial <= hi:
            return trial
        theta = trial if lo < trial < hi else 0.5 * (lo + hi)
    return theta


@jit
def _first_crossing(d, order, level, sign, lo, hi):
    """The first angle in (lo, hi] where G = sign (u^(order) - level), >= 0 in the current
    phase and < 0 at hi, crosses zero: the first of SUBDIVISIONS sub-intervals where G
    falls below zero, refined by _root. G is evaluated where the search starts (a bisection
    over the whole interval that took G there from the previous event, zero at a slip's
    end, returned that event again and again: a scanned chain's balance hung), and several
    crossings inside one interval are found in order."""
    width = (hi - lo) / SUBDIVISIONS
    before, value = lo, sign * (_series(d, lo, order) - level)
    for i in range(1, SUBDIVISIONS + 1):
        at = hi if i == SUBDIVISIONS else lo + i * width
        here = sign * (_series(d, at, order) - level)
        if here < 0.0:
            if value <= 0.0:
                return before  # G already at zero where the sub-interval begins
            return _root(d, order, level, before, at, sign * value)
        before, value = at, here
    return hi


@jit
def _extremum(d, u, du, j, step, sign):
    """(angle, value) of u's maximum (sign 1) or minimum (-1) near grid sample j (u and du
    at the grid): the root of u' in the grid interval beside j where u' changes sign
    towards the extremum, if any and more extreme than the sample."""
    count = u.shape[0]
    best, value = j * step, u[j]
    for side in (-1, 1):
        near = (j + side) % count
        lo, hi = (j, near) if side > 0 else (near, j)
        a = j * step if side > 0 else (j - 1) * step
        if sign * du[lo] > 0.0 and sign * du[hi] < 0.0:
            theta = _root(d, 1, 0.0, a, a + step, du[lo])
            found = _series(d, theta, 0)
            if sign * found > sign * value:
                best, value = theta, found
    return best, value


@jit
def _integrals(lo, hi, cosines, sines):
    """cosines[n] = int_lo^hi cos(n theta), sines[n] = int_lo^hi sin(n theta), n = 0..2H."""
    cosines[0] = hi - lo
    sines[0] = 0.0
    for n in range(1, cosines.shape[0]):
        cosines[n] = (np.sin(n * hi) - np.sin(n * lo)) / n
        sines[n] = (np.cos(n * lo) - np.cos(n * hi)) / n


@jit
def _add_piece(lo, hi, stuck, constant, kt, d, onset, harmonics, derivative, cosines, sines):
    """Add the piece [lo, hi] of force constant (+ kt u(theta) if stuck, whose stick began at
    angle basis `onset`) to the unscaled integrals harmonics += int f B, derivative +=
    int df/dd B (stuck: kt (B - onset) B)."""
    width = d.shape[0]
    _integrals(lo, hi, cosines, sines)
    for p in range(width):
        kp = (p + 1) // 2
        single = cosines[kp] if p % 2 == 1 or p == 0 else sines[kp]
        harmonics[p] += constant * single
        if not stuck:
            continue
        for q in range(width):
            kq = (q + 1) // 2
            plus, minus = kp + kq, abs(kp - kq)
            p_cos = p == 0 or p % 2 == 1
            q_cos = q == 0 or q % 2 == 1
            if p_cos and q_cos:
                gram = 0.5 * (cosines[minus] + cosines[plus])
            elif not p_cos and not q_cos:
                gram = 0.5 * (cosines[minus] - cosines[plus])
            elif not p_cos:  # sin(kp) cos(kq) = (sin(kp + kq) + sin(kp - kq)) / 2
                gram = 0.5 * (sines[plus] + (sines[minus] if kp >= kq else -sines[minus]))
            else:  # cos(kp) sin(kq)
                gram = 0.5 * (sines[plus] + (sines[minus] if kq >= kp else -sines[minus]))
            harmonics[p] += kt * gram * d[q]
            derivative[p, q] += kt * (gram - single * onset[q])


@jit
def jenkins_loops(
    deformation,
    kt,
    limit,
    basis,
    harmonics,
    derivative,
    forces,
    stuck,
    work,
    stuck_fraction,
    force_max,
):
    """Exact periodic force of each Jenkins element under its deformation series.

    deformation (contacts, width): u's coefficients [a0, a1, b1, ..., aH, bH], m; kt (N/m),
    limit (N) per contact; basis (samples, width): B at the grid angles 2 pi j / samples.
    Fills harmonics (contacts, width), the force's coefficients in the same convention
    (a0 the mean, a_k = (1/pi) int f cos k theta), derivative (contacts, width, width) with
    respect to the deformation's, forces and stuck (contacts, samples) at the grid angles,
    and per contact the friction work per cycle (J), the fraction of the cycle stuck and
    the largest |force| (N). An element that never slips holds kt (u - a0) (its slider at
    the mean deformation); one with a zero limit carries nothing.
    """
    contacts, width = deformation.shape
    count = basis.shape[0]
    h = (width - 1) // 2
    u = np.empty(count)
    du = np.empty(count)
    cosines = np.empty(2 * h + 1)
    sines = np.empty(2 * h + 1)
    onset = np.empty(width)
    for c in range(contacts):
        d = deformation[c]
        for p in range(width):
            harmonics[c, p] = 0.0
            for q in range(width):
                derivative[c, p, q] = 0.0
        work[c], stuck_fraction[c], force_max[c] = 0.0, 0.0, 0.0
        for j in range(count):
            forces[c, j] = 0.0
            stuck[c, j] = False
        if limit[c] == 0.0:
            continue
        first, lowest = 0, 0
        for j in range(count):
            u[j] = 0.0
            du[j] = 0.0
            for p in range(width):
                u[j] += basis[j, p] * d[p]
            for k in range(1, h + 1):
                du[j] += k * (d[2 * k] * basis[j, 2 * k - 1] - d[2 * k - 1] * basis[j, 2 * k])
            if u[j] > u[first]:
                first = j
            if u[j] < u[lowest]:
                lowest = j
        # the extrema between grid angles, where u' changes sign beside the sampled ones
        step = TWO_PI / count
        top, top_value = _extremum(d, u, du, first, step, 1.0)
        _, bottom_value = _extremum(d, u, du, lowest, step, -1.0)
        if kt[c] * (top_value - bottom_value) <= 2.0 * limit[c]:
            # never slips: kt (u - mean)
            for p in range(1, width):
                harmonics[c, p] = kt[c] * d[p]
                derivative[c, p, p] = kt[c]
            for j in range(count):
                forces[c, j] = kt[c] * (u[j] - d[0])
                stuck[c, j] = True
            stuck_fraction[c] = 1.0
            force_max[c] = kt[c] * max(top_value - d[0], d[0] - bottom_value)
            continue
        force_max[c] = limit[c]
        # walk one period from the global maximum, where the element ends an upward slip
        # (f = +limit): stick (f = constant + kt u) until f reaches a limit, slip until u'
        # changes sign, ...
        start = top
        sticking = True
        direction = 1.0
        # stuck: f = onset_force + kt (u - onset_u), evaluated as that difference (the
        # constant onset_force - kt onset_u, for the integrals only, cancels: kt |u| can be
        # thousands of times the limit, and its rounding once read a just-stuck element as
        # beyond it)
        onset_force, onset_u = limit[c], top_value
        constant = onset_force - kt[c] * onset_u
        _basis_at(top, onset)
        piece = start  # where the current piece began
        previous = start
        stuck_time = 0.0
        j0 = first if first * step > top else first + 1
        for i in range(count + 1):
            if i < count:
                j = (j0 + i) % count
                node = (j0 + i) * step
                node_u, node_du = u[j], du[j]
            else:
                j = -1
                node, node_u, node_du = start + TWO_PI, top_value, 0.0
            for _ in range(MAX_EVENTS_PER_INTERVAL):
                if sticking:
                    force = onset_force + kt[c] * (node_u - onset_u)
                    bound = limit[c] * (1.0 + LIMIT_TOLERANCE)
                    if -bound <= force <= bound:
                        break
                    side = 1.0 if force > 0.0 else -1.0
                    level = onset_u + (side * limit[c] - onset_force) / kt[c]
                    event = _first_crossing(d, 0, level, -side, previous, node)
                    _add_piece(
                        piece, event, True, constant, kt[c], d, onset,
                        harmonics[c], derivative[c], cosines, sines,
                    )  # fmt: skip
                    stuck_time += event - piece
                    sticking, direction = False, side
                    piece = event
                    previous = event
                else:
                    if direction * node_du > 0.0 or (i == count and piece >= node):
                        break
                    event = node
                    if direction * node_du < 0.0:
                        event = _first_crossing(d, 1, 0.0, direction, previous, node)
                    event_u = _series(d, event, 0)
                    _add_piece(
                        piece, event, False, direction * limit[c], kt[c], d, onset,
                        harmonics[c], derivative[c], cosines, sines,
                    )  # fmt: skip
                    work[c] += direction * limit[c] * (event_u - _series(d, piece, 0))
                    sticking = True
                    onset_force, onset_u = direction * limit[c], event_u
                    constant = onset_force - kt[c] * onset_u
                    _basis_at(event, onset)
                    piece = event
                    previous = event
                    if event >= node:
                        break
            if j >= 0:
                stuck[c, j] = sticking
                if sticking:
                    forces[c, j] = onset_force + kt[c] * (node_u - onset_u)
                else:
                    forces[c, j] = direction * limit[c]
            previous = node
        if sticking and piece < start + TWO_PI:
            _add_piece(
                piece, start + TWO_PI, True, constant, kt[c], d, onset,
                harmonics[c], derivative[c], cosines, sines,
            )  # fmt: skip
            stuck_time += start + TWO_PI - piece
        stuck_fraction[c] = stuck_time / TWO_PI
        # the Fourier convention of the series: a0 the mean, a_k and b_k over pi
        harmonics[c, 0] /= TWO_PI
        for q in range(width):
            derivative[c, 0, q] /= TWO_PI
        for p in range(1, width):
            harmonics[c, p] /= np.pi
            for q in range(width):
                derivative[c, p, q] /= np.pi
