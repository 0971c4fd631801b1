"""The notes' formulas on sympy matrices and symbols (``import ctrlnb.symbolic``).

Use it to derive a gain by hand, e.g. for the general plant x'' + a1 x' + a0 x = u with symbolic
poles p1, p2, Ackermann's formula gives K = [p1 p2 - a0, -(p1 + p2) - a1].

Expressions are kept small without ``simplify``: linear systems are solved by LU
decomposition, then each entry is put over a common denominator (``cancel``), its numerator
expanded and its denominator factored. Substituting numbers gives the same result as the
numeric functions of :mod:`ctrlnb.tracking` and :mod:`ctrlnb.placement` (the tests check it).

Examples
--------
>>> import sympy as sp
>>> from ctrlnb.symbolic import acker, companion_plant
>>> a0, a1, p1, p2 = sp.symbols("a0 a1 p1 p2")
>>> A, B = companion_plant(a0, a1)
>>> acker(A, B, [p1, p2])
Matrix([[-a0 + p1*p2, -a1 - p1 - p2]])
"""

from __future__ import annotations

import numbers

import numpy as np
import sympy as sp

from ._calls import explains_bad_calls
from ._validate import holds_text
from .errors import ControlInputError, NotControllableError

__all__ = ["characteristic_polynomial", "companion_plant", "ctrb", "acker", "steady_state_error"]


_NOT_FINITE = (sp.nan, sp.zoo, sp.oo, -sp.oo)


_TEXT_HINT = ("sympy would read text as an expression (where E is Euler's number and I the "
              "imaginary unit): make the symbols first, e.g. a0, a1 = sp.symbols('a0 a1')")


def _scalar(value, name: str):
    """``value`` as a sympy number or expression (not NaN or infinite), or ControlInputError."""
    if isinstance(value, str | bytes):
        raise ControlInputError(f"{name} must be a number or a sympy expression, not the text "
                                f"{value!r:.40}: {_TEXT_HINT}.")
    if isinstance(value, list | tuple | np.ndarray | sp.MatrixBase | sp.MatrixExpr) and (
            not isinstance(value, np.ndarray) or value.ndim > 0):
        raise ControlInputError(f"{name} must be one number or sympy expression; got "
                                f"{type(value).__name__} {value!r:.60}.")
    if isinstance(value, np.ndarray):
        value = value.item()                     # np.array(2.0) is the number it holds
    try:
        expr = sp.sympify(value)
    except (TypeError, ValueError, SyntaxError, sp.SympifyError):
        expr = None
    if expr is None or not isinstance(expr, sp.Expr):
        raise ControlInputError(f"{name} must be a number or a sympy expression (e.g. "
                                f"sp.Symbol('a0')); got {value!r:.60}.")
    if expr.has(*_NOT_FINITE):
        raise ControlInputError(f"{name} must be finite; got {value!r}.")
    return expr


def as_symbol(s, needs: str) -> sp.Symbol:
    """``s`` as a sympy Symbol (a name such as ``"s"`` becomes one), or ControlInputError
    saying ``needs`` "a sympy Symbol"."""
    s = sp.Symbol(s) if isinstance(s, str) and s.isidentifier() else s
    if not isinstance(s, sp.Symbol):
        raise ControlInputError(f"{needs} a sympy Symbol (or its name, e.g. 's'); got {s!r}.")
    return s


_NOT_ENTRIES = (bool, np.bool_, bytes, sp.logic.boolalg.BooleanAtom)


