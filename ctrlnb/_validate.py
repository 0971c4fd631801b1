"""Private normalisers called first in every public function: validate, then compute."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ControlInputError


def _shape_text(shape) -> str:
    return "(" + ", ".join(str(s) for s in shape) + ")"


#: Entries that numpy would turn into numbers but that are not: "1" and True as 1.0, and None
#: as NaN (np.array([None, 1.0], dtype=float) is [nan, 1.0], which no later check can tell
#: from a computed NaN).
_NOT_NUMBERS = (str, bytes, bool, np.bool_, type(None))


def _nested_text(data) -> bool:
    """Whether nested lists/tuples hold text, None or True/False anywhere: numpy would turn
    [True, -3] into the integers [1, -3] before any dtype could tell."""
    if isinstance(data, _NOT_NUMBERS):
        return True
    if isinstance(data, list | tuple):
        return any(_nested_text(v) for v in data)
    if isinstance(data, np.ndarray):
        return holds_text(data)
    return False


def holds_text(raw) -> bool:
    """Whether ``raw`` (an array, or the nested lists it came from) holds text, None or
    True/False, which numpy would read as numbers ("1" and True as 1.0, None as NaN) but which
    are not numbers here.
    """
    if not isinstance(raw, np.ndarray):
        return _nested_text(raw)
    return raw.dtype.kind in "USb" or (raw.dtype.kind == "O" and any(
        isinstance(v, _NOT_NUMBERS) for v in raw.flat))


def sympy_symbols(data) -> list[str]:
    """The names of the sympy symbols in ``data`` (a sympy object, or nested lists, tuples or an
    object array holding them), sorted; [] when there are none. sympy is not imported."""
    names: set[str] = set()

    def walk(value, depth=0):
        if depth > 4:
            return
        if type(value).__module__.startswith("sympy"):
            names.update(str(s) for s in getattr(value, "free_symbols", ()))
        elif isinstance(value, list | tuple):
            for v in value[:100]:
                walk(v, depth + 1)
        elif isinstance(value, np.ndarray) and value.dtype == object:
            for v in value.flat[:100]:
                walk(v, depth + 1)

    walk(data)
    return sorted(names)


def refuse_symbols(name: str, data) -> None:
    """ControlInputError if ``data`` holds sympy symbols where numbers are needed: substitute
    numbers first, or use ctrlnb.symbolic for a formula in symbols. Called where converting
    ``data`` to numbers failed, instead of the message for text or other non-numbers."""
    found = sympy_symbols(data)
    if not found:
        return
    shown = ", ".join(found[:6]) + (", ..." if len(found) > 6 else "")
    plural = "s" if len(found) > 1 else ""
    values = ", ".join(f"{sym}: ..." for sym in found[:3])
    how = (f"e.g. {name.split()[0]}.subs({{{values}}})" if hasattr(data, "subs")
           and hasattr(data, "shape") else
           f"write the number{plural} in place of {'them' if plural else 'it'}")
    raise ControlInputError(
        f"{name} holds the sympy symbol{plural} {shown}, but this function computes with "
        f"numbers. Substitute numbers first ({how}), or use ctrlnb.symbolic (ctrb, acker, "
        f"steady_state_error, characteristic_polynomial) to keep the symbols.") from None


def finite_real(value) -> bool:
    """Whether ``value`` is one finite real number: a Python, NumPy or sympy number, or a
    Fraction, but not True/False (a number to Python, not here) and not one past the floats
    (10**400, whose ``math.isfinite`` raises OverflowError)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


_TOO_LARGE_ADVICE = "Check how it was computed, or rescale it (other units)."


def _largest_exact(value):
    """The exact number (int, Fraction, sympy Integer) of largest size in ``value``, a number
    or nested lists of them, or None: what made a float conversion overflow."""
    if isinstance(value, list | tuple):
        found = [v for v in map(_largest_exact, value) if v is not None]
        return max(found, key=lambda v: abs(int(v)), default=None)
    if isinstance(value, numbers.Rational) and not isinstance(value, bool | np.bool_):
        return value
    return None


