"""The actuator-saturation explorer: windup, anti-windup and the unreachable set point."""

import re

import numpy as np
import pytest
from matplotlib.figure import Figure

from ctrlnb.explorers import saturation as ex_mod
from ctrlnb.explorers.saturation import compute
from ctrlnb.widgets import sweep


def test_lecture_gain_and_limit():
    d = compute(10.0, 2.0, "none")
    assert np.allclose(d["K"], [[24.0, 23.0, 7.0]])
    assert np.all(np.abs(d["u"][:, 1]) <= 10.0 + 1e-12)                # actual
    assert d["u"][0, 0] == pytest.approx(46.0)                          # commanded 23 x_des
    assert d["x1"][-1, 0] == pytest.approx(2.0, abs=1e-3)
    assert "warning" not in d


def test_anti_windup_cuts_the_overshoot():
    over = {m: compute(10.0, 2.0, m)["metrics"].overshoot
            for m in ("none", "conditional", "back-calculation")}
    assert over["none"] > 30 > 5 > over["conditional"] > over["back-calculation"]


def test_unreachable_set_point_is_flagged_and_stalls():
    d = compute(10.0, 4.0, "none")
    assert "needs u = 3 x_des = 12" in d["warning"]
    assert d["x1"][-1, 0] == pytest.approx(10 / 3, abs=1e-3)
    assert d["e_I"][-1] < -10                                           # wound up
    assert compute(10.0, 4.0, "conditional")["e_I"][-1] > -1


def test_large_limit_is_the_linear_design():
    d = compute(50.0, 2.0, "none")                                       # u(0) = 46 < 50
    assert np.allclose(d["u"][:, 0], d["u"][:, 1])
    assert d["metrics"].overshoot == pytest.approx(16.05, abs=0.05)


def test_explorer_set_and_sweep():
    ex = ex_mod.explorer()
    assert ex.last_error is None
    ex.set(method="back-calculation", limit=4.0, x_des=1.0)
    assert ex.last_error is None and ex.data["metrics"].overshoot < 10
    assert all(err is None for _name, _value, err in sweep(ex_mod.explorer()))
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(poles=[-1, -2, -3])


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_set_point_that_needs_exactly_the_limit_is_not_flagged():
    # u_ss = 3 x_des = 6 = limit can be held; only u_ss > limit cannot (both on the grid)
    assert "needs u" not in compute(6.0, 2.0, "back-calculation").get("warning", "")
    assert "needs u = 3 x_des = 6.3" in compute(6.0, 2.1, "back-calculation")["warning"]


def test_the_warning_names_the_value_where_x1_stalls():
    # at full actuator u = limit the spring holds x1 = limit / 3 (x1'' + 2x1' + 3x1 = u)
    d = compute(10.0, 4.0, "none")
    stall = float(re.search(r"x1 stalls at ([\d.]+)", d["warning"])[1])
    assert stall == pytest.approx(10.0 / 3.0, abs=5e-3)
    assert d["x1"][-1, 0] == pytest.approx(stall, abs=5e-3)


def test_the_readout_gives_the_overshoot_in_percent():
    # the linear design (u(0) = 46 < 50) overshoots by 16.05 % of x_des
    d = compute(50.0, 2.0, "none")
    shown = float(re.search(r"overshoot ([\d.]+) %", d["text"])[1])
    assert shown == pytest.approx(100 * (np.max(d["x1"]) - 2.0) / 2.0, abs=0.06)
    assert shown == pytest.approx(16.05, abs=0.06)


def test_each_limit_line_is_drawn_at_the_bound_it_marks():
    # a commanded u beyond -limit too (not reached on the sliders' ranges, where u_cmd
    # stays above -limit): each dotted line sits on its own bound
    art = ex_mod._setup(Figure())
    d = compute(10.0, 2.0, "none")
    d["u"] = d["u"].copy()
    d["u"][5:10, 0] = -12.0
    ex_mod._update(art, d)
    assert sorted(line.get_ydata()[0] for line in art["limits"] if line.get_visible()) == [
        -10.0, 10.0]


# From a review of the explorers' numbers against independent computations

def test_the_warning_does_not_say_x1_never_passes_the_value_where_it_stalls():
    # x1 stalls at limit / 3, but on the way it overshoots it (x'' + 2x' + 3x = limit from
    # rest peaks 11 % above its steady state: 3.69 for limit 10, the notebook's "peaks near
    # 3.7 and stalls at 3.33"), with every method; "x1 cannot get past 3.33" was false
    for method in ("none", "conditional", "back-calculation"):
        d = compute(10.0, 4.0, method)
        assert "x1 stalls at 3.33" in d["warning"], d["warning"]
        assert np.max(d["x1"]) > 3.6                             # past 3.33 on the plot
        assert d["x1"][-1, 0] == pytest.approx(10.0 / 3.0, abs=1e-3)
    below = compute(10.0, -4.0, "none")                 # a set point below zero stalls below
    assert "x1 stalls at -3.33" in below["warning"], below["warning"]
    assert below["x1"][-1, 0] == pytest.approx(-10.0 / 3.0, abs=1e-3)
