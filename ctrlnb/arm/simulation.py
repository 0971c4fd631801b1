"""Closed-loop simulation of the two-link arm under a tracking controller, fast enough for sliders.

The inner loop is one generated scalar Python function for the whole closed loop: the reference
(inlined when it is a :class:`JointSinusoid` or :class:`Quintic`, or a subclass that keeps their
``__call__``; called otherwise), the controller's law on its model, the saturation, and the arm's
forward dynamics, all from the one symbolic derivation, with common subexpressions eliminated and
``math``-module calls only (no small NumPy arrays). ``scipy.integrate.odeint`` (LSODA, little
per-call overhead) integrates it. Torques, errors and V(t) are computed afterwards, vectorised on
the output grid, with code lambdified from the same expressions.
"""

from __future__ import annotations

import inspect
import math
import numbers
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp
from scipy.integrate import ODEintWarning, odeint
from sympy.printing.pycode import PythonCodePrinter

from .._calls import explains_bad_calls
from .._validate import as_vector, ndim, positive_scalar, real_array, whole_number
from ..errors import ControlInputError, warn
from ..references import Reference
from ..simulate import _tolerances
from .controllers import Controller, _symbolic_law
from .model import PARAMETER_NAMES, TwoLinkArm, derive

__all__ = ["ArmSimResult", "simulate", "compare_under_payload", "table_markdown"]


