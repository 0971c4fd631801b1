"""Integrator windup under actuator saturation, and two anti-windup fixes.

The loop is the notes' error-integrator design with a saturating actuator::

    z' = A z + B sat(u) + E w(t),    u = -K (z - z_ref(t)),    sat(u) = clip(u, -limit, limit),

where some states of ``z`` (the ``integrators``, default the first, ``e_I``) integrate the
tracking error. While the actuator is saturated the plant no longer responds to ``u``, but the
integrator keeps integrating the error: ``e_I`` *winds up*, the commanded ``u`` runs far past the
limit, and when the output finally reaches the set point the stored integral makes it overshoot.

Two standard fixes modify only the integrator states' derivative:

``"conditional"`` (conditional integration, or clamping)
    stop integrating while the actuator is saturated *and* integrating would push the command
    further into saturation: ``e_I' = 0`` if ``(u - sat(u)) * (-K_I e_I'_raw) > 0``. (The
    integration fades out over a thin band ``band * limit`` past the limit instead of switching
    off at once: the command can *slide* along the limit, and a hard switch there makes the ODE
    solver chatter; the plant input, ``sat(u)``, is the same either way.)
``"back-calculation"``
    feed the excess ``u - sat(u)`` back into the integrator,
    ``e_I' = e_I'_raw + pinv(K_I) k_aw (u - sat(u))``, so that (through ``u = -K_I e_I - ...``)
    the integrator stops running away; ``k_aw`` (1 / the tracking time constant) sets how hard
    the excess pulls it back. At a set point the actuator cannot hold, ``e_I' = 0``
    leaves the excess at ``(k_I / k_aw) (x_des - x1)`` (one input, one integrator), so the
    command settles at ``u_max`` plus that instead of ramping (14 in the notes' loop: x_des = 4,
    ``|u| <= 10``, k_I = 24, k_aw = 4).

``"none"`` is the notes' loop. Every method runs on :func:`ctrlnb.simulate.simulate_nonlinear`.

Examples
--------
>>> import numpy as np
>>> from ctrlnb import response_metrics, simulate_antiwindup
>>> from ctrlnb.antiwindup import METHODS
>>> from ctrlnb.examples import smd_with_integrator
>>> A, B = smd_with_integrator()
>>> K = [[24.0, 23.0, 7.0]]      # poles -2, -3, -4 (the notes' In [23])
>>> t = np.arange(0, 15.01, 0.1)
>>> runs = {m: simulate_antiwindup(A, B, K, [0, 0, 0], t, limit=10, x_ref=[0, 2, 0],
...                                disturbance=2.0, E=[[-1], [0], [0]], method=m)
...         for m in METHODS}
>>> [round(response_metrics(t, r.x[:, 1], 2.0).overshoot, 1) > 5 for r in runs.values()]
[True, False, False]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._calls import explains_bad_calls
from ._validate import (
    as_matrix,
    as_vector,
    finite_scalar,
    ndim,
    positive_scalar,
    refuse_system_signal,
    state_pair,
    whole_number,
)
from .errors import ControlInputError, warn
from .references import Reference, actuator_limit
from .simulate import (
    DISTURBANCE_ENTRY,
    SimResult,
    _refuse_mixed_list,
    _simulate_nonlinear,
    _spread,
    _time_grid,
)
from .simulate import _signal as _checked_signal

__all__ = ["METHODS", "ResponseMetrics", "antiwindup_dynamics",
           "simulate_antiwindup", "response_metrics"]

#: What a failed or too slow run of :func:`simulate_antiwindup` suggests for stiffness, per
#: method: it has no solver option, so the cause to change is in the loop.
_STIFF_ADVICE = {
    "none": "here most likely from a fast closed-loop pole: move the poles of A - BK closer "
            "to 0, or loosen rtol and atol",
    "conditional": "here most likely from a sharp conditional integration: raise band, or "
                   "loosen rtol and atol",
    "back-calculation": "here most likely from a fast back-calculation: lower k_aw, or loosen "
                        "rtol and atol",
}

#: The anti-windup methods :func:`simulate_antiwindup` knows.
METHODS = ("none", "conditional", "back-calculation")


@dataclass(frozen=True)
class ResponseMetrics:
    """Step-response figures of one output.

    Attributes
    ----------
    overshoot : float
        Percent beyond the target (0 if the output never passes it).
    peak : float
        The output's extreme value in the direction of the target: the largest value for a
        positive target, the most negative for a negative one.
    settling_time : float
        The first time after which ``|y - target| <= tol |target|`` holds to the end of the
        simulation; ``nan`` if it never settles within the time span.
    final_error : float
        ``y[-1] - target``.
    """

    overshoot: float
    peak: float
    settling_time: float
    final_error: float


def _signal(value, name: str, size: int, *, spread: bool = False, t0: float = 0.0):
    """A constant vector or a signal of t -> (callable giving shape (size,), constant or None).

    ``spread=True`` lets one number stand for all ``size`` channels (a disturbance, as in
    :func:`ctrlnb.simulate.simulate_feedback`); a state reference must list every state, as a
    scalar there is ambiguous. A function, a one-channel Reference or a VectorReference is
    checked as the simulators check it (:func:`ctrlnb.simulate._signal`): a function once at
    ``t0``, the run's first time, and then at every call for its shape and for NaN.
    """
    refuse_system_signal(value, name)
    if isinstance(value, Reference) and size > 1 and not spread:
        raise ControlInputError(
            f"{name} is one signal ({value!r:.40}) but it must give all {size} states: stack "
            f"one per state, e.g. {name}=ctrlnb.stack(0, Step(4.0), 0) for the notes' [e_I, x1, "
            "x2] (or the constant [0, 4, 0]).")
    per = "state" if not spread else DISTURBANCE_ENTRY
    if callable(value):
        return _checked_signal(value, size, name, state=False, t0=t0, per=per).value1, None
    if spread:
        value = _spread(value, size)
    elif size > 1 and ndim(value, name) == 0:
        raise ControlInputError(
            f"{name} must list all {size} states (a scalar is ambiguous here); got {value!r}. "
            f"For the notes' integrator loop [e_I, x1, x2] and x_des = 4: {name}=[0, 4, 0].")
    _refuse_mixed_list(value, name)                # [0, Step(1), 0]: say stack(0, Step(1), 0)
    vec = as_vector(value, name, size=size, per=per)
    return (lambda t, _v=vec: _v), vec


def _indices(integrators, n: int) -> np.ndarray:
    """The integrator states' indices: distinct whole numbers in 0..n-1 (one, or a list)."""
    listed = isinstance(integrators, list | tuple | range) or (
        isinstance(integrators, np.ndarray) and integrators.ndim == 1)
    items = list(integrators) if listed else [integrators]
    idx = []
    for i in items:
        try:
            k = whole_number(i, "integrators")
        except ControlInputError:
            k = -1
        if not 0 <= k < n:
            raise ControlInputError(
                f"integrators lists the integrator states' indices, whole numbers each in "
                f"0..{n - 1}; got {integrators!r:.60}. The notes' e_I is state 0: "
                "integrators=(0,).")
        idx.append(k)
    if not idx or len(set(idx)) < len(idx):
        raise ControlInputError(
            f"integrators must list at least one state index, each once; got {integrators!r:.60}. "
            "The notes' e_I is state 0: integrators=(0,).")
    return np.array(idx)


