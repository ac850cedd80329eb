"""The compiled stepping loop.

Everything here takes and returns arrays only and reports problems through a status code,
never by raising. ``run`` is compiled with numba (cached on disk); the plain-Python copy of
this module (``_jit.load_pure``) is the same algorithm interpreted by CPython and serves as
the reference path.

Structure: ``run`` prepares each step (exosystem, law samples, saving) and hands the exact
method to ``_advance``, which takes step after step in one call: the common step first
(``_step_quiet``: no contact near a mode change), the general one (``_step_exact``: events
located and resolved) otherwise, built-in laws sampled on the way. ``_advance`` and everything
it calls allocate nothing and are compiled without numba's reference counting
(``_jit.jit_plain``), which otherwise cost more than the arithmetic. ``run`` itself keeps the
runtime for plain-Python and user laws (which may allocate) and for the lu2006 method.

Methods
-------
METHOD_EXACT
    The dynamics are linear inside each contact mode, so each piece is integrated with the
    matrix exponential of the augmented system (harmonic forcing included as exosystem
    states). Mode changes are located inside the step by root finding on the closed-form
    solution (Newton safeguarded by bisection), so they are resolved to rounding.
METHOD_LU2006
    Fixed-step discrete-time state-space method in the spirit of Lu et al. (2006): exact
    zero-order-hold discretisation with excitation held over the step; each step every
    contact is first assumed stuck, the force needed to stay stuck (critical force) is
    compared with the slip force, and violators slip in the direction of that force.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import _jit as _jit_module
from ._jit import jit as _jit
from ._jit import jit_inline as _jit_inline
from ._jit import jit_plain as _jit_plain
from ._jit import sibling

jit = _jit(globals())
jit_inline = _jit_inline(globals())
jit_plain = _jit_plain(globals())
jit_plain_inline = _jit_plain(globals(), inline=True)
_linalg = sibling(globals(), "linalg")
dot, expm_into, matvec, matvec_into, quadratic, van_loan_into = (
    _linalg.dot,
    _linalg.expm_into,
    _linalg.matvec,
    _linalg.matvec_into,
    _linalg.quadratic,
    _linalg.van_loan_into,
)
copy_into, dot_at, dot_at2, matvec_at, quadratic_at = (
    _linalg.copy_into,
    _linalg.dot_at,
    _linalg.dot_at2,
    _linalg.matvec_at,
    _linalg.quadratic_at,
)
rounding_scale_at, rounding_scale_at2 = _linalg.rounding_scale_at, _linalg.rounding_scale_at2
newton_step = _linalg.newton_step
anderson_push, anderson_iterate = _linalg.anderson_push, _linalg.anderson_iterate
build_series, series_state, series_energy_pairs = (
    _linalg.build_series,
    _linalg.series_state,
    _linalg.series_energy_pairs,
)
SERIES_TERMS = _linalg.SERIES_TERMS
builtin_law = sibling(globals(), "law_kernels").builtin_law
#: the law dispatch the loop calls: built-in laws, or a variant's user law (see make_user_run)
law_dispatch = globals().get("_FRICDAMP_LAW") or builtin_law

METHOD_EXACT = 0
METHOD_LU2006 = 1
#: a Newton step beyond the trust region, tried whole first, is kept where its residual
#: is below this fraction of the iterate's (steady_state's Python loop reads it too)
FULL_STEP_GAIN = 0.5

STATUS_OK = 0
STATUS_NEEDS_LAW = 1  # a plain-Python law must be sampled at the returned step
STATUS_BAD_LAW_OUTPUT = 2  # a law returned a negative or non-finite normal force
STATUS_NONFINITE = 3  # the state became non-finite
STATUS_ZENO = 4  # too many mode changes inside one step could not be resolved
STATUS_SINGULAR = 5  # lu2006 critical-force system singular

STATUS_MESSAGES = {
    STATUS_OK: "ok",
    STATUS_NEEDS_LAW: "a Python law needs sampling",
    STATUS_BAD_LAW_OUTPUT: "a control law returned a negative or non-finite normal force",
    STATUS_NONFINITE: "the state became non-finite",
    STATUS_ZENO: "too many stick-slip changes inside one step (unresolved accumulation)",
    STATUS_SINGULAR: "the critical-force system of lu2006 was singular",
}

KIND_PYTHON = -1
MAX_EVENTS_PER_STEP = 2000  # a real accumulation (Zeno) reaches any bound
ZENO_RESOLVE_AFTER = 16
FORCE_TOLERANCE = 1e-12  # relative tolerance on force limits (mu_s N)
NO_EVENT = 1e300
EXOSYSTEM_RESET = 32  # steps between resets of the harmonic exosystem to cos, sin

# indices into the integer bookkeeping array `counters`
C_STEP = 0  # next step to take
C_SAVE = 1  # next position in save_steps
C_EVENTS = 2  # total mode changes
C_MAX_EVENTS = 3  # most mode changes in one step
C_ZENO = 4  # accumulations resolved into sticking
C_NEXT_LAW = 5  # next step at which some law is sampled
N_COUNTERS = 6

ADVANCE_LAWS = -1  # _advance: a plain-Python or user law is due at step counters[C_STEP]

# indices into the per-contact statistics array `contact_stats` (nc, N_CONTACT_STATS)
S_STUCK_TIME = 0
S_STICK_EVENTS = 1
S_SLIP_EVENTS = 2
S_MAX_FORCE = 3
S_SLIDING_DISTANCE = 4
N_CONTACT_STATS = 5


@jit_inline
def _mask(stuck):
    mask = 0
    for c in range(stuck.shape[0]):
        if stuck[c]:
            mask |= 1 << c
    return mask


@jit_inline
def _sign(value):
    return 1.0 if value >= 0.0 else -1.0


@jit_plain_inline
def _reset_exosystem(y, t, offset_w, omegas, n_series, series_values, step, dt):
    """Exosystem values at time t = step * dt.

    Harmonic pairs are propagated exactly by the step matrices (a rotation); every
    EXOSYSTEM_RESET steps they are reset to cos and sin of omega t so that rounding cannot
    accumulate (a few ulps at most). Sampled force series get their value and slope every
    step.
    """
    if step % EXOSYSTEM_RESET == 0:
        for i in range(omegas.shape[0]):
            y[offset_w + 2 * i] = np.cos(omegas[i] * t)
            y[offset_w + 2 * i + 1] = np.sin(omegas[i] * t)
    base = offset_w + 2 * omegas.shape[0]
    last = series_values.shape[0] - 1
    for j in range(n_series):
        k0 = min(step, last)
        k1 = min(step + 1, last)
        y[base + 2 * j] = series_values[k0, j]
        y[base + 2 * j + 1] = (series_values[k1, j] - series_values[k0, j]) / dt


@jit_inline
def _contact_force(c, y, stuck, method, is_jenkins, force_rows, force_rows_zoh):
    """Friction force of contact c (resisting positive deformation rate), N."""
    if method == METHOD_EXACT:
        return dot_at2(force_rows, _mask(stuck), c, y)
    # lu2006: Coulomb forces are held inputs; only the Jenkins bits select the mode
    mask = 0
    for d in range(stuck.shape[0]):
        if stuck[d] and is_jenkins[d]:
            mask |= 1 << d
    return dot_at2(force_rows_zoh, mask, c, y)


@jit_inline
def _hermite_min(g0, g1, d0, d1):
    """Minimum of the cubic Hermite interpolant on s in (0, 1): (s_min, p_min).

    p(0) = g0, p(1) = g1, p'(0) = d0, p'(1) = d1 (derivatives scaled by the span).
    Returns s_min = -1 when the cubic has no interior minimum.
    """
    a = 2.0 * g0 - 2.0 * g1 + d0 + d1
    b = -3.0 * g0 + 3.0 * g1 - 2.0 * d0 - d1
    best_s = -1.0
    best_p = NO_EVENT
    # p'(s) = 3 a s^2 + 2 b s + d0
    qa = 3.0 * a
    qb = 2.0 * b
    r0 = -1.0
    r1 = -1.0
    if abs(qa) < 1e-300:
        if abs(qb) > 1e-300:
            r0 = -d0 / qb
    else:
        disc = qb * qb - 4.0 * qa * d0
        if disc >= 0.0:
            sq = np.sqrt(disc)
            r0 = (-qb - sq) / (2.0 * qa)
            r1 = (-qb + sq) / (2.0 * qa)
    if 0.0 < r0 < 1.0:
        best_p = ((a * r0 + b) * r0 + d0) * r0 + g0
        best_s = r0
    if 0.0 < r1 < 1.0:
        p = ((a * r1 + b) * r1 + d0) * r1 + g0
        if p < best_p:
            best_p = p
            best_s = r1
    return best_s, best_p


@jit_plain
def _piece_state(a_mode, y0, tau, series, count, h, out, matrices):
    """out = y(tau) = exp(a_mode tau) y0, from the piece's Taylor vectors when they exist.

    matrices: scratch of shape (5, 2n + 1, 2n) (see the workspace in run).
    """
    if count > 0:
        series_state(series, count, tau / h, out)
    else:
        n = y0.shape[0]
        expm_into(matrices[0, :n, :n], a_mode, tau, matrices[1:3, : n + 1, :n])
        matvec_into(out, matrices[0, :n, :n], y0)


@jit_plain
def _evaluate(a_mode, y0, tau, row, rate_row, scale, offset, series, count, h, buffer, matrices):
    """Event function scale * row . y(tau) + offset and its time derivative."""
    _piece_state(a_mode, y0, tau, series, count, h, buffer, matrices)
    return scale * dot(row, buffer) + offset, scale * dot(rate_row, buffer)


@jit_inline
def _quiet(g0, g1, d0, d1, h, tol):
    """True when g certainly stays above tol over the piece (no event to look for).

    The cubic Hermite interpolant is >= min(g0, g1) - max|d h - (g1 - g0)| / 4.
    """
    delta = g1 - g0
    spread = max(abs(d0 * h - delta), abs(d1 * h - delta))
    return min(g0, g1) - 0.25 * spread > tol


@jit_plain
def _first_root(
    a_mode,
    y0,
    h,
    row,
    rate_row,
    scale,
    offset,
    g0,
    g1,
    d0,
    d1,
    tol,
    series,
    count,
    buffer,
    matrices,
):
    """First time in [0, h] at which g = scale * row . y + offset falls below -tol.

    g0, g1 are g at both ends, d0, d1 its time derivatives. A violation is detected at the
    end of the piece or, through the cubic Hermite interpolant, at an interior dip; it is
    then bracketed and located by Newton's method safeguarded by bisection. Returns
    NO_EVENT when g stays >= -tol, 0.0 for a violation from the start.
    """
    if g0 < -tol:
        return 0.0
    if _quiet(g0, g1, d0, d1, h, tol):
        return NO_EVENT
    hi = NO_EVENT
    if g1 < -tol:
        hi = h
    s_min, p_min = _hermite_min(g0, g1, d0 * h, d1 * h)
    if s_min > 0.0 and p_min < -tol and s_min * h < hi:
        gm, _ = _evaluate(
            a_mode, y0, s_min * h, row, rate_row, scale, offset, series, count, h, buffer, matrices
        )
        if gm < -tol:
            hi = s_min * h
    if hi == NO_EVENT:
        return NO_EVENT
    lo = 0.0
    glo = g0
    shift = 0.0
    if g0 <= tol:
        # starts on the boundary: it must first move inwards (g > 0) for a later crossing
        s_max, p_neg = _hermite_min(-g0, -g1, -d0 * h, -d1 * h)
        gm = 0.0
        if s_max > 0.0 and s_max * h < hi and -p_neg > 0.0:
            gm, _ = _evaluate(
                a_mode,
                y0,
                s_max * h,
                row,
                rate_row,
                scale,
                offset,
                series,
                count,
                h,
                buffer,
                matrices,
            )
        if gm > 0.0:
            lo = s_max * h
            glo = gm
        elif d0 > 0.0 and g0 > -tol:
            # moving inwards (d0 is exact; g near the boundary is rounding noise), by less
            # than rounding can show: the event is its return through -tol, not the start
            # (else a contact released a hair before its true crossing chatters between
            # stick and slip without time advancing)
            shift = tol
            glo = g0 + tol
        else:
            return 0.0
    ghi, _ = _evaluate(
        a_mode, y0, hi, row, rate_row, scale, offset + shift, series, count, h, buffer, matrices
    )
    if ghi >= 0.0:
        return hi
    # safeguarded Newton on [lo, hi] with g(lo) > 0 > g(hi) (g shifted by `shift`)
    tau = lo + (hi - lo) * glo / (glo - ghi)
    for _ in range(100):
        g, d = _evaluate(
            a_mode,
            y0,
            tau,
            row,
            rate_row,
            scale,
            offset + shift,
            series,
            count,
            h,
            buffer,
            matrices,
        )
        if g == 0.0:
            return tau
        if g > 0.0:
            lo = tau
        else:
            hi = tau
        if hi - lo <= 4e-16 * max(hi, 1e-300):
            break
        new = tau - g / d if d != 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - tau) <= 2e-16 * max(abs(tau), 1e-300):
            tau = new
            break
        tau = new
    return tau


@jit_plain
def _partial_piece_energy(
    y0, tau, mask, a_modes, q_input, q_viscous, energy_factors, energy, workspace, count, h
):
    """Add the exact input work and viscous dissipation over a piece of length tau < step."""
    series, _, pair_p, pair_q, matrices = workspace
    if count > 0:
        s = tau / h
        energy[0] += series_energy_pairs(
            series, count, energy_factors[mask, 0], s, h, pair_p, pair_q
        )
        energy[1] += series_energy_pairs(
            series, count, energy_factors[mask, 1], s, h, pair_p, pair_q
        )
    else:
        n = y0.shape[0]
        integral = matrices[4, :n, :n]
        van_loan_into(integral, a_modes[mask], q_input[mask], tau, matrices)
        energy[0] += quadratic(integral, y0)
        van_loan_into(integral, a_modes[mask], q_viscous, tau, matrices)
        energy[1] += quadratic(integral, y0)


@jit_inline
def _piece_contacts(y0, y1, tau, stuck, g_offset, deformation_rows, energy, contact_stats):
    """Add friction dissipation, stuck time and sliding distance over one piece."""
    for c in range(stuck.shape[0]):
        if stuck[c]:
            contact_stats[c, S_STUCK_TIME] += tau
        else:
            du = dot_at(deformation_rows, c, y1) - dot_at(deformation_rows, c, y0)
            energy[2 + c] += y0[g_offset + c] * du
            contact_stats[c, S_SLIDING_DISTANCE] += abs(du)


@jit_inline
def _accumulate_piece(
    y0,
    y1,
    tau,
    full,
    mask,
    a_modes,
    q_input,
    q_viscous,
    energy_factors,
    w_input,
    w_viscous,
    stuck,
    g_offset,
    deformation_rows,
    energy,
    contact_stats,
    workspace,
    count,
    h,
):
    """Add the exact input work, viscous and friction dissipation over one piece."""
    if full:
        energy[0] += quadratic_at(w_input, mask, y0)
        energy[1] += quadratic_at(w_viscous, mask, y0)
    elif tau > 0.0:
        _partial_piece_energy(
            y0, tau, mask, a_modes, q_input, q_viscous, energy_factors, energy, workspace, count, h
        )
    _piece_contacts(y0, y1, tau, stuck, g_offset, deformation_rows, energy, contact_stats)


@jit_inline
def _project(y, projection, mask, masses, c, energy, buffer):
    """Apply the stick projection of mode `mask` (zero relative rates) and book the kinetic
    energy it removes (an impulsive friction, at most rounding-level at a located event) on
    contact c. `buffer` is scratch space of y's size."""
    before = _twice_kinetic(masses, y)
    matvec_at(buffer, projection, mask, y)
    copy_into(y, buffer)
    energy[2 + c] += 0.5 * (before - _twice_kinetic(masses, y))


