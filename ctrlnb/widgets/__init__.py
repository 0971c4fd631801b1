"""Live slider explorers: ipywidgets controls driving one persistent matplotlib figure.

An :class:`Explorer` separates the three things a slider cell does:

``compute(**values) -> dict``
    Pure numbers, no plotting (simulate, place poles, ...). It may put a string under
    ``"warning"`` ("unstable: a closed-loop pole at Re = +0.5 > 0"); the explorer shows it on
    the figure.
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

One concept a module: :mod:`~ctrlnb.widgets.controls` (:class:`Slider`, :class:`Toggle`,
:class:`Choice`), :mod:`~ctrlnb.widgets.explorer` (:class:`Explorer`),
:mod:`~ctrlnb.widgets.offline` (a handout's pre-rendered control) and
:mod:`~ctrlnb.widgets.testing` (:func:`sweep`, :func:`layout_problems`,
:func:`lines_under_legends`, :func:`time_redraw`, ...).
Import them all from ``ctrlnb.widgets``.
"""

from __future__ import annotations

from .controls import Choice, Control, Slider, Toggle
from .explorer import HANDOUT_BYTES, HANDOUT_ENV, PIXEL_RATIO_ENV, Explorer, handout_mode
from .offline import spoken_label
from .testing import (
    SweepResult,
    discrete_settings,
    layout_problems,
    lines_under_legends,
    slider_moves,
    sweep,
    time_redraw,
)

__all__ = [
    "Slider",
    "Toggle",
    "Choice",
    "Control",
    "Explorer",
    "SweepResult",
    "sweep",
    "discrete_settings",
    "layout_problems",
    "lines_under_legends",
    "spoken_label",
    "slider_moves",
    "time_redraw",
    "handout_mode",
    "HANDOUT_BYTES",
    "HANDOUT_ENV",
    "PIXEL_RATIO_ENV",
]

