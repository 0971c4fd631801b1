"""Live slider explorers: ipywidgets controls driving one persistent matplotlib figure.

An :class:`Explorer` separates the three things a slider cell does:

``compute(**values) -> dict``
    Pure numbers, no plotting (simulate, place poles, ...). It may put a string under
    ``"warning"`` ("unstable: closed-loop pole at +0.5"); the explorer shows it on the figure.
``setup(fig) -> dict``
    Called **once**: create the axes and the artists (lines, texts, a
    :class:`ctrlnb.plotting.PolesArtist`) and return them in a dict.
``update(artists, data)``
    Called on every move: only ``set_data`` / ``set_text`` / ``set_poles`` on the artists.

The figure is a :class:`matplotlib.figure.Figure` built without pyplot, so nothing is shown
twice and no ``<Figure size ...>`` text appears. Each move renders it to PNG bytes that replace
the value of one :class:`ipywidgets.Image`: the picture is swapped in place, without flicker.
An exception in ``compute`` or ``update`` never reaches the notebook; it is shown on the
figure in a red banner ("Cannot compute: ...") and kept in :attr:`Explorer.last_error`.

When the environment variable ``CTRLNB_HANDOUT=1`` is set (the handout builder sets it),
displaying an explorer emits a self-contained HTML/JavaScript control instead: pre-rendered
frames, one ``<input type=range>`` per slider, no kernel and no network (see
:meth:`Explorer.to_html`).

Usage in a notebook (the widget cell carries the tag ``nbval-ignore-output``)::

    import numpy as np
    import ctrlnb
    from ctrlnb.plotting import eigenvalue_title, response_layout, update_response
    from ctrlnb.widgets import Explorer, Slider, Toggle, sweep

    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    t = np.linspace(0, 8, 201)

    def compute(p1, p2, far):
        K = ctrlnb.acker(A, B, [p1, p2])     # any ctrlnb computation (acker: p1 = p2 too)
        res = ctrlnb.simulate_feedback(A, B, K, [3, 0] if far else [1, 0], t)
        poles = np.linalg.eigvals(A - B @ K)
        data = {"t": res.t, "x": res.x, "u": res.u, "poles": poles,
                "title": eigenvalue_title(poles)}
        if res.diverged:
            data["warning"] = res.message
        return data

    def setup(fig):
        return response_layout(fig, states=("$x_1$", "$x_2$"), with_poles=True)

    def update(artists, data):
        update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"],
                        title=data["title"])

    ex = Explorer(compute, setup, update,
                  [Slider("p1", -6.0, -0.5, -2.0, step=0.1, description="pole 1"),
                   Slider("p2", -6.0, -0.5, -3.0, step=0.1, description="pole 2"),
                   Toggle("far", False, description="start at x0 = [3, 0]")],
                  title="Regulator: move the closed-loop poles")
    ex                                   # shows the sliders and the figure

In a test, move the controls without displaying anything::

    ex.set(p1=-1.0)                      # recomputes and redraws once
    assert ex.last_error is None and ex.data["poles"].size == 2
    assert all(err is None for _name, _value, err in sweep(ex))   # both ends of each slider

Benchmarks call :func:`time_redraw`.
"""

from __future__ import annotations

import base64
import contextlib
import ctypes
import hashlib
import html
import inspect
import io
import itertools
import json
import keyword
import math
import numbers
import os
import re
import statistics
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from ._calls import explains_bad_calls, nearest_name
from ._validate import figure_size, positive_scalar, whole_number
from .errors import ControlInputError

__all__ = [
    "Slider",
    "Toggle",
    "Choice",
    "Explorer",
    "SweepResult",
    "sweep",
    "discrete_settings",
    "layout_problems",
    "spoken_label",
    "slider_moves",
    "time_redraw",
    "handout_mode",
    "HANDOUT_BYTES",
    "HANDOUT_ENV",
    "PIXEL_RATIO_ENV",
]

HANDOUT_ENV = "CTRLNB_HANDOUT"
"""Name of the environment variable that switches displays to the offline HTML control."""

PIXEL_RATIO_ENV = "CTRLNB_PIXEL_RATIO"
"""Name of the environment variable giving explorers' default ``pixel_ratio`` (e.g. ``2``)."""

_ERROR_STYLE = {"fc": "#c62828", "color": "white"}
_WARNING_STYLE = {"fc": "#f9a825", "color": "black"}
_BANNER_CHARS_PER_INCH = 12.5  # 10 pt DejaVu Sans: the banner stays on one line
_BANNER_INCHES = 0.3  # height of the strip kept free for the banner
_LIVE_SECONDS = 0.25  # continuous_update="auto": redraw while dragging when faster than this
_FULL_FRAMES = 5  # fewest frames per slider drawn so the toggles and choices keep their setting

HANDOUT_BYTES = 2_500_000
"""Default size budget of one offline explorer (:meth:`Explorer.to_html`): two fit a 5 MB page."""
_explorer_counter = itertools.count(1)


def handout_mode() -> bool:
    """Return True when displays should emit the offline HTML control (``CTRLNB_HANDOUT=1``).

    Examples
    --------
    >>> import os
    >>> from ctrlnb.widgets import handout_mode
    >>> saved = os.environ.pop("CTRLNB_HANDOUT", None)      # put back at the end
    >>> handout_mode()
    False
    >>> os.environ["CTRLNB_HANDOUT"] = "1"
    >>> handout_mode()
    True
    >>> del os.environ["CTRLNB_HANDOUT"]
    >>> if saved is not None:
    ...     os.environ["CTRLNB_HANDOUT"] = saved
    """
    return os.environ.get(HANDOUT_ENV, "").strip().lower() in {"1", "true", "yes", "on"}


# --------------------------------------------------------------------------- BLAS threads


class _BlasThreads:
    """Set the thread count of the OpenBLAS copies numpy and scipy loaded (Linux; else no-op).

    A state-space compute multiplies 2x2 to 5x5 matrices: a multithreaded BLAS is slower on
    them, and its worker threads keep spinning after each call, stealing the CPU from the
    drawing that follows (measured here: compute 33 ms with 2 threads, 6 ms with 1, and the
    next render about 40 % slower). No dependency: the libraries' own
    ``*openblas_set_num_threads*`` symbols are called through ctypes.
    """

    _SYMBOLS = (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
                ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
                ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
                ("openblas_get_num_threads", "openblas_set_num_threads"))

    def __init__(self):
        self._paths: frozenset = frozenset()
        self._funcs: list = []

    def scan(self) -> None:
        """Find the OpenBLAS libraries loaded so far (cheap; call again after new imports)."""
        try:
            with open("/proc/self/maps") as maps:
                paths = frozenset(line.split()[-1] for line in maps
                                  if "openblas" in line.lower() and ".so" in line)
        except OSError:
            return
        if paths == self._paths:
            return
        funcs = []
        for path in sorted(paths):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for get_name, set_name in self._SYMBOLS:
                get, put = getattr(lib, get_name, None), getattr(lib, set_name, None)
                if get is not None and put is not None:
                    get.restype, put.argtypes = ctypes.c_int, [ctypes.c_int]
                    funcs.append((get, put))
                    break
        self._paths, self._funcs = paths, funcs

    @contextlib.contextmanager
    def limit(self, threads: int | None):
        """Run the block with at most ``threads`` BLAS threads (None: leave them alone)."""
        if threads is None or not self._funcs:
            yield
            return
        saved = [(get(), put) for get, put in self._funcs]
        for _, put in saved:
            put(int(threads))
        try:
            yield
        finally:
            for n, put in saved:
                put(n)


_BLAS = _BlasThreads()


# --------------------------------------------------------------------------- controls


def _pixel_ratio(value) -> float:
    """``Explorer(pixel_ratio=...)`` checked; None reads :data:`PIXEL_RATIO_ENV` (default 1).

    >>> _pixel_ratio(2), _pixel_ratio(None) if PIXEL_RATIO_ENV not in os.environ else 1.0
    (2.0, 1.0)
    """
    source = "pixel_ratio"
    if isinstance(value, bool | np.bool_):
        value = repr(bool(value))  # a switch, not a ratio: refused below
    if value is None:
        value = os.environ.get(PIXEL_RATIO_ENV, "").strip() or 1.0
        source = f"the environment variable {PIXEL_RATIO_ENV}"
    try:
        ratio = float(value)
    except (TypeError, ValueError):
        ratio = math.nan
    if not 1.0 <= ratio <= 4.0:
        hint = (f" Unset it, or set it to e.g. 2 ({PIXEL_RATIO_ENV}=2 make lab), and restart "
                "JupyterLab." if source != "pixel_ratio" else " Use 2 for a high-DPI screen.")
        raise ControlInputError(f"Explorer: {source} must be a number from 1 to 4 (image "
                                f"pixels per CSS pixel); got {value!r}.{hint}")
    return ratio


def _check_name(name, kind: str) -> str:
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise ControlInputError(
            f"{kind} name must be a Python identifier and not a keyword such as 'lambda' (it "
            f"is passed to compute as a keyword argument); got {name!r}. Try e.g. "
            f"{kind}('p1', ...) or {kind}('lam', ...)."
        )
    return name


def _set_description(control, kind: str) -> None:
    """Default ``control.description`` to its name; refuse anything but text (ipywidgets would
    only refuse it when the explorer is displayed, as a traitlets error)."""
    if control.description is None:
        object.__setattr__(control, "description", control.name)
    elif not isinstance(control.description, str):
        raise ControlInputError(
            f"{kind} {control.name!r}: description must be text (the label shown beside the "
            f"control); got {control.description!r}. Write it in quotes, e.g. "
            f"description='pole 1', or leave it out to show the name.")


_MAX_POSITIONS = 1e6   # a slider with more positions than this cannot be stepped through
_MAX_PIXELS = 8000     # the widest live figure an explorer draws (before the pixel ratio)


