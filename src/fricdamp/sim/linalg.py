"""Small dense linear algebra compiled with numba: matrix exponential and Van Loan integrals.

The matrices here are small (the augmented state of a few degrees of freedom), so a
scaling-and-squaring Taylor exponential is both accurate to rounding and cheap:
after scaling, ||A / 2^s||_1 <= 1/2 and 18 Taylor terms leave a truncation error below
0.5^19 / 19! ~ 1.6e-23 relative.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit as _jit

jit = _jit(globals())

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


@jit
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


@jit
def dot(a, b):
    """Inner product of two vectors."""
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc
