"""Simulation: exact LTI responses by matrix exponential, and a guarded ``solve_ivp`` wrapper.

- :func:`simulate_lti` -- x' = A x + B u, exact for u = 0, for a piecewise-linear u on the grid
  (first-order hold) and for Step/Sinusoid inputs (exosystem augmentation).
- :func:`simulate_feedback` -- the notes' closed loops ``u = u_ff - K (x - x_ref)`` with optional
  saturation and a disturbance/reference input ``E w``: exact when linear with Step/Sinusoid
  signals, otherwise on :func:`simulate_nonlinear`.
- :func:`simulate_nonlinear` -- any x' = f(t, x) on scipy's Runge-Kutta/implicit solvers, which
  stops early (and says why) when the state blows up, the solver fails or a wall-time budget
  runs out, so an unstable gain chosen on a slider never hangs or crashes a notebook.

Every simulator returns a :class:`SimResult` with arrays ``t`` (T,), ``x`` (T, n), ``u`` (T, m).
When a run stops early, ``T`` is shorter than ``len(t)``, ``diverged`` is True and ``message``
explains what happened.
"""

from __future__ import annotations

import numbers
import re
import time
import traceback
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate

from ._calls import explains_bad_calls
from ._exponential import expm
from ._spectrum import _eig_rounding, _not_stable, _show
from ._validate import (
    _numbers,
    _too_large,
    as_matrix,
    as_vector,
    finite_real,
    finite_scalar,
    holds_text,
    is_lti_system,
    ndim,
    positive_scalar,
    refuse_system_signal,
    refuse_text,
    state_pair,
)
from .errors import ControlInputError, warn
from .references import Reference, VectorReference, _block_diag, actuator_limit, saturate

__all__ = ["SimResult", "simulate_lti", "simulate_feedback", "simulate_nonlinear"]

_SOLVERS = {"RK45": scipy.integrate.RK45, "RK23": scipy.integrate.RK23,
            "DOP853": scipy.integrate.DOP853, "Radau": scipy.integrate.Radau,
            "BDF": scipy.integrate.BDF, "LSODA": scipy.integrate.LSODA}


@dataclass
class SimResult:
    """The result of a simulation.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Sample times (the requested grid, truncated if the run stopped early).
    x : ndarray, shape (T, n)
        States; row k is x(t[k]).
    u : ndarray, shape (T, m)
        The input actually applied to the plant (after saturation, if any). Shape (T, 0) for
        :func:`simulate_nonlinear`, which knows no input.
    diverged : bool
        True if the run stopped before the end of the grid (the state exceeded ``blowup``, the
        solver failed, or the wall-time budget ran out).
    message : str
        Empty on success; otherwise what happened, when, and what to try.
    u_cmd : ndarray, shape (T, m)
        The commanded input before saturation (the same array as ``u`` when there is no limit).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import SimResult
    >>> res = SimResult(t=np.zeros(1), x=np.zeros((1, 2)), u=np.zeros((1, 1)))
    >>> res.diverged, res.u_cmd.shape
    (False, (1, 1))
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    diverged: bool = False
    message: str = ""
    u_cmd: np.ndarray | None = field(default=None)

    def __post_init__(self):
        if self.u_cmd is None:
            self.u_cmd = self.u


# --------------------------------------------------------------------------- validation helpers
def _time_grid(t, example: str = "np.linspace(0, 5, 501)") -> np.ndarray:
    """t as a strictly increasing 1-D float array; a column (T, 1) is flattened. ``example``
    is the grid the messages suggest."""
    example = f"Try t = {example}."
    ndim(t, "t")
    try:
        if t is None:
            raise TypeError
        arr = _numbers(t)
    except OverflowError:
        raise ControlInputError(_too_large("t")) from None
    except (TypeError, ValueError):
        raise ControlInputError(
            f"t must be a 1-D array of sample times (numbers, without quotes or True/False); "
            f"got {type(t).__name__} {t!r:.60}. {example}"
        ) from None
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]               # a column of times, as as_vector takes it elsewhere
    if arr.ndim != 1 or arr.size == 0:
        flat = " (for a row of times pass t.ravel())" if arr.ndim == 2 else ""
        raise ControlInputError(
            f"t must be a non-empty 1-D array (or a column) of sample times; got shape "
            f"{arr.shape}{flat}. {example}"
        )
    if not np.all(np.isfinite(arr)):
        raise ControlInputError("t contains NaN or infinite times; every time must be finite.")
    if np.iscomplexobj(arr):
        raise ControlInputError(f"t must be real times; got complex values. {example}")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        raise ControlInputError(
            f"t must be strictly increasing (each time larger than the one before). {example}"
        )
    return arr


#: The smallest relative tolerance scipy's solvers take (they raise a smaller one to it).
_RTOL_FLOOR = 100 * np.finfo(float).eps


def _tolerances(rtol, atol) -> tuple[float, float]:
    """The solver's tolerances, each a finite positive number (see :func:`_rtol_floor` for
    what a solve_ivp solver does with a tiny rtol)."""
    return (positive_scalar(rtol, "rtol (the relative tolerance, e.g. 1e-8)"),
            positive_scalar(atol, "atol (the absolute tolerance, e.g. 1e-10)"))


def _rtol_floor(rtol: float) -> float:
    """``rtol``, or, below what scipy's solvers can use, that floor with a warning (scipy's own
    would point inside scipy). :func:`_integrate`, where a solver runs, applies it; the arm's
    odeint says itself that its tolerances are too small."""
    if rtol < _RTOL_FLOOR:
        warn(f"rtol = {rtol:.3g} is smaller than the solvers can use (about {_RTOL_FLOOR:.2g}, "
             f"100 times the rounding of a float); using rtol = {_RTOL_FLOOR:.2g}.")
        return _RTOL_FLOOR
    return rtol


def _check_blowup(x0: np.ndarray, blowup) -> float:
    blowup = positive_scalar(blowup, "blowup")
    if np.max(np.abs(x0)) >= blowup:
        raise ControlInputError(
            f"x0 is already at least blowup = {blowup:g} in size (max |x0| = "
            f"{np.max(np.abs(x0)):.3g}); raise blowup or start closer to 0."
        )
    return blowup


def _uniform_step(t: np.ndarray) -> float | None:
    """The common step h if t is a uniform grid (to 1e-12 relative), else None."""
    if t.size < 2:
        return None
    h = (t[-1] - t[0]) / (t.size - 1)
    ideal = t[0] + h * np.arange(t.size)
    scale = max(1.0, float(np.max(np.abs(t))))
    return h if np.max(np.abs(t - ideal)) <= 1e-12 * scale else None


def _diverged_message(t_hit: float, blowup: float, kept: int, total: int, what: str) -> str:
    return (f"The state exceeded {blowup:g} in size near t = {t_hit:.4g} s, so the simulation "
            f"stopped early ({kept} of {total} samples returned). {what}")


def _blowup_hint(matrix: np.ndarray | None, name: str, blowup: float,
                 kind: str = "linear") -> str:
    """What the "state exceeded blowup" message says of a run past ``blowup``.

    ``kind`` "linear": a loop with state matrix ``matrix`` (named ``name``, "A" or "A - BK"),
    unstable, or stable and only large (a large input, set point or disturbance, or a large
    transient), which a larger blowup fixes. "saturated": a loop whose actuator limit may be
    too small to hold an unstable plant. "nonlinear": a student's f(t, x), which has no poles.
    Only "linear" reads ``matrix``; the other two are passed None.
    """
    larger = ""
    if np.isfinite(blowup * 100):
        mantissa, exponent = f"{blowup * 100:.0e}".split("e")
        larger = (f"If a state this large is expected (a large set point, input or "
                  f"disturbance), pass a larger blowup, e.g. blowup={mantissa}e{int(exponent)}.")
    if kind == "nonlinear":
        return (f"The system is probably unstable, or f(t, x) grows faster than the state "
                f"(x**2 reaches infinity in finite time). {larger}").rstrip()
    if kind == "saturated":
        return ("The loop is probably unstable: with the actuator limit, u cannot always "
                "oppose the plant, and an unstable A drifts away while u is saturated, even "
                "when every eigenvalue of A - BK has a negative real part. Check the "
                f"eigenvalues of A and of A - BK, or raise the limit. {larger}").rstrip()
    lam, rounding = _eig_rounding(matrix)
    if np.any(_not_stable(lam, rounding)):
        bad = lam[_not_stable(lam, rounding)]
        return (f"The system is unstable: {name} has {'a pole' if bad.size == 1 else 'poles'} "
                f"with real part >= 0 ({_show(bad)[1:-1]}). {larger}").rstrip()
    return (f"The system is stable (every pole, eigenvalue of {name}, has a negative real "
            f"part): the state is large, not diverging, because of a large input, set point or "
            f"disturbance, or a large transient on its way to the steady state. "
            f"{larger or 'Rescale the units.'}").rstrip()


def _stop_message(t: np.ndarray, kept: int, blowup: float, status: str | None,
                  matrix: np.ndarray, name: str = "A - BK") -> str:
    """The message of an exact run that stopped at sample ``kept`` (``status`` from _propagate);
    ``matrix`` is the run's state matrix, which tells instability from a large steady state."""
    if status is None:
        return ""
    if status == "overflow":
        return (f"Over the step from t = {t[kept - 1]:.4g} to {t[kept]:.4g} s the matrix "
                f"exponential overflows (the state would grow past 1e308 within one step), so the "
                f"simulation stopped early ({kept} of {t.size} samples returned). The system is "
                "unstable: check that every pole (eigenvalue of A, or of A - BK in a loop) has a "
                "negative real part, or use a shorter time span or a finer grid.")
    return _diverged_message(t[kept], blowup, kept, t.size, _blowup_hint(matrix, name, blowup))


def _propagate(M: np.ndarray, z0: np.ndarray, t: np.ndarray, n: int, blowup: float,
               inputs=None):
    """z_{k+1} = expm(M dt_k) z_k (+ input terms); stop when |z[:n]| > blowup.

    ``inputs`` is None or ``U`` for a first-order hold of U (T, m) in an augmented M.
    Returns (Z of shape (K, len(z0)) for the kept samples, status): status is None when every
    sample was kept, "blowup" when |z[:n]| passed ``blowup`` and "overflow" when ``expm(M dt_k)``
    itself overflowed (an unstable M over a long step).
    """
    T = t.size
    Z = np.empty((T, z0.size))
    Z[0] = z0
    h = _uniform_step(t)
    status = None
    k = 1
    with np.errstate(over="ignore", invalid="ignore"):
        Phi = expm(M * h, split=n) if h is not None else None      # (see _exponential)
        for k in range(1, T):
            step = Phi if Phi is not None else expm(M * (t[k] - t[k - 1]), split=n)
            if not np.all(np.isfinite(step)):
                status = "overflow"
                break
            if inputs is None:
                z = step @ Z[k - 1]
            else:
                U, hk = inputs, t[k] - t[k - 1]
                aug = np.concatenate([Z[k - 1], U[k - 1], (U[k] - U[k - 1]) / hk])
                z = (step @ aug)[:z0.size]
            if not np.all(np.isfinite(z[:n])) or np.max(np.abs(z[:n])) > blowup:
                status = "blowup"
                break
            Z[k] = z
        else:
            k = T
    return Z[:k], status


# --------------------------------------------------------------------------- signals
class _Signal:
    """A signal of dimension ``dim``: closed-form values, and an exosystem when it has one."""

    def __init__(self, dim: int, value1, exo=None, description: str = ""):
        self.dim = dim
        self.value1 = value1          # t (float) -> (dim,)
        self.exo = exo                # (S, w0, L) with L (dim, q), or None
        self.description = description

    def values(self, t: np.ndarray) -> np.ndarray:
        return np.array([self.value1(tk) for tk in t]).reshape(t.size, self.dim)

    def exo_at(self, t0: float):
        S, w0, L = self.exo
        return S, (expm(S * t0) @ w0 if S.size else w0), L


#: Seconds of computing after which a nonlinear simulation stops and says so (a stiff or
#: chattering loop can take the RK45 steps down to nothing).
MAX_WALL_TIME = 20.0

#: numpy's float64, the dtype a float array or a list of floats comes in (compared by identity:
#: another float dtype, byte order or kind is converted by the slower check instead).
_FLOAT64 = np.dtype(float)

#: How simulate_nonlinear calls f, for a student who brings odeint's f(x, t).
_ORDER_HINT = ("It is called with time first, then the state: def f(t, x) (scipy's solve_ivp "
               "order; odeint's f(x, t) is the other way round).")


def _takes_state_first(f, t0: float, x0: np.ndarray) -> bool:
    """Whether ``f``, which failed or returned the wrong shape as f(t, x), returns x's shape as
    f(x, t): the order of odeint, which a student may bring."""
    try:
        swapped = np.shape(f(x0, t0))              # the shape alone: no ComplexWarning
    except Exception:                              # noqa: BLE001 (any failure: it is not that)
        return False
    return swapped in (x0.shape, (x0.size, 1))


def _returned(value, call: str, tt, shape: str):
    """``value``, what the user's function returned for ``call`` (e.g. "u(t)"), unless it is
    None (a function without a ``return``, or one that returns nothing on some branch)."""
    if value is None:
        raise ControlInputError(
            f"{call} returned None (no numbers) at t = {np.max(tt):.4g}; it must return "
            f"{shape}. Check that every branch of the function ends in a return.")
    return value


def _sample(value, call: str, tt, shape: str) -> np.ndarray:
    """``value``, what the user's function returned for ``call`` at time ``tt``, as a float
    array of any shape (the caller checks its size), or ControlInputError naming the time and
    what came back: None, text or True/False (which numpy reads as numbers), a ragged list, or
    complex values (which a float cast would cut to their real parts with only a warning).

    The simulators call it on the first time of a run, and later only when the value is not
    already a float array of the right size, so a function that returns floats costs nothing.
    """
    at = f"t = {np.max(tt):.4g}"
    value = _returned(value, call, tt, shape)
    try:
        arr = _numbers(value)
    except OverflowError:
        raise ControlInputError(_too_large(
            call, value, verb="returned", where=f" at {at}",
            advice=f"It must return {shape}. Check the function for a value that grows "
                   "without bound.")) from None
    except (TypeError, ValueError):
        if isinstance(value, list | tuple) and any(np.ndim(v) == 1 and np.size(v) == 1
                                                   for v in value):
            raise ControlInputError(          # [x[1], -K @ x]: a number beside an array of one
                f"{call} must return {shape}; got {value!r:.60} at {at}, a list that mixes "
                "numbers with arrays of one entry (such as -K @ x, of shape (1,)). Take the "
                "number out of each: (-K @ x)[0] or (-K @ x).item(), or build the result with "
                "np.concatenate.") from None
        raise ControlInputError(
            f"{call} must be numbers; got {value!r:.60} at {at}, which holds text, True/False "
            f"or rows of different lengths. It must return {shape} at every time of the run: "
            "write the numbers without quotes (1.0, not '1') and not as True/False.") from None
    if np.iscomplexobj(arr):
        raise ControlInputError(
            f"{call} must be real; at {at} it returned complex values "
            f"({value!r:.60}). The states and signals here are real: check the formula for a "
            "square root or a power of a negative number (np.sqrt(-1 + 0j) is 1j), or take "
            "the real part yourself, np.real(...), if that is what is meant.")
    return arr


def _refuse_mixed_list(obj, name: str) -> None:
    """Raise ControlInputError if ``obj`` is a list of scalar references and numbers, such as
    ``[Step(4), 0]``: a signal per entry, which ``stack`` makes (a list holds numbers only),
    so the message writes that call rather than say that the list is not numbers.

    Examples
    --------
    >>> from ctrlnb import Step
    >>> from ctrlnb.simulate import _refuse_mixed_list
    >>> _refuse_mixed_list([4, 0], "x_ref")                 # numbers: nothing to say
    >>> _refuse_mixed_list([Step(4), 0], "x_ref")
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: x_ref mixes ... x_ref=ctrlnb.stack(ctrlnb.Step(4.0), 0).
    """
    if not isinstance(obj, list | tuple) or not any(isinstance(v, Reference) for v in obj):
        return

    if not all(isinstance(v, Reference) or finite_real(v) for v in obj):
        return                                   # text or NaN as well: as_vector names it
    items = ", ".join(re.sub(r"\b(Step|Sinusoid)\(", r"ctrlnb.\1(", repr(v))
                      if isinstance(v, Reference) else f"{float(v):g}" for v in obj)
    holds = ("is a list of references" if all(isinstance(v, Reference) for v in obj)
             else "mixes references and numbers")
    raise ControlInputError(
        f"{name} {holds} ({obj!r:.60}), but a list here holds numbers only. To give a "
        f"signal per entry, stack them into one vector reference: {name}=ctrlnb.stack({items}).")


#: What each entry of a disturbance stands for, in size errors (here and in antiwindup).
DISTURBANCE_ENTRY = "column of E; E defaults to B, one per input"


def _signal(obj, dim: int, name: str, *, state: bool, t0: float,
            per: str | None = None, samples: int | None = None) -> _Signal:
    """Normalise None / number / array / Reference / VectorReference / callable to a _Signal.

    ``per`` says what an entry stands for in a size error (default "state" or "channel");
    ``samples``, the number of times of the run, names an array with one row per time as
    samples (which a constant is not)."""
    per = per or ("state" if state else "channel")
    if obj is None:
        zero = np.zeros(dim)
        return _Signal(dim, lambda _t: zero, (np.zeros((0, 0)), np.zeros(0), np.zeros((dim, 0))))
    if isinstance(obj, Reference):
        S, w0, L = obj.exosystem()
        if state:
            rows = [L]
            for _ in range(dim - 1):
                rows.append(rows[-1] @ S)
            return _Signal(dim, lambda tt: obj.state(tt, dim), (S, w0, np.vstack(rows)))
        if dim != 1:
            raise ControlInputError(
                f"{name} is a scalar reference but it must have {dim} channels; use "
                f"ctrlnb.references.stack(...) to give one signal per channel."
            )
        return _Signal(1, lambda tt: np.array([obj(tt)]), (S, w0, L))
    if isinstance(obj, VectorReference):
        if obj.dim != dim:
            raise ControlInputError(
                f"{name} has {obj.dim} components but must have {dim} (one per {per})."
            )
        return _Signal(dim, obj, obj.exosystem())
    refuse_system_signal(obj, name)
    if callable(obj):
        call, shape = f"{name}(t)", f"{dim} number(s) (shape ({dim},), e.g. return {[0.0] * dim})"

        def value(tt, f=obj):
            raw = f(tt)
            try:                       # floats of the right size pass; the rest is checked
                v = np.asarray(raw)
                fine = v.dtype.kind == "f" and v.size == dim and (
                    type(raw) is np.ndarray or not holds_text(raw))   # [4.0, True] is not 4, 1
            except ValueError:                           # a ragged list: named by _sample
                fine = False
            if not fine:                # None, text, True/False, complex, a wrong size, ints
                v = _sample(raw, call, tt, shape)
                if v.size != dim:
                    raise ControlInputError(
                        f"{call} must return {shape} at every time of the run; at t = "
                        f"{np.max(tt):.4g} it returned shape {v.shape} ({raw!r:.60}).")
            v = v.reshape(dim)
            if not np.isfinite(v).all():                 # the solver would only say it failed
                raise ControlInputError(
                    f"{name}(t) returned NaN or infinite values at t = {np.max(tt):.4g} "
                    f"({v.tolist()!r:.60}); it must return finite numbers at every time of the "
                    "run. Check it for a division by zero or a log of a negative number.")
            return v

        try:                             # the first NaN says so now, not in the solver's step
            value(t0)
        except ControlInputError:
            raise
        except (TypeError, ValueError) as exc:           # raised inside the function
            raise ControlInputError(
                f"{name} was called as {name}(t) at t = {t0:g} and raised "
                f"{type(exc).__name__}: {exc}. It must take the time alone and return {shape}."
            ) from exc
        return _Signal(dim, value)
    # a constant
    if ndim(obj, name) == 0:
        refuse_text(obj, name)                     # x_ref=True: name x_ref, not Step's level
        if isinstance(obj, np.ndarray):            # np.array(4.0) reads as 4.0
            obj = obj.item()
    if isinstance(obj, numbers.Real) and state:       # NaN, inf, 10**400: named, not Step's
        from .references import Step
        return _signal(Step(finite_scalar(obj, name)), dim, name, state=True, t0=t0)
    _refuse_mixed_list(obj, name)
    if samples not in (None, dim) and np.shape(obj)[:1] == (samples,):
        flat = np.ndim(obj) == 1
        pad = "".join(", 0" for _ in range(dim - 1))
        use = (f"lambda tt: [np.interp(tt, t, samples){pad}]" if flat and dim > 1 else
               "lambda tt: np.interp(tt, t, samples)" if flat else
               "lambda tt: [np.interp(tt, t, col) for col in samples.T]")
        raise ControlInputError(
            f"{name} has {samples} {'values' if flat else 'rows'}, one per time of t: samples "
            f"are not taken here. Give {name} as a constant ({dim} number(s)), a Reference "
            f"(Step, Sinusoid, stack(...)) or a function of t; to follow samples, interpolate "
            f"them: {name}={use}.")
    const = as_vector(obj, name, size=dim, per=per)
    return _Signal(dim, lambda _t: const, (np.zeros((1, 1)), np.ones(1), const[:, None]))


def _spread(disturbance, columns: int):
    """A single number as that number on each of the ``columns`` columns of E, else unchanged."""
    if isinstance(disturbance, numbers.Real) or (isinstance(disturbance, np.ndarray)
                                                 and disturbance.ndim == 0):
        return np.full(columns, finite_scalar(disturbance, "disturbance"))
    return disturbance


