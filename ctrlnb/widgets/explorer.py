"""The :class:`Explorer`: ipywidgets controls driving one persistent matplotlib figure.

See :mod:`ctrlnb.widgets` for the pattern (``compute``, ``setup``, ``update``) and an example.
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
import math
import os
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .._calls import explains_bad_calls, nearest_name
from .._validate import figure_size, positive_scalar, whole_number
from ..errors import ControlInputError, HandoutSizeWarning, warn
from .controls import Choice, Control, Slider, Toggle, _ends, _reachable, _same
from .offline import (
    _OFFLINE_JS,
    _combinations_html,
    _frame_alt,
    _Frames,
    _HandoutPlan,
    _html_bytes,
    _is,
    _joiner,
    _offline_note,
    size_text,
    spoken_label,
)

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
_MAX_PIXELS = 8000     # the widest live figure an explorer draws (before the pixel ratio)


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
    handout_pairs : sequence of (str, str), default ()
        Pairs of sliders that move together in the offline handout (a list, even of one pair;
        the order within a pair does not matter): every combination of
        their positions is drawn, so a reader can explore both freely (03's "keep p1 p2
        fixed": -1 and -6 against -2 and -3). Costs about as many frames as the two sliders'
        positions multiplied, in each setting of the toggles and choices; :meth:`to_html`
        draws them while they fit its budget, and its note says where they do. For one setting
        of several controls, ``handout_combinations`` costs far less.
    handout_combinations : sequence of dict, default ()
        Settings of several controls that a "Try this" prompt asks for, drawn in the offline
        handout (a list, even of one): ``[{"Kp": 400.0, "Kd": 40.0}]``. Each dict gives two
        or more controls a value; one of them may instead take a list of values, or ``...``
        for every position it has offline, and then moves while the others hold theirs
        (``{"controller": "pid", "Kp": 10.0, "Kd": 2.0, "Ki": ...}``). Drawn: every setting
        in which each control given one value is at that value or at its default (so the
        reader can set them in any order, alone or together), and each value of the one with
        several with all the others at theirs. Controls not named stay at their defaults: name
        a toggle or choice the prompt needs even where it is at its default, so the note tells
        the reader. A slider's values become positions of its offline slider, as its ``marks``
        do. Cost: up to 2^k frames for k controls given one value, one per value of the one
        with several, and a slider's new value is also a position in every setting kept.
        :meth:`to_html` draws them before the rest of its plan, which fits the budget around
        them (fewer frames per slider, or fewer settings kept), and its note names them.
    handout_bytes : int, default 2_500_000
        Size budget of the offline control (:meth:`to_html`'s ``max_bytes``): two of the
        default fit a 5 MB handout page; an explorer alone on its page may take more (measure
        the plan with :meth:`handout_size` and its ``max_bytes`` first).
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
                 handout_pairs: Sequence[tuple[str, str]] = (),
                 handout_combinations: Sequence[Mapping] = (),
                 handout_bytes: int = HANDOUT_BYTES,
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
        pairs = _slider_pairs(handout_pairs, controls)
        combinations = _combinations(handout_combinations, controls)
        handout_bytes = whole_number(handout_bytes, "Explorer: handout_bytes (the offline "
                                     "control's size budget, e.g. 2_500_000)", minimum=1)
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
        self.handout_pairs: tuple[tuple[str, str], ...] = pairs
        self.handout_combinations: tuple[dict, ...] = combinations
        self.handout_bytes = handout_bytes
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
                _tight_layout_below(fig, max(top - strip, 0.5))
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
        plus its default, its ``marks`` and the values :attr:`handout_combinations` give it
        if they are not among them; a toggle gets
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
        named: dict = {}    # the sliders' values in handout_combinations
        for combo in self.handout_combinations:
            for name, value in combo.items():
                if isinstance(self._by_name[name], Slider) and value is not ...:
                    named.setdefault(name, set()).update(
                        value if isinstance(value, list) else (value,))
        out = {}
        for c in self.controls:
            if isinstance(c, Slider):
                out[c.name] = sorted({*_ends(c, n), c.value, *c.marks, *named.get(c.name, ())})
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
                     max_bytes: int | None = None) -> dict:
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
            "contexts": the result of handout_contexts, "pairs": {(slider, slider): (the number
            of settings where their grid is drawn, the number of settings tried (those kept
            and the two sliders' contexts) in which both act)} for :attr:`handout_pairs`}``.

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
                "bytes": _html_bytes(pictures, plan.states, self.controls,
                                     cache.messages) + len(self._combinations_html()),
                "frames_per_slider": plan.frames_per_slider, "settings": plan.settings,
                "of": plan.of, "contexts": plan.contexts,
                "pairs": {(a, b): (len(drawn), acting) for a, b, drawn, acting in plan.pairs}}

    def to_html(self, frames: int | None = None, dpi: float | None = None,
                max_bytes: int | None = None) -> str:
        """A self-contained HTML/JavaScript control: pre-rendered frames, no kernel, no network.

        One ``<input type=range>`` per slider (a checkbox per toggle, a ``<select>`` per
        choice) swaps the ``src`` of one ``<img>`` among base64 PNG frames.

        The frames are drawn for one slider at a time: moving a slider puts the other sliders
        back to their defaults. The toggles and choices keep their setting: each slider's
        frames are drawn in every combination of the toggles' and choices' values, so that,
        say, a gain can be moved with the controller the reader picked. The settings of
        :attr:`handout_combinations` (a "Try this" prompt's) are always drawn, and the plan
        fits the budget around them (if they alone do not fit it, the control comes out larger
        than ``max_bytes``, with a :class:`~ctrlnb.errors.HandoutSizeWarning` that says by how
        much), in order:

        1. every combination, with ``frames`` per slider, or fewer (down to 5) if the frames
           do not fit ``max_bytes``;
        2. if none fits: each control alone, the others at their defaults, with ``frames``
           per slider, plus the combinations closest to the defaults while they fit; in the
           others, a move puts the other controls back to their defaults;
        3. if even each control alone does not fit: that, with fewer frames per slider
           (down to 3), and the toggles and choices do not keep their setting.

        Then, for each pair of :attr:`handout_pairs`, every combination of the two sliders'
        positions, in each setting of the toggles and choices that the plan keeps and in
        which both act (the defaults' first), while the control fits ``max_bytes``: moving one
        of the two keeps the other where that combination is drawn. A pair's grid is also
        tried in its sliders' contexts, and the note names the settings where it is drawn when
        that is not everywhere both act. The pairs come after the single sliders' plan, so a
        larger budget that keeps more settings for the sliders can leave less room for a pair.
        The payload's ``pairs`` lists the pairs drawn somewhere (as control indices).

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
        max_bytes : int, optional
            Size budget for this control (default :attr:`handout_bytes`, 2_500_000 unless the
            explorer was given another): the rendered frames plus an allowance for the HTML
            around them must fit, unless even step 3 at 3 frames per slider does not (then the
            control is built larger, with a :class:`~ctrlnb.errors.HandoutSizeWarning`). A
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
            ``{}``: the defaults); and ``pairs``, ``[[i, j], ...]``, the controls (by index)
            drawn together.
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
        """``{frame key: control values}``: the defaults, the settings of
        :attr:`handout_combinations` (:meth:`_combination_states`), and each control moved
        alone from the defaults (a slider in its context)."""
        defaults = self.defaults
        plan = {self._frame_key(self.controls, defaults): defaults,
                **self._combination_states(values)}
        for c in self.controls:
            base = {**defaults, **contexts.get(c.name, {})}
            for v in values[c.name]:
                vals = {**base, c.name: v}
                plan.setdefault(self._frame_key(self.controls, vals), vals)
        return plan

    def _combination_states(self, values: Mapping) -> dict:
        """``{frame key: control values}`` of every combination of
        :attr:`handout_combinations`: each subset of the controls given one value at that
        value (the rest at their defaults), and each of the values of the one given several
        (``...``: its ``values``) with all the others at theirs."""
        defaults = self.defaults
        states: dict = {}
        for combo in self.handout_combinations:
            fixed = {name: v for name, v in combo.items() if not _several(v)}
            for count in range(len(fixed) + 1):
                for names in itertools.combinations(fixed, count):
                    vals = {**defaults, **{name: fixed[name] for name in names}}
                    states.setdefault(self._frame_key(self.controls, vals), vals)
            for name, several in combo.items():
                if name in fixed:
                    continue
                for v in (values[name] if several is ... else several):
                    vals = {**defaults, **fixed, name: v}
                    states.setdefault(self._frame_key(self.controls, vals), vals)
        return states

    def _combination_text(self, combo: Mapping) -> str:
        """One of :attr:`handout_combinations` as the offline note names it: "pole p1 = -8.0
        with pole p2 = -8.0 (either alone or both, in either order)"; "K I at 10, 20 and 30
        once controller = PID and K P = 10 are set"."""
        said = self._spoken
        fixed = [_is(said(name), self._by_name[name].label(v)) for name, v in combo.items()
                 if not _several(v)]
        are = "is " if len(fixed) == 1 else "are "
        for name, several in combo.items():
            if several is ...:
                each = "each of its positions" if isinstance(self._by_name[name], Slider) else \
                    "each of its settings"
                return f"{said(name)} at {each} once {_and(fixed)} {are}set"
            if _several(several):
                listed = _and([self._by_name[name].label(v) for v in several])
                return f"{said(name)} at {listed} once {_and(fixed)} {are}set"
        order = "either alone or both, in either order" if len(fixed) == 2 else \
            "each alone or together, in any order"
        return f"{fixed[0]} with {_and(fixed[1:])} ({order})"

    def _combinations_html(self) -> str:
        """The list of :attr:`handout_combinations` under the offline note."""
        return _combinations_html([self._combination_text(c) for c in self.handout_combinations])

    def _acting_sliders(self, values: Mapping, contexts: Mapping,
                        frame: Callable[[Mapping], str]) -> set:
        """Names of the sliders whose frames differ with the defaults or in their context."""
        defaults = self.defaults
        acting = set()
        for c in self.controls:
            if isinstance(c, Slider):
                base = {**defaults, **contexts.get(c.name, {})}
                if _moves_picture(frame, base, c.name, values[c.name]):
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
            if c.name in acting and not _moves_picture(frame, base, c.name, values[c.name]):
                left.add(c.name)
                continue
            for vals in ({**base, c.name: v} for v in values[c.name]):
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
        named = "handout_bytes" if max_bytes is None else "max_bytes"   # the budget, as given
        max_bytes = self.handout_bytes if max_bytes is None else \
            positive_scalar(max_bytes, "max_bytes")
        values = self.handout_values(n)
        contexts = self._handout_contexts(values, dpi, cache)

        def frame(vals: Mapping) -> str:
            return self._cached_frame(vals, dpi, cache)

        listed = len(self._combinations_html())   # the note's list of the prompts' settings

        def size(states: Mapping) -> int:
            return _html_bytes({frame(v) for v in states.values()}, states, self.controls,
                               cache.messages) + listed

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
                count = self._combination_states(vals)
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
                    plan = self._with_pairs(
                        _HandoutPlan(vals, ctx, states, m, frame, settings=of, of=of,
                                     left_out=left), [{}, *settings], size, max_bytes)
                    return self._within_budget(plan, size, max_bytes, named)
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
            plan = self._with_pairs(
                _HandoutPlan(values, contexts, base, n, frame, settings=1, of=of,
                             left_out=any(contexts.values())), [{}], size, max_bytes)
            return self._within_budget(plan, size, max_bytes, named)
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
        plan = self._with_pairs(
            _HandoutPlan(values, contexts, states, n, frame, settings=kept, of=of,
                         left_out=left), [{}, *settings[:kept - 1]], size, max_bytes)
        return self._within_budget(plan, size, max_bytes, named)

    def _within_budget(self, plan: _HandoutPlan, size: Callable[[Mapping], int],
                       max_bytes: float, named: str) -> _HandoutPlan:
        """``plan``, with a :class:`~ctrlnb.errors.HandoutSizeWarning` if it is larger than
        ``max_bytes``: what it must draw does not fit (the settings of
        :attr:`handout_combinations`, always drawn, or one control at a time at 3 frames per
        slider). ``named``: where the budget came from, ``"handout_bytes"`` (the explorer's)
        or ``"max_bytes"`` (the call's), which the advice names."""
        total = size(plan.states)
        if total <= max_bytes:
            return plan
        prompts = self._combination_states(plan.values)
        settings = len(self.handout_combinations)
        if prompts and size(prompts) > max_bytes:
            what = ("the setting of handout_combinations, which is always drawn, takes"
                    if settings == 1 else f"the {settings} settings of handout_combinations, "
                    "which are always drawn, take")
            why = f"{what} {size_text(size(prompts))} alone"
            fix = "fewer settings in handout_combinations, "
        else:
            why = (f"even one control at a time, at {plan.frames_per_slider} frames per slider"
                   + (", with the settings of handout_combinations" if prompts else "")
                   + f", takes {size_text(total)}")
            fix = "a smaller figsize=, "
        warn(f"This explorer's offline control comes to about {size_text(total)}, over its "
             f"budget of {size_text(max_bytes)} ({named}): {why}. It is built anyway. Try a larger "
             f"{named}= (a handout page must stay under 5 MB), {fix}or a lower "
             "handout_dpi=.", HandoutSizeWarning)
        return plan

    def _pair_grid(self, values: Mapping, setting: Mapping, frame: Callable[[Mapping], str],
                   pair: tuple[str, str]) -> list[dict] | None:
        """Every combination of the two sliders' values in ``setting`` of the toggles and
        choices (the other sliders at their defaults), as rows ``{frame key: control values}``,
        one per value of the first; None if either slider changes nothing there (the page
        shows it in the setting where it acts)."""
        base = {**self.defaults, **setting}
        if not all(_moves_picture(frame, base, name, values[name]) for name in pair):
            return None
        a, b = pair
        return [{self._frame_key(self.controls, vals): vals
                 for vals in ({**base, a: va, b: vb} for vb in values[b])} for va in values[a]]

    def _with_pairs(self, plan: _HandoutPlan, settings: Sequence[Mapping],
                    size: Callable[[Mapping], int], max_bytes: float) -> _HandoutPlan:
        """``plan`` plus the grid of each of :attr:`handout_pairs`, in each of ``settings``
        (those whose slider frames the plan keeps, the defaults' first) and in the settings
        the two sliders are shown in where they change nothing with the defaults (their
        contexts), wherever both act, while the control fits ``max_bytes``. A grid is added
        row by row and given up at the first row that does not fit, so that a grid past the
        budget costs no more rendering than the budget holds."""
        pairs = []
        for a, b in self.handout_pairs:
            ctx_a, ctx_b = plan.contexts.get(a, {}), plan.contexts.get(b, {})
            candidates = [dict(setting) for setting in settings]
            for ctx in (ctx_a, ctx_b, {**ctx_a, **ctx_b}):
                if ctx and ctx not in candidates:
                    candidates.append(dict(ctx))
            drawn, acting = [], 0
            for setting in candidates:
                rows = self._pair_grid(plan.values, setting, plan.frame, (a, b))
                if rows is None:
                    continue
                acting += 1
                trial, fits = dict(plan.states), True
                for row in rows:
                    trial.update({key: vals for key, vals in row.items() if key not in trial})
                    if size(trial) > max_bytes:
                        fits = False
                        break
                if fits:
                    plan.states = trial
                    drawn.append(setting)
            pairs.append((a, b, tuple(drawn), acting))
        plan.pairs = tuple(pairs)
        return plan

    def _setting_text(self, setting: Mapping) -> str:
        """A setting of the toggles and choices as the offline page names it: "integrator on
        = on, method = back-calculation" ("" for the defaults)."""
        return ", ".join(_is(self._spoken(name), self._by_name[name].label(value))
                         for name, value in setting.items())

    def _spoken(self, name: str) -> str:
        """Control ``name``'s label as the offline page says it, without TeX."""
        return spoken_label(self._by_name[name].description or name)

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
                          "spoken": self._spoken(c.name),
                          "joiner": _joiner(self._spoken(c.name)),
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
                      f'aria-label="{html.escape(spec["spoken"])}" '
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
        note = _offline_note(plan, sliders=sum(isinstance(c, Slider) for c in self.controls),
                             spoken={spec["name"]: spec["spoken"] for spec in specs},
                             setting_text=self._setting_text)
        banners = [messages.get(picture, "") for picture in frames]
        alt = _frame_alt([(spec["spoken"], spec["labels"][spec["default"]]) for spec in specs],
                         banners[default_frame])
        # the first picture is the image's source (shown without JavaScript too); its slot in
        # the payload stays empty, and the script fills it from the image: stored once
        stored = [("" if i == default_frame else picture) for i, picture in enumerate(frames)]
        order = {c.name: i for i, c in enumerate(self.controls)}
        pairs = [[order[a], order[b]] for a, b, drawn, _ in plan.pairs if drawn]
        payload = json.dumps({"frames": stored, "banners": banners, "states": states,
                              "controls": specs, "pairs": pairs}, separators=(",", ":"))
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
            f"{html.escape(note)}{self._combinations_html()}</div></div>"
            f'<img class="ctrlnb-offline-image" alt="{html.escape(alt)}" '
            f'src="data:image/png;base64,{frames[default_frame]}">'
            # what the banner says, for a screen reader: announced when it changes
            f'<div class="ctrlnb-offline-status" role="status" style="position:absolute;'
            f'width:1px;height:1px;overflow:hidden;clip:rect(0 0 0 0);white-space:nowrap">'
            f"{html.escape(banners[default_frame])}</div>"
            f'<script type="application/json" class="ctrlnb-offline-frames">{payload}</script>'
            f"<script>{_OFFLINE_JS.replace('ROOT_ID', root_id)}</script></div>"
        )