def _too_large(name: str, value=None, *, verb: str = "holds", where: str = "",
               advice: str = _TOO_LARGE_ADVICE) -> str:
    """The message for a number beyond floating point (a Python int such as 10**400).

    ``value``, the number or the nested lists that hold it, is given by the size of its
    largest exact entry ("got about 1e400"); ``verb``, ``where`` and ``advice`` fit the
    sentence to its caller ("u(t) returned a number too large for floating point at t = 0").
    """
    largest = _largest_exact(value)
    if largest:
        got = f"got about 1e{math.log10(abs(int(largest)) or 1):.0f}"
    else:
        got = "a Python integer such as 10**400"
    return (f"{name} {verb} a number too large for floating point{where} ({got}; the largest "
            f"float is about 1.8e308). {advice}")


def _ragged(name: str, value) -> str:
    if name.startswith("K") and isinstance(value, tuple) and len(value) == 3 and all(
            isinstance(v, np.ndarray) for v in value):
        return (f"{name} is a tuple of three arrays, like the (K, S, E) that control.lqr "
                f"returns, not one matrix. Take the gain alone: {name} = ct.lqr(...)[0], or "
                f"K, S, E = ct.lqr(...).")
    return (f"{name} has rows of different lengths ({value!r:.60}), so it is not an array. "
            "Give every row the same number of entries: e.g. [[1, 2], [3, 4]], not "
            "[[1, 2], [3]].")


def ndim(value, name: str) -> int:
    """``np.ndim(value)``, but a ragged nested list (rows of different lengths), on which numpy
    raises its own "inhomogeneous shape" ValueError, raises ControlInputError naming ``name``.

    Examples
    --------
    >>> from ctrlnb._validate import ndim
    >>> ndim(4.0, "x_des"), ndim([[4, 0], [1, 0]], "x_des")
    (0, 2)
    >>> ndim([[4, 0], [1]], "x_des")
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: x_des has rows of different lengths ([[4, 0], [1]]), ...
    """
    if isinstance(value, np.ndarray):
        return value.ndim
    try:
        return np.ndim(value)
    except ValueError:
        raise ControlInputError(_ragged(name, value)) from None


def _numbers(data) -> np.ndarray:
    """``data`` as a float array, or as a complex one when an entry has an imaginary part.

    A complex NumPy array cast to float would silently drop its imaginary parts (numpy only
    warns), so complex data is detected first, whatever container it comes in.
    """
    if not isinstance(data, np.ndarray) and _nested_text(data):
        raise TypeError("text or True/False where numbers are needed")
    raw = data if isinstance(data, np.ndarray) else np.asarray(data)
    if holds_text(raw):
        raise TypeError("text or True/False where numbers are needed")
    if raw.dtype.kind != "c":
        try:
            return np.array(raw, dtype=float)
        except TypeError:               # complex sympy numbers, in an object array
            pass
    arr = np.array(raw, dtype=complex)
    if np.all(np.isfinite(arr)) and not np.any(arr.imag):
        return arr.real.copy()  # complex dtype, real values: nothing is lost
    return arr


def is_lti_system(value) -> bool:
    """Whether ``value`` is a python-control system (``ct.ss``, ``ct.tf``, ...)."""
    return hasattr(value, "nstates") or type(value).__module__.startswith("control.")


def _lti_refused(data, name: str) -> ControlInputError:
    part = f"sys.{name}" if name in ("A", "B", "C", "D") else "sys.A, sys.B, sys.C or sys.D"
    label = getattr(data, "name", None)
    dt = getattr(data, "dt", 0)
    discrete = (f" It is a discrete-time system (dt = {dt}): its stability is "
                "ctrlnb.is_stable_discrete(sys.A) (|lambda| < 1), not is_stable."
                if dt is not None and dt is not False and dt != 0 else "")
    return ControlInputError(
        f"{name} must be a matrix of numbers; got a python-control system "
        f"({type(data).__name__}{f' {label!r}' if isinstance(label, str) else ''}). Pass its "
        f"matrix instead: {name} = {part} (for a transfer function, ct.ss(G) first).{discrete}")


