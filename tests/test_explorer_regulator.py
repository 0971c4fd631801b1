"""The regulator explorer's numbers: K = [6, 5] for the lecture's poles, and the response."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb.explorers import regulator as ex_mod
from ctrlnb.explorers.regulator import compute, design_poles


def test_default_poles_give_the_lecture_gain():
    d = compute("real", -2.0, -3.0, 0.7, 3.0)
    assert np.allclose(d["K"], [[6.0, 5.0]])
    assert np.allclose(np.sort(d["poles"].real), [-3.0, -2.0])
    assert d["title"] == r"$\lambda_A$ are -3 and -2"
    assert "warning" not in d


def test_response_matches_the_closed_form():
    d = compute("real", -2.0, -3.0, 0.7, 3.0)
    t = d["t"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(8.0)
    assert np.allclose(d["x"][:, 0], 3 * np.exp(-2 * t) - 2 * np.exp(-3 * t), atol=1e-9)
    assert np.allclose(d["x"][:, 1], -6 * np.exp(-2 * t) + 6 * np.exp(-3 * t), atol=1e-9)
    # u = -K x: the peak effort is at t = 0, |u(0)| = K[0] * x1(0) = 6
    assert d["peak_u"] == pytest.approx(6.0)
    assert np.allclose(d["u"][:, 0], -(d["x"] @ d["K"].T)[:, 0])


def test_faster_poles_cost_more_effort():
    slow = compute("real", -1.0, -1.5, 0.7, 3.0)["peak_u"]
    lecture = compute("real", -2.0, -3.0, 0.7, 3.0)["peak_u"]
    fast = compute("real", -6.0, -8.0, 0.7, 3.0)["peak_u"]
    assert slow < lecture < fast
    assert fast == pytest.approx(48.0)          # K[0] = p1 p2


def test_complex_parametrisation():
    p = design_poles("complex", 0.0, 0.0, 0.6, 5.0)
    assert np.allclose(p, [-3 + 4j, -3 - 4j])
    d = compute("complex", 0.0, 0.0, 0.6, 5.0)
    assert np.allclose(d["K"], [[25.0, 6.0]])            # [wn^2, 2 zeta wn]
    assert np.allclose(np.sort_complex(d["poles"]), np.sort_complex(p))
    # zeta >= 1: a real pair with the same product and sum
    q = design_poles("complex", 0.0, 0.0, 1.25, 2.0)
    assert np.isrealobj(q) and np.allclose(sorted(q), [-4.0, -1.0])
    assert np.allclose(design_poles("complex", 0, 0, 1.0, 2.0), [-2.0, -2.0])


def test_unstable_and_undamped_choices_are_flagged():
    assert "unstable" in compute("real", 1.0, -3.0, 0.7, 3.0)["warning"]
    assert compute("complex", 0.0, 0.0, 0.0, 2.0)["warning"] == (
        "on the stability boundary: a closed-loop pair at ±2i (zeta = 0): it oscillates forever")
    assert "does not decay" in compute("real", 0.0, -3.0, 0.7, 3.0)["warning"]
    with pytest.raises(ValueError, match="parametrisation"):
        design_poles("polar", -1, -2, 0.5, 1.0)


def test_explorer_set_and_banner():
    ex = ex_mod.explorer()
    assert ex.last_error is None and np.allclose(ex.data["K"], [[6.0, 5.0]])
    ex.set(parametrisation="complex", zeta=0.5, wn=2.0)
    assert np.allclose(ex.data["K"], [[4.0, 2.0]])
    ex.set(parametrisation="real", p1=1.0)
    assert ex.banner.startswith("Warning: unstable")
    ex.set(p1=-3.0, p2=-3.0)                     # a repeated pole works (Ackermann)
    assert ex.last_error is None and np.allclose(ex.data["K"], [[9.0, 6.0]])


def test_explorer_overrides():
    ex = ex_mod.explorer(p1=-1.0, p2=-4.0)
    assert np.allclose(ex.data["K"], [[4.0, 5.0]])
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(x0=[1, 0])


@settings(max_examples=25, derandomize=True, deadline=None)
@given(st.floats(-8.0, -0.1), st.floats(-8.0, -0.1))
def test_any_real_poles_are_placed_and_the_effort_starts_at_p1_p2(q1, q2):
    d = compute("real", q1, q2, 0.7, 3.0)
    assert np.allclose(np.sort(d["poles"].real), np.sort([q1, q2]), atol=1e-6)
    assert np.allclose(d["K"], [[q1 * q2, -(q1 + q2)]])
    assert abs(d["u"][0, 0]) == pytest.approx(q1 * q2)        # u(0) = -K x0, x0 = [1, 0]
    assert d["peak_u"] >= q1 * q2 - 1e-9


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

@pytest.mark.parametrize("q1, q2", [(-2.0, -3.0), (-1.0, -4.0), (-6.0, -8.0), (-0.5, -7.5)])
def test_the_effort_readout_shows_both_gains(q1, q2):
    # the double integrator's K = [p1 p2, -(p1 + p2)]: the lecture's [6, 5]
    d = compute("real", q1, q2, 0.7, 3.0)
    assert d["effort"].endswith(f"K = [{q1 * q2:.3g}, {-(q1 + q2):.3g}]")


def test_a_complex_pair_is_titled_to_two_decimals():
    # zeta = 0.5, w_n = 2: -1 +- j 2 sqrt(1 - 0.25) = -1 +- 1.7321j, titled -1+1.73i
    d = compute("complex", 0.0, 0.0, 0.5, 2.0)
    assert "-1+1.73i" in d["title"] and "-1-1.73i" in d["title"]
    assert d["title"].startswith(r"$\lambda_A$ are ")