def _warn_if_plant_states(A, idx: np.ndarray, ref_const) -> None:
    """Warn when the states named integrators look like the plant's own: one that drives the
    other states (its column of A outside the integrators' rows is not zero), or one given a
    non-zero constant reference (the notes' e_I has 0). The anti-windup would freeze them."""
    others = np.setdiff1d(np.arange(A.shape[0]), idx)
    feeding = [int(i) for i in idx if np.any(A[others, i] != 0)]
    aimed = [] if ref_const is None else [int(i) for i in idx if ref_const[i] != 0]
    if not feeding and not aimed:
        return
    why = (f"state(s) {feeding} drive the other states (A[:, {feeding[0]}] = "
           f"{A[:, feeding[0]].tolist()}), as a position or a velocity does" if feeding else
           f"x_ref sets state(s) {aimed} to {[float(ref_const[i]) for i in aimed]}, as for a "
           "position")
    warn(f"integrators={idx.tolist()} looks like the plant's own states: {why}, while the notes' "
         "e_I drives nothing and has the reference 0. The anti-windup would freeze or bleed "
         "them while the input saturates. If they are plant states, give integrators= the "
         "index of e_I (0 in the state of ctrlnb.augment_integrator); a loop without an "
         "integrator needs no anti-windup: method='none', or "
         "ctrlnb.simulate_feedback(..., limit=...).")


