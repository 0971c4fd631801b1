"""The actuator-dynamics explorer: the lecture's K_u = 5 design, slow actuators, feedforward."""

import numpy as np
import pytest

from ctrlnb import simulate_feedback
from ctrlnb.examples import smd_with_integrator_and_actuator
from ctrlnb.explorers import actuator as ex_mod
from ctrlnb.explorers.actuator import compute, gain, reference_matrices
from ctrlnb.references import Sinusoid, stack
from ctrlnb.widgets import sweep


def test_lecture_design():
    d = compute(5.0, "lecture", "u_ss")
    assert np.allclose(d["K"], [[48.0, 46.6, 15.8, 2.4]])
    assert np.allclose(np.sort(d["poles"].real), [-10, -4, -3, -2])
    assert d["predicted"] == pytest.approx(0.0955, abs=1e-4)
    assert d["simulated"] == pytest.approx(d["predicted"], rel=1e-3)
    assert compute(5.0, "lecture", "none")["predicted"] == pytest.approx(0.3035, abs=1e-4)
    assert "warning" not in d


def test_response_equals_simulate_feedback():
    k_u = 2.5
    A, B = smd_with_integrator_and_actuator(k_u)
    d = compute(k_u, "replace", "exact")
    r = Sinusoid(omega=2.0)
    u_ss = r.diff(2) + 2 * r.diff() + 3 * r
    res = simulate_feedback(A, B, d["K"], np.zeros(4), d["t"], x_ref=stack(0.0, r, r.diff(), u_ss),
                            u_ff=u_ss + u_ss.diff() * (1 / k_u), disturbance=r,
                            E=[[-1.0], [0.0], [0.0], [0.0]])
    assert np.allclose(d["x1"][:, 0], res.x[:, 1], atol=1e-8)
    assert np.allclose(d["u"][:, 0], res.u[:, 0], atol=1e-7)          # commanded
    assert np.allclose(d["u"][:, 1], res.x[:, 3], atol=1e-8)          # actual (the state)


@pytest.mark.parametrize("k_u", [0.3, 5.0, 40.0])
@pytest.mark.parametrize("design", ["lecture", "replace"])
def test_exact_feedforward_removes_the_error(k_u, design):
    assert compute(k_u, design, "exact")["predicted"] < 1e-9


def test_replaced_gain_puts_the_poles_back():
    for k_u in (0.5, 20.0):
        d = compute(k_u, "replace", "u_ss")
        assert np.allclose(np.sort(d["poles"].real), [-10, -4, -3, -2])
        assert np.allclose(d["poles"].imag, 0)
    assert np.allclose(gain(0.5, "replace"), [[480.0, 466.0, 158.0, 33.0]])


def test_slow_actuator_flags():
    d = compute(0.5, "lecture", "u_ss")
    assert d["damping"] == pytest.approx(0.143, abs=1e-3) and "lightly damped" in d["warning"]
    bad = compute(0.5, "ignore", "u_ss")
    assert np.max(bad["poles"].real) > 0 and bad["warning"].startswith("unstable")


def test_reference_matrices_and_errors():
    M, F = reference_matrices(4.0, "exact")
    assert M[3].tolist() == [3.0, 2.0, 1.0, 0.0]
    assert np.allclose(F, [[3.0, 2.75, 1.5, 0.25]])
    assert reference_matrices(4.0, "none")[0][3].tolist() == [0.0] * 4
    with pytest.raises(ValueError, match="feedforward"):
        reference_matrices(4.0, "ideal")
    with pytest.raises(ValueError, match="design"):
        gain(4.0, "optimal")


def test_explorer_set_and_sweep():
    ex = ex_mod.explorer()
    assert ex.last_error is None
    ex.set(k_u=0.5)
    assert ex.banner.startswith("Warning: lightly damped")
    ex.set(design="replace")
    assert ex.banner == "" and ex.last_error is None
    assert all(err is None for _name, _value, err in sweep(ex_mod.explorer()))
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(omega=3.0)


@pytest.mark.parametrize("design, feedforward", [("lecture", "exact"), ("lecture", "u_ss"),
                                                 ("ignore", "none")])