def _real(value, what: str) -> float | int:
    """``value`` as a Python int or float (NumPy and sympy numbers too), or ControlInputError."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ControlInputError(f"{what} must be a real number; got {value!r}.")
    if not math.isfinite(value):
        raise ControlInputError(f"{what} must be finite; got {value!r}.")
    return int(value) if isinstance(value, numbers.Integral) else float(value)


@dataclass(frozen=True)
class Slider:
    """A numeric slider: an ``ipywidgets.FloatSlider`` (``IntSlider`` when all are ints).

    Parameters
    ----------
    name : str
        Keyword passed to ``compute`` (a Python identifier).
    min, max : float
        The ends of the range; ``min < max``.
    value : float
        The default, inside ``[min, max]``.
    step : float, optional
        The slider increment; default ``(max - min) / 100`` (1 for an integer slider).
    description : str, optional
        The label shown beside the slider (may contain ``$...$`` LaTeX); default ``name``.
    readout_format : str, optional
        Format of the number shown, e.g. ``".2f"``; default from the number of decimals of
        ``step``.
    continuous_update : bool, optional
        Redraw while dragging (True) or on release (False); default: the explorer's choice.
    marks : sequence of float, optional
        Values the offline handout always draws, besides its evenly spaced positions and the
        default: the values a "Try this" prompt names (07's ``K_u = 0.5``). The live slider
        is unchanged.

    Raises
    ------
    ControlInputError
        If ``name`` is not a Python identifier (or is a keyword), ``min`` or ``max`` is not
        finite, ``min >= max``, ``value`` or a mark is outside the range, ``step`` is not
        positive, is larger than ``max - min`` or smaller than a millionth of it,
        ``description`` is not text or ``continuous_update`` is not True, False or None.

    Examples
    --------
    >>> from ctrlnb import Slider
    >>> s = Slider("p1", -6, -0.5, -2, step=0.5)
    >>> s.step, s.readout_format
    (0.5, '.1f')
    >>> Slider("k", 0, 10, 20)
    Traceback (most recent call last):
        ...
    ctrlnb.errors.ControlInputError: Slider 'k': value must lie inside [min, max] = [0, 10]; ...
    """

    name: str
    min: float
    max: float
    value: float
    step: float | None = None
    description: str | None = None
    readout_format: str | None = None
    continuous_update: bool | None = None
    marks: tuple = ()

    def __post_init__(self):
        _check_name(self.name, "Slider")
        label = f"Slider {self.name!r}"
        lo = _real(self.min, f"{label}: min")
        hi = _real(self.max, f"{label}: max")
        val = _real(self.value, f"{label}: value")
        if not lo < hi:
            raise ControlInputError(
                f"{label}: min must be smaller than max; got min = {lo!r}, max = {hi!r}. "
                "Swap them, or widen the range."
            )
        if not lo <= val <= hi:
            raise ControlInputError(
                f"{label}: value must lie inside [min, max] = [{lo!r}, {hi!r}]; got {val!r}. "
                f"Start it at a value from {lo!r} to {hi!r} (or, writing an explorer, widen "
                "its range)."
            )
        if not math.isfinite(hi - lo):
            raise ControlInputError(f"{label}: the range [{lo!r}, {hi!r}] is too wide to "
                                    "step through; choose a narrower one.")
        integer = all(isinstance(v, numbers.Integral) for v in (lo, hi, val)) and (
            self.step is None or isinstance(self.step, numbers.Integral))
        if self.step is None:
            step = 1 if integer else (hi - lo) / 100
        else:
            step = _real(self.step, f"{label}: step")
            if step <= 0 or step > hi - lo or (hi - lo) / step > _MAX_POSITIONS:
                raise ControlInputError(
                    f"{label}: step must be positive, at most max - min = {hi - lo!r} and at "
                    f"least (max - min) / {_MAX_POSITIONS:g}; got {step!r}."
                )
        fmt = self.readout_format
        if fmt is None:
            fmt = "d" if integer else f".{_decimals(step)}f"
        else:
            try:
                format(val, fmt) if isinstance(fmt, str) else None
            except ValueError:
                fmt = None
            if not isinstance(fmt, str):
                raise ControlInputError(f"{label}: readout_format must be a format string such "
                                        f"as '.2f' or 'd'; got {self.readout_format!r}.")
        cu = self.continuous_update
        if cu is not None and not isinstance(cu, bool | np.bool_):
            raise ControlInputError(
                f"{label}: continuous_update must be True (redraw while dragging), False "
                f"(redraw on release) or None (the explorer's choice); got {cu!r}.")
        for field, v in (("min", lo), ("max", hi), ("value", val), ("step", step),
                         ("readout_format", fmt),
                         ("continuous_update", None if cu is None else bool(cu))):
            object.__setattr__(self, field, v)
        _set_description(self, "Slider")
        marks = self.marks
        if (isinstance(marks, str | bytes | numbers.Number) or not isinstance(marks, Iterable)
                or np.ndim(marks) == 0 and isinstance(marks, np.ndarray)):
            raise ControlInputError(f"{label}: marks lists values of the slider, e.g. "
                                    f"marks=({val!r},); got {marks!r:.40}.")
        checked = set()
        for m in tuple(marks):                       # a generator is read once
            v = _real(m, f"{label}: a mark")
            if not lo <= v <= hi:
                raise ControlInputError(f"{label}: the mark {m!r} lies outside [min, max] = "
                                        f"[{lo!r}, {hi!r}]; marks are values of the slider.")
            on_grid = _snap(v, self)
            if abs(on_grid - v) > 1e-9 * step:
                raise ControlInputError(f"{label}: the mark {m!r} is not on the slider's steps "
                                        f"of {step:g} from {lo:g}, so the live slider cannot "
                                        f"reach it; use {on_grid!r}, or a finer step.")
            checked.add(self.check(v))
        object.__setattr__(self, "marks", tuple(sorted(checked)))

    @property
    def integer(self) -> bool:
        """True when min, max, value and step are all integers (an ``IntSlider``)."""
        return all(isinstance(v, numbers.Integral) for v in (self.min, self.max, self.value,
                                                              self.step))

    def check(self, value):
        """Return ``value`` if it is a number inside the range, else raise ControlInputError.

        Examples
        --------
        >>> from ctrlnb import Slider
        >>> Slider("p1", -6, -0.5, -2).check(-3)
        -3.0
        >>> Slider("n", 1, 10, 2).check(2.7)
        Traceback (most recent call last):
            ...
        ctrlnb.errors.ControlInputError: Slider 'n' takes whole numbers ... got 2.7. Try 3.
        """
        value = _real(value, f"Slider {self.name!r}: value")
        if not self.min <= value <= self.max:
            raise ControlInputError(
                f"Slider {self.name!r}: value must lie inside [min, max] = "
                f"[{self.min!r}, {self.max!r}]; got {value!r}."
            )
        if self.integer:
            if value != round(value):
                raise ControlInputError(
                    f"Slider {self.name!r} takes whole numbers (it is an integer slider); got "
                    f"{value!r}. Try {round(value)}.")
            return int(round(value))
        return float(value)

    def label(self, value) -> str:
        """The readout of ``value`` as the slider shows it.

        Examples
        --------
        >>> from ctrlnb import Slider
        >>> Slider("p1", -6, -0.5, -2, step=0.5).label(-2.25)
        '-2.2'
        """
        return format(value, self.readout_format)

    def _widget(self, continuous_update: bool):
        import ipywidgets as widgets

        cls = widgets.IntSlider if self.integer else widgets.FloatSlider
        cu = self.continuous_update if self.continuous_update is not None else continuous_update
        return cls(value=self.value, min=self.min, max=self.max, step=self.step,
                   description=self.description, readout_format=self.readout_format,
                   continuous_update=cu, style={"description_width": "initial"},
                   layout=widgets.Layout(width="98%"))


_NOT_ITEMS = (np.ndarray, list, dict, set)  # not one option of a Choice


def _same(a, b) -> bool:
    """``a == b`` as one bool; False when the comparison is not one (a NumPy number against a
    tuple compares element-wise)."""
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def _decimals(step: float) -> int:
    """Decimals needed to show multiples of ``step`` (0.25 -> 2, 0.1 -> 1, 5 -> 0)."""
    for d in range(5):
        if abs(step * 10**d - round(step * 10**d)) < 1e-9 * max(1.0, step * 10**d):
            return d
    return 4


Slider.__init__ = explains_bad_calls(Slider.__init__)   # Slider(mark=...): did you mean marks=?


@dataclass(frozen=True)
class Toggle:
    """An on/off switch (an ``ipywidgets.Checkbox``); ``compute`` receives a bool.

    Parameters
    ----------
    name : str
        Keyword passed to ``compute``.
    value : bool, default False
        The default state.
    description : str, optional
        The label; default ``name``.

    Examples
    --------
    >>> from ctrlnb import Toggle
    >>> Toggle("anti_windup", True).options
    (False, True)
    """

    name: str
    value: bool = False
    description: str | None = None

    def __post_init__(self):
        _check_name(self.name, "Toggle")
        if not isinstance(self.value, bool | np.bool_):
            raise ControlInputError(f"Toggle {self.name!r}: value must be True or False; "
                                    f"got {self.value!r}.")
        object.__setattr__(self, "value", bool(self.value))
        _set_description(self, "Toggle")

    @property
    def options(self) -> tuple:
        """The two states, ``(False, True)``."""
        return (False, True)

    def check(self, value) -> bool:
        """Return ``value`` as a bool, or raise ControlInputError.

        Examples
        --------
        >>> from ctrlnb import Toggle
        >>> Toggle("integrator", True).check(False)
        False
        >>> Toggle("integrator", True).check("False")
        Traceback (most recent call last):
            ...
        ctrlnb.errors.ControlInputError: Toggle 'integrator': value must be True or False; ...
        """
        if not isinstance(value, bool | np.bool_):
            raise ControlInputError(f"Toggle {self.name!r}: value must be True or False; "
                                    f"got {value!r}.")
        return bool(value)

    def label(self, value) -> str:
        """``"on"`` or ``"off"``.

        Examples
        --------
        >>> from ctrlnb import Toggle
        >>> Toggle("integrator", True).label(True)
        'on'
        """
        return "on" if value else "off"

    def _widget(self, continuous_update: bool):
        import ipywidgets as widgets

        return widgets.Checkbox(value=self.value, description=self.description, indent=False)


Toggle.__init__ = explains_bad_calls(Toggle.__init__)


@dataclass(frozen=True)
class Choice:
    """A drop-down list (an ``ipywidgets.Dropdown``); ``compute`` receives the chosen value.

    Parameters
    ----------
    name : str
        Keyword passed to ``compute``.
    options : sequence or mapping
        The values to choose from, or a mapping ``{label: value}``.
    value : optional
        The default; must be one of the values. Default: the first.
    description : str, optional
        The label; default ``name``.

    Examples
    --------
    >>> from ctrlnb import Choice
    >>> c = Choice("method", {"Ackermann": "acker", "place": "place"})
    >>> c.options, c.value, c.label("place")
    (('acker', 'place'), 'acker', 'place')
    """

    name: str
    options: Sequence | Mapping
    value: Any = None
    description: str | None = None

    def __post_init__(self):
        _check_name(self.name, "Choice")
        opts = self.options
        if isinstance(opts, Mapping):
            labels, values = tuple(str(k) for k in opts), tuple(opts.values())
        elif isinstance(opts, Sequence) and not isinstance(opts, str):
            values = tuple(opts)
            labels = tuple(str(v) for v in values)
        else:
            raise ControlInputError(f"Choice {self.name!r}: options must be a list of values or "
                                    f"a dict {{label: value}}; got {opts!r}.")
        if not values:
            raise ControlInputError(f"Choice {self.name!r}: options is empty; give at least one.")
        for label, v in zip(labels, values, strict=True):
            if isinstance(v, _NOT_ITEMS):
                raise ControlInputError(
                    f"Choice {self.name!r}: each option's value must be a single item (a "
                    f"number, text, True/False or a tuple); {label!r} is a "
                    f"{type(v).__name__}. Give a name, e.g. {{'slow': 'slow'}}, and look the "
                    "array up in compute.")
        for label, v in zip(labels, values, strict=True):
            if not _same(v, v):
                raise ControlInputError(
                    f"Choice {self.name!r}: option {label!r} is {v!r}, which never equals "
                    "itself (NaN is not a number), so it could never be chosen. Give it a "
                    "name instead, e.g. {'none': 'none'}, and handle that name in compute.")
        for i, v in enumerate(values):
            twin = next((j for j in range(i) if _same(values[j], v)), None)
            if twin is not None:
                raise ControlInputError(
                    f"Choice {self.name!r}: the options must be different values; "
                    f"{labels[twin]!r} and {labels[i]!r} both stand for {v!r}. Give each "
                    "option its own value, or drop one of the two.")
        object.__setattr__(self, "options", values)
        object.__setattr__(self, "_labels", labels)
        object.__setattr__(self, "value", values[0] if self.value is None else
                           self.check(self.value))
        _set_description(self, "Choice")

    def check(self, value):
        """Return ``value`` if it is one of the options, else raise ControlInputError.

        Examples
        --------
        >>> from ctrlnb import Choice
        >>> c = Choice("method", {"Ackermann": "acker", "place": "place"})
        >>> c.check("place")
        'place'
        >>> c.check("Ackermann")          # a label is not a value
        Traceback (most recent call last):
            ...
        ctrlnb.errors.ControlInputError: Choice 'method': value must be one of ... 'acker'.
        """
        self._index(value)
        return value

    def label(self, value) -> str:
        """The label shown for ``value``.

        Examples
        --------
        >>> from ctrlnb import Choice
        >>> c = Choice("method", {"Ackermann": "acker", "place": "place"})
        >>> c.label("acker")
        'Ackermann'
        >>> c.label("Ackermann")          # label() takes a value, not a label
        Traceback (most recent call last):
            ...
        ctrlnb.errors.ControlInputError: Choice 'method': label(value) takes one of ... 'acker'.
        """
        return self._labels[self._index(value, "label(value) takes one of the values")]

    def _index(self, value, expected: str = "value must be one of") -> int:
        """The position of ``value`` among the options, or a ControlInputError listing them
        after ``expected`` (what the caller takes: "value must be one of")."""
        if isinstance(value, np.ndarray) and value.ndim == 0:
            value = value.item()                 # np.array('acker'): one item
        if isinstance(value, _NOT_ITEMS):
            raise ControlInputError(
                f"Choice {self.name!r}: {expected} {list(self.options)}, a single item; got "
                f"{type(value).__name__} {value!r:.60}. Give one of the options, e.g. "
                f"{self.options[0]!r}.")
        found = next((i for i, v in enumerate(self.options) if _same(value, v)), None)
        if found is not None:
            return found
        hint = ""
        if isinstance(value, str) and value in self._labels:
            named = self.options[self._labels.index(value)]
            hint = f", the label of {named!r}: give the value, {named!r}"
        raise ControlInputError(f"Choice {self.name!r}: {expected} {list(self.options)}; "
                                f"got {value!r}{hint}.")

    def _widget(self, continuous_update: bool):
        import ipywidgets as widgets

        return widgets.Dropdown(options=list(zip(self._labels, self.options, strict=True)),
                                value=self.value, description=self.description,
                                style={"description_width": "initial"})


Choice.__init__ = explains_bad_calls(Choice.__init__)

Control = Slider | Toggle | Choice


# --------------------------------------------------------------------------- explorer


def _check_compute_takes(compute, names: list[str]) -> None:
    """ControlInputError unless ``compute(**{name: value})`` fits the controls' names: each
    name is a parameter (or compute takes ``**kwargs``) and every required parameter is a
    control. Caught here, a misspelt name is one clear error instead of a banner on every move.
    """
    try:
        params = inspect.signature(compute).parameters.values()
    except (TypeError, ValueError):               # a builtin or C function: nothing to check
        return
    kinds = inspect.Parameter
    by_keyword = (kinds.POSITIONAL_OR_KEYWORD, kinds.KEYWORD_ONLY)
    named = {p.name for p in params if p.kind in by_keyword}
    takes_any = any(p.kind is kinds.VAR_KEYWORD for p in params)
    unknown = [] if takes_any else [n for n in names if n not in named]
    required = [p.name for p in params
                if p.default is kinds.empty and p.kind in by_keyword and p.name not in names]
    if unknown or required:
        takes = ", ".join(p.name for p in params) or "nothing"
        raise ControlInputError(
            f"Explorer: compute is called as compute(**values) with one keyword per control "
            f"({', '.join(names)}), but it takes ({takes})"
            + (f"; no parameter for {unknown}" if unknown else "")
            + (f"; no control for its required {required}" if required else "")
            + ". Name each control like a parameter of compute (or give it a default).")


class Explorer:
    """Controls and one persistent figure, redrawn in place when a control moves.

    Parameters
    ----------
    compute : callable
        ``compute(**values) -> dict``: pure numbers for the current control values. A string
        (or list of strings) under ``"warning"`` is shown on the figure in an amber banner.
    setup : callable
        ``setup(fig) -> dict``: called once with the :class:`~matplotlib.figure.Figure`;
        creates the axes and artists and returns them (e.g.
        :func:`ctrlnb.plotting.response_layout`).
    update : callable
        ``update(artists, data)``: moves the artists to the new data (``set_data``,
        ``set_text``, :meth:`ctrlnb.plotting.PolesArtist.set_poles`); no new artists.
    controls : sequence of Slider, Toggle or Choice
        One control per keyword argument of ``compute``; names must be unique.
    figsize : (float, float), default (8, 5)
        Figure size in inches.
    dpi : float, default 90
        Size of the live image on the page: figsize x dpi CSS pixels.
    pixel_ratio : float, optional
        Image pixels per CSS pixel, from 1 to 4. On a high-DPI ("retina") screen, 2 draws the
        live image as sharp as the screen can show it, at the cost of a slower redraw and a
        larger PNG per move (``make bench`` measures both, "Sharper live images"). Default:
        the environment variable ``CTRLNB_PIXEL_RATIO`` if it is set, else 1.
    title : str, optional
        A figure title (``fig.suptitle``).
    continuous_update : bool or "auto", default "auto"
        Redraw while a slider is dragged. ``"auto"``: True when the first redraw took less
        than 0.25 s, otherwise redraw on release (a slow compute would lag behind the mouse).
        A fast drag does not queue one redraw per step: ipywidgets' front end keeps one state
        update per widget in flight and merges the moves made meanwhile into the next, so the
        kernel computes the first value, then, whenever it is free, the slider's value by then
        (``tests/browser/test_lab.py`` counts 4 computes for 40 quick steps).
    layout : {"tight", None}, default "tight"
        ``"tight"``: one ``fig.tight_layout()`` after the first draw. A layout engine set by
        ``setup`` (``fig.set_layout_engine("constrained")``) is likewise run once, then
        frozen, so no redraw pays for layout. None: ``setup`` places the axes itself.
    controls_position : {"left", "top"}, default "left"
        Where the controls go relative to the figure.
    handout_frames : int, default 9
        Frames per slider in the offline HTML control (see :meth:`to_html`).
    handout_dpi : float, default 80
        Resolution of the offline frames (128-colour PNGs: about 10 kB each at 8 x 5 in).
    blas_threads : int or None, default 1
        BLAS threads while ``compute`` runs. One is fastest for the small matrices of this
        course, and it keeps idle BLAS threads from spinning during the redraw that follows;
        None leaves the BLAS configuration alone.

    Raises
    ------
    ControlInputError
        For invalid arguments (duplicate control names, a setup that returns no dict, ...).
        An exception inside ``setup`` propagates (the figure cannot be built); exceptions in
        ``compute`` and ``update`` never do.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The one figure, created once (its ``dpi`` is ``dpi x pixel_ratio``).
    dpi, pixel_ratio : float
        As given (``pixel_ratio`` resolved from the environment).
    artists : dict
        What ``setup`` returned.
    data : dict or None
        The last result of ``compute``; None if it raised for the current values.
    last_error : str or None
        The message of the red banner, or None when the last redraw succeeded.
    message : str
        The full text of the banner (error or warning), "" when there is none; a banner too
        long for one line is shortened with "..." on the figure and shown in full under it.
    banner : str
        The banner text currently on the figure ("" when none).
    png : bytes
        The last rendered PNG.
    widget : ipywidgets.Box
        The controls and the image (what a notebook displays).

    Examples
    --------
    >>> import numpy as np
    >>> from ctrlnb import Explorer, Slider, Toggle
    >>> t = np.linspace(0, 5, 51)
    >>> def compute(a, damped):
    ...     if a == 0:
    ...         raise ValueError("a must not be zero")
    ...     y = np.exp(-t if damped else 0 * t) * np.sin(a * t)
    ...     data = {"t": t, "y": y, "peak": float(np.max(np.abs(y)))}
    ...     if a > 3:
    ...         data["warning"] = "fast oscillation"
    ...     return data
    >>> def setup(fig):
    ...     ax = fig.add_subplot()
    ...     (line,) = ax.plot([], [])
    ...     ax.set_xlim(0, 5); ax.set_ylim(-1.1, 1.1)
    ...     return {"line": line}
    >>> def update(artists, data):
    ...     artists["line"].set_data(data["t"], data["y"])
    >>> ex = Explorer(compute, setup, update,
    ...               [Slider("a", 0.0, 4.0, 1.0, step=0.5), Toggle("damped", True)])
    >>> fig = ex.figure
    >>> ex.set(a=2.0)
    >>> ex.values, round(ex.data["peak"], 3), ex.last_error
    ({'a': 2.0, 'damped': True}, 0.512, None)
    >>> ex.set(a=0.0)              # compute raises: shown on the figure, not raised
    >>> ex.data is None, ex.last_error
    (True, 'Cannot compute: a must not be zero')
    >>> ex.set(a=4.0); ex.banner
    'Warning: fast oscillation'
    >>> ex.figure is fig and ex.png.startswith(b"\\x89PNG")
    True
    """

    @explains_bad_calls
    def __init__(self, compute: Callable[..., Mapping], setup: Callable[[Figure], Mapping],
                 update: Callable[[Mapping, Mapping], None], controls: Sequence[Control], *,
                 figsize: tuple[float, float] = (8, 5), dpi: float = 90,
                 pixel_ratio: float | None = None,
                 title: str | None = None, continuous_update: bool | str = "auto",
                 layout: str | None = "tight", controls_position: str = "left",
                 handout_frames: int = 9, handout_dpi: float = 80,
                 blas_threads: int | None = 1):
        for fname, f in (("compute", compute), ("setup", setup), ("update", update)):
            if not callable(f):
                raise ControlInputError(f"Explorer: {fname} must be a function; got {f!r}.")
        if isinstance(controls, Slider | Toggle | Choice):
            controls = [controls]
        if not isinstance(controls, Iterable) or isinstance(controls, str | Mapping):
            raise ControlInputError(f"Explorer: controls must be a list of Slider, Toggle or "
                                    f"Choice; got {controls!r:.60}.")
        controls = tuple(controls)
        if not controls:
            raise ControlInputError("Explorer: controls is empty; give at least one Slider, "
                                    "Toggle or Choice.")
        for c in controls:
            if not isinstance(c, Slider | Toggle | Choice):
                raise ControlInputError(f"Explorer: every control must be a Slider, Toggle or "
                                        f"Choice; got {c!r}.")
        names = [c.name for c in controls]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ControlInputError(f"Explorer: control names must be unique; {dupes} repeat.")
        _check_compute_takes(compute, names)
        if layout not in ("tight", None):
            raise ControlInputError(f"Explorer: layout must be 'tight' or None; got {layout!r}.")
        if controls_position not in ("left", "top"):
            raise ControlInputError("Explorer: controls_position must be 'left' or 'top'; "
                                    f"got {controls_position!r}.")
        if continuous_update not in (True, False, "auto"):
            raise ControlInputError("Explorer: continuous_update must be True, False or 'auto'; "
                                    f"got {continuous_update!r}.")
        w, h = figure_size(figsize, "Explorer")
        dpi = positive_scalar(dpi, "Explorer: dpi (dots per inch, e.g. 90)")
        if max(w, h) * dpi > _MAX_PIXELS:
            raise ControlInputError(f"Explorer: figsize x dpi = ({w:g} x {h:g} in) x {dpi:g} "
                                    f"would be over {_MAX_PIXELS} pixels wide; use a dpi near 90.")
        handout_dpi = positive_scalar(handout_dpi, "Explorer: handout_dpi (e.g. 80)")
        handout_frames = whole_number(handout_frames, "Explorer: handout_frames (frames per "
                                      "slider, at least the two ends)", minimum=2)
        if blas_threads is not None:
            blas_threads = whole_number(blas_threads, "Explorer: blas_threads", minimum=1)
        ratio = _pixel_ratio(pixel_ratio)

        self._compute, self._setup, self._update = compute, setup, update
        self.controls: tuple[Control, ...] = controls
        self._by_name = {c.name: c for c in controls}
        self._values = {c.name: c.value for c in controls}
        self.title = title
        self._position = controls_position
        self.handout_frames = handout_frames
        self.handout_dpi = handout_dpi
        self.blas_threads = blas_threads
        _BLAS.scan()
        self._id = next(_explorer_counter)

        self.dpi = float(dpi)
        self.pixel_ratio = ratio
        self.figure = Figure(figsize=(w, h), dpi=self.dpi * ratio)
        self._canvas = FigureCanvasAgg(self.figure)
        if title:
            self.figure.suptitle(title)
        artists = setup(self.figure)
        if not isinstance(artists, Mapping):
            raise ControlInputError(f"Explorer: setup(fig) must return a dict of artists; got "
                                    f"{type(artists).__name__}. End setup with e.g. "
                                    "`return {'line': line}`.")
        self.artists = artists
        self._banner = self.figure.text(
            0.5, 0.995, "", ha="center", va="top", fontsize=10, zorder=100,
            visible=False, bbox={"boxstyle": "round,pad=0.4", "ec": "none", "fc": "white"})
        self._buffer = io.BytesIO()
        self.data: dict | None = None
        self.last_error: str | None = None
        self.message: str = ""
        self.png: bytes = b""
        self._image = None
        self._widget = None
        self._suspend = False

        self._apply(self._values, layout=layout)
        # Every axes' limits at the defaults: an offline frame starts from them, so that axes
        # that only widen ("grow") show the same frame however many were drawn before it.
        self._start_limits = [(ax, ax.get_xlim(), ax.get_ylim()) for ax in self.figure.axes]
        # The one-off layout pass (which also loads the fonts) is not part of a redraw: judge
        # "auto" on the compute and the render that followed it, without a second redraw.
        elapsed = self._redraw_seconds
        _BLAS.scan()  # libraries the first compute imported
        if continuous_update == "auto" and elapsed >= _LIVE_SECONDS:
            self._apply(self._values)  # a cold first compute (imports, code generation)
            elapsed = self._redraw_seconds
        self.continuous_update = (elapsed < _LIVE_SECONDS) if continuous_update == "auto" \
            else bool(continuous_update)

    # -- public API -------------------------------------------------------------------

    @property
    def values(self) -> dict:
        """The current control values, ``{name: value}`` (a copy)."""
        return dict(self._values)

    @property
    def defaults(self) -> dict:
        """The controls' default values, ``{name: value}``."""
        return {c.name: c.value for c in self.controls}

    @property
    def banner(self) -> str:
        """The banner text on the figure ("" when nothing is wrong)."""
        return self._banner.get_text() if self._banner.get_visible() else ""

    def set(self, **values) -> None:
        """Move controls programmatically, then recompute and redraw once.

        Parameters
        ----------
        **values
            ``name=value`` for any of the controls; the others keep their values.

        Raises
        ------
        ControlInputError
            For an unknown name or a value outside a control's range (a programming error,
            unlike exceptions in ``compute``, which are shown on the figure).
        """
        checked = {}
        for name, value in values.items():
            if name not in self._by_name:
                near = nearest_name(name, list(self._by_name))
                raise ControlInputError(
                    f"Explorer.set: no control named {name!r}"
                    f"{f'; did you mean {near}=?' if near else '.'} The controls are "
                    f"{list(self._by_name)}.")
            checked[name] = self._by_name[name].check(value)
        if not checked:
            return
        new = {**self._values, **checked}
        if self._widget is not None:
            self._suspend = True
            try:
                for name, value in checked.items():
                    self._control_widgets[name].value = value
            finally:
                self._suspend = False
        self._apply(new)

    def redraw(self) -> None:
        """Recompute and redraw for the current values (e.g. after changing a global)."""
        self._apply(self._values)

    @property
    def widget(self):
        """The ``ipywidgets`` box holding the controls and the image (built on first use)."""
        if self._widget is None:
            self._build_widget()
        return self._widget

    @property
    def image(self):
        """The ``ipywidgets.Image`` whose value is swapped on every redraw."""
        self.widget  # noqa: B018 -- builds the widgets
        return self._image

    @property
    def control_widgets(self) -> dict:
        """``{name: ipywidget}`` for each control."""
        self.widget  # noqa: B018 -- builds the widgets
        return dict(self._control_widgets)

    def _repr_mimebundle_(self, include=None, exclude=None):
        if handout_mode():
            return {"text/html": self.to_html(), "text/plain": repr(self)}
        bundle = self.widget._repr_mimebundle_(include=include, exclude=exclude)
        if isinstance(bundle, dict) and "text/plain" in bundle:
            bundle["text/plain"] = repr(self)  # short and stable, not the widget tree
        return bundle

    def __repr__(self) -> str:
        w, h = self.figure.get_size_inches()
        return (f"<Explorer with controls {', '.join(self._by_name)}; "
                f"one {w:g}x{h:g} in figure>")

    # -- the redraw path ----------------------------------------------------------------

    def _run_compute(self, values: Mapping) -> tuple[dict | None, str | None, str | None]:
        """``compute(**values)`` caught: (data or None, error text, text of caught warnings)."""
        try:
            with warnings.catch_warnings(record=True) as caught, \
                    _BLAS.limit(self.blas_threads):
                warnings.simplefilter("always")
                data = self._compute(**values)
            if not isinstance(data, Mapping):
                raise TypeError(f"compute must return a dict; it returned "
                                f"{type(data).__name__}")
        except Exception as exc:  # shown on the figure, never raised into the notebook
            return None, "Cannot compute: " + _describe(exc), None
        caught_text = "; ".join(dict.fromkeys(str(w.message) for w in caught)) or None
        return data, None, caught_text

    def _apply(self, values: Mapping, outcome: tuple | None = None, *,
               layout: str | None = None, render: bool = True) -> None:
        """Compute, update, banner, render, assign: one pass, one render.

        ``outcome`` (a result of :meth:`_run_compute`) replaces the compute step: that is the
        benchmark floor, the same path with the compute results cached. ``render=False``
        leaves the live image alone (an offline frame is saved at its own resolution).
        """
        self._values = dict(values)
        start = time.perf_counter()
        data, error, warning = self._run_compute(self._values) if outcome is None else outcome
        self.data = data
        if data is not None:
            try:
                self._update(self.artists, data)
            except Exception as exc:  # shown on the figure, never raised into the notebook
                error = "Cannot draw: " + _describe(exc)
            warning = _warning_text(data.get("warning")) or warning
        self.last_error = error
        self._set_banner(error, warning)
        if layout is not None:
            laid = time.perf_counter()
            self._do_layout(layout)
            start += time.perf_counter() - laid  # the one-off layout is not redraw time
        if render:
            self._render()
        self._redraw_seconds = time.perf_counter() - start

    def _set_banner(self, error: str | None, warning: str | None) -> None:
        text = error or (f"Warning: {warning}" if warning else "")
        self.message = text
        banner = self._banner
        if not text:
            if banner.get_visible():
                banner.set_visible(False)
            return
        limit = max(40, int(self.figure.get_figwidth() * _BANNER_CHARS_PER_INCH))
        if len(text) > limit:  # the full text is in .message and under the image
            text = text[:limit - 3].rstrip() + "..."
        style = _ERROR_STYLE if error else _WARNING_STYLE
        banner.set_text(text)
        banner.set_color(style["color"])
        banner.get_bbox_patch().set_facecolor(style["fc"])
        banner.set_visible(True)

    def _do_layout(self, layout: str) -> None:
        """Lay the figure out once. ``"tight"`` keeps a strip free for the banner, under the
        title, so the axes do not move when a banner appears.

        The layout is made with every linear y axis's tick labels as wide as
        :data:`_WIDEST_TICK`, and each y label is then pinned where that put it
        (:func:`_pin_ylabels`): a later redraw whose tick labels are wider than the defaults'
        ("-4000", "-0.050") keeps its label inside the figure and out of the next panel,
        without a layout pass per redraw."""
        fig = self.figure
        engine = fig.get_layout_engine()
        banner = self._banner
        with warnings.catch_warnings(), _widest_ticks(fig) as widened, \
                _at_dpi(fig, self.dpi):  # text is measured alike whatever the pixel_ratio
            warnings.simplefilter("ignore", UserWarning)  # tight_layout on odd axes
            if engine is not None:
                fig.draw_without_rendering()
                fig.set_layout_engine("none")
            elif layout == "tight":
                top = 0.995
                title = fig._suptitle
                if title is not None and title.get_text():
                    box = title.get_window_extent(self._canvas.get_renderer())
                    top = (box.y0 - 0.06 * fig.dpi) / fig.bbox.height
                    title.set_in_layout(False)
                banner.set_y(top)
                strip = _BANNER_INCHES / fig.get_figheight()
                visible = banner.get_visible()
                banner.set_visible(False)
                fig.tight_layout(rect=(0.0, 0.0, 1.0, max(top - strip, 0.5)))
                banner.set_visible(visible)
                fig.draw_without_rendering()  # the y labels, left of the widest tick labels
            _pin_ylabels(widened)

    def _render(self) -> None:
        buf = self._buffer
        buf.seek(0)
        buf.truncate()
        try:
            self._canvas.print_png(buf, metadata={"Software": None},
                                   pil_kwargs={"compress_level": 1})
        except Exception as exc:  # e.g. a path too large for Agg: keep the previous image
            self.last_error = self.message = "Cannot render the figure: " + _describe(exc)
        else:
            self.png = buf.getvalue()
            if self._widget is not None:
                self._image.value = self.png
        if self._widget is not None:
            shown = self.banner
            status = self.message if self.message and self.message != shown else ""
            status = (f'<span style="color:#b71c1c">{html.escape(status)}</span>'
                      if status else "")
            if self._status.value != status:
                self._status.value = status

    # -- widgets --------------------------------------------------------------------------

    def _build_widget(self) -> None:
        import ipywidgets as widgets

        self._control_widgets = {c.name: c._widget(self.continuous_update)
                                 for c in self.controls}
        for name, w in self._control_widgets.items():
            w.value = self._values[name]
            w.observe(self._on_change, names="value")
        width, height = (int(round(v / self.pixel_ratio)) for v in self.figure.bbox.size)
        self._image = widgets.Image(value=self.png, format="png",
                                    layout=widgets.Layout(width=f"{width}px",
                                                          height=f"{height}px",
                                                          object_fit="contain"))
        self._status = widgets.HTML(value="")
        box = widgets.VBox(list(self._control_widgets.values()),
                           layout=widgets.Layout(min_width="260px", max_width="340px"))
        picture = widgets.VBox([self._image, self._status])
        if self._position == "left":
            self._widget = widgets.HBox([box, picture], layout=widgets.Layout(
                align_items="flex-start", flex_flow="row wrap"))
        else:
            box.layout.max_width = f"{width}px"
            self._widget = widgets.VBox([box, picture])
        self._widget.add_class("ctrlnb-explorer")

    def _on_change(self, change) -> None:
        if self._suspend:
            return
        name = next(n for n, w in self._control_widgets.items() if w is change["owner"])
        self._apply({**self._values, name: change["new"]})

    # -- offline handout ------------------------------------------------------------------

    def handout_values(self, frames: int | None = None) -> dict:
        """The control values pre-rendered for the offline control, ``{name: [values]}``.

        A slider gets ``frames`` values spread evenly over its range (snapped to its step),
        plus its default and its ``marks`` if they are not among them; a toggle gets
        ``[False, True]``; a choice gets every option. Which combinations of them are drawn
        is :meth:`to_html`'s plan.

        Examples
        --------
        >>> from ctrlnb import Explorer, Slider
        >>> ex = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
        ...               [Slider("k", 0.0, 1.0, 0.3, step=0.05)])
        >>> ex.handout_values(frames=5)
        {'k': [0.0, 0.25, 0.3, 0.5, 0.75, 1.0]}
        >>> ex = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
        ...               [Slider("k", 0.0, 1.0, 0.3, step=0.05, marks=(0.9, 0.45))])
        >>> ex.handout_values(frames=3)
        {'k': [0.0, 0.3, 0.45, 0.5, 0.9, 1.0]}
        """
        n = self.handout_frames if frames is None else whole_number(
            frames, "frames (per slider, at least the two ends)", minimum=2)
        out = {}
        for c in self.controls:
            if isinstance(c, Slider):
                out[c.name] = sorted({*_ends(c, n), c.value, *c.marks})
            else:
                out[c.name] = list(c.options)
        return out

    def handout_contexts(self, frames: int | None = None, dpi: float | None = None) -> dict:
        """For each slider, the setting of the toggles and choices it is shown in by default.

        A slider whose frames are all the same picture with the other controls at their
        defaults (``zeta`` when the poles are given as two real numbers, a gain of a
        controller that is not selected) would do nothing there in the offline handout. For
        such a slider the combinations of the discrete controls (toggles and choices) are
        tried, those closest to the defaults first, and the first one in which moving the
        slider changes the picture is its context: moving it in a setting where it changes
        nothing shows the toggles and choices in that state.

        Parameters
        ----------
        frames, dpi
            As for :meth:`to_html`.

        Returns
        -------
        dict
            ``{slider name: {control name: value}}``; ``{}`` for a slider that acts with
            the defaults (or nowhere).

        Examples
        --------
        >>> from ctrlnb import Explorer, Slider, Toggle
        >>> ex = Explorer(lambda k, on: {"y": k if on else 0.0},
        ...               lambda fig: {"ax": fig.add_subplot()},
        ...               lambda a, d: a["ax"].set_title(f"{d['y']:.1f}"),
        ...               [Slider("k", 0.0, 1.0, 0.5), Toggle("on", False)],
        ...               figsize=(2, 1.5), handout_dpi=30)
        >>> ex.handout_contexts(frames=3)
        {'k': {'on': True}}
        """
        saved = dict(self._values)
        dpi = self.handout_dpi if dpi is None else positive_scalar(dpi, "dpi")
        try:
            return self._handout_contexts(self.handout_values(frames), dpi, _Frames())
        finally:
            self._apply(saved)

    def handout_size(self, frames: int | None = None, dpi: float | None = None,
                     max_bytes: int = HANDOUT_BYTES) -> dict:
        """The offline control :meth:`to_html` would build, and its size, without the HTML.

        Renders every frame of the plan, so a picture drawn by several combinations of the
        controls is counted once, as it is stored once.

        Parameters
        ----------
        frames, dpi, max_bytes
            As for :meth:`to_html`.

        Returns
        -------
        dict
            ``{"frames": number of distinct frames, "frame_bytes": bytes of the default
            frame (base64), "bytes": estimated HTML size, "frames_per_slider": the frames per
            slider used, "settings": settings of the toggles and choices whose slider frames
            are pre-rendered (the defaults included), "of": the number of all settings of the
            toggles and choices (1 when there are none),
            "contexts": the result of handout_contexts}``.

        Examples
        --------
        >>> from ctrlnb import Explorer, Slider, Toggle
        >>> ex = Explorer(lambda k, on: {"y": k + on}, lambda fig: {"ax": fig.add_subplot()},
        ...               lambda a, d: a["ax"].set_title(f"{d['y']:.1f}"),
        ...               [Slider("k", 0.0, 1.0, 0.5), Toggle("on", False)],
        ...               figsize=(2, 1.5), handout_dpi=30, handout_frames=3)
        >>> size = ex.handout_size()
        >>> size["settings"], size["of"]   # k's frames with "on" off and with "on" on
        (2, 2)
        >>> size["frames"]  # 6 combinations; k = 1 off and k = 0 on both draw "1.0": stored once
        5
        """
        saved = dict(self._values)
        try:
            cache = _Frames()
            plan = self._handout_plan(frames, dpi, max_bytes, cache)
            frame = len(plan.frame(self.defaults))
            pictures = {plan.frame(vals) for vals in plan.states.values()}
        finally:
            self._apply(saved)
        return {"frames": len(pictures), "frame_bytes": frame,
                "bytes": _html_bytes(pictures, len(plan.states), len(self.controls),
                                     cache.messages),
                "frames_per_slider": plan.frames_per_slider, "settings": plan.settings,
                "of": plan.of, "contexts": plan.contexts}

    def to_html(self, frames: int | None = None, dpi: float | None = None,
                max_bytes: int = HANDOUT_BYTES) -> str:
        """A self-contained HTML/JavaScript control: pre-rendered frames, no kernel, no network.

        One ``<input type=range>`` per slider (a checkbox per toggle, a ``<select>`` per
        choice) swaps the ``src`` of one ``<img>`` among base64 PNG frames.

        The frames are drawn for one slider at a time: moving a slider puts the other sliders
        back to their defaults. The toggles and choices keep their setting: each slider's
        frames are drawn in every combination of the toggles' and choices' values, so that,
        say, a gain can be moved with the controller the reader picked. The plan, in order:

        1. every combination, with ``frames`` per slider, or fewer (down to 5) if the frames
           do not fit ``max_bytes``;
        2. if none fits: each control alone, the others at their defaults, with ``frames``
           per slider, plus the combinations closest to the defaults while they fit; in the
           others, a move puts the other controls back to their defaults;
        3. if even each control alone does not fit: that, with fewer frames per slider
           (down to 3), and the toggles and choices do not keep their setting.

        A slider that changes nothing in the current setting (``zeta`` while the poles are
        given as two real numbers) is not drawn there: moving it shows the setting where it
        acts (:meth:`handout_contexts`). Identical pictures are stored once: the first is the
        image's source, and its slot in the payload is empty until the script fills it from
        the image. For screen readers, a slider's value is its ``aria-valuetext`` and its
        name the label without TeX (:func:`spoken_label`); the image's text alternative lists
        the controls' values and the banner, which a status region also announces. The note
        under the controls says which of these the page does. Nothing is loaded: no http(s)
        URL, no require.js, no widget manager.

        Parameters
        ----------
        frames : int, optional
            Frames per slider (default :attr:`handout_frames`); see :meth:`handout_values`.
        dpi : float, optional
            Resolution of the frames (default :attr:`handout_dpi`).
        max_bytes : int, default 2_500_000
            Size budget for this control: the rendered frames plus an allowance for the HTML
            around them must fit, unless even step 3 at 3 frames per slider does not. A
            handout page must stay under 5 MB, so two such controls fit on one page.

        Returns
        -------
        str
            An HTML fragment: ``<div class="ctrlnb-offline-explorer" ...>``. Each control has
            class ``ctrlnb-offline-control`` and ``data-ctrlnb-control="<name>"``; the image has
            class ``ctrlnb-offline-image``; the div's ``data-ctrlnb-frames`` is the number of
            distinct frames, ``data-ctrlnb-per-slider`` the frames per slider used and
            ``data-ctrlnb-settings`` ``"kept/all"``, the settings of the toggles and choices
            (the defaults' included) in which the sliders' frames were drawn. The JSON payload
            has ``frames`` (base64 PNGs; the defaults' is ``""``, the image holds it),
            ``banners`` (each frame's banner text, "" for none: the image's text alternative
            and a status region read it out), ``states``
            (``"p0,p1,..."``, the controls' positions, to the index of its frame) and
            ``controls``: per control its ``kind``, ``labels``, ``spoken`` (the label without
            TeX), ``default`` position, ``frames`` (its frames with the other controls
            at their defaults, a slider's in its context) and ``context`` (``{name:
            position}`` of the toggles and choices it is shown with where it changes nothing;
            ``{}``: the defaults).
        """
        saved = dict(self._values)
        try:
            frames_cache = _Frames()
            plan = self._handout_plan(frames, dpi, max_bytes, frames_cache)
            return self._build_html(plan, frames_cache.messages)
        finally:
            self._apply(saved)

    def _frame_b64(self, values: Mapping, dpi: float | None) -> str:
        """One offline frame: the figure for ``values`` as a 128-colour PNG, base64.

        The palette makes a frame about 3x smaller than full colour, with no visible change
        on line plots, so the handout can afford a readable resolution. The live image is not
        rendered (the caller puts the explorer back afterwards). The axes start from their
        limits at the defaults, so a frame depends on ``values`` alone, also where the limits
        only widen (``rescale(..., "grow")``): it is the picture of moving straight from the
        defaults to ``values``.
        """
        from PIL import Image

        for ax, xlim, ylim in self._start_limits:   # as if moved straight from the defaults
            ax.set_xlim(xlim, auto=None)
            ax.set_ylim(ylim, auto=None)
        self._apply(values, render=False)
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png", dpi=self.handout_dpi if dpi is None else dpi,
                            pil_kwargs={"compress_level": 1})
        buf.seek(0)
        with Image.open(buf) as img:
            frame = img.convert("RGB").quantize(colors=128, method=Image.Quantize.FASTOCTREE)
        out = io.BytesIO()
        frame.save(out, format="png", optimize=True)
        return base64.b64encode(out.getvalue()).decode("ascii")

    @staticmethod
    def _frame_key(controls, vals: Mapping) -> tuple:
        return tuple(repr(vals[c.name]) for c in controls)

    def _cached_frame(self, vals: Mapping, dpi: float, cache: _Frames) -> str:
        """:meth:`_frame_b64` of ``vals``, rendered once per ``cache``, which also keeps each
        picture's banner text (the offline page gives it to screen readers)."""
        key = self._frame_key(self.controls, vals)
        if key not in cache:
            cache[key] = self._frame_b64(vals, dpi)
            cache.messages[cache[key]] = self.message
        return cache[key]

    def _discrete_settings(self) -> list[dict]:
        """Every combination of the toggles' and choices' values other than the defaults,
        fewest changes first, then in the order of the controls and of their options."""
        discrete = [c for c in self.controls if not isinstance(c, Slider)]
        combos = []
        for count in range(1, len(discrete) + 1):
            for changed in itertools.combinations(discrete, count):
                others = [[v for v in c.options if not v == c.value] for c in changed]
                for combo in itertools.product(*others):
                    combos.append({c.name: v for c, v in zip(changed, combo, strict=True)})
        return combos

    def _handout_contexts(self, values: Mapping, dpi: float, cache: _Frames) -> dict:
        """The work of :meth:`handout_contexts`; frames rendered go into ``cache``."""
        defaults = self.defaults
        contexts: dict = {}
        settings = None
        for c in self.controls:
            if not isinstance(c, Slider):
                continue
            contexts[c.name] = {}
            vals = values[c.name]
            if len(vals) < 2:
                continue
            pictures = {self._cached_frame({**defaults, c.name: v}, dpi, cache) for v in vals}
            if len(pictures) > 1:
                continue
            if settings is None:
                settings = self._discrete_settings()
            for setting in settings:
                base = {**defaults, **setting}
                first = self._cached_frame({**base, c.name: vals[0]}, dpi, cache)
                if any(self._cached_frame({**base, c.name: v}, dpi, cache) != first
                       for v in vals[1:]):
                    contexts[c.name] = dict(setting)
                    break
        return contexts

    def _frame_plan(self, values: Mapping, contexts: Mapping) -> dict:
        """``{frame key: control values}``: each control moved alone from the defaults (a
        slider in its context), the defaults first."""
        defaults = self.defaults
        plan = {self._frame_key(self.controls, defaults): defaults}
        for c in self.controls:
            base = {**defaults, **contexts.get(c.name, {})}
            for v in values[c.name]:
                vals = {**base, c.name: v}
                plan.setdefault(self._frame_key(self.controls, vals), vals)
        return plan

    def _acting_sliders(self, values: Mapping, contexts: Mapping,
                        frame: Callable[[Mapping], str]) -> set:
        """Names of the sliders whose frames differ with the defaults or in their context."""
        defaults = self.defaults
        acting = set()
        for c in self.controls:
            if isinstance(c, Slider):
                base = {**defaults, **contexts.get(c.name, {})}
                if len({frame({**base, c.name: v}) for v in values[c.name]}) > 1:
                    acting.add(c.name)
        return acting

    def _live_states(self, values: Mapping, setting: Mapping, frame: Callable[[Mapping], str],
                     acting: set) -> tuple[dict, set]:
        """``{frame key: control values}`` of one setting of the toggles and choices and each
        slider's values in it (the other sliders at their defaults), leaving out each slider
        of ``acting`` that changes nothing in ``setting`` (the page shows it where it acts);
        returns (states, names left out). With ``acting`` empty nothing is rendered."""
        base = {**self.defaults, **setting}
        states = {self._frame_key(self.controls, base): base}
        left = set()
        for c in self.controls:
            if not isinstance(c, Slider):
                continue
            moved = [{**base, c.name: v} for v in values[c.name]]
            if c.name in acting and len({frame(vals) for vals in moved}) == 1:
                left.add(c.name)
                continue
            for vals in moved:
                states.setdefault(self._frame_key(self.controls, vals), vals)
        return states, left

    def _handout_plan(self, frames: int | None, dpi: float | None, max_bytes: int,
                      cache: _Frames) -> _HandoutPlan:
        """Which combinations of the controls the offline control draws (see :meth:`to_html`).

        Every size compared with ``max_bytes`` is that of the rendered frames (distinct
        pictures), plus an allowance for the HTML around them (:func:`_html_bytes`)."""
        n = self.handout_frames if frames is None else whole_number(
            frames, "frames (per slider, at least the two ends)", minimum=2)
        dpi = self.handout_dpi if dpi is None else positive_scalar(dpi, "dpi")
        max_bytes = positive_scalar(max_bytes, "max_bytes")
        values = self.handout_values(n)
        contexts = self._handout_contexts(values, dpi, cache)

        def frame(vals: Mapping) -> str:
            return self._cached_frame(vals, dpi, cache)

        def size(states: Mapping) -> int:
            return _html_bytes({frame(v) for v in states.values()}, len(states),
                               len(self.controls), cache.messages)

        frame_bytes = len(frame(self.defaults))
        settings = self._discrete_settings()
        of = 1 + len(settings)
        # 1. every setting of the toggles and choices, with fewer frames per slider if need be
        #    (down to _FULL_FRAMES): the most frames whose rendered plan fits. A frame count
        #    that is not worth rendering is skipped: its combinations, as many default frames,
        #    times the share that the last plan rendered kept (identical pictures are stored
        #    once; a half before any is rendered), exceed the budget by more than 15 %.
        if settings:
            share = 0.5
            for m in range(n, min(n, _FULL_FRAMES) - 1, -1):
                vals = values if m == n else self.handout_values(m)
                count: dict = {}
                for setting in [{}, *settings]:
                    count.update(self._live_states(vals, setting, frame, set())[0])
                if len(count) * frame_bytes * share > 1.15 * max_bytes:
                    continue
                ctx = contexts if m == n else self._handout_contexts(vals, dpi, cache)
                acting = self._acting_sliders(vals, ctx, frame)
                states, left = self._frame_plan(vals, ctx), False
                for setting in [{}, *settings]:
                    live, out = self._live_states(vals, setting, frame, acting)
                    left = left or bool(out)
                    for key, v in live.items():
                        states.setdefault(key, v)
                total = size(states)
                if total <= max_bytes:
                    return _HandoutPlan(vals, ctx, states, m, frame, settings=of, of=of,
                                        left_out=left)
                share = total / (len(count) * frame_bytes)
        # 2. one control at a time, the others at their defaults (a slider in its context);
        #    if even that does not fit, fewer frames per slider (down to 3)
        base = self._frame_plan(values, contexts)
        if size(base) > max_bytes:
            while n > 3:
                n -= 1
                values = self.handout_values(n)
                contexts = self._handout_contexts(values, dpi, cache)
                base = self._frame_plan(values, contexts)
                if size(base) <= max_bytes:
                    break
            return _HandoutPlan(values, contexts, base, n, frame, settings=1, of=of,
                                left_out=any(contexts.values()))
        # 3. ... plus the settings closest to the defaults, while the control fits
        acting = self._acting_sliders(values, contexts, frame)
        live, out = self._live_states(values, {}, frame, acting)
        states, left = {**live, **base}, bool(out)
        kept = 1
        for setting in settings:
            live, out = self._live_states(values, setting, frame, acting)
            trial = {**live, **states}
            if size(trial) > max_bytes:
                break
            states, left, kept = trial, left or bool(out), kept + 1
        return _HandoutPlan(values, contexts, states, n, frame, settings=kept, of=of,
                            left_out=left)

    def _offline_position(self, control: Control, values: Mapping, value) -> int:
        """The position of ``value`` in the offline control of ``control``."""
        if isinstance(control, Slider):
            return values[control.name].index(value)
        if isinstance(control, Toggle):
            return int(bool(value))
        return control._index(value)

    def _build_html(self, plan: _HandoutPlan, messages: Mapping[str, str]) -> str:
        """The offline control's HTML; ``messages`` maps a picture to its banner text."""
        values, contexts = plan.values, plan.contexts
        defaults = self.defaults
        frames: list[str] = []
        index: dict[str, int] = {}  # picture -> its position in frames

        def frame_for(vals: Mapping) -> int:
            picture = plan.frame(vals)
            if picture not in index:
                index[picture] = len(frames)
                frames.append(picture)
            return index[picture]

        def key(vals: Mapping) -> str:
            return ",".join(str(self._offline_position(c, values, vals[c.name]))
                            for c in self.controls)

        default_frame = frame_for(defaults)
        states = {key(vals): frame_for(vals) for vals in plan.states.values()}
        specs = []
        for c in self.controls:
            vals = values[c.name]
            setting = dict(contexts.get(c.name, {}))
            base = {**defaults, **setting}
            context = {name: self._offline_position(self._by_name[name], values, value)
                       for name, value in setting.items()}
            kind = ("slider" if isinstance(c, Slider) else
                    "toggle" if isinstance(c, Toggle) else "choice")
            specs.append({"name": c.name, "kind": kind, "labels": [c.label(v) for v in vals],
                          "spoken": spoken_label(c.description or c.name),
                          "frames": [frame_for({**base, c.name: v}) for v in vals],
                          "default": self._offline_position(c, values, c.value),
                          "context": context})
        digest = hashlib.sha1("".join(frames).encode()).hexdigest()[:12]
        root_id = f"ctrlnb-explorer-{digest}-{self._id}"
        rows = []
        for c, spec in zip(self.controls, specs, strict=True):
            name = html.escape(c.name)
            desc = html.escape(c.description or c.name)
            # the visible label is typeset by MathJax; a screen reader gets it without TeX
            common = (f'class="ctrlnb-offline-control" data-ctrlnb-control="{name}" '
                      f'aria-label="{html.escape(spoken_label(c.description or c.name))}" '
                      'autocomplete="off"')
            if isinstance(c, Slider):
                shown = html.escape(spec["labels"][spec["default"]])
                # the value is read out from aria-valuetext; the <output> is for the eye only
                field = (f'<input type="range" {common} min="0" max="{len(spec["frames"]) - 1}" '
                         f'step="1" value="{spec["default"]}" aria-valuetext="{shown}">'
                         f'<output aria-hidden="true">{shown}</output>')
            elif isinstance(c, Toggle):
                checked = " checked" if c.value else ""
                field = f'<input type="checkbox" {common}{checked}>'
            else:
                opts = "".join(
                    f'<option value="{i}"{" selected" if i == spec["default"] else ""}>'
                    f'{html.escape(label)}</option>' for i, label in enumerate(spec["labels"]))
                field = f"<select {common}>{opts}</select>"
            rows.append(f'<label style="display:contents"><span>{desc}</span>'
                        f"<span>{field}</span></label>")
        note = _offline_note(plan, sliders=sum(isinstance(c, Slider) for c in self.controls))
        banners = [messages.get(picture, "") for picture in frames]
        alt = _frame_alt([(spec["spoken"], spec["labels"][spec["default"]]) for spec in specs],
                         banners[default_frame])
        # the first picture is the image's source (shown without JavaScript too); its slot in
        # the payload stays empty, and the script fills it from the image: stored once
        stored = [("" if i == default_frame else picture) for i, picture in enumerate(frames)]
        payload = json.dumps({"frames": stored, "banners": banners, "states": states,
                              "controls": specs}, separators=(",", ":"))
        payload = payload.replace("</", "<\\/")
        return (
            f'<div id="{root_id}" class="ctrlnb-offline-explorer" '
            f'data-ctrlnb-frames="{len(frames)}" data-ctrlnb-per-slider="{plan.frames_per_slider}" '
            f'data-ctrlnb-settings="{plan.settings}/{plan.of}" style="display:flex;flex-wrap:wrap;'
            f'gap:12px;align-items:flex-start">'
            f'<div class="ctrlnb-offline-controls" style="min-width:260px;max-width:36em">'
            f'<div style="display:grid;grid-template-columns:max-content auto;gap:6px 10px;'
            f'align-items:center">{"".join(rows)}</div>'
            f'<div style="font-size:smaller;color:#555;margin-top:8px">'
            f"{html.escape(note)}</div></div>"
            f'<img class="ctrlnb-offline-image" alt="{html.escape(alt)}" '
            f'src="data:image/png;base64,{frames[default_frame]}">'
            # what the banner says, for a screen reader: announced when it changes
            f'<div class="ctrlnb-offline-status" role="status" style="position:absolute;'
            f'width:1px;height:1px;overflow:hidden;clip:rect(0 0 0 0);white-space:nowrap">'
            f"{html.escape(banners[default_frame])}</div>"
            f'<script type="application/json" class="ctrlnb-offline-frames">{payload}</script>'
            f"<script>{_OFFLINE_JS.replace('ROOT_ID', root_id)}</script></div>"
        )