def refuse_system_signal(value, name: str) -> None:
    """Raise ControlInputError if ``value``, given as a signal or a function, is a system.

    A python-control system is callable (``G(s)`` evaluates its frequency response), so it
    would otherwise pass for a signal of t and be run as ``G(t)``.
    """
    if hasattr(value, "time") and hasattr(value, "outputs") and is_lti_system(value):
        raise ControlInputError(
            f"{name} must be a signal (a number, a Reference such as Step(4.0), or a function "
            f"of t); got a python-control time response ({type(value).__name__}). To follow "
            f"its output, interpolate it: {name}=lambda tt: np.interp(tt, resp.time, "
            "resp.outputs) (resp.outputs[0] for the first of several outputs).")
    if is_lti_system(value):
        raise ControlInputError(
            f"{name} must be a signal (a number, a Reference such as Step(4.0), or a function "
            f"of t); got a python-control system ({type(value).__name__}). A system is not a "
            "signal: to drive one, simulate it, e.g. ctrlnb.simulate_lti(sys.A, sys.B, x0, t, "
            "u=...) or control.forced_response(sys, t, u).")


def as_matrix(data, name: str, *, square: bool = False, rows: int | None = None,
              cols: int | None = None, column: bool = False,
              rows_of: str | None = None, cols_of: str | None = None, real: bool = True,
              example: str | None = None, kind: str = "matrix") -> np.ndarray:
    """Return ``data`` as a finite 2-D float (or complex) array, or raise ControlInputError.

    ``column=True`` turns a 1-D array into a column (how a single-input ``B`` is usually
    typed); otherwise a 1-D array becomes a row (an output matrix ``C`` or a gain ``K``).
    ``rows_of`` and ``cols_of`` say what the rows and columns stand for in the error ("one per
    state, to match A").
    ``real=False`` lets complex entries through (a similarity transform, a complex A for the
    PBH test); otherwise they are refused rather than silently cut to their real parts.
    ``example`` is a matrix of the right shape, shown when the columns are wrong, or the rows
    and the transpose would not fix them. ``kind="vector"`` words the error for a non-number
    as one about a vector (for :func:`as_vector`).
    """
    if data is None:
        raise ControlInputError(f"{name} is missing (None); give a matrix of numbers, "
                                f"e.g. {name} = [[0, 1], [0, 0]].")
    if is_lti_system(data):
        raise _lti_refused(data, name)
    ndim(data, name)
    try:
        arr = _numbers(data)
    except OverflowError:
        raise ControlInputError(_too_large(name)) from None
    except (TypeError, ValueError):
        refuse_symbols(name, data)
        shape = ("(a nested list or a NumPy array)", "e.g. [[0, 1], [0, 0]] for a matrix, "
                 "[1, 0] for a vector") if kind == "matrix" else ("(a list or a NumPy array)",
                                                                   "e.g. [1, 0]")
        raise ControlInputError(
            f"{name} must be a {kind} of numbers {shape[0]}; got {type(data).__name__} "
            f"{data!r:.60}. Give numbers, without quotes or True/False: {shape[1]}."
        ) from None
    flat = arr.ndim == 1
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif flat:
        arr = arr.reshape(-1, 1) if column else arr.reshape(1, -1)
    elif arr.ndim > 2:
        raise ControlInputError(
            f"{name} must be 2-D (a matrix); got an array of shape {_shape_text(arr.shape)}."
        )
    if arr.size == 0:
        raise ControlInputError(f"{name} is empty (shape {_shape_text(arr.shape)}); "
                                "it needs at least one row and one column.")
    if not np.all(np.isfinite(arr)):
        raise ControlInputError(
            f"{name} contains NaN or infinite entries; every entry must be a finite number. "
            "Check for a division by zero where the matrix was built."
        )
    if real and np.iscomplexobj(arr):
        example = arr.flat[int(np.argmax(np.abs(arr.imag).ravel()))]
        raise ControlInputError(
            f"{name} must be real; got complex entries (e.g. {complex(example):g}). State-space "
            "models, gains and states here are real: complex values belong in the poles.")
    if square and arr.shape[0] != arr.shape[1]:
        raise ControlInputError(
            f"{name} must be square (n x n); got shape {_shape_text(arr.shape)}"
            + (", a flat list of numbers, read as one row. Give the whole matrix, e.g. "
               f"{name} = [[0, 1], [-3, -2]]." if flat else ".")
        )
    if rows is not None and arr.shape[0] != rows:
        flipped = ""
        if arr.shape[1] == rows and cols in (None, arr.shape[0]) and arr.size <= 12:  # transposed
            shown = ", ".join("[" + ", ".join(f"{v:g}" for v in row) + "]" for row in arr.T)
            flipped = ((" A flat list is read as one column" if column else
                        " A flat list is read as one row") if flat else
                       f" Its transpose has {rows} row{'s' if rows != 1 else ''}")
            flipped += (f": did you mean {name} = [{shown}]"
                        f"{' (a column)' if arr.shape[0] == 1 else ''}?")
        elif example is not None:
            flipped = f" For example {name} = {example}."
        raise ControlInputError(
            f"{name} has the wrong number of rows: expected {rows}"
            f"{f' ({rows_of})' if rows_of else ''}, "
            f"got {arr.shape[0]} (shape {_shape_text(arr.shape)}).{flipped}"
        )
    if cols is not None and arr.shape[1] != cols:
        raise ControlInputError(
            f"{name} has the wrong number of columns: expected {cols}"
            f"{f' ({cols_of})' if cols_of else ''}, "
            f"got {arr.shape[1]} (shape {_shape_text(arr.shape)})."
            + (f" For example {name} = {example}." if example is not None else "")
        )
    return arr


