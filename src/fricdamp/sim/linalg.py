"""Small dense linear algebra compiled with numba: matrix exponential and Van Loan integrals.

The matrices here are small (the augmented state of a few degrees of freedom), so a
balanced scaling-and-squaring Taylor exponential is both accurate to rounding and cheap:
after balancing (a diagonal similarity of powers of 2) and scaling, ||B / 2^s||_1 <= 1/2
and 18 Taylor terms leave a truncation error below 0.5^19 / 19! ~ 1.6e-23 relative.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit as _jit
from ._jit import jit_inline as _jit_inline
from ._jit import jit_plain as _jit_plain

jit = _jit(globals())
jit_inline = _jit_inline(globals())
jit_plain = _jit_plain(globals())

TAYLOR_TERMS = 18


@jit
def matvec(a, x):
    """Product of a small matrix and a vector."""
    n, m = a.shape
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for k in range(m):
            acc += a[i, k] * x[k]
        out[i] = acc
    return out


@jit_inline
def matvec_into(out, a, x):
    """out = a @ x without allocating."""
    n, m = a.shape
    for i in range(n):
        acc = 0.0
        for k in range(m):
            acc += a[i, k] * x[k]
        out[i] = acc


@jit_plain
def expm_into(out, a, tau, work):
    """out = exp(a * tau) by balancing, scaling and squaring of a Taylor series.

    work: scratch of shape (2, n + 1, n) at least. Allocates nothing (usable in the
    reference-count-free stepping code). The matrix is first balanced by a diagonal
    similarity of powers of 2 (exact in floating point; Parlett and Reinsch 1969, as
    LAPACK's dgebal): a state matrix [[0, I], [-M^-1 K, -M^-1 C]] of a finite-element or
    Craig-Bampton model has a 1-norm many orders above its spectral radius (1e5 against 0.9
    per sub-step on the reduced blade), and scaling by that norm squared 17 times more than
    needed, which lost the damping's contribution to exp (it enters below rounding of the
    identity: the blade's period map was 3e-8 off and moved in steps as C changed).
    """
    n = a.shape[0]
    x = work[0, :n, :n]
    d = work[0, n, :n]
    temp = work[1, :n, :n]
    for i in range(n):
        d[i] = 1.0
        for j in range(n):
            x[i, j] = a[i, j] * tau
    _balance(x, d)
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(x[i, j])
        if col > norm:
            norm = col
    squarings = 0
    scale = 1.0
    while norm > 0.5:
        norm *= 0.5
        scale *= 0.5
        squarings += 1
    for i in range(n):
        for j in range(n):
            out[i, j] = 1.0 if i == j else 0.0
    for k in range(TAYLOR_TERMS, 0, -1):
        # out = (x scale) out / k + I, the product skipping zero entries of x
        for i in range(n):
            for j in range(n):
                temp[i, j] = 0.0
            for m in range(n):
                aim = x[i, m] * scale
                if aim != 0.0:
                    for j in range(n):
                        temp[i, j] += aim * out[m, j]
        for i in range(n):
            for j in range(n):
                out[i, j] = temp[i, j] / k
            out[i, i] += 1.0
    for _ in range(squarings):
        _square_into(out, temp)
    # undo the similarity: exp(a tau) = D exp(x) D^-1
    for i in range(n):
        for j in range(n):
            if d[i] != d[j]:
                out[i, j] *= d[i] / d[j]


#: bounds of the balancing factors of _balance
BALANCE_LIMIT_LOW, BALANCE_LIMIT_HIGH = 2.0**-64, 2.0**64


@jit_plain
def _balance(x, d):
    """Balance x in place by x <- D^-1 x D, D = diag(d) of powers of 2 (d multiplied by
    the factors): rows and columns of comparable 1-norms (Parlett and Reinsch 1969,
    Numerische Mathematik 13: 293-304; the iteration of LAPACK's dgebal without its
    permutations). At most 64 sweeps (it converges in a few); each factor within
    [2^-64, 2^64]."""
    n = x.shape[0]
    for _ in range(64):
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(x[j, i])
                    r += abs(x[i, j])
            if c == 0.0 or r == 0.0:
                continue
            s = c + r
            f = 1.0
            g = r / 2.0
            while c < g:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c > g:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * s:
                if not BALANCE_LIMIT_LOW <= d[i] * f <= BALANCE_LIMIT_HIGH:
                    # a bounded similarity (as dgebal's guard against over- and underflow):
                    # a row of entries near 1e-300 (a support motion of 1e-300 m) would
                    # otherwise be scaled by 2^1000, overflowing its neighbours to inf
                    continue
                done = False
                d[i] *= f
                for j in range(n):
                    x[i, j] /= f
                    x[j, i] *= f
        if done:
            return


@jit_plain
def _square_into(out, temp):
    """out = out @ out (temp: scratch like out)."""
    n = out.shape[0]
    for i in range(n):
        for j in range(n):
            temp[i, j] = 0.0
        for m in range(n):
            aim = out[i, m]
            if aim != 0.0:
                for j in range(n):
                    temp[i, j] += aim * out[m, j]
    for i in range(n):
        for j in range(n):
            out[i, j] = temp[i, j]


@jit
def expm(a, tau):
    """exp(a * tau) for a small square matrix (allocating form of expm_into)."""
    n = a.shape[0]
    out = np.empty((n, n))
    expm_into(out, a, tau, np.empty((2, n + 1, n)))
    return out


@jit_plain
def van_loan_into(out, a, q, tau, work):
    """out = integral over s in [0, tau] of exp(a' s) q exp(a s) (Van Loan 1978).

    With z(s) = exp(a s) z0, the integral of z' q z over the piece is z0' W z0.
    work: scratch of shape (4, 2n + 1, 2n) at least; allocates nothing.
    """
    n = a.shape[0]
    big = work[0, : 2 * n, : 2 * n]
    e = work[1, : 2 * n, : 2 * n]
    w = work[2, :n, :n]
    for i in range(2 * n):
        for j in range(2 * n):
            big[i, j] = 0.0
    for i in range(n):
        for j in range(n):
            big[i, j] = -a[j, i]
            big[i, n + j] = q[i, j]
            big[n + i, n + j] = a[i, j]
    expm_into(e, big, tau, work[2:4, : 2 * n + 1, : 2 * n])
    # w = F22' F12, the product skipping zero entries of F22'
    for i in range(n):
        for j in range(n):
            w[i, j] = 0.0
        for m in range(n):
            aim = e[n + m, n + i]
            if aim != 0.0:
                for j in range(n):
                    w[i, j] += aim * e[m, n + j]
    # symmetrise: the integrand is symmetric, rounding is not
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.5 * (w[i, j] + w[j, i])


@jit
def van_loan(a, q, tau):
    """Allocating form of van_loan_into."""
    n = a.shape[0]
    out = np.empty((n, n))
    van_loan_into(out, a, q, tau, np.empty((4, 2 * n + 1, 2 * n)))
    return out


@jit
def spectral_radius(matrices):
    """Largest |eigenvalue| over a stack of real square matrices (one compiled call)."""
    radius = 0.0
    for k in range(matrices.shape[0]):
        values = np.linalg.eigvals(matrices[k].astype(np.complex128))
        for value in values:
            radius = max(radius, abs(value))
    return radius


@jit
def largest_moving_eigenvalue(matrix, neutral):
    """Largest |eigenvalue| of a square matrix leaving out those within ``neutral`` of 1
    (0.0 if none): a monodromy's largest Floquet multiplier without its neutral directions."""
    largest = 0.0
    for value in np.linalg.eigvals(matrix.astype(np.complex128)):
        if abs(value - 1.0) > neutral:
            largest = max(largest, abs(value))
    return largest


@jit
def newton_step(a, b, rcond):
    """Least-squares solution x of a x = b, a a monodromy minus the identity, that leaves
    the period map's conserved quantities alone.

    Singular values below rcond times the largest are treated as zero (LAPACK gelsd, as
    numpy.linalg.lstsq). Where a is singular (eigenvalues 1 of the monodromy: a stuck
    slider's position, memory a law never changes), x has no component along a's left
    null vectors w: the linear functionals w'z the map conserves (w' a = 0). A Newton step
    then stays on the level set of the start, as the dynamics does, and lands on the orbit
    of the family that marching from the start reaches (to first order); the minimum-norm
    solution would slide along the family instead (a stuck Jenkins slider moved by a
    quarter of the amplitude). Minimum-norm where a is regular.
    """
    n = a.shape[0]
    u, s, _ = np.linalg.svd(a)
    if s[0] == 0.0:
        return np.zeros(n)
    cut = rcond * s[0]
    projector = np.eye(n)
    singular = False
    for i in range(n):
        if s[i] <= cut:
            singular = True
            for p in range(n):
                for q in range(n):
                    projector[p, q] -= u[p, i] * u[q, i]
    if not singular:
        return np.linalg.lstsq(a, b, rcond)[0]
    return projector @ np.linalg.lstsq(a @ projector, b, rcond)[0]


@jit
def anderson_push(changes, images, count, change, scaled_image, last_change, last_image):
    """Append (change - last_change, scaled_image - last_image) to Anderson's history
    (rows oldest first, at most changes.shape[0] of them, the oldest dropped); the new
    count."""
    depth = changes.shape[0]
    if count == depth:
        for row in range(depth - 1):
            changes[row] = changes[row + 1]
            images[row] = images[row + 1]
        count -= 1
    for k in range(change.shape[0]):
        changes[count, k] = change[k] - last_change[k]
        images[count, k] = scaled_image[k] - last_image[k]
    return count + 1


@jit
def anderson_iterate(changes, images, count, change, scaled_image, scales, neutral, out):
    """Anderson's type II iterate (Walker & Ni 2011, SIAM J. Numer. Anal. 49(4), mixing 1)
    into out: (g - G w) * scales, w the least-squares weights of the count history rows of
    changes (F) against change (F w ~ f, LAPACK gelsd with numpy.linalg.lstsq's default
    cut-off), G the rows of images; all in scaled units. The one arithmetic of both the
    compiled loop (kernel.anderson) and steady_state's Python one.

    An iterate that moves z more than 1 / neutral times the largest step between the
    history's iterates is the plain image g instead: so far an extrapolation needs a
    multiplier within about neutral of 1, a direction the map neither contracts nor
    expands (an undamped resonance, where every period adds the same growth and the
    rounded map's fixed point lies some 1e15 steps away)."""
    n = change.shape[0]
    matrix = np.empty((n, count))
    moved = 0.0  # the largest step between history iterates (scaled, max norm)
    for i in range(n):
        for j in range(count):
            matrix[i, j] = changes[j, i]
            moved = max(moved, abs(images[j, i] - changes[j, i]))
    weights = np.linalg.lstsq(matrix, change, 2.220446049250313e-16 * max(n, count))[0]
    step = 0.0  # this iterate's move from z = g - f (scaled, max norm)
    for k in range(n):
        combined = scaled_image[k]
        for j in range(count):
            combined -= images[j, k] * weights[j]
        out[k] = combined * scales[k]
        step = max(step, abs(combined - scaled_image[k] + change[k]))
    if not step * neutral <= moved:
        for k in range(n):
            out[k] = scaled_image[k] * scales[k]


@jit
def step_matrices(a_modes, q_input, q_viscous, h, phi, w_input, w_viscous):
    """Per mode: phi = exp(a h) and the Van Loan integrals of q_input[mode] and q_viscous
    over one step h (one compiled call for all modes)."""
    n = a_modes.shape[1]
    work = np.empty((4, 2 * n + 1, 2 * n))
    for mask in range(a_modes.shape[0]):
        a = np.ascontiguousarray(a_modes[mask])
        expm_into(phi[mask], a, h, work)
        van_loan_into(w_input[mask], a, np.ascontiguousarray(q_input[mask]), h, work)
        van_loan_into(w_viscous[mask], a, q_viscous, h, work)


@jit_inline
def quadratic(w, y):
    """y' w y."""
    n = y.shape[0]
    acc = 0.0
    for i in range(n):
        row = 0.0
        for j in range(n):
            row += w[i, j] * y[j]
        acc += y[i] * row
    return acc


@jit_inline
def dot(a, b):
    """Inner product of two vectors."""
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


# Row and matrix helpers that index a stacked array instead of taking a view of it: in the
# stepping loop a view (rows[i]) costs an atomic reference-count increment and decrement,
# which measured as two thirds of the loop's time; these do the same arithmetic in the same
# order as dot, quadratic and matvec_into on the view.


@jit_inline
def copy_into(out, x):
    """out[:] = x element by element (a slice assignment needs numba's runtime)."""
    for i in range(x.shape[0]):
        out[i] = x[i]


@jit_inline
def dot_at(rows, i, y):
    """rows[i] . y for a 2-D array."""
    acc = 0.0
    for k in range(y.shape[0]):
        acc += rows[i, k] * y[k]
    return acc


@jit_inline
def dot_at2(rows, i, j, y):
    """rows[i, j] . y for a 3-D array."""
    acc = 0.0
    for k in range(y.shape[0]):
        acc += rows[i, j, k] * y[k]
    return acc


@jit_inline
def rounding_scale_at(rows, i, y):
    """Sum of |rows[i, k] y_k|: the size of the rounding error of rows[i] . y, over eps."""
    acc = 0.0
    for k in range(y.shape[0]):
        acc += abs(rows[i, k] * y[k])
    return acc


@jit_inline
def rounding_scale_at2(rows, i, j, y):
    """Sum of |rows[i, j, k] y_k|: the size of the rounding error of that product, over eps."""
    acc = 0.0
    for k in range(y.shape[0]):
        acc += abs(rows[i, j, k] * y[k])
    return acc


@jit_inline
def matvec_at(out, matrices, i, x):
    """out = matrices[i] @ x without allocating (out must not be x)."""
    n = out.shape[0]
    m = x.shape[0]
    for r in range(n):
        acc = 0.0
        for k in range(m):
            acc += matrices[i, r, k] * x[k]
        out[r] = acc


@jit_inline
def quadratic_at(matrices, i, y):
    """y' matrices[i] y."""
    n = y.shape[0]
    acc = 0.0
    for r in range(n):
        row = 0.0
        for k in range(n):
            row += matrices[i, r, k] * y[k]
        acc += y[r] * row
    return acc


SERIES_TERMS = 48
RECIPROCALS = 1.0 / np.arange(1.0, SERIES_TERMS + 1.0)  # 1 / (m + 1)


@jit_plain
def build_series(a, y0, h, series, magnitude):
    """Taylor vectors of y(s h) = exp(a s h) y0: series[k] = (a h)^k y0 / k!, s in [0, 1].

    Returns the number of terms after which every component's terms are below 1e-18 of
    that component's size (so small components, such as a displacement next to the unit
    exosystem states, are as accurate as large ones), or 0 when the series would converge
    too slowly or cancel too much (then use expm); series has SERIES_TERMS rows; magnitude
    is scratch of y0's size.
    """
    n = y0.shape[0]
    size = 0.0
    for i in range(n):
        series[0, i] = y0[i]
        magnitude[i] = abs(y0[i])
        size = max(size, abs(y0[i]))
    if size == 0.0:
        return 1
    largest = size
    small = 0
    for k in range(1, series.shape[0]):
        converged = True
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += a[i, j] * series[k - 1, j]
            acc *= h / k
            series[k, i] = acc
            term = abs(acc)
            if term > magnitude[i]:
                magnitude[i] = term
            if term > 1e-18 * magnitude[i]:
                converged = False
            largest = max(largest, term)
        if largest > 16.0 * size:
            return 0
        if converged:
            small += 1
            if small == 2:
                return k + 1
        else:
            small = 0
    return 0


@jit_plain
def series_state(series, count, s, out):
    """out = y(s h) = sum_k s^k series[k] (Horner)."""
    n = out.shape[0]
    for i in range(n):
        acc = 0.0
        for k in range(count - 1, -1, -1):
            acc = acc * s + series[k, i]
        out[i] = acc


@jit_plain
def series_energy_pairs(series, count, pairs, s, h, p, q):
    """Integral over tau in [0, s h] of sum_i (a_i . y)(b_i . y), from the Taylor vectors.

    pairs[i, 0] = a_i, pairs[i, 1] = b_i; each product of two polynomials in s is integrated
    term by term up to degree count - 1, the order to which the Taylor vectors themselves
    are exact (the terms left out are below 1e-18 of the largest product). Zero pairs are
    skipped. p, q: scratch vectors of at least count entries.
    """
    total = 0.0
    n = series.shape[1]
    for f in range(pairs.shape[0]):
        empty = True
        for i in range(n):
            if pairs[f, 0, i] != 0.0:
                empty = False
                break
        if empty:
            continue
        for k in range(count):
            acc_a = 0.0
            acc_b = 0.0
            for i in range(n):
                acc_a += pairs[f, 0, i] * series[k, i]
                acc_b += pairs[f, 1, i] * series[k, i]
            p[k] = acc_a
            q[k] = acc_b
        # s * sum_m c_m s^m / (m + 1), c_m = sum_j p_j q_(m-j), by Horner's rule in s
        acc = 0.0
        for m in range(count - 1, -1, -1):
            coefficient = 0.0
            for j in range(m + 1):
                coefficient += p[j] * q[m - j]
            acc = acc * s + coefficient * RECIPROCALS[m]
        total += acc * s
    return total * h