def _back_calculation_gain(A, B, K, K_I, k_aw):
    """``pinv(K_I) k_aw``; k_aw defaults to the fastest closed-loop pole's |eigenvalue|."""
    if k_aw is None:
        k_aw = float(np.max(np.abs(np.linalg.eigvals(A - B @ K))))
        if not (np.isfinite(k_aw) and k_aw > 0):
            raise ControlInputError(
                "k_aw (the back-calculation rate) defaults to the largest |eigenvalue| of A - BK, "
                f"but that is {k_aw:g} here (every closed-loop pole at 0), so the design gives no "
                "rate. Give it explicitly, e.g. k_aw=1.0 (1/s: one over the tracking time "
                "constant, how hard the command's excess over the limit pulls the integrator).")
    return np.linalg.pinv(K_I) * positive_scalar(k_aw, "k_aw (the back-calculation rate)")


def _normalise(A, B, K, limit, x_ref, disturbance, E, integrators, method, k_aw, t0):
    A, B = state_pair(A, B)
    n, m = B.shape
    K = as_matrix(K, "K", rows=m, cols=n, rows_of="one per input", cols_of="one per state")
    limit = actuator_limit(limit)
    if not isinstance(method, str) or method not in METHODS:
        raise ControlInputError(f"method must be one of {METHODS}; got {method!r:.60}.")
    idx = _indices(integrators, n)
    if np.any(B[idx] != 0):
        raise ControlInputError(
            "the integrator states must not be driven by u directly (rows of B at "
            f"integrators={idx.tolist()} must be zero); got {B[idx].tolist()}."
        )
    ref = _signal(np.zeros(n) if x_ref is None else x_ref, "x_ref", n, t0=t0)
    if method != "none":
        _warn_if_plant_states(A, idx, ref[1])
    E = B if E is None else as_matrix(E, "E", rows=n, rows_of="one per state")  # even if unused
    if disturbance is None:
        dist = None
    else:
        w, w_const = _signal(disturbance, "disturbance", E.shape[1], spread=True, t0=t0)

        def dist(t, _E=E, _w=w):
            return _E @ _w(t)
        dist = (dist, None if w_const is None else E @ w_const)
    K_I = K[:, idx]
    back = (_back_calculation_gain(A, B, K, K_I, k_aw) if method == "back-calculation"
            else None)
    return A, B, K, limit, ref, dist, idx, K_I, back


@explains_bad_calls
def antiwindup_dynamics(A, B, K, *, limit, x_ref=None, disturbance=None, E=None,
                        integrators=(0,), method="none", k_aw=None, band=1e-3, t0=0.0):
    """Build the right-hand side ``f(t, z)`` of the saturated loop with anti-windup.

    Parameters are those of :func:`simulate_antiwindup` (without ``x0``, ``t`` and the solver
    options), and ``t0``, the first time of the run, where a callable ``x_ref`` or
    ``disturbance`` is first checked (default 0).

    Returns
    -------
    f : callable
        ``f(t, z) -> dz/dt``, shape (n,).
    command : callable
        ``command(t, z) -> u``, the commanded input ``-K (z - z_ref(t))``, shape (m,).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.antiwindup import antiwindup_dynamics
    >>> f, command = antiwindup_dynamics([[0, 1, 0], [0, 0, 1], [0, -3, -2]], [[0], [0], [1]],
    ...                                  [[24, 23, 7]], limit=10, x_ref=[0, 4, 0],
    ...                                  disturbance=4.0, E=[[-1], [0], [0]],
    ...                                  method="conditional")
    >>> print(command(0.0, np.zeros(3)), f(0.0, np.zeros(3)))  # u = 92 clipped to 10; e_I frozen
    [92.] [ 0.  0. 10.]
    """
    A, B, K, limit, ref, dist, idx, K_I, back = _normalise(
        A, B, K, limit, x_ref, disturbance, E, integrators, method, k_aw,
        finite_scalar(t0, "t0 (the run's first time)"))
    band = positive_scalar(band, "band") * limit

    ref_fn, ref_const = ref
    dist_fn, dist_const = dist if dist is not None else (None, np.zeros(A.shape[0]))
    Kr = None if ref_const is None else K @ ref_const

    # (written for speed: a slider redraw calls f a few thousand times)
    def command(t, z):
        return (Kr if Kr is not None else K @ ref_fn(t)) - K @ z

    def f(t, z):
        u = command(t, z)
        applied = np.minimum(np.maximum(u, -limit), limit)
        dz = A @ z + B @ applied + (dist_const if dist_const is not None else dist_fn(t))
        excess = u - applied
        if method == "none" or not excess.any():
            return dz
        if method == "conditional":
            pushing = excess * (-K_I @ dz[idx]) > 0
            if pushing.any():
                # fade the integration out over a thin band past the limit (see Notes)
                fade = 1.0 - min(1.0, float(np.abs(excess[pushing]).max()) / band)
                dz[idx] = dz[idx] * fade + 0.0  # (+ 0.0: no negative zeros)
        else:  # back-calculation
            dz[idx] += back @ excess
        return dz

    return f, command