@dataclass
class _HandoutPlan:
    """What the offline control draws: the values per control, the sliders' contexts, and
    ``states`` (``{frame key: control values}``, every combination drawn)."""

    values: dict
    contexts: dict
    states: dict
    frames_per_slider: int
    frame: Callable[[Mapping], str]  # control values -> base64 frame (rendered once)
    settings: int  # settings of the toggles and choices that keep their setting (defaults too)
    of: int        # all their settings
    left_out: bool  # a slider is not drawn in some setting: moved there, it shows another


def _html_bytes(pictures: set, states: int, controls: int, messages: Mapping[str, str]) -> int:
    """Size of an offline control with these distinct base64 ``pictures`` and ``states``
    combinations: the pictures and their banners' text (``messages``), the states' keys, the
    controls, the script."""
    banners = sum(len(json.dumps(messages.get(p, ""))) + 1 for p in pictures)
    return sum(len(p) + 3 for p in pictures) + banners + states * (2 * controls + 6) + 7000


class _Frames(dict):
    """The rendered frames of one offline control (frame key -> picture), and each picture's
    banner text (``messages``)."""

    def __init__(self):
        super().__init__()
        self.messages: dict[str, str] = {}


def _frame_alt(settings: Sequence[tuple[str, str]], banner: str) -> str:
    """The offline image's text alternative: the controls' settings, then the banner's text
    (the offline JavaScript writes the same for every frame it shows).

    Examples
    --------
    >>> _frame_alt([("pole p1", "-2.0"), ("integrator on", "off")], "")
    'Explorer figure at pole p1 = -2.0, integrator on = off.'
    """
    text = "Explorer figure at " + ", ".join(f"{name} = {value}" for name, value in settings)
    return f"{text}. {banner}" if banner else f"{text}."


