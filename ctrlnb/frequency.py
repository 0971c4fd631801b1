"""Steady-state error for a sinusoidal reference, from the closed loop's frequency response.

The lectures track ``r(t) = sin(w t)`` with full-state feedback. The reference enters the loop as a
combination of ``r`` and its derivatives ``rho = [r, r', ..., r^(q-1)]``:

* the reference state ``x_ref = M rho`` (``M`` is n x q; e.g. ``[[1, 0], [0, 1]]`` for
  ``x_ref = [r; r']``),
* an optional feedforward ``u_ff = F rho`` (``F`` is m x q; e.g. ``[[3, 2, 1]]`` for
  ``u_ff = r'' + 2 r' + 3 r``),
* an optional direct term ``E rho`` in the dynamics (the integrator's ``-[r; 0; 0]``).

With ``u = u_ff - K (x - x_ref)`` the closed loop is
``x' = (A - BK) x + (B K M + B F + E) rho`` and the tracking error is ``e = C x - r``. Since
``rho(s) = [1, s, ..., s^(q-1)]^T r(s)``, the transfer function from ``r`` to ``e`` is

    G_e(s) = C (sI - A + BK)^-1 (B K M + B F + E) [1; s; ...; s^(q-1)] - 1,

and, once the transient has died out (A - BK Hurwitz), ``r = a sin(w t + phi)`` leaves the error
``e = a |G_e(jw)| sin(w t + phi + arg G_e(jw))``.

Examples
--------
>>> from ctrlnb import sinusoid_error
>>> from ctrlnb.examples import spring_mass_damper
>>> A, B = spring_mass_damper()
>>> err = sinusoid_error(A, B, [[3.0, 3.0]], [[1, 0], [0, 1]], omega=2.0)
>>> round(err.amplitude, 4), err.stable
(0.4043, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.signal import ss2tf

from . import _exact
from ._calls import explains_bad_calls
from ._exponential import expm as _expm
from ._spectrum import _eig_rounding, _not_stable, _show
from ._validate import as_matrix, as_vector, finite_scalar, ndim, positive_scalar, state_pair
from .controllability import _warn_cond
from .errors import ControlInputError
from .references import Reference, VectorReference, _derivative_amplitude
from .simulate import SimResult, _check_blowup

__all__ = [
    "SinusoidalError",
    "sinusoid_response",
    "error_gain",
    "error_transfer_function",
    "fit_sinusoid",
    "sinusoid_error",
]

# The parameters the functions below share, written once and filled into their docstrings
# (``%(name)s``), as scipy.ndimage does: each function's help() lists every argument it takes.
_PARAMETERS = {
    "loop": """\
    A : array_like, shape (n, n)
        The plant's state matrix.
    B : array_like, shape (n, m)
        The plant's input matrix.
    K : array_like, shape (m, n)
        The feedback gain in ``u = u_ff - K (x - x_ref)``.
    x_ref : array_like, shape (n, q)
        ``x_ref = x_ref @ [r, r', ..., r^(q-1)]``: which derivative of r each state should
        follow (``np.eye(2)`` for ``x_ref = [r, r']``).""",
    "omega": """\
    omega : float
        Frequency in rad/s, >= 0 (zero is allowed: ``G_e(0)`` is the set-point error per unit
        of a constant reference).""",
    "C": """\
    C : array_like, shape (1, n), optional
        The tracked output, error ``e = C x - r``. Default: the first state whose row of
        ``x_ref`` is ``[1, 0, ...]``.""",
    "u_ff_E": """\
    u_ff : array_like, shape (m, q'), optional
        Feedforward ``u_ff = u_ff @ [r, r', ...]`` (``[[3, 2, 1]]`` for
        ``u_ff = r'' + 2 r' + 3 r``). Default: none.
    E : array_like, shape (n, q''), optional
        A direct reference term ``E @ [r, r', ...]`` in ``x'`` (e.g. ``-[[1], [0], [0]]`` for
        the integrator state ``e_I' = x1 - r``). Default: none.""",
}


def _fill_parameters(func):
    """Fill the shared :data:`_PARAMETERS` blocks into ``func``'s docstring."""
    if func.__doc__:                        # None under python -OO
        func.__doc__ = func.__doc__ % _PARAMETERS
    return func


@dataclass(frozen=True)
class SinusoidalError:
    """The steady-state error left by a sinusoidal reference.

    Attributes
    ----------
    omega : float
        The reference frequency (rad/s).
    gain : complex
        ``G_e(j omega)``, the reference-to-error frequency response.
    amplitude : float
        The error amplitude, ``|G_e(j omega)|`` times the reference amplitude.
    phase : float
        ``arg G_e(j omega)`` in radians: the error leads the reference by this angle.
    stable : bool
        Whether ``A - BK`` is Hurwitz. If not, there is no steady state and ``amplitude`` is only
        the forced component of a response that grows without bound.
    """

    omega: float
    gain: complex
    amplitude: float
    phase: float
    stable: bool


def _loop(A, B, K, x_ref, C, u_ff, E, *, need_c=True, full=False, exact=False):
    """Validate the loop description; return Acl, the q input columns and C as arrays (with
    ``exact``, the pieces A, B, K, M, F, E and C instead, for :mod:`ctrlnb._exact`)."""
    A, B = state_pair(A, B)
    n, m = B.shape
    K = as_matrix(K, "K", rows=m, cols=n, rows_of="one per input", cols_of="one per state")
    examples = {"x_ref": ("[[1]] for x_ref = r" if n == 1 else
                          f"np.eye({n}) for x_ref = [r; r'; ...]"),
                "u_ff": ("[[3, 2, 1]] for u_ff = 3r + 2r' + r''" if m == 1 else
                         f"a {m} x q matrix F for u_ff = F [r; r'; ...]")}
    for name, value, rows in (("x_ref", x_ref, n), ("u_ff", u_ff, m)):
        # a number is the 1 x 1 matrix (x_ref = r for one state, u_ff = c r for one input);
        # a signal is refused: here the reference is always r = sin(omega t)
        if isinstance(value, Reference | VectorReference) or callable(value) or (
                ndim(value, name) == 0 and value is not None and rows != 1):
            raise ControlInputError(
                f"{name} here is a matrix of coefficients ({rows} row(s)) on [r, r', r'', ...], "
                f"not a signal{'' if rows == 1 else ' or a number'}: e.g. {name} = "
                f"{examples[name]}. The reference is r = sin(omega t); omega sets it. "
                "(simulate_feedback takes signals instead.)")
    if x_ref is None:
        raise ControlInputError(
            f"x_ref is missing (None); give the coefficients ({n} row(s), one per state) on "
            f"[r, r', r'', ...], e.g. x_ref = {examples['x_ref']}.")
    M = as_matrix(x_ref, "x_ref", rows=n, rows_of="one per state", example=examples["x_ref"])
    parts = [M]
    if u_ff is not None:
        parts.append(as_matrix(u_ff, "u_ff", rows=m, rows_of="one per input",
                               example=examples["u_ff"]))
    if E is not None:
        parts.append(as_matrix(E, "E", rows=n, rows_of="one per state"))
    q = max(p.shape[1] for p in parts)

    def pad(P):
        return np.hstack([P, np.zeros((P.shape[0], q - P.shape[1]))])

    Bref = B @ K @ pad(M)
    if u_ff is not None:
        Bref = Bref + B @ pad(parts[1])
    if E is not None:
        Bref = Bref + pad(parts[-1])
    if full:
        F = pad(parts[1]) if u_ff is not None else np.zeros((m, q))
        return A, B, K, pad(M), F, Bref
    pieces = (A, B, K, pad(M), pad(parts[1]) if u_ff is not None else None,
              pad(parts[-1]) if E is not None else None)
    if not need_c and not exact:
        return A - B @ K, Bref, None
    if C is None:
        target = np.zeros(q)
        target[0] = 1.0
        rows = [i for i in range(n) if np.allclose(pad(M)[i], target)]
        if not rows:
            raise ControlInputError(
                "C (the tracked output) was not given and no state has x_ref row [1, 0, ...] "
                f"(a state whose reference is r itself); x_ref is {M.tolist()}. "
                "Pass C, e.g. C=[0, 1, 0] to track the second state."
            )
        C = np.zeros((1, n))
        C[0, rows[0]] = 1.0
    else:
        C = as_matrix(C, "C", rows=1, cols=n)
    if exact:
        return (*pieces, C)
    return A - B @ K, Bref, C


@explains_bad_calls
@_fill_parameters
def error_gain(A, B, K, x_ref, omega, *, C=None, u_ff=None, E=None) -> complex:
    """The reference-to-error frequency response ``G_e(j omega)`` of a tracking loop.

    Parameters
    ----------
%(loop)s
%(omega)s
%(C)s
%(u_ff_E)s

    Returns
    -------
    complex

    Raises
    ------
    ControlInputError
        If ``j omega`` is a closed-loop eigenvalue, to within the rounding of the computed
        eigenvalues (100 ``eps ||A - BK||`` times the eigenvalue's condition number, as
        :func:`~ctrlnb.steady_state_error` uses for the stability boundary): the loop resonates
        and has no sinusoidal steady state. A stable loop with fast poles is not refused at
        ``omega = 0``, however badly conditioned ``A - BK`` is. Also if the highest derivative
        of r the loop uses (the last nonzero column of ``x_ref``, ``u_ff`` or ``E``),
        ``r^(k)`` of amplitude ``omega^k``, is beyond floating point (``omega = 1e200`` with
        ``u_ff = [[3, 2, 1]]``: 1e400); the message says up to which omega it is finite.

    Notes
    -----
    ``G_e(jw) = C (jw I - A + BK)^-1 (B K M + B F + E) [1, jw, (jw)^2, ...]^T - 1``, evaluated by
    one linear solve (no transfer-function polynomials, so it is cheap enough for a slider).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.frequency import error_gain
    >>> g = error_gain([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], [[1, 0], [0, 1]], 2.0)
    >>> print(np.round(g, 4))
    (-0.3654-0.1731j)
    """
    return _error_gain(A, B, K, x_ref, omega, C, u_ff, E)[0]


def _used_order(*coefficients: np.ndarray) -> int:
    """The highest derivative of r the loop uses: the last column of the coefficient matrices
    (on [r, r', r'', ...]) with a nonzero entry, 0 when only r itself (or nothing) is used."""
    used = [int(np.flatnonzero(np.any(P != 0, axis=0))[-1]) for P in coefficients
            if np.any(P != 0)]
    return max(used, default=0)


def _powers(who: str, w: float, amplitude: float, order: int) -> np.ndarray:
    """``[1, j w, (j w)^2, ..., (j w)^order]``, or ControlInputError when the highest
    derivative of ``amplitude sin(w t)`` is beyond floating point (its (j w)^k overflowed
    to inf and 0 * inf to NaN, and the gain came out as NaN with only numpy's warnings)."""
    _derivative_amplitude(amplitude, w, order, who,
                          ", which the loop uses (a column of x_ref, u_ff or E multiplies it),")
    return (1j * w) ** np.arange(order + 1)


def _error_gain(A, B, K, x_ref, omega, C, u_ff, E, amplitude: float = 1.0,
                who: str = "error_gain") -> tuple[complex, bool]:
    """:func:`error_gain`, and whether the closed loop is stable (from the same eigenvalues);
    ``amplitude`` (the reference's, for the range of omega) and ``who`` are the caller's."""
    w = positive_scalar(omega, "omega", allow_zero=True)
    Acl, Bref, C = _loop(A, B, K, x_ref, C, u_ff, E)
    k = _used_order(Bref)
    jw = _powers(who, w, amplitude, k)
    shifted, stable = _shifted(Acl, w)
    with np.errstate(over="ignore", invalid="ignore"):
        g = complex((C @ np.linalg.solve(shifted, Bref[:, :k + 1] @ jw))[0] - 1.0)
    if not np.isfinite(g):
        raise ControlInputError(
            f"{who}: G_e(j omega) is not finite in floating point at omega = {w:g} rad/s: the "
            "reference's terms in the loop, (B K x_ref + B u_ff + E) [1, j omega, ...], "
            "overflow (about 1.8e308 is the largest float). Choose a lower omega, or smaller "
            "gains and coefficients.")
    return g, stable


def _shifted(Acl: np.ndarray, w: float) -> tuple[np.ndarray, bool]:
    """``j w I - Acl`` and whether ``Acl`` is stable, or ControlInputError when ``j w`` is a
    closed-loop pole (its distance to one is within that eigenvalue's rounding error)."""
    lam, rounding = _eig_rounding(Acl)
    hit = np.abs(1j * w - lam) <= rounding
    if np.any(hit):
        raise ControlInputError(
            f"j*omega = {w:g}j is (to within rounding) a closed-loop eigenvalue, eig(A - BK) = "
            f"{_show(lam[hit])}: the loop resonates and has no sinusoidal steady state. Move "
            "the poles off the imaginary axis or change omega."
        )
    return 1j * w * np.eye(Acl.shape[0]) - Acl, not np.any(_not_stable(lam, rounding))


#: error_transfer_function: numerator coefficients below this fraction of the denominator's
#: (compared at the poles' scale) are rounding noise.
_NUM_RTOL = 1e-10


def _polynomial_degree(Acl: np.ndarray, Bref: np.ndarray, C: np.ndarray) -> int:
    """Degree of the polynomial part of ``G_e(s)``, 0 when ``G_e`` is proper.

    ``(sI - Acl)^-1 = sum_j Acl^j s^-(j+1)``, so the term ``s^k C (sI - Acl)^-1 b_k`` of
    ``G_e`` puts ``C Acl^j b_k`` on ``s^(k-1-j)``: the coefficient of ``s^p`` (p >= 1) is
    ``h_p = sum_(k > p) C Acl^(k-1-p) b_k``. An ``h_p`` within the rounding error of that sum,
    ``100 n q eps sum |C| |Acl|^(k-1-p) |b_k|``, counts as zero.
    """
    n, q = Bref.shape
    powers, sizes = [Bref], [np.abs(Bref)]             # Acl^j Bref and |Acl|^j |Bref|
    for _ in range(q - 2):
        powers.append(Acl @ powers[-1])
        sizes.append(np.abs(Acl) @ sizes[-1])
    for p in range(q - 2, 0, -1):
        h = sum(float(C[0] @ powers[k - 1 - p][:, k]) for k in range(p + 1, q))
        bound = sum(float(np.abs(C[0]) @ sizes[k - 1 - p][:, k]) for k in range(p + 1, q))
        if abs(h) > 100 * n * q * np.finfo(float).eps * bound:
            return p
    return 0


@explains_bad_calls
@_fill_parameters
def error_transfer_function(A, B, K, x_ref, *, C=None, u_ff=None, E=None,
                            name: str = "reference_to_error") -> ct.TransferFunction:
    """The reference-to-error transfer function ``G_e(s)`` as a named python-control system.

    Parameters
    ----------
%(loop)s
%(C)s
%(u_ff_E)s
    name : str, optional
        The system's name in python-control (default ``"reference_to_error"``).

    Returns
    -------
    control.TransferFunction
        SISO, input ``r``, output ``e``, over the closed-loop characteristic polynomial
        ``det(sI - A + BK)`` (common factors are *not* cancelled). Up to 10 states both
        polynomials are computed exactly from the numbers given (in rational arithmetic,
        rounded once at the end), so an exact cancellation is an exact zero and a small true
        coefficient is kept (poles spread over six decades leave one of 1e-5 beside 1e3).
        Beyond 10 states they come from eigenvalues, and rounding noise is removed from the
        numerator: it is never of higher degree than the exact one (a proper ``G_e`` stays
        proper), and a coefficient below 1e-10 of the denominator's is set to zero, both
        compared at the scale of the poles (as coefficients of ``z = s / rho``, ``rho`` the
        largest pole modulus, so that a loop made faster is cleaned alike).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import error_transfer_function
    >>> G = error_transfer_function([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], [[1, 0], [0, 1]])
    >>> print(np.round(G.num[0][0], 4), np.round(G.den[0][0], 4))
    [-1. -2. -3.] [1. 5. 6.]
    >>> print(np.round(G(2j), 4))
    (-0.3654-0.1731j)
    """
    if not isinstance(name, str) or not name:
        raise ControlInputError(f"name must be a non-empty string (the system's name); got "
                                f"{name!r}.")
    pieces = _loop(A, B, K, x_ref, C, u_ff, E, exact=True)
    if pieces[0].shape[0] <= _exact.MAX_STATES:
        num, den = _exact.error_polynomials(*pieces)
        return ct.tf(num, den, name=name, inputs="r", outputs="e")
    A, B, K, M, F, E, C = pieces
    Acl = A - B @ K
    Bref = B @ K @ M + (B @ F if F is not None else 0) + (E if E is not None else 0)
    n, q = Bref.shape
    # one common denominator det(sI - Acl); numerator sum_k s^k N_k(s) - det(sI - Acl)
    poles = np.linalg.eigvals(Acl)
    den = np.real(np.poly(poles))
    num = -den
    for k in range(q):
        if np.any(Bref[:, k]):
            N_k = np.atleast_2d(ss2tf(Acl, Bref[:, [k]], C, np.zeros((1, 1)))[0])[0]
            num = np.polyadd(num, np.polymul(N_k, np.eye(1, k + 1)[0]))
    num = num[-(n + _polynomial_degree(Acl, Bref, C) + 1):]    # the rest cancels exactly
    # coefficient sizes at the poles' scale, log |c_i rho^i| for the power i (log 0 = -inf)
    log_rho = np.log(float(np.max(np.abs(poles))) or 1.0)
    with np.errstate(divide="ignore"):
        size = np.log(np.abs(num)) + np.arange(num.size)[::-1] * log_rho
        den_size = np.max(np.log(np.abs(den)) + np.arange(n, -1, -1) * log_rho)
    num = np.where(size > np.log(_NUM_RTOL) + den_size, num, 0.0)
    nz = np.flatnonzero(num)
    num = num[nz[0]:] if nz.size else np.zeros(1)
    return ct.tf(num, den, name=name, inputs="r", outputs="e")


@explains_bad_calls
@_fill_parameters
def sinusoid_error(A, B, K, x_ref, omega, *, amplitude=1.0, C=None, u_ff=None,
                   E=None) -> SinusoidalError:
    """Predict the steady-state error left by ``r = amplitude * sin(omega t)``.

    Parameters
    ----------
%(loop)s
%(omega)s
    amplitude : float, optional
        Scales the reference (default 1). A negative amplitude is the same sinusoid shifted by
        pi: the error amplitude is ``|amplitude| |G_e(j omega)|`` and its phase relative to the
        reference is unchanged. At ``omega = 0`` the reference is constant and ``amplitude`` is
        the size of the error it leaves (``|G_e(0)|`` per unit of ``r``), as in
        :func:`sinusoid_response`.
%(C)s
%(u_ff_E)s

    Returns
    -------
    SinusoidalError

    Raises
    ------
    ControlInputError
        At resonance, or for an omega whose derivatives of r overflow, as :func:`error_gain`
        (with ``|amplitude| omega^k``).

    Examples
    --------
    The lecture's spring-mass-damper, poles -2 and -3 (K = [3, 3]), tracking sin(2t):

    >>> from ctrlnb import sinusoid_error
    >>> err = sinusoid_error([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], [[1, 0], [0, 1]], 2.0)
    >>> round(err.amplitude, 4), round(err.phase, 4)
    (0.4043, -2.6992)

    The feedforward ``u_ff = r'' + 2 r' + 3 r`` removes it:

    >>> err = sinusoid_error([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], [[1, 0], [0, 1]], 2.0,
    ...                      u_ff=[[3, 2, 1]])
    >>> err.amplitude < 1e-12
    True
    """
    a = abs(finite_scalar(amplitude, "amplitude"))
    g, stable = _error_gain(A, B, K, x_ref, omega, C, u_ff, E, amplitude=a,
                            who="sinusoid_error")
    return SinusoidalError(omega=float(omega), gain=g, amplitude=a * abs(g),
                           phase=float(np.angle(g)), stable=stable)


@explains_bad_calls
def fit_sinusoid(t, y, omega, *, t_from=None) -> tuple[float, float, float]:
    """Least-squares fit ``y ~ a sin(omega t + phi) + c`` to a simulated signal.

    Used to measure the steady-state amplitude and phase of a simulated error over its last
    periods, to compare with :func:`sinusoid_error` (a fit is exact for a pure sinusoid, unlike
    the peak of a sampled signal).

    Parameters
    ----------
    t, y : array_like, shape (N,)
        Sample times and values.
    omega : float
        The known frequency (rad/s).
    t_from : float, optional
        Fit only samples with ``t >= t_from`` (default: all of them).

    Returns
    -------
    amplitude : float
    phase : float
        ``phi`` in radians, in (-pi, pi].
    offset : float
        ``c``.

    Raises
    ------
    ControlInputError
        If

        - ``t`` is not increasing, or fewer than 3 samples are fitted;
        - the samples alias at ``omega``: 2 or fewer per period at their median spacing (at
          exactly 2, ``sin(omega t)`` and ``cos(omega t)`` are proportional at the samples, so
          their amplitudes cannot be separated; at fewer, the samples fit a lower frequency,
          an alias, as well, and the fit would return that component's amplitude as omega's);
        - the samples span so small a part of a period that the least-squares matrix is
          singular to rounding.

    Warns
    -----
    IllConditionedWarning
        If the least-squares matrix is badly conditioned (cond > 1e10: sampling within about
        1e-11 of 2 per period, or samples over a tiny part of one period), so that noise in
        ``y`` is amplified.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import fit_sinusoid
    >>> t = np.arange(0, 10, 0.1)
    >>> a, phi, c = fit_sinusoid(t, 0.5 * np.sin(2 * t - 1.0) + 0.2, 2.0)
    >>> print(np.round([a, phi, c], 4))
    [ 0.5 -1.   0.2]
    >>> fit_sinusoid(t, np.sin(2 * t), 2 + 20 * np.pi)   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: fit_sinusoid: ... too sparse for omega = 64.8319 rad/s ...
    """
    t = as_vector(t, "t")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ControlInputError("fit_sinusoid: t must be strictly increasing (the sample times "
                                "of y); try t = res.t of the simulation.")
    y = as_vector(y, "y", size=t.size, per="time sample")
    w = positive_scalar(omega, "omega")
    t_from = t[0] if t_from is None else finite_scalar(t_from, "t_from")
    keep = t >= t_from
    if keep.sum() < 3:
        raise ControlInputError(
            f"fit_sinusoid needs at least 3 samples at t >= t_from; got {int(keep.sum())}. "
            "Use an earlier t_from or a longer simulation."
        )
    tk = t[keep]
    X = np.column_stack([np.sin(w * tk), np.cos(w * tk), np.ones_like(tk)])
    (p, q, c), _, rank, sv = np.linalg.lstsq(X, y[keep], rcond=None)
    period, spacing = 2 * np.pi / w, float(np.median(np.diff(tk)))
    fine = int(np.ceil(20 * (tk[-1] - tk[0]) / period)) + 1       # 20 samples per period
    advice = (f"Sample more finely: more than 2 samples per period are needed, e.g. 20, "
              f"t = np.linspace({tk[0]:.4g}, {tk[-1]:.4g}, {fine}); or check omega.")
    aliased = period <= 2.0 * spacing * (1.0 + 1e-12)       # 2 or fewer samples per period
    if rank < 3 and not aliased:
        # not aliasing: the samples cover so small a part of a period that cos(omega t) equals
        # the offset's column of ones to the last digit
        raise ControlInputError(
            f"fit_sinusoid: the samples at t >= t_from span {tk[-1] - tk[0]:.3g} s, too small a "
            f"part of the period {period:.3g} s for omega = {w:g} rad/s: sin(omega t), "
            "cos(omega t) and the offset cannot be told apart over it. Fit over at least one "
            f"period: an earlier t_from (at most {tk[-1] - period:.4g}) if t is longer, or a "
            f"longer simulation (from t = {tk[0]:.4g} to at least {tk[0] + period:.4g} s).")
    if aliased:
        # 2 or fewer samples per period: at exactly 2 the columns are dependent (rank < 3);
        # below, they are not, but the data fit an alias omega' = omega - 2 pi k / spacing as
        # well as omega (sin(2 t) sampled at 0.1 s "has" a 64.8 rad/s component of amplitude 1)
        raise ControlInputError(
            f"fit_sinusoid: the samples at t >= t_from are too sparse for omega = {w:g} rad/s "
            f"(period {period:.3g} s): at a spacing of {spacing:.3g} s that is "
            f"{period / spacing:.3g} samples per period, and sin(omega t), cos(omega t) and the "
            f"offset cannot be told apart at the sample times (aliasing). {advice}")
    _warn_cond(sv[0] / sv[-1], "fit_sinusoid's least-squares problem (nearly aliased "
               "sampling, or a stretch of samples much shorter than a period)", advice)
    phi = float(np.arctan2(q, p))
    # arctan2 gives -pi for a q of -0.0 or rounding below it (y = -sin(omega t)): the same angle
    # as pi, the end of (-pi, pi] that the docstring promises
    return float(np.hypot(p, q)), (np.pi if phi == -np.pi else phi), float(c)


@explains_bad_calls
@_fill_parameters
def sinusoid_response(A, B, K, x_ref, omega, x0, t, *, amplitude=1.0, phase=0.0, u_ff=None,
                      E=None, blowup=1e6) -> SimResult:
    """Exact closed-loop response to ``r = amplitude sin(omega t + phase)``: forced plus free.

    The forced (steady-state) response is ``x_p(t) = Im(X a e^{j(omega t + phase)})`` with
    ``X = (j omega I - A + BK)^-1 (B K M + B F + E) [1, j omega, ...]^T``, the frequency response;
    the rest is the free response ``expm((A - BK)(t - t0)) (x0 - x_p(t0))``. This is the
    frequency-response view of a simulation, and a fast exact simulator for a slider.

    Parameters
    ----------
%(loop)s
    omega : float
        Frequency in rad/s, >= 0 (at 0 the reference is the constant
        ``amplitude * sin(phase)``, as for ``Sinusoid(omega=0)``).
    x0 : array_like, shape (n,)
        State at ``t[0]``.
    t : array_like, shape (T,)
        Increasing sample times (one matrix exponential when uniform).
    amplitude, phase : float, optional
        Of the reference (default ``sin(omega t)``); a negative amplitude is a phase shift of
        pi, as for :class:`~ctrlnb.Sinusoid`.
%(u_ff_E)s
    blowup : float, optional
        Stop (``diverged=True``) at the first sample where some ``|x_i| > blowup``.

    Returns
    -------
    ctrlnb.simulate.SimResult
        ``x`` (T, n) and ``u`` (T, m), ``u = u_ff - K (x - x_ref)``.

    Raises
    ------
    ControlInputError
        If ``j omega`` is a closed-loop eigenvalue (resonance: no sinusoidal forced response),
        or the derivatives of r overflow, as :func:`sinusoid_error`.

    Examples
    --------
    Agrees with :func:`ctrlnb.simulate_feedback` on the lecture's loop:

    >>> import numpy as np
    >>> from ctrlnb import Sinusoid, simulate_feedback
    >>> from ctrlnb import sinusoid_response
    >>> A, B, K = [[0, 1], [-3, -2]], [[0], [1]], [[3, 3]]
    >>> t = np.linspace(0, 25, 251)
    >>> fr = sinusoid_response(A, B, K, np.eye(2), 2.0, [0, 0], t)
    >>> sim = simulate_feedback(A, B, K, [0, 0], t, x_ref=Sinusoid(omega=2.0))
    >>> bool(np.allclose(fr.x, sim.x, atol=1e-9)), bool(np.allclose(fr.u, sim.u, atol=1e-9))
    (True, True)
    """
    A, B, K, M, F, Bref = _loop(A, B, K, x_ref, None, u_ff, E, full=True)
    n, q = Bref.shape
    w = positive_scalar(omega, "omega", allow_zero=True)
    a = finite_scalar(amplitude, "amplitude")
    phase = finite_scalar(phase, "phase")
    x0 = as_vector(x0, "x0", size=n)
    blowup = _check_blowup(x0, blowup)
    t = as_vector(t, "t")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ControlInputError("t must be strictly increasing; try t = np.linspace(0, 25, 501).")
    Acl = A - B @ K
    k = _used_order(Bref, M, F)
    jw = _powers("sinusoid_response", w, a, k)
    M, F, Bref = M[:, :k + 1], F[:, :k + 1], Bref[:, :k + 1]
    X = np.linalg.solve(_shifted(Acl, w)[0], Bref @ jw)
    phasor = a * np.exp(1j * (w * t + float(phase)))            # (T,)
    xp = np.imag(np.outer(phasor, X))                          # (T, n)
    free = np.empty((t.size, n))
    free[0] = x0 - xp[0]
    h = np.diff(t)
    uniform = t.size > 2 and np.allclose(h, h[0], rtol=1e-12, atol=0.0)
    # _expm, not scipy's expm, which cancels on a triangular A - BK with nearly equal diagonal
    # entries (ctrlnb._exponential); an unstable loop over a coarse grid may overflow to inf,
    # which the result reports below, in words
    with np.errstate(over="ignore", invalid="ignore"):
        Phi = _expm(Acl * h[0]) if uniform else None
        for k in range(1, t.size):
            step = Phi if uniform else _expm(Acl * h[k - 1])
            free[k] = step @ free[k - 1]
        x = xp + free
        ref = np.imag(np.outer(phasor, M @ jw))
        ff = np.imag(np.outer(phasor, F @ jw))
        u = ff - (x - ref) @ K.T
        bad = ~np.all(np.isfinite(x) & (np.abs(x) <= blowup), axis=1)
    if np.any(bad):
        k = int(np.argmax(bad))
        msg = (f"The state exceeded {blowup:g} in size near t = {t[k]:.4g} s, so the response "
               f"stops early ({k} of {t.size} samples returned). The closed loop is unstable: "
               "check that every eigenvalue of A - BK has a negative real part.")
        return SimResult(t[:k], x[:k], u[:k], True, msg)
    return SimResult(t, x, u)