def test_an_unsettled_fit_says_so_instead_of_a_misleading_amplitude(design, feedforward):
    # K_u = 0.2: the slowest pole (Re = -0.18, or -0.1) still holds e^(Re 10.6) > 1e-3 of the
    # transient when the fit window opens, so the fitted amplitude is not the steady state's
    # (the review saw "predicted 0.0000, simulated 0.0899")
    d = compute(0.2, design, feedforward)
    assert not d["settled"]
    assert abs(d["simulated"] - d["predicted"]) > 1e-3            # the fit is off indeed
    assert "not settled by t = 20 s" in d["text"]
    assert f"{d['simulated']:.4f}" not in d["text"]


@pytest.mark.parametrize("k_u, design", [(5.0, "lecture"), (0.2, "replace"), (50.0, "ignore")])
def test_a_settled_fit_shows_the_simulated_amplitude(k_u, design):
    d = compute(k_u, design, "u_ss")
    assert d["settled"] and "not settled" not in d["text"]
    assert f"simulated {d['simulated']:.4f}" in d["text"]
    assert d["simulated"] == pytest.approx(d["predicted"], rel=1e-3)


def test_a_pair_exactly_on_the_imaginary_axis_is_named_so():
    """Ignoring the actuator, Routh puts the loop on the imaginary axis at K_u = 10/21 and 3/5
    exactly; the banner had read 'a closed-loop pole at Re = +5.55e-17' (newcomer review)."""
    from ctrlnb.explorers.actuator import compute

    for k_u, pair in ((0.6, "2.449"), (10 / 21, "2.236")):
        warning = compute(k_u, "ignore", "u_ss")["warning"]
        assert warning.startswith(f"on the stability boundary: a closed-loop pair at ±{pair}i")
        assert "e-1" not in warning
    assert compute(0.5, "ignore", "u_ss")["warning"].startswith(
        "unstable: a closed-loop pole at Re = +0.00122")


def test_the_readout_never_shows_minus_zero_damping_or_unstable_twice():
    from ctrlnb.explorers.actuator import compute

    just_across = compute(0.5, "ignore", "u_ss")["text"]
    assert just_across == "|e|: none (unstable)\nmin damping -0.0005   K = [24, 23, 7, 0]"
    assert "min damping 0.00 " in compute(0.6, "ignore", "u_ss")["text"]     # on the axis


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_the_lightly_damped_banner_gives_the_slowest_decay_rate():
    # K_u = 0.5 with the lecture's gain: stable (all Re < 0) but lightly damped
    d = compute(0.5, "lecture", "u_ss")
    re_max = float(np.max(d["poles"].real))
    assert re_max < 0
    assert f"(slowest decay Re = {re_max:.3g})" in d["warning"]


@pytest.mark.parametrize("k_u, design", [(0.7, "lecture"), (3.4, "ignore")])
def test_a_damping_ratio_just_below_the_flag_does_not_read_as_the_flag(k_u, design):
    # 0.197 was shown "0.20 < 0.2" in the banner and "min damping 0.20" in the text
    d = compute(k_u, design, "u_ss")
    assert 0.195 < d["damping"] < 0.2
    shown = f"{d['damping']:.3f}"
    assert f"damping ratio {shown} < 0.2" in d["warning"] and f"min damping {shown}" in d["text"]
    assert "0.20 <" not in d["warning"]


def test_the_damping_text_adds_a_decimal_only_next_to_the_flag():
    from ctrlnb.explorers.actuator import _damping_text
    assert _damping_text(0.2) == "0.20" and _damping_text(0.15) == "0.15"
    assert _damping_text(0.197) == "0.197" and _damping_text(0.2049) == "0.205"
    assert _damping_text(0.1996) == "0.1996" and _damping_text(0.19996) == "0.19996"
    assert _damping_text(0.0004) == "0.0004" and _damping_text(0.0) == "0.00"
    assert _damping_text(0.19999999999999998) == "0.20"          # on the flag, up to rounding
    assert _damping_text(0.2 + 1e-12) == "0.20"