@dataclass(frozen=True)
class ArmSimResult:
    """The outcome of :func:`simulate` (rows are the output times).

    Attributes
    ----------
    t : ndarray, shape (k,)
        Output times [s] (shorter than requested if the simulation diverged).
    q, dq : ndarray, shape (k, 2)
        Joint angles [rad] and velocities [rad/s].
    qd, dqd, ddqd : ndarray, shape (k, 2)
        The reference and its derivatives.
    e, de : ndarray, shape (k, 2)
        Tracking error e = q - q_d and its derivative.
    tau : ndarray, shape (k, 2)
        Applied torque [N m] (after saturation).
    tau_command : ndarray, shape (k, 2)
        Torque the law asked for (before saturation).
    V, Vdot : ndarray, shape (k,), or None
        Lyapunov (or storage) function and its derivative along the closed loop, where the
        controller defines one.
    z : ndarray, shape (k, 2), or None
        The PID integral state int (q_d - q) dt.
    diverged : bool
        True if the state left the bound ``blowup`` or became NaN (or the integrator failed)
        before the end.
    message : str
        What happened, in words.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    qd: np.ndarray
    dqd: np.ndarray
    ddqd: np.ndarray
    e: np.ndarray
    de: np.ndarray
    tau: np.ndarray
    tau_command: np.ndarray
    V: np.ndarray | None
    Vdot: np.ndarray | None
    z: np.ndarray | None
    diverged: bool
    message: str

    def rms_error(self) -> float:
        """Root-mean-square tracking error over time and joints [rad] (on the output grid).

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm import TwoLinkArm, Hold, computed_torque, simulate
        >>> arm = TwoLinkArm()
        >>> res = simulate(arm, computed_torque(arm, 100, 20), Hold([0.1, 0.1]),
        ...                np.linspace(0, 1, 11), [0.1, 0.1], [0, 0])
        >>> res.rms_error() < 1e-8, round(res.peak_torque(), 3)
        (True, 19.449)
        """
        return float(np.sqrt(np.mean(self.e**2)))

    def peak_error(self) -> float:
        """Largest absolute joint tracking error [rad], over time and both joints.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm import TwoLinkArm, Hold, computed_torque, simulate
        >>> arm = TwoLinkArm()
        >>> res = simulate(arm, computed_torque(arm, 100, 20), Hold([0.0, 0.0]),
        ...                np.linspace(0, 1, 11), [0.2, -0.1], [0, 0])
        >>> res.peak_error()                  # the start: the error only shrinks from there
        0.2
        """
        return float(np.max(np.abs(self.e)))

    def peak_torque(self) -> float:
        """Largest absolute applied joint torque [N m] (after saturation), over time and joints.

        Examples
        --------
        >>> import numpy as np
        >>> from ctrlnb.arm import TwoLinkArm, Hold, computed_torque, simulate
        >>> arm = TwoLinkArm()
        >>> ctl = computed_torque(arm, 100, 20, limit=[5, 5])
        >>> res = simulate(arm, ctl, Hold([0.0, 0.0]), np.linspace(0, 1, 11), [0.2, -0.1],
        ...                [0, 0])
        >>> res.peak_torque() <= 5.0, bool(res.tau_command.max() > 5.0)
        (True, True)
        """
        return float(np.max(np.abs(self.tau)))


def _scalar_reference(reference):
    """Wrap a plain callable reference to return six Python numbers.

    Each call is checked by :func:`_reference_rows`: a misbehaving reference is named with
    the time and what it returned, not an unpacking error in the generated code.
    ``slow.not_finite`` lists the first time the reference returned NaN or an infinity: the
    integrator calls it between the output times too, where nothing else would see it.
    """
    def slow(t):
        qd, dqd, ddqd = _reference_rows(reference(t), t, reference)
        values = (*qd.tolist(), *dqd.tolist(), *ddqd.tolist())
        if not slow.not_finite and not all(map(math.isfinite, values)):
            slow.not_finite.append(t)
        return values
    slow.not_finite = []
    return slow


def _inline_form(reference):
    """The class whose ``_symbolic_form`` gives ``reference``'s numbers, or None (call it).

    A subclass that overrides ``__call__`` (or a method it uses, such as ``Quintic._profile``)
    but inherits ``_symbolic_form`` computes other numbers than that formula: it is called.
    """
    cls = type(reference)
    owner = next((k for k in cls.__mro__ if "_symbolic_form" in vars(k)), None)
    if owner is None:
        return None
    numeric = [n for n, v in vars(owner).items()
               if inspect.isfunction(v) and (n == "__call__" or not n.startswith("__"))]
    return owner if all(getattr(cls, n) is getattr(owner, n) for n in numeric) else None


def _grid_reference(reference, t):
    """The reference's (qd, dqd, ddqd) on the grid ``t``, each of shape (len(t), 2).

    One call on the whole grid when it answers with one row per time; otherwise one call per
    time. With two times a (2, 2) answer may hold a row per joint as well as a row per time,
    so a two-point grid is always called per time.
    """
    if t.size != 2:
        try:
            out = reference(t)
            arrays = [np.asarray(a) for a in out]
            if len(arrays) == 3 and all(a.shape == (len(t), 2) and a.dtype.kind in "fi"
                                        for a in arrays):     # else per time: checked, named
                return [np.asarray(a, dtype=float) for a in arrays]
        except (TypeError, ValueError):
            pass
    rows = [_reference_rows(reference(ti), ti, reference) for ti in t]
    return [np.array([r[k] for r in rows]) for k in range(3)]


def _reference_rows(out, t, reference):
    """``out``, what ``reference`` returned at time ``t``, as (qd, dqd, ddqd): three vectors of
    2 floats or integers pass a quick check as they are (cheaper than concatenating them);
    anything else (None, six numbers, three scalars, text, True/False alone or complex values)
    goes through :func:`_reference_values`, which converts or names it. (A True among numbers
    is 1 to numpy before the quick check: only the first call, checked in full, refuses it.)

    >>> import numpy as np
    >>> from ctrlnb.arm.simulation import _reference_rows
    >>> [v.tolist() for v in _reference_rows(([0.1, 0.2], [0, 0], np.zeros(2)), 1.0, None)]
    [[0.1, 0.2], [0, 0], [0.0, 0.0]]
    >>> _reference_rows([0.0] * 6, 1.5, None)
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: reference(t) must return three joint vectors ... t = 1.5. ...
    """
    try:
        qd, dqd, ddqd = out
        qd, dqd, ddqd = np.asarray(qd), np.asarray(dqd), np.asarray(ddqd)
        if (qd.shape == dqd.shape == ddqd.shape == (2,) and qd.dtype.kind in "fi"
                and dqd.dtype.kind in "fi" and ddqd.dtype.kind in "fi"):
            return qd, dqd, ddqd
    except (TypeError, ValueError):
        pass
    return _reference_values(out, t, reference)


def _shape(value):
    """``np.shape(value)``, or "ragged" for nested lists of different lengths."""
    try:
        return np.shape(value)
    except ValueError:
        return "ragged"


def _reference_values(out, t, reference) -> list[np.ndarray]:
    """``out``, what ``reference`` returned at time ``t``, as (qd, dqd, ddqd), three float
    vectors of 2, or ControlInputError naming the time and what came back (at the first time
    of the run, and then whenever the simulator's quick check of a call does not pass)."""
    at = f"t = {t:.4g}"
    if out is None:
        raise ControlInputError(
            f"reference(t) returned None (no numbers) at {at}; it must return three joint "
            "vectors (qd, dqd, ddqd), each of 2 numbers, at every time of the run. Check that "
            "every branch of the function ends in a return.")
    values = None
    if (isinstance(out, tuple | list) or np.ndim(out) == 2) and len(out) == 3:
        try:
            values = [real_array(a, name) for a, name in zip(out, ("qd", "dqd", "ddqd"),
                                                             strict=True)]
        except ControlInputError as err:
            raise ControlInputError(
                f"reference(t) must return real numbers (qd, dqd, ddqd); at {at}, {err} "
                "Return floats, without quotes, True/False or complex parts, e.g. "
                "np.array([0.0, 1.0]).") from None
    if values is None or any(v.shape != (2,) for v in values):
        listed = isinstance(out, (tuple, list))
        item_shapes = [_shape(a) for a in out] if listed else []
        scalars = listed and all(shape == () for shape in item_shapes)
        shown = " ".join(repr(out).split())[:60]           # an array's repr on one line
        shapes = (f"{len(out)} numbers ({shown})" if scalars else
                  f"{len(out)} item(s) of shapes {item_shapes} ({shown})"
                  if listed else f"a {type(out).__name__}")
        hint = (f" {type(reference).__name__} is a state-space reference (one signal r(t)); "
                "the arm needs one per joint: ctrlnb.arm.JointSinusoid(amplitude, omega, "
                "offset=..., phase=...), Quintic(...) or Hold(q)."
                if isinstance(reference, Reference)
                else " Try ctrlnb.arm.JointSinusoid() or Quintic(...).")
        if scalars and len(out) == 6:                    # six numbers in a row
            hint = (" Group the six numbers by joint vector: return (out[:2], out[2:4], "
                    "out[4:]), i.e. ([qd1, qd2], [dqd1, dqd2], [ddqd1, ddqd2]).")
        elif scalars and len(out) == 3:                  # one number each: not per joint
            hint = (" Each of qd, dqd and ddqd has one number per joint, e.g. return "
                    "(np.array([q1, q2]), np.zeros(2), np.zeros(2)).")
        raise ControlInputError(
            "reference(t) must return three joint vectors (qd, dqd, ddqd), each of 2 numbers, "
            f"at every time of the run; got {shapes} at {at}.{hint}")
    return values


def _check_reference(reference, t0):
    if isinstance(reference, type):          # JointSinusoid, not JointSinusoid()
        raise ControlInputError(
            f"reference is the class {reference.__name__}, not a reference made from it; call "
            f"it: {reference.__name__}() (or with its arguments, e.g. amplitude=[0.8, 0.5]).")
    if not callable(reference):
        raise ControlInputError(
            f"reference must be a callable ref(t) -> (qd, dqd, ddqd); got "
            f"{type(reference).__name__}. Try ctrlnb.arm.JointSinusoid() or Quintic(...).")
    values = _reference_values(reference(t0), t0, reference)
    if not all(np.all(np.isfinite(v)) for v in values):
        raise ControlInputError(
            f"reference(t) returned NaN or infinite values at t = {t0:g}: "
            f"{[v.tolist() for v in values]}; it must return finite angles, rates and "
            "accelerations.")


class _Printer(PythonCodePrinter):
    """sympy's Python code printer, with the square of a name as a product, ``(x*x)``, which
    CPython computes in about a quarter of the time of ``x**2`` (in parentheses, since the
    printer places it as a power: ``a/b**2`` becomes ``a/(b*b)``).

    >>> import sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> _Printer().doprint(a / b**2 + b**2 + b**3)
    'a/(b*b) + b**3 + (b*b)'
    """

    def _print_Pow(self, expr, rational=False):
        if expr.exp == 2 and expr.base.is_Symbol:
            name = self._print(expr.base)
            return f"({name}*{name})"
        return super()._print_Pow(expr, rational=rational)


@cache
def _closed_loop_code(kind, limited, integral, reference_form=None, zeros=frozenset()):
    """Generate the closed-loop right-hand side x' = f(x, t) as scalar Python source.

    The law's sympy expression (on the model's parameters), saturated, feeds the arm's forward
    dynamics q'' = M^-1 (tau - C q' - N) (on a second set of parameter symbols, so model and arm
    can differ), all from the one derivation. Common subexpressions are eliminated as
    ``lambdify(..., cse=True)`` does, and printed with sympy's Python code printer into
    ``math``-module code, with two differences for speed: the subexpressions that depend only
    on constants (gains, parameters, limits) are evaluated once per simulation in ``make``, not
    on every call; and the saturation is a line of code ``tau = min(max(tau, -limit), limit)``
    between the law and the dynamics rather than a sympy ``Min``/``Max`` around the law.

    Returns ``make(ref, bound, *gains, *model_params, *arm_params[, limit1, limit2]
    [, *reference_params]) -> rhs`` with ``rhs(x, t)`` for ``odeint``: x = (q1, q2, dq1, dq2[,
    z1, z2]), ``ref(t)`` the six reference values. ``rhs`` writes x' into one array of its own
    and returns it, so the next call overwrites it (odeint copies it at once; returning a new
    list, which odeint converts to an array, cost about 0.1 µs more per call). The state is
    frozen (``rhs`` returns a shared list of zeros) once q1^2 + q2^2 + dq1^2 + dq2^2 is not
    below ``bound`` (or is NaN). With ``reference_form`` (a reference class with
    ``_symbolic_form``) the reference's expressions are inlined into the code (its parameters
    become constants) and ``ref`` is not called. ``zeros`` names the gain entries that are
    exactly 0 (``Kp_12``, ``Kp_21`` of a diagonal Kp): the law is generated with 0 in their
    place (they are still arguments of ``make``).
    """
    tau, args = _symbolic_law(kind, zeros)
    sym = derive()
    state, z, reference = args[:4], args[4:6], args[6:12]
    if not integral:
        tau = tau.xreplace({zi: sp.S.Zero for zi in z})
    params = [sym.params[p] for p in PARAMETER_NAMES]
    plant = [sp.Symbol(f"{p}_arm", positive=True) for p in PARAMETER_NAMES]
    M, C, N = (X.xreplace(dict(zip(params, plant, strict=True))) for X in (sym.M, sym.C, sym.N))
    limits = list(sp.symbols("limit1 limit2", positive=True)) if limited else []
    applied = sp.symbols("_tau1 _tau2", real=True)        # the torque after saturation
    rhs = sp.Matrix(applied) - C * sp.Matrix(sym.dq) - N
    det = M[0, 0] * M[1, 1] - M[0, 1] ** 2
    ddq = [(M[1, 1] * rhs[0] - M[0, 1] * rhs[1]) / det,
           (M[0, 0] * rhs[1] - M[0, 1] * rhs[0]) / det]
    outputs = list(tau) + ddq + ([reference[0] - state[0], reference[1] - state[1]]
                                 if integral else [])
    consts = list(args[12:]) + plant + limits
    if reference_form is not None:
        exprs, ref_params = reference_form._symbolic_form(sp.Symbol("_t", real=True))
        outputs = [sp.sympify(o).xreplace(dict(zip(reference, exprs, strict=True)))
                   for o in outputs]
        consts += ref_params
    replacements, reduced = sp.cse(outputs, symbols=sp.numbered_symbols("_x"))
    known, after_tau = set(consts), set(applied)
    outer, inner, late = [], [], []
    for s_, expr in replacements:
        if expr.free_symbols <= known:
            outer.append((s_, expr))
            known.add(s_)
        elif expr.free_symbols & after_tau:         # needs the saturated torque: after it
            late.append((s_, expr))
            after_tau.add(s_)
        else:
            inner.append((s_, expr))

    # the constant parts of the rest (a sum of parameters, a squared frequency, a product of
    # gains) are evaluated once in make too, not on every call: cse only shares what repeats
    fresh = sp.numbered_symbols("_k")

    def hoist(expr):
        if expr.is_Atom:
            return expr
        if expr.free_symbols <= known:
            name = next(fresh)
            outer.append((name, expr))
            known.add(name)
            return name
        if isinstance(expr, (sp.Add, sp.Mul)):
            fixed = [a for a in expr.args if a.free_symbols <= known and not a.is_Number]
            rest = [hoist(a) for a in expr.args if a not in fixed]
            if len(fixed) > 1 or (fixed and not fixed[0].is_Atom):
                rest.append(hoist(expr.func(*fixed)))
            else:
                rest += fixed
            return expr.func(*rest)
        return expr.func(*(hoist(a) for a in expr.args))

    inner = [(s_, hoist(e)) for s_, e in inner]
    late = [(s_, hoist(e)) for s_, e in late]
    reduced = [hoist(sp.sympify(e)) for e in reduced]

    def code(expr):
        return _Printer({"fully_qualified_modules": False}).doprint(expr)

    x = [str(v) for v in list(state) + (list(z) if integral else [])]
    lines = [f"def make(_ref, _bound, {', '.join(map(str, consts))}):",
             f"    _frozen = [0.0] * {len(x)}"]
    lines += [f"    {s_} = {code(e)}" for s_, e in outer]
    lines += [f"    _out = _empty({len(x)})",
              "    def rhs(_state, _t):",
              f"        {', '.join(x)}, = _state.tolist()",
              "        if not q1 * q1 + q2 * q2 + dq1 * dq1 + dq2 * dq2 < _bound:",
              "            return _frozen"]
    if reference_form is None:
        lines.append(f"        {', '.join(map(str, reference))} = _ref(_t)")
    lines += [f"        {s_} = {code(e)}" for s_, e in inner]
    for i in range(2):
        value = code(reduced[i])
        if limited:
            value = f"min(max({value}, -limit{i + 1}), limit{i + 1})"
        lines.append(f"        _tau{i + 1} = {value}")
    lines += [f"        {s_} = {code(e)}" for s_, e in late]
    derivatives = ["dq1", "dq2"] + [code(e) for e in reduced[2:]]
    lines += [f"        {', '.join(f'_out[{i}]' for i in range(len(x)))} = "
              f"{', '.join(derivatives)}",
              "        return _out",
              "    return rhs"]
    namespace = {"cos": math.cos, "sin": math.sin, "min": min, "max": max, "_empty": np.empty}
    exec(compile("\n".join(lines), f"<ctrlnb.arm closed loop {kind}>", "exec"), namespace)
    return namespace["make"]


def _closed_loop(arm, controller, reference, blowup):
    """The closed-loop right-hand side x' = f(x, t) for odeint (generated scalar code).

    ``rhs.reference_not_finite`` lists the first time a called reference returned NaN or an
    infinity (empty if it never did, or if the reference is inlined).
    """
    limited = controller.limit is not None
    form = _inline_form(reference)
    make = _closed_loop_code(controller.kind, limited, controller.n_states == 2, form,
                             controller._zero_gains)
    consts = controller._args + arm.params + (controller.limit if limited else ())
    bound = float(blowup) * float(blowup)
    if form is not None:
        rhs = make(None, bound, *consts, *reference._values)
        rhs.reference_not_finite = []        # an inlined reference has finite parameters
        return rhs
    slow = _scalar_reference(reference)
    rhs = make(slow, bound, *consts)
    rhs.reference_not_finite = slow.not_finite
    return rhs


def _divergence_message(t, n, size, blowup, solver, reference_not_finite):
    """Why the run stopped at output row ``n`` (``size`` = |(q, q')| there; ``solver`` the
    integrator's message if it gave up there, else None): the reference or the state became
    NaN, the state left the bound, or the integrator failed."""
    where = f"results stop at t = {t[n - 1]:g} s."
    gains = "Try smaller gains, a smaller reference or a larger torque limit."
    if reference_not_finite and (solver or not np.isfinite(size)):
        return (f"diverged: the reference returned NaN or infinite values at t = "
                f"{reference_not_finite[0]:g} s, so the state stopped being finite; {where} "
                "Check the reference function near that time.")
    if solver:
        advice = ("Try larger tolerances, e.g. the defaults rtol=1e-8, atol=1e-10."
                  if "tolerances too small" in solver
                  else gains)
        return (f"diverged: the integrator failed ({solver}) near t = {t[n]:g} s; {where} "
                f"{advice}")
    if np.isnan(size):
        return (f"diverged: the state became NaN (not a number) near t = {t[n]:g} s without "
                f"|(q, q')| exceeding blowup = {blowup:g}; {where} A term of the closed loop "
                "was not finite: check for gains, a reference or a blowup so large that the "
                "torques overflow.")
    return f"diverged: |(q, q')| exceeded {blowup:g} near t = {t[n]:g} s; {where} {gains}"


def _warn_units(t, q0, qd) -> None:
    """Warn about the two MATLAB habits that run without error but mislead: joint angles in
    degrees (more than a full turn, 2 pi rad), and a time span [t0, tf] read as two sample
    times (a 2-point result, whose plots are straight lines and whose RMS uses 2 samples)."""
    turn = 2 * math.pi
    for name, values in (("q0", q0), ("the reference q_d(t)", qd)):
        largest = float(np.max(np.abs(values))) if np.size(values) else 0.0
        if largest > turn:
            warn(f"simulate: {name} reaches {largest:.3g} rad, more than a full turn "
                 f"(2 pi = 6.28 rad). Joint angles are in radians: if these are degrees, "
                 f"convert them, e.g. q0 = np.radians([45, 30]) or "
                 f"Quintic(np.radians([0, 0]), np.radians([90, 45])).")
            break
    if t.size == 2:
        warn(f"simulate: t has only 2 times ({t[0]:g} and {t[1]:g} s), so the result holds the "
             f"arm at those two only: its plots are straight lines and rms_error() uses 2 "
             f"samples. t is the list of output times, not a span [t0, tf] as in MATLAB's "
             f"ode45: try t = np.linspace({t[0]:g}, {t[1]:g}, 501).")


@explains_bad_calls
def simulate(arm, controller, reference, t, q0, dq0, rtol=1e-8, atol=1e-10,
             blowup=1e4) -> ArmSimResult:
    """Simulate ``arm`` under ``controller`` tracking ``reference`` on the time grid ``t``.

    Parameters
    ----------
    arm : TwoLinkArm
        The simulated ("true") arm; it may differ from ``controller.model``.
    controller : Controller
        From :func:`computed_torque`, :func:`slotine_li` or :func:`passivity_based`.
    reference : callable
        ``ref(t) -> (qd, dqd, ddqd)``, e.g. :class:`JointSinusoid` or :class:`Quintic`. A
        function of your own is checked at every call: None, another number of vectors or
        entries, text or complex values raise ControlInputError with the time.
    t : array_like, shape (k,)
        Increasing output times [s], k >= 2.
    q0, dq0 : array_like, shape (2,)
        Initial joint angles [rad] and velocities [rad/s].
    rtol, atol : float, optional
        Integrator tolerances (LSODA through ``scipy.integrate.odeint``; defaults 1e-8 and
        1e-10). A torque limit's corners cost accuracy at these defaults: a PID saturated most
        of a 5 s run with a payload came within 6e-5 rad of a run at ``rtol=1e-12``,
        ``atol=1e-13`` (unsaturated runs and saturated PD within 1e-7). Tighten them before
        quoting such a run to more than four digits.
    blowup : float, default 1e4
        The simulation counts as diverged once |(q, q')| (the Euclidean norm) exceeds this
        (below about 1e154, so that its square is a float).

    Returns
    -------
    ArmSimResult
        Trajectories, torques, tracking error, V(t) and V'(t) where defined. If the state
        diverges, the arrays stop at the last time before it did and ``diverged`` is True.

    Raises
    ------
    ControlInputError
        If t has fewer than two increasing times, q0 or dq0 is not two numbers, the
        reference or controller is not one of ctrlnb.arm's, or ``blowup`` is not a finite,
        positive number below about 1e154.

    Notes
    -----
    The PID integral z = int (q_d - q) dt is appended to the state (six states) and starts at 0.
    Torques and V are evaluated on the output grid after the integration, from the state there.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, computed_torque
    >>> from ctrlnb.arm.simulation import simulate
    >>> arm = TwoLinkArm()
    >>> ctl = computed_torque(arm, Kp=100, Kd=20)
    >>> res = simulate(arm, ctl, JointSinusoid(), np.linspace(0, 5, 501), [0.2, 0], [0, 0])
    >>> res.q.shape, res.diverged
    ((501, 2), False)
    >>> bool(np.max(np.abs(res.e[-100:])) < 1e-6)
    True
    """
    if not isinstance(arm, TwoLinkArm):
        raise ControlInputError(f"arm must be a TwoLinkArm; got {type(arm).__name__}.")
    if not isinstance(controller, Controller):
        raise ControlInputError(
            f"controller must come from computed_torque, slotine_li or passivity_based; got "
            f"{type(controller).__name__}.")
    t = as_vector(t, "t")
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ControlInputError(
            f"t must be at least two strictly increasing times; got {t.size} values"
            f"{'' if t.size < 2 else ' that are not increasing'}. "
            "Try t = np.linspace(0, 10, 1001).")
    q0, dq0 = as_vector(q0, "q0", size=2, per="joint"), as_vector(dq0, "dq0", size=2, per="joint")
    rtol, atol = _tolerances(rtol, atol)
    blowup = positive_scalar(blowup, "blowup")
    if not math.isfinite(blowup * blowup):
        raise ControlInputError(
            f"blowup = {blowup:g} is too large: the simulator compares |(q, q')|^2 with "
            "blowup^2, which must be a finite number (blowup below about 1e154). The default "
            "1e4 already marks a run that has left any physical range; try blowup=1e6.")
    # an inlined reference is ctrlnb's JointSinusoid, Quintic or Hold (or a subclass that keeps
    # their numeric methods), whose constructor checked its parameters; a called one is probed
    if _inline_form(reference) is None:
        _check_reference(reference, t[0])
    size0 = float(np.sqrt(np.sum(q0 ** 2) + np.sum(dq0 ** 2)))
    if size0 >= blowup:
        raise ControlInputError(
            f"the initial state is already at least blowup = {blowup:g} in size "
            f"(|(q0, dq0)| = {size0:.3g}); raise blowup or start closer to 0.")
    x0 = np.concatenate([q0, dq0, np.zeros(controller.n_states)])
    rhs = _closed_loop(arm, controller, reference, blowup)
    with warnings.catch_warnings():         # a failure is reported in .message instead
        warnings.simplefilter("ignore", ODEintWarning)
        x, info = odeint(rhs, x0, t, rtol=rtol, atol=atol, full_output=True, mxstep=50000)
    failed = info["message"] != "Integration successful."
    stop = t.size
    if failed:      # odeint leaves the rows after a failure unset; tcur[i] >= t[i+1] marks success
        reached = np.append(info["tcur"] >= t[1:], False)
        stop = 1 + int(np.argmin(reached))
        x[stop:] = np.nan
    size = np.sqrt(np.sum(x[:, :4] ** 2, axis=1))
    good = np.isfinite(size) & (size < blowup)
    n = t.size if good.all() else max(int(np.argmin(good)), 1)
    diverged = n < t.size
    message = f"simulated {t[0]:g} to {t[-1]:g} s"
    if diverged:
        solver = info["message"].strip() if n == stop else None
        message = _divergence_message(t, n, size[n], blowup, solver, rhs.reference_not_finite)
    t, x = t[:n], x[:n]
    q, dq = x[:, :2], x[:, 2:4]
    z = x[:, 4:6] if controller.n_states else None
    qd, dqd, ddqd = _grid_reference(reference, t)
    _warn_units(t, q0, qd)
    tau_cmd = controller._torque(q, dq, qd, dqd, ddqd, z)
    tau = controller.saturate(tau_cmd)
    V = Vdot = None
    if controller.has_lyapunov:
        ddq = arm.forward_dynamics(q, dq, tau)
        V, Vdot = controller.lyapunov(arm, q, dq, qd, dqd, ddqd, ddq)
    return ArmSimResult(t=t, q=q, dq=dq, qd=qd, dqd=dqd, ddqd=ddqd, e=q - qd, de=dq - dqd,
                        tau=tau, tau_command=tau_cmd, V=V, Vdot=Vdot, z=z,
                        diverged=diverged, message=message)


@explains_bad_calls
def compare_under_payload(arm, controllers, reference, t, q0, dq0,
                          fractions=(0.0, 0.1, 0.25, 0.5), *, rtol=1e-8, atol=1e-10,
                          blowup=1e4) -> list:
    """Simulate each controller on ``arm`` carrying an unmodelled payload (model mismatch).

    Parameters
    ----------
    arm : TwoLinkArm
        The nominal arm (the controllers' model is whatever each controller was built with).
    controllers : dict
        Label -> Controller.
    reference, t, q0, dq0 :
        As for :func:`simulate`.
    fractions : sequence of float, default (0.0, 0.1, 0.25, 0.5)
        Payload masses as fractions of ``arm.m2`` (a point mass at the tip of link 2).
    rtol : float, default 1e-8
    atol : float, default 1e-10
    blowup : float, default 1e4
        Keyword-only; passed to :func:`simulate` for every run (its defaults).

    Returns
    -------
    list of dict
        One row per (controller, fraction): ``controller``, ``payload`` (fraction of m2),
        ``rms_error``, ``peak_error`` [rad], ``peak_torque`` [N m], ``diverged``.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.arm import TwoLinkArm, JointSinusoid, computed_torque
    >>> from ctrlnb.arm.simulation import compare_under_payload
    >>> arm = TwoLinkArm()
    >>> rows = compare_under_payload(arm, {"CT": computed_torque(arm, 100, 20)}, JointSinusoid(),
    ...                              np.linspace(0, 2, 201), [0, 0], [0.5, 0.5], fractions=(0, 0.5))
    >>> [r["payload"] for r in rows], rows[0]["rms_error"] < rows[1]["rms_error"]
    ([0.0, 0.5], True)
    """
    if isinstance(controllers, Mapping) and not controllers:
        raise ControlInputError(
            "controllers is empty: give at least one, e.g. {\"PD\": computed_torque(arm, 100, "
            "20)}.")
    if not isinstance(controllers, Mapping):
        raise ControlInputError(
            "controllers must be a dict {label: controller}, e.g. {\"PD\": computed_torque(arm, "
            f"100, 20)}}; got {controllers!r:.60}.")
    if not isinstance(arm, TwoLinkArm):
        raise ControlInputError(f"arm must be a TwoLinkArm; got {type(arm).__name__}.")
    if isinstance(fractions, str | bytes) or ndim(fractions, "fractions") != 1:
        raise ControlInputError(f"fractions must be a list of payload fractions of m2, e.g. "
                                f"(0.0, 0.25, 0.5); got {fractions!r}.")
    fractions = [positive_scalar(f, "each payload fraction", allow_zero=True) for f in fractions]
    # (whole numbers up to 5, (0, 1, 2), are plausible multiples of m2; a percentage table
    # reaches 10 or more)
    if fractions and max(fractions) > 5.0 and all(f == int(f) for f in fractions):
        warn(f"compare_under_payload: fractions {[f'{f:g}' for f in fractions]} are fractions of "
             f"m2: {max(fractions):g} is a payload {max(fractions):g} times link 2's mass. If "
             f"these are percentages, divide by 100, e.g. fractions=(0, 0.1, 0.25).")
    if not fractions:
        raise ControlInputError("fractions is empty; give at least one payload fraction of m2, "
                                "e.g. (0.0, 0.5).")
    rows = []
    for label, ctl in controllers.items():
        for frac in fractions:
            true_arm = arm.with_payload(float(frac) * arm.m2)
            res = simulate(true_arm, ctl, reference, t, q0, dq0, rtol=rtol, atol=atol,
                           blowup=blowup)
            rows.append({"controller": label, "payload": float(frac),
                         "rms_error": res.rms_error(), "peak_error": res.peak_error(),
                         "peak_torque": res.peak_torque(), "diverged": res.diverged})
    return rows


@explains_bad_calls
def table_markdown(rows, digits=4) -> str:
    """Format rows of dicts (e.g. from :func:`compare_under_payload`) as a Markdown table.

    Parameters
    ----------
    rows : list of dict
        One dict per row, all with the same keys (the columns, in the first row's order).
    digits : int, default 4
        Significant digits of the numbers (1 to 17); text is shown as it is.

    Returns
    -------
    str
        The table: numbers right-aligned, text left-aligned; empty for no rows. A ``|`` in a
        key or a text cell is escaped (``\\|``; inside ``$...$`` it becomes ``\\vert``, since
        ``\\|`` is TeX's norm), and a line break becomes a space, so that neither ends the cell.

    Examples
    --------
    >>> from ctrlnb.arm.simulation import table_markdown
    >>> print(table_markdown([{"a": 1.0, "b": "x"}, {"a": 0.123456, "b": "y"}]))
    | a | b |
    | ---: | :--- |
    | 1 | x |
    | 0.1235 | y |
    """
    if isinstance(rows, Mapping) or not isinstance(rows, list | tuple) or not all(
            isinstance(r, Mapping) for r in rows):
        raise ControlInputError(f"table_markdown needs a list of dicts (e.g. the rows of "
                                f"compare_under_payload); got {rows!r:.60}.")
    digits = whole_number(digits, "digits (significant digits)", minimum=1, maximum=17)
    if not rows:
        return ""
    keys = list(rows[0])
    for i, row in enumerate(rows):
        missing, extra = [k for k in keys if k not in row], [k for k in row if k not in keys]
        if missing or extra:
            problems = ([f"lacks {missing}"] if missing else []) + (
                [f"has the extra {extra}"] if extra else [])
            raise ControlInputError(
                f"table_markdown needs the same keys in every row (the columns of rows[0]: "
                f"{keys}); rows[{i}] {' and '.join(problems)}. Give every row the same keys.")

    def number(v):          # NumPy's float32, int64 too; True/False are text
        return isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_)

    def cell(text):         # a "|" would end the cell, a line break the row
        pieces = re.split(r"(\$[^$]*\$)", " ".join(str(text).splitlines()))
        return "".join(p.replace("|", r"\vert ") if p.startswith("$") and len(p) > 1
                       else p.replace("|", "\\|") for p in pieces)    # \| in TeX is a norm

    def fmt(v):
        if not number(v):
            return cell(v)
        return f"{v:.{digits}g}" if math.isfinite(v) else str(v)

    align = ["---:" if number(rows[0][k]) else ":---" for k in keys]
    lines = ["| " + " | ".join(cell(k) for k in keys) + " |",
             "| " + " | ".join(align) + " |"]
    lines += ["| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines)
