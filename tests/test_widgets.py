"""Tests for ctrlnb.widgets: one persistent figure, banners instead of exceptions, the offline
HTML control, and the sweep / timing helpers."""

from __future__ import annotations

import base64
import html
import io
import itertools
import json
import re
import warnings
from fractions import Fraction

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure
from PIL import Image

from ctrlnb import widgets
from ctrlnb.errors import ControlInputError, HandoutSizeWarning
from ctrlnb.explorers import regulator
from ctrlnb.plotting import eigenvalue_title, response_layout, update_response
from ctrlnb.widgets import (
    PIXEL_RATIO_ENV,
    Choice,
    Explorer,
    Slider,
    SweepResult,
    Toggle,
    discrete_settings,
    handout_mode,
    lines_under_legends,
    slider_moves,
    sweep,
    time_redraw,
)

matplotlib.use("Agg")

T = np.linspace(0.0, 4.0, 41)
PNG = b"\x89PNG\r\n\x1a\n"


class Counter:
    def __init__(self):
        self.calls = 0


def make_explorer(counter: Counter | None = None, **kwargs) -> Explorer:
    """A small regulator-like explorer: a pole slider (raises at 0, warns when unstable), a
    gain slider, a toggle and a choice."""

    def compute(pole, gain, damped, shape):
        if counter is not None:
            counter.calls += 1
        if pole == 0:
            raise ZeroDivisionError("pole at the origin")
        rate = pole if not damped else pole - 0.5
        y = gain * np.exp(rate * T) * (np.cos(T) if shape == "cos" else 1.0)
        data = {"t": T, "x": np.column_stack([y, rate * y]), "u": -y, "poles": [rate],
                "title": eigenvalue_title([rate], digits=2)}
        if rate > 0:
            data["warning"] = f"unstable: closed-loop pole at {rate:+.2g}"
        return data

    def setup(fig):
        return response_layout(fig, states=("$x_1$", "$x_2$"), with_poles=True)

    def update(artists, data):
        update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"],
                        title=data["title"])

    controls = kwargs.pop("controls", None) or [Slider("pole", -3.0, 1.0, -1.0, step=0.5),
                                                Slider("gain", 1, 5, 2),
                                                Toggle("damped", False),
                                                Choice("shape", ["exp", "cos"])]
    kwargs.setdefault("figsize", (4, 2.5))
    kwargs.setdefault("dpi", 40)
    kwargs.setdefault("handout_dpi", 30)
    kwargs.setdefault("handout_frames", 4)
    return Explorer(compute, setup, update, controls, **kwargs)


@pytest.fixture
def ex():
    return make_explorer()


@pytest.fixture(autouse=True)
def _no_handout_env(monkeypatch):
    monkeypatch.delenv("CTRLNB_HANDOUT", raising=False)
    monkeypatch.delenv(PIXEL_RATIO_ENV, raising=False)


def _png_ok(data: bytes) -> bool:
    if not data.startswith(PNG):
        return False
    Image.open(io.BytesIO(data)).verify()
    return True


# --------------------------------------------------------------------------- one figure


def test_the_figure_and_artists_are_created_once(ex):
    fig, artists, axes = ex.figure, dict(ex.artists), list(ex.figure.axes)
    lines = [id(line) for line in artists["states"]]
    pngs = {ex.png}
    for value in (-3.0, -2.0, 0.5, 1.0):
        ex.set(pole=value)
        pngs.add(ex.png)
    assert ex.figure is fig
    assert list(ex.figure.axes) == axes
    assert [id(line) for line in ex.artists["states"]] == lines
    assert all(len(ax.lines) == len(a.lines) for ax, a in zip(fig.axes, axes, strict=True))
    assert len(pngs) == 5          # every move changed the picture
    assert all(_png_ok(p) for p in pngs)


def test_png_changes_when_a_slider_moves_and_returns_when_moved_back(ex):
    before = ex.png
    ex.set(gain=5)
    assert ex.png != before
    ex.set(gain=2)
    assert ex.png == before


def test_the_layout_is_done_once_not_on_every_redraw(ex):
    positions = [ax.get_position().bounds for ax in ex.figure.axes]
    for move in ({"pole": 1.0}, {"pole": 0.0}, {"gain": 5}, {"pole": -3.0}):
        ex.set(**move)
        assert [ax.get_position().bounds for ax in ex.figure.axes] == positions


def _two_panels(scale):
    return {"y": scale * np.linspace(-1.0, 1.0, 11)}


def _two_panels_setup(fig):
    axes = fig.subplots(1, 2)
    lines = [ax.plot(np.arange(11.0), np.zeros(11))[0] for ax in axes]
    for ax in axes:
        ax.set_ylabel("value")
    return {"lines": lines, "axes": axes}


def _two_panels_update(art, data):
    for line, ax in zip(art["lines"], art["axes"], strict=True):
        line.set_ydata(data["y"])
        ax.relim()
        ax.autoscale_view()


def test_y_labels_stay_where_the_layout_made_room_for_wider_tick_labels():
    # Laid out at "-1.0"; at scale 4000 the tick labels read "-4000". The labels used to move
    # left of them at each draw, the right panel's across the left panel's frame.
    ex = Explorer(_two_panels, _two_panels_setup, _two_panels_update,
                  [Slider("scale", 1.0, 4000.0, 1.0)], figsize=(5, 2.5), dpi=60)
    renderer = ex.figure.canvas.get_renderer()
    left, right = ex.figure.axes

    def label_box(ax):
        return ax.yaxis.label.get_window_extent(renderer)

    before = [label_box(ax).bounds for ax in (left, right)]
    ex.set(scale=4000.0)
    assert any("4000" in t.get_text() for t in right.get_yticklabels())
    assert [label_box(ax).bounds for ax in (left, right)] == before        # pinned
    assert label_box(left).x0 >= 0
    assert label_box(right).x0 > left.get_window_extent(renderer).x1     # not on the left panel
    widest_tick = max(t.get_window_extent(renderer).x1 - t.get_window_extent(renderer).x0
                      for t in right.get_yticklabels() if t.get_text())
    assert label_box(right).x1 < right.get_window_extent(renderer).x0 - widest_tick


def _grid_figure(kind: str) -> Figure:
    fig = Figure(figsize=(8, 5), dpi=72)
    if kind == "2x2 with a tall right panel":       # the state-space explorers' grid
        grid = fig.add_gridspec(2, 2)
        axes = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0]),
                fig.add_subplot(grid[:, 1])]
    elif kind == "3x1":
        axes = list(fig.subplots(3, 1))
    elif kind == "1x1":
        axes = [fig.add_subplot()]
    else:                                            # two grids: matplotlib's own two passes
        axes = [fig.add_subplot(2, 1, 1), fig.add_subplot(2, 2, 3), fig.add_subplot(2, 2, 4)]
    for k, ax in enumerate(axes):
        ax.plot([0, 1], [0, 10.0 ** (2 * k)])
        ax.set(title=f"panel {k}", xlabel="time", ylabel=f"$x_{k}$ (long label)")
    return fig


@pytest.mark.parametrize("kind", ["2x2 with a tall right panel", "3x1", "1x1", "two grids"])
@pytest.mark.parametrize("top", [0.9, 0.75])
def test_the_one_pass_layout_is_matplotlibs_layout_in_a_rect(kind, top):
    from ctrlnb.widgets.explorer import _tight_layout_below

    ours, theirs = _grid_figure(kind), _grid_figure(kind)
    _tight_layout_below(ours, top)
    theirs.tight_layout(rect=(0.0, 0.0, 1.0, top))
    for a, b in zip(ours.axes, theirs.axes, strict=True):
        np.testing.assert_allclose(a.get_position().bounds, b.get_position().bounds,
                                   rtol=0, atol=1e-12)
    assert max(ax.get_position().y1 for ax in ours.axes) < top    # the strip above stays free


def test_no_pyplot_figure_is_ever_registered():
    before = plt.get_fignums()
    e = make_explorer()
    e.set(pole=1.0)
    sweep(e)
    e.widget  # noqa: B018
    e.to_html(frames=2)
    assert plt.get_fignums() == before


def test_one_compute_per_change():
    counter = Counter()
    # not "auto": that recomputes once more when the first draw was slow (a loaded machine)
    e = make_explorer(counter, continuous_update=True)
    assert counter.calls == 1           # the first draw
    e.widget  # noqa: B018 -- with widgets built, syncing them must not redraw again
    e.set(pole=-2.0, gain=3)
    assert counter.calls == 2
    e.redraw()
    assert counter.calls == 3


# --------------------------------------------------------------------------- banners


def test_compute_error_is_shown_not_raised(ex):
    ex.set(pole=0.0)
    assert ex.data is None
    assert ex.last_error == "Cannot compute: ZeroDivisionError: pole at the origin"
    assert ex.banner.startswith("Cannot compute")
    ex.set(pole=-1.0)
    assert ex.last_error is None and ex.banner == ""


def test_warning_is_shown_then_cleared(ex):
    ex.set(pole=1.0)
    assert ex.last_error is None
    assert ex.banner == "Warning: unstable: closed-loop pole at +1"
    assert ex.data["warning"].startswith("unstable")
    ex.set(damped=True, pole=-1.0)
    assert ex.banner == ""
    assert not ex._banner.get_visible()


def test_update_error_is_shown_as_cannot_draw():
    def update(artists, data):
        raise KeyError("x_des")

    e = Explorer(lambda k: {"k": k}, lambda fig: {}, update, [Slider("k", 0.0, 1.0, 0.5)])
    assert e.last_error == "Cannot draw: KeyError: 'x_des'"
    assert e.data == {"k": 0.5}


def test_compute_must_return_a_dict():
    e = Explorer(lambda k: [k], lambda fig: {}, lambda a, d: None, [Slider("k", 0.0, 1.0, 0.5)])
    assert e.last_error == "Cannot compute: TypeError: compute must return a dict; it returned list"


def test_python_warnings_inside_compute_become_a_banner():
    def compute(k):
        warnings.warn("M_A is badly conditioned", UserWarning, stacklevel=1)
        return {"k": k}

    e = Explorer(compute, lambda fig: {}, lambda a, d: None, [Slider("k", 0.0, 1.0, 0.5)])
    assert e.banner == "Warning: M_A is badly conditioned"
    assert e.last_error is None


