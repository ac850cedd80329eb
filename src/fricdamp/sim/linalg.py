"""Small dense linear algebra compiled with numba: matrix exponential and Van Loan integrals.

The matrices here are small (the augmented state of a few degrees of freedom), so a
scaling-and-squaring Taylor exponential is both accurate to rounding and cheap:
after scaling, ||A / 2^s||_1 <= 1/2 and 18 Taylor terms leave a truncation error below
0.5^19 / 19! ~ 1.6e-23 relative.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit as _jit
from ._jit import jit_inline as _jit_inline

jit = _jit(globals())
jit_inline = _jit_inline(globals())

TAYLOR_TERMS = 18


@jit
def matmul(a, b):
    """Dense product of two small square/rectangular float64 matrices."""
    n, m = a.shape
    p = b.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            aik = a[i, k]
            if aik != 0.0:
                for j in range(p):
                    out[i, j] += aik * b[k, j]
    return out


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


@jit
def expm(a, tau):
    """exp(a * tau) for a small square matrix by scaling and squaring of a Taylor series."""
    n = a.shape[0]
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(a[i, j])
        if col > norm:
            norm = col
    norm *= abs(tau)
    squarings = 0
    scale = tau
    while norm > 0.5:
        norm *= 0.5
        scale *= 0.5
        squarings += 1
    b = a * scale
    result = np.eye(n)
    for k in range(TAYLOR_TERMS, 0, -1):
        result = matmul(b, result) / k
        for i in range(n):
            result[i, i] += 1.0
    for _ in range(squarings):
        result = matmul(result, result)
    return result


@jit
def van_loan(a, q, tau):
    """Integral over s in [0, tau] of exp(a' s) q exp(a s) (Van Loan 1978).

    With z(s) = exp(a s) z0, the integral of z' q z over the piece is z0' W z0.
    """
    n = a.shape[0]
    big = np.zeros((2 * n, 2 * n))
    for i in range(n):
        for j in range(n):
            big[i, j] = -a[j, i]
            big[i, n + j] = q[i, j]
            big[n + i, n + j] = a[i, j]
    e = expm(big, tau)
    f12 = np.ascontiguousarray(e[:n, n:])
    f22t = np.ascontiguousarray(e[n:, n:].T)
    w = matmul(f22t, f12)
    # symmetrise: the integrand is symmetric, rounding is not
    return 0.5 * (w + w.T)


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


SERIES_TERMS = 48


@jit
def build_series(a, y0, h, series):
    """Taylor vectors of y(s h) = exp(a s h) y0: series[k] = (a h)^k y0 / k!, s in [0, 1].

    Returns the number of terms after which every component's terms are below 1e-18 of
    that component's size (so small components, such as a displacement next to the unit
    exosystem states, are as accurate as large ones), or 0 when the series would converge
    too slowly or cancel too much (then use expm); series has SERIES_TERMS rows.
    """
    n = y0.shape[0]
    size = 0.0
    magnitude = np.empty(n)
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


@jit
def series_state(series, count, s, out):
    """out = y(s h) = sum_k s^k series[k] (Horner)."""
    n = out.shape[0]
    for i in range(n):
        acc = 0.0
        for k in range(count - 1, -1, -1):
            acc = acc * s + series[k, i]
        out[i] = acc


@jit
def series_energy_pairs(series, count, pairs, s, h):
    """Integral over tau in [0, s h] of sum_i (a_i . y)(b_i . y), from the Taylor vectors.

    pairs[i, 0] = a_i, pairs[i, 1] = b_i; each product of two polynomials in s is integrated
    exactly. Zero pairs are skipped.
    """
    total = 0.0
    p = np.empty(count)
    q = np.empty(count)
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
        power = s
        for m in range(2 * count - 1):
            coefficient = 0.0
            for j in range(max(0, m - count + 1), min(m, count - 1) + 1):
                coefficient += p[j] * q[m - j]
            total += coefficient * power / (m + 1)
            power *= s
    return total * h