@jit_inline
def _twice_kinetic(masses, y):
    """v' M v (twice the kinetic energy, J) of the state y; masses is the mass matrix M."""
    n = masses.shape[0]
    total = 0.0
    for i in range(n):
        row = 0.0
        for j in range(n):
            row += masses[i, j] * y[n + j]
        total += row * y[n + i]
    return total


@jit_plain
def _release(
    c,
    y,
    stuck,
    sigma,
    normal,
    is_jenkins,
    mu_kinetic,
    tangential_stiffness,
    g_offset,
    force_old,
    direction,
    energy,
    contact_stats,
):
    """Stuck contact c starts slipping in `direction`; Jenkins releases spring energy.

    A Jenkins slider whose holding force exceeds the new slip force jumps at once by the
    difference over kt (the spring relaxes to the slip force): that is sliding too.
    """
    force_new = direction * mu_kinetic[c] * normal[c]
    if is_jenkins[c]:
        energy[2 + c] += (force_old * force_old - force_new * force_new) / (
            2.0 * tangential_stiffness[c]
        )
        contact_stats[c, S_SLIDING_DISTANCE] += abs(force_old - force_new) / tangential_stiffness[c]
    y[g_offset + c] = force_new
    stuck[c] = 0
    sigma[c] = direction
    contact_stats[c, S_SLIP_EVENTS] += 1.0


@jit_plain
def _enforce_limits(
    y,
    stuck,
    sigma,
    normal,
    method,
    is_jenkins,
    mu_kinetic,
    mu_static,
    tangential_stiffness,
    g_offset,
    force_rows,
    force_rows_zoh,
    projection,
    energy,
    contact_stats,
):
    """Release stuck contacts whose holding force exceeds mu_s N, worst first, until none."""
    nc = stuck.shape[0]
    for _ in range(nc + 1):
        worst = -1
        worst_ratio = 1.0 + FORCE_TOLERANCE
        worst_force = 0.0
        for c in range(nc):
            if not stuck[c]:
                continue
            force = _contact_force(c, y, stuck, method, is_jenkins, force_rows, force_rows_zoh)
            limit = mu_static[c] * normal[c]
            if method == METHOD_EXACT:
                noise = 1e-14 * rounding_scale_at2(force_rows, _mask(stuck), c, y)
            else:
                noise = 1e-14 * abs(y[g_offset + c])
            if limit <= 0.0 and is_jenkins[c]:
                ratio = np.inf
            elif abs(force) <= limit + noise:
                ratio = 0.0
            else:
                ratio = abs(force) / max(limit, 1e-300)
            if ratio > worst_ratio:
                worst_ratio = ratio
                worst = c
                worst_force = force
        if worst < 0:
            return
        _release(
            worst,
            y,
            stuck,
            sigma,
            normal,
            is_jenkins,
            mu_kinetic,
            tangential_stiffness,
            g_offset,
            worst_force,
            _sign(worst_force),
            energy,
            contact_stats,
        )