def test_a_long_message_is_shortened_on_the_figure_and_kept_whole():
    message = "the system is not controllable " * 20

    def compute(k):
        raise ControlInputError(message)

    e = Explorer(compute, lambda fig: {}, lambda a, d: None, [Slider("k", 0.0, 1.0, 0.5)],
                 figsize=(4, 3))
    assert e.banner.endswith("...") and len(e.banner) < len(e.last_error)
    assert e.message == e.last_error == "Cannot compute: " + " ".join(message.split())
    e.widget  # noqa: B018
    e.redraw()
    assert "not controllable" in e._status.value


def test_setup_must_return_a_dict():
    with pytest.raises(ControlInputError, match="setup.*must return a dict"):
        Explorer(lambda k: {}, lambda fig: None, lambda a, d: None, [Slider("k", 0, 1, 0)])


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(("args", "match"), [
    (("k", 1.0, 0.0, 0.5), "min must be smaller than max"),
    (("k", 0.0, 0.0, 0.0), "min must be smaller than max"),
    (("k", 0.0, 1.0, 2.0), r"value must lie inside \[min, max\] = \[0.0, 1.0\]; got 2.0"),
    (("k", 0.0, 1.0, -0.1), "value must lie inside"),
    (("k", 0.0, np.inf, 0.0), "max must be finite"),
    (("k", 0.0, 10**400, 0.0), r"max is a number too large for floating point \(got about "
                               r"1e400; the largest float is about 1.8e308\)\. A slider's "
                               r"values are floats: choose the range in other units\.$"),
    (("k", 0.0, sp.Integer(10) ** 400, 0.0), r"max is a number too large .*about 1e400;"),
    (("k", -10**400, 1.0, 0.0), r"min is a number too large .*about 1e400;"),   # its size
    (("k", 0.0, Fraction(10**400, 3), 0.0), r"max is a number too large .*about 1e400;"),
    (("k", 0.0, 1.0, True), "value must be a real number"),
    (("2k", 0.0, 1.0, 0.5), "Python identifier"),
])
def test_slider_validation(args, match):
    with pytest.raises(ControlInputError, match=match):
        Slider(*args)


@pytest.mark.parametrize("value", ["a", None, [1.0]])
def test_a_slider_label_of_something_not_a_number_says_so(value):
    with pytest.raises(ControlInputError, match=r"Slider 'p': label takes one of its values, "
                                                r"a number; got"):
        Slider("p", 0.0, 1.0, 0.5).label(value)


@pytest.mark.parametrize("step", [0.0, -0.1, 2.0])
def test_slider_step_must_be_positive_and_fit_the_range(step):
    with pytest.raises(ControlInputError, match="step must be positive"):
        Slider("k", 0.0, 1.0, 0.5, step=step)


def test_slider_defaults():
    s = Slider("k", 0.0, 2.0, 1.0)
    assert s.step == pytest.approx(0.02) and s.readout_format == ".2f" and s.description == "k"
    i = Slider("n", 1, 10, 3)
    assert i.integer and i.step == 1 and i.readout_format == "d"
    assert type(i._widget(True)).__name__ == "IntSlider"
    assert type(s._widget(False)).__name__ == "FloatSlider"
    assert s._widget(False).continuous_update is False
    assert Slider("k", 0.0, 1.0, 0.5, continuous_update=True)._widget(False).continuous_update


def test_integer_slider_refuses_fractions_instead_of_truncating():
    n = Slider("n", 1, 10, 5)
    assert n.check(3) == 3 and n.check(3.0) == 3 and type(n.check(3.0)) is int
    with pytest.raises(ControlInputError, match=r"whole numbers .* got 2.7. Try 3"):
        n.check(2.7)


def test_toggle_and_choice_validation():
    with pytest.raises(ControlInputError, match="True or False"):
        Toggle("on", 1)
    with pytest.raises(ControlInputError, match="options is empty"):
        Choice("c", [])
    with pytest.raises(ControlInputError, match="must be one of"):
        Choice("c", ["a", "b"], "z")
    with pytest.raises(ControlInputError, match="list of values"):
        Choice("c", "ab")
    c = Choice("c", {"first": 1, "second": 2}, 2)
    assert c.options == (1, 2) and c.value == 2 and c.label(1) == "first"


def test_explorer_validation():
    f = lambda **k: {}  # noqa: E731
    with pytest.raises(ControlInputError, match=r"unique; \['k'\] repeat"):
        Explorer(f, lambda fig: {}, lambda a, d: None,
                 [Slider("k", 0, 1, 0), Toggle("k")])
    with pytest.raises(ControlInputError, match="controls is empty"):
        Explorer(f, lambda fig: {}, lambda a, d: None, [])
    with pytest.raises(ControlInputError, match="compute must be a function"):
        Explorer(None, lambda fig: {}, lambda a, d: None, [Toggle("k")])
    with pytest.raises(ControlInputError, match="Slider, Toggle or Choice"):
        Explorer(f, lambda fig: {}, lambda a, d: None, [("k", 0, 1)])


@pytest.mark.parametrize("helper", [sweep, slider_moves])
def test_sweep_and_slider_moves_refuse_a_points_count_that_would_run_for_hours(ex, helper):
    with pytest.raises(ControlInputError, match=r"points \(values per slider\) must be at most "
                                                r"1,000; got 1000000000\. Each value is a redraw"):
        helper(ex, 10**9)
    assert len(slider_moves(ex, 1000)) >= 2


def test_set_rejects_unknown_names_and_values_out_of_range(ex):
    with pytest.raises(ControlInputError, match=r"no control named 'poles'.*\['pole', 'gain'"):
        ex.set(poles=1.0)
    with pytest.raises(ControlInputError, match=r"Slider 'pole': value must lie inside \[min, "
                       r"max\] = \[-3.0, 1.0\]; got 5.0\. Try 1.0, the nearest end"):
        ex.set(pole=5.0)
    with pytest.raises(ControlInputError, match=r"got -4.0\. Try -3.0, the nearest end"):
        ex.set(pole=-4.0)
    with pytest.raises(ControlInputError, match="must be one of"):
        ex.set(shape="sin")
    assert ex.values == ex.defaults


@settings(derandomize=True, max_examples=60, deadline=None)
@given(lo=st.floats(-1e3, 1e3), span=st.floats(1e-3, 1e3), frac=st.floats(0.0, 1.0),
       outside=st.floats(1e-6, 1e3))
def test_slider_accepts_inside_rejects_outside(lo, span, frac, outside):
    hi = lo + span
    value = min(max(lo + frac * span, lo), hi)
    s = Slider("k", lo, hi, value)
    assert s.check(value) == value
    with pytest.raises(ControlInputError):
        s.check(hi + outside * span)
    with pytest.raises(ControlInputError):
        s.check(lo - outside * span)


# --------------------------------------------------------------------------- widgets


def _png_size(data: bytes) -> tuple[int, int]:
    with Image.open(io.BytesIO(data)) as img:
        return img.size


def test_pixel_ratio_sharpens_the_image_at_the_same_size_on_the_page(monkeypatch):
    monkeypatch.delenv(PIXEL_RATIO_ENV, raising=False)
    one, two = make_explorer(), make_explorer(pixel_ratio=2)
    assert one.pixel_ratio == 1.0 and two.pixel_ratio == 2.0 and two.dpi == one.dpi == 40
    w, h = _png_size(one.png)
    assert (w, h) == (160, 100)                              # 4 x 2.5 in at 40 dpi
    assert _png_size(two.png) == (2 * w, 2 * h)
    two.set(pole=0.5)                                        # a redraw keeps the resolution
    assert _png_size(two.png) == (2 * w, 2 * h)
    # on the page both take figsize x dpi CSS pixels
    for e in (one, two):
        assert (e.image.layout.width, e.image.layout.height) == (f"{w}px", f"{h}px")
    # the axes sit at the same place: the layout does not depend on the resolution
    for a, b in zip(one.figure.axes, two.figure.axes, strict=True):
        assert np.allclose(a.get_position().bounds, b.get_position().bounds, atol=0.02)
    # the offline frames keep their own resolution
    assert _png_size(base64.b64decode(_payload(two.to_html(frames=2))["frames"][0])) == \
        _png_size(base64.b64decode(_payload(one.to_html(frames=2))["frames"][0]))


def test_pixel_ratio_from_the_environment(monkeypatch):
    monkeypatch.setenv(PIXEL_RATIO_ENV, "2")
    assert make_explorer().pixel_ratio == 2.0
    assert make_explorer(pixel_ratio=1).pixel_ratio == 1.0     # an argument wins
    monkeypatch.setenv(PIXEL_RATIO_ENV, "sharp")
    with pytest.raises(ControlInputError, match=r"CTRLNB_PIXEL_RATIO must be a number from 1 "
                                                r"to 4.*got 'sharp'.*restart JupyterLab"):
        make_explorer()


@pytest.mark.parametrize("bad", [0.5, 0, 5, -2, "x", float("nan"), True])
def test_pixel_ratio_out_of_range_is_refused(bad, monkeypatch):
    monkeypatch.delenv(PIXEL_RATIO_ENV, raising=False)
    with pytest.raises(ControlInputError, match=r"pixel_ratio must be a number from 1 to 4"):
        make_explorer(pixel_ratio=bad)


def test_moving_a_widget_redraws_and_set_moves_the_widget(ex):
    w = ex.control_widgets
    assert set(w) == {"pole", "gain", "damped", "shape"}
    before = ex.image.value
    w["gain"].value = 4
    assert ex.values["gain"] == 4 and ex.data["x"][0, 0] == pytest.approx(4.0)
    assert ex.image.value == ex.png != before
    ex.set(pole=-2.5, shape="cos")
    assert w["pole"].value == -2.5 and w["shape"].value == "cos"
    assert ex.image.value == ex.png


def test_display_gives_the_widget_box(ex):
    bundle = ex._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["application/vnd.jupyter.widget-view+json"]["model_id"] == ex.widget.model_id
    assert "<Figure size" not in repr(ex)


def test_continuous_update_choice(monkeypatch):
    # "auto" judges the first redraw against _LIVE_SECONDS, so the test sets that threshold
    # rather than rely on how fast a shared machine draws
    monkeypatch.setattr(widgets.explorer, "_LIVE_SECONDS", float("inf"))
    counter = Counter()
    assert make_explorer(counter).continuous_update is True       # a fast first redraw
    assert counter.calls == 1
    monkeypatch.setattr(widgets.explorer, "_LIVE_SECONDS", 0.0)
    counter = Counter()
    assert make_explorer(counter).continuous_update is False      # slow, and slow again
    assert counter.calls == 2                # a slow first compute is given a second chance
    e = make_explorer(continuous_update=False)
    assert e.control_widgets["pole"].continuous_update is False


