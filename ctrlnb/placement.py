"""Pole placement: Ackermann's formula as the lecture writes it, ``place``, closed-loop poles.

With full-state feedback ``u = -K x`` the closed loop is ``x' = (A - BK) x``; choosing ``K`` so
that the eigenvalues of ``A - BK`` are the desired poles is pole placement. Both design functions
share one validation step (:func:`_check_poles`) and refuse an uncontrollable pair with
:class:`~ctrlnb.errors.NotControllableError`, instead of silently returning a gain that does not
place the poles.
"""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import scipy.optimize
import scipy.special

from . import _validate
from ._calls import explains_bad_calls
from ._spectrum import _eig_rounding, _show
from .controllability import (
    COND_WARN,
    _last_row_of_inverse,
    _modes_and_basis,
    _pbh_sigma,
    _real_pair,
    _require_controllable,
    ctrb,
)
from .errors import ControlInputError, IllConditionedWarning, warn

__all__ = ["acker", "place", "closed_loop_poles"]

#: Relative tolerance within which a complex pole's partner must equal its conjugate.
CONJ_RTOL = 1e-10


def _check_poles(poles, n: int, *, max_repeat: int | None = None) -> np.ndarray:
    """Validate desired poles: count n, finite, conjugate pairs, repetition (for ``place``).

    Returns a real array, or a complex one whose pairs are exact conjugates (so that
    ``np.poly`` of it is real). ``max_repeat`` is rank(B) for :func:`place`, whose algorithm
    (scipy's ``place_poles``) cannot place one pole more than rank(B) times.
    """
    if poles is None:
        raise ControlInputError(f"poles are missing (None); give {n} desired closed-loop "
                                "eigenvalues, e.g. [-2, -3] or [-1+2j, -1-2j].")
    try:
        raw = np.asarray(poles)
        if _validate.holds_text(poles) or _validate.holds_text(raw):
            raise TypeError("text or True/False is not a pole")
        p = np.atleast_1d(np.squeeze(np.asarray(raw, dtype=complex)))
    except OverflowError:
        raise ControlInputError(_validate._too_large("poles")) from None
    except (TypeError, ValueError):
        _validate.refuse_symbols("poles", poles)
        raise ControlInputError(
            f"poles must be a list of numbers, e.g. [-2, -3] or [-1+2j, -1-2j] (without quotes); "
            f"got {poles!r:.60}."
        ) from None
    if p.ndim != 1:
        raise ControlInputError(f"poles must be a flat list (1-D); got shape {p.shape}.")
    if p.size != n:
        raise ControlInputError(
            f"poles: expected {n} poles, one per state (A is {n} x {n}); got {p.size}. "
            f"Give exactly {n} desired closed-loop eigenvalues."
        )
    if not np.all(np.isfinite(p)):
        raise ControlInputError(
            f"poles must all be finite numbers; got {np.array2string(p, separator=', ')} "
            "(NaN or infinity). Check how the poles were computed."
        )
    scale = np.maximum(1.0, np.abs(p))
    p[np.abs(p.imag) <= CONJ_RTOL * scale] = p[np.abs(p.imag) <= CONJ_RTOL * scale].real
    unmatched = [i for i in range(n) if p[i].imag < 0]
    for i in range(n):
        if p[i].imag <= 0:
            continue
        partner = [j for j in unmatched if abs(p[j] - np.conj(p[i])) <= CONJ_RTOL * scale[i]]
        if not partner:
            raise ControlInputError(_no_partner(p, i, unmatched, scale[i]))
        unmatched.remove(partner[0])
        p[partner[0]] = np.conj(p[i])
    if unmatched:
        raise ControlInputError(_no_partner(p, unmatched[0], [], 1.0))
    if max_repeat is not None:
        for value in p:
            count = int(np.sum(p == value))
            if count > max_repeat:
                shown = value.real if value.imag == 0 else value
                raise ControlInputError(
                    f"The pole {shown:g} is repeated {count} times, but place (scipy's "
                    f"place_poles) can place a pole at most rank(B) = {max_repeat} times. For a "
                    "single input with repeated poles use ctrlnb.acker; otherwise spread the "
                    "poles slightly, e.g. [-2, -2.01] instead of [-2, -2]."
                )
    return p.real.copy() if np.all(p.imag == 0) else p


