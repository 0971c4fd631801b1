"""The explorer's controls: :class:`Slider`, :class:`Toggle` and :class:`Choice`.

Each is a frozen description (name, range or options, default, label) that checks itself when it
is made; :class:`ctrlnb.widgets.Explorer` builds the ipywidgets from them.
"""

from __future__ import annotations

import keyword
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._calls import explains_bad_calls
from .._validate import _too_large, finite_real
from ..errors import ControlInputError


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


def _real(value, what: str) -> float | int:
    """``value`` as a Python int or float (NumPy and sympy numbers too), or ControlInputError."""
    if finite_real(value):
        return int(value) if isinstance(value, numbers.Integral) else float(value)
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ControlInputError(f"{what} must be a real number; got {value!r}.")
    if isinstance(value, numbers.Rational):     # an exact number past the floats (10**400)
        raise ControlInputError(_too_large(
            what, value, verb="is",
            advice="A slider's values are floats: choose the range in other units."))
    raise ControlInputError(f"{what} must be finite; got {value!r}.")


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
        checked = {_reachable(self, m, f"{label}: a mark", f"{label}: the mark",
                              "marks are values of the slider")
                   for m in tuple(marks)}            # a generator is read once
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
            end = self.min if value < self.min else self.max
            raise ControlInputError(
                f"Slider {self.name!r}: value must lie inside [min, max] = "
                f"[{self.min!r}, {self.max!r}]; got {value!r}. Try {end!r}, the nearest end "
                "(for values beyond the slider, call the functions the notebook uses directly)."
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
        try:
            return format(value, self.readout_format)
        except (TypeError, ValueError):
            raise ControlInputError(
                f"Slider {self.name!r}: label takes one of its values, a number; got "
                f"{value!r}.") from None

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


def _snap(value: float, slider: Slider):
    """Round ``value`` to the slider's step grid (anchored at min), inside the range."""
    k = round((value - slider.min) / slider.step)
    v = slider.min + k * slider.step
    v = min(max(v, slider.min), slider.max)
    return int(round(v)) if slider.integer else float(round(v, 12))


def _reachable(slider: Slider, value, what: str, the: str, outside: str):
    """``value`` as ``slider`` holds it, if the live slider can reach it: a number inside the
    range, on the step grid; else a ControlInputError (``what``: how the value is named when
    it is no number, "Slider 'k': a mark"; ``the``: before the value, "Slider 'k': the mark";
    ``outside``: after the range)."""
    v = _real(value, what)
    if not slider.min <= v <= slider.max:
        raise ControlInputError(f"{the} {value!r} lies outside [min, max] = "
                                f"[{slider.min!r}, {slider.max!r}]; {outside}.")
    on_grid = _snap(v, slider)
    if abs(on_grid - v) > 1e-9 * slider.step:
        raise ControlInputError(f"{the} {value!r} is not on the slider's steps of "
                                f"{slider.step:g} from {slider.min:g}, so the live slider cannot "
                                f"reach it; use {on_grid!r}, or a finer step.")
    return slider.check(v)


def _ends(control: Control, points: int) -> list:
    """``points`` values of a slider from min to max (exact ends, interior on the step grid);
    every option of a toggle or choice."""
    if isinstance(control, Slider):
        n = max(int(points), 2)
        inner = [_snap(v, control) for v in np.linspace(control.min, control.max, n)[1:-1]]
        vals = [control.check(control.min), *inner, control.check(control.max)]
        return list(dict.fromkeys(vals))
    return list(control.options)

