"""The actuator-saturation explorer: windup, anti-windup and the unreachable set point."""

import numpy as np
import pytest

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