@explains_bad_calls
def spoken_label(text: str) -> str:
    r"""A control's label without TeX, as a screen reader should say it.

    The page typesets ``$...$`` in the visible label; an ``aria-label`` is read as written,
    dollar signs and backslashes included. Within ``$...$``: a command is its name
    (``\omega`` -> "omega"), a few are words or signs (``\frac{a}{b}`` -> "a over b",
    ``\leq`` -> "≤"), ``\mathrm{..}``, ``\text{..}`` and the like are their text, and
    ``\left``/``\right`` and spacing vanish; a subscript of digits joins its letter ("p1"),
    any other is a separate word ("x des", "omega n"). An escaped ``\$`` is a dollar sign.

    Examples
    --------
    >>> from ctrlnb.widgets import spoken_label
    >>> spoken_label("pole $p_1$"), spoken_label(r"$\omega_n$"), spoken_label("$x_{des}$")
    ('pole p1', 'omega n', 'x des')
    >>> spoken_label(r"$\Lambda$ (Slotine-Li)"), spoken_label("unmodelled payload (% of $m_2$)")
    ('Lambda (Slotine-Li)', 'unmodelled payload (% of m2)')
    >>> spoken_label(r"ratio $\frac{k}{m}$"), spoken_label(r"$x_{\mathrm{des}} \leq 4$")
    ('ratio k over m', 'x des ≤ 4')
    """
    if not isinstance(text, str):
        raise ControlInputError(f"spoken_label takes a label's text; got {text!r:.40}.")

    def math(match: re.Match) -> str:
        tex = match[1]
        tex = re.sub(r"\\frac\s*\{([^{}]*)\}\s*\{([^{}]*)\}", r" \1 over \2 ", tex)
        tex = re.sub(r"\\(?:mathrm|mathbf|mathit|mathsf|text|textrm|operatorname)\s*"
                     r"\{([^{}]*)\}", r" \1 ", tex)
        tex = re.sub(r"\\(?:left|right)\b\s*\\?", " ", tex)             # \left( -> (
        tex = re.sub(r"\\([A-Za-z]+)", lambda m: f" {_TEX_WORDS.get(m[1], m[1])} ", tex)
        tex = re.sub(r"(?<![_^])\{([^{}]*)\}", r" \1 ", tex)         # \dot{q}_1 -> dot q_1
        tex = re.sub(r"\s*_\s*\{?\s*(\d+)\s*\}?", r"\1", tex)             # p_1 -> p1
        tex = re.sub(r"\s*_\s*\{([^}]*)\}|\s*_\s*(\w)", lambda m: " " + (m[1] or m[2]), tex)
        tex = re.sub(r"\\[,;:! ]|[{}\\^]", " ", tex)                   # spacing, braces
        return re.sub(r"([(\[])\s+|\s+([)\]])", r"\1\2", " ".join(tex.split()))

    dollar = "\x00"                                    # an escaped \$ is not a delimiter
    spoken = re.sub(r"\$([^$]*)\$", math, text.replace("\\$", dollar))
    return " ".join(spoken.replace(dollar, "$").split())