def test_controls_above_the_figure():
    e = make_explorer(controls_position="top")
    assert type(e.widget).__name__ == "VBox"
    with pytest.raises(ControlInputError, match="controls_position"):
        make_explorer(controls_position="right")


# --------------------------------------------------------------------------- sweep


def test_sweep_visits_both_ends_of_every_control_and_reports_errors(ex):
    results = sweep(ex)
    assert all(isinstance(r, SweepResult) for r in results)
    visited = [(r.name, r.value) for r in results]
    assert visited == [("pole", -3.0), ("pole", 1.0), ("gain", 1), ("gain", 5),
                       ("damped", False), ("damped", True), ("shape", "exp"), ("shape", "cos")]
    assert all(r.error is None for r in results)
    assert ex.values == ex.defaults


def test_sweep_records_a_compute_error_at_an_end():
    e = Explorer(lambda k: {"y": 1 / k}, lambda fig: {}, lambda a, d: None,
                 [Slider("k", 0.0, 2.0, 1.0)])
    (low, high) = sweep(e)
    assert low == ("k", 0.0, "Cannot compute: ZeroDivisionError: float division by zero")
    assert high == ("k", 2.0, None)
    assert e.last_error is None          # back at the default


def test_sweep_with_interior_points(ex):
    results = [r for r in sweep(ex, points=5) if r.name == "pole"]
    assert [r.value for r in results] == [-3.0, -2.0, -1.0, 0.0, 1.0]
    errors = {r.value: r.error for r in results}
    assert errors[0.0].startswith("Cannot compute") and errors[1.0] is None


def test_slider_moves_cover_every_control(ex):
    moves = slider_moves(ex, points=3)
    assert {name for m in moves for name in m} == {"pole", "gain", "damped", "shape"}
    assert {"pole": -3.0} in moves and {"pole": 1.0} in moves and {"shape": "cos"} in moves


# --------------------------------------------------------------------------- timing helper


def test_time_redraw_uses_cached_results_for_the_floor():
    counter = Counter()
    e = make_explorer(counter)
    moves = [{"pole": -2.0}, {"gain": 4}, {"pole": 0.0}]
    start = counter.calls
    timing = time_redraw(e, moves, repeats=2)
    # compute: once per move for the cache, then once per move per live pass (+1 warm-up)
    # and one per reset to the start values; never in the floor
    resets = 2 + 1 + 1
    assert counter.calls - start == len(moves) * (1 + 2 + 1) + resets
    assert timing["samples"] == len(moves) * 2
    assert set(timing) == {"redraw", "floor", "ratio", "compute", "samples"}
    assert timing["redraw"] > 0 and timing["floor"] > 0
    assert timing["ratio"] == pytest.approx(timing["redraw"] / timing["floor"])
    assert e.values == e.defaults


def test_time_redraw_validates_moves(ex):
    with pytest.raises(ControlInputError, match="no control named 'k'"):
        time_redraw(ex, [{"k": 1.0}])
    with pytest.raises(ControlInputError, match="moves is empty"):
        time_redraw(ex, [])


# --------------------------------------------------------------------------- offline handout


def _payload(page: str) -> dict:
    """The offline control's payload, with the defaults' picture filled in from the image (as
    its script does)."""
    m = re.search(r'<script type="application/json" class="ctrlnb-offline-frames">(.*?)</script>',
                  page, re.S)
    assert m is not None
    data = json.loads(m.group(1))
    first = data["states"][",".join(str(c["default"]) for c in data["controls"])]
    assert data["frames"][first] == ""                    # stored once: in the image
    image = re.search(r'<img class="ctrlnb-offline-image" [^>]*src="data:image/png;base64,'
                      r'([^"]+)"', page)
    data["frames"][first] = image[1]
    return data


def test_handout_mode_reads_the_environment(monkeypatch):
    assert handout_mode() is False
    monkeypatch.setenv("CTRLNB_HANDOUT", "1")
    assert handout_mode() is True
    monkeypatch.setenv("CTRLNB_HANDOUT", "0")
    assert handout_mode() is False


def _state_key(ex, values, vals) -> str:
    """The payload's key of a combination of control values (each control's position)."""
    parts = []
    for c in ex.controls:
        v = vals[c.name]
        parts.append(values[c.name].index(v) if isinstance(c, Slider)
                     else int(v) if isinstance(c, Toggle) else c._index(v))
    return ",".join(map(str, parts))


def test_handout_display_is_self_contained_html(ex, monkeypatch):
    monkeypatch.setenv("CTRLNB_HANDOUT", "1")
    values_before = ex.values
    dpi_before = ex.figure.dpi
    png_before = ex.png
    bundle = ex._repr_mimebundle_()
    assert set(bundle) == {"text/html", "text/plain"}
    page = bundle["text/html"]
    data = _payload(page)
    frames_per_control = ex.handout_values()
    size = ex.handout_size()
    assert len(data["frames"]) == size["frames"] == len(set(data["frames"]))  # stored once
    assert f'data-ctrlnb-frames="{size["frames"]}"' in page
    assert page.startswith('<div id="ctrlnb-explorer-')
    assert 'class="ctrlnb-offline-explorer"' in page
    for frame in data["frames"]:
        assert _png_ok(base64.b64decode(frame))
    # one control element per control, the right kind, indexing the frames
    kinds = {Slider: "slider", Toggle: "toggle", Choice: "choice"}
    for control, spec in zip(ex.controls, data["controls"], strict=True):
        assert spec["name"] == control.name and spec["kind"] == kinds[type(control)]
        assert f'data-ctrlnb-control="{control.name}"' in page
        assert len(spec["frames"]) == len(frames_per_control[control.name])
        assert all(0 <= i < len(data["frames"]) for i in spec["frames"])
    assert all(0 <= i < len(data["frames"]) for i in data["states"].values())
    assert page.count('type="range"') == 2
    assert page.count('type="checkbox"') == 1 and page.count("<select") == 1
    assert "addEventListener" in page and "<script>" in page
    assert not re.search(r"https?:", page)
    assert "require" not in page
    assert 'class="ctrlnb-offline-image"' in page
    # the live explorer is left as it was, its image included
    assert ex.values == values_before and ex.figure.dpi == dpi_before and ex.png == png_before


def test_handout_sliders_keep_the_setting_of_the_toggles_and_choices(ex):
    """Both sliders act in every setting of ``damped`` and ``shape``: each of the four settings
    has every position of each slider, and each state's frame is the picture of its values."""
    page = ex.to_html()
    data = _payload(page)
    values = ex.handout_values()
    size = ex.handout_size()
    assert (size["settings"], size["of"], size["frames_per_slider"]) == (4, 4, 4)
    defaults = ex.defaults
    expected = set()
    for damped in (False, True):
        for shape in ("exp", "cos"):
            base = {**defaults, "damped": damped, "shape": shape}
            expected.add(_state_key(ex, values, base))
            for name in ("pole", "gain"):
                for v in values[name]:
                    expected.add(_state_key(ex, values, {**base, name: v}))
    assert set(data["states"]) == expected
    # the frame a state points at is the figure drawn for those values
    probe = {**defaults, "damped": True, "shape": "cos", "gain": values["gain"][-1]}
    frame = data["frames"][data["states"][_state_key(ex, values, probe)]]
    assert frame == ex._frame_b64(probe, ex.handout_dpi)
    assert "The switches and lists keep their setting." in page
    assert "Moving a slider puts the other sliders back to their defaults." in page


def test_handout_frames_differ_and_the_default_frame_is_shared(ex):
    data = _payload(ex.to_html(frames=3))
    assert len(set(data["frames"])) == len(data["frames"])
    defaults = {spec["frames"][spec["default"]] for spec in data["controls"]}
    assert len(defaults) == 1


def test_handout_values_include_ends_and_default():
    s = Slider("k", 0.0, 1.0, 0.3, step=0.3)
    e = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None, [s])
    values = e.handout_values(frames=4)["k"]
    assert values[0] == 0.0 and values[-1] == 1.0 and 0.3 in values
    assert all(0.0 <= v <= 1.0 for v in values)
    with pytest.raises(ControlInputError, match="at least 2"):
        e.handout_values(frames=1)


def _one_control_at_a_time(ex, frames: int) -> int:
    return 1 + sum(len(v) - 1 for v in ex.handout_values(frames).values())


def _fewer_settings(ex, frames: int, size: dict) -> dict:
    """Shrink the budget below ``size`` until the plan keeps one setting fewer."""
    smaller = ex.handout_size(frames=frames, max_bytes=size["bytes"] - 1)
    assert smaller["settings"] < size["settings"] or smaller["frames_per_slider"] < frames
    return smaller


def test_offline_frames_do_not_depend_on_the_frames_drawn_before():
    # axes that only widen ("grow") start each offline frame from their limits at the defaults:
    # a frame is the picture of moving straight from the defaults to its values
    t = np.linspace(0.0, 5.0, 51)

    def compute(gain):
        y = gain * np.exp(-t)
        return {"x": y[:, None], "u": -y}

    def make():
        return Explorer(compute, lambda fig: response_layout(fig, states=("x",), with_poles=False,
                                                             autoscale="grow"),
                        lambda a, d: update_response(a, t, d["x"], d["u"]),
                        [Slider("gain", 1.0, 5.0, 2.0)], figsize=(3, 2), dpi=40, handout_dpi=30)

    ex = make()
    values = ex.handout_values(4)["gain"]
    upwards = {v: ex._frame_b64({"gain": v}, None) for v in values}
    downwards = {v: ex._frame_b64({"gain": v}, None) for v in reversed(values)}
    assert upwards == downwards
    for v in values:                       # and each equals a fresh explorer's first such frame
        assert make()._frame_b64({"gain": v}, None) == upwards[v]