def _and(items: Sequence[str]) -> str:
    """"a", "a and b", "a, b and c"."""
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _several(value) -> bool:
    """Whether a value of a checked combination is several: a list, or ``...``."""
    return value is ... or isinstance(value, list)


def _combinations(combos, controls: Sequence[Control]) -> tuple[dict, ...]:
    """``handout_combinations`` checked: dicts ``{control name: value}`` of two or more
    controls, each value one the live control can take (a choice's as its option); at most
    one control per dict may take several (a list or tuple of them, kept as a list, which no
    option of a choice can be; or ``...``: every offline position).

    Examples
    --------
    >>> from ctrlnb import Slider, Toggle
    >>> controls = [Slider("p1", -8.0, 1.0, -2.0, step=0.5), Slider("p2", -8.0, 1.0, -3.0),
    ...             Toggle("on", False)]
    >>> _combinations([{"p1": -8, "p2": -8}, {"on": True, "p1": (-1, -4)}], controls)
    ({'p1': -8.0, 'p2': -8.0}, {'on': True, 'p1': [-1.0, -4.0]})
    >>> _combinations([{"p1": -8, "p3": -8}], controls)
    Traceback (most recent call last):
        ...
    ctrlnb.errors.ControlInputError: Explorer: handout_combinations: 'p3' is not a control ...
    """
    by_name = {c.name: c for c in controls}
    where = "Explorer: handout_combinations"
    example = ("e.g. handout_combinations=[{" + ", ".join(
        f"{c.name!r}: {c.value!r}" for c in controls[:2]) + "}]") if len(controls) > 1 else \
        "an explorer with one control has nothing to combine: leave handout_combinations out"
    if isinstance(combos, Mapping):
        raise ControlInputError(f"{where} is a list of combinations; got one, {combos!r:.60}: "
                                f"put it in a list (handout_combinations=[{combos!r:.60}]).")
    if isinstance(combos, str) or not isinstance(combos, Iterable):
        raise ControlInputError(f"{where} must be a list of dicts {{control name: value}}; got "
                                f"{combos!r:.60} ({example}).")
    out: list[dict] = []
    for combo in combos:
        if not isinstance(combo, Mapping) or len(combo) < 2:
            (name, value), = combo.items() if isinstance(combo, Mapping) and len(combo) == 1 \
                else ((None, None),)
            slider = isinstance(by_name.get(name), Slider) and value is not ...
            values = tuple(value) if isinstance(value, list | tuple) else (value,)
            raise ControlInputError(
                f"{where}: each combination is a dict of two or more controls and their values; "
                f"got {combo!r:.60} (" + (
                    f"for a slider's values, give it marks={values!r}" if slider else
                    "one control alone needs no combination: a switch's or list's settings and "
                    "a slider's positions are drawn already" if name is not None else example)
                + ").")
        checked: dict = {}
        for name, value in combo.items():
            if not isinstance(name, str) or name not in by_name:
                hint = nearest_name(name, list(by_name)) if isinstance(name, str) else None
                raise ControlInputError(
                    f"{where}: {name!r:.40} is not a control of this explorer; its controls "
                    f"are {list(by_name)}" + (f" (did you mean {hint!r}?)" if hint else "") + ".")
            control = by_name[name]
            several = isinstance(value, list) or isinstance(value, tuple) and not (
                isinstance(control, Choice) and any(_same(value, o) for o in control.options))
            try:
                if value is ...:
                    checked[name] = ...
                elif several:
                    if not value:
                        raise ControlInputError("an empty list: give it at least one value, or "
                                                "... for every position")
                    checked[name] = list(dict.fromkeys(_combination_value(control, v)
                                                       for v in value))
                else:
                    checked[name] = _combination_value(control, value)
            except ControlInputError as exc:
                raise ControlInputError(f"{where}: {name!r} = {value!r:.60}: {exc}") from None
        lines = [name for name, v in checked.items() if _several(v)]
        if len(lines) > 1:
            raise ControlInputError(
                f"{where}: {combo!r:.80} gives several values to {lines}; only one control of "
                "a combination may take several (a list, or ...): split it into combinations.")
        if checked in out:
            raise ControlInputError(f"{where}: {combo!r:.80} is given twice; give it once.")
        out.append(checked)
    return tuple(out)