def real_array(data, name: str) -> np.ndarray:
    """``data`` as a float array of any shape, refusing text and complex values (which a float
    cast would drop with only a warning); for callers that reshape themselves."""
    try:
        arr = _numbers(data)
    except OverflowError:
        raise ControlInputError(_too_large(name)) from None
    except (TypeError, ValueError):
        raise ControlInputError(f"{name} must be numbers; got {data!r:.60}.") from None
    if np.iscomplexobj(arr):
        raise ControlInputError(f"{name} must be real; got complex values.")
    return arr


def as_vector(data, name: str, *, size: int | None = None, per: str = "state") -> np.ndarray:
    """Return ``data`` as a finite 1-D float array (a state or set point), or raise.

    ``per`` names what each entry stands for in the size error ("one per state").
    """
    # a short vector is shown in full; a long one (a signal on a time grid) as np.zeros(size)
    example = (f"{name} = [{', '.join(['0'] * (size or 2))}]" if (size or 2) <= 8
               else f"{name} = np.zeros({size})")
    if data is None:
        raise ControlInputError(f"{name} is missing (None); give "
                                f"{'a vector' if size is None else f'{size} numbers'} (one per "
                                f"{per}), e.g. {example}.")
    arr = as_matrix(data, name, column=True, kind="vector")
    if arr.shape[1] != 1:
        raise ControlInputError(
            f"{name} must be a vector (one column); got shape {_shape_text(arr.shape)}. Give a "
            f"flat list of numbers, e.g. {example}."
        )
    vec = arr[:, 0]
    if size is not None and vec.size != size:
        raise ControlInputError(
            f"{name} must have {size} {'entry' if size == 1 else 'entries'} (one per {per}); "
            f"got {vec.size}. For example "
            f"{example}."
        )
    return vec