@explains_bad_calls
def simulate_antiwindup(A, B, K, x0, t, *, limit, x_ref=None, disturbance=None, E=None,
                        integrators=(0,), method="none", k_aw=None, band=1e-3,
                        max_step=None, rtol=1e-8, atol=1e-10) -> SimResult:
    """Simulate ``z' = A z + B sat(u) + E w(t)``, ``u = -K (z - z_ref)``, with anti-windup.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The integrator-augmented state matrix (e.g. from :func:`ctrlnb.augment_integrator`).
    B : array_like, shape (n, m)
    K : array_like, shape (m, n)
    x0 : array_like, shape (n,)
    t : array_like, shape (T,) or (T, 1)
        Output times (increasing).
    limit : float
        The actuator limit, ``|u| <= limit``.
    x_ref : array_like of shape (n,) or callable, optional
        The reference state ``z_ref`` (constant, or ``t -> (n,)``); default zero.
    disturbance : float, array_like or callable, optional
        ``w(t)`` entering as ``E w`` (q numbers, or ``t -> (q,)``); a single number ``d`` stands
        for ``d`` on every column of E, as in :func:`ctrlnb.simulate.simulate_feedback`. The
        notes' integrator gets ``-x_des`` through ``E = [[-1], [0], [0]]`` and
        ``disturbance = x_des``.
    E : array_like, shape (n, q), optional
        Default ``B``: a number ``d`` is then a constant input disturbance,
        ``z' = A z + B (sat(u) + d)``, the same as in :func:`ctrlnb.simulate.simulate_feedback`.
    integrators : int or sequence of int, optional
        Indices of the integrator states, distinct whole numbers in ``0..n-1`` (default
        ``(0,)``, the notes' ``e_I``, first in the state of
        :func:`~ctrlnb.tracking.augment_integrator`). Give it for any other layout: a plant
        without an integrator at state 0 would have its own first state (a position, say)
        frozen by the anti-windup while the input is saturated. With anti-windup on, a named
        state that drives the others (its column of A outside the integrators' rows is not
        zero) or has a non-zero constant reference, unlike the notes' e_I, gets a warning.
    method : {"none", "conditional", "back-calculation"}, default "none"
        The notes' loop (the integrator winds up), conditional integration (the integrators
        stop while integrating would push the command further past the limit) or
        back-calculation (the excess ``u - sat(u)`` pulls them back, as hard as ``k_aw`` sets);
        see the module's description.
    k_aw : float, optional
        Back-calculation rate (1/s), used only by ``method="back-calculation"``. Default: the
        largest ``|eigenvalue|`` of ``A - BK`` (if that is 0, give ``k_aw``).
    band : float, optional
        Conditional integration fades out over ``band * limit`` past the limit (default 1e-3).
    max_step, rtol, atol : float, optional
        Passed to :func:`ctrlnb.simulate.simulate_nonlinear` (a slider can use ``rtol=1e-4``).

    Returns
    -------
    SimResult
        ``x`` (T, n); ``u`` (T, m) the applied input ``sat(u)``; ``u_cmd`` (T, m) the commanded
        input ``-K (z - z_ref)``, both evaluated on the returned samples.

    Examples
    --------
    The notes' infeasible set point x_des = 4 (it needs u = 12 > 10): without anti-windup the
    commanded input grows without bound; conditional integration keeps it bounded.

    >>> import numpy as np
    >>> from ctrlnb import simulate_antiwindup
    >>> from ctrlnb.examples import smd_with_integrator
    >>> A, B = smd_with_integrator()
    >>> t = np.arange(0, 15.01, 0.1)
    >>> kw = dict(limit=10, x_ref=[0, 4, 0], disturbance=4.0, E=[[-1], [0], [0]])
    >>> plain = simulate_antiwindup(A, B, [[24, 23, 7]], [0, 0, 0], t, **kw)
    >>> fixed = simulate_antiwindup(A, B, [[24, 23, 7]], [0, 0, 0], t, method="conditional", **kw)
    >>> bool(plain.u_cmd[-1, 0] > 200), bool(fixed.u_cmd[-1, 0] < 100)
    (True, True)
    >>> print(np.round(fixed.x[-1, 1], 2))     # x1 settles at limit / 3
    3.33
    """
    t = _time_grid(t)
    f, command = antiwindup_dynamics(A, B, K, limit=limit, x_ref=x_ref, disturbance=disturbance,
                                     E=E, integrators=integrators, method=method, k_aw=k_aw,
                                     band=band, t0=float(t[0]))
    n = np.shape(as_matrix(A, "A", square=True))[0]
    x0 = as_vector(x0, "x0", size=n)
    # this function has no solver option: a stiff run's advice names what to change in the
    # loop instead (the poles for "none", band or k_aw for the anti-windup laws)
    res = _simulate_nonlinear(f, x0, t, max_step=max_step, rtol=rtol, atol=atol,
                              stiff_advice=_STIFF_ADVICE[method])
    m = np.shape(as_matrix(B, "B", rows=n, column=True, rows_of="one per state"))[1]
    u = np.array([command(tk, xk) for tk, xk in zip(res.t, res.x, strict=True)]).reshape(-1, m)
    limit = actuator_limit(limit)
    return SimResult(res.t, res.x, np.clip(u, -limit, limit), res.diverged, res.message, u)


