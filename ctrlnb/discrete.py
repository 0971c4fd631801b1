"""Discrete time: zero-order-hold discretisation, stability tests, discrete full-state feedback.

The notes' recap states the discrete stability test as "the absolute value of the real part of
the eigenvalues less than 1". That is an erratum: x[k] = A^k x[0] decays exactly when every
eigenvalue has *modulus* |lambda| < 1 (:func:`is_stable_discrete`). For example the eigenvalues
0.5 +- 0.95j have real part 0.5 but modulus 1.07, and the state grows.
"""

from __future__ import annotations

import numpy as np

from ._calls import explains_bad_calls
from ._exponential import expm as _expm
from ._spectrum import _eig_rounding, _not_stable
from ._validate import (
    as_matrix,
    as_vector,
    ndim,
    positive_scalar,
    refuse_number_first,
    state_pair,
    whole_number,
)
from .errors import ControlInputError
from .simulate import SimResult, _check_blowup

__all__ = ["c2d", "is_stable", "is_stable_discrete", "simulate_discrete"]

@explains_bad_calls
def c2d(A, B, dt) -> tuple[np.ndarray, np.ndarray]:
    """Discretise x' = A x + B u with a zero-order hold: x[k+1] = Ad x[k] + Bd u[k].

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    dt : float
        Sampling period, > 0.

    Returns
    -------
    Ad : ndarray, shape (n, n)
        ``expm(A dt)``.
    Bd : ndarray, shape (n, m)
        ``integral_0^dt expm(A s) ds B``.

    Raises
    ------
    ControlInputError
        If the pair (A, B) is not valid, or dt is not a finite, positive number.

    Notes
    -----
    Both come from one exponential of the block matrix: ``expm([[A, B], [0, 0]] dt) =
    [[Ad, Bd], [0, I]]`` (no inverse of A, so a singular A such as the double integrator is fine).
    It is scaled and squared here (:func:`ctrlnb._exponential.expm`), not by scipy's ``expm``, whose
    shortcut for a triangular matrix cancels when two diagonal entries nearly agree: for
    ``A = [[-0.1 * 3, 1], [0, -0.3]]`` and ``dt = 10`` it gave ``Ad[0, 1] = 0.46875``, not 0.4979.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import c2d
    >>> Ad, Bd = c2d([[0, 1], [0, 0]], [0, 1], 0.1)
    >>> print(np.round(Ad, 4))
    [[1.  0.1]
     [0.  1. ]]
    >>> print(np.round(Bd.ravel(), 4))
    [0.005 0.1  ]
    """
    refuse_number_first(A, B, dt, "c2d(A, B, dt)", "dt", "c2d(A, B, 0.1)")
    A, B = state_pair(A, B)
    dt = positive_scalar(dt, "dt")
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    with np.errstate(all="ignore"):
        Mdt = M * dt
        E = _expm(Mdt, split=n)
    if not np.all(np.isfinite(E)):
        # A dt (or B dt) beyond the largest float has no exponential to compute, however
        # stable A is
        what = "e^(A dt) overflows"
        for name, given, block in (("A", A, Mdt[:n, :n]), ("B", B, Mdt[:n, n:])):
            if not np.all(np.isfinite(block)):
                what = (f"{name} dt itself overflows floating point (the largest entry of "
                        f"{name} is {np.max(np.abs(given)):.3g}), so Ad and Bd cannot be computed")
                break
        raise ControlInputError(
            f"dt = {dt:g} is too long for this A: {what}. Use a smaller dt (a sampling period "
            "much shorter than the system's time constants).")
    return E[:n, :n], E[:n, n:]


def _refuse_eigenvalues(A, caller: str, test: str) -> None:
    """A flat list given for the matrix is most likely its eigenvalues: say what to give."""
    if ndim(A, "A") == 1:
        raise ControlInputError(
            f"{caller}(A) takes the matrix, e.g. A - B @ K, not its eigenvalues; got a flat "
            f"list of numbers, {A!r:.40}. To test eigenvalues p yourself: {test}.")


@explains_bad_calls
def is_stable(A) -> bool:
    """Continuous-time (asymptotic) stability: every eigenvalue of A has a negative real part.

    Parameters
    ----------
    A : array_like, shape (n, n)

    Returns
    -------
    bool
        True if max Re(lambda) < 0. An eigenvalue on the imaginary axis is not stable, also
        when round-off puts it a hair to the left: a real part within the distance rounding
        may have moved that eigenvalue (about 100 eps ||A|| times its condition number; see
        Notes) counts as zero.

    Raises
    ------
    ControlInputError
        If A is not a square matrix of finite numbers (for a python-control system,
        pass ``sys.A``).

    Notes
    -----
    The margin is per eigenvalue and relative to ``||A||``, not to the largest eigenvalue:
    a slow pole beside a fast one, ``diag(-1e-3, -2e8)``, is stable (a margin of 1e-9 of the
    largest modulus, 0.2, called it not stable), while a pole placed on the imaginary axis
    stays unstable whatever rounding does to it.

    Examples
    --------
    >>> from ctrlnb import is_stable
    >>> is_stable([[0, 1], [-6, -5]]), is_stable([[0, 1], [0, 0]])
    (True, False)
    >>> is_stable([[0, 1, 0], [0, 0, 1], [-20, -10, -2]])  # poles -2, +-j sqrt(10)
    False
    """
    _refuse_eigenvalues(A, "is_stable", "np.all(np.real(p) < 0)")
    A = as_matrix(A, "A", square=True, real=False)   # a complex A has eigenvalues too
    # per eigenvalue and relative to ||A|| (not to 1): a slow system, A = 1e-10 diag(-1, -2), is
    # stable, and so is a fast, lightly damped one, [[0, 1], [-1e8, -0.1]]
    return not np.any(_not_stable(*_eig_rounding(A)))


