"""Helpers for tests and benchmarks: move every control (:func:`sweep`), list every setting of the
switches (:func:`discrete_settings`), check the labels' layout (:func:`layout_problems`) and the
legends' places (:func:`lines_under_legends`), and time a redraw (:func:`time_redraw`).
"""

from __future__ import annotations

import inspect
import math
import statistics
import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from .._calls import explains_bad_calls
from .._validate import whole_number
from ..errors import ControlInputError
from .controls import Slider, _ends
from .explorer import Explorer


class SweepResult(NamedTuple):
    """One position of :func:`sweep`: the control, its value, and the error (None if fine)."""

    name: str
    value: Any
    error: str | None


#: The most values per slider :func:`sweep` and :func:`slider_moves` visit: each is a redraw
#: (tens of milliseconds), so 1,000 per slider already takes minutes.
MAX_POINTS = 1000
_POINTS_ADVICE = ("Each value is a redraw; to test a slider closely, give a few dozen, or move "
                  "it with explorer.set(name=value) where you look.")


def _not_an_explorer(caller: str, value) -> ControlInputError:
    """The error for a non-Explorer: a factory or a module gets the call to write instead."""
    hint = ""
    if inspect.ismodule(value) and callable(getattr(value, "explorer", None)):
        hint = (f" Pass the explorer it builds: "
                f"{caller}({value.__name__.rsplit('.', 1)[-1]}.explorer()).")
    elif callable(value) and getattr(value, "__name__", "") == "explorer":
        module = getattr(value, "__module__", "").rsplit(".", 1)[-1] or "module"
        hint = f" That is the factory; call it first: {caller}({module}.explorer())."
    return ControlInputError(f"{caller} needs an Explorer; got {type(value).__name__}.{hint}")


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
        Values per slider, evenly spaced including both ends (at most :data:`MAX_POINTS`).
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
        raise _not_an_explorer("sweep", explorer)
    points = whole_number(points, "sweep: points (values per slider)", minimum=2,
                          maximum=MAX_POINTS, advice=_POINTS_ADVICE)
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
    figure = _figure_of(figure, "layout_problems")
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


def _figure_of(figure, caller: str) -> Figure:
    """The Figure of ``figure`` (a Figure, or an Explorer's), with a canvas that can draw."""
    if isinstance(figure, Explorer):
        figure = figure.figure
    if not isinstance(figure, Figure):
        raise ControlInputError(f"{caller} needs a matplotlib Figure or an Explorer; got "
                                f"{type(figure).__name__}. For pyplot: {caller}(plt.gcf()).")
    if not hasattr(figure.canvas, "get_renderer"):   # a bare or closed Figure's FigureCanvasBase
        FigureCanvasAgg(figure)
    return figure


@explains_bad_calls
def lines_under_legends(figure) -> list[str]:
    """The visible lines of a figure that pass under a legend of their axes.

    A legend at ``loc="best"`` settles for the least covered place when there is no free one;
    this finds where that hides part of a line. Each line is taken as drawn (its steps, for a
    step plot), each segment sampled at 20 points; a line with markers only counts its
    markers.

    Parameters
    ----------
    figure : matplotlib.figure.Figure or Explorer
        The figure, or an explorer (its current picture).

    Returns
    -------
    list of str
        ``"<axes' y label or title>: <line's label>"`` for each covered line; empty when every
        legend is clear of the lines.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ctrlnb.widgets import lines_under_legends
    >>> fig = Figure()
    >>> ax = fig.add_subplot()
    >>> _ = ax.plot([0, 1], [0, 0], label="low"), ax.plot([0, 1], [1, 1], label="high")
    >>> _ = ax.set_ylabel("x"), ax.legend(loc="upper right")
    >>> lines_under_legends(fig)
    ['x: high']
    >>> _ = ax.legend(loc="center right")
    >>> lines_under_legends(fig)
    []
    """
    figure = _figure_of(figure, "lines_under_legends")
    figure.draw_without_rendering()          # "best" legends take their places at a draw
    renderer = figure.canvas.get_renderer()
    covered = []
    for ax in figure.axes:
        legend = ax.get_legend()
        if legend is None or not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer)
        for line in ax.get_lines():
            if not line.get_visible():
                continue
            xy = line.get_transform().transform(line.get_path().vertices)
            if line.get_linestyle() not in ("None", "", " ") and len(xy) > 1:
                w = np.linspace(0.0, 1.0, 20)[None, :, None]
                xy = ((1 - w) * xy[:-1, None, :] + w * xy[1:, None, :]).reshape(-1, 2)
            under = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                     & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
            if under.any():
                covered.append(f"{ax.get_ylabel() or ax.get_title()}: {line.get_label()}")
    return covered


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
        raise _not_an_explorer("discrete_settings", explorer)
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
        raise _not_an_explorer("slider_moves", explorer)
    points = whole_number(points, "slider_moves: points (values per slider)", minimum=2,
                          maximum=MAX_POINTS, advice=_POINTS_ADVICE)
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
        raise _not_an_explorer("time_redraw", explorer)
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
