"""How far rounding may have moved each computed eigenvalue: the boundary tests of stability
(:func:`ctrlnb.is_stable`), of steady states (:func:`ctrlnb.steady_state_error`) and of
resonance (:func:`ctrlnb.sinusoid_error`) share it."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

#: How far rounding may move a computed eigenvalue, in units of its first-order estimate
#: eps ||A||_F kappa (see _eig_rounding). Measured on about 8000 random loops (acker and place,
#: n = 2..10) whose gain puts a pole at 0 or at +-j w: at most 21, mostly below 5.
_EIG_ROUNDING = 100.0


def _eig_rounding(A) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` and, for each, the radius within which rounding may have moved it.

    A computed eigenvalue is an exact one of ``A + E`` with ``||E||`` about ``eps ||A||``,
    which moves a simple eigenvalue by up to ``kappa ||E||``; ``kappa = 1 / |y^H x|`` (unit left
    and right eigenvectors) is its condition number. Both are taken on the balanced matrix,
    which LAPACK works on, so that a badly scaled companion matrix is not blamed for its
    scaling. The radius is :data:`_EIG_ROUNDING` times ``eps ||A||_F kappa``, capped at
    ``sqrt(eps) ||A||_F``, how far a double root moves: an eigenvalue of a Jordan block
    (``kappa`` infinite) moves by about that, and a defective eigenvalue on the imaginary axis
    is still caught, since its computed copies straddle it. The radius is relative to
    ``||A||``, not to the eigenvalue, so that an eigenvalue at 0 has one, and per eigenvalue,
    so that a slow pole beside a fast one (``diag(-1e-3, -2e8)``) is not swamped.
    """
    with np.errstate(invalid="ignore"):       # scipy casts extreme scale factors to int
        balanced = scipy.linalg.matrix_balance(A, permute=False)[0]
    big = float(np.max(np.abs(balanced))) if balanced.size else 0.0
    # eig of the matrix scaled by a power of two (exactly) to entries below 1, then scaled
    # back: scipy (1.17) returns wrong eigenvalues for entries beyond about 1e137 or below
    # 1e-100 (diag(1e150, 2e150) gave 7.4e137, 1.5e138; 1e-200 [[0, 1], [-6, -5]] -3.4e-139)
    e = math.frexp(big)[1] if big > 0 else 0
    half, rest = 2.0 ** (e // 2), 2.0 ** (e - e // 2)          # 2^e, which may overflow, in two
    lam, left, right = scipy.linalg.eig(balanced / half / rest, left=True, right=True)
    lam = lam * half * rest
    with np.errstate(divide="ignore"):
        kappa = 1.0 / np.abs(np.sum(left.conj() * right, axis=0))
    eps = np.finfo(float).eps
    # the margin of 100 is on the first-order estimate only: with it on the cap as well, a
    # double pole at -1 beside one at -1e6 (radius 100 sqrt(eps) ||A|| = 1.5) was "unstable"
    reach = np.minimum(_EIG_ROUNDING * kappa, 1.0 / np.sqrt(eps))
    size = big * float(np.linalg.norm(balanced / big)) if big > 0 else 0.0  # no overflow at 1e160
    return lam, eps * size * reach


def _not_stable(lam: np.ndarray, rounding: np.ndarray) -> np.ndarray:
    """Which eigenvalues (from :func:`_eig_rounding`) are not continuous-time stable: on the
    imaginary axis to within their rounding radius, or right of it."""
    return lam.real >= -rounding


#: How far, in units of eps**(1/k) max(|lambda|, 1), the k computed copies of a k-fold
#: eigenvalue may lie from their mean and still be read as one eigenvalue (merge_repeated).
#: Measured: a triple pole at -2 placed by acker comes back 1.6e-5 apart (about 1.3 units).
_REPEAT_SPREAD = 30.0


def merge_repeated(lam) -> np.ndarray:
    """Computed eigenvalues with each numerically repeated one written as its copies' mean.

    LAPACK returns a k-fold eigenvalue of a defective matrix (a pole placed k times with one
    input) as k copies spread over about ``eps**(1/k) |lambda|``: a triple pole placed at -2
    comes back as ``-2-1.6e-05i``, ``-2+1.6e-05i`` and ``-1.99998``. A group of k copies within
    :data:`_REPEAT_SPREAD` ``eps**(1/k) max(|mean|, 1)`` of their mean is replaced by k times
    the mean, which is accurate to about ``eps |lambda|``; a mean whose imaginary part is
    rounding is real. Distinct eigenvalues are returned as they are, in their order.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb._spectrum import merge_repeated
    >>> lam = np.array([-2.00000899 - 1.5568e-5j, -2.00000899 + 1.5568e-5j, -1.99998202])
    >>> print(np.round(merge_repeated(lam), 12))
    [-2. -2. -2.]
    >>> print(merge_repeated([-2.0, -2.1, -2.2]))
    [-2.  -2.1 -2.2]
    """
    lam = np.atleast_1d(np.asarray(lam, dtype=complex)).copy()
    eps = np.finfo(float).eps
    free = list(range(lam.size))
    while free:
        i = free[0]
        nearest = sorted(free, key=lambda j: abs(lam[j] - lam[i]))
        for k in range(len(nearest), 1, -1):
            group = nearest[:k]
            mean = lam[group].mean()
            if np.max(np.abs(lam[group] - mean)) <= (_REPEAT_SPREAD * eps ** (1.0 / k)
                                                     * max(abs(mean), 1.0)):
                if abs(mean.imag) <= 1e3 * eps * max(abs(mean), 1.0):
                    mean = complex(mean.real, 0.0)
                lam[group] = mean
                break
        else:
            group = [i]
        free = [j for j in free if j not in group]
    return lam.real if np.all(lam.imag == 0) else lam


def _show(values) -> str:
    """Poles as a short list for a message, real ones without "+0j".

    Examples
    --------
    >>> from ctrlnb._spectrum import _show
    >>> _show([-3, -1 + 2j, -1 - 2j, 2 + 1e-17j])
    '[-3, -1-2j, -1+2j, 2]'
    """
    z = np.sort_complex(np.asarray(values, dtype=complex))
    return "[" + ", ".join(f"{v.real:.4g}" if abs(v.imag) <= 1e-12 * max(1.0, abs(v))
                           else f"{v.real:.4g}{v.imag:+.4g}j" for v in z) + "]"