# The budgets below leave a margin far smaller than one setting's frames.
def test_handout_budget_trades_frames_per_slider_then_settings(ex):
    full = ex.handout_size(frames=6)
    assert (full["frames_per_slider"], full["settings"], full["of"]) == (6, 4, 4)
    # a budget that fits every setting at 5 frames per slider but not at 6: 5, every setting
    five = ex.handout_size(frames=5)
    assert five["bytes"] < full["bytes"]
    between = (five["bytes"] + full["bytes"]) // 2
    at_five = ex.handout_size(frames=6, max_bytes=between)
    assert (at_five["frames_per_slider"], at_five["settings"]) == (5, 4)
    assert at_five["frames"] < full["frames"]
    # below that: 6 frames per slider again, and the settings closest to the defaults ...
    plan = ex.handout_size(frames=6, max_bytes=int(five["bytes"] * 0.97))
    assert plan["frames_per_slider"] == 6 and plan["settings"] < 4
    while plan["settings"] > 1:                      # ... fewer of them as the budget shrinks
        plan = _fewer_settings(ex, 6, plan)
        assert plan["frames_per_slider"] == 6
    # only the defaults' setting: each control alone
    assert plan["frames"] <= _one_control_at_a_time(ex, 6)
    budget = plan["bytes"] + 500
    page = ex.to_html(frames=6, max_bytes=budget)
    assert len(page) <= budget and len(_payload(page)["frames"]) == plan["frames"]
    assert "One control at a time: moving one puts the others back" in page
    assert "keep their setting" not in page
    # too small even for that: fewer frames per slider, down to 3
    small = ex.handout_size(frames=6, max_bytes=int(plan["bytes"] * 0.9))
    assert small["frames_per_slider"] < 6 and small["settings"] == 1
    with pytest.warns(HandoutSizeWarning, match="even one control at a time, at 3 frames"):
        assert ex.handout_size(frames=6, max_bytes=1)["frames_per_slider"] == 3
    # each page stays within its budget, the HTML around the frames included, and the
    # estimate is close to the page
    for budget, size in [(2_500_000, full), (between, at_five)]:
        html_page = ex.to_html(frames=6, max_bytes=budget)
        assert len(html_page) <= budget
        assert 0.9 < len(html_page) / size["bytes"] <= 1.02


def test_handout_budget_keeps_the_settings_closest_to_the_defaults():
    e = make_explorer(handout_frames=3)
    plan = e.handout_size()
    assert plan["settings"] == plan["of"] == 4
    while plan["settings"] > 2:
        plan = _fewer_settings(e, 3, plan)
    assert (plan["frames_per_slider"], plan["settings"]) == (3, 2)
    page = e.to_html(max_bytes=plan["bytes"])
    data = _payload(page)
    values = e.handout_values(3)
    # the one setting kept besides the defaults is "damped" on: one change, the first control
    on = {**e.defaults, "damped": True, "pole": values["pole"][0]}
    assert _state_key(e, values, on) in data["states"]
    cos = {**e.defaults, "shape": "cos", "pole": values["pole"][0]}
    assert _state_key(e, values, cos) not in data["states"]
    assert "keep their setting in 2 of their 4 combinations" in page
    assert "elsewhere a move puts the other controls back to their defaults" in page


def test_handout_size_keeps_the_frames_per_slider_it_can():
    """A large ``handout_frames`` that does not fit is brought down to where every setting
    fits, not cut to where each control alone fits."""
    e = Explorer(lambda k, on: {"y": k * (2.0 if on else 1.0)},
                 lambda fig: {"ax": fig.add_subplot()},
                 lambda a, d: a["ax"].set_title(f"{d['y']:.2f}"),
                 [Slider("k", 0.0, 1.0, 0.5, step=0.05), Toggle("on", False)],
                 figsize=(2, 1.5), dpi=30, handout_dpi=30, handout_frames=12)
    budget = e.handout_size(frames=6)["bytes"]
    size = e.handout_size(max_bytes=budget)
    assert size["settings"] == size["of"] == 2 and size["frames_per_slider"] >= 6


def test_a_choice_needs_distinct_values():
    with pytest.raises(ControlInputError, match=r"'lecture' and 'same' both stand for 1\.0"):
        Choice("gain", {"lecture": 1.0, "same": 1.0, "double": 2.0})


def test_choice_label_of_a_non_option_lists_the_options_and_names_the_value_of_a_label():
    c = Choice("method", {"Ackermann": "acker", "place": "place"})
    assert c.label("acker") == "Ackermann"
    with pytest.raises(ControlInputError, match=r"label\(value\) takes one of the values "
                       r"\['acker', 'place'\]; got 'Ackermann', the label of 'acker': give "
                       r"the value, 'acker'"):
        c.label("Ackermann")
    with pytest.raises(ControlInputError, match=r"one of the values \['acker', 'place'\]; "
                       r"got 'lqr'\.$"):
        c.label("lqr")
    with pytest.raises(ControlInputError, match=r"got 'Ackermann', the label of 'acker'"):
        c.check("Ackermann")


def test_choice_refuses_arrays_as_values_clearly(ex):
    c = Choice("shape", ["exp", "cos"])
    for bad in (np.array([1, 2]), ["exp"]):
        with pytest.raises(ControlInputError, match=r"one of \['exp', 'cos'\], a single item"):
            c.check(bad)
        with pytest.raises(ControlInputError, match="a single item"):
            ex.set(shape=bad)
    with pytest.raises(ControlInputError, match="a single item"):
        Choice("c", [1, 2], value=np.array([1, 2]))
    assert ex.values == ex.defaults
    # a NumPy number against tuple options compares element-wise: still a plain answer
    with pytest.raises(ControlInputError, match=r"must be one of \[\(1, 1\), \(2, 2\)\]"):
        Choice("pair", [(1, 1), (2, 2)]).check(np.float64(1.0))


@pytest.mark.parametrize("options", [[np.nan, 1], [1, float("nan")], {"off": 0, "none": np.nan}])
def test_a_choice_refuses_nan_options_that_could_never_be_chosen(options):
    with pytest.raises(ControlInputError, match="never equals itself"):
        Choice("c", options)


@pytest.mark.parametrize("make", [lambda **k: Slider("k", 0.0, 1.0, 0.5, **k),
                                  lambda **k: Toggle("k", **k),
                                  lambda **k: Choice("k", ["a", "b"], **k)])
def test_a_description_must_be_text_when_the_control_is_made(make):
    with pytest.raises(ControlInputError, match="description must be text"):
        make(description=5)
    assert make(description="$k$").description == "$k$" and make().description == "k"


def test_a_slider_continuous_update_must_be_true_false_or_none():
    for bad in ("yes", 1, "auto"):
        with pytest.raises(ControlInputError, match="continuous_update must be True"):
            Slider("k", 0.0, 1.0, 0.5, continuous_update=bad)
    s = Slider("k", 0.0, 1.0, 0.5, continuous_update=np.False_)
    assert s.continuous_update is False and s._widget(True).continuous_update is False


def test_poles_near_the_largest_float_are_drawn_not_a_banner():
    def compute(k):
        return {"t": T, "x": np.zeros((T.size, 2)), "u": np.zeros(T.size),
                "poles": [k, -k + 1j * k]}

    def update(artists, data):
        update_response(artists, data["t"], data["x"], data["u"], poles=data["poles"])

    e = Explorer(compute, lambda fig: response_layout(fig), update,
                 [Slider("k", 1.0, 1e308, 1.0, step=1e303)], figsize=(4, 2.5), dpi=40)
    e.set(k=1e308)
    assert e.last_error is None and _png_ok(e.png)
    assert e.artists["ax_poles"].get_title() == "closed-loop poles (some off scale)"


def make_gated_explorer(**kwargs) -> Explorer:
    """A slider ``k`` that only acts when the toggle ``on`` is on (and a choice ``shape`` that
    does not gate it), plus a slider ``a`` that always acts."""

    def compute(a, k, on, shape):
        y = a * np.sin(T) + (k * T if on else 0.0)
        return {"t": T, "y": y * (1.0 if shape == "sin" else 0.5)}

    def setup(fig):
        ax = fig.add_subplot()
        (line,) = ax.plot([], [])
        ax.set_xlim(0, 4)
        ax.set_ylim(-3, 12)
        return {"line": line}

    def update(artists, data):
        artists["line"].set_data(data["t"], data["y"])

    controls = [Slider("a", 0.0, 2.0, 1.0, step=0.5), Slider("k", 0.0, 2.0, 1.0, step=0.5),
                Toggle("on", False), Choice("shape", ["sin", "half"])]
    kwargs.setdefault("figsize", (3, 2))
    kwargs.setdefault("dpi", 40)
    kwargs.setdefault("handout_dpi", 30)
    kwargs.setdefault("handout_frames", 3)
    return Explorer(compute, setup, update, controls, **kwargs)


def test_a_slider_gated_by_a_toggle_is_drawn_with_the_toggle_on():
    e = make_gated_explorer()
    e.set(a=0.5)
    data = _payload(e.to_html())
    specs = {spec["name"]: spec for spec in data["controls"]}
    k, a = specs["k"], specs["a"]
    # k's frames differ from each other: they were drawn with "on" switched on ...
    assert len({data["frames"][i] for i in k["frames"]}) == len(k["frames"]) == 3
    assert k["context"] == {"on": 1}            # ... and its spec says so (position of True)
    # the slider that acts with the defaults keeps them; so do the toggle and the choice
    assert a["context"] == {} and specs["on"]["context"] == {} == specs["shape"]["context"]
    assert len({data["frames"][i] for i in a["frames"]}) == 3
    # k at its default, in its setting, is the toggle's "on" frame (shared, not re-rendered)
    assert k["frames"][k["default"]] == specs["on"]["frames"][1]
    assert e.values["a"] == 0.5                 # the live explorer is left as it was
    assert e.handout_contexts() == {"a": {}, "k": {"on": True}}


def test_the_page_script_shows_the_setting_of_a_gated_slider():
    page = make_gated_explorer().to_html()
    assert "inContext" in page and "Offline handout" in page
    assert "shows the setting where it acts" in page        # the note tells the reader


def test_a_gated_slider_has_no_frames_where_it_changes_nothing():
    e = make_gated_explorer()
    data = _payload(e.to_html())
    values = e.handout_values()
    for shape in ("sin", "half"):
        for v in values["k"]:
            moved_off = {**e.defaults, "on": False, "shape": shape, "k": v}
            moved_on = {**e.defaults, "on": True, "shape": shape, "k": v}
            # with "on" off, k draws one picture: only its default position is stored (the
            # page then shows k with "on" switched on); with "on" on, every position is
            assert (_state_key(e, values, moved_off) in data["states"]) == (v == 1.0)
            assert _state_key(e, values, moved_on) in data["states"]


