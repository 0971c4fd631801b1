"""Tests for ctrlnb.plotting: lecture titles, poles artists updated in place, response layouts."""

from __future__ import annotations

import re

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import ctrlnb
from ctrlnb.errors import ControlInputError
from ctrlnb.plotting import (
    UNSTABLE_COLOR,
    PolesArtist,
    eigenvalue_title,
    format_eigenvalue,
    info_box,
    legend_band,
    plot_poles,
    plot_response,
    rescale,
    response_layout,
    update_response,
    value_text,
)
from ctrlnb.widgets import lines_under_legends

matplotlib.use("Agg")


@pytest.fixture(autouse=True)
def _close_pyplot_figures():
    yield
    plt.close("all")


# --------------------------------------------------------------------------- titles


@pytest.mark.parametrize(("z", "text"), [
    (-2.0, "-2"), (-3.0000000001, "-3"), (-0.5, "-0.5"), (np.sqrt(2), "1.4142"), (0.0, "0"),
    (-0.0, "0"), (-1 + 2j, "-1+2i"), (-1 - 2j, "-1-2i"), (1j, "i"), (-2.5j, "-2.5i"),
    (-1 + 1j, "-1+i"), (3 + 0j, "3"),
])
def test_format_eigenvalue_like_num2str(z, text):
    assert format_eigenvalue(z) == text


def test_eigenvalue_title_reads_like_the_lecture():
    assert eigenvalue_title([-2, -3], symbol="lambda_A") == "lambda_A are -2 and -3"
    assert eigenvalue_title(np.array([-2.0, -3.0, -4.0])) == r"$\lambda_A$ are -2, -3 and -4"
    assert eigenvalue_title([-10]) == r"$\lambda_A$ is -10"
    assert eigenvalue_title([-1.23456], digits=2, symbol="p") == "p is -1.23"
    with pytest.raises(ControlInputError, match="poles is empty"):
        eigenvalue_title([])


# --------------------------------------------------------------------------- poles


def test_poles_artist_moves_in_place_and_flags_unstable_poles():
    ax = Figure().add_subplot()
    art = PolesArtist(ax, [-2, -3])
    scatter = art.scatter
    art.set_poles([-1 + 2j, -1 - 2j, 0.5])
    assert art.scatter is scatter and len(ax.collections) == 1
    np.testing.assert_allclose(scatter.get_offsets(), [[-1, 2], [-1, -2], [0.5, 0]])
    assert art.unstable().tolist() == [False, False, True]
    colors = scatter.get_facecolors()
    red = matplotlib.colors.to_rgba(UNSTABLE_COLOR)
    assert np.allclose(colors[2], red) and not np.allclose(colors[0], red)


def test_poles_limits_keep_every_pole_and_the_boundary_in_view():
    ax = Figure().add_subplot()
    art = PolesArtist(ax)
    for poles in ([-10, -0.1], [3 + 5j, 3 - 5j], [-0.01]):
        art.set_poles(poles)
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        z = np.asarray(poles, dtype=complex)
        assert x0 < min(z.real.min(), 0) and x1 > max(z.real.max(), 0)
        assert y0 < z.imag.min() and y1 > z.imag.max()
        assert y0 == pytest.approx(-y1)


def test_discrete_poles_use_the_unit_circle():
    ax = Figure().add_subplot()
    art = PolesArtist(ax, [0.5, 1.2, -0.9j], discrete=True)
    assert art.unstable().tolist() == [False, True, False]
    circle = [line for line in ax.lines if len(line.get_xdata()) > 100]
    assert len(circle) == 1
    r = np.hypot(circle[0].get_xdata(), circle[0].get_ydata())
    np.testing.assert_allclose(r, 1.0)
    assert ax.get_xlim()[0] < -1 and ax.get_xlim()[1] > 1.2


def test_non_finite_poles_are_skipped():
    art = PolesArtist(Figure().add_subplot(), [-1, np.nan, np.inf])
    assert art.poles.tolist() == [-1]
    art.set_poles([])
    assert art.scatter.get_offsets().shape == (0, 2)


def test_plot_poles_returns_the_axes():
    ax = Figure().add_subplot()
    assert plot_poles(ax, [-1, -2], title="poles") is ax
    assert ax.get_title() == "poles" and ax.get_xlabel() == "Re"


# --------------------------------------------------------------------------- rescale


def test_rescale_modes():
    ax = Figure().add_subplot()
    (line,) = ax.plot([0, 1], [0, 1])
    line.set_data([0, 1], [0, 10])
    assert rescale(ax) is ax and ax.get_ylim()[1] >= 10
    line.set_data([0, 1], [0, 2])
    rescale(ax, "fit")
    assert ax.get_ylim()[1] < 3
    line.set_data([0, 1], [0, 10])
    rescale(ax, "grow")
    line.set_data([0, 1], [0, 2])
    rescale(ax, "grow")
    assert ax.get_ylim()[1] >= 10
    before = ax.get_ylim()
    line.set_data([0, 1], [0, 100])
    rescale(ax, "fixed")
    assert ax.get_ylim() == before
    with pytest.raises(ControlInputError, match="'fit', 'grow' or 'fixed'"):
        rescale(ax, "auto")


# --------------------------------------------------------------------------- layouts


