"""One slider explorer per notebook, built by a factory so tests and benchmarks can use it too.

Each module ``ctrlnb.explorers.<topic>`` defines ``explorer(**overrides)``, returning a
:class:`ctrlnb.widgets.Explorer`.
:data:`REGISTRY` maps a notebook's file stem to the dotted name of its factory; :func:`get`
imports it on demand (so importing ctrlnb stays fast). The registry is how the tests and
``make bench`` find the package's explorers; a notebook kept outside the package (next term's
draft) simply imports its own factory, ``from my_explorer import explorer``.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import math
import numbers
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from .._calls import explains_bad_calls, nearest_name
from ..errors import ArgumentError, ControlInputError

__all__ = ["REGISTRY", "LoopStability", "UnknownControlError", "fitted_text", "get",
           "loop_stability", "settings_by_name", "start_values", "verdict_first"]

#: A fitted steady-state amplitude is shown once the slowest mode has decayed to this fraction
#: of its start by the fit window's first time, exp(max Re(pole) t_from); before that the fit
#: still holds the transient (07 at K_u = 0.2 fitted 0.0899 where the steady state has 0).
SETTLED = 1e-3

#: notebook stem -> "module:function" of its explorer factory
REGISTRY: dict[str, str] = {
    "01-controllability": "ctrlnb.explorers.controllability:explorer",
    "02-regulator": "ctrlnb.explorers.regulator:explorer",
    "03-set-point-error": "ctrlnb.explorers.set_point:explorer",
    "04-integral-action": "ctrlnb.explorers.integral:explorer",
    "05-sinusoid-tracking": "ctrlnb.explorers.sinusoid:explorer",
    "06-actuator-saturation": "ctrlnb.explorers.saturation:explorer",
    "07-actuator-dynamics": "ctrlnb.explorers.actuator:explorer",
    "08-two-link-tracking": "ctrlnb.explorers.arm:explorer",
}


@explains_bad_calls
def settings_by_name(factory):
    """Wrap an explorer factory, ``explorer(**overrides)``, so that start values given in order
    (``regulator.explorer(-2, -3)``, which Python refuses with "takes 0 positional arguments")
    raise an :class:`UnknownControlError` that names the controls and writes the call.

    The factory's name, docstring and signature are kept (``functools.wraps``).

    Examples
    --------
    >>> from ctrlnb.explorers import regulator
    >>> regulator.explorer(-2, -3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ctrlnb.explorers.UnknownControlError: regulator.explorer() takes the controls' start ...
    """
    topic = factory.__module__.rsplit(".", 1)[-1]

    @functools.wraps(factory)
    def checked(*values, **overrides):
        __tracebackhide__ = True    # noqa: F841 (IPython and pytest leave this frame out)
        if values:
            raise UnknownControlError(_in_order_message(topic, factory, values))
        return factory(**overrides)

    return checked


def _in_order_message(topic: str, factory, values: tuple) -> str:
    """The message for ``factory(*values)``: the controls, from the default explorer (built
    only on this error path), and the call with the sliders named in order."""
    from ..widgets import Choice, Slider, Toggle

    def brief(v) -> str:             # -2, 'real', TwoLinkArm(...)
        text = repr(v)
        return text if len(text) <= 20 else f"{type(v).__name__}(...)"

    shown = ", ".join(brief(v) for v in values[:6]) + (", ..." if len(values) > 6 else "")
    try:
        controls = factory().controls
    except Exception:                  # noqa: BLE001 (the message is still worth giving)
        controls = ()
    # a number goes to the next slider; another value to the switch or list that has it among
    # its options, else to the factory's keyword of its type (an arm to arm.explorer's arm=)
    sliders = iter([c.name for c in controls if isinstance(c, Slider)])
    typed = {p.name: str(p.annotation) for p in inspect.signature(factory).parameters.values()
             if p.kind is inspect.Parameter.KEYWORD_ONLY}

    def choice_for(v) -> str | None:  # the switch or choice that has v among its options
        for c in controls:
            if isinstance(c, Toggle) and isinstance(v, bool):
                return c.name
            if isinstance(c, Choice):
                try:
                    c._index(v)
                except Exception:      # noqa: BLE001 (not one of its options)
                    continue
                return c.name
        return None

    words = []
    for v in values:
        if isinstance(v, numbers.Real) and not isinstance(v, bool):
            name = next(sliders, None)
        else:
            name = choice_for(v) or next(
                (k for k, note in typed.items() if type(v).__name__ in note), None)
        words.append(f"{name or '<control>'}={brief(v)}")
    example = ", ".join(words)
    listed = f"; its controls are {[c.name for c in controls]}" if controls else ""
    return (f"{topic}.explorer() takes the controls' start values by name, not in order; got "
            f"{shown}. Name each one, e.g. {topic}.explorer({example}){listed}.")


@explains_bad_calls
def get(stem: str):
    """Return the explorer factory for a notebook stem such as ``"02-regulator"``.

    Examples
    --------
    >>> from ctrlnb.explorers import REGISTRY
    >>> sorted(REGISTRY)[0]
    '01-controllability'
    """
    if not isinstance(stem, str):
        raise ControlInputError(f"get(stem): stem is a notebook's name as text, e.g. "
                                f"'02-regulator'; got {stem!r:.40}.")
    try:
        target = REGISTRY[stem]
    except KeyError:
        raise ControlInputError(
            f"no explorer for notebook {stem!r}; expected one of {sorted(REGISTRY)}."
        ) from None
    module, colon, func = target.partition(":") if isinstance(target, str) else ("", "", "")
    if not (module and colon and func):
        raise ControlInputError(
            f"REGISTRY[{stem!r}] is {target!r}; expected the text 'module:function', e.g. "
            "'ctrlnb.explorers.regulator:explorer'.")
    try:
        found = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is None or not (module == exc.name or module.startswith(exc.name + ".")):
            raise                                  # the module itself imports something missing
        raise ControlInputError(
            f"REGISTRY[{stem!r}] names the module {module!r}, which cannot be found ({exc}). "
            "Check its spelling, and that the file is ctrlnb/explorers/<topic>.py.") from None
    factory = getattr(found, func, None)
    if not callable(factory):
        raise ControlInputError(
            f"REGISTRY[{stem!r}] names {func!r} in {module!r}, which "
            f"{'is not a function' if hasattr(found, func) else 'has no such function'}; "
            f"expected the factory, e.g. '{module}:explorer'.")
    return factory


@explains_bad_calls
def start_values(defaults: dict, overrides: dict) -> dict:
    """The controls' start values: ``defaults`` updated by the ``overrides`` a caller gave.

    Shared by every ``explorer(**overrides)`` factory. An unknown name is an
    :class:`UnknownControlError` (a :class:`TypeError`, as for any unexpected keyword argument,
    and a ControlInputError), with the list of valid names; a value of the wrong kind (text for
    a switch or a slider) is a ControlInputError.

    Examples
    --------
    >>> from ctrlnb.explorers import start_values
    >>> start_values({"p1": -2.0, "p2": -3.0}, {"p2": -5.0})
    {'p1': -2.0, 'p2': -5.0}
    >>> start_values({"p1": -2.0}, {"pole": -1.0})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ctrlnb.explorers.UnknownControlError: explorer() got unknown overrides ['pole']; the ...
    """
    for name, value in (("defaults", defaults), ("overrides", overrides)):
        if not isinstance(value, Mapping):
            raise ControlInputError(f"start_values: {name} must be a dict of control name -> "
                                    f"value, e.g. {{'p1': -2.0}}; got {value!r:.40}.")
    unknown = set(overrides) - set(defaults)
    if unknown:
        hints = [f"{bad}: did you mean {near}?" for bad in sorted(unknown)
                 if (near := nearest_name(bad, list(defaults)))]
        raise UnknownControlError(f"explorer() got unknown overrides {sorted(unknown)}; "
                                  f"the controls are {sorted(defaults)}."
                                  + (f" ({'; '.join(hints)})" if hints else ""))
    values = dict(defaults)
    for name, value in overrides.items():
        values[name] = _start_value(name, defaults[name], value)
    return values


class UnknownControlError(ArgumentError):
    """An override names no control: a :class:`TypeError` like any unexpected keyword, and a
    :class:`~ctrlnb.errors.ControlInputError` like a bad value."""


def _start_value(name: str, default, value):
    """``value`` in the type of the control's ``default``: a switch takes True or False (the
    text "False" would otherwise turn it on), a slider a finite number (as a float)."""
    if isinstance(default, bool | np.bool_):
        if not isinstance(value, bool | np.bool_):
            raise ControlInputError(f"explorer(): {name} is a switch; give True or False, "
                                    f"got {value!r}.")
        return bool(value)
    if isinstance(default, numbers.Real):
        if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real) \
                or not math.isfinite(float(value)):
            raise ControlInputError(f"explorer(): {name} is a slider; give a number such as "
                                    f"{default!r}, got {value!r}.")
        if isinstance(default, numbers.Integral):
            if value != int(value):
                raise ControlInputError(f"explorer(): {name} takes whole numbers; got {value!r}.")
            return int(value)
        return float(value)
    return value                                           # a Choice checks its own options


def _transient_bound(poles: np.ndarray, t: float) -> float:
    """How much of its start the slowest transient may still hold at time ``t``.

    A pole alone decays as exp(Re(p) t). A cluster of k poles (within |Re(p)| of p) acts like a
    k-fold one, whose mode t^(k-1) exp(p t) is still large when exp(Re(p) t) is small: a
    triple pole at -0.4 holds 2 % of its start at t = 18.7 s, where exp(-0.4 t) = 6e-4 (05's
    fit read 0.0077 where the steady-state error is 0). The bound is
    exp(Re(p) t) sum_(j < k) (|Re(p)| t)^j / j!, the largest over the poles.
    """
    worst = 0.0
    for p in poles:
        sigma = float(p.real)
        if sigma >= 0:
            return math.inf
        k = int(np.sum(np.abs(poles - p) <= -sigma))
        x = -sigma * t
        worst = max(worst, math.exp(-x) * sum(x**j / math.factorial(j) for j in range(k)))
    return worst


@explains_bad_calls
def fitted_text(simulated: float, poles, t_from: float, t_end: float) -> tuple[bool, str]:
    """Whether a fit from ``t_from`` on has settled (:data:`SETTLED`), and how to show it.

    Parameters
    ----------
    simulated : float
        The amplitude fitted to the simulation (NaN when the fit failed).
    poles : array_like
        The closed-loop poles: the slowest sets how far the transient has decayed by
        ``t_from``.
    t_from, t_end : float
        Where the fit starts and the run ends (s).

    Returns
    -------
    settled : bool
        Whether the slowest mode has decayed to :data:`SETTLED` of its size by ``t_from``
        (for poles close together, as a repeated pole's t^(k-1) e^(pt) would).
    text : str
        The readout: the fitted value, or "not settled by t = ..." when it has not settled.

    Examples
    --------
    >>> from ctrlnb.explorers import fitted_text
    >>> fitted_text(0.4043, [-2.0, -3.0], 15.0, 25.0)
    (True, 'simulated 0.4043')
    >>> fitted_text(0.0899, [-0.18 + 2j, -0.18 - 2j], 10.6, 20.0)   # e^(-0.18 * 10.6) = 0.15
    (False, 'simulated: not settled by t = 20 s')
    """
    from .._validate import _float, finite_scalar, holds_text
    from ..plotting import value_text

    if holds_text(simulated) or holds_text(poles):
        raise ControlInputError(f"simulated and poles must be numbers; got {simulated!r:.30} "
                                f"and {poles!r:.30}.")
    simulated = _float(simulated, "simulated")           # NaN allowed: the fit failed
    t_from, t_end = finite_scalar(t_from, "t_from"), finite_scalar(t_end, "t_end")
    try:
        slowest = np.real(np.asarray(poles, dtype=complex)).ravel()
    except (TypeError, ValueError):
        slowest = np.array([np.nan])
    if slowest.size == 0 or not np.all(np.isfinite(slowest)):
        raise ControlInputError(f"poles must be the closed loop's finite poles, at least one; "
                                f"got {poles!r:.60}.")
    settled = bool(_transient_bound(np.asarray(poles, dtype=complex).ravel(), t_from)
                   <= SETTLED)
    if settled or np.isnan(simulated):
        return settled, f"simulated {value_text(simulated, '.4f')}"
    return settled, f"simulated: not settled by t = {t_end:g} s"


@explains_bad_calls
def verdict_first(verdict: str | None, result) -> str | None:
    """A banner that leads with the verdict ("unstable: ...") and then says, briefly, where a
    diverged run stopped; the banner is cut to one line, so the verdict must come first.

    Without a verdict, a diverged run's own message is the banner.

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb.explorers import verdict_first
    >>> from types import SimpleNamespace
    >>> run = SimpleNamespace(diverged=True, t=np.array([0.0, 14.35]), message="long text")
    >>> verdict_first("unstable: a pole at Re = +1", run)
    'unstable: a pole at Re = +1; diverged, the run stops at t = 14.3 s'
    >>> verdict_first(None, run), verdict_first("unstable", SimpleNamespace(diverged=False))
    ('long text', 'unstable')
    """
    if verdict is not None and not isinstance(verdict, str):
        raise ControlInputError(f"verdict must be text (the banner's verdict) or None; got "
                                f"{verdict!r:.60}.")
    if not getattr(result, "diverged", False):
        return verdict
    if not (hasattr(result, "t") and np.ndim(result.t) == 1 and hasattr(result, "message")):
        raise ControlInputError(
            f"result must be what a ctrlnb simulator returns (with diverged, t and message), "
            f"such as simulate_feedback's; got a {type(result).__name__} ({result!r:.60}).")
    if not verdict or not len(result.t):
        return verdict or result.message
    return f"{verdict}; diverged, the run stops at t = {result.t[-1]:.3g} s"


class LoopStability(NamedTuple):
    """What :func:`loop_stability` found: the poles, their kind and the banner's verdict."""

    #: the closed-loop poles, as :func:`ctrlnb.closed_loop_poles` gives them, a numerically
    #: repeated one written once per copy (a triple pole at -2 reads -2, -2 and -2)
    poles: np.ndarray
    #: ``"stable"``, ``"boundary"`` (on the imaginary axis, up to rounding) or ``"unstable"``
    kind: str
    #: the banner's verdict, None when the loop is stable
    verdict: str | None

    @property
    def none_text(self) -> str:
        """How a readout shows a value the loop does not have (a steady state, an error):
        ``"none (unstable)"``, or ``"none (on the boundary)"`` for a loop on the imaginary
        axis, so that the figure does not call a loop unstable that its banner does not."""
        return "none (on the boundary)" if self.kind == "boundary" else "none (unstable)"


@explains_bad_calls
def loop_stability(A, B, K, *, loop: str = "", grows: str = "", stays: str = "") -> LoopStability:
    """The closed-loop poles of ``A - BK`` and the verdict an explorer's banner leads with.

    Every explorer of a state-space loop words a loop that is not stable the same way (the
    08 arm explorer judges its PID error dynamics by Routh's test instead). A pole counts as on the
    imaginary axis when its real part is within the rounding error of its computation, the test
    :func:`ctrlnb.is_stable` and :func:`ctrlnb.steady_state_error` use, so a pole placed at 0
    reads "at 0", not "at Re = +5.6e-17". A loop with a pole on the axis is "on the stability
    boundary", not "marginally stable": a repeated pole on the axis grows. A numerically
    repeated pole (a triple pole placed at -2 comes back from the eigenvalue solver as
    -2-1.6e-05i, -2+1.6e-05i and -1.99998) is written once per copy at their mean, so the
    title and the pole plot show what was placed (``ctrlnb._spectrum.merge_repeated``).

    Parameters
    ----------
    A, B, K : array_like
        The loop ``x' = (A - BK) x``, as for :func:`ctrlnb.closed_loop_poles`.
    loop : str, optional
        Which loop, after the kind: ``" with integrator"`` gives "unstable with integrator: ...".
    grows, stays : str, optional
        Appended as written to the verdict of an unstable loop (``grows``) and of one on the
        imaginary axis (``stays``), so they bring their own punctuation: what that means for
        the figure, e.g. ``", so there is no steady state"``.

    Returns
    -------
    LoopStability
        ``poles``, ``kind`` and ``verdict``.

    Examples
    --------
    >>> from ctrlnb.explorers import loop_stability
    >>> A, B = [[0, 1], [0, 0]], [[0], [1]]
    >>> loop_stability(A, B, [[6, 5]]).verdict is None
    True
    >>> loop_stability(A, B, [[4, 0]], stays=": it never decays").verdict
    'on the stability boundary: a closed-loop pair at ±2i: it never decays'
    >>> loop_stability(A, B, [[0, 1]]).verdict
    'on the stability boundary: a closed-loop pole at 0'
    >>> loop_stability(A, B, [[-1, 0]], loop=" with this gain", grows=", so x grows").verdict
    'unstable with this gain: a closed-loop pole at Re = +1 > 0, so x grows'
    >>> chain = [[0, 1, 0], [0, 0, 1], [0, 0, 0]]          # poles 0 and +-2i
    >>> print(loop_stability(chain, [[0], [0], [1]], [[8, 12, 6]]).poles)   # (s + 2)^3
    [-2. -2. -2.]
    >>> loop_stability(chain, [[0], [0], [1]], [[0, 4, 0]]).verdict
    'on the stability boundary: closed-loop poles at 0 and ±2i'
    """
    from .. import _validate
    from .._spectrum import _eig_rounding, _not_stable, merge_repeated
    from ..placement import closed_loop_poles

    for name, text in (("loop", loop), ("grows", grows), ("stays", stays)):
        if not isinstance(text, str):
            raise ControlInputError(f"loop_stability: {name} is text added to the verdict, "
                                    f"e.g. ', so there is no steady state'; got {text!r:.40}.")
    poles = merge_repeated(closed_loop_poles(A, B, K))      # checks the shapes
    A, B = _validate.state_pair(A, B, real=False)
    lam, rounding = _eig_rounding(A - B @ _validate.as_matrix(K, "K"))
    not_stable = _not_stable(lam, rounding)
    if not np.any(not_stable):
        return LoopStability(poles, "stable", None)
    on_axis = not_stable & (lam.real <= rounding)
    if np.any(not_stable & ~on_axis):
        re_max = float(np.max(lam.real))
        return LoopStability(poles, "unstable", f"unstable{loop}: a closed-loop pole at "
                                                f"Re = {re_max:+.3g} > 0{grows}")
    return LoopStability(poles, "boundary", f"on the stability boundary{loop}: "
                                            f"{_on_axis(lam[on_axis], rounding[on_axis])}{stays}")


def _on_axis(lam: np.ndarray, rounding: np.ndarray) -> str:
    """Name the poles on the imaginary axis: "a closed-loop pole at 0", "a closed-loop pair at
    ±2i", "closed-loop poles at 0 and ±2i"; a pole of a complex loop without its conjugate is
    named alone ("a closed-loop pole at 2i")."""
    zero = np.abs(lam.imag) <= rounding                 # a pole at 0 may have a tiny imag. part
    names = ["0"] if np.any(zero) else []
    freqs = np.unique(np.round(lam.imag[~zero], 12))

    def present(w: float) -> bool:
        return bool(np.any(np.abs(freqs - w) <= 1e-9 * max(abs(w), 1.0)))

    for w in freqs[freqs > 0]:
        names.append(f"±{w:.4g}i" if present(-w) else f"{w:.4g}i")
    names += [f"{w:.4g}i" for w in freqs[freqs < 0] if not present(-w)]
    single = len(names) == 1
    kind = ("a closed-loop pair at " if single and names[0].startswith("±")
            else "a closed-loop pole at " if single else "closed-loop poles at ")
    return kind + (names[0] if single else ", ".join(names[:-1]) + " and " + names[-1])
