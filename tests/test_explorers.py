"""Every notebook's slider explorer: every control moved to both ends of its range.

The explorers are found through ``ctrlnb.explorers.REGISTRY`` (one per notebook), so a new
notebook's explorer is tested as soon as it is registered.
"""

from __future__ import annotations

import importlib.util
import re

import matplotlib.pyplot as plt
import numpy as np
import pytest

from ctrlnb.explorers import REGISTRY, get
from ctrlnb.widgets import (
    Explorer,
    discrete_settings,
    layout_problems,
    lines_under_legends,
    slider_moves,
    sweep,
)

AVAILABLE = [stem for stem, target in REGISTRY.items()
             if importlib.util.find_spec(target.split(":")[0]) is not None]


def test_every_notebook_has_an_explorer():
    from pathlib import Path

    folder = Path(__file__).parents[1] / "notebooks"
    notebooks = sorted(p.stem for p in folder.glob("[0-9][0-9]-*.ipynb"))
    missing = [stem for stem in notebooks if stem != "00-index" and stem not in AVAILABLE]
    assert not missing, (
        f"notebooks without a registered explorer module: {missing}. Register each in REGISTRY "
        "in ctrlnb/explorers/__init__.py, as the notebook's file name without .ipynb, e.g. "
        '"09-observers": "ctrlnb.explorers.observers:explorer" (README, How to add a notebook, '
        "step 4).")


@pytest.fixture(params=AVAILABLE)
def explorer(request) -> Explorer:
    return get(request.param)()


def test_defaults_draw_without_error(explorer):
    assert isinstance(explorer, Explorer)
    assert explorer.last_error is None, explorer.last_error


def test_every_control_both_ends(explorer):
    figures_before = plt.get_fignums()
    figure = explorer.figure
    results = sweep(explorer, points=2)
    assert results, "the explorer has no controls"
    errors = [(r.name, r.value, r.error) for r in results if r.error is not None]
    assert not errors, f"controls that break the explorer: {errors}"
    assert explorer.figure is figure, "the explorer replaced its figure"
    assert plt.get_fignums() == figures_before, "the explorer registered pyplot figures"


def test_every_slider_both_ends_in_every_setting_of_the_switches(explorer):
    # sweep alone moves each slider with the switches at their defaults: 04's sliders were never
    # moved with the integrator off, nor 08's gains with another controller or the limits on
    errors = [(setting, r.name, r.value, r.error) for setting in discrete_settings(explorer)
              for r in sweep(explorer, setting=setting) if r.error is not None]
    assert not errors, f"settings in which a slider end breaks the explorer: {errors}"
    assert explorer.values == explorer.defaults


def test_moving_a_control_changes_the_picture(explorer):
    explorer.widget  # noqa: B018 -- build the widget so the image exists
    before = bytes(explorer.image.value)
    first_move = slider_moves(explorer, points=2)[0]
    explorer.set(**first_move)
    assert bytes(explorer.image.value) != before, f"moving {first_move} left the figure as it was"


# --------------------------------------------------- unstable settings stay readable (review)
# A pole slider at its unstable end: (notebook, control, value).
UNSTABLE_ENDS = [("02-regulator", "p1", 1.0), ("03-set-point-error", "p1", 1.0),
                 ("04-integral-action", "p3", 1.0), ("05-sinusoid-tracking", "p1", 1.0),
                 ("07-actuator-dynamics", "k_u", 0.2)]


@pytest.mark.parametrize("stem, name, value", UNSTABLE_ENDS)
def test_tick_labels_of_a_diverging_response_stay_inside_the_figure(stem, name, value):
    # The layout is computed once, at the defaults; before short_ticks, 04 at p3 = 1 wrote
    # "-400000" and the figure edge cut the minus signs.
    ex = get(stem)()
    ex.set(**{name: value})
    fig = ex.figure
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    for ax in fig.axes:
        for label in ax.get_yticklabels():
            if label.get_visible() and label.get_text():
                ext = label.get_window_extent(renderer)
                assert ext.x0 >= box.x0 - 1 and ext.x1 <= box.x1 + 1, (stem, label.get_text())
                shown = re.sub(r"^\$\\mathdefault\{(.*)\}\$$", r"\1", label.get_text())
                assert len(shown) <= 5, (stem, shown)           # "-1000" at most, then x10^k


@pytest.mark.parametrize("stem, name", [("03-set-point-error", "p1"),
                                        ("05-sinusoid-tracking", "p1")])
def test_unstable_settings_say_so_instead_of_nan(stem, name):
    ex = get(stem)()
    ex.set(**{name: 1.0})
    texts = [t.get_text() for ax in ex.figure.axes for t in ax.texts]
    texts += [ax.get_title(loc) for ax in ex.figure.axes for loc in ("left", "center")]
    assert any("none (unstable)" in t for t in texts), texts
    assert not any("nan" in t for t in texts), texts
    assert ex.banner.startswith("Warning: unstable")