#: TeX commands a screen reader should hear as a word or sign (others are read by name)
_TEX_WORDS = {"leq": "≤", "le": "≤", "geq": "≥", "ge": "≥", "neq": "≠", "pm": "±",
              "cdot": "·", "times": "×", "to": "→", "infty": "infinity", "ddot": "double dot"}


def _offline_note(plan: _HandoutPlan, sliders: int) -> str:
    """The sentence under the offline controls: what moves together and what does not."""
    note = "Offline handout: pre-rendered frames."
    if plan.of > 1 and plan.settings == 1:
        note += " One control at a time: moving one puts the others back to their defaults."
    elif sliders > 1:
        note += " Moving a slider puts the other sliders back to their defaults."
    if plan.of > 1 and plan.settings == plan.of:
        note += " The switches and lists keep their setting."
    elif 1 < plan.settings < plan.of:
        note += (f" The switches and lists keep their setting in {plan.settings} of their "
                 f"{plan.of} combinations (the rest did not fit the page); elsewhere a move "
                 "puts the other controls back to their defaults.")
    if plan.left_out:
        note += (" A slider that changes nothing in the current setting shows the setting "
                 "where it acts.")
    return note


_OFFLINE_JS = """(function () {
  var root = document.getElementById("ROOT_ID");
  if (!root || root.dataset.ctrlnbReady) { return; }
  root.dataset.ctrlnbReady = "1";
  var spec = JSON.parse(root.querySelector("script.ctrlnb-offline-frames").textContent);
  var img = root.querySelector("img.ctrlnb-offline-image");
  var inputs = root.querySelectorAll(".ctrlnb-offline-control");
  var controls = spec.controls;
  var defaults = controls.map(function (c) { return c["default"]; });
  var shown = defaults.slice();
  function position(el) {
    if (el.type === "checkbox") { return el.checked ? 1 : 0; }
    return parseInt(el.value, 10);
  }
  var status = root.querySelector(".ctrlnb-offline-status");
  var banners = spec.banners || [];
  var first = spec.states[defaults.join(",")];  // its picture is the image's own source
  if (first !== undefined && !spec.frames[first]) {
    spec.frames[first] = img.getAttribute("src").split(",")[1];
  }
  root.ctrlnbSpec = spec;  // the payload with every picture, for tests and other scripts
  function place(el, c, pos) {
    if (el.type === "checkbox") { el.checked = pos === 1; }
    else { el.value = String(pos); }
    if (el.type === "range") { el.setAttribute("aria-valuetext", c.labels[pos]); }
    var out = el.parentNode.querySelector("output");
    if (out) { out.textContent = c.labels[pos]; }
  }
  function inContext(k, pos, from) {  // from (default: the defaults), in k's context, k at pos
    var state = (from || defaults).slice(), context = controls[k].context || {};
    for (var j = 0; j < controls.length; j++) {
      if (Object.prototype.hasOwnProperty.call(context, controls[j].name)) {
        state[j] = context[controls[j].name];
      }
    }
    state[k] = pos;
    return state;
  }
  function show(k) {
    var pos = position(inputs[k]);
    var kept = shown.slice();
    kept[k] = pos;
    var reset = kept.slice();
    for (var j = 0; j < controls.length; j++) {
      if (j !== k && controls[j].kind === "slider") { reset[j] = defaults[j]; }
    }
    var alone = defaults.slice();
    alone[k] = pos;
    // other switches stay as set where that state is drawn, also when k's context changes one
    var candidates = [kept, reset, inContext(k, pos, reset), inContext(k, pos), alone];
    for (var i = 0; i < candidates.length; i++) {
      var frame = spec.states[candidates[i].join(",")];
      if (frame !== undefined) { display(candidates[i], frame); return; }
    }
    display(inContext(k, pos), controls[k].frames[pos]);  // its frames are always there
  }
  function display(state, frame) {
    shown = state;
    for (var m = 0; m < inputs.length; m++) { place(inputs[m], controls[m], shown[m]); }
    img.src = "data:image/png;base64," + spec.frames[frame];
    // the same text as the page's first image (_frame_alt), and the banner for a screen reader
    var banner = banners[frame] || "";
    img.alt = "Explorer figure at " + controls.map(function (c, m) {
      return (c.spoken || c.name) + " = " + c.labels[shown[m]];
    }).join(", ") + "." + (banner ? " " + banner : "");
    if (status && status.textContent !== banner) { status.textContent = banner; }
  }
  // a reloaded page may keep the positions the reader left: show them if they were drawn
  var restored = Array.prototype.map.call(inputs, position);
  var start = spec.states[restored.join(",")];
  if (start === undefined) { display(defaults, first); }
  else { display(restored, start); }
  Array.prototype.forEach.call(inputs, function (el, k) {
    el.addEventListener("input", function () { show(k); });
    el.addEventListener("change", function () { show(k); });
  });
})();"""