def state_pair(A, B, *, a_name: str = "A", b_name: str = "B",
               real: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Validate a state matrix and an input matrix of matching sizes (real unless told)."""
    A = as_matrix(A, a_name, square=True, real=real)
    B = as_matrix(B, b_name, rows=A.shape[0], column=True,
                  rows_of=f"one per state, to match {a_name}", real=real)
    return A, B


def refuse_number_first(A, B, last, call: str, last_name: str, example: str) -> None:
    """ControlInputError for a call written with its last argument, a number, first
    (``c2d(0.1, A, B)``): A is one number and B, where A went, a square matrix of 2 or more
    states, or ``last`` (dt, k_u) an array of more than one number. Checked before A and B,
    whose own messages would blame B's rows. A one-state system with a misshapen last
    argument (``c2d(-1, 1, [0.1])``) is left to that argument's own message.

    Examples
    --------
    >>> from ctrlnb._validate import refuse_number_first
    >>> refuse_number_first(0.1, [[0, 1], [0, 0]], [[0], [1]], "c2d(A, B, dt)", "dt",
    ...                     "c2d(A, B, 0.1)")
    Traceback (most recent call last):
    ...
    ctrlnb.errors.ControlInputError: c2d(A, B, dt): A is the single number 0.1 and dt an ...
    >>> refuse_number_first(-1.0, 1.0, 0.1, "c2d(A, B, dt)", "dt", "c2d(A, B, 0.1)")  # one state
    >>> refuse_number_first(-1.0, 1.0, [0.1], "c2d(A, B, dt)", "dt", "c2d(A, B, 0.1)")
    """
    if not (finite_real(A) and ndim(last, last_name) >= 1):
        return
    try:
        shape = np.shape(B) if ndim(B, "B") == 2 else ()
    except ControlInputError:               # (a ragged B: state_pair says so)
        shape = ()
    looks_like_a = len(shape) == 2 and shape[0] == shape[1] >= 2
    if looks_like_a or np.size(last) > 1:
        raise ControlInputError(
            f"{call}: A is the single number {A!r:.20} and {last_name} an array of shape "
            f"{np.shape(last)}: the arguments look out of order. The call is {call}, with "
            f"{last_name} last, e.g. {example}.")


def refuse_text(value, name: str) -> None:
    """float() reads "10" as 10.0 and True as 1.0; a number typed as text, or a switch, is
    refused instead."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()                     # np.array("2"), np.array(True)
    if isinstance(value, str | bytes):
        raise ControlInputError(f"{name} must be a number; got the text {value!r}. Write the "
                                "number without quotes.")
    if isinstance(value, bool | np.bool_):
        raise ControlInputError(f"{name} must be a number; got {value!r}, a switch value.")


def _float(value, name: str) -> float:
    try:
        return float(value)
    except OverflowError:
        raise ControlInputError(_too_large(name)) from None
    except (TypeError, ValueError):
        refuse_symbols(name, value)
        raise ControlInputError(f"{name} must be a number; got {value!r}.") from None


def finite_scalar(value, name: str) -> float:
    """Return ``value`` as a finite float (any sign), or raise ControlInputError naming it."""
    refuse_text(value, name)
    v = _float(value, name)
    if not np.isfinite(v):
        raise ControlInputError(f"{name} must be a finite number; got {v!r}.")
    return v


def whole_number(value, name: str, *, minimum: int = 0, maximum: int | None = None,
                 advice: str = "") -> int:
    """Return ``value`` as an int from ``minimum`` to ``maximum``, or raise ControlInputError.

    Whole floats (``5.0``) are accepted; fractions, NaN, booleans and non-numbers are not.
    ``maximum`` keeps a loop over the value (steps of a simulation) from running for hours or
    filling the memory on a typo such as ``1e20``; ``advice`` follows its message.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ControlInputError(f"{name} must be a whole number; got {value!r}.")
    try:
        whole = math.isfinite(value) and value == int(value)
    except OverflowError:
        raise ControlInputError(_too_large(name)) from None
    if not whole:
        raise ControlInputError(f"{name} must be a whole number; got {value!r}.")
    if value < minimum:
        raise ControlInputError(f"{name} must be at least {minimum}; got {value!r}.")
    if maximum is not None and value > maximum:
        raise ControlInputError(f"{name} must be at most {maximum:,}; got {value!r:.12}. "
                                f"{advice}".rstrip())
    return int(value)


def positive_scalar(value, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite positive float, or raise ControlInputError."""
    refuse_text(value, name)
    v = _float(value, name)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = "zero or positive" if allow_zero else "positive"
        raise ControlInputError(f"{name} must be a finite, {bound} number; got {v!r}.")
    return v


def figure_size(figsize, caller: str) -> tuple[float, float]:
    """``figsize`` as positive finite (width, height) in inches, or ControlInputError."""
    try:
        refuse_text(figsize, f"{caller}: figsize")
        w, h = (float(v) for v in figsize)
    except (TypeError, ValueError):
        raise ControlInputError(f"{caller}: figsize must be (width, height) in inches, e.g. "
                                f"(7, 5); got {figsize!r:.40}.") from None
    if not (math.isfinite(w) and math.isfinite(h) and w > 0 and h > 0):
        raise ControlInputError(f"{caller}: figsize must be positive (width, height) in "
                                f"inches, e.g. (7, 5); got {figsize!r:.40}.")
    return w, h