def _combination_value(control: Control, value):
    """``value`` as ``control`` holds it, if the live control can take it."""
    if isinstance(control, Slider):
        return _reachable(control, value, "a value", "the value",
                          "a combination's values are values of the slider")
    if isinstance(control, Choice):
        return control.options[control._index(value)]        # 1.0 for the option 1: 1
    return control.check(value)


def _moves_picture(frame: Callable[[Mapping], str], base: Mapping, name: str,
                   values: Sequence) -> bool:
    """Whether moving slider ``name`` through ``values`` from the control values ``base``
    changes the offline picture (``frame``: control values -> picture)."""
    return len({frame({**base, name: v}) for v in values}) > 1


def _slider_pairs(pairs, controls: Sequence[Control]) -> tuple[tuple[str, str], ...]:
    """``handout_pairs`` checked: pairs of names of two different sliders among ``controls``.

    Examples
    --------
    >>> from ctrlnb import Slider, Toggle
    >>> controls = [Slider("p1", -8, 1, -2), Slider("p2", -8, 1, -3), Toggle("on", False)]
    >>> _slider_pairs([("p1", "p2")], controls)
    (('p1', 'p2'),)
    >>> _slider_pairs([("p1", "on")], controls)
    Traceback (most recent call last):
        ...
    ctrlnb.errors.ControlInputError: Explorer: handout_pairs: 'on' is a Toggle, not a Slider; ...
    """
    sliders = [c.name for c in controls if isinstance(c, Slider)]
    kinds = {c.name: type(c).__name__ for c in controls}
    where = "Explorer: handout_pairs"
    example = f"e.g. handout_pairs=[{tuple(sliders[:2])!r}]" if len(sliders) > 1 else \
        "an explorer with one slider has no pair to draw: leave handout_pairs out"
    if isinstance(pairs, str | Mapping) or not isinstance(pairs, Iterable):
        raise ControlInputError(f"{where} must be a list of (slider, slider) name pairs; got "
                                f"{pairs!r:.60} ({example}).")
    if isinstance(pairs, Sequence) and len(pairs) == 2 and all(isinstance(p, str) for p in pairs):
        raise ControlInputError(f"{where} is a list of pairs; got one pair, {tuple(pairs)!r:.60}: "
                                f"put it in a list (handout_pairs=[{tuple(pairs)!r:.60}]).")
    out = []
    for pair in pairs:
        if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise ControlInputError(f"{where}: each pair is two slider names; got {pair!r:.60} "
                                    f"({example}).")
        for name in pair:
            if not isinstance(name, str) or name not in kinds:
                hint = nearest_name(name, sliders) if isinstance(name, str) else None
                raise ControlInputError(
                    f"{where}: {name!r:.40} is not a control of this explorer; its sliders are "
                    f"{sliders}" + (f" (did you mean {hint!r}?)" if hint else "") + ".")
            if kinds[name] != "Slider":
                raise ControlInputError(f"{where}: {name!r} is a {kinds[name]}, not a Slider; "
                                        f"only two sliders make a pair ({example}).")
        if pair[0] == pair[1]:
            raise ControlInputError(f"{where}: {pair!r} pairs a slider with itself; name two "
                                    f"different sliders ({example}).")
        key = (pair[0], pair[1])
        if key in out:
            raise ControlInputError(f"{where}: {pair!r} is given twice; give each pair once.")
        if key[::-1] in out:
            raise ControlInputError(f"{where}: {pair!r} repeats {key[::-1]!r}: the order within "
                                    "a pair does not matter, so give it once.")
        out.append(key)
    return tuple(out)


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