#: The widest y tick label the layout makes room for: six characters, as "-0.075" or
#: "-4000" (:func:`ctrlnb.plotting.short_ticks` writes larger values as "-4" and x10^3).
_WIDEST_TICK = "\N{MINUS SIGN}0.000"


@contextlib.contextmanager
def _widest_ticks(fig: Figure):
    """Within the block, the y tick labels of ``fig``'s linear axes all read
    :data:`_WIDEST_TICK`; yields those axes. Their own formatters are put back afterwards."""
    from matplotlib.ticker import FuncFormatter, ScalarFormatter

    widest = FuncFormatter(lambda _value, _pos: _WIDEST_TICK)
    saved = [(ax, ax.yaxis.major.formatter) for ax in fig.axes
             if isinstance(ax.yaxis.major.formatter, ScalarFormatter)
             and ax.yaxis.get_label_position() == "left"]
    for ax, _ in saved:
        ax.yaxis.major.formatter = widest
    try:
        yield [ax for ax, _ in saved]
    finally:
        for ax, formatter in saved:
            ax.yaxis.major.formatter = formatter


@contextlib.contextmanager
def _at_dpi(fig: Figure, dpi: float):
    """Within the block, ``fig`` has this dpi (then its own again): the one-off layout
    measures the text at the page's resolution, so a ``pixel_ratio`` of 2 lays the figure
    out as 1 does (glyph widths are rounded to whole pixels, differently at each dpi)."""
    own = fig.dpi
    if own == dpi:
        yield
        return
    fig.dpi = dpi
    try:
        yield
    finally:
        fig.dpi = own