def test_a_slider_gated_by_a_choice_finds_the_option():
    def compute(k, mode, flag):
        return {"y": k if mode == "gain" else 0.0}

    def update(artists, data):
        artists["ax"].set_title(f"{data['y']:.1f}")

    e = Explorer(compute, lambda fig: {"ax": fig.add_subplot()}, update,
                 [Slider("k", 0.0, 1.0, 0.5), Choice("mode", ["off", "other", "gain"]),
                  Toggle("flag", False)], figsize=(2, 1.5), dpi=30, handout_dpi=30)
    # fewest changes first: the choice alone, not the choice and the toggle
    assert e.handout_contexts(frames=3) == {"k": {"mode": "gain"}}
    spec = _payload(e.to_html(frames=3))["controls"][0]
    assert spec["context"] == {"mode": 2}


def test_a_slider_that_acts_nowhere_keeps_the_defaults():
    e = Explorer(lambda k, on: {}, lambda fig: {"ax": fig.add_subplot()}, lambda a, d: None,
                 [Slider("k", 0.0, 1.0, 0.5), Toggle("on")], figsize=(2, 1.5), dpi=30,
                 handout_dpi=30)
    assert e.handout_contexts(frames=3) == {"k": {}}
    page = e.to_html(frames=3)
    data = _payload(page)
    assert data["controls"][0]["context"] == {}
    assert "shows the setting where it acts" not in page   # the note of a gated slider
    assert len({data["frames"][i] for i in data["controls"][0]["frames"]}) == 1


def test_handout_size_and_budget_count_the_frames_of_a_gated_slider():
    e = make_gated_explorer()
    size = e.handout_size(frames=4)
    assert size["contexts"]["k"] == {"on": True}
    page = e.to_html(frames=4)
    assert len(_payload(page)["frames"]) == size["frames"]
    assert 0.5 < size["bytes"] / len(page) < 2.0
    budget = size["frame_bytes"] * _one_control_at_a_time(e, 3)
    # the frames alone take the budget: the HTML around them puts the control over it
    with pytest.warns(HandoutSizeWarning, match="one control at a time, at 3 frames per slider,"):
        data = _payload(e.to_html(frames=4, max_bytes=budget))
    with pytest.warns(HandoutSizeWarning):
        small = e.handout_size(frames=4, max_bytes=budget)
    assert len(data["frames"]) == small["frames"] < size["frames"]
    assert small["frames_per_slider"] == 3
    assert data["controls"][1]["context"] == {"on": 1}


def test_the_module_usage_example_runs_and_sweeps_clean_also_at_equal_poles():
    # the ``::`` blocks of the module docstring are not doctests: run them here, as pasted
    doc = widgets.__doc__
    blocks = re.findall(r"::\n\n((?:    .*\n|\n)+)", doc)
    assert len(blocks) == 2, "the usage example and its test block"
    code = "\n".join(line[4:] for block in blocks for line in block.splitlines())
    namespace: dict = {}
    exec(compile(code, "ctrlnb.widgets usage", "exec"), namespace)   # noqa: S102
    ex = namespace["ex"]
    ex.set(p1=-3.0, p2=-3.0)                           # a repeated pole: acker places it
    assert ex.last_error is None and ex.banner == ""
    plt.close(ex.figure)


# ------------------------------------- layout_problems (public since the instructor review)
def test_layout_problems_names_each_kind_of_problem():
    from matplotlib.figure import Figure

    from ctrlnb.widgets import layout_problems

    fig = Figure(figsize=(4, 4))
    top, bottom = fig.subplots(2, 1)
    top.set_xlabel("a label that runs down into the panel below")
    top.set_ylim(-1e9, 1e9)                                  # wide tick labels ...
    top.yaxis.set_major_formatter(lambda v, _: f"{v:.0f}")
    top.set_ylabel("y")                                      # ... run over the y label
    bottom.set_title("centre", loc="center")
    problems = layout_problems(fig)
    assert any(p.startswith("axes 0 y tick label '-1000000000' leaves the figure by")
               for p in problems)
    assert "axes 0 x label 'a label that runs down into th' crosses the frame of axes 1" in problems
    assert any(p.startswith("axes 0 y label 'y'") for p in problems)
    assert not any(p.startswith("axes 1") for p in problems), problems


def test_layout_problems_of_an_explorer_and_a_wrong_argument():
    from ctrlnb.explorers import get
    from ctrlnb.widgets import layout_problems

    ex = get("02-regulator")()
    assert layout_problems(ex) == layout_problems(ex.figure) == []
    with pytest.raises(ControlInputError, match="needs a matplotlib Figure or an Explorer"):
        layout_problems([ex.figure])


def test_layout_problems_sees_a_readout_under_the_power_of_ten():
    # the 05 explorer's readout ran under the control panel's x10^6 in the offline frames
    from matplotlib.figure import Figure

    from ctrlnb.widgets import layout_problems

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 3e6])
    ax.yaxis.set_offset_position("right")
    # wider than the axes by far: text widths differ by a few pixels between matplotlib versions
    ax.set_title("a readout as wide as the axes, and more than it by far", loc="left", y=1.0,
                 pad=2, fontsize="small")
    assert layout_problems(fig) == [
        "axes 0 left title 'a readout as wide as the axes,' runs into the axis' x10^k label"]
    ax.set_title("a short readout", loc="left", y=1.0, pad=2, fontsize="small")
    assert layout_problems(fig) == []


# ------------------------------------ marks: the values a "Try this" prompt names, drawn offline
def test_marks_are_drawn_offline_and_checked():
    from ctrlnb.widgets import Explorer, Slider

    s = Slider("k_u", 0.2, 50.0, 5.0, step=0.1, marks=[0.5, 0.4, 0.5])
    assert s.marks == (0.4, 0.5)
    ex = Explorer(lambda k_u: {}, lambda fig: {}, lambda a, d: None, [s])
    values = ex.handout_values(frames=3)["k_u"]
    assert values == [0.2, 0.4, 0.5, 5.0, 25.1, 50.0]
    for marks, match in [(5, "marks lists values"), ("0.5", "marks lists values"),
                         ((60,), "the mark 60 lies outside"), ((None,), "a mark must be"),
                         (("a",), "a mark must be")]:
        with pytest.raises(ControlInputError, match=match):
            Slider("k", 0.0, 10.0, 1.0, marks=marks)
    with pytest.raises(ControlInputError, match="not on the slider's steps of 1 from 1"):
        Slider("n", 1, 10, 2, marks=[2.5])


def test_marks_from_a_generator_are_kept_and_off_step_marks_refused():
    import numpy as np

    from ctrlnb.widgets import Slider

    assert Slider("k", 0.0, 10.0, 1.0, marks=(x for x in [2.0, 1.0])).marks == (1.0, 2.0)
    with pytest.raises(ControlInputError, match="marks lists values"):
        Slider("k", 0.0, 10.0, 1.0, marks=np.array(0.5))
    with pytest.raises(ControlInputError, match="not on the slider's steps of 0.1 from 0, so the "
                                                "live slider cannot reach it; use 0.4"):
        Slider("k", 0.0, 1.0, 0.3, step=0.1, marks=(0.45,))


def test_layout_problems_sees_only_the_ticks_in_view_and_2d_axes():
    # matplotlib keeps labels for ticks outside the view (-0.2 on a plot from 0 to 1), and a
    # 3-D axes places its labels its own way: neither is a problem (the newcomer's review)
    import matplotlib.pyplot as plt

    from ctrlnb.widgets import layout_problems

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    assert layout_problems(fig) == []
    fig3 = plt.figure()
    fig3.add_subplot(projection="3d")
    assert layout_problems(fig3) == []
    plt.close("all")


def test_offline_control_speaks_to_screen_readers():
    """Accessibility review of the handouts: a slider's value is read from aria-valuetext (it
    had announced the frame number), its name has no TeX, the <output> beside it is for the
    eye only, and each frame's banner text is in the payload for the image's text and a
    status region (a warning had been pixels only)."""
    ex = make_explorer(controls=[Slider("pole", -3.0, 1.0, -1.0, step=0.5,
                                        description="pole $p_1$"), Slider("gain", 1, 5, 2),
                                 Toggle("damped", False), Choice("shape", ["exp", "cos"])])
    page = ex.to_html(frames=3)
    data = _payload(page)
    assert 'aria-label="pole p1"' in page and "$p_1$</span>" in page    # shown typeset
    assert re.search(r'type="range"[^>]*aria-valuetext="-1\.0"', page)
    assert '<output aria-hidden="true">-1.0</output>' in page
    assert [spec["spoken"] for spec in data["controls"]] == ["pole p1", "gain", "damped", "shape"]
    # the banner of each frame: "" where there is none, the warning where the pole is unstable
    assert len(data["banners"]) == len(data["frames"])
    pole = data["controls"][0]
    banners = [data["banners"][i] for i in pole["frames"]]
    assert banners[0] == "" and banners[-1] == "Warning: unstable: closed-loop pole at +1"
    alt = re.search(r'<img class="ctrlnb-offline-image" alt="([^"]*)"', page)[1]
    assert alt == "Explorer figure at pole p1 = -1.0, gain = 2, damped = off, shape = exp."
    assert 'role="status"' in page
    # each picture is stored once: the defaults' is the image's source, not in the payload too
    assert all(page.count(frame) == 1 for frame in data["frames"])


def test_offline_texts_say_a_relation_label_and_its_value_without_an_equals_sign():
    # "limit |u| <=" is followed by its value ("limit |u| <= 10.0", not "<= = 10.0") in the
    # image's text, the payload the page's script writes it from, and the note; a label that
    # only ends in ">" ("pole <p>") is a name, followed by " = "
    ex = make_explorer(controls=[Slider("pole", -3.0, 1.0, -1.0, step=0.5,
                                        description="pole <p>"),
                                 Slider("gain", 1, 5, 2, description=r"gain $\leq$"),
                                 Toggle("damped", False), Choice("shape", ["exp", "cos"])],
                       handout_combinations=[{"pole": -2.0, "gain": 3}])
    raw = ex.to_html(frames=3)
    assert [c["joiner"] for c in _payload(raw)["controls"]] == [" = ", " ", " = ", " = "]
    page = html.unescape(raw)
    alt = re.search(r'<img class="ctrlnb-offline-image" alt="([^"]*)"', page)[1]
    assert alt == "Explorer figure at pole <p> = -1.0, gain \u2264 2, damped = off, shape = exp."
    assert "<li>pole <p> = -2.0 with gain \u2264 3 (either alone or both" in page


