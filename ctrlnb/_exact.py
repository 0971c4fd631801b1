"""Exact rational arithmetic on the floats a user gave: transfer-function polynomials without
rounding noise.

Every float is a rational number (a dyadic fraction), so the polynomials of a loop built from
float matrices can be computed exactly with :class:`fractions.Fraction` and rounded once at the
end. Cancellations that the structure of the loop makes exact (a chain of integrators tracking
every derivative of r has G_e = -s^n / den) then come out as exact zeros, and a small true
coefficient next to large ones (poles spread over six decades) is kept, where a floating-point
computation leaves noise that no single threshold can tell from it.

The cost grows as n^4 operations on fractions whose size grows with n: about 1 ms for n = 3,
12 ms for n = 6 and 0.1 s for n = 10 (random dense matrices with entries near 1; entries of
1e-300 took 0.7 s at n = 10, their fractions being longer). :data:`MAX_STATES` bounds where it
is used.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .errors import ControlInputError

#: the largest number of states for which the exact polynomials are computed
MAX_STATES = 10

_ZERO = Fraction(0)


def _rational(M) -> list[list[Fraction]]:
    return [[Fraction(float(v)) for v in row] for row in np.atleast_2d(M)]


def _product(X: list, Y: list) -> list[list[Fraction]]:
    columns = list(zip(*Y, strict=True))
    return [[sum((a * b for a, b in zip(row, col, strict=True) if a and b), _ZERO)
             for col in columns] for row in X]


def _sum(X: list, Y: list) -> list[list[Fraction]]:
    return [[a + b for a, b in zip(rx, ry, strict=True)] for rx, ry in zip(X, Y, strict=True)]


def error_polynomials(A, B, K, M, F, E, C) -> tuple[list[float], list[float]]:
    """Numerator and denominator (highest power first) of the reference-to-error transfer
    function ``C (sI - A + BK)^-1 (BKM + BF + E) [1, s, s^2, ...]^T - 1``, computed exactly.

    ``M``, ``F`` (or None) and ``E`` (or None) have the same number q of columns, the
    coefficients on ``r, r', ..., r^(q-1)``; ``C`` is the (1, n) row of the tracked output.

    Examples
    --------
    >>> from ctrlnb._exact import error_polynomials
    >>> error_polynomials([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], [[1], [0]], None, None,
    ...                   [[1, 0]])
    ([-1.0, -5.0, -3.0], [1.0, 5.0, 6.0])
    """
    A, B, K, M, C = (_rational(X) for X in (A, B, K, M, C))
    n = len(A)
    BK = _product(B, K)
    Acl = [[a - b for a, b in zip(ra, rb, strict=True)] for ra, rb in zip(A, BK, strict=True)]
    Bref = _product(BK, M)
    if F is not None:
        Bref = _sum(Bref, _product(B, _rational(F)))
    if E is not None:
        Bref = _sum(Bref, _rational(E))
    q = len(Bref[0])
    # Faddeev-LeVerrier: adj(sI - Acl) = sum_k R_k s^(n-k) (k = 1..n), with R_1 = I and
    # R_(k+1) = Acl R_k + c_k I, where det(sI - Acl) = sum_k c_k s^(n-k) and
    # c_k = -tr(Acl R_k) / k
    den = [Fraction(1)]
    R = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    C_adj = []                                    # C R_k, the rows behind each power
    for k in range(1, n + 1):
        C_adj.append(_product(C, R)[0])
        AR = _product(Acl, R)
        den.append(-sum(AR[i][i] for i in range(n)) / k)
        R = [[v + (den[-1] if i == j else 0) for j, v in enumerate(row)]
             for i, row in enumerate(AR)]
    # G_e = (sum_col s^col C adj(sI - Acl) b_col - den) / den; coefficients by power of s
    num = [_ZERO] * (n + q)
    for col in range(q):
        for k, row in enumerate(C_adj, start=1):
            num[n - k + col] += sum((c * b[col] for c, b in zip(row, Bref, strict=True)
                                     if c and b[col]), _ZERO)
    for k, c in enumerate(den):
        num[n - k] -= c
    while len(num) > 1 and num[-1] == 0:            # highest powers that cancel exactly
        num.pop()
    try:                                            # + 0.0: an underflow is 0, not -0
        return [float(v) + 0.0 for v in reversed(num)], [float(v) + 0.0 for v in den]
    except OverflowError:
        raise ControlInputError(
            "A coefficient of the transfer function is too large for floating point (beyond "
            "about 1.8e308): its polynomials multiply up to n entries of the loop's matrices. "
            "Rescale the units so that the entries are nearer 1.") from None