def _pin_ylabels(axes: Sequence) -> None:
    """Fix each axes' y label where the last draw put it, in axes coordinates.

    Matplotlib otherwise moves a y label to the left of its tick labels on every draw, so
    wider tick labels after the one-off layout push it off the figure or into the panel on
    the left. Pinned, it stays where the layout made room for it (costs nothing per redraw).
    """
    for ax in axes:
        label = ax.yaxis.label
        if not (label.get_visible() and label.get_text()):
            continue
        x_pixels = label.get_position()[0]        # display x (the label's own transform)
        box = ax.bbox
        if box.width > 0:
            ax.yaxis.set_label_coords((x_pixels - box.x0) / box.width, 0.5)


def _snap(value: float, slider: Slider):
    """Round ``value`` to the slider's step grid (anchored at min), inside the range."""
    k = round((value - slider.min) / slider.step)
    v = slider.min + k * slider.step
    v = min(max(v, slider.min), slider.max)
    return int(round(v)) if slider.integer else float(round(v, 12))


def _describe(exc: BaseException) -> str:
    """A one-line message for a banner: ctrlnb's own errors speak for themselves."""
    text = " ".join(str(exc).split()) or "(no message)"
    if isinstance(exc, ControlInputError | ValueError) and type(exc).__module__.startswith(
            ("ctrlnb", "builtins")):
        return text
    return f"{type(exc).__name__}: {text}"


def _warning_text(warning) -> str | None:
    if warning is None or warning is False or (isinstance(warning, str) and not warning):
        return None
    if isinstance(warning, str):
        return warning
    if isinstance(warning, Sequence):
        return "; ".join(str(w) for w in warning if w) or None
    return str(warning)


# --------------------------------------------------------------------------- test helpers


class SweepResult(NamedTuple):
    """One position of :func:`sweep`: the control, its value, and the error (None if fine)."""

    name: str
    value: Any
    error: str | None


def _ends(control: Control, points: int) -> list:
    """``points`` values of a slider from min to max (exact ends, interior on the step grid);
    every option of a toggle or choice."""
    if isinstance(control, Slider):
        n = max(int(points), 2)
        inner = [_snap(v, control) for v in np.linspace(control.min, control.max, n)[1:-1]]
        vals = [control.check(control.min), *inner, control.check(control.max)]
        return list(dict.fromkeys(vals))
    return list(control.options)


@explains_bad_calls
def sweep(explorer: Explorer, points: int = 2, *, setting: Mapping | None = None
          ) -> list[SweepResult]:
    """Move every control of ``explorer`` through its range, one at a time; report errors.

    Each slider visits ``points`` values from ``min`` to ``max`` (2: both ends), each toggle
    both states and each choice every option, with the other controls at their defaults (or
    at ``setting``). Nothing is raised: an exception in ``compute`` or ``update`` is
    recorded. The controls are back at their defaults afterwards.

    Parameters
    ----------
    explorer : Explorer
    points : int, default 2
        Values per slider, evenly spaced including both ends.
    setting : dict, optional
        Values of some toggles and choices to hold while the other controls move, e.g.
        ``{"integrator": False}`` in notebook 04, whose integrator is on by default: the sliders
        are then swept in that setting too.
        :func:`discrete_settings` lists every setting.

    Returns
    -------
    list of SweepResult
        ``(name, value, error)`` for every position; ``error`` is the banner message
        (:attr:`Explorer.last_error`) or None.

    Examples
    --------
    >>> from ctrlnb import Explorer, Slider, sweep
    >>> ex = Explorer(lambda k: {"y": 1 / k}, lambda fig: {}, lambda a, d: None,
    ...               [Slider("k", 0.0, 2.0, 1.0)])
    >>> for name, value, error in sweep(ex):
    ...     print(name, value, error)
    k 0.0 Cannot compute: ZeroDivisionError: float division by zero
    k 2.0 None
    >>> ex.values
    {'k': 1.0}
    """
    if not isinstance(explorer, Explorer):
        raise ControlInputError(f"sweep needs an Explorer; got {type(explorer).__name__}.")
    points = whole_number(points, "sweep: points (values per slider)", minimum=2)
    defaults = explorer.defaults
    held = _setting(explorer, setting)
    results = []
    try:
        for control in explorer.controls:
            if control.name in held:
                continue
            for value in _ends(control, points):
                explorer.set(**{**defaults, **held, control.name: value})
                results.append(SweepResult(control.name, value, explorer.last_error))
    finally:
        explorer.set(**defaults)
    return results


def _overlap(box, other) -> bool:
    """True when two display boxes share more than a pixel each way."""
    return (min(box.x1, other.x1) - max(box.x0, other.x0) > 1
            and min(box.y1, other.y1) - max(box.y0, other.y0) > 1)