def _not_entry(value) -> bool:
    """Whether nested lists hold None, True/False or bytes, which sympy would take as an
    object, a Boolean or character codes rather than refuse."""
    if isinstance(value, list | tuple):
        return any(_not_entry(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "bS" or (value.dtype.kind == "O" and any(
            _not_entry(v) for v in value.flat))
    # sympy's true and false, not Boolean: a Symbol is a Boolean too
    return value is None or isinstance(value, _NOT_ENTRIES)


def _matrix(data, name: str, *, square: bool = False, real: bool = True) -> sp.Matrix:
    """``data`` as a sympy Matrix of finite numbers and expressions, or ControlInputError;
    ``real``: refuse the imaginary unit, as the numeric functions refuse complex entries."""
    if data is None or isinstance(data, str | bytes | dict | set) or _not_entry(data):
        raise ControlInputError(f"{name} must be a sympy Matrix or a nested list of "
                                f"numbers/symbols (no None or True/False); got {data!r:.60}.")
    if holds_text(data):
        raise ControlInputError(f"{name} holds text ({data!r:.60}); give numbers or sympy "
                                f"symbols: {_TEXT_HINT}.")
    try:
        if isinstance(data, np.ndarray | np.generic) and np.ndim(data) == 0:
            data = data.item()
        M = sp.Matrix([[data]]) if isinstance(data, int | float | sp.Expr) else sp.Matrix(data)
    except (TypeError, ValueError, NotImplementedError, sp.SympifyError) as exc:  # 3-D: NotImpl.
        raise ControlInputError(
            f"{name} must be a sympy Matrix or a nested list of numbers/symbols; got "
            f"{type(data).__name__} ({' '.join(str(exc).split())})."
        ) from None
    if any(isinstance(e, float) and e != e for e in M) or M.has(*_NOT_FINITE):
        raise ControlInputError(f"{name} contains NaN or infinite entries; every entry must be "
                                "a finite number or a symbol.")
    if M.rows == 0 or M.cols == 0:
        raise ControlInputError(f"{name} is empty; it needs at least one row and one column.")
    if real and M.has(sp.I):
        raise ControlInputError(
            f"{name} must be real; got complex entries ({list(M)!r:.60}). State-space models, "
            "gains, set points and disturbances here are real: complex values belong in the "
            "poles.")
    if square and M.rows != M.cols:
        raise ControlInputError(f"{name} must be square (n x n); got shape {M.shape}.")
    return M


def _pair(A, B) -> tuple[sp.Matrix, sp.Matrix]:
    A = _matrix(A, "A", square=True)
    B = _matrix(B, "B")
    if A.shape == (1, 1) and B.rows > 1 and isinstance(A[0, 0], sp.Symbol):
        raise ControlInputError(
            f"A is one symbol ({A[0, 0]}), a 1 x 1 matrix, but B has {B.rows} rows. Give A's "
            "entries, e.g. A = sp.Matrix([[0, 1], [-a0, -a1]]) (or companion_plant(a0, a1) for "
            "the notes' plant).")
    if B.rows != A.rows:
        raise ControlInputError(
            f"B has the wrong number of rows: expected {A.rows} (to match A), got {B.rows}."
        )
    return A, B


def _tidy(expr):
    """Common denominator, expanded numerator, factored denominator (no simplify)."""
    expr = sp.cancel(sp.together(expr))
    num, den = sp.fraction(expr)
    num = sp.expand(num)
    return num if den == 1 else num / sp.factor(den)


@explains_bad_calls
def characteristic_polynomial(A, s="s"):
    """det(s I - A) as an expanded sympy expression in ``s``.

    Parameters
    ----------
    A : sympy.Matrix or nested list, shape (n, n)
    s : sympy.Symbol or str, optional
        The variable (default ``s``).

    Returns
    -------
    sympy.Expr
        The monic characteristic polynomial, expanded.

    Examples
    --------
    >>> import sympy as sp
    >>> from ctrlnb.symbolic import characteristic_polynomial
    >>> s = sp.Symbol("s")
    >>> characteristic_polynomial([[0, 1], [-3, -2]], s)
    s**2 + 2*s + 3
    """
    A = _matrix(A, "A", square=True)
    s = as_symbol(s, "s must be")
    if s.name in {x.name for x in A.free_symbols}:      # s itself, or a namesake (real=True)
        raise ControlInputError(f"s = {s} already appears in A; choose another symbol for the "
                                "variable of the polynomial, e.g. sp.Symbol('lam').")
    # charpoly rebuilds its variable by name, without the caller's assumptions (real=True):
    # the polynomial is put in the caller's own symbol
    return sp.expand(A.charpoly(sp.Dummy("x")).as_expr(s))


@explains_bad_calls
def companion_plant(a0, a1, *higher) -> tuple[sp.Matrix, sp.Matrix]:
    """The plant x^(n) + ... + a1 x' + a0 x = u in state-space form, state [x, x', ..., x^(n-1)].

    Two coefficients give the notes' second-order plant x'' + a1 x' + a0 x = u; each further
    one raises the order by one (a third-order chain: ``companion_plant(6, 11, 6)``).

    Parameters
    ----------
    a0, a1 : number or sympy expression
        The coefficients of x and x' (the notes' spring-mass-damper: a0 = 3, the stiffness,
        and a1 = 2, the damping).
    *higher : number or sympy expression
        a2, a3, ...: the coefficients of x'', x''', ... for a plant of order 2 + len(higher).

    Returns
    -------
    A : sympy.Matrix, shape (n, n)
        The companion matrix: ones above the diagonal, last row ``[-a0, -a1, ..., -a_(n-1)]``
        (for n = 2, ``[[0, 1], [-a0, -a1]]``).
    B : sympy.Matrix, shape (n, 1)
        ``[0, ..., 0, 1]^T``.

    Raises
    ------
    ControlInputError
        If a coefficient is not a finite number or sympy expression.

    Examples
    --------
    >>> from ctrlnb.symbolic import companion_plant
    >>> A, B = companion_plant(3, 2)
    >>> A, B.T
    (Matrix([
    [ 0,  1],
    [-3, -2]]), Matrix([[0, 1]]))
    >>> A, B = companion_plant(6, 11, 6)                   # (s + 1)(s + 2)(s + 3)
    >>> A.row(2), B.T, A.charpoly().as_expr().factor()
    (Matrix([[-6, -11, -6]]), Matrix([[0, 0, 1]]), (lambda + 1)*(lambda + 2)*(lambda + 3))
    """
    coefficients = [_scalar(a, f"a{k} (the coefficient of x{chr(39) * k})")
                    for k, a in enumerate((a0, a1, *higher))]
    n = len(coefficients)
    A = sp.zeros(n, n)
    for i in range(n - 1):
        A[i, i + 1] = 1
    A[n - 1, :] = sp.Matrix([[-a for a in coefficients]])
    B = sp.zeros(n, 1)
    B[n - 1] = 1
    return A, B


@explains_bad_calls
def ctrb(A, B) -> sp.Matrix:
    """The controllability matrix M_A = [B, AB, ..., A^(n-1) B] (entries expanded).

    Parameters
    ----------
    A : sympy.Matrix or nested list, shape (n, n)
    B : sympy.Matrix or nested list, shape (n, m)

    Returns
    -------
    sympy.Matrix, shape (n, n m)

    Examples
    --------
    >>> import sympy as sp
    >>> from ctrlnb.symbolic import companion_plant, ctrb
    >>> a0, a1 = sp.symbols("a0 a1")
    >>> ctrb(*companion_plant(a0, a1))
    Matrix([
    [0,   1],
    [1, -a1]])
    """
    A, B = _pair(A, B)
    cols = [B]
    for _ in range(A.rows - 1):
        cols.append((A * cols[-1]).applyfunc(sp.expand))
    return sp.Matrix.hstack(*cols)


def _paired(poles: list) -> list:
    """``poles``, with each lower-half-plane partner of a complex pole given as a number
    replaced by the exact conjugate of its upper-half-plane pole; a complex pole without its
    conjugate (to 1e-12) is refused: the gain would be complex. Numbers from numpy
    (np.roots, eigvals) are conjugate only to rounding, which would leave imaginary parts of
    1e-16 in every entry of the gain. With a
    symbol among the poles the pairs cannot be checked, and are left to the caller."""
    if not all(p.is_number for p in poles):
        return poles
    values = [complex(p) for p in poles]
    for v in values:
        if v.imag != 0:
            same = sum(abs(w - v) <= 1e-12 * max(1.0, abs(v)) for w in values)
            mirror = sum(abs(w - v.conjugate()) <= 1e-12 * max(1.0, abs(v)) for w in values)
            if same != mirror:
                raise ControlInputError(
                    f"the complex pole {v:.4g} is given without its conjugate {v.conjugate():.4g}"
                    f" (or not as often), so the gain would be complex; got poles {poles}. Give "
                    "complex poles in pairs, e.g. [-1 + 2*sp.I, -1 - 2*sp.I, -3].")
    out, partner_of = list(poles), {}
    for i, v in enumerate(values):
        if v.imag > 0:
            j = next(j for j, w in enumerate(values) if w.imag < 0 and j not in partner_of
                     and abs(w - v.conjugate()) <= 1e-12 * max(1.0, abs(v)))
            partner_of[j] = i
            out[j] = sp.conjugate(poles[i])
    return out


@explains_bad_calls
def acker(A, B, poles) -> sp.Matrix:
    """Ackermann's formula K = [0 ... 0 1] M_A^-1 Phi(A) on sympy matrices and symbols.

    Parameters
    ----------
    A : sympy.Matrix or nested list, shape (n, n)
    B : sympy.Matrix or nested list, shape (n, 1)
        A single input.
    poles : sequence of n numbers or symbols
        The desired closed-loop poles.

    Returns
    -------
    sympy.Matrix, shape (1, n)

    Raises
    ------
    ControlInputError
        If B has more than one column, the number of poles is not n, or a complex pole given
        as a number lacks its conjugate.
    NotControllableError
        If det(M_A) is identically zero.

    Notes
    -----
    Phi(A) is evaluated by Horner's rule from the expanded desired polynomial; the row
    ``[0 ... 0 1] M_A^-1`` is the solution y of ``M_A^T y = e_n`` (no inverse is formed).

    With symbols the gain holds wherever det(M_A) is nonzero: for ``A = [[a, 0], [0, d]]``,
    ``B = [1, 1]`` it has ``a - d`` in its denominators, and at ``a = d`` the pair is not
    controllable (``ctrb(A, B).det()`` shows where). A pair given as numbers with floats among
    them is judged as :func:`ctrlnb.acker` judges it (the PBH test, to rounding); exact
    numbers (integers, ``sp.Rational``) by det(M_A) itself. Complex poles given as numbers are
    made exact conjugates of each other, so the gain is real.

    Examples
    --------
    The notes' double integrator with poles -2, -3:

    >>> from ctrlnb.symbolic import acker
    >>> acker([[0, 1], [0, 0]], [0, 1], [-2, -3])
    Matrix([[6, 5]])
    """
    A, B = _pair(A, B)
    n = A.rows
    if B.cols != 1:
        raise ControlInputError(
            f"acker needs a single input (B with one column); got {B.cols} columns."
        )
    if isinstance(poles, sp.MatrixBase):
        poles = list(poles)                   # sp.Matrix([-2, -3]), a column of the poles
    if (poles is None or isinstance(poles, str | bytes | dict | set)
            or (isinstance(poles, sp.Expr) and not isinstance(poles, sp.MatrixExpr))
            or (isinstance(poles, np.ndarray) and poles.ndim == 0)
            or not hasattr(poles, "__iter__")):
        raise ControlInputError(f"poles must be a list of {n} numbers or symbols, e.g. "
                                f"[-2, -3]; got {poles!r:.60}.")
    poles = [_scalar(p, "each pole") for p in poles]
    if len(poles) != n:
        raise ControlInputError(
            f"poles must have n = {n} entries (one per state); got {len(poles)}."
        )
    poles = _paired(poles)
    M = ctrb(A, B)
    if not (A.free_symbols or B.free_symbols) and (A.has(sp.Float) or B.has(sp.Float)):
        # floats: det(M_A) is never exactly zero (0.1 I and any b gave 4e-19 and gains of
        # 1e17), so the pair gets the numeric functions' verdict (PBH, with their tolerance)
        from .controllability import _require_controllable
        _require_controllable(np.array(A, dtype=float), np.array(B, dtype=float),
                              "symbolic acker")
    elif _tidy(M.det()) == 0:
        raise NotControllableError(
            "(A, B) is not controllable: det(M_A) is identically zero, so Ackermann's formula "
            "has no solution. Check the model for repeated or decoupled states."
        )
    lam = sp.Dummy("lambda")
    coeffs = sp.Poly(sp.expand(sp.prod([lam - p for p in poles])), lam).all_coeffs()
    Phi = sp.zeros(n, n)
    for c in coeffs:                                   # Horner: Phi = Phi A + c I
        Phi = (Phi * A + c * sp.eye(n)).applyfunc(sp.expand)
    e_n = sp.zeros(n, 1)
    e_n[n - 1] = 1
    y = M.T.LUsolve(e_n)
    return (y.T * Phi).applyfunc(_tidy)


@explains_bad_calls
def steady_state_error(A, B, K, x_des, *, disturbance=None, E=None) -> sp.Matrix:
    """Steady-state error e_ss = -(A - BK)^-1 (A x_des + E d), symbolically.

    Parameters
    ----------
    A : sympy.Matrix or nested list, shape (n, n)
    B : sympy.Matrix or nested list, shape (n, m)
    K : sympy.Matrix or nested list, shape (m, n)
        A flat list is a row; for one input, a column ``sp.Matrix([k1, k2])`` is read as the
        row it must be.
    x_des : sympy.Matrix or list, shape (n,), or a number or symbol
        The set point; one number or symbol ``r`` stands for ``[r, 0, ..., 0]`` (as in
        :func:`ctrlnb.tracking.steady_state_error`).
    disturbance : sympy expression, or list, optional
        A constant disturbance ``d`` entering as ``E d``, one entry per column of E; a single
        symbol or number stands for it on every column (as in
        :func:`ctrlnb.tracking.steady_state_error`).
    E : sympy.Matrix or nested list, shape (n, p), optional
        Disturbance input matrix (default: B, an input disturbance).

    Returns
    -------
    sympy.Matrix, shape (n, 1)
        ``-(A - BK)^-1 A x_des`` without a disturbance, the notes' formula.

    Raises
    ------
    ControlInputError
        If shapes disagree, det(A - BK) is identically zero (a closed-loop pole at 0), or the
        matrices are numbers and A - BK is not stable (no steady state; with symbols, the
        stability condition is the caller's, e.g. from
        :func:`characteristic_polynomial`).

    Notes
    -----
    With symbols the result holds wherever det(A - BK) is nonzero, and ``cancel`` may remove
    a factor that vanishes: for ``A = [[a]]``, ``B = [[1]]``, ``K = [[a - a*b]]`` the result
    is ``-r/b``, yet at ``a = 0`` the loop ``A - BK = 0`` has no steady state. Check
    ``(A - B*K).det()`` (and the stability condition) at the values you substitute.

    Examples
    --------
    >>> import sympy as sp
    >>> from ctrlnb.symbolic import companion_plant, steady_state_error
    >>> a0, a1, k1, k2, r = sp.symbols("a0 a1 k1 k2 r")
    >>> A, B = companion_plant(a0, a1)
    >>> steady_state_error(A, B, [k1, k2], [r, 0]).T
    Matrix([[-a0*r/(a0 + k1), 0]])
    >>> steady_state_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0]).T
    Matrix([[-2, 0]])
    >>> d = sp.Symbol("d")
    >>> steady_state_error(A, B, [k1, k2], [r, 0], disturbance=d).T
    Matrix([[(-a0*r + d)/(a0 + k1), 0]])
    """
    A, B = _pair(A, B)
    flat = (isinstance(K, list | tuple) and not any(isinstance(k, list | tuple | np.ndarray)
                                                    for k in K)) or (
        isinstance(K, np.ndarray) and K.ndim == 1)
    K = _matrix(K, "K")
    if flat or (K.cols == 1 and B.cols == 1 and K.rows == A.rows > 1):
        # a flat list K = [k1, k2] is a row, as numerically; so is sympy's column
        # sp.Matrix([k1, k2]) for one input (the only shape it can mean there)
        K = K.T
    if isinstance(x_des, np.ndarray) and x_des.ndim == 0:
        x_des = x_des.item()                            # np.array(4.0) is the number 4.0
    if (isinstance(x_des, numbers.Number | sp.Expr) and not isinstance(x_des, bool)
            and not isinstance(x_des, sp.MatrixBase | sp.MatrixExpr)):
        _refuse_complex(x_des, "x_des")
        x_des = [x_des] + [0] * (A.rows - 1)           # r alone: [r, 0, ...], as numerically
    x_des = _matrix(x_des, "x_des")
    if K.shape != (B.cols, A.rows):
        turned = (f" Its transpose fits: did you mean K = {K.T.tolist()}?"
                  if K.T.shape == (B.cols, A.rows) else "")
        raise ControlInputError(f"K must have shape ({B.cols}, {A.rows}) (one row per input, "
                                f"one column per state); got {K.shape}.{turned}")
    if x_des.shape != (A.rows, 1):
        raise ControlInputError(f"x_des must have {A.rows} entries; got shape {x_des.shape}.")
    forcing = A * x_des
    if disturbance is not None or E is not None:
        E = B if E is None else _matrix(E, "E")
        if E.rows != A.rows:
            raise ControlInputError(f"E must have {A.rows} rows (one per state); got shape "
                                    f"{E.shape}.")
        if disturbance is None:
            raise ControlInputError("steady_state_error: E was given without a disturbance; "
                                    "pass disturbance=d too (the constant d entering as E d).")
        scalar = isinstance(disturbance, numbers.Number | sp.Expr) or (
            isinstance(disturbance, np.ndarray) and disturbance.ndim == 0)
        if scalar:
            _refuse_complex(disturbance, "disturbance")
        d = _matrix(disturbance, "disturbance")
        if d.cols != 1:
            raise ControlInputError(f"disturbance must be a vector (one column); got shape "
                                    f"{d.shape}. Give a flat list, e.g. disturbance=[0, 0].")
        if scalar:                                   # one value stands for every column
            d = sp.ones(E.cols, 1) * d[0]
        if d.shape != (E.cols, 1):
            entries = f"{E.cols} entr{'y' if E.cols == 1 else 'ies'}"
            raise ControlInputError(f"disturbance must have {entries} (one per column of E; E "
                                    f"defaults to B, one per input); got shape {d.shape}.")
        forcing = forcing + E * d
    A_cl = (A - B * K).applyfunc(sp.expand)
    if _tidy(A_cl.det()) == 0:
        raise ControlInputError(
            "A - BK is singular (a closed-loop pole at 0), so there is no steady state. "
            "Try moving the poles away from 0."
        )
    e_ss = (-A_cl.LUsolve(forcing)).applyfunc(_tidy)
    if not A_cl.free_symbols:                 # numbers only: the loop's stability is known
        _refuse_unstable(A_cl, e_ss)
    return e_ss


def _refuse_complex(value, name: str) -> None:
    """Refuse a complex number, Python's or sympy's, given where a real number or symbol goes."""
    if isinstance(value, complex) or sp.sympify(value).has(sp.I):
        raise ControlInputError(f"{name} must be real (a number or symbol); got {value!r:.40}.")


def _refuse_unstable(A_cl: sp.Matrix, e_ss: sp.Matrix) -> None:
    """Refuse a numeric closed loop that is not stable, as the numeric steady_state_error does:
    its e_ss is an equilibrium the state moves away from, not a steady state."""
    from ._spectrum import _eig_rounding, _not_stable, _show

    poles, rounding = _eig_rounding(np.array(A_cl.evalf(), dtype=complex))
    if np.any(not_stable := _not_stable(poles, rounding)):
        raise ControlInputError(
            f"The closed loop is not stable: A - BK has the eigenvalue(s) "
            f"{_show(poles[not_stable])} with a real part >= 0, so there is no steady state. "
            f"The formula's value, e_ss = {list(e_ss)}, is an equilibrium that the state moves "
            "away from (or, on the imaginary axis, oscillates around). Choose K so that every "
            "closed-loop pole has a negative real part.")