@jit_plain
def _set_normal(
    c,
    value,
    y,
    stuck,
    sigma,
    normal,
    method,
    is_jenkins,
    mu_kinetic,
    tangential_stiffness,
    g_offset,
    deformation_rows,
    rate_rows,
    force_rows,
    force_rows_zoh,
    projection,
    energy,
    contact_stats,
    buffer,
):
    """Apply a new normal force to contact c (limits are enforced afterwards)."""
    old = normal[c]
    if value == old:
        return
    normal[c] = value
    if stuck[c]:
        return
    if is_jenkins[c]:
        force = y[g_offset + c]
        if abs(force) <= mu_kinetic[c] * value and value > 0.0:
            # the slider grips again: stuck, with the spring force continuous
            stuck[c] = 1
            y[g_offset + c] = tangential_stiffness[c] * dot(deformation_rows[c], y) - force
            contact_stats[c, S_STICK_EVENTS] += 1.0
        else:
            direction = sigma[c] if force == 0.0 else _sign(force)
            force_new = direction * mu_kinetic[c] * value
            energy[2 + c] += (force * force - force_new * force_new) / (
                2.0 * tangential_stiffness[c]
            )
            # the slider jumps to the lower slip force: sliding, as in _release
            contact_stats[c, S_SLIDING_DISTANCE] += abs(force - force_new) / tangential_stiffness[c]
            y[g_offset + c] = force_new
            sigma[c] = direction
    else:
        rate = dot(rate_rows[c], y)
        if rate != 0.0:
            sigma[c] = _sign(rate)
            y[g_offset + c] = sigma[c] * mu_kinetic[c] * value
        elif value > 0.0:
            stuck[c] = 1
            y[g_offset + c] = 0.0
            if method == METHOD_EXACT:
                matvec_at(buffer, projection, _mask(stuck), y)
                copy_into(y, buffer)
        else:
            y[g_offset + c] = 0.0


@jit_plain
def _transition(
    c,
    direction,
    y,
    stuck,
    sigma,
    normal,
    is_jenkins,
    mu_kinetic,
    mu_static,
    tangential_stiffness,
    g_offset,
    deformation_rows,
    force_rows,
    projection,
    energy,
    contact_stats,
    masses,
    buffer,
):
    """Mode change of contact c at an event located inside the step (exact method)."""
    mask = _mask(stuck)
    if stuck[c]:
        force = dot_at2(force_rows, mask, c, y)
        _release(
            c,
            y,
            stuck,
            sigma,
            normal,
            is_jenkins,
            mu_kinetic,
            tangential_stiffness,
            g_offset,
            force,
            direction,
            energy,
            contact_stats,
        )
        return
    # slipping contact whose deformation rate reached zero
    if is_jenkins[c]:
        force = y[g_offset + c]
        stuck[c] = 1
        y[g_offset + c] = tangential_stiffness[c] * dot_at(deformation_rows, c, y) - force
        contact_stats[c, S_STICK_EVENTS] += 1.0
        return
    trial = mask | (1 << c)
    force = dot_at2(force_rows, trial, c, y)
    noise = 1e-14 * rounding_scale_at2(force_rows, trial, c, y)
    if abs(force) <= mu_static[c] * normal[c] * (1.0 + FORCE_TOLERANCE) + noise:
        stuck[c] = 1
        y[g_offset + c] = 0.0
        _project(y, projection, trial, masses, c, energy, buffer)
        contact_stats[c, S_STICK_EVENTS] += 1.0
    else:
        # reversal: the relative rate is zero here by definition of the event
        _project(y, projection, trial, masses, c, energy, buffer)
        sigma[c] = _sign(force)
        y[g_offset + c] = sigma[c] * mu_kinetic[c] * normal[c]


@jit_inline
def _contact_quiet(
    c,
    mask,
    y,
    y_end,
    h,
    stuck,
    sigma,
    normal,
    mu_static,
    rate_rows,
    force_rows,
    force_rate_rows,
    rate_rate_rows,
):
    """True when contact c certainly keeps its mode over the piece y -> y_end of length h:
    each of its event functions stays inside its bound by the Hermite test (no root to seek).
    """
    if stuck[c]:
        limit = mu_static[c] * normal[c]
        f0 = dot_at2(force_rows, mask, c, y)
        f1 = dot_at2(force_rows, mask, c, y_end)
        d0 = dot_at2(force_rate_rows, mask, c, y)
        d1 = dot_at2(force_rate_rows, mask, c, y_end)
        tol = FORCE_TOLERANCE * limit + 1e-14 * max(
            rounding_scale_at2(force_rows, mask, c, y),
            rounding_scale_at2(force_rows, mask, c, y_end),
        )
        for direction in (1.0, -1.0):
            g0 = limit - direction * f0
            g1 = limit - direction * f1
            if not (g0 >= 0.0 and _quiet(g0, g1, -direction * d0, -direction * d1, h, tol)):
                return False
        return True
    if mu_static[c] * normal[c] == 0.0:
        return True  # open contact: zero force whatever the direction
    s = sigma[c]
    d0 = s * dot_at2(rate_rate_rows, mask, c, y)
    d1 = s * dot_at2(rate_rate_rows, mask, c, y_end)
    tol = 1e-13 * (abs(d0) + abs(d1)) * h + 1e-14 * max(
        rounding_scale_at(rate_rows, c, y), rounding_scale_at(rate_rows, c, y_end)
    )
    g0 = s * dot_at(rate_rows, c, y)
    g1 = s * dot_at(rate_rows, c, y_end)
    return g0 >= 0.0 and _quiet(g0, g1, d0, d1, h, tol)


@jit_inline
def _remove_stuck_drift(y, stuck, is_jenkins, projection, masses, energy, buffer):
    """Stuck Coulomb rates are zero in exact arithmetic: project out their rounding drift."""
    for c in range(stuck.shape[0]):
        if stuck[c] and not is_jenkins[c]:
            _project(y, projection, _mask(stuck), masses, c, energy, buffer)
            break


@jit_plain_inline
def _step_quiet(
    y,
    dt,
    stuck,
    sigma,
    normal,
    is_jenkins,
    mu_static,
    g_offset,
    deformation_rows,
    rate_rows,
    phi_modes,
    force_rows,
    force_rate_rows,
    rate_rate_rows,
    projection,
    w_input,
    w_viscous,
    energy,
    contact_stats,
    masses,
    y_end,
    buffer,
):
    """The common step: no contact comes near a mode change (every one passes
    _contact_quiet over the whole step). Then y advances by dt and energies and statistics
    are booked exactly as _step_exact would, and True is returned; otherwise nothing changes
    and False is returned (take _step_exact).

    Compiled without reference counting (see _jit.jit_plain): with it, the atomic updates
    on its array arguments took three times this step's arithmetic.
    """
    mask = _mask(stuck)
    matvec_at(y_end, phi_modes, mask, y)
    for c in range(stuck.shape[0]):
        if not _contact_quiet(
            c,
            mask,
            y,
            y_end,
            dt,
            stuck,
            sigma,
            normal,
            mu_static,
            rate_rows,
            force_rows,
            force_rate_rows,
            rate_rate_rows,
        ):
            return False
    energy[0] += quadratic_at(w_input, mask, y)
    energy[1] += quadratic_at(w_viscous, mask, y)
    _piece_contacts(y, y_end, dt, stuck, g_offset, deformation_rows, energy, contact_stats)
    copy_into(y, y_end)
    _remove_stuck_drift(y, stuck, is_jenkins, projection, masses, energy, buffer)
    return True