@explains_bad_calls
def layout_problems(figure) -> list[str]:
    """The labels and titles of a figure that leave it or run into another panel.

    For each axes: its x and y labels and its three titles must stay inside the figure and
    off every other axes' frame, the y label off its own tick labels, the titles off its
    y axis' ``x10^k`` label, and the y tick labels in view inside the figure. Only 2-D
    (rectilinear) axes are checked. An explorer's layout is made once, at its defaults, so
    check it also where a slider widens the tick labels (a diverging response, a large set
    point): ``ex.set(p1=1.0)`` and then ``layout_problems(ex)``.

    Parameters
    ----------
    figure : matplotlib.figure.Figure or Explorer
        The figure, or an explorer (its current picture).

    Returns
    -------
    list of str
        One line per problem, naming the axes and the text; empty when the layout is fine.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ctrlnb.widgets import layout_problems
    >>> fig = Figure(figsize=(4, 3))
    >>> ax = fig.add_subplot()
    >>> _ = ax.set_ylabel("position")
    >>> layout_problems(fig)          # the default margins are a little too narrow here
    ["axes 0 y label 'position' leaves the figure by 2 px"]
    >>> fig.tight_layout()
    >>> layout_problems(fig)
    []
    """
    if isinstance(figure, Explorer):
        figure = figure.figure
    if not isinstance(figure, Figure):
        raise ControlInputError("layout_problems needs a matplotlib Figure or an Explorer; got "
                                f"{type(figure).__name__}. For pyplot: layout_problems(plt.gcf()).")
    if not hasattr(figure.canvas, "get_renderer"):   # a bare Figure's FigureCanvasBase
        FigureCanvasAgg(figure)
    figure.draw_without_rendering()          # the labels take their places at a draw
    renderer = figure.canvas.get_renderer()
    edge = figure.bbox
    frames = [ax.get_window_extent(renderer) for ax in figure.axes]

    def leaves(box) -> str:
        over = max(edge.x0 - box.x0, edge.y0 - box.y0, box.x1 - edge.x1, box.y1 - edge.y1)
        return f" leaves the figure by {math.ceil(over)} px" if over > 1 else ""

    problems = []
    for i, ax in enumerate(figure.axes):
        if ax.name != "rectilinear":         # polar and 3-D axes place their labels otherwise
            continue
        lo, hi = sorted(ax.get_ylim())
        slack = 1e-9 * (hi - lo)
        ticks = [(t.get_text(), t.get_window_extent(renderer))      # the ticks in view only
                 for loc, t in zip(ax.yaxis.get_majorticklocs(), ax.yaxis.get_majorticklabels(),
                                   strict=False)
                 if lo - slack <= loc <= hi + slack and t.get_visible() and t.get_text()]
        offset = ax.yaxis.get_offset_text()
        offset_box = (offset.get_window_extent(renderer) if offset.get_visible()
                      and offset.get_text() else Bbox.null())
        problems += [f"axes {i} y tick label {text!r}{leaves(box)}"
                     for text, box in ticks if leaves(box)]
        texts = [("x label", ax.xaxis.label), ("y label", ax.yaxis.label)]
        # matplotlib keeps the left and right titles as _left_title and _right_title only
        texts += [(f"{loc} title", ax.title if loc == "center" else getattr(ax, f"_{loc}_title"))
                  for loc in ("left", "center", "right")]
        for kind, text in texts:
            if not (text.get_visible() and text.get_text()):
                continue
            box = text.get_window_extent(renderer)
            what = f"axes {i} {kind} {text.get_text()[:30]!r}"
            if leaves(box):
                problems.append(what + leaves(box))
            problems += [f"{what} crosses the frame of axes {j}"
                         for j, frame in enumerate(frames) if j != i and _overlap(box, frame)]
            if kind == "y label" and any(_overlap(box, tick) for _, tick in ticks):
                problems.append(f"{what} runs into its own tick labels")
            if kind.endswith("title") and _overlap(box, offset_box):
                problems.append(f"{what} runs into the axis' x10^k label")
    return problems


def _setting(explorer: Explorer, setting: Mapping | None) -> dict:
    """``setting`` checked: names of toggles or choices of ``explorer``, with valid values."""
    if setting is None:
        return {}
    if not isinstance(setting, Mapping):
        raise ControlInputError(f"sweep: setting must be a dict such as {{'integrator': True}}; "
                                f"got {type(setting).__name__}.")
    discrete = {c.name: c for c in explorer.controls if not isinstance(c, Slider)}
    held = {}
    for name, value in setting.items():
        if name not in discrete:
            raise ControlInputError(
                f"sweep: setting names {name!r}, which is not a toggle or choice of this "
                f"explorer; they are {sorted(discrete)}.")
        held[name] = discrete[name].check(value)   # True/False for a toggle, an option else
    return held


@explains_bad_calls
def discrete_settings(explorer: Explorer) -> list[dict]:
    """Every setting of ``explorer``'s toggles and choices other than the defaults.

    Each is a dict of the controls it changes, fewest changes first (the order the offline
    handout draws them in); with :func:`sweep` it moves every slider in every setting.

    Parameters
    ----------
    explorer : Explorer

    Returns
    -------
    list of dict
        One ``{control name: value}`` per setting; empty without toggles or choices.

    Examples
    --------
    >>> from ctrlnb import Explorer, Slider, Toggle
    >>> from ctrlnb.widgets import discrete_settings, sweep
    >>> ex = Explorer(lambda k, on: {"y": 1 / k if on else k}, lambda fig: {},
    ...               lambda a, d: None, [Slider("k", 0.0, 2.0, 1.0), Toggle("on")])
    >>> discrete_settings(ex)
    [{'on': True}]
    >>> [r.error for r in sweep(ex)], [r.error for r in sweep(ex, setting={"on": True})]
    ([None, None, None, None], ['Cannot compute: ZeroDivisionError: float division by zero', None])
    """
    if not isinstance(explorer, Explorer):
        raise ControlInputError(f"discrete_settings needs an Explorer; got "
                                f"{type(explorer).__name__}.")
    return explorer._discrete_settings()


@explains_bad_calls
def slider_moves(explorer: Explorer, points: int = 6) -> list[dict]:
    """A list of control changes covering every control, for :func:`time_redraw`.

    Each slider visits ``points`` evenly spaced values (ends included), each toggle and choice
    every option; one change per entry, ``{name: value}``, the first ones moving away from the
    defaults so that every entry really changes the figure.

    Examples
    --------
    >>> from ctrlnb import Explorer, Slider, Toggle
    >>> from ctrlnb.widgets import slider_moves
    >>> ex = Explorer(lambda k, on: {}, lambda fig: {}, lambda a, d: None,
    ...               [Slider("k", 0.0, 1.0, 0.5), Toggle("on")])
    >>> slider_moves(ex, points=3)
    [{'k': 0.0}, {'k': 0.5}, {'k': 1.0}, {'k': 0.5}, {'on': True}, {'on': False}]
    """
    if not isinstance(explorer, Explorer):
        raise ControlInputError(f"slider_moves needs an Explorer; got {type(explorer).__name__}.")
    points = whole_number(points, "slider_moves: points (values per slider)", minimum=2)
    moves = []
    for c in explorer.controls:
        vals = [v for v in _ends(c, points)]
        if not isinstance(c, Slider):
            vals = [v for v in vals if v != c.value] + [c.value]
        else:
            vals = vals + [c.value]
        moves += [{c.name: v} for v in vals]
    return moves


@explains_bad_calls
def time_redraw(explorer: Explorer, moves: Sequence[Mapping] | None = None,
                repeats: int = 5) -> dict:
    """Median time from a control change to the finished redraw, and its floor.

    *Redraw*: ``explorer.set(**move)`` -- compute + update + banner + PNG render + the image
    assignment, exactly the path a slider takes. *Floor*: the same path with the compute
    results cached beforehand for the same values (update + banner + render + assignment).
    The two are timed alternately, move by move (the change and the floor redraw of the same
    values, in alternating order), so that a busy machine slows both alike; one warm-up pass
    comes first.

    Parameters
    ----------
    explorer : Explorer
    moves : sequence of dict, optional
        Control changes ``{name: value}`` applied in order (each on top of the previous);
        default ``slider_moves(explorer, points=4)`` (the ends, two interior values and the
        default of each slider, every option of each toggle and choice).
    repeats : int, default 5
        Passes over ``moves`` for each of the two measurements.

    Returns
    -------
    dict
        ``{"redraw": median seconds, "floor": median seconds, "ratio": redraw / floor,
        "compute": median seconds of compute alone, "samples": number of timings each}``.

    Notes
    -----
    Time on an idle machine if you can; the alternation keeps the *ratio* meaningful on a
    busy one. ``compute`` runs with the explorer's ``blas_threads`` (1 by default), as it
    does live.

    Examples
    --------
    >>> from ctrlnb import Explorer, Slider
    >>> from ctrlnb.widgets import time_redraw
    >>> ex = Explorer(lambda k: {"k": k}, lambda fig: {"ax": fig.add_subplot()},
    ...               lambda a, d: a["ax"].set_title(str(d["k"])), [Slider("k", 0.0, 1.0, 0.5)],
    ...               figsize=(2, 1.5), dpi=40)
    >>> timing = time_redraw(ex, [{"k": 0.0}, {"k": 1.0}], repeats=2)
    >>> sorted(timing), timing["samples"], timing["ratio"] > 0
    (['compute', 'floor', 'ratio', 'redraw', 'samples'], 4, True)
    """
    if not isinstance(explorer, Explorer):
        raise ControlInputError(f"time_redraw needs an Explorer; got {type(explorer).__name__}.")
    repeats = whole_number(repeats, "time_redraw: repeats", minimum=1)
    if moves is None:
        moves = slider_moves(explorer, points=4)
    moves = list(moves) if isinstance(moves, Iterable) and not isinstance(
        moves, str | Mapping) else moves
    if not isinstance(moves, list) or not all(isinstance(m, Mapping) for m in moves):
        raise ControlInputError(f"time_redraw: moves must be a list of {{name: value}} dicts, "
                                f"e.g. [{{'k': 0.0}}, {{'k': 1.0}}]; got {moves!r:.60}.")
    moves = [dict(m) for m in moves]
    if not moves:
        raise ControlInputError("time_redraw: moves is empty; give at least one {name: value}.")
    explorer.widget  # noqa: B018 -- build it: the image assignment is part of a redraw
    start_values = explorer.values
    sequence = []
    values = dict(start_values)
    for move in moves:
        for name, value in move.items():
            if name not in explorer._by_name:
                raise ControlInputError(f"time_redraw: no control named {name!r}; the controls "
                                        f"are {list(explorer._by_name)}.")
            values[name] = explorer._by_name[name].check(value)
        sequence.append(dict(values))
    # the cache for the floor, and the compute-only time
    cache, compute_times = [], []
    for vals in sequence:
        t0 = time.perf_counter()
        cache.append(explorer._run_compute(vals))
        compute_times.append(time.perf_counter() - t0)

    def timed(step) -> float:
        t0 = time.perf_counter()
        step()
        return time.perf_counter() - t0

    def one_pass(live, floor):
        explorer.set(**start_values)
        for k, (move, vals, outcome) in enumerate(zip(moves, sequence, cache, strict=True)):
            def change(move=move):
                explorer.set(**move)                   # the slider path

            def cached(vals=vals, outcome=outcome):
                explorer._apply(vals, outcome)         # the same redraw, compute cached

            if k % 2 == 0:                             # alternate the order: no order bias
                dt_live, dt_floor = timed(change), timed(cached)
            else:
                dt_floor, dt_live = timed(cached), timed(change)
            if live is not None:
                live.append(dt_live)
                floor.append(dt_floor)

    one_pass(None, None)  # warm-up (font cache, first draws)
    live, floor = [], []
    try:
        for _ in range(max(int(repeats), 1)):
            one_pass(live, floor)
    finally:
        explorer.set(**start_values)
    redraw_med, floor_med = statistics.median(live), statistics.median(floor)
    return {"redraw": redraw_med, "floor": floor_med, "ratio": redraw_med / floor_med,
            "compute": statistics.median(compute_times), "samples": len(live)}