def _no_partner(p: np.ndarray, i: int, candidates: list[int], scale: float) -> str:
    """The error for a complex pole p[i] whose conjugate is not among p[candidates]."""
    z = complex(p[i])
    near = min(candidates, key=lambda j: abs(p[j] - np.conj(z)), default=None)
    if near is not None:
        gap = abs(p[near] - np.conj(z))
        seen = (f" The nearest candidate, {complex(p[near])!r}, is {gap:.2g} away from it; a "
                f"partner must match to {CONJ_RTOL * scale:.0e}.")
    else:
        seen = ""
    return (f"Complex poles must come with their conjugates: {z!r} has no partner "
            f"{z.conjugate()!r}.{seen} A real system's closed-loop poles are real or come in "
            f"conjugate pairs. Write the pair from one number, e.g. z = {z!r}; "
            "poles = [z, np.conj(z), ...].")


def _polyvalm(coeffs: np.ndarray, A: np.ndarray) -> np.ndarray:
    """``Phi(A) = c0 A^n + c1 A^{n-1} + ... + cn I`` by Horner's rule (n matrix products)."""
    eye = np.eye(A.shape[0])
    Phi = coeffs[0] * eye
    for c in coeffs[1:]:
        Phi = Phi @ A + c * eye
    return Phi


@explains_bad_calls
def acker(A, B, poles):
    """State-feedback gain by Ackermann's formula, ``K = [0 ... 0 1] M_A^-1 Phi(A)``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, 1) or (n,)
        Input matrix of a single input.
    poles : array_like, shape (n,)
        Desired closed-loop poles (eigenvalues of ``A - BK``); complex ones in conjugate
        pairs; repeats allowed.

    Returns
    -------
    K : numpy.ndarray, shape (1, n)
        Gain for ``u = -K x``.

    Raises
    ------
    ControlInputError
        Wrong number of poles, a NaN or infinite pole, a complex pole without its conjugate,
        mismatched shapes, a multi-input ``B`` (use :func:`place`), or poles so far from the
        origin that the gain is not finite in floating point (``[-1e155, -1.2e155]``: the
        product of the poles, a coefficient of ``Phi``, is beyond 1.8e308).
    NotControllableError
        If ``(A, B)`` is not controllable; ``.modes`` holds the unreachable eigenvalues.

    Warns
    -----
    IllConditionedWarning
        If ``cond(M_A) > 1e10``: the solve may have lost about ``log10(cond)`` digits, and
        :func:`place` is the better tool; or if ``eig(A - BK)``, computed from the gain,
        misses ``poles`` by more than rounding (one warning, giving those poles and, for a
        nearly uncontrollable pair, the mode the input barely reaches). "More than rounding"
        is a placement score (see Notes) above 10, not the 1 at which :func:`place` warns:
        :func:`place` uses 1 to decide whether scipy's gain, or a fallback, is good enough,
        while Ackermann's gain is as exact as the solve allows, and a score of 1-10 is
        ``eig``'s own error on an ``A - BK`` with a large gain. So on the same pair and poles
        :func:`place` may warn where ``acker`` returns the same gain silently. Also when the
        gain is finite but ``A - BK`` overflows, so that no check is possible.

    Notes
    -----
    ``Phi(s) = prod (s - p_i)`` is the desired characteristic polynomial (coefficients by
    :func:`numpy.poly`, real because the poles are conjugate-closed), evaluated at ``A`` by
    Horner's rule. The row ``w^T = [0 ... 0 1] M_A^-1`` is found by solving
    ``M_A^T w = e_n`` -- no explicit inverse -- and ``K = w^T Phi(A)``. The placement score is
    the largest miss of ``eig(A - BK)``, relative to ``max(1, |pole|)``, in units of ``1e-4``
    (of ``1e-4 ** (1/k)`` for a pole repeated k times), or the largest error of the
    characteristic polynomial's coefficients in units of ``1e-8`` of their scale.

    Examples
    --------
    The lecture's double integrator with poles -2 and -3:

    >>> import numpy as np
    >>> from ctrlnb import acker
    >>> print(acker([[0, 1], [0, 0]], [0, 1], [-2, -3]))
    [[6. 5.]]
    """
    A, B = _real_pair(A, B)
    n, m = B.shape
    if m != 1:
        raise ControlInputError(
            f"acker (Ackermann's formula) needs a single input, B with one column; B has {m} "
            "columns. For several inputs use ctrlnb.place(A, B, poles)."
        )
    p = _check_poles(poles, n)
    _require_controllable(A, B, "acker")
    with warnings.catch_warnings(record=True) as solve_warnings, np.errstate(all="ignore"):
        warnings.simplefilter("always")
        K = _ackermann(A, B, p)
    if not np.all(np.isfinite(K)):
        raise _not_finite("acker", A, B, p)
    score = _placement_score(A, B, K, p)
    if np.isnan(score):                             # A - BK overflows: no check possible
        warn(_unchecked("acker", K), IllConditionedWarning)
    elif score <= _ACKER_WARN:
        for w in solve_warnings:                    # cond(M_A) large, yet the poles are placed
            warn(str(w.message), w.category)
    else:                                           # one message says both
        # A warning, not an error: the gain is Ackermann's, as exact as the solve allows; what
        # misses is eig(A - BK) computed from it, which rounding moves when |K| is large (a
        # nearly uncontrollable pair) or the poles are ill-conditioned.
        found = np.linalg.eigvals(A - B @ K)
        warn(
            f"acker: the closed-loop poles computed from this gain (K = "
            f"{np.array2string(K.ravel(), precision=4)}), eig(A - BK) = {_show(found)}, are not "
            f"the poles {_show(p)} asked for: they are hypersensitive to rounding. "
            f"{_weak_mode_note(A, B, K, other='ctrlnb.place')}", IllConditionedWarning)
    return K + 0.0                                  # + 0.0: no "-0." in a printout


