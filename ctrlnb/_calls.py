"""Calls with a misspelt keyword or a missing argument: a message that shows the right call.

Python's own ``TypeError: simulate_feedback() got an unexpected keyword argument 'x_des'``
says what is wrong but not what to write instead. :func:`explains_bad_calls` wraps a public
function so that such a call raises :class:`~ctrlnb.errors.ArgumentError` (a ``TypeError``, as
before, and a ``ControlInputError``) with the function's arguments, the nearest name to the
misspelt one and, for a missing argument, the call written out; so does an argument given
twice, in order and by keyword. A correct call costs a few set comparisons and length tests.
"""

from __future__ import annotations

import difflib
import functools
import inspect

import numpy as np

from ._validate import is_lti_system
from .errors import ArgumentError

__all__ = ["explains_bad_calls", "nearest_name"]

#: Names the course uses for the same thing in different functions: the set point is
#: ``x_des`` in the steady-state error, ``x_ref`` in the simulators.
_SYNONYMS = {"x_des": "x_ref", "x_ref": "x_des", "xdes": "x_ref", "xref": "x_des",
             "setpoint": "x_ref", "set_point": "x_ref", "tspan": "t", "time": "t",
             "mass": "m", "p": "poles", "pole": "poles", "eigenvalues": "poles",
             "frequency": "omega", "freq": "omega", "w": "omega", "colour": "color",
             "payload": "mass", "load": "mass", "model": "sym", "symbolic": "sym"}

_POSITIONAL = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)


def nearest_name(name: str, names: list[str]) -> str | None:
    """The argument of ``names`` that ``name`` most likely meant, or None."""
    lower = {n.lower(): n for n in names}
    if name.lower() in lower:                           # kp for Kp
        return lower[name.lower()]
    if _SYNONYMS.get(name) in names:
        return _SYNONYMS[name]
    close = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.5)
    return lower[close[0]] if close else None


def _shown(sig: inspect.Signature) -> list[inspect.Parameter]:
    """The parameters a caller writes: all but a method's ``self`` or ``cls``."""
    params = list(sig.parameters.values())
    return params[1:] if params and params[0].name in ("self", "cls") else params


def _call_text(title: str, sig: inspect.Signature) -> str:
    """``title(A, B, K, x_ref, omega, *, amplitude=1.0, ...)``: the call with its defaults."""
    words, star = [], False
    for p in _shown(sig):
        if p.kind is inspect.Parameter.KEYWORD_ONLY and not star:
            words.append("*")
            star = True
        if p.kind is inspect.Parameter.VAR_POSITIONAL:
            star = True
            words.append(f"*{p.name}")
            continue
        words.append(p.name if p.default is inspect.Parameter.empty
                     else f"{p.name}={p.default!r}")
    return f"{title}({', '.join(words)})"


def _flat_numbers(value) -> bool:
    """A list, tuple or 1-D array of real numbers (the values a function takes one by one)."""
    if isinstance(value, (list, tuple)):
        return bool(value) and all(isinstance(v, (int, float, np.integer, np.floating))
                                   and not isinstance(v, bool) for v in value)
    return isinstance(value, np.ndarray) and value.ndim == 1 and value.size > 0 and \
        np.issubdtype(value.dtype, np.number) and not np.iscomplexobj(value)