@explains_bad_calls
def response_metrics(t, y, target, *, tol=0.02) -> ResponseMetrics:
    """Overshoot, peak, settling time and final error of a response toward a set point.

    Parameters
    ----------
    t, y : array_like, shape (T,)
    target : float
        The set point (non-zero).
    tol : float, optional
        The settling band as a fraction of ``|target|``, in (0, 1) (default 0.02: 2 %).

    Returns
    -------
    ResponseMetrics

    Examples
    --------
    >>> import math
    >>> import numpy as np
    >>> from ctrlnb import response_metrics
    >>> t = np.linspace(0, 10, 1001)
    >>> m = response_metrics(t, 1 - np.exp(-t) * np.cos(3 * t), 1.0)
    >>> round(m.overshoot, 1), round(m.settling_time, 2)
    (37.1, 3.45)
    >>> math.isnan(response_metrics(t, 0.5 * t / 10, 1.0).settling_time)
    True
    """
    t = as_vector(t, "t")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ControlInputError("t must be strictly increasing (the times of the samples of y); "
                                "try t = res.t of the simulation.")
    y = as_vector(y, "y", size=t.size, per="time sample")
    target = finite_scalar(target, "target (the set point)")
    if target == 0:
        raise ControlInputError(f"target must be a finite, non-zero set point; got {target!r}.")
    tol = positive_scalar(tol, "tol")
    if tol >= 1:
        raise ControlInputError(
            f"tol is the settling band as a fraction of |target| (0.02 for 2 %), below 1; got "
            f"{tol:g}." + (f" For a {tol:g} % band write tol={tol / 100:g}." if tol < 100 else ""))
    sign = math.copysign(1.0, target)
    peak = float(y[np.argmax(sign * y)])
    overshoot = max(0.0, 100.0 * (peak - target) / target)
    outside = np.nonzero(np.abs(y - target) > tol * abs(target))[0]
    if outside.size == 0:
        settling = float(t[0])
    elif outside[-1] == t.size - 1:
        settling = math.nan
    else:
        settling = float(t[outside[-1] + 1])
    return ResponseMetrics(overshoot=overshoot, peak=peak, settling_time=settling,
                           final_error=float(y[-1] - target))