def test_response_layout_builds_the_three_axes():
    fig = Figure()
    art = response_layout(fig, states=("a", "b", "c"), controls=("commanded", "actual"),
                          references=("r",))
    assert len(fig.axes) == 3 and art["ax_poles"] is fig.axes[2]
    assert [line.get_label() for line in art["states"]] == ["a", "b", "c"]
    assert len(art["controls"]) == 2 and len(art["references"]) == 1
    assert isinstance(art["poles"], PolesArtist)
    no_poles = response_layout(Figure(), with_poles=False)
    assert no_poles["ax_poles"] is None and no_poles["poles"] is None
    assert len(no_poles["fig"].axes) == 2


def test_response_layout_validation():
    with pytest.raises(ControlInputError, match="states is empty"):
        response_layout(Figure(), states=())
    with pytest.raises(ControlInputError, match="autoscale"):
        response_layout(Figure(), autoscale="auto")


def test_update_response_sets_the_data_in_place():
    art = response_layout(Figure(), states=("x1", "x2"), references=("x_des",))
    t = np.linspace(0, 5, 11)
    x = np.column_stack([np.sin(t), np.cos(t), t])          # extra columns are not drawn
    lines = list(art["states"])
    update_response(art, t, x, -t, poles=[-2, -3], refs=4.0, title="hello")
    assert art["states"] == lines
    np.testing.assert_allclose(art["states"][1].get_ydata(), np.cos(t))
    np.testing.assert_allclose(art["controls"][0].get_ydata(), -t)
    np.testing.assert_allclose(art["references"][0].get_ydata(), 4.0)
    assert art["title"].get_text() == "hello"
    assert art["poles"].poles.tolist() == [-2, -3]
    assert art["ax_states"].get_xlim() == (0.0, 5.0)
    lo, hi = art["ax_control"].get_ylim()
    assert lo <= -5 and hi >= 0


def test_update_response_drops_non_finite_values_from_lines_and_limits():
    art = response_layout(Figure(), states=("x1",), with_poles=False)
    t = np.linspace(0, 1, 5)
    update_response(art, t, [0.0, 1.0, np.inf, np.nan, 2.0], np.zeros(5))
    y = art["states"][0].get_ydata()
    assert np.isnan(y[2]) and np.isnan(y[3])
    assert np.all(np.isfinite(art["ax_states"].get_ylim()))
    assert art["ax_states"].get_ylim()[1] < 3


def test_update_response_shape_errors_name_the_argument():
    art = response_layout(Figure(), states=("x1", "x2"))
    t = np.linspace(0, 1, 5)
    with pytest.raises(ControlInputError, match=r"x must have one row per time sample \(5\)"):
        update_response(art, t, np.zeros((4, 2)))
    with pytest.raises(ControlInputError, match="x has 1 column"):
        update_response(art, t, np.zeros(5))


# --------------------------------------------------------------------------- static figure


def test_plot_response_mimics_the_lecture_figure():
    t = np.linspace(0, 8, 81)
    x = np.column_stack([np.exp(-2 * t), -2 * np.exp(-2 * t)])
    fig, (ax1, ax2) = plot_response(t, x, 4 * np.exp(-2 * t), poles=[-2, -3], fig=Figure())
    assert ax1.get_title() == r"$\lambda_A$ are -2 and -3"
    assert ax1.get_ylabel() == "states" and ax2.get_ylabel() == "Control"
    assert ax1.get_xlabel() == ax2.get_xlabel() == "time"
    assert [line.get_label() for line in ax1.lines] == ["$x_1$", "$x_2$"]
    assert len(ax2.lines) == 1
    assert fig.axes == [ax1, ax2]


def test_plot_response_with_references_and_two_controls():
    t = np.linspace(0, 5, 51)
    fig, (ax1, ax2) = plot_response(t, t[:, None], np.column_stack([t, 0.5 * t]), "title",
                                    ["$x_1$"], control_labels=["commanded", "actual"],
                                    refs=np.sin(t), ref_labels=["sin(t)"], fig=Figure())
    assert [line.get_label() for line in ax1.lines] == ["$x_1$", "sin(t)"]
    assert [line.get_label() for line in ax2.lines] == ["commanded", "actual"]
    assert ax1.get_title() == "title"
    _, (ax1, _) = plot_response(t, t, t, refs=4.0, fig=Figure())
    np.testing.assert_allclose(ax1.lines[1].get_ydata(), 4.0)