def _explain(title: str, sig: inspect.Signature, args: tuple, kwargs: dict,
             problem: TypeError) -> str:
    shown = _shown(sig)
    args = args[len(sig.parameters) - len(shown):]      # without self or cls
    in_order = [p.name for p in shown if p.kind in _POSITIONAL]
    given = set(in_order[:len(args)]) | set(kwargs)
    free = [p.name for p in shown if p.name not in given]     # a suggestion not yet used
    lines = []
    for k, name in enumerate(in_order[:len(args)]):
        if name in kwargs:
            lines.append(f"{name} was given twice: as value {k + 1} in order and as {name}=; "
                         f"give it once.")
    for bad in (k for k in kwargs if k not in sig.parameters):
        near = nearest_name(bad, free)
        lines.append(f"There is no argument {bad!r}" + (f"; did you mean {near}=?" if near
                                                        else "."))
    required = [n for n in in_order if sig.parameters[n].default is inspect.Parameter.empty]
    missing = [n for n in required[len(args):] if n not in kwargs] + [
        p.name for p in shown if p.kind is inspect.Parameter.KEYWORD_ONLY
        and p.default is inspect.Parameter.empty and p.name not in kwargs]
    if missing:
        have = "is" if len(missing) == 1 else "are"
        names_missing = (missing[0] if len(missing) == 1
                         else f"{', '.join(missing[:-1])} and {missing[-1]}")
        text = f"{names_missing} {have} missing"
        if args:
            taken = ", ".join(in_order[:len(args)])
            text += (f": the value given in order was taken as {taken}" if len(args) == 1
                     else f": the {len(args)} values given in order were taken as {taken}")
        lines.append(text + ".")
        one_by_one = any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in shown)
        if one_by_one and len(args) == 1 and _flat_numbers(args[0]) and \
                len(args[0]) >= len(required):          # companion_plant([6, 11, 6])
            values = ", ".join(f"{v:g}" for v in args[0])
            lines.append(f"If [{values}] are the values of {', '.join(required)}, ..., pass "
                         f"them one by one: {title}({values}), or {title}(*values) for a "
                         f"list named values.")
    if len(args) > len(in_order) and not any(
            p.kind is inspect.Parameter.VAR_POSITIONAL for p in shown):
        most = f"{len(in_order)} value{'s' if len(in_order) != 1 else ''}"
        lines.append(f"It takes at most {most} in order ({', '.join(in_order)}); "
                     f"got {len(args)}.")
    if any(is_lti_system(a) for a in args) or any(is_lti_system(v) for v in kwargs.values()):
        call = ", ".join(f"sys.{n}" if n in ("A", "B", "C", "D") else n for n in required)
        lines.append(f"A python-control system was given: pass its matrices instead, e.g. "
                     f"{title}({call}).")
    if not lines:
        lines.append(f"{problem}.")
    return f"{title}(): {' '.join(lines)} The call is {_call_text(title, sig)}."


def explains_bad_calls(func):
    """Wrap ``func`` so that a misspelt keyword or a missing argument raises ArgumentError.

    The wrapper keeps ``func``'s name, docstring and signature (``functools.wraps``). A function
    that takes ``**kwargs`` is returned unchanged.

    Examples
    --------
    >>> from ctrlnb._calls import explains_bad_calls
    >>> @explains_bad_calls
    ... def set_point_error(A, B, K, x_des):
    ...     return x_des
    >>> import textwrap
    >>> try:
    ...     set_point_error(1, 2, 3, x_ref=4)
    ... except TypeError as err:
    ...     print(textwrap.fill(str(err), 80))
    set_point_error(): There is no argument 'x_ref'; did you mean x_des=? x_des is
    missing: the 3 values given in order were taken as A, B, K. The call is
    set_point_error(A, B, K, x_des).
    """
    sig = inspect.signature(func)
    params = sig.parameters.values()
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        return func
    known = frozenset(p.name for p in params if p.kind is not inspect.Parameter.VAR_POSITIONAL)
    required = sum(1 for p in params if p.default is inspect.Parameter.empty
                   and p.kind is not inspect.Parameter.VAR_POSITIONAL)
    most = (float("inf") if any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in params)
            else sum(1 for p in params if p.kind in _POSITIONAL))
    by_keyword = frozenset(p.name for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY
                           and p.default is inspect.Parameter.empty)
    in_order = tuple(p.name for p in params if p.kind in _POSITIONAL)
    title = func.__qualname__.replace(".__init__", "")

    @functools.wraps(func)
    def checked(*args, **kwargs):
        __tracebackhide__ = True    # noqa: F841 (IPython and pytest leave this frame out)
        if (len(args) + len(kwargs) < required or len(args) > most
                or not known.issuperset(kwargs) or not by_keyword.issubset(kwargs)
                or (kwargs and not kwargs.keys().isdisjoint(in_order[:len(args)]))):
            try:
                sig.bind(*args, **kwargs)
            except TypeError as problem:
                raise ArgumentError(_explain(title, sig, args, kwargs, problem)) from None
        return func(*args, **kwargs)

    return checked