@jit_plain
def _step_exact(
    y,
    dt,
    stuck,
    sigma,
    normal,
    is_jenkins,
    mu_kinetic,
    mu_static,
    tangential_stiffness,
    g_offset,
    deformation_rows,
    rate_rows,
    a_modes,
    phi_modes,
    force_rows,
    force_rate_rows,
    rate_rate_rows,
    projection,
    q_input,
    q_viscous,
    energy_factors,
    w_input,
    w_viscous,
    energy,
    contact_stats,
    counters,
    y_end,
    buffer,
    workspace,
    masses,
):
    """Advance y by one step dt, locating every mode change inside it. Returns a status.

    y_end and buffer are scratch vectors of y's size; workspace as in run.
    """
    series, magnitude, _, _, matrices = workspace
    nc = stuck.shape[0]
    remaining = dt
    full = True
    events = 0
    while True:
        mask = _mask(stuck)
        # Taylor vectors of this piece: built when first needed (-1 = not built)
        count = -1
        if full:
            matvec_at(y_end, phi_modes, mask, y)
        else:
            count = build_series(a_modes[mask], y, remaining, series, magnitude)
            _piece_state(a_modes[mask], y, remaining, series, count, remaining, y_end, matrices)
        best_tau = NO_EVENT
        best_c = -1
        best_direction = 0.0
        for c in range(nc):
            if _contact_quiet(
                c,
                mask,
                y,
                y_end,
                remaining,
                stuck,
                sigma,
                normal,
                mu_static,
                rate_rows,
                force_rows,
                force_rate_rows,
                rate_rate_rows,
            ):
                continue
            if stuck[c]:
                limit = mu_static[c] * normal[c]
                f0 = dot_at2(force_rows, mask, c, y)
                f1 = dot_at2(force_rows, mask, c, y_end)
                d0 = dot_at2(force_rate_rows, mask, c, y)
                d1 = dot_at2(force_rate_rows, mask, c, y_end)
                tol = FORCE_TOLERANCE * limit + 1e-14 * max(
                    rounding_scale_at2(force_rows, mask, c, y),
                    rounding_scale_at2(force_rows, mask, c, y_end),
                )
                for direction in (1.0, -1.0):
                    # g = limit - direction * f >= 0 while stuck
                    g0 = limit - direction * f0
                    g1 = limit - direction * f1
                    if g0 >= 0.0 and _quiet(
                        g0, g1, -direction * d0, -direction * d1, remaining, tol
                    ):
                        continue
                    if count < 0:
                        count = build_series(a_modes[mask], y, remaining, series, magnitude)
                    tau = _first_root(
                        a_modes[mask],
                        y,
                        remaining,
                        force_rows[mask, c],
                        force_rate_rows[mask, c],
                        -direction,
                        limit,
                        limit - direction * f0,
                        limit - direction * f1,
                        -direction * d0,
                        -direction * d1,
                        tol,
                        series,
                        count,
                        buffer,
                        matrices,
                    )
                    if tau < best_tau:
                        best_tau = tau
                        best_c = c
                        best_direction = direction
            else:
                if mu_static[c] * normal[c] == 0.0:
                    continue  # open contact: zero force whatever the direction
                s = sigma[c]
                d0 = s * dot_at2(rate_rate_rows, mask, c, y)
                d1 = s * dot_at2(rate_rate_rows, mask, c, y_end)
                # rounding-level rates (a rate just projected to zero, or a difference of two
                # equal velocities) are not crossings
                tol = 1e-13 * (abs(d0) + abs(d1)) * remaining + 1e-14 * max(
                    rounding_scale_at(rate_rows, c, y), rounding_scale_at(rate_rows, c, y_end)
                )
                g0 = s * dot_at(rate_rows, c, y)
                g1 = s * dot_at(rate_rows, c, y_end)
                if g0 >= 0.0 and _quiet(g0, g1, d0, d1, remaining, tol):
                    continue
                if count < 0:
                    count = build_series(a_modes[mask], y, remaining, series, magnitude)
                tau = _first_root(
                    a_modes[mask],
                    y,
                    remaining,
                    rate_rows[c],
                    rate_rate_rows[mask, c],
                    s,
                    0.0,
                    g0,
                    g1,
                    d0,
                    d1,
                    tol,
                    series,
                    count,
                    buffer,
                    matrices,
                )
                if tau < best_tau:
                    best_tau = tau
                    best_c = c
                    best_direction = 0.0
        if best_c < 0 or best_tau >= remaining:
            _accumulate_piece(
                y,
                y_end,
                remaining,
                full,
                mask,
                a_modes,
                q_input,
                q_viscous,
                energy_factors,
                w_input,
                w_viscous,
                stuck,
                g_offset,
                deformation_rows,
                energy,
                contact_stats,
                workspace,
                count,
                remaining,
            )
            copy_into(y, y_end)
            break
        # the state at the event (y_end is recomputed for the next piece)
        y_event = y_end
        _piece_state(a_modes[mask], y, best_tau, series, count, remaining, y_event, matrices)
        _accumulate_piece(
            y,
            y_event,
            best_tau,
            False,
            mask,
            a_modes,
            q_input,
            q_viscous,
            energy_factors,
            w_input,
            w_viscous,
            stuck,
            g_offset,
            deformation_rows,
            energy,
            contact_stats,
            workspace,
            count,
            remaining,
        )
        copy_into(y, y_event)
        _transition(
            best_c,
            best_direction,
            y,
            stuck,
            sigma,
            normal,
            is_jenkins,
            mu_kinetic,
            mu_static,
            tangential_stiffness,
            g_offset,
            deformation_rows,
            force_rows,
            projection,
            energy,
            contact_stats,
            masses,
            buffer,
        )
        _enforce_limits(
            y,
            stuck,
            sigma,
            normal,
            METHOD_EXACT,
            is_jenkins,
            mu_kinetic,
            mu_static,
            tangential_stiffness,
            g_offset,
            force_rows,
            force_rows,
            projection,
            energy,
            contact_stats,
        )
        remaining -= best_tau
        full = False
        events += 1
        if events >= ZENO_RESOLVE_AFTER:
            # accumulation of ever-shorter slips: stick every slipping Coulomb contact at
            # rest whose holding force is within the static limit (to a looser tolerance)
            resolved = False
            for c in range(nc):
                if stuck[c] or is_jenkins[c]:
                    continue
                trial = _mask(stuck) | (1 << c)
                force = dot_at2(force_rows, trial, c, y)
                rate = dot_at(rate_rows, c, y)
                scale = abs(dot_at2(rate_rate_rows, _mask(stuck), c, y)) * dt
                # at rest, and strictly inside the limit (a force at the limit would be
                # released at once, and sticking it again would loop)
                if abs(rate) <= 1e-9 * scale and abs(force) < mu_static[c] * normal[c] * (
                    1.0 - 1e-9
                ):
                    stuck[c] = 1
                    y[g_offset + c] = 0.0
                    _project(y, projection, trial, masses, c, energy, buffer)
                    resolved = True
            if resolved:
                counters[C_ZENO] += 1
        if events >= MAX_EVENTS_PER_STEP:
            return 4  # STATUS_ZENO
        if remaining <= 1e-15 * dt:
            break
    _remove_stuck_drift(y, stuck, is_jenkins, projection, masses, energy, buffer)
    counters[C_EVENTS] += events
    if events > counters[C_MAX_EVENTS]:
        counters[C_MAX_EVENTS] = events
    return 0


@jit
def _step_lu(
    y,
    dt,
    t_next,
    stuck,
    sigma,
    normal,
    is_jenkins,
    mu_kinetic,
    mu_static,
    tangential_stiffness,
    g_offset,
    offset_w,
    omegas,
    deformation_rows,
    rate_rows,
    phi_zoh,
    force_rows_zoh,
    w_input_zoh,
    w_viscous_zoh,
    energy,
    contact_stats,
    counters,
):
    """One fixed step of the lu2006 method. Returns a status."""
    nc = stuck.shape[0]
    y0 = y.copy()
    force_start = np.zeros(nc)
    trial = np.zeros(nc, dtype=np.int64)
    for c in range(nc):
        mask_now = 0
        for d in range(nc):
            if stuck[d] and is_jenkins[d]:
                mask_now |= 1 << d
        force_start[c] = dot_at2(force_rows_zoh, mask_now, c, y0)
    for c in range(nc):
        if mu_static[c] * normal[c] > 0.0:
            trial[c] = 1
            if is_jenkins[c]:
                # stuck representation: g = kt s = kt u - f
                y0[g_offset + c] = (
                    tangential_stiffness[c] * dot_at(deformation_rows, c, y0) - force_start[c]
                )
            else:
                y0[g_offset + c] = 0.0
        else:
            trial[c] = 0
            y0[g_offset + c] = 0.0
    y_end = np.empty_like(y0)
    mask = 0
    for _ in range(nc + 1):
        mask = 0
        for c in range(nc):
            if trial[c] and is_jenkins[c]:
                mask |= 1 << c
        phi = phi_zoh[mask]
        y_end[:] = matvec(phi, y0)
        for i in range(omegas.shape[0]):
            y_end[offset_w + 2 * i] = np.cos(omegas[i] * t_next)
            y_end[offset_w + 2 * i + 1] = np.sin(omegas[i] * t_next)
        # critical forces of the trial-stuck Coulomb contacts: zero relative rate at step end
        m = 0
        for c in range(nc):
            if trial[c] and not is_jenkins[c]:
                m += 1
        if m > 0:
            index = np.empty(m, dtype=np.int64)
            k = 0
            for c in range(nc):
                if trial[c] and not is_jenkins[c]:
                    index[k] = c
                    k += 1
            system = np.empty((m, m))
            rhs = np.empty(m)
            for i in range(m):
                rhs[i] = -dot(rate_rows[index[i]], y_end)
                for j in range(m):
                    system[i, j] = dot(rate_rows[index[i]], phi[:, g_offset + index[j]])
            if abs(np.linalg.det(system)) < 1e-300:
                return 5  # STATUS_SINGULAR
            critical = np.linalg.solve(system, rhs)
            for j in range(m):
                c = index[j]
                y0[g_offset + c] = critical[j]
                for i in range(y_end.shape[0]):
                    y_end[i] += phi[i, g_offset + c] * critical[j]
        worst = -1
        worst_ratio = 1.0 + FORCE_TOLERANCE
        worst_force = 0.0
        for c in range(nc):
            if not trial[c]:
                continue
            if is_jenkins[c]:
                force = (
                    tangential_stiffness[c] * dot_at(deformation_rows, c, y_end) - y0[g_offset + c]
                )
            else:
                force = y0[g_offset + c]
            ratio = abs(force) / (mu_static[c] * normal[c])
            if ratio > worst_ratio:
                worst_ratio = ratio
                worst = c
                worst_force = force
        if worst < 0:
            break
        trial[worst] = 0
        y0[g_offset + worst] = _sign(worst_force) * mu_kinetic[worst] * normal[worst]
    # energy over the step, with the held inputs in y0
    energy[0] += quadratic_at(w_input_zoh, mask, y0)
    energy[1] += quadratic_at(w_viscous_zoh, mask, y0)
    for c in range(nc):
        du = dot_at(deformation_rows, c, y_end) - dot_at(deformation_rows, c, y0)
        if trial[c] and is_jenkins[c]:
            contact_stats[c, S_STUCK_TIME] += dt
            continue
        held = y0[g_offset + c]
        work = held * du
        if is_jenkins[c]:
            work -= (held * held - force_start[c] * force_start[c]) / (
                2.0 * tangential_stiffness[c]
            )
        energy[2 + c] += work
        if trial[c]:
            contact_stats[c, S_STUCK_TIME] += dt
        else:
            contact_stats[c, S_SLIDING_DISTANCE] += abs(du)
    for c in range(nc):
        was_stuck = stuck[c]
        if trial[c]:
            stuck[c] = 1
            if not was_stuck:
                contact_stats[c, S_STICK_EVENTS] += 1.0
        else:
            if was_stuck:
                contact_stats[c, S_SLIP_EVENTS] += 1.0
            stuck[c] = 0
            sigma[c] = _sign(y0[g_offset + c]) if y0[g_offset + c] != 0.0 else sigma[c]
    y[:] = y_end
    for c in range(nc):
        y[g_offset + c] = y0[g_offset + c]
    return 0