def _legend_clear_of_the_curves(fig, ax) -> bool:
    """True when ``ax``'s legend box lies wholly right of the axes, in the figure."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = ax.get_legend().get_window_extent(renderer)
    return box.x0 > ax.get_window_extent(renderer).x1 and box.x1 <= fig.bbox.x1


def test_plot_response_legend_outside_keeps_a_sinusoid_uncovered():
    # a tracked sinusoid fills its axes: "best" has no free corner, "outside" goes right of it
    t = np.linspace(0, 25, 251)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=(7, 5))
    FigureCanvasAgg(fig)
    _, (ax1, ax2) = plot_response(t, np.sin(2 * t - 0.3), np.column_stack([t, t]),
                                  refs=np.sin(2 * t)[:, None], ref_labels=["sin"],
                                  control_labels=["commanded", "actual"], fig=fig,
                                  legend="outside")
    assert _legend_clear_of_the_curves(fig, ax1) and _legend_clear_of_the_curves(fig, ax2)
    # both panels keep one width, so their time axes line up
    assert ax1.get_position().x1 == pytest.approx(ax2.get_position().x1)
    fig = Figure()
    FigureCanvasAgg(fig)
    _, (ax1, _) = plot_response(t, t, t, fig=fig, legend="lower right")
    fig.canvas.draw()
    box, axes = ax1.get_legend().get_window_extent(), ax1.get_window_extent()
    assert box.x0 > (axes.x0 + axes.x1) / 2 and box.y1 < (axes.y0 + axes.y1) / 2


def test_legend_row_puts_every_entry_side_by_side_off_the_curves():
    # the explorers of 01 and 04 had three rows over their curves; "row" is one row, at "best"
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    t = np.linspace(0, 12, 121)
    fig = Figure(figsize=(7, 5))
    FigureCanvasAgg(fig)
    x = np.column_stack([2 * (1 - np.exp(-t)), 4 * (1 - np.exp(-2 * t))])
    _, (ax1, _) = plot_response(t, x[:, 0], t, refs=np.column_stack([np.full_like(t, 4.0),
                                x[:, 1]]), ref_labels=["x_des", "other"], fig=fig, legend="row")
    fig.canvas.draw()
    legend = ax1.get_legend()
    assert legend._ncols == 3 and len(legend.get_texts()) == 3
    assert lines_under_legends(fig) == []


def test_legend_places_are_checked():
    t = np.linspace(0, 1, 5)
    for bad in ("outside left", "", None, 3):
        with pytest.raises(ControlInputError, match="legend must be one of .*'outside'"):
            plot_response(t, t, t, fig=Figure(), legend=bad)
        with pytest.raises(ControlInputError, match="response_layout: legend"):
            response_layout(Figure(), legend=bad)


def test_response_layout_legend_outside():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=(8, 4.5))
    FigureCanvasAgg(fig)
    art = response_layout(fig, states=("$x_1$",), controls=("commanded", "actual"),
                          references=("r",), legend="outside")
    fig.tight_layout()
    assert _legend_clear_of_the_curves(fig, art["ax_states"])
    assert _legend_clear_of_the_curves(fig, art["ax_control"])
    # the legends sit between the response axes and the poles axes, not over the poles
    renderer = fig.canvas.get_renderer()
    poles_x0 = art["ax_poles"].get_window_extent(renderer).x0
    assert art["ax_states"].get_legend().get_window_extent(renderer).x1 < poles_x0


def test_plot_response_without_fig_uses_pyplot():
    t = np.linspace(0, 1, 5)
    fig, _ = plot_response(t, t, t)
    assert fig.number in plt.get_fignums()


def test_plot_response_shape_errors_say_what_to_try():
    t = np.linspace(0, 1, 5)
    with pytest.raises(ControlInputError, match=r"pass x\.T"):
        plot_response(t, np.zeros((2, 5)), t, fig=Figure())
    with pytest.raises(ControlInputError, match=r"pass u\.T"):
        plot_response(t, t, np.zeros((1, 5)), fig=Figure())
    with pytest.raises(ControlInputError, match="one label per column"):
        plot_response(t, t, t, labels=["a", "b"], fig=Figure())


def test_plot_response_needs_one_label_per_line_in_a_list():
    t = np.linspace(0, 1, 5)
    two = np.column_stack([t, t])
    with pytest.raises(ControlInputError, match=r"1 control_labels for 2 control column\(s\); "
                       r"give one label per column of u \(2 label\(s\)\)"):
        plot_response(t, t, two, control_labels=["cmd"], fig=Figure())
    with pytest.raises(ControlInputError, match="3 control_labels for 2"):
        plot_response(t, t, two, control_labels=["a", "b", "c"], fig=Figure())
    # a bare string would give one label per letter
    with pytest.raises(ControlInputError, match=r"control_labels must be a list of 2 label\(s\)"):
        plot_response(t, t, two, control_labels="ab", fig=Figure())
    with pytest.raises(ControlInputError, match=r"label\(s\) must be a list .*\['x'\]"):
        plot_response(t, t, t, labels="x", fig=Figure())
    with pytest.raises(ControlInputError, match="ref_labels must be a list"):
        plot_response(t, t, t, refs=[1.0], ref_labels="r", fig=Figure())
    _, (ax1, _) = plot_response(t, two, t, labels=(f"$x_{k}$" for k in (1, 2)), fig=Figure())
    assert [line.get_label() for line in ax1.lines] == ["$x_1$", "$x_2$"]


def test_text_poles_are_refused_clearly():
    ax = Figure().add_subplot()
    with pytest.raises(ControlInputError, match="plot_poles: poles must be numbers"):
        plot_poles(ax, "ab")
    art = PolesArtist(Figure().add_subplot(), [-1])
    for bad in ("ab", ["-1"], None, True):
        with pytest.raises(ControlInputError, match="set_poles: poles must be numbers"):
            art.set_poles(bad)
    assert art.poles.tolist() == [-1]
    layout = response_layout(Figure())
    t = np.linspace(0, 1, 5)
    with pytest.raises(ControlInputError, match="update_response: poles must be numbers"):
        update_response(layout, t, np.zeros((5, 2)), poles="ab")
    with pytest.raises(ControlInputError, match="eigenvalue_title: poles must be numbers"):
        eigenvalue_title(["-1"])



def test_a_matrix_given_for_the_poles_is_refused_with_its_eigenvalues_suggested():
    # an audit: eigenvalue_title([[0, 1], [-2, -3]]) read the matrix's entries as the poles
    # ("are 0, 1, -2 and -3"), and plot_poles drew them; every helper taking poles refuses it
    # and suggests the eigenvalues, the mirror of is_stable refusing a list for the matrix
    A = [[0, 1], [-2, -3]]
    t = np.linspace(0, 1, 5)
    calls = {
        "eigenvalue_title": lambda: eigenvalue_title(A),
        "plot_poles": lambda: plot_poles(Figure().add_subplot(), np.array(A)),
        "PolesArtist.set_poles": lambda: PolesArtist(Figure().add_subplot(), A),
        "update_response": lambda: update_response(response_layout(Figure()), t,
                                                   np.zeros((5, 2)), poles=A),
        "plot_response": lambda: plot_response(t, np.zeros((5, 2)), t, poles=A, title="given",
                                               fig=Figure()),
    }
    for caller, call in calls.items():
        with pytest.raises(ControlInputError, match=re.escape(
                f"{caller} takes the eigenvalues (poles, a flat list), e.g. "
                "np.linalg.eigvals(A - B @ K), not the matrix; got a matrix of shape (2, 2)")):
            call()
    # one row or one column is read flat, as acker and place read poles
    assert eigenvalue_title([[-2, -3]]) == eigenvalue_title(np.array([[-2.0], [-3.0]])) == \
        eigenvalue_title([-2, -3])
    art = PolesArtist(Figure().add_subplot(), [-1])
    with pytest.raises(ControlInputError, match=r"got a matrix of shape"):
        art.set_poles(np.eye(2))
    assert art.poles.tolist() == [-1]                 # the markers did not move
    assert eigenvalue_title(-2) == eigenvalue_title(np.array([-2.0])) == r"$\lambda_A$ is -2"


def test_text_samples_are_refused_clearly():
    art = response_layout(Figure())
    t = np.linspace(0, 1, 5)
    for args, name in (((t, "ab"), "x"), (("ab", t), "t"), ((t, np.zeros((5, 2)), "ab"), "u")):
        with pytest.raises(ControlInputError, match=f"update_response: {name} must be numbers"):
            update_response(art, *args)
    with pytest.raises(ControlInputError, match="update_response: refs must be numbers"):
        update_response(response_layout(Figure(), states=("x",), references=("r",)), t, t,
                        refs="ab")
    with pytest.raises(ControlInputError, match="plot_response: refs must be numbers"):
        plot_response(t, t, t, refs="ab", fig=Figure())


def test_layouts_need_a_figure():
    with pytest.raises(ControlInputError, match="response_layout: fig must be the matplotlib "
                       "Figure to draw on .*; got None"):
        response_layout(None)
    t = np.linspace(0, 1, 5)
    with pytest.raises(ControlInputError, match="plot_response: fig must be"):
        plot_response(t, t, t, fig=Figure().add_subplot())


def test_value_text_refuses_what_is_not_one_number():
    assert value_text(np.float64("nan")) == "none (unstable)" and value_text(2) == "2"
    with pytest.raises(ControlInputError, match="got the text 'a'"):
        value_text("a")
    for bad in (None, [1.0, 2.0], {}):
        with pytest.raises(ControlInputError, match="value must be one number"):
            value_text(bad)
    with pytest.raises(ControlInputError, match="spec must be a format"):
        value_text(1.0, "zz")


def test_poles_near_the_largest_float_are_drawn_at_the_edge():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure()
    FigureCanvasAgg(fig)
    art = PolesArtist(fig.add_subplot(), [-1, 1e308, -1e308 + 1e308j])
    ax = art.ax
    assert art.poles.size == 3 and art.unstable().tolist() == [False, True, False]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert np.all(np.isfinite([x0, x1, y0, y1])) and x0 < -1 < x1 < 1    # fitted to -1
    drawn = np.asarray(art.scatter.get_offsets())
    assert np.all((x0 < drawn[:, 0]) & (drawn[:, 0] < x1) & (y0 < drawn[:, 1]) & (drawn[:, 1] < y1))
    assert [t.get_text() for t in art.far_labels if t.get_visible()] == [
        "1e+308 (off scale) \N{RIGHTWARDS ARROW}",
        "\N{LEFTWARDS ARROW} -1e+308+1e+308i (off scale)"]
    assert ax.get_title() == "closed-loop poles (some off scale)"
    fig.canvas.draw()
    art.set_poles([-2, -3])
    assert ax.get_title() == "closed-loop poles" and ax.get_xlim()[0] > -5


def test_coincident_poles_are_labelled_with_their_number():
    import ctrlnb
    from ctrlnb.plotting import PolesArtist

    A = [[0, 1, 0], [0, 0, 1], [0, 0, 0]]
    K = ctrlnb.acker(A, [[0], [0], [1]], [-2, -2, -2])          # a triple pole, split by eig
    poles = ctrlnb.closed_loop_poles(A, [[0], [0], [1]], K)
    assert np.ptp(poles.real) > 0 or np.ptp(poles.imag) > 0    # rounding did split it
    art = PolesArtist(Figure().add_subplot(), poles)
    shown = [t for t in art.multiplicity if t.get_visible()]
    assert [t.get_text() for t in shown] == ["\N{MULTIPLICATION SIGN}3"]
    assert np.allclose(shown[0].xy, (-2.0, 0.0), atol=1e-4)
    art.set_poles([-1.0, -1.0, -3.0 + 1j, -3.0 - 1j])           # a double real pole, a pair
    labels = [t.get_text() for t in art.multiplicity if t.get_visible()]
    assert labels == ["\N{MULTIPLICATION SIGN}2"]
    art.set_poles([-1.0, -1.01])                                 # apart: no label
    assert not any(t.get_visible() for t in art.multiplicity)


def test_a_far_pole_is_drawn_at_the_edge_of_a_view_fitted_to_the_near_ones():
    ax = Figure().add_subplot()
    art = PolesArtist(ax, [-165.25, -2.52 + 1.45j, -2.52 - 1.45j, -1.72])  # 07 at K_u = 50
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert -4 < x0 < -2.52 and x1 > 0 and y1 == pytest.approx(-y0) and 1.45 < y1 < 3
    drawn = np.asarray(art.scatter.get_offsets())
    np.testing.assert_allclose(drawn[1:], [[-2.52, 1.45], [-2.52, -1.45], [-1.72, 0]])
    assert x0 < drawn[0, 0] < -2.52 and drawn[0, 1] == 0          # inside, left of the rest
    shown = [t for t in art.far_labels if t.get_visible()]
    assert [t.get_text() for t in shown] == ["\N{LEFTWARDS ARROW} -165.25 (off scale)"]
    assert np.allclose(shown[0].xy, drawn[0])
    paths = art.scatter.get_paths()
    assert len(paths) == 4 and paths[1] is paths[2] is paths[3] is not paths[0]  # a triangle
    art.set_poles([-2.0, -3.0])                                   # no far pole: all back
    assert not any(t.get_visible() for t in art.far_labels)
    assert len(art.scatter.get_paths()) == 1 and ax.get_xlim()[0] < -3


def test_far_poles_keep_their_colour_direction_and_multiplicity():
    art = PolesArtist(Figure().add_subplot(), [-2.0, -3.0, 200.0, 200.0 + 1e-9])
    assert art.unstable().tolist() == [False, False, True, True]
    assert [t.get_text() for t in art.far_labels if t.get_visible()] == [
        "200 \N{MULTIPLICATION SIGN}2 (off scale) \N{RIGHTWARDS ARROW}"]
    assert not any(t.get_visible() for t in art.multiplicity)     # said once, in the far label
    red = matplotlib.colors.to_rgba(UNSTABLE_COLOR)
    assert np.allclose(art.scatter.get_facecolors()[2], red)
    assert art.ax.get_xlim()[1] > np.asarray(art.scatter.get_offsets())[2, 0] > 0
    art.set_poles([-1 + 1j, -1 - 1j, -1 + 300j, -1 - 300j])       # far in Im only
    assert [t.get_text() for t in art.far_labels if t.get_visible()] == [
        "\N{UPWARDS ARROW} -1+300i (off scale)", "\N{DOWNWARDS ARROW} -1-300i (off scale)"]


@pytest.mark.parametrize("poles", [[-10, -0.1], [-1, -12], [-0.5, -10, -100], [0.5, 1.2],
                                   [-8 + 0j, -1 + 0j], [-10, -1 + 1j, -1 - 1j]])
def test_poles_within_the_spread_are_all_in_view(poles):
    # the pole sliders of 02-05 span at most 10 times (-10 ... -1): always drawn to scale
    ax = Figure().add_subplot()
    art = PolesArtist(ax, poles)
    assert not any(t.get_visible() for t in art.far_labels)
    drawn = np.asarray(art.scatter.get_offsets())
    np.testing.assert_allclose(drawn[:, 0] + 1j * drawn[:, 1], np.asarray(poles, dtype=complex))
    assert ax.get_xlim()[0] < np.min(np.real(poles))


def test_discrete_and_fixed_views_never_move_a_pole():
    art = PolesArtist(Figure().add_subplot(), [0.01, 0.9], discrete=True)
    assert not any(t.get_visible() for t in art.far_labels)
    ax = Figure().add_subplot()
    ax.set_xlim(-5, 1)
    art = PolesArtist(ax, [-1.0, -300.0], autoscale=False)
    np.testing.assert_allclose(np.asarray(art.scatter.get_offsets())[:, 0], [-1, -300])
    assert not any(t.get_visible() for t in art.far_labels)


@pytest.mark.parametrize("size", [0.01, 0.0075, 0.102, 4e5, 1.0])
def test_short_ticks_keep_the_labels_short(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ctrlnb.plotting import short_ticks

    fig = Figure()
    ax = fig.add_subplot()
    short_ticks(ax)
    ax.plot([0, 1], [-size, size])
    FigureCanvasAgg(fig).draw()
    labels = [t.get_text().replace("$\\mathdefault{", "").replace("}$", "")
              for t in ax.get_yticklabels()]
    assert labels and max(len(label) for label in labels) <= 6, labels   # "-0.0125" was 7


def test_a_real_part_that_rounds_away_keeps_its_sign_in_the_title():
    """07 with the gain that ignores a K_u = 0.5 actuator: the banner says Re = +0.00122, and the
    title (two decimals) had shown the pair as '-2.28i and 2.28i', on the axis (review)."""
    from ctrlnb.explorers import get
    from ctrlnb.plotting import format_eigenvalue

    ex = get("07-actuator-dynamics")(k_u=0.5, design="ignore")
    assert ex.data["title"].endswith("0.0012-2.28i and 0.0012+2.28i"), ex.data["title"]
    assert ex.banner.startswith("Warning: unstable: a closed-loop pole at Re = +0.00122")
    assert format_eigenvalue(-3e-4 + 2j, digits=2) == "-0.0003+2i"
    assert [format_eigenvalue(z) for z in (1e-17 + 5j, 1e-9, 3e-6j + 4e-12)] == [
        "5i", "0", "3e-06i"]
    # a small complex pair stays a complex pair (the newcomer: '0.003 and 0.003')
    assert eigenvalue_title([0.003 + 0.004j, 0.003 - 0.004j], digits=2, symbol="p") == \
        "p are 0.003+0.004i and 0.003-0.004i"
    assert format_eigenvalue(2e-7 + 1e3j, digits=2) == "1000i"     # noise beside a big part
    # but a real part of 5e-7 beside +-i is an unstable loop's (an audit): it is written, as
    # loop_stability's banner says "unstable"
    assert eigenvalue_title(np.linalg.eigvals([[1e-6, 1], [-1, 0]]), symbol="p") == \
        "p are 5e-07+i and 5e-07-i"


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_far_pole_label_hangs_toward_the_inside_of_the_view():
    # a pole far above (below) the view is drawn at its top (bottom) edge: its label goes
    # under (over) the marker, into the view, not out of the axes
    fig = Figure()
    FigureCanvasAgg(fig)
    art = PolesArtist(fig.add_subplot(), [-1 + 1j, -1 - 1j, -1 + 300j, -1 - 300j])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    drawn = art.ax.transData.transform(np.asarray(art.scatter.get_offsets()))
    boxes = {t.get_text()[0]: t.get_window_extent(renderer)
             for t in art.far_labels if t.get_visible()}
    assert boxes["\N{UPWARDS ARROW}"].y1 < drawn[2, 1]
    assert boxes["\N{DOWNWARDS ARROW}"].y0 > drawn[3, 1]


def test_value_text_shows_three_significant_digits_by_default():
    # the explorers' readouts (e_ss, e1_ss) use the default: 3 significant digits
    assert value_text(-12 / 14) == "-0.857" and value_text(2 / 3) == "0.667"
    assert value_text(12345.0) == "1.23e+04"


def test_an_info_box_hangs_from_its_anchor_by_default():
    # the box's top edge is at y (va="top"), so a box at y = 0.95 stays inside the axes
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    box = info_box(ax, 0.98, 0.95)
    box.set_text("k = 0.50\npeak |u| = 3.6")
    fig.canvas.draw()
    extent = box.get_window_extent(fig.canvas.get_renderer())
    anchor_y = ax.transAxes.transform((0.98, 0.95))[1]
    assert box.get_va() == "top"
    assert extent.y1 == pytest.approx(anchor_y, abs=1.0) and extent.y0 < anchor_y - 10
    assert extent.y1 <= ax.get_window_extent().y1


def test_rescale_grow_never_narrows_either_end():
    # "grow" only widens the limits: also downwards, and not back when the data shrink
    ax = Figure().add_subplot()
    (line,) = ax.plot([0, 1], [0, 10])
    rescale(ax, "grow")
    line.set_data([0, 1], [-10, 2])
    rescale(ax, "grow")
    lo, hi = ax.get_ylim()
    assert lo <= -10 and hi >= 10
    line.set_data([0, 1], [-1, 1])
    rescale(ax, "grow")
    assert ax.get_ylim() == (lo, hi)


def test_a_pole_on_the_imaginary_axis_is_drawn_as_not_stable():
    # stable means Re < 0: a pole at 0 or a pair at +-2i is red, like the banner's verdict
    art = PolesArtist(Figure().add_subplot(), [0.0, -1.0, 2j, -2j])
    assert art.unstable().tolist() == [True, False, True, True]
    red = matplotlib.colors.to_rgba(UNSTABLE_COLOR)
    colors = art.scatter.get_facecolors()
    assert np.allclose(colors[0], red) and not np.allclose(colors[1], red)


def test_a_legend_band_keeps_the_data_below_it_and_the_legend_in_it():
    from ctrlnb.plotting import LEGEND_BAND

    fig = Figure(figsize=(6, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1], [-3.0, 7.0], label="a line across the whole axes")
    ax.set_ylim(*legend_band(-3.0, 7.0))
    top = ax.transLimits.transform((0.0, 7.0))[1]
    assert top == pytest.approx(1.0 - LEGEND_BAND)          # the data's top, the band's foot
    assert ax.transLimits.transform((0.0, -3.0))[1] == pytest.approx(0.0)
    ax.legend(loc="upper right", fontsize="small")                # the explorers' place for it
    assert lines_under_legends(fig) == []


def test_response_layout_puts_a_band_legend_in_the_band_whatever_the_curves_do():
    # the newcomer's case: three states and a reference, crossing the whole axes both ways
    def layout(legend):
        art = response_layout(Figure(figsize=(7, 4)), states=("$x_1$", "$x_2$", "$x_3$"),
                              references=("$x_{des}$",), legend=legend)
        t = np.linspace(0.0, 5.0, 50)
        for i, line in enumerate([*art["states"], *art["references"]]):
            line.set_data(t, np.linspace(-3.0, 7.0, 50)[::(-1) ** i])
        art["ax_states"].set_xlim(0.0, 5.0)
        art["ax_states"].set_ylim(*legend_band(-3.0, 7.0))
        return art["fig"]

    assert lines_under_legends(layout("band")) == []
    assert lines_under_legends(layout("upper right"))       # two rows: taller than the band



@pytest.mark.parametrize(("call", "message"), [
    (lambda: legend_band(4.0, 0.0), r"hi must be above lo; got lo=4, hi=0"),
    (lambda: legend_band(2.0, 2.0), r"hi must be above lo; got lo=2, hi=2\. .*widen a flat"),
    (lambda: legend_band(0.0, 4.0, band=1.0), r"between 0 and 1; got 1\. Try 0\.2"),
    (lambda: legend_band(0.0, 4.0, band=0.0), r"between 0 and 1; got 0\."),
    (lambda: legend_band(0.0, np.inf), r"hi \(the curves' highest y\) must be a finite"),
    (lambda: legend_band("0", 4.0), r"lo \(the curves' lowest y\) must be a number; got the "
                                    r"text '0'"),
])
def test_legend_band_says_what_it_needs(call, message):
    with pytest.raises(ControlInputError, match=message):
        call()


# From an audit of the figures' numbers: each test below is a wrong or misleading figure it found

def test_a_placed_repeated_pole_is_one_number_in_the_title_and_one_marker():
    A, B = np.diag([1.0, 1.0], 1), np.array([[0], [0], [1.0]])
    poles = ctrlnb.closed_loop_poles(A, B, ctrlnb.acker(A, B, [-2] * 3))
    raw = np.linalg.eigvals(A - B @ ctrlnb.acker(A, B, [-2] * 3))     # three copies, spread
    assert eigenvalue_title(raw, symbol="p") == "p are -2, -2 and -2"
    assert eigenvalue_title(poles, symbol="p") == "p are -2, -2 and -2"
    A4, B4 = np.diag([1.0, 1.0, 1.0], 1), np.eye(4)[:, [3]]
    art = PolesArtist(Figure().add_subplot(), np.linalg.eigvals(A4 - B4 @ ctrlnb.acker(
        A4, B4, [-1] * 4)))
    shown = [t.get_text() for t in art.multiplicity if t.get_visible()]
    assert shown == ["\N{MULTIPLICATION SIGN}4"]


@pytest.mark.parametrize("pair", [[1j, -1j, -2], [0.5j, -0.5j, -1]])
def test_a_pair_on_the_imaginary_axis_is_drawn_unstable_whatever_the_sign_of_rounding(pair):
    from ctrlnb.examples import smd_with_integrator
    A, B = smd_with_integrator()
    poles = ctrlnb.closed_loop_poles(A, B, ctrlnb.acker(A, B, pair))
    art = PolesArtist(Figure().add_subplot(), poles)
    on_axis = np.abs(art.poles.real) < 1e-9
    assert on_axis.sum() == 2 and np.all(art.unstable()[on_axis])
    assert not np.any(art.unstable()[~on_axis])


def test_an_infinite_pole_is_said_to_be_off_scale():
    ax = Figure().add_subplot()
    plot_poles(ax, [np.inf, -1.0])
    assert "(some off scale)" in ax.get_title()


def test_value_text_writes_no_negative_zero_and_blames_the_value():
    assert value_text(-1e-5, ".4f") == "0.0000" and value_text(-0.0) == "0"
    assert value_text(-0.5, ".2f") == "-0.50" and value_text(-2e-5, ".1e") == "-2.0e-05"
    with pytest.raises(ControlInputError, match="value must be one number"):
        value_text(np.array([0.5]))


def test_update_response_takes_an_empty_or_one_sample_run():
    art = response_layout(Figure(), states=("a",))
    update_response(art, [], np.zeros((0, 1)))                     # was a bare IndexError
    update_response(art, [0.0], np.zeros((1, 1)), t_end=5.0)
    assert tuple(art["ax_states"].get_xlim()) == (0.0, 5.0)


def test_a_single_label_given_as_text_is_refused_with_the_comma_it_needs():
    with pytest.raises(ControlInputError, match=r"states=\('\$x_1\$',\), with the comma"):
        response_layout(Figure(), states="$x_1$")
    with pytest.raises(ControlInputError, match=r"references is a list of labels"):
        response_layout(Figure(), references="$x_d$")


def test_legend_band_shows_limits_that_differ_and_refuses_an_overflow():
    with pytest.raises(ControlInputError, match=r"got lo=1\.0000001, hi=1\.0\."):
        legend_band(1.0000001, 1.0)
    with pytest.raises(ControlInputError, match="too wide"):
        legend_band(-1e308, 1e308)


def test_plot_tracking_says_a_run_diverged():
    from ctrlnb.arm import JointSinusoid, TwoLinkArm, computed_torque, simulate
    from ctrlnb.arm.plotting import plot_tracking
    arm = TwoLinkArm()
    with pytest.warns(Warning):                                     # the Routh warning
        ctl = computed_torque(arm, 1, 1, Ki=50)
    res = simulate(arm, ctl, JointSinusoid(), np.linspace(0, 20, 401), [0.1, 0], [0, 0])
    assert res.diverged
    fig = plot_tracking(res, fig=Figure(), t_end=20.0)
    texts = [ax.get_title(loc="left") for ax in fig.axes]
    assert any(t.startswith(f"diverged: the run stops at t = {res.t[-1]:.3g} s. Up to there: "
                            "RMS error") for t in texts), texts
    assert fig.axes[-1].get_xlim()[1] == pytest.approx(20.0)


def test_far_pole_labels_point_the_way_the_pole_lies_and_do_not_overlap():
    art = PolesArtist(Figure().add_subplot(), [-2, -3, 0.5 + 100j, 0.5 - 100j])
    shown = sorted(t.get_text() for t in art.far_labels if t.get_visible())
    assert shown == ["\N{UPWARDS ARROW} 0.5+100i (off scale)",
                     "\N{DOWNWARDS ARROW} 0.5-100i (off scale)"]
    art = PolesArtist(Figure().add_subplot(), [-1, -2, -200, -300])
    labels = [t for t in art.far_labels if t.get_visible()]
    assert len(labels) == 2 and labels[0].xy == labels[1].xy    # one edge point, two rows
    assert labels[0].xyann != labels[1].xyann


def test_an_infinite_eigenvalue_is_written_as_infinity():
    assert format_eigenvalue(complex(0, np.inf)) == "\N{INFINITY}i"
    assert eigenvalue_title([-1, -np.inf], symbol="p") == "p are -1 and -\N{INFINITY}"


# From a mutation review of plotting.py: each test below fails on a slip the tests above let
# through

def test_a_real_part_above_the_documented_noise_is_written_and_one_below_is_not():
    # "kept, to two significant digits, when it is more than rounding noise (above 1e-9
    # max(|z|, 1))": 3e-9 beside +-i is a real part (an unstable loop), 5e-10 is noise
    assert format_eigenvalue(3e-9 + 1j) == "3e-09+i"
    assert format_eigenvalue(-3e-9 - 1j) == "-3e-09-i"
    assert format_eigenvalue(5e-10 + 1j) == "i"
    assert format_eigenvalue(30e-9 + 10j) == "3e-08+10i"     # relative to |z| = 10


def test_four_decimals_are_written_for_a_large_eigenvalue_too():
    # "digits: Decimals kept (trailing zeros dropped)", whatever the size of the number
    assert format_eigenvalue(-1234.5678) == "-1234.5678"
    assert format_eigenvalue(-98765.4321 + 1234.5j) == "-98765.4321+1234.5i"
    assert eigenvalue_title([-1234.56789, -2], symbol="p") == "p are -1234.5679 and -2"


def test_a_placed_double_pole_split_into_a_pair_by_rounding_reads_as_placed():
    # (s + 3)^2 on the spring-mass-damper comes back from eigvals as -3 +- 3.7e-08i, whose
    # imaginary parts are above format_eigenvalue's noise: the title and the plot merge them
    A, B = np.array([[0.0, 1.0], [-3.0, -2.0]]), np.array([[0.0], [1.0]])
    raw = np.linalg.eigvals(A - B @ ctrlnb.acker(A, B, [-3, -3]))
    assert eigenvalue_title(raw, symbol="p") == "p are -3 and -3"
    art = PolesArtist(Figure().add_subplot(), raw)
    shown = [t.get_text() for t in art.multiplicity if t.get_visible()]
    assert shown == ["\N{MULTIPLICATION SIGN}2"]
    np.testing.assert_allclose(art.poles, [-3, -3], atol=1e-12)


def test_poles_within_1e_4_of_each_other_are_one_marker_with_their_number():
    # "Poles closer than this (1e-4), relative to max(1, |pole|), are one marker labelled
    # with their number"
    def shown(poles):
        art = PolesArtist(Figure().add_subplot(), poles)
        return [t.get_text() for t in art.multiplicity if t.get_visible()]

    assert shown([-3, -2.9998, -1]) == ["\N{MULTIPLICATION SIGN}2"]      # 2e-4 <= 3e-4
    assert shown([-3, -3 - 2e-4j, -1]) == ["\N{MULTIPLICATION SIGN}2"]
    assert shown([-3, -2.9996, -1]) == []                                 # 4e-4 > 3e-4
    assert shown([-0.5, -0.49995, -2]) == ["\N{MULTIPLICATION SIGN}2"]    # the floor at 1
    assert shown([-0.5, -0.4998, -2]) == []


def test_computed_copies_of_a_repeated_pole_are_merged_and_distinct_poles_are_not():
    # The titles (and the pole plot) read computed copies of a k-fold pole as one pole:
    # k copies within 30 eps^(1/k) max(|mean|, 1) of their mean are their mean (for two:
    # 9e-7 at |mean| = 2). Shown with 12 decimals, so that no rounding of the title hides it.
    def title(poles):
        return eigenvalue_title(poles, symbol="p", digits=12)

    assert title([1e-9, -1e-9]) == "p are 0 and 0"                       # the floor at 1: at 0
    assert title([-2 - 5e-6, -2 + 5e-6]) == "p are -2.000005 and -1.999995"   # 5e-6 apart
    # a mean whose imaginary part is rounding (relative to |mean|) is real
    assert title([-1000 + 1e-10j, -1000 + 1e-10j]) == "p are -1000 and -1000"


def test_a_discrete_pole_on_the_unit_circle_is_drawn_as_not_stable():
    # "outside the stable region (|z| >= 1), or on its boundary to within rounding"
    on_circle = [1.0, -1.0, 1j, np.exp(0.3j) * (1 - 1e-15)]
    art = PolesArtist(Figure().add_subplot(), [*on_circle, 0.5, 0.99], discrete=True)
    assert art.unstable().tolist() == [True] * 4 + [False, False]


def test_a_lone_complex_pole_below_the_axis_is_in_view():
    # a complex loop's pole need not come with its conjugate: the view must still show it
    ax = Figure().add_subplot()
    PolesArtist(ax, [-1 - 5j])
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < -1 < 0 < x1 and y0 < -5 < 5 < y1
