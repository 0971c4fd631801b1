"""Set-point tracking: the steady-state error of u = -K (x - x_des), integral action, actuators.

The notes' three steps beyond the regulator:

1. with ``u = -K (x - x_des)`` the error ``e = x - x_des`` obeys ``e' = (A - BK) e + A x_des``, so
   it settles at ``e_ss = -(A - BK)^-1 A x_des`` -- not zero unless ``A x_des = 0``
   (:func:`steady_state_error`);
2. an error integrator ``e_I' = C x - r`` as an extra state removes that error
   (:func:`augment_integrator`);
3. a first-order actuator ``u' = -k_u (u - u_c)`` appended as a state (:func:`augment_actuator`).
"""

from __future__ import annotations

import numbers

import numpy as np
import scipy.linalg

from ._calls import explains_bad_calls
from ._spectrum import _eig_rounding, _not_stable, _show
from ._validate import (
    as_matrix,
    as_vector,
    finite_scalar,
    ndim,
    positive_scalar,
    refuse_number_first,
    state_pair,
)
from .errors import ControlInputError, IllConditionedWarning, warn
from .references import Reference, Step, VectorReference
from .simulate import DISTURBANCE_ENTRY

__all__ = ["steady_state_error", "augment_integrator", "augment_actuator"]

#: cond(A - BK) above which steady_state_error warns that the answer is fragile.
ILL_CONDITIONED = 1e10


def _gain(K, n: int, m: int) -> np.ndarray:
    return as_matrix(K, "K", rows=m, cols=n, rows_of="one per input", cols_of="one per state")


