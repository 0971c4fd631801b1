"""Controllability: the matrix M_A, the PBH (Hautus) test, output controllability, state transforms.

The lecture defines controllability through the controllability matrix
``M_A = [B, AB, ..., A^{n-1} B]``: the pair ``(A, B)`` is controllable when ``M_A`` has rank ``n``.
That is the right definition but a poor numerical test -- the columns ``A^k B`` grow or shrink like
the powers of the eigenvalues, so ``numpy.linalg.matrix_rank(M_A)`` already calls a diagonal system
with the well-separated eigenvalues ``-1, ..., -12`` uncontrollable. The functions here therefore
*build* ``M_A`` (:func:`ctrb`) for teaching and for Ackermann's formula, but *decide*
controllability with the Popov-Belevitch-Hautus test (:func:`uncontrollable_modes`).
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import scipy.linalg

from . import _validate
from ._calls import explains_bad_calls
from .errors import ControlInputError, IllConditionedWarning, NotControllableError, warn

__all__ = [
    "ctrb",
    "obsv",
    "uncontrollable_modes",
    "is_controllable",
    "output_ctrb",
    "is_output_controllable",
    "similarity_transform",
    "controllable_canonical_form",
]

_EPS = np.finfo(float).eps

#: cond(M) above which a solve with M warns IllConditionedWarning. The relative error of a
#: backward-stable solve is bounded by about cond(M) * eps, so at 1e10 a result may already have
#: lost 10 of its 16 significant digits (relative error ~2e-6) -- still good enough to plot, but
#: the point where a student should switch to a better-conditioned method.
COND_WARN = 1e10
_REFINE_STEPS = 2


# --------------------------------------------------------------------------- private helpers
def _real_pair(A, B) -> tuple[np.ndarray, np.ndarray]:
    """Validate a real (A, B) pair: A square, B with n rows (a 1-D B is a column)."""
    return _validate.state_pair(A, B)   # real: as_matrix refuses complex entries


def _output_matrices(C, D, n: int, m: int, *,
                     real: bool = True) -> tuple[np.ndarray, np.ndarray]:
    C = _validate.as_matrix(C, "C", real=real)
    if C.shape[1] != n:
        row = [1] + [0] * (n - 1)
        hint = (f"Its transpose has {n} columns: did you mean C = "
                f"[[{', '.join(f'{v:g}' for v in C[:, 0])}]] (one row)?"
                if C.shape == (n, 1) else f"A single output is a row, e.g. C = [{row}].")
        raise ControlInputError(
            f"C must have one column per state: expected {n} columns (A is {n} x {n}), "
            f"got shape {C.shape}. {hint}"
        )
    p = C.shape[0]
    if D is None:
        D = np.zeros((p, m))
    else:
        D = _validate.as_matrix(D, "D", real=real)
        if D.shape != (p, m):
            raise ControlInputError(
                f"D must have shape (outputs, inputs) = ({p}, {m}) to match C and B; "
                f"got {D.shape}. Leave D out (None) for no direct feedthrough."
            )
    return C, D


def _default_tol(A: np.ndarray, B: np.ndarray) -> float:
    n, m = B.shape
    return (n + m) * _EPS * np.linalg.norm(np.hstack([A, B]), 2)   # (n + m): max of its shape


def _clusters(eigs: np.ndarray, ctol: float) -> list[np.ndarray]:
    """Group eigenvalues closer than ``ctol`` (single linkage); return the groups."""
    left = list(range(eigs.size))
    groups = []
    while left:
        group = [left.pop(0)]
        grew = True
        while grew:
            grew = False
            for j in list(left):
                if np.min(np.abs(eigs[group] - eigs[j])) <= ctol:
                    group.append(j)
                    left.remove(j)
                    grew = True
        groups.append(eigs[group])
    return groups


def _pbh_sigma(A: np.ndarray, B: np.ndarray, lam: complex, refine: int = 4):
    """Smallest singular value of [A - lam I, B], locally minimised over lam.

    Alternating minimisation of ``|| u^H [A - z I, B] ||``: for fixed ``z`` the best unit ``u``
    is the last left singular vector, for fixed ``u`` the best ``z`` is ``u^H A u``. Each step
    can only lower the value, so the result is an upper bound on the distance to
    uncontrollability that removes the error of the computed eigenvalue.
    """
    eye = np.eye(A.shape[0])
    best = None
    z = complex(lam)
    for _ in range(refine + 1):
        U, s, _ = np.linalg.svd(np.hstack([A - z * eye, B]))
        if best is not None and s[-1] >= best[1]:
            break
        best = (z, s[-1], U, s)
        u = U[:, -1]
        z = complex(u.conj() @ A @ u)
    return best


def _pbh(A: np.ndarray, B: np.ndarray, tol: float):
    """PBH test with deflation; return (uncontrollable eigenvalues, basis of reachable subspace).

    Each uncontrollable eigenvalue found is deflated with a unitary change of coordinates, so
    repeated eigenvalues are counted with their multiplicity in the uncontrollable part, and the
    columns that remain span the controllable (reachable) subspace.
    """
    n = A.shape[0]
    Ak = A.astype(complex)
    Bk = B.astype(complex)
    basis = np.eye(n, dtype=complex)
    ctol = _EPS ** 0.25 * max(1.0, np.linalg.norm(A, 2))
    modes: list[complex] = []
    while Ak.shape[0] > 0:
        eigs = np.linalg.eigvals(Ak)
        candidates = list(eigs) + [g.mean() for g in _clusters(eigs, ctol) if g.size > 1]
        best = min((_pbh_sigma(Ak, Bk, lam) for lam in candidates), key=lambda r: r[1])
        lam, sigma, U, s = best
        if sigma > tol:
            break
        cluster_size = max(1, int(np.sum(np.abs(eigs - lam) <= ctol)))
        d = min(int(np.sum(s <= tol)), cluster_size)
        W = U[:, -d:]
        Q, _ = np.linalg.qr(W, mode="complete")
        Q1 = Q[:, d:]
        Ak = Q1.conj().T @ Ak @ Q1
        Bk = Q1.conj().T @ Bk
        basis = basis @ Q1
        modes.extend([lam] * d)
    out = np.array(modes, dtype=complex)
    if not (np.iscomplexobj(A) or np.iscomplexobj(B)):
        small = np.abs(out.imag) <= np.sqrt(_EPS) * np.maximum(1.0, np.abs(out))
        out[small] = out[small].real
        # a complex pair's members are found one at a time, with real parts that differ in the
        # last digits; make them exact conjugates, so that the sort puts -imag first
        lower = list(np.flatnonzero(out.imag < 0))
        for i in np.flatnonzero(out.imag > 0):
            if lower:
                j = min(lower, key=lambda j: abs(out[j] - np.conj(out[i])))
                lower.remove(j)
                out[i] = (out[i] + np.conj(out[j])) / 2
                out[j] = np.conj(out[i])
    out = out[np.lexsort((out.imag, out.real))]
    if out.size == 0 or np.all(out.imag == 0):
        out = out.real.copy()
    return out, basis


def _power_of_two(x: float) -> float:
    """A power of two within a factor 2 of ``x`` > 0 (at most ``x``; 1 for 0): dividing by it
    is exact, and brings entries of size ``x`` to [1, 2) without overflow near 1e308."""
    return float(np.ldexp(1.0, int(np.frexp(x)[1]) - 1)) if x > 0 else 1.0


#: _modes_and_basis divides A and B by a power of two when their largest entry lies outside
#: [1 / _UNIT_RANGE, _UNIT_RANGE]; inside it the test runs on them as given.
_UNIT_RANGE = 2.0 ** 100


def _pbh_rescaled(A: np.ndarray, B: np.ndarray):
    """The modes :func:`_pbh` with the default tolerance finds unreachable in units where the
    entries of A and B are of similar size.

    Controllability does not depend on the units: ``x = D x_s`` (D diagonal) and ``u = G u_s``
    give the pair ``(D^-1 A D, D^-1 B G)``, controllable exactly when ``(A, B)`` is. The
    default tolerance does, being relative to ``||[A, B]||``: the double integrator written as
    ``A = [[0, 1e200], [0, 0]]``, ``B = [0, 1]`` (x1 in other units) looked uncontrollable, its
    input 1e-200 of ``||[A, B]||``. Here D balances ``[[A, B], [0, 0]]`` (LAPACK's gebal:
    powers of two, so exact), and each column of ``D^-1 B`` is scaled by a power of two to the
    size of ``D^-1 A``. (Eigenvalues are the same in both units.)
    """
    n, m = B.shape
    M = np.zeros((n + m, n + m), dtype=np.result_type(A, B))
    M[:n, :n], M[:n, n:] = A, B
    balanced = scipy.linalg.matrix_balance(M, permute=False)[0]
    A_s, B_s = balanced[:n, :n], balanced[:n, n:].copy()
    size = _power_of_two(float(np.max(np.abs(A_s))))
    for j in range(m):
        top = float(np.max(np.abs(B_s[:, j])))
        if top > 0:
            B_s[:, j] *= size / _power_of_two(top)
    return _pbh(A_s, B_s, _default_tol(A_s, B_s))[0]


def _modes_text(modes: np.ndarray) -> str:
    """Eigenvalues as a short list, 6 significant digits (np.round overflows near 1e308)."""
    return "[" + ", ".join(f"{z.real:.6g}" if z.imag == 0 else f"{z.real:.6g}{z.imag:+.6g}j"
                           for z in np.asarray(modes, dtype=complex)) + "]"


def _modes_and_basis(A: np.ndarray, B: np.ndarray, who: str):
    """The PBH test with the default tolerance: ``(modes, basis)``, as :func:`_pbh`.

    A and B far from 1 in size (beyond 2^100 or below 2^-100) are first divided by a power of
    two, which changes nothing but their size: entries near 1e308 overflowed the test's norms
    (``acker([[1.5e308]], [1], ...)`` found the mode "inf" unreachable). Where the test finds
    modes the input does not reach, it is repeated in units where A and B are of similar size
    (:func:`_pbh_rescaled`; nothing extra for a controllable pair). If the input reaches more
    modes there, the verdict rests on entries at the rounding level of the largest ones:
    either a model in badly chosen units (the double integrator as ``[[0, 1e200], [0, 0]]``)
    or a coupling that is rounding noise (``0.1 + 0.2 - 0.3``), which no test can tell apart.
    The verdict stays the default tolerance's (a gain through such a coupling would be
    enormous: ``acker`` refuses rather than return one of 1e17), with an
    IllConditionedWarning naming the modes the rescaled test reaches and what to do.
    """
    c = _power_of_two(max(float(np.max(np.abs(A))), float(np.max(np.abs(B)))))
    if 1.0 / _UNIT_RANGE <= c <= _UNIT_RANGE:
        c = 1.0
    else:
        A, B = A / c, B / c
    modes, basis = _pbh(A, B, _default_tol(A, B))
    if not modes.size:
        return modes, basis
    with np.errstate(all="ignore"):
        rescaled = _pbh_rescaled(A, B)
    if rescaled.size >= modes.size:
        return modes * c, basis
    reached = modes.size - rescaled.size
    which = ("it" if modes.size == 1 else "them all" if reached == modes.size else
             f"{reached} of them")
    still = ("" if not rescaled.size else
             f"; it still does not reach {_modes_text(rescaled * c)}")
    big = float(np.max(np.abs(A))) if np.any(A) else float(np.max(np.abs(B)))
    norm = c * big * float(np.linalg.norm(np.hstack([A, B]) / big, 2))
    warn(f"{who}: the PBH test finds that the input does not reach {modes.size} of the "
         f"{A.shape[0]} modes of A ({_modes_text(modes * c)}), with a tolerance relative to "
         f"||[A, B]|| = {norm:.2g}. Rescaled (x = D x', u = G u' with diagonal D and G, which "
         "changes no mode's controllability) so that the entries of A and B are of similar "
         f"size, the input reaches {which}{still}. "
         "So the verdict rests on entries at the rounding level of the largest ones: a model "
         "in badly chosen units, or a coupling that is rounding noise (0.1 + 0.2 - 0.3 is "
         "5.6e-17). The modes are reported as not reached; if the small entries are real, "
         "rescale the model (other units for the states and inputs) so that the entries of "
         "A and B are of similar size, or pass tol= to decide.", IllConditionedWarning)
    return modes * c, basis


def _require_controllable(A: np.ndarray, B: np.ndarray, who: str,
                          so: str = "so no gain K can place every pole") -> None:
    modes, _ = _modes_and_basis(A, B, who)
    if modes.size:
        raise NotControllableError(
            f"{who}: the pair (A, B) is not controllable -- the mode(s) {_modes_text(modes)} of "
            "A cannot be "
            f"moved by any input (PBH test), {so}. Check B (is each mode driven by some input?) "
            "or the model; ctrlnb.uncontrollable_modes(A, B) lists them.",
            modes=modes,
        )


def _warn_cond(cond: float, what: str, advice: str) -> None:
    if cond > COND_WARN:
        digits = min(16, int(np.log10(cond))) if np.isfinite(cond) else 16
        warn(
            f"{what} is badly conditioned (cond = {cond:.1e} > {COND_WARN:.0e}); the result may "
            f"have lost about {digits} of its 16 significant digits. {advice}",
            IllConditionedWarning,
        )


def _last_row_of_inverse(M: np.ndarray, advice: str) -> np.ndarray:
    """Return w with w^T = [0 ... 0 1] M^-1, by solving M^T w = e_n (no explicit inverse).

    One LU factorisation of M, then ``_REFINE_STEPS`` steps of iterative refinement
    (``w += solve(M^T, e_n - M^T w)``) reusing it: cheap (O(n^2) each). It lowers the residual;
    the error of the gain stays of the order of cond(M) eps, lower or higher than a plain
    solve's by rounding, depending on the BLAS kernel (``make bench`` compares ``acker`` with
    python-control's on ill-conditioned M_A).
    """
    n = M.shape[0]
    cond = np.linalg.cond(M)
    _warn_cond(cond, "The controllability matrix M_A", advice)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        lu, piv = scipy.linalg.lu_factor(M, check_finite=False)
    if not np.all(np.abs(np.diag(lu)) > 0):
        raise ControlInputError(
            "The controllability matrix M_A is exactly singular in floating point, so the "
            f"formula cannot be evaluated. {advice}"
        )
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    w = scipy.linalg.lu_solve((lu, piv), e_n, trans=1, check_finite=False)
    for _ in range(_REFINE_STEPS):
        w = w + scipy.linalg.lu_solve((lu, piv), e_n - M.T @ w, trans=1, check_finite=False)
    return w


# --------------------------------------------------------------------------- public functions
@explains_bad_calls
def ctrb(A, B):
    """Controllability matrix ``M_A = [B, AB, A^2 B, ..., A^{n-1} B]``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is read as a column (a single input).

    Returns
    -------
    numpy.ndarray, shape (n, n * m)
        The controllability matrix.

    Raises
    ------
    ControlInputError
        If ``A`` is not square, ``B`` does not have ``n`` rows, or an entry is not a finite
        real number.

    Notes
    -----
    Computed by :func:`control.ctrb` after validation. Its rank is ``n`` exactly when ``(A, B)``
    is controllable, but use :func:`is_controllable` to *decide* that numerically.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import ctrb
    >>> print(ctrb([[0, 1], [0, 0]], [0, 1]))
    [[0. 1.]
     [1. 0.]]
    """
    A, B = _real_pair(A, B)
    return np.asarray(control.ctrb(A, B), dtype=float)


@explains_bad_calls
def obsv(A, C):
    """Observability matrix ``[C; CA; CA^2; ...; CA^{n-1}]``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    C : array_like, shape (p, n) or (n,)
        Output matrix; a 1-D ``C`` is read as a row (a single output).

    Returns
    -------
    numpy.ndarray, shape (n * p, n)
        The observability matrix.

    Raises
    ------
    ControlInputError
        If the shapes do not match or an entry is not a finite real number.

    Examples
    --------
    >>> from ctrlnb import obsv
    >>> print(obsv([[0, 1], [0, 0]], [1, 0]))
    [[1. 0.]
     [0. 1.]]
    """
    A = _validate.as_matrix(A, "A", square=True)
    C, _ = _output_matrices(C, None, A.shape[0], 1)
    return np.asarray(control.obsv(A, C), dtype=float)


@explains_bad_calls
def uncontrollable_modes(A, B, tol=None):
    """Eigenvalues of ``A`` that no input can move (the uncontrollable modes), by the PBH test.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix (real or complex).
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    tol : float, optional
        A mode ``lambda`` is uncontrollable when the smallest singular value of
        ``[A - lambda I, B]`` is at most ``tol``. Default
        ``(n + m) * eps * ||[A, B]||_2`` (the scaling ``numpy.linalg.matrix_rank`` uses, the
        larger side of the n x (n + m) PBH matrix, applied to it instead of to ``M_A``).

    Returns
    -------
    numpy.ndarray
        The uncontrollable eigenvalues with their multiplicity, sorted by real then imaginary
        part; empty when ``(A, B)`` is controllable. Real when they all are; for a real pair
        ``(A, B)`` complex ones come as exact conjugates, the negative imaginary part first.

    Raises
    ------
    ControlInputError
        If the shapes do not match, an entry is not finite, or ``tol`` is negative.

    Warns
    -----
    IllConditionedWarning
        With the default ``tol``, when the test finds modes the input does not reach but
        finds fewer once A and B are rescaled to entries of similar size (see Notes); the
        modes of the test in the units given are returned.

    Notes
    -----
    Popov-Belevitch-Hautus: ``(A, B)`` is controllable if and only if
    ``rank [A - lambda I, B] = n`` for every eigenvalue ``lambda`` of ``A``. Each distinct
    eigenvalue (and the mean of each cluster of nearly equal ones, as a repeated eigenvalue is
    computed as a small cluster) is tested; ``lambda`` is then refined by alternating
    minimisation of ``||u^H [A - z I, B]||``, which removes the rounding error of the computed
    eigenvalue. The rank deficiency at ``lambda`` counts independent uncontrollable
    eigenvectors, so a repeated eigenvalue whose geometric multiplicity exceeds the number of
    inputs ``m`` is always uncontrollable (``diag(-1, -1)`` with ``B = [1, 1]``), while a Jordan
    block driven at its end is not. Every uncontrollable eigenvalue found is deflated with a
    unitary change of coordinates and the test repeated, so the multiplicity is that of the
    uncontrollable part.

    The default tolerance is relative to ``||[A, B]||``, and so depends on the units of the
    states and inputs, which controllability does not: the double integrator written as
    ``A = [[0, 1e200], [0, 0]]``, ``B = [0, 1]`` (x1 in other units) is controllable, but its
    input is 1e-200 of ``||[A, B]||``. So modes found unreachable are tested again with the
    states rescaled (``x = D x'``, D balancing ``[[A, B], [0, 0]]``, LAPACK's ``gebal``) and
    each input scaled to the size of ``A`` (powers of two, exact). If the input reaches a mode
    there, a warning says so, but the mode is still reported: no test can tell badly chosen
    units from a coupling that is rounding noise (``A = [[0, 0], [0.1 + 0.2 - 0.3, 0]]``,
    ``B = [1, 0]``, whose 5.6e-17 the rescaled test would take for a real coupling), and a gain
    through such a coupling would be enormous. Rescale the model, or pass ``tol``.

    Examples
    --------
    >>> from ctrlnb import uncontrollable_modes
    >>> print(uncontrollable_modes([[-1, 0], [0, -1]], [1, 1]))
    [-1.]
    >>> print(uncontrollable_modes([[-1, 1], [0, -1]], [0, 1]))
    []
    """
    return _uncontrollable(A, B, tol, "uncontrollable_modes")


def _uncontrollable(A, B, tol, who: str) -> np.ndarray:
    """:func:`uncontrollable_modes`, warning as ``who``."""
    A, B = _validate.state_pair(A, B, real=False)
    if tol is None:
        return _modes_and_basis(A, B, who)[0]
    tol = _validate.positive_scalar(tol, "tol", allow_zero=True)
    modes, _ = _pbh(A, B, tol)
    return modes


@explains_bad_calls
def is_controllable(A, B, tol=None):
    """Whether ``(A, B)`` is controllable, by the PBH test (see :func:`uncontrollable_modes`).

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    tol : float, optional
        Tolerance on the smallest singular value of ``[A - lambda I, B]``; default
        ``(n + m) * eps * ||[A, B]||_2``.

    Returns
    -------
    bool
        True when no eigenvalue of ``A`` is uncontrollable.

    Warns
    -----
    IllConditionedWarning
        When the "not controllable" verdict rests on the scale of A and B (the pair rescaled
        to entries of similar size is controllable), as :func:`uncontrollable_modes` explains;
        the verdict is still False.

    Notes
    -----
    Unlike ``numpy.linalg.matrix_rank(ctrb(A, B)) == n`` this stays correct for
    well-separated systems of order 12 and more, whose ``M_A`` is numerically singular.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import ctrb, is_controllable
    >>> A, B = np.diag(-np.arange(1.0, 13.0)), np.ones(12)
    >>> is_controllable(A, B)
    True
    >>> bool(np.linalg.matrix_rank(ctrb(A, B)) == 12)  # the naive test is wrong here
    False
    """
    return _uncontrollable(A, B, tol, "is_controllable").size == 0


@explains_bad_calls
def output_ctrb(A, B, C, D=None):
    """Output controllability matrix ``[CB, CAB, CA^2 B, ..., CA^{n-1} B, D]``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    C : array_like, shape (p, n) or (n,)
        Output matrix; a 1-D ``C`` is a row.
    D : array_like, shape (p, m), optional
        Feedthrough matrix; default zero.

    Returns
    -------
    numpy.ndarray, shape (p, n * m + m)

    Examples
    --------
    >>> from ctrlnb import output_ctrb
    >>> print(output_ctrb([[0, 1], [0, 0]], [0, 1], [1, 0]))
    [[0. 1. 0.]]
    """
    A, B = _real_pair(A, B)
    C, D = _output_matrices(C, D, *B.shape)
    return np.hstack([C @ ctrb(A, B), D])


@explains_bad_calls
def is_output_controllable(A, B, C, D=None):
    """Whether every output value can be reached: rank of :func:`output_ctrb` equals ``p``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    C : array_like, shape (p, n) or (n,)
        Output matrix; a 1-D ``C`` is a row.
    D : array_like, shape (p, m), optional
        Feedthrough matrix; default zero.

    Returns
    -------
    bool

    Notes
    -----
    The rank must equal the number of **outputs** ``p`` (the lecture notes say ``n``: an
    erratum -- ``output_ctrb`` has only ``p`` rows, so rank ``n`` is impossible when
    ``p < n``). The rank is judged on ``[C Q_c, D]``, where the orthonormal columns of ``Q_c``
    span the controllable subspace found by the PBH test with deflation; in exact arithmetic
    its range equals that of ``output_ctrb``, without the powers of ``A``. A singular value
    of ``[C Q_c, D]`` counts as zero below ``sqrt(eps) ||[C, D]||_2``: relative to the size of
    ``C`` and ``D``, not to that of ``[C Q_c, D]`` itself, which is pure rounding (1e-16)
    when ``C`` sees only unreachable states in coordinates that mix them (a rotated
    ``diag(-1, -2)``), and would then count as full rank.

    Examples
    --------
    >>> from ctrlnb import is_output_controllable
    >>> is_output_controllable([[0, 1], [0, 0]], [0, 1], [1, 0])  # p = 1 < n = 2
    True
    """
    A, B = _real_pair(A, B)
    C, D = _output_matrices(C, D, *B.shape)
    _, basis = _modes_and_basis(A, B, "is_output_controllable")
    reach = np.hstack([C @ basis, D])
    # the rounding of C Q_c is relative to C (and Q_c's accuracy), so the rank is judged on the
    # scale of [C, D]; judged on reach's own scale, noise alone is full rank
    scale = float(np.linalg.norm(np.hstack([C, D]), 2))
    if scale == 0.0:
        return False
    return bool(np.linalg.matrix_rank(reach, tol=np.sqrt(_EPS) * scale) == C.shape[0])


@explains_bad_calls
def similarity_transform(A, B, P, C=None, D=None):
    """Change of state coordinates ``x_hat = P x``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m) or (n,)
        Input matrix; a 1-D ``B`` is a column.
    P : array_like, shape (n, n)
        Invertible transformation, ``x_hat = P x`` (real or complex).
    C : array_like, shape (p, n), optional
        Output matrix.
    D : array_like, shape (p, m), optional
        Feedthrough matrix (unchanged by the transformation).

    Returns
    -------
    A_hat, B_hat, C_hat, D_hat : numpy.ndarray or None
        ``P A P^-1``, ``P B``, ``C P^-1`` and ``D``; ``C_hat`` and ``D_hat`` are None when ``C``
        is not given (``D_hat`` is zero when ``C`` is given without ``D``).

    Raises
    ------
    ControlInputError
        If ``P`` has the wrong shape or is (numerically) singular.

    Warns
    -----
    IllConditionedWarning
        If ``cond(P) > 1e10``.

    Notes
    -----
    From ``x_hat' = P x' = P A P^-1 x_hat + P B u``. The products with ``P^-1`` are computed
    with ``numpy.linalg.solve`` (``X P = Y`` is ``P^T X^T = Y^T``), never an explicit inverse.
    The notes write the inverse convention ``P^-1 A P``; pass ``P^-1`` to get it.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import similarity_transform
    >>> Ah, Bh, _, _ = similarity_transform([[0, 1], [-2, -3]], [0, 1], [[2, 0], [0, 1]])
    >>> print(Ah)
    [[ 0.  2.]
     [-1. -3.]]
    >>> print(Bh.ravel())
    [0. 1.]
    """
    A, B = _validate.state_pair(A, B, real=False)
    n = A.shape[0]
    P = _validate.as_matrix(P, "P", real=False)
    if P.shape != (n, n):
        raise ControlInputError(
            f"P must be square with the size of A: expected ({n}, {n}), got {P.shape}."
        )
    s = np.linalg.svd(P, compute_uv=False)
    if s[-1] <= n * _EPS * s[0]:
        raise ControlInputError(
            "P is singular (numerically: its smallest singular value is "
            f"{s[-1]:.1e}); a similarity transform needs an invertible P. Check that its rows "
            "are independent, e.g. np.linalg.matrix_rank(P) == n."
        )
    _warn_cond(s[0] / s[-1], "The transformation P",
               "Transformed matrices may be inaccurate; prefer a better-conditioned P.")
    A_hat = np.linalg.solve(P.T, (P @ A).T).T
    B_hat = P @ B
    if C is None and D is not None:
        raise ControlInputError(
            "similarity_transform: D was given without C. D maps the input to the output y = "
            "C x + D u, so it needs the C of that output; give C as well (D itself is "
            "unchanged by the transform).")
    if C is None:
        return A_hat, B_hat, None, None
    C, D = _output_matrices(C, D, n, B.shape[1], real=False)
    C_hat = np.linalg.solve(P.T, C.T).T
    return A_hat, B_hat, C_hat, D


@explains_bad_calls
def controllable_canonical_form(A, B):
    """Controllable canonical (companion) form of a single-input system.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, 1) or (n,)
        Input matrix of a single input.

    Returns
    -------
    Ac : numpy.ndarray, shape (n, n)
        Companion matrix: ones on the superdiagonal, last row ``[-a0, -a1, ..., -a_{n-1}]``
        where ``det(sI - A) = s^n + a_{n-1} s^{n-1} + ... + a0``.
    Bc : numpy.ndarray, shape (n, 1)
        ``e_n = [0, ..., 0, 1]^T``.
    T : numpy.ndarray, shape (n, n)
        The transformation, ``x_hat = T x``: ``Ac = T A T^-1``, ``Bc = T B``.

    Raises
    ------
    ControlInputError
        If ``B`` has more than one column or the shapes do not match.
    NotControllableError
        If ``(A, B)`` is not controllable (``.modes`` lists the unreachable eigenvalues).

    Warns
    -----
    IllConditionedWarning
        If ``cond(M_A) > 1e10``.

    Notes
    -----
    With ``q = [0 ... 0 1] M_A^-1`` (computed by solving ``M_A^T q^T = e_n``), the rows of ``T``
    are ``q, qA, ..., qA^{n-1}``: ``q A^k B = 0`` for ``k < n - 1`` and ``q A^{n-1} B = 1``, so
    each new state is the derivative of the previous one and Cayley-Hamilton gives the last row.
    The coefficients ``a_k`` come from :func:`numpy.poly` of ``A``.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import controllable_canonical_form
    >>> Ac, Bc, T = controllable_canonical_form([[-2, 0], [0, -3]], [1, 1])
    >>> print(np.round(Ac, 4))
    [[ 0.  1.]
     [-6. -5.]]
    >>> print(np.round(T, 4))
    [[ 1. -1.]
     [-2.  3.]]
    >>> print(controllable_canonical_form([[0, 1], [0, -10]], [0, 20])[0])  # a0 = 0: no -0.
    [[  0.   1.]
     [  0. -10.]]
    """
    A, B = _real_pair(A, B)
    n, m = B.shape
    if m != 1:
        raise ControlInputError(
            f"controllable_canonical_form needs a single input (B with one column); B has "
            f"{m} columns. Transform one input column at a time, e.g. B[:, [0]]."
        )
    _require_controllable(A, B, "controllable_canonical_form",
                          "so there is no controllable canonical form (it needs M_A invertible)")
    q = _last_row_of_inverse(ctrb(A, B), "T = [q; qA; ...] inherits that error.")
    T = np.empty((n, n))
    T[0] = q
    for k in range(1, n):
        T[k] = T[k - 1] @ A
    a = np.real(np.poly(A))
    Ac = np.eye(n, k=1)
    Ac[-1] = -a[:0:-1] + 0.0                 # + 0.0: no "-0." in a printout
    Bc = np.zeros((n, 1))
    Bc[-1, 0] = 1.0
    return Ac, Bc, T + 0.0
