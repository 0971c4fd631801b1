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

import numpy as np
from scipy.linalg import expm as _scipy_expm

__all__ = ["expm"]


def expm(M: np.ndarray) -> np.ndarray:
    """e^M by scaling and squaring around ``scipy.linalg.expm`` of a matrix of 1-norm <= 1/2.

    A matrix with an infinite or NaN entry goes to scipy as it is (the callers report an
    overflow in words).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb._exponential import expm
    >>> A = np.array([[-0.1 * 3, 1.0], [0.0, -0.3]])   # two lags, the same rate twice
    >>> bool(np.isclose(expm(A * 10)[0, 1], 10 * np.exp(-3)))    # t e^{-0.3 t} at t = 10
    True
    """
    norm = float(np.linalg.norm(M, 1))
    if not np.isfinite(norm):
        return _scipy_expm(M)
    k = int(np.ceil(np.log2(norm / 0.5))) if norm > 0.5 else 0
    E = _scipy_expm(M / 2.0**k)
    for _ in range(k):
        E = E @ E
    return E