@pytest.mark.parametrize("label, spoken", [
    ("pole $p_1$", "pole p1"), (r"$\omega$ (rad/s)", "omega (rad/s)"),
    (r"$K_D$ / $K_v$", "K D / K v"), ("set point $x_{des}$", "set point x des"),
    (r"limit |u| $\leq$ 10", "limit |u| ≤ 10"), ("no maths", "no maths"),
    (r"$\dot q_{12}$", "dot q12"), (r"$\dot{q}_1$", "dot q1"), (r"$\frac{k}{m}$", "k over m"),
    (r"$x_{\mathrm{des}}$", "x des"), (r"$\left(x\right)$", "(x)"),
    (r"costs \$5 or \$6", "costs $5 or $6"),
])
def test_spoken_label(label, spoken):
    from ctrlnb.widgets import spoken_label

    assert spoken_label(label) == spoken


def test_lines_under_legends_sees_a_line_as_drawn():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 0], label="low")
    ax.plot([0, 1], [1, 1], label="high")
    ax.set_ylabel("x")
    ax.legend(loc="upper right")
    assert lines_under_legends(fig) == ["x: high"]
    ax.legend(loc="center right")
    assert lines_under_legends(fig) == []
    # a step plot is drawn flat to x = 2, then up: its flat run passes under a lower-right
    # legend although the straight line between its two points would not
    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([0, 2], [0, 1], drawstyle="steps-post", label="held")
    ax.legend(loc="lower right")
    assert lines_under_legends(fig) == [": held"]
    # markers only: the gap between two far markers is not a line
    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 0.0], "o", label="two dots")
    ax.set_xlim(-1, 2)
    ax.legend(loc="lower center")
    assert lines_under_legends(fig) == []
    with pytest.raises(ControlInputError, match="needs a matplotlib Figure or an Explorer"):
        lines_under_legends("figure")


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_step_as_wide_as_the_range_is_allowed():
    # the docstring: step "at most max - min"; a two-position slider is a valid control
    s = Slider("k", 0.0, 1.0, 0.0, step=1.0)
    assert s.step == 1.0 and s.readout_format == ".0f"
    e = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None, [s])
    assert e.handout_values(frames=5)["k"] == [0.0, 1.0]


def test_offline_values_stay_inside_a_range_that_is_not_a_whole_number_of_steps():
    # steps of 0.6 on [0, 1]: 0.9 rounds to the step 1.2, which is past the end; the
    # range's own end, 1.0, is a value of the slider (and a valid mark)
    s = Slider("k", 0.0, 1.0, 0.0, step=0.6, marks=(1.0,))
    e = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None, [s])
    values = e.handout_values(frames=11)["k"]
    assert values[0] == 0.0 and values[-1] == 1.0
    assert all(0.0 <= v <= 1.0 for v in values), values


@pytest.mark.parametrize("figsize", [(8, 5), (9, 5), (9.5, 5.5)])
def test_a_shortened_banner_stays_inside_the_figure(figsize):
    # the banner is cut to the characters that fit one line of the figure's width (the
    # explorers' figure sizes, and two of their longest verdicts)
    for message in ("unstable: a closed-loop pole at Re = +0.5 > 0, the response grows; the grey "
                    "loop is unstable too; diverged, the run stops at t = 11.9 s",
                    "x_des = 6 needs u = 3 x_des = 18 at steady state, more than the limit 2: x1 "
                    "stalls at 0.667; and more words after that to make it long enough"):
        e = Explorer(lambda k, m=message: {"warning": m}, lambda fig: {}, lambda a, d: None,
                     [Slider("k", 0.0, 1.0, 0.5)], figsize=figsize, dpi=40)
        assert e.banner.endswith("...")
        box = e._banner.get_window_extent(e.figure.canvas.get_renderer())
        assert e.figure.bbox.x0 <= box.x0 and box.x1 <= e.figure.bbox.x1, (len(e.banner), box)


def test_an_error_banner_is_red_and_a_warning_banner_amber(ex):
    # the colours say which is which: white on red cannot compute, black on amber a warning
    to_hex = matplotlib.colors.to_hex
    ex.set(pole=0.0)
    assert ex.last_error is not None
    assert to_hex(ex._banner.get_bbox_patch().get_facecolor()) == "#c62828"
    assert to_hex(ex._banner.get_color()) == "#ffffff"
    ex.set(pole=1.0)
    assert ex.last_error is None and ex.banner.startswith("Warning: unstable")
    assert to_hex(ex._banner.get_bbox_patch().get_facecolor()) == "#f9a825"
    assert to_hex(ex._banner.get_color()) == "#000000"


def test_the_compute_s_own_warning_outranks_a_python_warning():
    # the verdict the compute words (the banner leads with it) comes before a library's
    # warning caught on the way; the Python warning is the banner only when there is no verdict
    def compute(k):
        warnings.warn("M_A is badly conditioned", UserWarning, stacklevel=1)
        return {"warning": "unstable: a closed-loop pole at Re = +1 > 0"} if k > 0.5 else {}

    e = Explorer(compute, lambda fig: {}, lambda a, d: None, [Slider("k", 0.0, 1.0, 1.0)])
    assert e.banner == "Warning: unstable: a closed-loop pole at Re = +1 > 0"
    e.set(k=0.0)
    assert e.banner == "Warning: M_A is badly conditioned"


def test_a_slider_that_acts_nowhere_is_drawn_in_every_setting_and_not_called_gated():
    # its frames are kept in each setting of the toggle, and the note does not send the
    # reader to "the setting where it acts"
    e = Explorer(lambda k, on: {}, lambda fig: {"ax": fig.add_subplot()}, lambda a, d: None,
                 [Slider("k", 0.0, 1.0, 0.5), Toggle("on")], figsize=(2, 1.5), dpi=30,
                 handout_dpi=30)
    page = e.to_html(frames=3)
    assert "Offline handout" in page and "shows the setting where it acts" not in page
    data, values = _payload(page), e.handout_values(3)
    for on in (False, True):
        for v in values["k"]:
            assert _state_key(e, values, {"k": v, "on": on}) in data["states"]


# -- sliders drawn together offline (handout_pairs) -------------------------------------------


def test_paired_sliders_are_drawn_in_every_combination_in_every_setting():
    e = make_explorer(handout_pairs=[("pole", "gain")])
    plain = make_explorer().handout_size()
    size = e.handout_size()
    # the pair adds its grid to the plan the sliders had alone, in each of the four settings
    assert (size["frames_per_slider"], size["settings"], size["of"]) == \
        (plain["frames_per_slider"], plain["settings"], plain["of"]) == (4, 4, 4)
    assert size["pairs"] == {("pole", "gain"): (4, 4)}
    page = e.to_html()
    data = _payload(page)
    values = e.handout_values()
    for damped in (False, True):
        for shape in ("exp", "cos"):
            for pole in values["pole"]:
                for gain in values["gain"]:
                    vals = {**e.defaults, "damped": damped, "shape": shape, "pole": pole,
                            "gain": gain}
                    assert _state_key(e, values, vals) in data["states"], vals
    # a combination's frame is the picture of its values, and the payload names the pair
    probe = {**e.defaults, "shape": "cos", "pole": values["pole"][0], "gain": values["gain"][-1]}
    assert data["frames"][data["states"][_state_key(e, values, probe)]] == \
        e._frame_b64(probe, e.handout_dpi)
    assert data["pairs"] == [[0, 1]]
    assert len(data["states"]) == 4 * len(values["pole"]) * len(values["gain"])
    assert ("Moving a slider puts the other sliders back to their defaults, except that pole "
            "and gain move together: every combination of their positions is drawn.") in page
    # without pairs, nothing of this
    assert "move together" not in make_explorer().to_html()
    assert _payload(make_explorer().to_html())["pairs"] == []


def test_paired_sliders_fit_the_budget_after_the_plan_of_the_single_sliders():
    e = make_explorer(handout_pairs=[("pole", "gain")])
    plain = make_explorer().handout_size()
    full = e.handout_size()
    # a budget that holds the single sliders' plan and some of the grids: the defaults' first
    budget = (plain["bytes"] + full["bytes"]) // 2
    part = e.handout_size(max_bytes=budget)
    drawn, acting = part["pairs"][("pole", "gain")]
    assert 0 < drawn < acting == 4
    assert part["bytes"] <= budget and part["settings"] == 4 and part["frames_per_slider"] == 4
    page = e.to_html(max_bytes=budget)
    assert len(page) <= budget
    data, values = _payload(page), e.handout_values()
    corner = {**e.defaults, "pole": values["pole"][0], "gain": values["gain"][-1]}
    assert _state_key(e, values, corner) in data["states"]          # with the defaults
    # the note names the settings drawn, and says the others are not
    assert ("pole and gain move together only when the switches and lists are at their "
            "defaults") in page
    assert "(the page has no room for the rest)" in page
    # a budget with no room for any grid: the single sliders' plan, and the note says so
    none = e.to_html(max_bytes=plain["bytes"] + 500)
    assert _payload(none)["pairs"] == []
    assert ("There is no room on this page for every combination of pole and gain, so they "
            "move one at a time.") in none
    assert "move together" not in none
    # the whole plan's own size is enough for all of it (no estimate turns a grid away)
    assert e.handout_size(max_bytes=full["bytes"])["pairs"] == {("pole", "gain"): (4, 4)}
    assert len(e.to_html(max_bytes=full["bytes"])) <= full["bytes"]


@pytest.mark.slow
def test_the_size_estimate_counts_the_states_of_long_sliders():
    # the review: a state's entry was counted as two characters per control, so six sliders of
    # 40 positions ("12,34,20,20,20,20":56,) made a page 1 % longer than the budget it was
    # planned for; the pictures (the sum of the first two) are few, the states many
    names = [f"s{i}" for i in range(6)]

    def setup(fig):
        return {"text": fig.text(0.5, 0.5, "", ha="center")}

    e = Explorer(lambda **v: {"sum": v["s0"] + v["s1"]}, setup,
                 lambda a, d: a["text"].set_text(f"{d['sum']:g}"),
                 [Slider(n, 0, 39, 20, step=1) for n in names], figsize=(1, 0.5), dpi=20,
                 handout_dpi=20, handout_frames=40, handout_pairs=[("s0", "s1")])
    size = e.handout_size(max_bytes=10**8)
    assert size["pairs"] == {("s0", "s1"): (1, 1)} and size["frames"] < 100
    page = e.to_html(max_bytes=size["bytes"])
    assert len(_payload(page)["states"]) > 1600
    assert 0.97 * size["bytes"] <= len(page) <= size["bytes"]