def _tight_layout_below(fig: Figure, top: float) -> None:
    """``fig.tight_layout(rect=(0, 0, 1, top))`` for axes on one grid, in one layout pass.

    Given a ``rect``, matplotlib measures every axes' decorations twice, at the same positions:
    once for the margins, once again to fit them into the rect. With a single grid, the second
    pass only lowers the top margin by ``1 - top`` and rescales ``hspace`` so that the gaps
    between rows keep their height; this does that after one plain ``tight_layout``. Other
    figures (several grids, or none) get matplotlib's own two passes.
    """
    specs = [ax.get_subplotspec() for ax in fig.axes]
    grids = {id(spec.get_gridspec()) for spec in specs if spec is not None}
    if None in specs or len(grids) != 1:
        fig.tight_layout(rect=(0.0, 0.0, 1.0, top))
        return
    rows = specs[0].get_gridspec().nrows
    fig.tight_layout()
    pars = fig.subplotpars
    new_top = pars.top - (1.0 - top)
    height = (pars.top - pars.bottom) / (rows + (rows - 1) * pars.hspace)  # one row's axes
    gap = pars.hspace * height                                               # between rows
    new_height = (new_top - pars.bottom - gap * (rows - 1)) / rows
    if new_height > 0:          # else matplotlib would warn and leave the layout as it is
        # one row has no gap to keep: its hspace stays (None), as matplotlib leaves it
        fig.subplots_adjust(top=new_top, hspace=gap / new_height if rows > 1 else None)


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