@jit_plain
def _observe(
    c,
    y,
    t,
    stuck,
    normal,
    method,
    is_jenkins,
    deformation_rows,
    rate_rows,
    force_rows,
    force_rows_zoh,
    contact_dof,
    n_dof,
    out,
):
    """Fill `out` with the observation of contact c (layout of laws.OBSERVATION_FIELDS)."""
    out[0] = t
    out[1] = dot_at(deformation_rows, c, y)
    out[2] = dot_at(rate_rows, c, y)
    out[3] = _contact_force(c, y, stuck, method, is_jenkins, force_rows, force_rows_zoh)
    out[4] = normal[c]
    out[5] = y[contact_dof[c]]
    out[6] = y[n_dof + contact_dof[c]]


@jit_plain_inline
def _save_if_due(k, t, method, system, state, outputs):
    """Write the sample of step k (time t) when k is the next step to save."""
    save_steps, out_time, out_x, out_v, out_force, out_normal, out_stuck = outputs[:7]
    out_energy, out_stored, out_deformation = outputs[7:]
    y, stuck, _, normal, energy, _, _, counters = state
    position = counters[C_SAVE]
    if position >= save_steps.shape[0] or save_steps[position] != k:
        return
    n_dof, _, _, masses, is_jenkins, _, _, tangential_stiffness, _, deformation_rows = system[:10]
    force_rows = system[13]
    force_rows_zoh = system[23]
    element_rows, element_stiffness = system[29], system[30]
    out_time[position] = t
    stored = 0.0
    for i in range(n_dof):
        out_x[position, i] = y[i]
        out_v[position, i] = y[n_dof + i]
    stored += 0.5 * _twice_kinetic(masses, y)
    for e in range(element_rows.shape[0]):
        d = dot_at(element_rows, e, y)
        stored += 0.5 * element_stiffness[e] * d * d
    for c in range(stuck.shape[0]):
        force = _contact_force(c, y, stuck, method, is_jenkins, force_rows, force_rows_zoh)
        out_force[position, c] = force
        out_normal[position, c] = normal[c]
        out_stuck[position, c] = stuck[c] != 0
        out_deformation[position, c] = dot_at(deformation_rows, c, y)
        if is_jenkins[c]:
            stored += force * force / (2.0 * tangential_stiffness[c])
    for j in range(energy.shape[0]):
        out_energy[j, position] = energy[j]
    out_stored[position] = stored
    counters[C_SAVE] = position + 1


@jit_plain_inline
def _step_statistics(
    y, n_dof, stuck, method, is_jenkins, force_rows, force_rows_zoh, dof_stats, contact_stats
):
    """Update the running maxima after a step; False when the state is not finite."""
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return False
    for i in range(n_dof):
        if abs(y[i]) > dof_stats[i, 0]:
            dof_stats[i, 0] = abs(y[i])
        if abs(y[n_dof + i]) > dof_stats[i, 1]:
            dof_stats[i, 1] = abs(y[n_dof + i])
    for c in range(stuck.shape[0]):
        force = abs(_contact_force(c, y, stuck, method, is_jenkins, force_rows, force_rows_zoh))
        if force > contact_stats[c, S_MAX_FORCE]:
            contact_stats[c, S_MAX_FORCE] = force
    return True


@jit_plain
def _apply_law_output(
    c,
    value,
    y,
    stuck,
    sigma,
    normal,
    method,
    is_jenkins,
    mu_kinetic,
    tangential_stiffness,
    g_offset,
    deformation_rows,
    rate_rows,
    force_rows,
    force_rows_zoh,
    projection,
    energy,
    contact_stats,
    buffer,
    observation,
):
    """Apply the normal force `value` a law commanded for contact c.

    Returns -1 for an invalid value (negative, NaN or inf; kept in the observation for the
    error message), 1 when the normal force changed, 0 otherwise.
    """
    if not (value >= 0.0 and value < np.inf):
        observation[c, 4] = value
        return -1
    if value == normal[c]:
        return 0
    _set_normal(
        c,
        value,
        y,
        stuck,
        sigma,
        normal,
        method,
        is_jenkins,
        mu_kinetic,
        tangential_stiffness,
        g_offset,
        deformation_rows,
        rate_rows,
        force_rows,
        force_rows_zoh,
        projection,
        energy,
        contact_stats,
        buffer,
    )
    return 1