# --------------------------------------------------------------------------- simulators
@explains_bad_calls
def simulate_lti(A, B, x0, t, u=None, *, blowup: float = 1e6) -> SimResult:
    """Exact response of x' = A x + B u on the grid t (matrix exponential, no ODE solver).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    x0 : array_like, shape (n,)
        State at ``t[0]``.
    t : array_like, shape (T,) or (T, 1)
        Strictly increasing sample times.
    u : None, array_like, Reference, VectorReference or callable, optional
        - None: free response.
        - array of shape (T,) (m = 1) or (T, m): samples on the grid, joined by straight lines
          (**first-order hold**). The response is exact for a piecewise-linear input with
          corners at the samples; a zero-order (staircase) input is *not* what this computes.
        - a constant: a number (m = 1) or m numbers, one per input, as a flat list, one row
          (1, m) or a column (m, 1) (a column cannot be samples: those have m columns); exact.
        - :class:`~ctrlnb.references.Step`, :class:`~ctrlnb.references.Sinusoid` or a sum of
          them (m = 1), or a ``stack(...)`` of m of them: exact, through the exosystem.
        - a callable ``u(t) -> (m,)``: sampled on the grid, then first-order hold.
    blowup : float, optional
        Stop (``diverged=True``) once any |x_i| exceeds this (default 1e6), or when the matrix
        exponential of one step overflows (an unstable system over a long step); ``message``
        says which.

    Returns
    -------
    SimResult
        ``x`` (T, n) and ``u`` (T, m), the input on the grid.

    Raises
    ------
    ControlInputError
        If the shapes disagree, t is not increasing, u has a number of samples other
        than t's or is a python-control system, or x0 is already beyond ``blowup``.

    Notes
    -----
    On a uniform grid one ``expm`` is computed and reused. The first-order hold uses the
    augmented exponential ``expm([[A, B, 0], [0, 0, I], [0, 0, 0]] h)``; a Step/Sinusoid input
    the autonomous system ``[[A, B L], [0, S]]`` of plant and exosystem.

    For samples on a uniform grid this is what ``control.forced_response`` computes (the tests
    compare the two). This function also takes an uneven grid, which python-control 0.10
    refuses for a continuous system, the exact Step/Sinusoid inputs, and stops at ``blowup``.

    Examples
    --------
    The double integrator under a unit step input: x1 = t^2 / 2.

    >>> import numpy as np
    >>> from ctrlnb import simulate_lti
    >>> from ctrlnb.references import Step
    >>> res = simulate_lti([[0, 1], [0, 0]], [0, 1], [0, 0], [0.0, 1.0, 2.0], u=Step(1.0))
    >>> print(np.round(res.x[:, 0], 6))
    [0.  0.5 2. ]
    >>> res.u.shape
    (3, 1)
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    x0 = as_vector(x0, "x0", size=n)
    t = _time_grid(t)
    blowup = _check_blowup(x0, blowup)
    T = t.size

    grid_input = None
    if u is not None and not isinstance(u, (Reference, VectorReference)) and not callable(u):
        ndim(u, "u")
        try:
            arr = _numbers(u) if not isinstance(u, numbers.Real) else None
        except (TypeError, ValueError):
            raise ControlInputError(
                f"u must be None, a number, an array of samples (one row per time), a "
                f"Reference such as Step(1.0), or a function u(t); got {u!r:.60}. For one "
                "signal per input use ctrlnb.references.stack(...).") from None
        if arr is not None and arr.ndim == 2 and (
                (arr.shape == (1, m) and T != 1) or (arr.shape == (m, 1) and m > 1)):
            u = arr = arr.ravel()   # a constant written as one row or as a column, as x0 may be
        if arr is not None and arr.ndim == 1 and arr.size == T and m > 1 and T != m:
            raise ControlInputError(
                f"u of shape ({T},) is one input sample per time, but B has {m} inputs: give "
                f"shape ({T}, {m}), one column per input (np.column_stack([u1, u2, ...])).")
        if arr is not None and ((arr.ndim == 1 and arr.size not in (T, m)) or (
                arr.ndim == 2 and arr.shape[0] != T and arr.shape != (m, 1))):
            rows = f"({T},) or ({T}, {m})" if m == 1 else f"({T}, {m})"
            turned = (f" It looks transposed: pass u.T (shape ({T}, {arr.shape[0]}))."
                      if arr.ndim == 2 and arr.shape[1] == T else "")
            raise ControlInputError(
                f"u has {arr.shape[0]} samples (rows) but t has {T} times. Give one row per "
                f"time, shape {rows}, or a constant (one number per input, {m} here), a "
                f"Reference such as Step(1.0), or a function u(t).{turned}")
        if arr is not None and arr.ndim >= 1 and arr.shape[0] == T and (arr.ndim == 2 or m == 1):
            grid_input = as_matrix(arr, "u", rows=T, cols=m, column=True,
                                       rows_of="one per time sample")
    if callable(u) and not isinstance(u, (Reference, VectorReference)):
        sig = _signal(u, m, "u", state=False, t0=t[0])
        grid_input = sig.values(t)

    if grid_input is not None:
        if not np.all(np.isfinite(grid_input)):
            raise ControlInputError(
                "u contains NaN or infinite values; every sample must be finite."
            )
        M = np.zeros((n + 2 * m, n + 2 * m))
        M[:n, :n] = A
        M[:n, n:n + m] = B
        M[n:n + m, n + m:] = np.eye(m)
        Z, status = _propagate(M, x0, t, n, blowup, inputs=grid_input)
        X, U = Z[:, :n], grid_input[:Z.shape[0]]
    else:
        sig = _signal(u, m, "u", state=False, t0=t[0])
        S, w0, L = sig.exo_at(t[0])
        q = S.shape[0]
        M = np.zeros((n + q, n + q))
        M[:n, :n] = A
        M[:n, n:] = B @ L
        M[n:, n:] = S
        Z, status = _propagate(M, np.concatenate([x0, w0]), t, n, blowup)
        X, U = Z[:, :n], Z[:, n:] @ L.T
    k = X.shape[0]
    return SimResult(t[:k], X, U, status is not None,
                     _stop_message(t, k, blowup, status, A, "A"))


@explains_bad_calls
def simulate_nonlinear(f, x0, t, max_step=None, blowup: float = 1e6, method: str = "RK45",
                       rtol: float = 1e-8, atol: float = 1e-10, *,
                       max_wall_time: float = MAX_WALL_TIME) -> SimResult:
    """Integrate x' = f(t, x) on the grid t with scipy's solvers, stopping early when it blows up.

    Parameters
    ----------
    f : callable
        ``f(t, x) -> (n,)``, the right-hand side: time first, as for ``solve_ivp`` (odeint's
        ``f(x, t)`` is refused with that hint). What it returns is checked at every call:
        None, text, complex values or another number of entries raise ControlInputError
        with the time. NaN or inf from ``f`` later in the run ends it (``diverged``), with a
        message naming the time and the state.
    x0 : array_like, shape (n,)
        State at ``t[0]``.
    t : array_like, shape (T,) or (T, 1)
        Strictly increasing output times (the solution is reported exactly there).
    max_step : float, optional
        Largest solver step. Default: the typical (median) spacing of ``t`` (on a uniform grid,
        its step), so that the solver does not step over a feature of an input that the grid
        samples, such as a short pulse. A median, not the smallest spacing: one close pair of
        samples, or a logarithmic grid, would otherwise make every step tiny and a simple run
        crawl. To resolve a feature narrower than the grid's spacing, pass ``max_step``.
    blowup : float, optional
        Stop once any |x_i| exceeds this (default 1e6): an unstable closed loop ends in a fraction
        of a second instead of overflowing.
    method : str, optional
        "RK45" (default), "RK23", "DOP853", "Radau", "BDF" or "LSODA" (use "Radau" or "BDF" for
        stiff systems, e.g. very large gains).
    rtol, atol : float, optional
        Solver tolerances (default 1e-8 and 1e-10, much tighter than solve_ivp's defaults).
    max_wall_time : float, optional
        Give up after this many seconds of computing (default 20); ``diverged`` is then True.

    Returns
    -------
    SimResult
        ``x`` (T', n) with T' <= T; ``u`` has shape (T', 0). If the run stopped early,
        ``diverged`` is True and ``message`` says at what time and why.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import simulate_nonlinear
    >>> t = np.linspace(0, 1, 3)
    >>> res = simulate_nonlinear(lambda t, x: -x, [1.0], t)
    >>> print(np.round(res.x[:, 0], 6))
    [1.       0.606531 0.367879]
    >>> bad = simulate_nonlinear(lambda t, x: x ** 2, [1.0], np.linspace(0, 2, 21))
    >>> bad.diverged, bool(bad.t[-1] < 1.0)
    (True, True)
    """
    return _simulate_nonlinear(f, x0, t, max_step, blowup, method, rtol, atol, max_wall_time)


def _simulate_nonlinear(f, x0, t, max_step=None, blowup: float = 1e6, method: str = "RK45",
                        rtol: float = 1e-8, atol: float = 1e-10,
                        max_wall_time: float = MAX_WALL_TIME,
                        stiff_advice: str | None = None) -> SimResult:
    """:func:`simulate_nonlinear`, whose run, if it fails or takes too long on a stiff system,
    advises ``stiff_advice`` (default: another solver, :func:`_stiff_advice`). A caller with
    no solver option of its own (``simulate_antiwindup``) names what to change instead."""
    if is_lti_system(f):
        raise ControlInputError(
            f"f must be a function f(t, x) returning x'; got a python-control system "
            f"({type(f).__name__}). For a linear system use ctrlnb.simulate_lti(sys.A, sys.B, "
            "x0, t, u=...), or write f = lambda t, x: sys.A @ x.")
    if not callable(f):
        raise ControlInputError(
            f"f must be a function f(t, x) returning x'; got {type(f).__name__}."
        )
    x0 = as_vector(x0, "x0")
    t = _time_grid(t)
    blowup = _check_blowup(x0, blowup)
    max_wall_time = positive_scalar(max_wall_time, "max_wall_time")
    if not isinstance(method, str) or method not in _SOLVERS:
        raise ControlInputError(f"method must be one of {sorted(_SOLVERS)}; got {method!r}.")
    rtol, atol = _tolerances(rtol, atol)
    if max_step is not None:
        max_step = positive_scalar(max_step, "max_step")
    n = x0.size
    shape = f"{n} derivative(s) (shape ({n},))"
    _first_derivative(f, t[0], x0, shape)

    def fun(tt, x):
        # (a True among floats is 1.0 to numpy before any check: only the first call sees it)
        raw = f(tt, x)
        try:                           # n float64s pass as they are; the rest is checked
            dx = np.asarray(raw)
            if dx.dtype is _FLOAT64:
                if dx.shape == (n,):
                    return dx
                if dx.size == n:                         # a column (n, 1)
                    return dx.reshape(n)
        except ValueError:                               # a ragged list: named by _sample
            pass
        return _derivative(raw, tt, n, shape)

    return _integrate(fun, x0, t, max_step, blowup, method, rtol, atol, max_wall_time,
                      source="f(t, x)", kind="nonlinear", stiff_advice=stiff_advice)


def _first_derivative(f, t0, x0: np.ndarray, shape: str) -> np.ndarray:
    """f(t0, x0), checked: a call that raises, None, text, complex, NaN or a wrong shape is a
    ControlInputError, with the argument order's hint where f looks written as f(x, t)."""
    n = x0.size
    try:
        raw = f(t0, x0)
    except ControlInputError:
        raise
    except Exception as exc:                 # noqa: BLE001 (whatever it is, f(t, x) failed)
        swapped = _takes_state_first(f, t0, x0)
        raise ControlInputError(
            f"f(t, x) raised {type(exc).__name__} when called at t = {t0:g} with x = x0 "
            f"({str(exc).rstrip('.')}). " + (
                f"Called as f(x, t) it returns {n} number(s): f is written in odeint's order. "
                if swapped else "") + _ORDER_HINT + (
                "" if swapped else " If the order is right, the error is inside f (its "
                "traceback is shown above).")) from exc
    try:
        first = _sample(raw, "f(t, x)", t0, shape)
    except ControlInputError as err:
        if _takes_state_first(f, t0, x0):
            raise ControlInputError(f"{err} {_ORDER_HINT}") from None
        raise
    if first.shape in ((n,), (n, 1)) and not np.all(np.isfinite(first)):
        raise ControlInputError(f"f(t, x) returned NaN or infinite values at t = {t0:g}: "
                                f"{first.ravel().tolist()}; check the function for a division "
                                "by zero.")
    if first.shape not in ((n,), (n, 1)):
        raise ControlInputError(
            f"f(t, x) must return {shape} for a state of {n} entries; it returned shape "
            f"{first.shape}." + (f" {_ORDER_HINT}" if _takes_state_first(f, t0, x0) else ""))
    return first


def _derivative(raw, tt, n: int, shape: str) -> np.ndarray:
    """What f returned at ``tt`` mid-run that is not n floats, as n floats (integers), or a
    ControlInputError naming the time and what f returned."""
    dx = _sample(raw, "f(t, x)", tt, shape)
    if dx.size != n:
        raise ControlInputError(
            f"f(t, x) must return {shape} at every time of the run; at t = {np.max(tt):.4g} "
            f"it returned shape {dx.shape} ({raw!r:.60}).")
    return dx.reshape(n)


class _NotFinite(Exception):
    """Raised by :func:`_first_not_finite`'s probe at the first non-finite derivative."""


def _stiff_advice(method: str) -> str:
    """What a run that failed or took too long with ``method`` suggests for a stiff system:
    an implicit solver, another one if it already used one, or looser tolerances."""
    others = {"Radau": "'BDF' or 'LSODA'", "BDF": "'LSODA' or 'Radau'", "LSODA": "'Radau' or 'BDF'"}
    if method in others:
        return f"try method={others[method]}, or looser rtol and atol"
    return "try method='Radau'"


def _raised_inside(exc: BaseException, fun) -> bool:
    """Whether ``exc`` was raised while ``fun`` ran (its frame is on the traceback), not by
    the solver's own code after ``fun`` returned."""
    code = getattr(fun, "__code__", None)
    if code is None:                    # (a partial, a callable object: raise, to be safe)
        return True
    return any(frame.f_code is code for frame, _ in traceback.walk_tb(exc.__traceback__))


#: Steps in a row that leave the solver's time where it was: the run has stalled.
_STALLED_STEPS = 50


def _first_not_finite(fun, method: str, t0: float, y0: np.ndarray, t_end: float, max_step: float,
                      rtol: float, atol: float, steps: int = 200):
    """Where ``fun`` first returns NaN or inf for a finite state, found by stepping a fresh
    solver from the last good point (t0, y0) with a checking copy of ``fun``: (t, x, f) or None.

    Only a run that has already stopped calls it, so the per-call check costs a normal run
    nothing: NaN from f makes the solver's error estimate NaN, every step is refused, and the
    run ends as "required step size is less than spacing between numbers", which names
    neither f nor the time.
    """
    def probe(tt, x):
        dx = fun(tt, x)
        if np.all(np.isfinite(x)) and not np.all(np.isfinite(dx)):
            raise _NotFinite(float(tt), np.array(x, dtype=float), np.array(dx, dtype=float))
        return dx

    try:
        solver = _SOLVERS[method](probe, t0, y0, t_end, max_step=max_step, rtol=rtol, atol=atol)
        for _ in range(steps):
            solver.step()
            if solver.status != "running":
                break
    except _NotFinite as found:
        return found.args
    except Exception:                    # noqa: BLE001 (a diagnosis only: keep the run's message)
        return None
    return None


def _not_finite_message(source: str, found, method: str, kept: int, total: int) -> str:
    tt, x, dx = found
    check = ("Check the function for a division by zero, or a square root or logarithm of a "
             "negative number, near that state.")
    if np.max(np.abs(x)) > _HUGE_STATE:       # f overflowed because the state is enormous
        check = ("The state itself is enormous there: the system probably grows without "
                 "bound (is unstable). A smaller blowup stops such a run earlier.")
    return (f"{source} returned NaN or infinite values at t = {tt:.4g} s (for x = "
            f"{np.array2string(x, precision=4)}, it returned {np.array2string(dx, precision=4)}), "
            f"so the {method} solver could not go on: {kept} of {total} samples returned. "
            f"{check}")


#: A state beyond this, where f returned inf, overflowed f's arithmetic (1e200 squared).
_HUGE_STATE = 1e150


def _integrate(fun, x0: np.ndarray, t: np.ndarray, max_step, blowup: float, method: str,
               rtol: float, atol: float, max_wall_time: float, source: str | None = None,
               matrix: np.ndarray | None = None, kind: str = "linear",
               stiff_advice: str | None = None) -> SimResult:
    """x' = fun(t, x) on the checked grid ``t`` (the loop of :func:`simulate_nonlinear`).

    ``fun`` returns n floats (shape (n,)); its caller has checked every argument. ``source``
    names the user's function behind ``fun`` ("f(t, x)"): a run that stops on a non-finite
    state or a failed step then says whether, and where, that function returned NaN or inf.
    ``matrix`` is a linear loop's A - BK, which tells a run past ``blowup`` whether it is
    unstable, and ``kind`` says what the loop is (see :func:`_blowup_hint`). A run that fails
    or takes too long advises ``stiff_advice`` for a stiff system (default: another solver).
    """
    n, T = x0.size, t.size
    advice = stiff_advice or _stiff_advice(method)
    if T == 1:
        return SimResult(t, x0[None, :].copy(), np.zeros((1, 0)))
    rtol = _rtol_floor(rtol)
    if max_step is None:                # (on a uniform grid the smallest spacing, as it was)
        spacing = np.diff(t)
        max_step = float(np.min(spacing) if _uniform_step(t) is not None else np.median(spacing))
    out = np.empty((T, n))
    out[0] = x0
    filled, diverged, message = 1, False, ""
    start = time.perf_counter()
    with np.errstate(over="ignore", invalid="ignore"):
        solver = _SOLVERS[method](fun, t[0], x0, t[-1], max_step=max_step, rtol=rtol, atol=atol)
        steps = stalled = 0
        while solver.status == "running":
            t_last, y_last = solver.t, solver.y
            try:
                status_msg = solver.step()
                failed = solver.status == "failed"
            except ValueError as exc:
                # An implicit solver's linear algebra checks its matrices (scipy's
                # check_finite): "array must not contain infs or NaNs" from a Jacobian of
                # NaN (BDF, from f's NaN by finite differences) or an overflowing state
                # (Radau, BDF, with a blowup near the largest float). An error raised inside
                # fun itself (f's own math.sqrt(-1)) is raised again, with its traceback.
                if _raised_inside(exc, fun):
                    raise
                status_msg, failed = f"scipy: {exc}", True
            steps += 1
            stalled = stalled + 1 if solver.t == t_last else 0
            if failed or stalled == _STALLED_STEPS:
                # LSODA given an infinite derivative neither fails nor advances: its step size
                # falls to 0 and it would step in place until max_wall_time
                diverged = True
                found = source and _first_not_finite(fun, method, t_last, y_last, t[-1],
                                                     max_step, rtol, atol)
                why = (f"failed near t = {solver.t:.4g} s ({status_msg})" if failed else
                       f"stopped advancing at t = {solver.t:.4g} s (its step size fell to 0: "
                       "the derivative may be unbounded near there)")
                message = (_not_finite_message(source, found, method, filled, T) if found else
                           f"The {method} solver {why}; "
                           f"{filled} of {T} samples returned. The state may be blowing up, or "
                           "f may change abruptly there; for a stiff system (very different "
                           f"time scales) {advice}.")
                break
            j = int(np.searchsorted(t, solver.t, side="right"))
            vals = solver.dense_output()(t[filled:j]).T if j > filled else np.empty((0, n))
            ok = np.all(np.isfinite(vals), axis=1) & (np.max(np.abs(vals), axis=1,
                                                             initial=0.0) <= blowup)
            y_bad = not np.all(np.isfinite(solver.y)) or np.max(np.abs(solver.y)) > blowup
            if not np.all(ok) or y_bad:
                good = int(np.argmin(ok)) if not np.all(ok) else ok.size
                out[filled:filled + good] = vals[:good]
                filled += good
                t_hit = t[filled] if filled < T and not np.all(ok) else solver.t
                diverged = True
                found = (source and not (np.all(np.isfinite(vals)) and np.all(np.isfinite(
                    solver.y))) and _first_not_finite(fun, method, t_last, y_last, t[-1],
                                                      max_step, rtol, atol))
                message = (_not_finite_message(source, found, method, filled, T) if found else
                           _diverged_message(t_hit, blowup, filled, T, _blowup_hint(
                               matrix, "A - BK", blowup, kind)))
                break
            out[filled:j] = vals
            filled = j
            if solver.status == "running" and time.perf_counter() - start > max_wall_time:
                diverged = True
                message = (f"The simulation took longer than max_wall_time = {max_wall_time:g} s "
                           f"and stopped at t = {solver.t:.4g} s ({filled} of {T} samples "
                           f"returned) after {steps} solver steps with max_step = {max_step:.3g} "
                           "s. If max_step is tiny next to the span of t, raise it; if the "
                           "steps are much smaller than max_step, the system is stiff (very "
                           "different time scales, e.g. very large gains): "
                           f"{advice}.")
                break
    return SimResult(t[:filled], out[:filled], np.zeros((filled, 0)), diverged, message)


@explains_bad_calls
def simulate_feedback(A, B, K, x0, t, x_ref=None, u_ff=None, disturbance=None, limit=None,
                      E=None, *, method: str = "auto", rtol: float = 1e-8, atol: float = 1e-10,
                      max_step=None, blowup: float = 1e6) -> SimResult:
    """Simulate the closed loop u = u_ff(t) - K (x - x_ref(t)), x' = A x + B sat(u) + E w(t).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    K : array_like, shape (m, n)
        State-feedback gain (a 1-D K is a row).
    x0 : array_like, shape (n,)
        State at ``t[0]``.
    t : array_like, shape (T,) or (T, 1)
        Strictly increasing sample times.
    x_ref : optional
        Desired state x_ref(t), shape (n,) at each t. One of: None (regulator, x_ref = 0);
        an array of n numbers (a constant set point, e.g. ``[4, 0]``); one number ``r``,
        read as ``[r, 0, ..., 0]`` (the first state's set point); a scalar reference
        (:class:`~ctrlnb.references.Step`, :class:`~ctrlnb.references.Sinusoid`, or a sum),
        meaning ``ref.state(t, n) = [r, r', ..., r^(n-1)]`` (a chain of integrators); a
        ``stack(...)`` of n numbers/references (e.g. ``stack(0, r, r.diff())`` for the
        integrator-augmented state); or a callable ``x_ref(t) -> (n,)``, checked at every
        call (None, text, True/False, complex values or a wrong length: an error with the
        time). A list that mixes references and numbers is refused: stack it.
    u_ff : optional
        Feed-forward input, m channels: None, numbers, a reference (m = 1), ``stack(...)`` or a
        callable ``u_ff(t) -> (m,)``.
    disturbance : optional
        The signal w(t) entering as ``E w``: same kinds as ``u_ff`` with E's number of columns,
        and a single number ``d`` stands for ``d`` on every column. With the default ``E = B``
        a number is a constant input disturbance, ``x' = A x + B (sat(u) + d)`` (as in
        :func:`~ctrlnb.antiwindup.simulate_antiwindup`). For the integrator of
        :func:`~ctrlnb.tracking.augment_integrator` pass the reference r here with ``E=B_ref``.
    limit : float, optional
        Actuator limit: the plant receives ``saturate(u, limit)``.
    E : array_like, shape (n, p), optional
        Disturbance input matrix (default: B, an input disturbance).
    method : str, optional
        "auto" (default): the exact matrix-exponential path when there is no ``limit`` and every
        signal is None, a constant, a Step/Sinusoid (or sum) or a ``stack`` of them; otherwise
        :func:`simulate_nonlinear` with "RK45". "exact" insists on the exact path; a solver name
        ("RK45", "Radau", ...) forces :func:`simulate_nonlinear` with that solver.
    rtol, atol, max_step, blowup :
        Passed to :func:`simulate_nonlinear` (``blowup`` also stops the exact path).

    Returns
    -------
    SimResult
        ``x`` (T, n); ``u`` (T, m), the input applied (saturated); ``u_cmd`` (T, m), the input
        commanded (equal to ``u`` without a limit). ``diverged``/``message`` as in
        :func:`simulate_nonlinear`.

    Raises
    ------
    ControlInputError
        If the shapes disagree, t is not increasing, a signal is a python-control system,
        ``method`` is not one of its names, or ``method='exact'`` is asked for a loop it
        cannot propagate exactly (a limit, or a signal that is a function of t).

    Notes
    -----
    The exact path stacks the plant and every signal's exosystem (``w' = S w``) into one
    autonomous linear system ``z' = M z`` and propagates ``z_{k+1} = expm(M h) z_k`` (one ``expm``
    on a uniform grid, one per step otherwise). It is exact up to rounding.

    Examples
    --------
    The notes' set-point example: the spring-mass-damper with K = [3, 3] and x_des = [4, 0]
    settles at x1 = 2, half the set point.

    >>> import numpy as np
    >>> from ctrlnb import simulate_feedback
    >>> t = np.linspace(0, 10, 101)
    >>> res = simulate_feedback([[0, 1], [-3, -2]], [0, 1], [3, 3], [0, 0], t, x_ref=[4, 0])
    >>> print(np.round(res.x[-1], 4))
    [2. 0.]
    >>> res.x.shape, res.u.shape, res.diverged
    ((101, 2), (101, 1), False)
    """
    A, B = state_pair(A, B)
    n, m = B.shape
    K = as_matrix(K, "K", rows=m, cols=n, rows_of="one per input", cols_of="one per state")
    x0 = as_vector(x0, "x0", size=n)
    t = _time_grid(t)
    blowup = _check_blowup(x0, blowup)
    E = B if E is None else as_matrix(E, "E", rows=n, column=True, rows_of="one per state")
    if limit is not None:
        limit = actuator_limit(limit)
    if not isinstance(method, str) or method not in ("auto", "exact", *_SOLVERS):
        raise ControlInputError(
            f"method must be 'auto', 'exact' or one of {sorted(_SOLVERS)}; got {method!r}."
        )
    rtol, atol = _tolerances(rtol, atol)
    if max_step is not None:            # checked on the exact path too, like rtol and atol
        max_step = positive_scalar(max_step, "max_step")
    r = _signal(x_ref, n, "x_ref", state=True, t0=t[0], samples=t.size)
    ff = _signal(u_ff, m, "u_ff", state=False, t0=t[0], samples=t.size)
    d = _signal(_spread(disturbance, E.shape[1]), E.shape[1], "disturbance", state=False,
                t0=t[0], per=DISTURBANCE_ENTRY, samples=t.size)
    exact_ok = limit is None and all(s.exo is not None for s in (r, ff, d))
    if method == "exact" and not exact_ok:
        raise ControlInputError(
            "method='exact' needs no limit and only constant/Step/Sinusoid signals (or sums and "
            "stacks of them); use method='auto' for saturation or callable signals."
        )

    if exact_ok and method in ("auto", "exact"):
        blocks = [s.exo_at(t[0]) for s in (r, ff, d)]
        S_big = _block_diag([b[0] for b in blocks])
        q = S_big.shape[0]
        Lr, Lf, Ld = (b[2] for b in blocks)
        # u = Lf w_f - K x + K Lr w_r ;  x' = A x + B u + E Ld w_d
        U_w = np.hstack([K @ Lr, Lf, np.zeros((m, Ld.shape[1]))])
        M = np.zeros((n + q, n + q))
        M[:n, :n] = A - B @ K
        M[:n, n:] = np.hstack([B @ K @ Lr, B @ Lf, E @ Ld])
        M[n:, n:] = S_big
        z0 = np.concatenate([x0, *(b[1] for b in blocks)])
        Z, status = _propagate(M, z0, t, n, blowup)
        X = Z[:, :n]
        U = Z[:, n:] @ U_w.T - X @ K.T
        k = X.shape[0]
        return SimResult(t[:k], X, U, status is not None,
                         _stop_message(t, k, blowup, status, M[:n, :n]), U)

    def command(tt, x):
        return ff.value1(tt) - K @ (x - r.value1(tt))

    def rhs(tt, x):
        u = command(tt, x)
        if limit is not None:
            u = np.clip(u, -limit, limit)
        return A @ x + B @ u + E @ d.value1(tt)

    solver = "RK45" if method == "auto" else method
    # rhs returns n floats and every argument is checked: simulate_nonlinear's loop, without
    # its checks of a student's f
    res = _integrate(rhs, x0, t, max_step, blowup, solver, rtol, atol, MAX_WALL_TIME,
                     matrix=A - B @ K if limit is None else None,
                     kind="linear" if limit is None else "saturated")
    tk = res.t
    U_cmd = ff.values(tk) - (res.x - r.values(tk)) @ K.T
    U = saturate(U_cmd, limit) if limit is not None else U_cmd
    return SimResult(tk, res.x, np.asarray(U).reshape(tk.size, m), res.diverged, res.message,
                     U_cmd)