@explains_bad_calls
def steady_state_error(A, B, K, x_des, *, disturbance=None, E=None) -> np.ndarray:
    """Steady-state error e_ss = x_ss - x_des of the set-point controller u = -K (x - x_des).

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, m)
        Input matrix (a 1-D B is a column).
    K : array_like, shape (m, n)
        State-feedback gain (a 1-D K is a row).
    x_des : array_like, shape (n,), or a number
        Desired (constant) state; a number ``r`` means ``[r, 0, ..., 0]`` (the first state at
        ``r``, as ``simulate_feedback(..., x_ref=r)`` reads it).
    disturbance : array_like or number, optional
        A constant disturbance ``d`` entering as ``E d`` (a load torque, a constant force), as
        in :func:`~ctrlnb.simulate.simulate_feedback`: one entry per column of E, and a single
        number stands for that number on every column.
    E : array_like, shape (n, p), optional
        Disturbance input matrix (default: B, an input disturbance).

    Returns
    -------
    ndarray, shape (n,)
        ``e_ss = -(A - BK)^-1 (A x_des + E d)`` (``-(A - BK)^-1 A x_des`` without a disturbance,
        the notes' formula); the state settles at ``x_des + e_ss``. Zeros are ``0.0``, never
        ``-0.0``.

    Raises
    ------
    ControlInputError
        If shapes do not match, A - BK is singular (a closed-loop pole at 0), or the closed
        loop is not asymptotically stable: a closed-loop pole with a real part >= 0, up to the
        rounding of the computed eigenvalue (see Notes). Then there is no steady state to
        settle at; the formula's value is an equilibrium the state moves away from (or, for a
        pole on the imaginary axis, oscillates or drifts around).

    Warns
    -----
    IllConditionedWarning
        If cond(A - BK) > 1e10 (a closed-loop pole very close to 0), in the units that make
        it smallest, or if A - BK's entries cancel so that rounding of A and BK moves e_ss as
        much (see Notes).

    Notes
    -----
    From ``e' + x_des' = A (e + x_des) - B K e + E d`` with ``e' = x_des' = 0`` at steady state:
    ``0 = (A - BK) e_ss + A x_des + E d``. Solved with ``numpy.linalg.solve`` (no explicit
    inverse). Singular (cond > 1/(n eps)) and nearly singular (cond > 1e10) are judged in the
    units that make cond(A - BK) smallest (a balancing by powers of 2), so a fast loop, poles
    -1e8 and -2e8, whose cond(A - BK) is 1e16 from its scale alone, is accurate and accepted;
    and by how much rounding of A's and BK's entries can move e_ss, so a K that nearly
    cancels A (poles -1e-8, -2e-8) is refused in any units.
    Larger gains shrink ``e_ss`` but do not remove it; the integrator of
    :func:`augment_integrator` does.

    The formula is for the law ``u = -K (x - x_des)``. For the augmented plant of
    :func:`augment_integrator` the reference also enters through ``B_ref``: give it as a
    disturbance, as the simulation does, ``steady_state_error(A_aug, B_aug, K, [0, r, 0],
    disturbance=r, E=B_ref)``; then the x entries are 0 and the first is where the
    integrator state settles. Without it the answer is a different loop's (no ``B_ref r``).

    A pole counts as on the imaginary axis when its real part is within the rounding error of
    the computed eigenvalue: 100 ``eps ||A - BK||`` times its condition number (on the
    balanced matrix, capped at ``1/sqrt(eps)`` for a repeated pole), so that a slow pole
    beside a fast one, -1e-3 beside -2e8, is stable, while a double pole at 0 is not.

    Examples
    --------
    The notes' spring-mass-damper with poles -2, -3 (K = [3, 3]) and x_des = [4, 0]: x1 settles
    at 2, half the set point.

    >>> import numpy as np
    >>> from ctrlnb import steady_state_error
    >>> A = [[0, 1], [-3, -2]]; B = [0, 1]
    >>> print(np.round(steady_state_error(A, B, [3, 3], [4, 0]), 4))
    [-2.  0.]
    >>> print(steady_state_error(A, B, [3, 3], 4))        # a number: the first state's set point
    [-2.  0.]

    A constant load d = 1.5 on the input adds -(A - BK)^-1 B d, here 0.25 (a double
    integrator, A x_des = 0, is then off by the load alone):

    >>> print(np.round(steady_state_error(A, B, [3, 3], [4, 0], disturbance=1.5), 4))
    [-1.75  0.  ]

    With the integrator of :func:`augment_integrator` (poles -2, -3, -4, K = [24, 23, 7]) the
    reference enters through B_ref too, and x1 settles on the set point whatever the load;
    the first entry is where e_I settles:

    >>> from ctrlnb import augment_integrator
    >>> A_i, B_i, B_ref = augment_integrator(A, B)
    >>> print(steady_state_error(A_i, B_i, [24, 23, 7], [0, 4, 0], disturbance=[4, 1.5],
    ...                          E=np.hstack([B_ref, B_i])))
    [-0.4375  0.      0.    ]
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    K = _gain(K, n, m)
    if isinstance(x_des, Reference):
        raise ControlInputError(
            f"x_des is a constant set point here, not a signal; got {x_des!r:.60}. Give its "
            "value, e.g. x_des=4 for Step(4) (the first state's set point) or x_des=[4, 0]; for "
            "a sinusoid the steady-state error comes from ctrlnb.sinusoid_error.")
    if ndim(x_des, "x_des") == 0 and x_des is not None:     # 4, np.float64(4), np.array(4.0), ...
        x_des = np.eye(n)[0] * finite_scalar(x_des, "x_des")
    x_des = as_vector(x_des, "x_des", size=n)
    forcing = A @ x_des
    if disturbance is not None or E is not None:
        forcing = forcing + _load(disturbance, B if E is None else E, n)
    A_cl = A - B @ K
    poles, rounding = _eig_rounding(A_cl)
    nearest = _show(poles[[np.argmin(np.abs(poles))]])[1:-1]
    advice = ("There is no steady state to settle at. Try moving the closed-loop poles away from 0 "
              "(for example to -1, -2).")
    cond = _closed_loop_condition(A, B, K, A_cl)
    if not np.isfinite(cond) or cond > 1.0 / (n * np.finfo(float).eps):
        raise ControlInputError(
            f"A - BK is singular: it has a closed-loop pole at 0 (nearest pole {nearest}). "
            + advice
        )
    e_ss = -np.linalg.solve(A_cl, forcing) + 0.0         # + 0.0: no "-0." in a printout
    if np.any(not_stable := _not_stable(poles, rounding)):
        bad = poles[not_stable]
        where = ("with a real part >= 0" if np.all(bad.real >= 0) else
                 "with a real part >= 0, or too close to 0 for the size of A - BK to tell "
                 f"(rounding may move them by {np.max(rounding[not_stable]):.2g})")
        raise ControlInputError(
            f"The closed loop is not stable: A - BK has the eigenvalue(s) {_show(bad)} {where}"
            ", so there is no steady state. The formula's value, e_ss = "
            f"{np.round(e_ss, 4).tolist()}, is an equilibrium that the state moves away from "
            "(or, on the imaginary axis, oscillates around). Choose K so that every "
            "closed-loop pole has a negative real part, e.g. K = ctrlnb.place(A, B, "
            f"{[-(i + 1) for i in range(n)]}).")
    if cond > ILL_CONDITIONED:
        warn(
            f"A - BK is nearly singular (condition number {cond:.2e}, in the units where it is "
            f"smallest; a closed-loop pole at {nearest} is close to 0), so e_ss is very "
            "sensitive to rounding. Try moving the poles away from 0.",
            IllConditionedWarning,
        )
    return e_ss


def _closed_loop_condition(A, B, K, A_cl) -> float:
    """How sensitive e_ss = -(A - BK)^-1 (...) is to rounding: the larger of two condition
    numbers of ``A_cl`` = A - BK.

    - Of the units: the smaller of cond(A - BK) and cond of its balanced form D^-1 (A - BK) D
      (``scipy.linalg.matrix_balance``, powers of 2: a change of units). A fast loop, poles
      -1e8 and -2e8 ([[0, 1], [-2e16, -3e8]]), has cond 1e16 from its scale alone, and its
      e_ss is accurate; diag(-1, -1e-16) has 1e16 in any units.
    - Of the entries' cancellation: the spectral radius of |(A - BK)^-1| (|A| + |B||K|), how
      far rounding of A's and BK's entries, which A - BK's are formed from, can move e_ss, in
      the units where that is smallest. A K that nearly cancels A's stiffness (poles -1e-8,
      -2e-8: A - BK = [[0, 1], [-2e-16, -3e-8]], formed from entries near 3) is ill
      conditioned in any units.
    """
    try:
        with np.errstate(all="ignore"):             # (scipy casts extreme scale factors)
            A_bal = scipy.linalg.matrix_balance(A_cl, permute=False)[0]
            units = min(np.linalg.cond(A_cl), np.linalg.cond(A_bal))
            terms = np.abs(A) + np.abs(B) @ np.abs(K)
            # the spectral radius: the smallest norm of this nonnegative matrix over all
            # units (diagonal scalings, Perron-Frobenius), as for the first number
            cancel = np.max(np.abs(np.linalg.eigvals(np.abs(np.linalg.inv(A_cl)) @ terms)))
    except np.linalg.LinAlgError:                   # exactly singular
        return np.inf
    worst = max(units, cancel)
    return float(worst) if np.isfinite(worst) else np.inf


def _output_row(C, n: int) -> np.ndarray:
    if C is None:
        C = 0
    if isinstance(C, numbers.Integral) and not isinstance(C, bool):
        if not 0 <= C < n:
            raise ControlInputError(
                f"C as an index selects the tracked state; it must be in 0..{n - 1} for n = {n} "
                f"states; got {C}."
            )
        row = np.zeros((1, n))
        row[0, C] = 1.0
        return row
    if isinstance(C, numbers.Real) and not isinstance(C, bool) and n > 1:
        raise ControlInputError(
            f"C must be a state index (an int in 0..{n - 1}) or an output row of {n} entries; "
            f"got {C!r}. For the notes' x1: C=0 or C=[[1{', 0' * (n - 1)}]].")
    return as_matrix(C, "C", cols=n, example=f"[[1{', 0' * (n - 1)}]] (track x1)")


def _load(disturbance, E, n: int) -> np.ndarray:
    """``E d`` for a constant disturbance ``d`` (one number stands for it on every column)."""
    E = as_matrix(E, "E", rows=n, column=True, rows_of="one per state")
    if disturbance is None:
        raise ControlInputError("steady_state_error: E was given without a disturbance; pass "
                                "disturbance=d too (the constant d entering as E d).")
    if isinstance(disturbance, Reference | VectorReference) or callable(disturbance):
        if isinstance(disturbance, Step):
            advice = f"Pass its level: disturbance={disturbance.level:g}."
        else:
            advice = ("Pass a number (or one per column of E); a signal that keeps changing "
                      "leaves no steady state: simulate it (simulate_feedback) instead.")
        raise ControlInputError(f"steady_state_error takes the disturbance's constant value, "
                                f"not a signal; got {disturbance!r:.40}. {advice}")
    if ndim(disturbance, "disturbance") == 0:
        d = np.full(E.shape[1], finite_scalar(disturbance, "disturbance"))
    else:
        d = as_vector(disturbance, "disturbance", size=E.shape[1], per=DISTURBANCE_ENTRY)
    return E @ d


@explains_bad_calls
def augment_integrator(A, B, C=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Append the error integrator e_I' = C x - r to x' = A x + B u (the notes' I-term).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    C : None, int or array_like of shape (p, n), optional
        Which output is tracked: None (default, as in the notes) tracks the first state x1; an
        int ``i`` tracks state ``x[i]``, counted from 0 (so ``C=1`` tracks x2, not the notes'
        "1", which means x1); a row vector (or p rows) tracks y = C x.

    Returns
    -------
    A_aug : ndarray, shape (p + n, p + n)
        ``[[0, C], [0, A]]`` for the state ``[e_I; x]``.
    B_aug : ndarray, shape (p + n, m)
        ``[0; B]``.
    B_ref : ndarray, shape (p + n, p)
        ``[-I; 0]``: the reference enters as ``+ B_ref r``.

    Raises
    ------
    ControlInputError
        If A is not square, B does not have one row per state, or C is neither a state
        index in 0..n-1 nor an output row of n entries.

    Notes
    -----
    The augmented dynamics are ``d/dt [e_I; x] = A_aug [e_I; x] + B_aug u + B_ref r``. The notes
    write ``[[0, 1], [0, A]]``: the ``1`` stands for the row ``C = [1, 0, ..., 0]`` that picks x1.
    Simulate with ``simulate_feedback(A_aug, B_aug, K, x0, t, x_ref=[0, r, 0], disturbance=r,
    E=B_ref)`` for a set point ``r`` of x1 (the integrator state's own reference is 0; for a
    moving reference ``ref``, ``x_ref=stack(0.0, ref, ref.diff())`` and ``disturbance=ref``).
    At steady state ``e_I' = 0`` forces ``C x = r``. :func:`steady_state_error` gives that
    steady state with the same reference term, ``steady_state_error(A_aug, B_aug, K, [0, r, 0],
    disturbance=r, E=B_ref)`` (without it, it leaves out ``B_ref r`` and answers for another
    loop). A constant input disturbance ``d`` as well (notebook 04) is a second channel:
    ``E=np.hstack([B_ref, B_aug]), disturbance=[r, d]``, in both functions. A disturbance
    through the plant's own matrix E (n x q) enters the augmented state below the integrators:
    ``np.vstack([np.zeros((p, q)), E])``, with p the number of tracked outputs.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import augment_integrator
    >>> A_aug, B_aug, B_ref = augment_integrator([[0, 1], [-3, -2]], [0, 1])
    >>> print(A_aug)
    [[ 0.  1.  0.]
     [ 0.  0.  1.]
     [ 0. -3. -2.]]
    >>> B_aug.ravel().tolist(), B_ref.ravel().tolist()
    ([0.0, 0.0, 1.0], [-1.0, 0.0, 0.0])
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    C = _output_row(C, n)
    p = C.shape[0]
    A_aug = np.zeros((p + n, p + n))
    A_aug[:p, p:] = C
    A_aug[p:, p:] = A
    B_aug = np.vstack([np.zeros((p, m)), B])
    B_ref = np.vstack([-np.eye(p), np.zeros((n, p))]) + 0.0   # + 0.0: no "-0." off the diagonal
    return A_aug, B_aug, B_ref


@explains_bad_calls
def augment_actuator(A, B, k_u) -> tuple[np.ndarray, np.ndarray]:
    """Append first-order actuator dynamics u' = -k_u (u - u_c) to x' = A x + B u.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    k_u : float
        Actuator bandwidth (rad/s), > 0; every input gets the same k_u.

    Returns
    -------
    A_act : ndarray, shape (n + m, n + m)
        ``[[A, B], [0, -k_u I]]`` for the state ``[x; u]``.
    B_act : ndarray, shape (n + m, m)
        ``[0; k_u I]``: the new input is the commanded u_c.

    Raises
    ------
    ControlInputError
        If the pair (A, B) is not valid, or k_u (the actuator bandwidth) is not a
        finite, positive number.

    Notes
    -----
    The notes print the input vector as ``[0; 0; 0; 1]``; from ``u' = -k_u u + k_u u_c`` it is
    ``[0; 0; 0; k_u]`` (their own code uses ``B = [0; 0; 0; 5]``).

    Examples
    --------
    >>> from ctrlnb import augment_actuator
    >>> A_act, B_act = augment_actuator([[0, 1], [-3, -2]], [0, 1], 5.0)
    >>> print(A_act)
    [[ 0.  1.  0.]
     [-3. -2.  1.]
     [ 0.  0. -5.]]
    >>> B_act.ravel().tolist()
    [0.0, 0.0, 5.0]
    """
    refuse_number_first(A, B, k_u, "augment_actuator(A, B, k_u)", "k_u",
                        "augment_actuator(A, B, 5.0)")
    A, B = state_pair(A, B)
    k_u = positive_scalar(k_u, "k_u (the actuator bandwidth)")
    n, m = B.shape
    A_act = np.zeros((n + m, n + m))
    A_act[:n, :n] = A
    A_act[:n, n:] = B
    A_act[n:, n:] = -k_u * np.eye(m)
    B_act = np.vstack([np.zeros((n, m)), k_u * np.eye(m)])
    return A_act, B_act