def _line_explorer(compute, pole_label: str = "pole") -> Explorer:
    """Sliders ``pole`` and ``gain`` drawn together offline, and a toggle ``damped``;
    ``compute(pole, gain, damped)`` returns the curve ``y``."""
    t = np.linspace(0, 2, 21)

    def setup(fig):
        ax = fig.add_subplot()
        (line,) = ax.plot(t, t)
        ax.set_ylim(0, 6)
        return {"line": line}

    return Explorer(lambda **v: {"y": compute(t, **v)}, setup,
                    lambda a, d: a["line"].set_ydata(d["y"]),
                    [Slider("pole", -3.0, 0.0, -1.0, step=0.5, description=pole_label),
                     Slider("gain", 1.0, 5.0, 2.0), Toggle("damped", False)],
                    figsize=(3, 2), dpi=40, handout_dpi=30, handout_frames=3,
                    handout_pairs=[("pole", "gain")])


def test_a_pair_is_drawn_only_where_both_sliders_act():
    # "gain" changes nothing while "damped" is on: its grid with "pole" is left out there
    e = _line_explorer(lambda t, pole, gain, damped: np.exp(pole * t) * (1.0 if damped else gain))
    assert e.handout_size()["pairs"] == {("pole", "gain"): (1, 1)}
    data, values = _payload(e.to_html()), e.handout_values()
    on = {**e.defaults, "damped": True, "pole": values["pole"][0], "gain": values["gain"][0]}
    off = {**on, "damped": False}
    assert _state_key(e, values, off) in data["states"]
    assert _state_key(e, values, on) not in data["states"]


@pytest.mark.parametrize(("pairs", "message"), [
    ([("pole", "damped")], "'damped' is a Toggle, not a Slider"),
    ([("pole", "gian")], r"'gian' is not a control of this explorer; its sliders are "
                         r"\['pole', 'gain'\] \(did you mean 'gain'\?\)"),
    ([("pole", "pole")], "pairs a slider with itself"),
    ([("pole", "gain"), ("pole", "gain")], "is given twice"),
    ([("pole", "gain"), ("gain", "pole")], "the order within a pair does not matter"),
    ([("pole",)], "each pair is two slider names"),
    ("pole gain", r"must be a list of \(slider, slider\) name pairs"),
    (("pole", "gian"), r"got one pair, \('pole', 'gian'\): put it in a list"),   # typo too
    (("pole", "gain"), r"got one pair, \('pole', 'gain'\): put it in a list "
                       r"\(handout_pairs=\[\('pole', 'gain'\)\]\)"),
    ([("pole", ["gain"])], r"\['gain'\] is not a control of this explorer"),
])
def test_bad_handout_pairs_are_refused_with_what_to_write(pairs, message):
    with pytest.raises(ControlInputError, match=message) as err:
        make_explorer(handout_pairs=pairs)
    assert "handout_pairs" in str(err.value)


def test_a_pair_that_never_acts_together_says_so():
    # "pole" acts only with "damped" on, "gain" only with it off: no setting has both
    e = _line_explorer(lambda t, pole, gain, damped: np.exp(pole * t) if damped
                       else gain * np.exp(-t), pole_label="pole $p$")
    assert e.handout_size()["pairs"] == {("pole", "gain"): (0, 0)}
    page = e.to_html()
    assert ("Pole p and gain do not both change the picture in any setting drawn here, so "
            "they move one at a time.") in page
    assert _payload(page)["pairs"] == [] and "move together" not in page


# -- the settings a prompt names, drawn offline (handout_combinations) ------------------------


def _subsets_drawn(e, data, values, fixed):
    """Every state with each control of ``fixed`` at its value or its default is drawn, and
    its frame is the picture of those values."""
    names = list(fixed)
    for count in range(len(names) + 1):
        for chosen in itertools.combinations(names, count):
            vals = {**e.defaults, **{n: fixed[n] for n in chosen}}
            key = _state_key(e, values, vals)
            assert key in data["states"], vals
            assert data["frames"][data["states"][key]] == e._frame_b64(vals, e.handout_dpi)


def test_a_combination_is_drawn_whichever_control_is_set_first():
    e = make_explorer(handout_combinations=[{"pole": -2.5, "gain": 4, "damped": True}])
    values = e.handout_values()
    # the combination's slider values become positions, as marks do
    assert -2.5 in values["pole"] and -2.5 not in make_explorer().handout_values()["pole"]
    assert 4 in values["gain"]
    page = e.to_html()
    data = _payload(page)
    _subsets_drawn(e, data, values, {"pole": -2.5, "gain": 4, "damped": True})
    both = {**e.defaults, "pole": -2.5, "gain": 4, "damped": True}
    assert data["frames"][data["states"][_state_key(e, values, both)]] == \
        e._frame_b64(both, e.handout_dpi)
    assert ("Also drawn, for the notebook's prompts:<ul style=\"margin:2px 0 0;padding-left:1.4em"
            "\"><li>pole = -2.5 with gain = 4 and damped = on (each alone or together, in any "
            "order)</li></ul>") in html.unescape(page)
    assert "Also drawn" not in make_explorer().to_html()


def test_a_combination_is_drawn_before_the_plan_that_fits_the_budget_around_it():
    e = make_explorer(handout_combinations=[{"pole": -2.5, "gain": 4, "damped": True}])
    full = e.handout_size()
    assert (full["settings"], full["frames_per_slider"]) == (4, 4)
    # a budget too small for every setting: the plan keeps fewer, the combination stays
    budget = full["bytes"] * 2 // 3
    part = e.handout_size(max_bytes=budget)
    assert part["settings"] < 4 and part["bytes"] <= budget
    page = e.to_html(max_bytes=budget)
    assert len(page) <= budget
    _subsets_drawn(e, _payload(page), e.handout_values(), {"pole": -2.5, "gain": 4,
                                                            "damped": True})
    # the explorer's own budget is what to_html and handout_size use by default
    small = make_explorer(handout_combinations=[{"pole": -2.5, "gain": 4, "damped": True}],
                          handout_bytes=budget)
    assert small.handout_size() == part
    assert make_explorer().handout_bytes == widgets.HANDOUT_BYTES


def test_one_control_of_a_combination_can_move_while_the_others_hold():
    e = make_explorer(handout_combinations=[{"shape": "cos", "gain": 4, "pole": ...},
                                            {"gain": 5, "pole": [-2.5, -2.0]}])
    values = e.handout_values()
    page = e.to_html()
    data = _payload(page)
    for pole in values["pole"]:                                 # ...: every position
        vals = {**e.defaults, "shape": "cos", "gain": 4, "pole": pole}
        key = _state_key(e, values, vals)
        assert key in data["states"], vals
        assert data["frames"][data["states"][key]] == e._frame_b64(vals, e.handout_dpi)
    _subsets_drawn(e, data, values, {"shape": "cos", "gain": 4})
    for pole in (-2.5, -2.0):                                   # a list: those values
        assert _state_key(e, values, {**e.defaults, "gain": 5, "pole": pole}) in data["states"]
    assert ("<li>pole at each of its positions once shape = cos and gain = 4 are set</li><li>pole "
            "at -2.5 and -2.0 once gain = 5 is set</li></ul>") in html.unescape(page)


def test_a_switch_or_a_list_can_be_the_control_that_moves():
    e = make_explorer(handout_combinations=[{"pole": -2.5, "shape": ...},
                                            {"gain": 4, "damped": ...},
                                            {"gain": 5, "shape": ("cos",)}])
    assert e.handout_combinations[2] == {"gain": 5, "shape": ["cos"]}
    states = e._combination_states(e.handout_values())
    assert {(v["pole"], v["gain"], v["damped"], v["shape"]) for v in states.values()} == {
        (-1.0, 2, False, "exp"), (-2.5, 2, False, "exp"), (-2.5, 2, False, "cos"),
        (-1.0, 4, False, "exp"), (-1.0, 4, True, "exp"), (-1.0, 5, False, "exp"),
        (-1.0, 5, False, "cos")}
    note = e._combination_text(e.handout_combinations[0])
    assert note == "shape at each of its settings once pole = -2.5 is set"


def test_a_choice_of_tuples_takes_a_tuple_as_one_option_and_the_option_as_stored():
    controls = [Slider("pole", -3.0, 1.0, -1.0, step=0.5), Slider("gain", 1, 5, 2),
                Toggle("damped", False), Choice("shape", [("a", "b"), ("c", "d")])]
    e = make_explorer(controls=controls, handout_combinations=[{"shape": ("c", "d"), "gain": 3},
                                                               {"shape": ("c", "d"),
                                                                "gain": [3, 4]}])
    assert e.handout_combinations == ({"shape": ("c", "d"), "gain": 3},
                                      {"shape": ("c", "d"), "gain": [3, 4]})
    ints = [Slider("pole", -3.0, 1.0, -1.0, step=0.5), Slider("gain", 1, 5, 2),
            Toggle("damped", False), Choice("shape", [1, 2])]
    e = make_explorer(controls=ints, handout_combinations=[{"shape": 2.0, "gain": 3}])
    assert repr(e.handout_combinations[0]["shape"]) == "2"        # the option, as keyed


def test_a_combination_at_the_defaults_and_an_explorer_started_there_are_fine():
    # a course explorer started at a prompt's values (explorer(p1=-8, p2=-8)) still builds
    e = make_explorer(handout_combinations=[{"pole": -1.0, "gain": 2}])
    assert e.handout_combinations == ({"pole": -1.0, "gain": 2},)
    assert e.handout_size()["frames"] == make_explorer().handout_size()["frames"]