@jit_plain
def _finish_laws(
    k,
    changed,
    n_steps,
    law_every,
    y,
    stuck,
    sigma,
    normal,
    method,
    is_jenkins,
    mu_kinetic,
    mu_static,
    tangential_stiffness,
    g_offset,
    force_rows,
    force_rows_zoh,
    projection,
    energy,
    contact_stats,
    counters,
):
    """After the laws sampled at step k: release contacts beyond their new limits, and
    schedule the next law sample."""
    if changed or k == 0:
        _enforce_limits(
            y,
            stuck,
            sigma,
            normal,
            method,
            is_jenkins,
            mu_kinetic,
            mu_static,
            tangential_stiffness,
            g_offset,
            force_rows,
            force_rows_zoh,
            projection,
            energy,
            contact_stats,
        )
    next_law = n_steps + 1
    for c in range(stuck.shape[0]):
        upcoming = (k // law_every[c] + 1) * law_every[c]
        if upcoming < next_law:
            next_law = upcoming
    counters[C_NEXT_LAW] = next_law


@jit_plain
def _advance(n_steps, dt, system, state, laws, outputs, y_end, buffer, workspace):
    """The exact method's steps, with built-in laws sampled and samples saved on the way.

    Entered with step k = counters[C_STEP] < n_steps prepared (exosystem set, laws sampled,
    sample saved). Returns a status (STATUS_OK once the last step is saved), or
    ADVANCE_LAWS when a plain-Python or user law is due at step counters[C_STEP] (whose
    exosystem is set; run samples the laws and saves, then calls again).

    One call covers many steps: compiled without reference counting and with the step's
    helpers inlined, a step costs its arithmetic only (with reference counting it cost four
    times as much, with a call per step twice).
    """
    (
        n_dof,
        offset_w,
        g_offset,
        masses,
        is_jenkins,
        mu_kinetic,
        mu_static,
        tangential_stiffness,
        contact_dof,
        deformation_rows,
        rate_rows,
        a_modes,
        phi_modes,
        force_rows,
        force_rate_rows,
        rate_rate_rows,
        projection,
        q_input,
        q_viscous,
        energy_factors,
        w_input,
        w_viscous,
        phi_zoh,
        force_rows_zoh,
        w_input_zoh,
        w_viscous_zoh,
        omegas,
        n_series,
        series_values,
        element_rows,
        element_stiffness,
        substeps,
    ) = system
    y, stuck, sigma, normal, energy, contact_stats, dof_stats, counters = state
    (
        law_kind,
        law_every,
        law_parameters,
        law_state,
        external_normal,
        external_ready,
        observation,
    ) = laws
    nc = stuck.shape[0]
    h = dt / substeps
    while True:
        for _ in range(substeps):
            if _step_quiet(
                y,
                h,
                stuck,
                sigma,
                normal,
                is_jenkins,
                mu_static,
                g_offset,
                deformation_rows,
                rate_rows,
                phi_modes,
                force_rows,
                force_rate_rows,
                rate_rate_rows,
                projection,
                w_input,
                w_viscous,
                energy,
                contact_stats,
                masses,
                y_end,
                buffer,
            ):
                continue
            status = _step_exact(
                y,
                h,
                stuck,
                sigma,
                normal,
                is_jenkins,
                mu_kinetic,
                mu_static,
                tangential_stiffness,
                g_offset,
                deformation_rows,
                rate_rows,
                a_modes,
                phi_modes,
                force_rows,
                force_rate_rows,
                rate_rate_rows,
                projection,
                q_input,
                q_viscous,
                energy_factors,
                w_input,
                w_viscous,
                energy,
                contact_stats,
                counters,
                y_end,
                buffer,
                workspace,
                masses,
            )
            if status != 0:
                return status
        if not _step_statistics(
            y,
            n_dof,
            stuck,
            METHOD_EXACT,
            is_jenkins,
            force_rows,
            force_rows_zoh,
            dof_stats,
            contact_stats,
        ):
            return 3  # STATUS_NONFINITE
        k = counters[C_STEP] + 1
        counters[C_STEP] = k
        t = k * dt
        _reset_exosystem(y, t, offset_w, omegas, n_series, series_values, k, dt)
        if k < n_steps and k >= counters[C_NEXT_LAW]:
            for c in range(nc):
                if k % law_every[c] == 0 and law_kind[c] < 0:
                    return ADVANCE_LAWS
            changed = False
            for c in range(nc):
                if k % law_every[c] != 0:
                    continue
                _observe(
                    c,
                    y,
                    t,
                    stuck,
                    normal,
                    METHOD_EXACT,
                    is_jenkins,
                    deformation_rows,
                    rate_rows,
                    force_rows,
                    force_rows_zoh,
                    contact_dof,
                    n_dof,
                    observation[c],
                )
                value = builtin_law(law_kind[c], law_parameters[c], law_state[c], observation[c])
                outcome = _apply_law_output(
                    c,
                    value,
                    y,
                    stuck,
                    sigma,
                    normal,
                    METHOD_EXACT,
                    is_jenkins,
                    mu_kinetic,
                    tangential_stiffness,
                    g_offset,
                    deformation_rows,
                    rate_rows,
                    force_rows,
                    force_rows_zoh,
                    projection,
                    energy,
                    contact_stats,
                    buffer,
                    observation,
                )
                if outcome < 0:
                    return 2  # STATUS_BAD_LAW_OUTPUT
                if outcome > 0:
                    changed = True
            _finish_laws(
                k,
                changed,
                n_steps,
                law_every,
                y,
                stuck,
                sigma,
                normal,
                METHOD_EXACT,
                is_jenkins,
                mu_kinetic,
                mu_static,
                tangential_stiffness,
                g_offset,
                force_rows,
                force_rows_zoh,
                projection,
                energy,
                contact_stats,
                counters,
            )
        _save_if_due(k, t, METHOD_EXACT, system, state, outputs)
        if k >= n_steps:
            return 0


@jit
def run(method, n_steps, dt, system, state, laws, outputs):
    """Run steps counters[C_STEP] .. n_steps - 1; returns a status code.

    system : tuple of the Packed arrays (see engine._system_tuple for the order)
    state : (y, stuck, sigma, normal, energy, contact_stats, dof_stats, counters)
    laws : (kind, every, parameters, law_state, external_normal, external_ready, observation)
    outputs : (save_steps, time, x, v, force, normal, stuck, energy, stored, deformation);
        energy is (2 + n_contacts, n_samples), stuck boolean
    """
    (
        n_dof,
        offset_w,
        g_offset,
        masses,
        is_jenkins,
        mu_kinetic,
        mu_static,
        tangential_stiffness,
        contact_dof,
        deformation_rows,
        rate_rows,
        a_modes,
        phi_modes,
        force_rows,
        force_rate_rows,
        rate_rate_rows,
        projection,
        q_input,
        q_viscous,
        energy_factors,
        w_input,
        w_viscous,
        phi_zoh,
        force_rows_zoh,
        w_input_zoh,
        w_viscous_zoh,
        omegas,
        n_series,
        series_values,
        element_rows,
        element_stiffness,
        substeps,
    ) = system
    y, stuck, sigma, normal, energy, contact_stats, dof_stats, counters = state
    (
        law_kind,
        law_every,
        law_parameters,
        law_state,
        external_normal,
        external_ready,
        observation,
    ) = laws
    nc = stuck.shape[0]
    y_end = np.empty(y.shape[0])
    buffer = np.empty(y.shape[0])
    # workspace of the event search: Taylor vectors, their running magnitudes, two
    # polynomial coefficient vectors and matrices for exponentials of partial steps
    n = y.shape[0]
    workspace = (
        np.empty((SERIES_TERMS, n)),
        np.empty(n),
        np.empty(SERIES_TERMS),
        np.empty(SERIES_TERMS),
        np.empty((5, 2 * n + 1, 2 * n)),
    )
    counters[C_NEXT_LAW] = counters[C_STEP]  # laws are sampled on entry
    while True:
        k = counters[C_STEP]
        t = k * dt
        _reset_exosystem(y, t, offset_w, omegas, n_series, series_values, k, dt)
        if k < n_steps and k >= counters[C_NEXT_LAW]:
            # law samples at step k: plain-Python laws first (the caller samples them)
            for c in range(nc):
                if law_kind[c] == KIND_PYTHON and k % law_every[c] == 0 and not external_ready[c]:
                    for d in range(nc):
                        _observe(
                            d,
                            y,
                            t,
                            stuck,
                            normal,
                            method,
                            is_jenkins,
                            deformation_rows,
                            rate_rows,
                            force_rows,
                            force_rows_zoh,
                            contact_dof,
                            n_dof,
                            observation[d],
                        )
                    return 1  # STATUS_NEEDS_LAW
            changed = False
            for c in range(nc):
                if k % law_every[c] != 0:
                    continue
                if law_kind[c] == KIND_PYTHON:
                    value = external_normal[c]
                    external_ready[c] = 0
                else:
                    _observe(
                        c,
                        y,
                        t,
                        stuck,
                        normal,
                        method,
                        is_jenkins,
                        deformation_rows,
                        rate_rows,
                        force_rows,
                        force_rows_zoh,
                        contact_dof,
                        n_dof,
                        observation[c],
                    )
                    value = law_dispatch(
                        law_kind[c], law_parameters[c], law_state[c], observation[c]
                    )
                outcome = _apply_law_output(
                    c,
                    value,
                    y,
                    stuck,
                    sigma,
                    normal,
                    method,
                    is_jenkins,
                    mu_kinetic,
                    tangential_stiffness,
                    g_offset,
                    deformation_rows,
                    rate_rows,
                    force_rows,
                    force_rows_zoh,
                    projection,
                    energy,
                    contact_stats,
                    buffer,
                    observation,
                )
                if outcome < 0:
                    return 2  # STATUS_BAD_LAW_OUTPUT
                if outcome > 0:
                    changed = True
            _finish_laws(
                k,
                changed,
                n_steps,
                law_every,
                y,
                stuck,
                sigma,
                normal,
                method,
                is_jenkins,
                mu_kinetic,
                mu_static,
                tangential_stiffness,
                g_offset,
                force_rows,
                force_rows_zoh,
                projection,
                energy,
                contact_stats,
                counters,
            )
        # samples show the state after the laws acted at this instant
        _save_if_due(k, t, method, system, state, outputs)
        if k >= n_steps:
            return 0
        status = 0
        if method == METHOD_EXACT:
            status = _advance(n_steps, dt, system, state, laws, outputs, y_end, buffer, workspace)
            if status == ADVANCE_LAWS:
                continue  # prepare step counters[C_STEP] above
            return status
        status = _step_lu(
            y,
            dt,
            (k + 1) * dt,
            stuck,
            sigma,
            normal,
            is_jenkins,
            mu_kinetic,
            mu_static,
            tangential_stiffness,
            g_offset,
            offset_w,
            omegas,
            deformation_rows,
            rate_rows,
            phi_zoh,
            force_rows_zoh,
            w_input_zoh,
            w_viscous_zoh,
            energy,
            contact_stats,
            counters,
        )
        if status != 0:
            return status
        if not _step_statistics(
            y,
            n_dof,
            stuck,
            method,
            is_jenkins,
            force_rows,
            force_rows_zoh,
            dof_stats,
            contact_stats,
        ):
            return 3  # STATUS_NONFINITE
        counters[C_STEP] = k + 1


@jit
def _final_state_row(problem, x, v, slider, law_state):
    """One run to step n_steps from x, v (per dof), Jenkins springs loaded to slider (per
    contact; a Coulomb contact's slip direction is taken from its rate) and law_state, the
    exosystem as in y0: started as the engine's ``PreparedSimulation._start`` starts a run.
    The final state is written back into x, v, slider (s = u - f / kt; u for a Coulomb
    contact) and law_state; returns the run's status. problem: (method, n_steps, dt, system,
    (kind, every, parameters) of the laws, y0, a run's output arrays with an empty save_steps
    (nothing is saved))."""
    method, n_steps, dt, system, law_static, y0, outputs = problem
    n_dof = system[0]
    g_offset = system[2]
    is_jenkins = system[4]
    tangential_stiffness = system[7]
    deformation_rows = system[9]
    rate_rows = system[10]
    force_rows = system[13]
    kinds, every, parameters = law_static
    nc = slider.shape[0]
    y = y0.copy()
    for i in range(n_dof):
        y[i] = x[i]
        y[n_dof + i] = v[i]
    stuck = np.zeros(nc, dtype=np.int64)
    sigma = np.ones(nc)
    for c in range(nc):
        if is_jenkins[c]:
            stuck[c] = 1
            y[g_offset + c] = tangential_stiffness[c] * slider[c]
    for c in range(nc):
        if not is_jenkins[c]:
            rate = dot_at(rate_rows, c, y)
            sigma[c] = -1.0 if rate < 0.0 else 1.0
            stuck[c] = 1 if rate == 0.0 else 0
    state = (
        y,
        stuck,
        sigma,
        np.zeros(nc),
        np.zeros(2 + nc),
        np.zeros((nc, N_CONTACT_STATS)),
        np.zeros((n_dof, 2)),
        np.zeros(N_COUNTERS, dtype=np.int64),
    )
    laws = (
        kinds,
        every,
        parameters,
        law_state,
        np.zeros(nc),
        np.zeros(nc, dtype=np.int64),
        np.zeros((nc, 8)),
    )
    status = run(method, n_steps, dt, system, state, laws, outputs)
    for i in range(n_dof):
        x[i] = y[i]
        v[i] = y[n_dof + i]
    mode = 0
    for c in range(nc):
        if stuck[c]:
            mode += 1 << c
    for c in range(nc):
        deformation = dot_at(deformation_rows, c, y)
        if tangential_stiffness[c] > 0.0:
            slider[c] = deformation - dot_at2(force_rows, mode, c, y) / tangential_stiffness[c]
        else:
            slider[c] = deformation
    return status


@jit
def final_states(problem, x0, v0, slider, law_state):
    """_final_state_row for each row r of x0 (m, n_dof), v0, slider (m, n_contacts) and
    law_state (m, n_contacts, width), in place; returns the statuses. Not for plain-Python
    laws (the loop would return STATUS_NEEDS_LAW)."""
    statuses = np.zeros(x0.shape[0], dtype=np.int64)
    for r in range(x0.shape[0]):
        statuses[r] = _final_state_row(problem, x0[r], v0[r], slider[r], law_state[r])
    return statuses


@jit
def _unpack_z(z, x, v, slider, law_state, sliders, memory_contact, memory_index):
    """Write z = (x, v, slider[sliders], law_state[memory...]) into the state arrays."""
    n = x.shape[0]
    for i in range(n):
        x[i] = z[i]
        v[i] = z[n + i]
    for k in range(sliders.shape[0]):
        slider[sliders[k]] = z[2 * n + k]
    offset = 2 * n + sliders.shape[0]
    for k in range(memory_contact.shape[0]):
        law_state[memory_contact[k], memory_index[k]] = z[offset + k]


@jit
def _map_z(problem, z, template, indices, image, out):
    """image = P(z) packed, the state unpacked onto template (x, v, slider, law_state: the
    discrete memory) and run one period in out (arrays shaped as template); the status."""
    sliders, memory_contact, memory_index = indices
    x, v, slider, law_state = out
    x[:] = template[0]
    v[:] = template[1]
    slider[:] = template[2]
    law_state[:] = template[3]
    _unpack_z(z, x, v, slider, law_state, sliders, memory_contact, memory_index)
    status = _final_state_row(problem, x, v, slider, law_state)
    _pack_z(x, v, slider, law_state, sliders, memory_contact, memory_index, image)
    return status


# Newton's method on the period map (analysis.steady_state): what ended a call of newton
NEWTON_CONVERGED = 0
NEWTON_MAX_ITERATIONS = 1
NEWTON_FAILED = 2  # no trial along a fresh finite-difference step lowered the residual
NEWTON_SINGULAR = 3  # the step's linear system held non-finite entries
NEWTON_MAP_FAILED = 4  # a finite-difference period failed: the caller raises its error


@jit
def newton(
    problem,
    z,
    current,
    mapped,
    residual_vector,
    scales,
    jacobian,
    indices,
    limits,
    numbers,
    counts,
    differentiated,
):
    """Newton's method with Broyden updates on P(z) = z (the loop of steady_state, there
    in Python for plain-Python laws, step for step).

    z, current, mapped, residual_vector: the iterate, its state (x, v, slider, law_state),
    the state after one period and P(z) - z, updated in place; jacobian: dP/dz (scaled
    units below), updated in place; limits = (tolerance, max_newton, max_step, neutral);
    numbers = (residual, departure); counts = (newton, periods, fresh, age, from_iterate,
    has_jacobian, has_differentiated): the loop's state in and out; differentiated: the
    finite-difference Jacobian taken in this call, if any. Returns a NEWTON_ code.
    """
    tolerance, max_newton, max_step, neutral = limits
    radius = max_step  # the trust region, doubled after each whole clipped step kept
    nz = z.shape[0]
    x, v, slider, law_state = current
    trial_z = np.empty(nz)
    image = np.empty(nz)
    mapped_z = np.empty(nz)
    trial_mapped = (x.copy(), v.copy(), slider.copy(), law_state.copy())
    sliders, memory_contact, memory_index = indices
    while numbers[0] > tolerance and counts[0] < max_newton:
        counts[0] += 1
        _pack_z(
            mapped[0],
            mapped[1],
            mapped[2],
            mapped[3],
            sliders,
            memory_contact,
            memory_index,
            mapped_z,
        )
        if not counts[5]:
            # forward differences at the iterate
            for j in range(nz):
                h = 1e-6 * (abs(z[j]) + scales[j])
                for k in range(nz):
                    trial_z[k] = z[k]
                trial_z[j] += h
                counts[1] += 1
                status = _map_z(problem, trial_z, current, indices, image, trial_mapped)
                if status != 0:
                    return NEWTON_MAP_FAILED
                for k in range(nz):
                    jacobian[k, j] = (image[k] - mapped_z[k]) / h
            counts[2], counts[3], counts[4], counts[5], counts[6] = 1, 0, 1, 1, 1
            differentiated[:, :] = jacobian
            numbers[1] = 0.0
        matrix = np.empty((nz, nz))
        rhs = np.empty(nz)
        finite = True
        for i in range(nz):
            for j in range(nz):
                entry = jacobian[i, j] - (1.0 if i == j else 0.0)
                matrix[i, j] = entry / scales[i] * scales[j]
                finite = finite and np.isfinite(matrix[i, j])
            rhs[i] = -residual_vector[i] / scales[i]
            finite = finite and np.isfinite(rhs[i])
        if not finite:
            return NEWTON_SINGULAR
        step = newton_step(matrix, rhs, neutral) * scales
        length = 0.0
        for k in range(nz):
            length = max(length, abs(step[k]) / scales[k])
        # a fresh Jacobian's step beyond the trust region is tried whole first (kept where
        # it at least halves the residual: from rest at a lightly damped resonance the
        # orbit lies a thousand scales away), then clipped
        full = step.copy()
        try_full = length > radius and counts[2] != 0
        clipped = length > radius
        if clipped:
            step *= radius / length
            length = radius
        accepted = False
        factor = 1.0
        for attempt in range((6 if counts[2] else 2) + (1 if try_full else 0)):
            whole = try_full and attempt == 0
            for k in range(nz):
                trial_z[k] = z[k] + (full[k] if whole else factor * step[k])
            counts[1] += 1
            status = _map_z(problem, trial_z, current, indices, image, trial_mapped)
            if status != 0:
                if not whole:
                    factor *= 0.5  # a trial state the engine refuses is a failed trial
                continue
            trial_residual = 0.0
            for k in range(nz):
                trial_residual = max(trial_residual, abs(image[k] - trial_z[k]) / scales[k])
            if trial_residual < (FULL_STEP_GAIN * numbers[0] if whole else numbers[0]):
                # Broyden's update in scaled coordinates
                change = (trial_z - z) / scales
                moved = (image - mapped_z) / scales
                scaled = jacobian * scales.reshape(1, nz) / scales.reshape(nz, 1)
                mismatch = moved - scaled @ change
                largest_change = 0.0
                largest_mismatch = 0.0
                for k in range(nz):
                    largest_change = max(largest_change, abs(change[k]))
                    largest_mismatch = max(largest_mismatch, abs(mismatch[k]))
                numbers[1] = max(numbers[1], largest_mismatch / largest_change)
                scaled += np.outer(mismatch, change) / (change @ change)
                jacobian[:, :] = scaled * scales.reshape(nz, 1) / scales.reshape(1, nz)
                z[:] = trial_z
                for k in range(nz):
                    residual_vector[k] = image[k] - trial_z[k]
                numbers[0] = trial_residual
                _unpack_z(z, x, v, slider, law_state, sliders, memory_contact, memory_index)
                mapped[0][:] = trial_mapped[0]
                mapped[1][:] = trial_mapped[1]
                mapped[2][:] = trial_mapped[2]
                mapped[3][:] = trial_mapped[3]
                accepted = True
                counts[2] = 0
                # the region grows while whole clipped steps succeed (an orbit far out
                # from a nonlinear start), shrinks to a clipped step that had to be
                # halved, and is reset where an unclipped one had to be
                if clipped and not whole and factor == 1.0:
                    radius *= 2.0
                elif clipped and not whole:
                    radius *= factor
                elif not whole:
                    radius = max_step
                break
            if not whole:
                factor *= 0.5
        if not accepted:
            if counts[2]:
                return NEWTON_FAILED
            counts[5] = 0  # the reused or updated Jacobian misled: differentiate afresh
    return NEWTON_CONVERGED if numbers[0] <= tolerance else NEWTON_MAX_ITERATIONS


@jit
def _copy_state(source, target):
    """target's (x, v, slider, law_state) arrays = source's, in place."""
    target[0][:] = source[0]
    target[1][:] = source[1]
    target[2][:] = source[2]
    target[3][:] = source[3]


@jit
def anderson(problem, z, current, mapped, scales, indices, limits, numbers, counts):
    """Anderson-accelerated iteration of the period map (analysis.steady_state._anderson,
    step for step, there in Python for plain-Python laws).

    z, current, mapped: the start (packed), its state (x, v, slider, law_state) and its
    state after one map; on return the best iterate's, in place. limits = (tolerance,
    maps, depth, stall, restart, neutral); numbers = (residual,): the best iterate's, out;
    counts = (maps, status): the maps taken and the status of a failed one (0: none).
    Stops at the tolerance, after `maps` maps, after `stall` maps without a new best, at a
    failed or non-finite map; the history is cleared where the residual grew by more than
    `restart` in one map.
    """
    tolerance, maps, depth, stall, restart, neutral = limits
    sliders, memory_contact, memory_index = indices
    nz = z.shape[0]
    changes = np.empty((int(depth), nz))
    images = np.empty((int(depth), nz))
    count = 0
    image = np.empty(nz)
    _pack_z(
        mapped[0], mapped[1], mapped[2], mapped[3], sliders, memory_contact, memory_index, image
    )
    change = (image - z) / scales
    residual = 0.0
    for k in range(nz):
        residual = max(residual, abs(change[k]))
    best = residual
    latest = (mapped[0].copy(), mapped[1].copy(), mapped[2].copy(), mapped[3].copy())
    trial = (mapped[0].copy(), mapped[1].copy(), mapped[2].copy(), mapped[3].copy())
    trial_mapped = (mapped[0].copy(), mapped[1].copy(), mapped[2].copy(), mapped[3].copy())
    trial_z = np.empty(nz)
    trial_image = np.empty(nz)
    last_change = np.empty(nz)
    last_image = np.empty(nz)
    has_last = False
    stalled = 0
    for _ in range(int(maps)):
        if residual <= tolerance or stalled >= stall:
            break
        scaled_image = image / scales
        if has_last:
            count = anderson_push(
                changes, images, count, change, scaled_image, last_change, last_image
            )
        last_change[:] = change
        last_image[:] = scaled_image
        has_last = True
        if count > 0:
            anderson_iterate(changes, images, count, change, scaled_image, scales, neutral, trial_z)
        else:
            trial_z[:] = image
        # the discrete law memory rides along from the latest image, as in marching
        _copy_state(latest, trial)
        _unpack_z(
            trial_z, trial[0], trial[1], trial[2], trial[3], sliders, memory_contact, memory_index
        )
        _copy_state(trial, trial_mapped)
        counts[0] += 1
        status = _final_state_row(
            problem, trial_mapped[0], trial_mapped[1], trial_mapped[2], trial_mapped[3]
        )
        if status != 0:
            counts[1] = status
            break
        _pack_z(
            trial_mapped[0],
            trial_mapped[1],
            trial_mapped[2],
            trial_mapped[3],
            sliders,
            memory_contact,
            memory_index,
            trial_image,
        )
        trial_change = (trial_image - trial_z) / scales
        trial_residual = 0.0
        finite = True
        for k in range(nz):
            trial_residual = max(trial_residual, abs(trial_change[k]))
            finite = finite and np.isfinite(trial_change[k])
        if not finite:
            break
        if trial_residual > restart * residual:
            count = 0
            has_last = False
        _copy_state(trial_mapped, latest)
        image[:] = trial_image
        change[:] = trial_change
        residual = trial_residual
        if residual < best:
            best = residual
            stalled = 0
            z[:] = trial_z
            _copy_state(trial, current)
            _copy_state(trial_mapped, mapped)
        else:
            stalled += 1
    numbers[0] = best
    return 0


# time marching of the steady state (analysis.steady_state): what ended a call of march
MARCH_CONVERGED = 0  # the cycle-to-cycle change is below the tolerance
MARCH_SAMPLE = 1  # the next period is expected to be the orbit: the caller saves it
MARCH_MAX_PERIODS = 2
MARCH_STAGNATED = 3  # the change has not halved in stagnation_periods
MARCH_RETURNS = 4  # z came back after counts[3] periods (a subharmonic)
MARCH_FAILED = 5  # the run from `current` failed (status in counts[4])
#: a return of z after k periods is a subharmonic only if the one-period step is the one k
#: periods back to within this (relative): a transient that rotates by about a whole turn
#: in k periods (a lightly damped linear oscillator near omega_n / omega = p / k) also
#: brings z back within the tolerance while it still shrinks towards a one-period orbit
RETURN_STEADINESS = 1e-3


@jit
def _pack_z(x, v, slider, law_state, sliders, memory_contact, memory_index, z):
    """z = (x, v, slider[sliders], law_state[memory_contact, memory_index])."""
    n = x.shape[0]
    for i in range(n):
        z[i] = x[i]
        z[n + i] = v[i]
    for k in range(sliders.shape[0]):
        z[2 * n + k] = slider[sliders[k]]
    offset = 2 * n + sliders.shape[0]
    for k in range(memory_contact.shape[0]):
        z[offset + k] = law_state[memory_contact[k], memory_index[k]]


@jit
def march(
    problem,
    current,
    mapped,
    z,
    mapped_z,
    recent,
    indices,
    scales,
    tolerance,
    max_periods,
    stagnation_periods,
    numbers,
    counts,
):
    """Iterate the period map (time marching) until the change is below the tolerance, or
    the next period should be saved, or the change stagnates, or z returns (subharmonic).

    The loop of analysis.steady_state's marching, step for step: current and mapped are
    (x, v, slider, law_state) before and after the last period, z and mapped_z their packed
    forms (indices: sliders, memory contacts, memory entries), recent the last z newest
    first; numbers = (residual, best, last) and counts = (periods, best_at, filled, order,
    status) carry the loop's state in and out; problem as for _final_state_row. Returns one
    of the MARCH_ codes.
    """
    sliders, memory_contact, memory_index = indices
    x, v, slider, law_state = current
    mx, mv, mslider, mlaw = mapped
    max_order = recent.shape[0]
    while numbers[0] > tolerance and counts[0] < max_periods:
        residual = numbers[0]
        if residual < 0.5 * numbers[1]:
            numbers[1] = residual
            counts[1] = counts[0]
        elif counts[0] - counts[1] > stagnation_periods:
            return MARCH_STAGNATED
        if residual * min(residual / numbers[2], 1.0) <= tolerance:
            return MARCH_SAMPLE
        numbers[2] = residual
        x[:] = mx
        v[:] = mv
        slider[:] = mslider
        law_state[:] = mlaw
        z[:] = mapped_z
        counts[0] += 1
        status = _final_state_row(problem, mx, mv, mslider, mlaw)
        if status != 0:
            counts[4] = status
            return MARCH_FAILED
        _pack_z(mx, mv, mslider, mlaw, sliders, memory_contact, memory_index, mapped_z)
        residual = 0.0
        for k in range(z.shape[0]):
            residual = max(residual, abs(mapped_z[k] - z[k]) / scales[k])
        numbers[0] = residual
        for row in range(max_order - 1, 0, -1):
            recent[row] = recent[row - 1]
        recent[0] = z
        counts[2] = min(counts[2] + 1, max_order)
        for back in range(2, counts[2]):
            distance = 0.0
            for k in range(z.shape[0]):
                distance = max(distance, abs(recent[back, k] - z[k]) / scales[k])
            if distance <= tolerance:
                # the step z -> P(z) against the step `back` periods earlier
                change = 0.0
                for k in range(z.shape[0]):
                    now = mapped_z[k] - z[k]
                    then = recent[back - 1, k] - recent[back, k]
                    change = max(change, abs(now - then) / scales[k])
                if change <= RETURN_STEADINESS * residual:
                    counts[3] = back
                    numbers[0] = distance
                    return MARCH_RETURNS
    return MARCH_CONVERGED if numbers[0] <= tolerance else MARCH_MAX_PERIODS


def make_user_run(user_function, pure: bool = False):
    """The kernel module (its ``run`` and ``final_states``) whose law dispatch also calls
    ``user_function`` for kind -2.

    Compiled (once per call, without the disk cache) unless ``pure``.
    """
    builtin = _jit_module.load_pure("law_kernels").builtin_law if pure else builtin_law
    user = user_function if pure else njit(user_function)

    def law(kind, parameters, state, observation):
        if kind == -2:
            return user(parameters, state, observation)
        return builtin(kind, parameters, state, observation)

    overrides = {"_FRICDAMP_LAW": law if pure else njit(law), "_FRICDAMP_PURE": pure}
    return _jit_module.load_variant("kernel", overrides)