@explains_bad_calls
def is_stable_discrete(A) -> bool:
    """Discrete-time stability of x[k+1] = A x[k]: every eigenvalue has modulus |lambda| < 1.

    Parameters
    ----------
    A : array_like, shape (n, n)

    Returns
    -------
    bool
        True if the spectral radius max |lambda| < 1 (a modulus within the distance rounding
        may have moved that eigenvalue, as in :func:`is_stable`, counts as 1).

    Notes
    -----
    The notes test ``|Re(lambda)| < 1``, which is wrong for complex eigenvalues: 0.5 +- 0.95j pass
    that test but have modulus ~1.07, so A^k grows.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import is_stable_discrete
    >>> A = [[0.5, 0.95], [-0.95, 0.5]]          # eigenvalues 0.5 +- 0.95j
    >>> bool(np.all(np.abs(np.linalg.eigvals(A).real) < 1))   # the notes' test
    True
    >>> is_stable_discrete(A)
    False
    """
    _refuse_eigenvalues(A, "is_stable_discrete", "np.all(np.abs(p) < 1)")
    A = as_matrix(A, "A", square=True, real=False)   # a complex A has eigenvalues too
    lam, rounding = _eig_rounding(A)
    return bool(np.all(np.abs(lam) < 1.0 - rounding))


#: The most steps simulate_discrete and ctrlnb.energy.steer_discrete take (about 10 s and
#: 2 s of work); more is a typo, and steer_discrete's matrix would fill the memory.
MAX_STEPS = 1_000_000
FEWER_STEPS = "Use fewer steps, or a longer step each."


@explains_bad_calls
def simulate_discrete(A, B, K, x0, steps, *, dt: float = 1.0,
                      blowup: float = 1e12) -> SimResult:
    """Discrete full-state feedback u[k] = -K x[k], x[k+1] = (A - BK) x[k].

    Parameters
    ----------
    A : array_like, shape (n, n)
        Discrete state matrix (e.g. ``Ad`` from :func:`c2d`).
    B : array_like, shape (n, m)
    K : array_like, shape (m, n)
        Gain (a 1-D K is a row); pass zeros for the open loop.
    x0 : array_like, shape (n,)
    steps : int
        Number of steps k = 1..steps (the result has steps + 1 samples), at most 1,000,000.
    dt : float, optional
        Sampling period, only used for the time axis ``t = dt * k`` (default 1: t is k).
    blowup : float, optional
        Stop early (``diverged=True``) once any |x_i| exceeds this (default 1e12); an ``x0``
        already that large is refused, as in :func:`ctrlnb.simulate_lti`.

    Returns
    -------
    SimResult
        ``t`` (steps + 1,), ``x`` (steps + 1, n) with row k = x[k] = (A - BK)^k x0, and
        ``u`` (steps + 1, m) with row k = -K x[k].

    Raises
    ------
    ControlInputError
        If the shapes disagree, or steps is not a whole number from 0 to 1,000,000.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import simulate_discrete
    >>> res = simulate_discrete([[1.0]], [1.0], [0.5], [1.0], 3)
    >>> print(res.x[:, 0])
    [1.    0.5   0.25  0.125]
    >>> print(res.u[:, 0])
    [-0.5    -0.25   -0.125  -0.0625]
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    K = as_matrix(K, "K", rows=m, cols=n, rows_of="one per input", cols_of="one per state")
    x0 = as_vector(x0, "x0", size=n)
    steps = whole_number(steps, "steps (the number of steps k = 1..steps)", maximum=MAX_STEPS,
                         advice=FEWER_STEPS)
    dt = positive_scalar(dt, "dt")
    blowup = _check_blowup(x0, blowup)
    A_cl = A - B @ K
    X = np.empty((steps + 1, n))
    X[0] = x0
    kept, diverged, message = steps + 1, False, ""
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(1, steps + 1):
            X[k] = A_cl @ X[k - 1]
            if not np.all(np.isfinite(X[k])) or np.max(np.abs(X[k])) > blowup:
                kept, diverged = k, True
                message = (f"The state exceeded {blowup:g} in size at step k = {k}, so the "
                           f"simulation stopped early ({k} of {steps + 1} samples returned). "
                           "Check that every eigenvalue of A - BK has modulus below 1.")
                break
    X = X[:kept]
    return SimResult(dt * np.arange(kept), X, -X @ K.T, diverged, message)