def test_a_diverged_run_keeps_the_planned_time_axis_and_says_where_it_stopped():
    ex = get("05-sinusoid-tracking")(p1=1.0)
    assert ex.data["t"][-1] < 20.0                       # the run stopped early ...
    assert tuple(ex.figure.axes[0].get_xlim()) == (0.0, 25.0)   # ... the axis did not
    assert "diverged, the run stops at t = 14.3 s" in ex.banner


def test_a_diverged_arm_run_keeps_the_planned_time_axis():
    ex = get("08-two-link-tracking")(controller="computed torque PID", Kp=10.0, Kd=2.0, Ki=500.0)
    assert ex.data["result"].diverged and ex.data["result"].t[-1] < 4.0
    assert all(tuple(ax.get_xlim()) == (0.0, 5.0) for ax in ex.figure.axes)
    assert ex.banner.startswith("Warning: Diverged: the run stops at t = 2.84 s")


# ------------------------------------ axis labels stay put when the tick labels widen (review)
# The layout is made once, at the defaults; matplotlib then moved each y label left of its tick
# labels at every draw, so wider ones ("-4000", "-0.050", "-50000") pushed it off the figure or
# across the next panel's frame. (notebook, settings) from the visual review, and the defaults.
LABEL_SETTINGS = [
    ("01-controllability", {"T": 1.0}), ("01-controllability", {"k": 0.01, "T": 1.0}),
    ("02-regulator", {"p1": 0.0}), ("02-regulator", {"p1": 1.0}),
    ("03-set-point-error", {"p1": 1.0}), ("03-set-point-error", {"x_des": 0.0}),
    ("03-set-point-error", {"x_des": -5.0}), ("03-set-point-error", {"p1": 1.0, "x_des": -5.0}),
    ("03-set-point-error", {"p1": -0.1, "p2": -0.1}),
    ("04-integral-action", {"integrator": False, "p1": 1.0}),
    ("04-integral-action", {"integrator": False, "p2": 1.0}),
    ("04-integral-action", {"integrator": True, "p1": 1.0}),
    ("04-integral-action", {"integrator": True, "p2": 1.0}),
    ("04-integral-action", {"integrator": False, "p3": 1.0}),
] + [(stem, {}) for stem in AVAILABLE]


def _at_slider_positions(explorer, *, marks: bool = False):
    """Move each slider to its ends (and its marks), in every setting of the switches, one
    slider at a time, back to the defaults after each; yield (setting, name, value) there."""
    from ctrlnb.widgets import Slider

    for setting in [{}] + discrete_settings(explorer):
        for control in explorer.controls:
            if not isinstance(control, Slider):
                continue
            for value in {control.min, control.max, *(control.marks if marks else ())}:
                explorer.set(**setting, **{control.name: value})
                yield setting, control.name, value
            explorer.set(**explorer.defaults)


def test_labels_and_legends_stay_clear_at_every_slider_end_in_every_setting(explorer):
    # LABEL_SETTINGS keeps the review's positions; this covers every explorer, next term's too,
    # at each slider's ends in each setting of its switches, without a list to extend. Legends
    # too: a "best" legend had found no free place at some ends (04 with p1 = 1 covered the
    # load marker, d = -10 the grey loop; 08's PID with the limits on, a limit line), so those
    # legends now keep a band of their own (plotting.legend_band)
    problems = [(setting, name, value, p) for setting, name, value in _at_slider_positions(explorer)
                for p in layout_problems(explorer) + lines_under_legends(explorer)]
    assert not problems, problems


def test_labels_and_legends_stay_clear_with_every_slider_moved_at_once(explorer):
    # students move several sliders: a few seeded positions inside every slider's range at
    # once, in every setting (a scan of 25 such positions per setting found 03's "best" legend
    # over x_des at p1 = -1, p2 = -4.4, x_des = 1.4; it now keeps a band of its own)
    from ctrlnb.widgets import Slider

    rng = np.random.default_rng(560)
    sliders = [c for c in explorer.controls if isinstance(c, Slider)]
    problems = []
    for setting in [{}] + discrete_settings(explorer):
        for _ in range(3):
            values = {c.name: float(rng.uniform(c.min, c.max)) for c in sliders}
            explorer.set(**{**explorer.defaults, **setting, **values})
            problems += [(setting, values, p) for p in
                         layout_problems(explorer) + lines_under_legends(explorer)]
    explorer.set(**explorer.defaults)
    assert not problems, problems


def test_the_set_point_legend_that_best_could_not_place_is_clear():
    ex = get("03-set-point-error")()
    ex.set(p1=-1.0, p2=-4.4, x_des=1.4)
    assert lines_under_legends(ex) == []


