"""The set-point explorer's numbers: K = [3, 3], e_ss = [-2, 0], the formula -3 x_des/(p1 p2)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb.explorers import set_point as ex_mod
from ctrlnb.explorers.set_point import compute
from ctrlnb.widgets import sweep

POLE = st.floats(-8.0, -0.5, allow_nan=False)
SET_POINT = st.floats(-5.0, 5.0, allow_nan=False)


def test_lecture_defaults_settle_at_half_the_set_point():
    d = compute(-2.0, -3.0, 4.0)
    assert np.allclose(d["K"], [[3.0, 3.0]])
    assert np.allclose(d["e_ss"], [-2.0, 0.0])
    assert np.allclose(d["refs"], [4.0, 2.0])                # x_des and x_des + e1_ss
    assert d["t"][0] == 0.0 and d["t"][-1] == pytest.approx(5.0)
    assert d["x"][-1, 0] == pytest.approx(2.0, abs=1e-3)     # the lecture's plot at t = 5
    assert d["title"] == r"$\lambda_A$ are -3 and -2"
    assert "warning" not in d


def test_response_matches_the_closed_form():
    # e = x1 - 4 obeys e'' + 5 e' + 6 e = -12 from e(0) = -4: x1 = 2 - 6 e^-2t + 4 e^-3t
    d = compute(-2.0, -3.0, 4.0)
    t = d["t"]
    assert np.allclose(d["x"][:, 0], 2 - 6 * np.exp(-2 * t) + 4 * np.exp(-3 * t), atol=1e-9)
    # u = -K (x - x_des): u(0) = k1 x_des = 12, u(oo) = 3 x1_ss = 6 (holds the spring)
    assert d["u"][0, 0] == pytest.approx(12.0)
    assert np.allclose(d["u"][:, 0], -((d["x"] - [4.0, 0.0]) @ d["K"].T)[:, 0])


@settings(max_examples=40, deadline=None, derandomize=True)
@given(p1=POLE, p2=POLE, x_des=SET_POINT)
def test_error_is_minus_three_x_des_over_the_pole_product(p1, p2, x_des):
    d = compute(p1, p2, x_des)
    assert d["e_ss"][0] == pytest.approx(-3 * x_des / (p1 * p2), rel=1e-8, abs=1e-10)
    assert d["e_ss"][1] == pytest.approx(0.0, abs=1e-10)
    assert np.allclose(np.sort(d["poles"].real), np.sort([p1, p2]), atol=1e-6)
    # the error only depends on k1 = p1 p2 - 3, never on the damping gain k2
    assert d["K"][0, 0] == pytest.approx(p1 * p2 - 3, rel=1e-9, abs=1e-9)


def test_simulation_settles_on_the_formula_for_fast_poles():
    d = compute(-5.0, -6.0, -3.0)                           # settled well before t = 5
    assert d["x"][-1, 0] == pytest.approx(d["refs"][1], abs=1e-8)
    assert d["x"][-1, 0] == pytest.approx(-3.0 - 3 * -3.0 / 30.0, abs=1e-8)


def test_larger_gains_shrink_but_never_remove_the_error():
    errors = [abs(compute(-2.0 * c, -3.0 * c, 4.0)["e_ss"][0]) for c in (1, 1.5, 2, 3, 4)]
    assert all(a > b > 0 for a, b in zip(errors[:-1], errors[1:], strict=True))
    assert errors[0] == pytest.approx(2.0) and errors[2] == pytest.approx(0.5)   # 2 / c^2


def test_zero_set_point_has_zero_error():
    d = compute(-2.0, -3.0, 0.0)
    assert np.allclose(d["e_ss"], 0.0) and np.allclose(d["x"], 0.0)


def test_unstable_or_marginal_poles_are_flagged_and_no_error_is_predicted():
    d = compute(1.0, -3.0, 4.0)
    assert d["warning"].startswith("unstable") and np.all(np.isnan(d["e_ss"]))
    d = compute(0.0, -3.0, 4.0)
    assert d["warning"].startswith("on the stability boundary: a closed-loop pole at 0")
    assert np.all(np.isnan(d["e_ss"]))


def test_explorer_overlays_the_formula():
    ex = ex_mod.explorer()
    assert ex.last_error is None and np.allclose(ex.data["e_ss"], [-2.0, 0.0])
    assert np.allclose(ex.artists["references"][1].get_ydata(), 2.0)   # dashed x_des + e_ss
    ex.set(p1=-4.0, p2=-6.0, x_des=2.0)
    assert ex.last_error is None
    assert np.allclose(ex.artists["references"][1].get_ydata(), 2.0 - 0.25)
    assert np.allclose(ex.artists["states"][0].get_ydata(), ex.data["x"][:, 0])
    assert "K = [21, 8]" in ex.artists["text"].get_text()
    ex.set(p1=1.0)
    assert ex.banner.startswith("Warning: unstable") and ex.last_error is None


def test_explorer_overrides_and_sweep():
    ex = ex_mod.explorer(p1=-1.0, x_des=-2.0)
    assert ex.values == {"p1": -1.0, "p2": -3.0, "x_des": -2.0}
    assert ex.data["e_ss"][0] == pytest.approx(2.0)        # -3 * -2 / 3
    assert all(err is None for _name, _value, err in sweep(ex, points=3))
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(k1=3.0)


@pytest.mark.parametrize("values", [{"x_des": -5.0}, {"p1": -8.0, "p2": -8.0, "x_des": -5.0},
                                    {"x_des": 5.0}, {"p1": 1.0}])
def test_the_legend_and_the_numbers_keep_off_the_curves(values):
    # the legend sat at the lower right, where x1, x_des and x_des + e_ss meet for x_des < 0;
    # the numbers ran out of the control panel in one long box over the curve (p1 = 1)
    ex = ex_mod.explorer()
    ex.set(**values)
    renderer = ex.figure.canvas.get_renderer()
    ax = ex.artists["ax_states"]
    box = ax.get_legend().get_window_extent(renderer)
    for line in ax.lines:
        points = ax.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
        inside = ((points[:, 0] > box.x0) & (points[:, 0] < box.x1)
                  & (points[:, 1] > box.y0) & (points[:, 1] < box.y1))
        assert inside.sum() <= 2, (line.get_label(), int(inside.sum()))
    ax_u = ex.artists["ax_control"]
    assert ex.artists["text"] is ax_u._left_title and not ax_u.texts
    title = ex.artists["text"].get_window_extent(renderer)
    assert title.y0 >= ax_u.get_window_extent(renderer).y1 - 1           # above the panel
    assert title.y1 <= ax.get_window_extent(renderer).y0 + 1             # below the states


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

@pytest.mark.parametrize("p1, p2, x_des", [(-5.0, -6.0, -3.0), (-4.0, -6.0, 2.0)])
def test_the_readout_puts_the_simulated_error_beside_the_formula(p1, p2, x_des):
    # for poles this fast x1 has settled by t = 5: the simulated x1(5) - x_des and the
    # formula -3 x_des / (p1 p2) read the same
    e1 = -3 * x_des / (p1 * p2)
    simulated, formula = compute(p1, p2, x_des)["text"].split("\n")
    assert simulated.endswith(f"simulated x1(5) - x_des = {e1:.3g}")
    assert formula.endswith(f"= {e1:.3g}")