@pytest.mark.parametrize(("combos", "message"), [
    ({"pole": -2.5, "gain": 4}, r"got one, \{'pole': -2.5, 'gain': 4\}: put it in a list "
                                r"\(handout_combinations=\[\{'pole': -2.5, 'gain': 4\}\]\)"),
    ("pole gain", r"must be a list of dicts \{control name: value\}; got 'pole gain' "
                  r"\(e.g. handout_combinations=\[\{'pole': -1.0, 'gain': 2\}\]\)"),
    ([{"pole": -2.5}], r"for a slider's values, give it marks=\(-2.5,\)"),
    ([{"pole": [-2.5, -2.0]}], r"for a slider's values, give it marks=\(-2.5, -2.0\)"),
    ([{"damped": True}], "one control alone needs no combination: a switch's or list's settings"),
    ([{"pole": ...}], "one control alone needs no combination"),
    ([("pole", -2.5)], "each combination is a dict of two or more controls"),
    ([{"pole": -2.5, "gian": 4}], r"'gian' is not a control of this explorer; its controls are "
                                  r"\['pole', 'gain', 'damped', 'shape'\] \(did you mean "
                                  r"'gain'\?\)"),
    ([{"pole": -2.4, "gain": 4}], r"'pole' = -2.4: the value -2.4 is not on the slider's steps "
                                  r"of 0.5 from -3, so the live slider cannot reach it; use -2.5"),
    ([{"pole": -4.0, "gain": 4}], r"the value -4.0 lies outside \[min, max\] = \[-3.0, 1.0\]"),
    ([{"shape": "sin", "gain": 4}], r"'shape' = 'sin': Choice 'shape': value must be one of "
                                    r"\['exp', 'cos'\]"),
    ([{"pole": ..., "gain": [3, 4]}], r"gives several values to \['pole', 'gain'\]; only one "
                                      r"control of a combination may take several"),
    ([{"pole": [], "gain": 4}], "an empty list: give it at least one value, or ... for every"),
    ([{"pole": -2.5, "gain": 4}, {"gain": 4, "pole": -2.5}], "is given twice"),
    ([{"pole": "-2.5", "gain": 4}], r"'pole' = '-2.5': a value must be a real number"),
])
def test_bad_handout_combinations_are_refused_with_what_to_write(combos, message):
    with pytest.raises(ControlInputError, match=message) as err:
        make_explorer(handout_combinations=combos)
    assert "handout_combinations" in str(err.value)


def test_a_control_over_its_budget_is_built_with_a_warning_that_says_by_how_much():
    combo = [{"pole": -2.5, "gain": 4, "damped": True}]
    e = make_explorer(handout_combinations=combo)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # within the budget: no warning
        size = e.handout_size()
        e.to_html()
    prompts = e._combination_states(e.handout_values())
    assert len(prompts) == 8                            # 2^3 subsets, drawn whatever the budget
    # a budget smaller than the prompts' settings alone: built anyway, and the reader is told
    budget = size["frame_bytes"] * 3
    with pytest.warns(HandoutSizeWarning) as seen:
        page = e.to_html(max_bytes=budget)
    message = str(seen[0].message)
    assert seen[0].filename == __file__                 # pointed at the caller's line
    assert len(page) > budget
    per = int(re.search(r'data-ctrlnb-per-slider="(\d+)"', page).group(1))
    assert per == 3                                     # the fewest frames per slider
    _subsets_drawn(e, _payload(page), e.handout_values(per), combo[0])
    stated = re.search(r"comes to about (\d+) kB, over its budget of (\d+) kB \(max_bytes\): the "
                       r"setting of handout_combinations, which is always drawn, takes (\d+) "
                       r"kB alone\. It is built anyway\. Try a larger max_bytes= \(a "
                       r"handout page must stay under 5 MB\), fewer settings in "
                       r"handout_combinations, or a lower handout_dpi=\.", message)
    assert stated, message
    total, told, alone = (int(g) for g in stated.groups())
    assert told == round(budget / 1e3)
    assert 0.9 < len(page) / 1e3 / total <= 1.02        # the estimate, as for a page in budget
    assert budget / 1e3 < alone <= total
    # handout_size warns the same, and reports the size it warns about
    with pytest.warns(HandoutSizeWarning, match="the setting of handout_combinations, which"):
        assert e.handout_size(max_bytes=budget)["bytes"] > budget
    # a budget the prompts' settings fit, but not with one control at a time beside them
    with pytest.warns(HandoutSizeWarning, match=r"even one control at a time, at 3 frames per "
                      rf"slider, with the settings of handout_combinations, takes {total} kB\. "
                      r"It is built anyway\. Try a larger max_bytes= .*, a smaller figsize=, "
                      r"or"):
        e.handout_size(max_bytes=(alone + total) / 2 * 1e3)
    # the explorer's own budget: the advice names handout_bytes, where it was set
    own = make_explorer(handout_combinations=combo, handout_bytes=budget)
    with pytest.warns(HandoutSizeWarning, match=r"over its budget of \d+ kB \(handout_bytes\): "
                      r".* Try a larger handout_bytes= \("):
        own.handout_size()


def test_a_bad_handout_budget_is_refused():
    with pytest.raises(ControlInputError, match="handout_bytes"):
        make_explorer(handout_bytes=0)


# From a third mutation review (what the offline page and the controls promise): each test
# below catches a slip the tests above let through

def test_a_banner_that_reads_like_html_cannot_end_the_payload_early():
    # a verdict quoting markup ("</script>") stays text inside the page's JSON payload
    verdict = "x </script><b>bold</b> & more"
    e = Explorer(lambda k: {"warning": verdict if k > 0.5 else None},
                 lambda fig: {"ax": fig.add_subplot()}, lambda a, d: None,
                 [Slider("k", 0.0, 1.0, 0.0)], figsize=(2, 1.5), dpi=30, handout_dpi=30)
    page = e.to_html(frames=2)
    data = _payload(page)
    assert f"Warning: {verdict}" in data["banners"]
    assert "</script><b>bold" not in page         # not written raw, where it would end the script


def test_each_offline_slider_reaches_exactly_its_positions_and_a_toggle_starts_as_set():
    controls = [Slider("pole", -3.0, 1.0, -1.0, step=0.5), Slider("gain", 1, 5, 2),
                Toggle("damped", True), Choice("shape", ["exp", "cos"], "cos")]
    e = make_explorer(controls=controls)
    page = e.to_html(frames=3)
    values = e.handout_values(3)
    for name in ("pole", "gain"):
        tag = re.search(rf'<input type="range" [^>]*data-ctrlnb-control="{name}"[^>]*>', page)[0]
        assert f'max="{len(values[name]) - 1}"' in tag and 'min="0"' in tag, tag
        assert f'value="{values[name].index(e.defaults[name])}"' in tag
    toggle = re.search(r'<input type="checkbox" [^>]*>', page)[0]
    assert re.search(r"\schecked[\s/>=]", toggle)   # on by default: shown ticked
    assert '<option value="1" selected>cos</option>' in page
    off = make_explorer().to_html(frames=2)
    assert not re.search(r"\schecked[\s/>=]", re.search(r'<input type="checkbox" [^>]*>', off)[0])


def test_the_offline_image_text_names_the_banner_of_the_default_picture():
    # a screen reader hears the warning of the first picture too, not only after a move
    e = make_explorer(controls=[Slider("pole", -3.0, 1.0, 1.0, step=0.5), Slider("gain", 1, 5, 2),
                                Toggle("damped", False), Choice("shape", ["exp", "cos"])])
    page = e.to_html(frames=2)
    alt = html.unescape(re.search(r'<img class="ctrlnb-offline-image" alt="([^"]*)"', page)[1])
    assert alt == ("Explorer figure at pole = 1.0, gain = 2, damped = off, shape = exp. "
                   "Warning: unstable: closed-loop pole at +1")
    status = re.search(r'<div class="ctrlnb-offline-status"[^>]*>([^<]*)</div>', page)[1]
    assert html.unescape(status) == "Warning: unstable: closed-loop pole at +1"


def test_the_list_of_prompt_settings_is_escaped_like_the_rest_of_the_note():
    controls = [Slider("pole", -3.0, 1.0, -1.0, step=0.5, description="pole (<i>p</i> < 0)"),
                Slider("gain", 1, 5, 2), Toggle("damped", False), Choice("shape", ["exp", "cos"])]
    e = make_explorer(controls=controls, handout_combinations=[{"pole": -2.5, "gain": 4}],
                      handout_frames=2)
    page = e.to_html()
    assert ("<li>pole (&lt;i&gt;p&lt;/i&gt; &lt; 0) = -2.5 with gain = 4 (either alone or both, "
            "in either order)</li>") in page
    assert "<li>pole (<i>" not in page


def test_a_mark_or_combination_value_a_little_off_the_steps_is_refused():
    # within a tenth of a step is still off the grid: the live slider cannot reach 0.405
    with pytest.raises(ControlInputError, match=r"the mark 0.405 is not on the slider's steps "
                                                r"of 0.1 from 0.*use 0.4"):
        Slider("k", 0.0, 1.0, 0.3, step=0.1, marks=(0.405,))
    with pytest.raises(ControlInputError, match=r"the value -2.45 is not on the slider's steps"):
        make_explorer(handout_combinations=[{"pole": -2.45, "gain": 4}])
    assert Slider("k", 0.0, 1.0, 0.3, step=0.1, marks=(0.1 + 0.2,)).marks == pytest.approx((0.3,))


def test_a_compute_parameter_no_control_gives_is_refused_when_the_explorer_is_made():
    # every control is a parameter of compute, but compute needs one more: one clear error at
    # once, not a "Cannot compute" banner on every move
    with pytest.raises(ControlInputError, match=r"takes \(k, gain\); no control for its "
                                                r"required \['gain'\]\. Name each control"):
        Explorer(lambda k, gain: {}, lambda fig: {}, lambda a, d: None,
                 [Slider("k", 0.0, 1.0, 0.5)])
    e = Explorer(lambda k, gain=2.0: {"y": k * gain}, lambda fig: {}, lambda a, d: None,
                 [Slider("k", 0.0, 1.0, 0.5)])
    assert e.data == {"y": 1.0} and e.last_error is None


def test_layout_problems_sees_a_y_label_on_its_own_tick_labels():
    # inside the figure and off every other panel, but written over "-1000": still a problem
    from ctrlnb.widgets import layout_problems

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.set_ylim(-1000, 1000)
    ax.set_ylabel("position")
    fig.tight_layout()
    assert layout_problems(fig) == []
    ax.yaxis.set_label_coords(-0.06, 0.5)
    assert layout_problems(fig) == ["axes 0 y label 'position' runs into its own tick labels"]


# -- sweep(regulator.explorer) or sweep(regulator): the message says to call the factory

def test_the_factory_is_named_with_the_call():
    with pytest.raises(ControlInputError, match=r"call it first: sweep\(regulator\.explorer\(\)\)"):
        sweep(regulator.explorer)
    with pytest.raises(ControlInputError, match=r"discrete_settings\(regulator\.explorer\(\)\)"):
        discrete_settings(regulator.explorer)


def test_the_module_is_named_with_the_call():
    with pytest.raises(ControlInputError, match=r"builds: sweep\(regulator\.explorer\(\)\)"):
        sweep(regulator)


def test_other_values_keep_the_short_message():
    with pytest.raises(ControlInputError, match=r"needs an Explorer; got int\.$"):
        sweep(3)