def test_no_legend_covers_a_line_at_the_defaults_in_any_setting(explorer):
    covered = {}
    for setting in [{}] + discrete_settings(explorer):
        explorer.set(**{**explorer.defaults, **setting})
        if found := lines_under_legends(explorer):
            covered[str(setting)] = found
    explorer.set(**explorer.defaults)
    assert covered == {}


@pytest.mark.parametrize("stem, settings", LABEL_SETTINGS,
                         ids=[f"{s}-{v}" for s, v in LABEL_SETTINGS])
def test_axis_labels_and_titles_stay_inside_the_figure_and_their_own_panel(stem, settings):
    ex = get(stem)()
    ex.set(**settings)
    assert layout_problems(ex) == []


@pytest.mark.parametrize("stem", ["02-regulator", "03-set-point-error", "04-integral-action",
                                  "05-sinusoid-tracking"])
def test_design_pole_sliders_always_draw_their_poles_to_scale(stem):
    """Their pole sliders span at most 10x, inside the pole plot's 12x far-pole spread, so no
    pole a student places is ever moved to the edge of the view (07's fast actuator is)."""
    import itertools

    from ctrlnb.plotting import PolesArtist
    from ctrlnb.widgets import Slider

    ex = get(stem)()
    poles = [s for s in ex.controls if isinstance(s, Slider) and s.name.startswith("p")]
    arts = [a for a in ex.artists.values() if isinstance(a, PolesArtist)]
    assert poles and arts
    for ends in itertools.product(*[(s.min, s.max, -0.1) for s in poles]):
        ex.set(**dict(zip([s.name for s in poles], ends, strict=True)))
        assert not any(t.get_visible() for a in arts for t in a.far_labels), ends
    plt.close("all")


def test_a_fast_actuator_pole_goes_to_the_edge_with_its_value():
    from ctrlnb.plotting import PolesArtist

    ex = get("07-actuator-dynamics")()
    (art,) = [a for a in ex.artists.values() if isinstance(a, PolesArtist)]
    ex.set(k_u=10.0)                                   # -28.7 beside -1.8 ... -3: to scale
    assert not any(t.get_visible() for t in art.far_labels)
    ex.set(k_u=50.0)
    assert [t.get_text() for t in art.far_labels if t.get_visible()] == [
        "\N{LEFTWARDS ARROW} -165.25 (off scale)"]
    assert art.ax.get_xlim()[0] > -4
    plt.close("all")


def test_the_banner_never_cuts_its_verdict(explorer):
    """The banner is cut to one line; only where a diverged run stops may be cut, since the plot
    shows it: 04 with the integrator off at p2 = 1 had lost "the other loop (grey) is unstable
    too" after it, and 01 at k = 0 the end of its only sentence (banner audit)."""
    cut = []
    for setting, name, value in _at_slider_positions(explorer, marks=True):
        message, banner = explorer.message, explorer.banner
        essential = re.sub(r"; diverged, the run stops at t = [^;]*", "", message)
        if essential not in banner and banner != message:
            cut.append((setting, name, value, banner))
    assert not cut, cut


@pytest.mark.parametrize("stem", sorted(REGISTRY))
def test_start_values_given_in_order_name_the_controls(stem):
    # regulator.explorer(-2, -3) raised Python's "explorer() takes 0 positional arguments but
    # 2 were given" (the student walk-through): the message now names the call by name
    from ctrlnb.explorers import UnknownControlError
    from ctrlnb.widgets import Slider

    factory = get(stem)
    sliders = [c.name for c in factory().controls if isinstance(c, Slider)]
    topic = factory.__module__.rsplit(".", 1)[-1]
    names = [*sliders, "<control>", "<control>"][:2]       # (07 has one slider)
    named = ", ".join(f"{name}={v}" for name, v in zip(names, (-2, -3), strict=True))
    with pytest.raises(UnknownControlError, match=re.escape(
            f"{topic}.explorer() takes the controls' start values by name, not in order; got "
            f"-2, -3. Name each one, e.g. {topic}.explorer({named})")):
        factory(-2, -3)
    plt.close("all")


def test_an_arm_given_in_order_is_named_arm():
    from ctrlnb.arm import TwoLinkArm
    from ctrlnb.explorers import arm

    with pytest.raises(TypeError, match=re.escape("e.g. arm.explorer(arm=TwoLinkArm(...))")):
        arm.explorer(TwoLinkArm())


def test_a_value_in_order_is_given_the_control_it_belongs_to_or_none():
    # saturation.explorer('none') suggested saturation.explorer(name='none'): there is no
    # control 'name' ('none' is an option of 'method'), so the call it wrote failed in turn
    from ctrlnb.explorers import UnknownControlError, saturation, set_point

    with pytest.raises(UnknownControlError) as info:
        saturation.explorer("none")
    assert "saturation.explorer(method='none')" in str(info.value)
    with pytest.raises(UnknownControlError) as info:
        set_point.explorer([1, 0])
    assert "name=" not in str(info.value) and "<control>=[1, 0]" in str(info.value)
