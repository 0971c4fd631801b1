"""The matrix exponential used wherever ctrlnb propagates a linear system exactly.

scipy (1.17) squares a *triangular* matrix of larger norm with a shortcut whose superdiagonal
is (e^b - e^a) / (b - a): for nearly equal diagonal entries that cancels catastrophically
(``scipy.linalg.expm([[-4, 1], [0, -4 + 9e-16]])[0, 1]`` is 0.0195, not e^-4 = 0.0183). Such
matrices are ordinary in this course: two cascaded lags of the same rate, computed in two ways
(``-0.1 * 3`` and ``-0.3``), a real Schur block, mirror-image modes (+-a, as in the inverted
pendulum). :func:`expm` scales the matrix to a 1-norm of at most 1/2, where scipy needs no
squaring and takes its generic path, and squares back with plain products.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from scipy.linalg import expm as _scipy_expm

__all__ = ["expm"]


def expm(M: np.ndarray, split: int | None = None) -> np.ndarray:
    """e^M by scaling and squaring around ``scipy.linalg.expm`` of a matrix of 1-norm <= 1/2.

    A matrix with an infinite or NaN entry goes to scipy as it is (the callers report an
    overflow in words).

    ``split = n`` says that M is block upper triangular, ``[[M11, M12], [0, M22]]`` with M11
    n x n (a block exponential: ``[[A, B], [0, 0]]`` for c2d, a loop with its input's
    exosystem, Van Loan's gramian). Then an M12 larger than the diagonal blocks is scaled down
    by a power of two ``d`` first and the result's upper-right block scaled back, both exactly:
    ``e^M = D e^(D^-1 M D) D^-1`` with ``D = diag(I, d I)``. Without that, a large B alone
    would set the number of squarings, and ``e^(M11 / 2^k)`` would round to I: ``c2d([[1]],
    [[1e20]], 1)`` gave Ad = 1, not e. If the lower-left block is not zero, ``split`` is
    ignored.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb._exponential import expm
    >>> A = np.array([[-0.1 * 3, 1.0], [0.0, -0.3]])   # two lags, the same rate twice
    >>> bool(np.isclose(expm(A * 10)[0, 1], 10 * np.exp(-3)))    # t e^{-0.3 t} at t = 10
    True
    >>> E = expm(np.array([[1.0, 1e20], [0.0, 0.0]]), split=1)    # c2d of x' = x + 1e20 u
    >>> bool(np.isclose(E[0, 0], np.e)), bool(np.isclose(E[0, 1], 1e20 * (np.e - 1)))
    (True, True)
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        if split is not None and 0 < split < M.shape[0] and np.all(np.isfinite(M)) \
                and not np.any(M[split:, :split]):
            inner = max(_log2_norm1(M[:split, :split]), _log2_norm1(M[split:, split:]), -1.0)
            excess = _log2_norm1(M[:split, split:]) - inner      # (-inf for M12 = 0)
            if excess > 0:                  # M12 is the larger: ||M12|| / 2^e <= the others'
                e = int(np.ceil(excess))
                scaled = M.copy()
                scaled[:split, split:] = np.ldexp(M[:split, split:], -e)     # (exact)
                E = _squared(scaled)
                E[:split, split:] = np.ldexp(E[:split, split:], e)  # (inf if it overflows)
                return E
        return _squared(M)


def _log2_norm1(M: np.ndarray) -> float:
    """log2 of the 1-norm of a finite M, also where the norm is beyond the floats (-inf for 0)."""
    norm = float(np.abs(M).sum(axis=0).max(initial=0.0))     # (inf beyond the floats)
    if norm == math.inf:
        return math.log2(float(np.abs(np.ldexp(M, -64)).sum(axis=0).max())) + 64
    return math.log2(norm) if norm > 0 else -math.inf


def _squared(M: np.ndarray) -> np.ndarray:
    """e^M: scipy's expm of M / 2^k (1-norm <= 1/2), squared k times.

    M is balanced first (``scipy.linalg.matrix_balance`` without permutations: an exact
    similarity by powers of two, ``D^-1 M D``) when that lowers its 1-norm, so that a matrix
    in badly scaled units is not squared more often than its size needs: every squaring
    doubles the rounding error, and ``[[0, 1e-8], [-2e8, -3]]`` (the loop s^2 + 3 s + 2 with
    x2 in other units) had 30 squarings for a spectral radius of 2, which cost c2d's Bd at
    dt = 10 its fifth digit.
    """
    if not np.all(np.isfinite(M)):
        return _scipy_expm(M)
    if M.shape[0] > 1 and _log2_norm1(M) > 0.0 and _badly_scaled(M):   # (squarings to save)
        found = balance(M)
        if found is not None:
            balanced, e = found
            return np.ldexp(_squared_plain(balanced), e[:, None] - e[None, :])   # D e^Mb D^-1
    return _squared_plain(M)


def balance(M: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(Mb, e)``: ``Mb = D^-1 M D`` with ``D = diag(2^e)``, scipy's ``matrix_balance``
    without permutations (an exact similarity), when it at least halves the 1-norm of the
    finite M; None otherwise. Also the Gramian's doubling loop (:mod:`ctrlnb.energy`) uses it.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb._exponential import balance
    >>> Mb, powers = balance(np.array([[0.0, 1e-8], [-2e8, -3.0]]))   # x2 in units 1e8 too small
    >>> powers.tolist(), np.round(Mb, 4).tolist()                      # D = diag(2^-27, 1)
    ([-27, 0], [[0.0, 1.3422], [-1.4901, -3.0]])
    >>> balance(np.array([[0.0, 1.0], [-2.0, -3.0]])) is None
    True
    """
    with np.errstate(all="ignore"):
        balanced, (scale, _) = scipy.linalg.matrix_balance(M, permute=False, separate=True)
    if np.all(np.isfinite(balanced)) and np.all(scale > 0) and \
            _log2_norm1(balanced) < _log2_norm1(M) - 1.0:
        return balanced, np.rint(np.log2(scale)).astype(int)     # (scale holds powers of two)
    return None


def _badly_scaled(M: np.ndarray) -> bool:
    """Whether some off-diagonal row and column 1-norms of M differ by more than a factor 4
    (balancing could then lower the norm; a cheap test that spares the balancing otherwise)."""
    off = np.abs(M)
    np.fill_diagonal(off, 0.0)
    rows, cols = off.sum(axis=1), off.sum(axis=0)
    return bool(np.any((rows > 4.0 * cols) | (cols > 4.0 * rows)))


def _squared_plain(M: np.ndarray) -> np.ndarray:
    """e^M for a finite M, by scaling and squaring without balancing."""
    log2_norm = _log2_norm1(M)              # (finite also for a norm beyond the floats)
    k = math.ceil(log2_norm + 1) if log2_norm > -1 else 0      # ||M|| / 2^k <= 1/2
    E = _scipy_expm(np.ldexp(M, -k))       # M / 2^k, exactly (k may pass 1023)
    for _ in range(k):
        E = E @ E
    return E