def _ackermann(A: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The formula alone, K = [0 ... 0 1] M_A^-1 Phi(A), for a checked single-input pair."""
    w = _last_row_of_inverse(
        ctrb(A, b), "Use ctrlnb.place(A, B, poles), which does not go through M_A."
    )
    return (w @ _polyvalm(np.real(np.poly(p)), A)).reshape(1, A.shape[0])


#: place: a gain whose placement score (see _placement_score) is above 1 but at most this is
#: returned with an IllConditionedWarning; beyond it place raises (scipy did not converge and
#: no single input direction helped).
_WARN_SCORE = 1e3
#: acker: above this score, a warning that eig(A - BK) misses (10 x the rounding allowance: a
#: score of 1-10 is eigvals' own error on a matrix with a large gain, not a wrong K).
_ACKER_WARN = 10.0


def _weak_mode_note(A, B, K=None, *, other: str = "") -> str:
    """Why a placement is hypersensitive: a mode that B nearly fails to reach, or, failing
    that, the conditioning of M_A. ``other`` is the other design function to compare with
    (``"ctrlnb.place"`` from acker; none from place, which is the better tool already)."""
    lam, sigma = min(((r[0], r[1]) for r in (_pbh_sigma(A, B, z) for z in np.linalg.eigvals(A))),
                     key=lambda r: r[1])
    scale = max(1.0, float(np.linalg.norm(np.hstack([A, B]), 2)))
    cond = float(np.linalg.cond(ctrb(A, B)))
    size = "" if K is None else f" (here |K| = {np.linalg.norm(K):.2g})"
    compare = f"Compare {other}(A, B, poles), or try" if other else "Try"
    if sigma / scale < _NEARLY_UNREACHABLE:
        return (f"(A, B) is nearly uncontrollable: the input barely reaches the mode at "
                f"s = {_show([lam])[1:-1]} (the smallest singular value of [A - sI, B] there is "
                f"{sigma:.2g}, {sigma / scale:.2g} relative to [A, B]; cond(M_A) = {cond:.2g}). "
                f"Moving that mode takes a huge gain{size}, and rounding then moves the "
                "closed-loop poles. Change B so that the input reaches that mode better, or ask "
                "for a pole close to that mode's eigenvalue: a nearly unreachable mode can only "
                "be moved a little.")
    return (f"The placement is badly conditioned (cond(M_A) = {cond:.2g}{size}): the "
            "closed-loop eigenvalues move with the rounding of A - BK, and closed_loop_poles "
            f"shows that. {compare} poles closer to the eigenvalues of A (smaller gains).")


#: Below this relative distance to uncontrollability (min over eigenvalues s of the smallest
#: singular value of [A - sI, B], over ||[A, B]||) a failed placement is blamed on the mode.
_NEARLY_UNREACHABLE = 1e-6


@explains_bad_calls
def place(A, B, poles):
    """State-feedback gain placing the poles of ``A - BK`` (robust method, any number of inputs).

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    poles : array_like, shape (n,)
        Desired closed-loop poles; complex ones in conjugate pairs; no pole repeated more than
        ``rank(B)`` times.

    Returns
    -------
    K : numpy.ndarray, shape (m, n)
        Gain for ``u = -K x``.

    Raises
    ------
    ControlInputError
        Wrong number of poles, a NaN or infinite pole, a complex pole without its
        conjugate, a pole repeated more than ``rank(B)`` times, mismatched shapes, or poles so
        far from the origin that no finite gain is found (see :func:`acker`).
    NotControllableError
        If ``(A, B)`` is not controllable; ``.modes`` holds the unreachable eigenvalues.

    Warns
    -----
    IllConditionedWarning
        If no gain found places the poles to the expected accuracy (a placement score, see
        :func:`acker`, of at most 1) but the best one is close (a score of at most 1000).
        :func:`acker` warns only above 10: on a badly conditioned single-input design both
        may return the same gain, with ``eig(A - BK)`` off by a score of 1-10, and only
        ``place`` warns. Such a miss can be ``eig``'s rounding of ``A - BK`` rather than the
        gain's (on a 6-state example, ``eig`` is 1e-3 off while the exact eigenvalues for the
        returned gain are within 3e-9 of the poles); ``place`` flags it because it cannot
        tell it from a scipy iteration that did not converge. Also when the gain is finite but
        ``A - BK`` overflows, so that no check is possible.

    Notes
    -----
    :func:`control.place` (scipy's ``place_poles``, Tits-Yang) after the same validation as
    :func:`acker`. A ``B`` with dependent columns (``rank(B) < m``, which scipy refuses) is
    handled by placing with an orthonormal basis of its column directions and mapping the gain
    back. The result is checked (``eig(A - BK)`` against ``poles``); should scipy's iteration
    end with a gain that does not place them, one input direction ``g`` with a controllable,
    well-conditioned ``(A, B g)`` is used instead, ``K = g acker(A, B g, poles)``, and if none
    works ControlInputError is raised rather than a wrong gain returned (or, when the best gain
    is only moderately off, it is returned with an IllConditionedWarning). With several inputs the
    gain is not unique: the method picks the one
    with the best-conditioned closed-loop eigenvectors, so compare closed-loop poles, not
    gains.

    Examples
    --------
    The integrator design of the notes, poles -2, -3 and -4:

    >>> import numpy as np
    >>> from ctrlnb import place
    >>> A = [[0, 1, 0], [0, 0, 1], [0, -3, -2]]
    >>> print(np.round(place(A, [0, 0, 1], [-2, -3, -4]), 4))
    [[24. 23.  7.]]
    """
    A, B = _real_pair(A, B)
    n, m = B.shape
    rank_b = int(np.linalg.matrix_rank(B))
    if rank_b == 0:  # B = 0: no pole moves; say so before counting repeats against rank(B)
        _require_controllable(A, B, "place")
    p = _check_poles(poles, n, max_repeat=rank_b)
    _require_controllable(A, B, "place")
    if rank_b < m:
        # scipy's place_poles needs independent input columns. B = B V V^T for the right
        # singular vectors V of its nonzero singular values, so placing with B V (full column
        # rank) and mapping back, K = V K_r, gives the same A - BK.
        V = np.linalg.svd(B)[2][:rank_b].T
        return V @ place(A, B @ V, p) + 0.0          # + 0.0: no "-0." in a printout
    try:
        with np.errstate(all="ignore"):             # far poles: scipy's own overflows
            K = np.asarray(control.place(A, B, p), dtype=float).reshape(m, n)
    except ValueError:
        K = None
    best, unchecked = (np.inf, K), None             # unchecked: finite, A - BK overflows
    if K is not None:
        best = (_placement_score(A, B, K, p), K)
        if best[0] <= 1.0:
            return K + 0.0
        if np.isnan(best[0]):
            best, unchecked = (np.inf, K), K
    # scipy's iteration occasionally ends with a gain that does not place the poles (e.g. the
    # regression case in tests/test_placement.py). Fall back on one input direction g: if
    # (A, B g) is controllable, Ackermann's gain k for it gives K = g k.
    rng = np.random.default_rng(0)
    directions = [np.eye(m)[:, i] for i in range(m)]
    if m > 1:
        directions += [rng.standard_normal(m) for _ in range(8)]
    for g in directions:
        b = B @ g[:, None]
        with warnings.catch_warnings(), np.errstate(all="ignore"):   # (M_A may overflow: inf)
            warnings.simplefilter("ignore", IllConditionedWarning)     # skipped if it warns
            if _modes_and_basis(A, b, "place")[0].size or \
                    np.linalg.cond(ctrb(A, b)) > COND_WARN:
                continue
        with np.errstate(all="ignore"):
            K = g[:, None] @ _ackermann(A, b, p)
        score = _placement_score(A, B, K, p)
        if score <= 1.0:
            return K + 0.0
        if np.isnan(score):
            unchecked = K if unchecked is None else unchecked
            continue
        best = min(best, (score, K), key=lambda item: item[0])
    with np.errstate(all="ignore"):                 # (M_A of far poles overflows: inf)
        weak = _weak_mode_note(A, B)
    if best[0] <= _WARN_SCORE:
        warn(
            f"place: the closed-loop poles of the best gain found, "
            f"{_show(np.linalg.eigvals(A - B @ best[1]))}, differ from {_show(p)} by more than "
            f"the expected rounding error. Check closed_loop_poles(A, B, K). {weak}",
            IllConditionedWarning,
        )
        return best[1] + 0.0
    if unchecked is not None:
        warn(_unchecked("place", unchecked), IllConditionedWarning)
        return unchecked + 0.0
    if best[1] is None:                 # scipy raised, and no single direction was tried
        with np.errstate(all="ignore"):
            far = not np.all(np.isfinite(np.poly(p)))
        if far:
            raise _not_finite("place", A, B, p)
    elif not np.all(np.isfinite(best[1])):
        raise _not_finite("place", A, B, p)
    raise ControlInputError(
        f"place could not place the poles {_show(p)}: scipy's place_poles did not converge to "
        "a gain that places them, and no single input direction gives a usable Ackermann gain. "
        f"{weak}"
    )


_COEFF_RTOL = 1e-8  # characteristic-polynomial coefficients, relative to C(n, k) r^k


def _placement_score(A, B, K, poles, rtol: float = 1e-4) -> float:
    """How far eig(A - BK) is from ``poles`` (matched as a multiset); <= 1 means placed.

    A pole of multiplicity k may move by about ``rtol**(1/k)`` relative (a k-fold root is that
    sensitive), so a score above 1 flags a failure, not rounding. Infinite for a gain that is
    not finite; NaN when ``A - BK`` itself overflows, so that its poles cannot be computed
    (:func:`_unchecked` says so).

    Everything is computed on ``A - BK``, the poles and the eigenvalues divided by the power of
    two ``s`` nearest their size (exact, so the score is the same as unscaled): the
    coefficient test's scale ``C(n, k) r^k`` overflowed for far poles (``r = 1e4``, n = 10),
    and eig is wrong for entries beyond about 1e137 (see :mod:`ctrlnb._spectrum`).
    """
    if not np.all(np.isfinite(K)):
        return np.inf
    with np.errstate(over="ignore", invalid="ignore"):
        A_cl = A - B @ K
    if not np.all(np.isfinite(A_cl)):
        return np.nan
    big = max(1.0, float(np.max(np.abs(poles))), float(np.max(np.abs(A_cl))))
    inv = 2.0 ** -math.frexp(big)[1]        # 1 / s, s the power of two above big (exact)
    A_s, p_s = A_cl * inv, poles * inv
    eigs = np.linalg.eigvals(A_s)                      # eig(A - BK) / s
    rows, cols = scipy.optimize.linear_sum_assignment(np.abs(eigs[:, None] - p_s[None, :]))
    mult = np.array([np.sum(np.abs(poles - q) <= 1e-9 * max(1.0, abs(q))) for q in poles])
    err = np.abs(eigs[rows] - p_s[cols]) / np.maximum(inv, np.abs(p_s[cols]))
    roots = float(np.max(err / rtol ** (1.0 / mult[cols])))
    # The roots' tolerance must be loose for (nearly) repeated poles, so the characteristic
    # polynomial is checked as well: its coefficients are well conditioned however close the
    # poles are (a gain placing -2 and -1.98 for the poles -2, -2 - 1e-13 fails here). The k-th
    # coefficient of the scaled roots is that of the roots over s^k, as is its scale C(n, k) r^k.
    n = len(poles)
    r = max(inv, float(np.max(np.abs(p_s))), float(np.linalg.norm(A_s, 2)))
    scale = np.array([scipy.special.comb(n, k) * r ** k for k in range(n + 1)])
    coeff_err = np.abs(np.poly(eigs) - np.poly(p_s)) / scale
    return max(roots, float(np.max(coeff_err)) / _COEFF_RTOL)


def _unchecked(who: str, K: np.ndarray) -> str:
    """The warning for a finite gain whose closed loop A - BK overflows: not checkable."""
    return (f"{who}: the gain is finite (largest entry {np.max(np.abs(K)):.3g}) but A - BK "
            "overflows floating point, so its closed-loop poles cannot be computed to check "
            "that they are the poles asked for. Poles this far out need gains beyond what "
            "floating point holds: choose poles closer to the origin, or rescale the model "
            "(time in larger units, states in other units).")


def _not_finite(who: str, A: np.ndarray, B: np.ndarray, p: np.ndarray) -> ControlInputError:
    """The error for a gain that is not finite: poles too far out for floating point, or, if
    their polynomial is finite, a pair so badly conditioned that the gain overflows."""
    with np.errstate(all="ignore"):
        coeffs = np.poly(p)
    if not np.all(np.isfinite(coeffs)):
        size = float(np.max(np.abs(p)))
        return ControlInputError(
            f"{who}: the poles {_show(p)} are too far from the origin for floating point: the "
            f"desired characteristic polynomial's coefficients (up to the product of the "
            f"poles, about {size:.2g}^{p.size}) overflow the largest float, 1.8e308, so no "
            "finite gain can be computed. Choose poles closer to the origin, or rescale the "
            "model (time in larger units, so that the poles become smaller numbers).")
    if float(np.linalg.cond(ctrb(A, B))) > COND_WARN:
        why = _weak_mode_note(A, B)
    else:
        why = ("A and the poles together need a gain beyond the largest float, 1.8e308: "
               "choose poles closer to the origin, or rescale the model (other units for time "
               "and the states, so that the entries of A and the poles become smaller numbers).")
    return ControlInputError(
        f"{who}: the gain that places the poles {_show(p)} overflows floating point (it is not "
        f"finite). {why}")


@explains_bad_calls
def closed_loop_poles(A, B, K):
    """Eigenvalues of ``A - BK``, sorted by real part, then imaginary part.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    K : array_like, shape (m, n) or (n,)
        Feedback gain (``u = -K x``); a 1-D ``K`` is a row.

    Returns
    -------
    numpy.ndarray, shape (n,)
        The closed-loop poles (real dtype when all are real).

    Raises
    ------
    ControlInputError
        If ``K`` is not ``(m, n)``, has complex entries (a gain is real; ``A`` and ``B`` may
        be complex, e.g. after a complex similarity transform), the other shapes do not
        match, or ``A - BK`` overflows floating point.

    Warns
    -----
    IllConditionedWarning
        If rounding may have moved a pole by more than 10 % of ``max(|pole|, 1)``: 100 eps
        ``||A - BK||`` times its condition number, as :func:`~ctrlnb.is_stable` measures it.
        A pole much smaller than ``||A - BK||`` is lost: for ``A = [[0, 1], [-2, -3]]`` and
        ``K = [1e300, 1e300]`` eig returns -1e300 and 0, where the second pole is about -1.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import closed_loop_poles
    >>> print(np.round(closed_loop_poles([[0, 1], [0, 0]], [0, 1], [6, 5]), 4))
    [-3. -2.]
    """
    # closed_loop_poles(K, A, B): a gain where A goes (a row, or flat as this docstring
    # writes K: shape (1, n)) and a square matrix where B goes
    a_shape = {1: (1, np.size(A)), 2: np.shape(A)}.get(_validate.ndim(A, "A"))
    b_shape = np.shape(B) if _validate.ndim(B, "B") == 2 else None
    if a_shape and b_shape and a_shape[0] < a_shape[1] == b_shape[0] == b_shape[1]:
        raise ControlInputError(
            f"closed_loop_poles(A, B, K): A has shape {a_shape}, a gain's shape, and B is "
            f"square {b_shape}: the arguments look out of order. The call is "
            "closed_loop_poles(A, B, K), e.g. closed_loop_poles(A, B, [[6, 5]]).")
    A, B = _validate.state_pair(A, B, real=False)
    n, m = B.shape
    K = _validate.as_matrix(K, "K")
    if K.shape != (m, n):
        flipped = ""
        if K.shape == (n, m) and K.size <= 12:
            rows = ", ".join("[" + ", ".join(f"{v:g}" for v in row) + "]" for row in K.T)
            flipped = f" Its transpose fits: did you mean K = [{rows}]?"
        raise ControlInputError(
            f"K must have shape (inputs, states) = ({m}, {n}), one row per column of B; "
            f"got {K.shape}.{flipped}"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        A_cl = A - B @ K
    if not np.all(np.isfinite(A_cl)):
        raise ControlInputError(
            f"closed_loop_poles: A - BK overflows floating point (the largest entry of K is "
            f"{np.max(np.abs(K)):.3g}), so it has no eigenvalues to compute. Check the gain, or "
            "rescale the model (other units for time and the states).")
    poles = np.linalg.eigvals(A_cl)
    _warn_unreliable(A_cl, poles)
    return poles[np.lexsort((poles.imag, poles.real))]


#: closed_loop_poles warns when rounding may have moved a pole by more than this fraction of
#: max(|pole|, 1): its first digits may then be rounding, not the loop's. The radius is 100
#: times the first-order estimate; at 0.1 the warning matches acker's on nearly uncontrollable
#: pairs (tests/test_placement.py's _nearly_shared_mode: eig(A - BK) off by 0.15 % to 27 %
#: warns, by 6e-5 does not), where 0.01 also warned at a miss of 6e-5.
_UNRELIABLE = 0.1


def _warn_unreliable(A_cl: np.ndarray, poles: np.ndarray) -> None:
    """IllConditionedWarning when rounding may have moved an eigenvalue of ``A_cl`` by more
    than :data:`_UNRELIABLE` of ``max(|pole|, 1)``: a pole much smaller than ``||A - BK||``
    (``A - BK = [[0, 1], [-1e300, -1e300]]`` has the poles -1e300 and about -1, computed as
    0), or an ill-conditioned one (a nearly uncontrollable mode moved by a large gain).

    The radius is :func:`ctrlnb._spectrum._eig_rounding`'s, at most ``sqrt(eps)`` times the
    norm of the balanced matrix, which is below ``n`` times the sum of ``|A_cl|``: below that
    bound (every course loop) the radii are not computed at all.
    """
    eps = np.finfo(float).eps
    with np.errstate(over="ignore"):                # inf near 1e308: then it is checked
        bound = np.sqrt(eps) * A_cl.shape[0] * float(np.sum(np.abs(A_cl)))
    if bound <= _UNRELIABLE:
        return
    lam, radius = _eig_rounding(A_cl)
    bad = radius > _UNRELIABLE * np.maximum(np.abs(lam), 1.0)
    if not np.any(bad):
        return
    warn(f"closed_loop_poles: the pole(s) {_show(lam[bad])} of A - BK are not reliable: "
         f"rounding may have moved them by up to {float(np.max(radius[bad])):.2g} (100 eps "
         "||A - BK|| times each one's condition number; the entries of A - BK reach "
         f"{float(np.max(np.abs(A_cl))):.2g}), more than 10 % of their size, so the true "
         "poles may be anywhere that close. It happens to a pole much smaller than "
         "||A - BK|| (a large gain) and to an ill-conditioned one (a nearly uncontrollable "
         "mode). Use a smaller gain (poles closer to those of A), or rescale the model (other "
         "units for time and the states).", IllConditionedWarning)
