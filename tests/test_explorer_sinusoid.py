"""The sinusoid-tracking explorer: the lecture's error amplitudes, feedforward, flags."""

import numpy as np
import pytest

from ctrlnb import simulate_feedback
from ctrlnb.explorers import sinusoid as ex_mod
from ctrlnb.explorers.sinusoid import compute, loop
from ctrlnb.widgets import sweep


def test_lecture_numbers():
    d = compute(2.0, -2.0, -3.0, -4.0, False, False)
    assert np.allclose(d["K"], [[3.0, 3.0]])
    assert d["predicted"] == pytest.approx(np.sqrt(17 / 104))
    assert d["simulated"] == pytest.approx(d["predicted"], rel=1e-6)
    di = compute(2.0, -2.0, -3.0, -4.0, True, False)
    assert np.allclose(di["K"], [[24.0, 23.0, 7.0]])
    s = 2j                                   # |G_e(2j)| = |s (s^2+2s+3) / (s+2)(s+3)(s+4)|
    expected = abs(s * (s**2 + 2 * s + 3) / ((s + 2) * (s + 3) * (s + 4)))
    assert di["predicted"] == pytest.approx(expected)
    assert di["simulated"] == pytest.approx(di["predicted"], rel=1e-6)
    assert "warning" not in d and "warning" not in di


@pytest.mark.parametrize("integrator", [False, True])
def test_fast_response_equals_simulate_feedback(integrator):
    L = loop(1.3, integrator, True)
    d = compute(1.3, -1.5, -2.5, -5.0, integrator, True)
    res = simulate_feedback(L["A"], L["B"], d["K"], L["x0"], d["t"], x_ref=L["x_ref"],
                            u_ff=L["u_ff"], disturbance=L["disturbance"], E=L["E"])
    i1 = 1 if integrator else 0
    assert np.allclose(d["x1"][:, 0], res.x[:, i1], atol=1e-9)
    assert np.allclose(d["u"], res.u, atol=1e-8)


@pytest.mark.parametrize("integrator", [False, True])
def test_feedforward_removes_the_error(integrator):
    d = compute(3.0, -2.0, -3.0, -4.0, integrator, True)
    assert d["predicted"] < 1e-10 and d["simulated"] < 1e-6


def test_integrator_helps_at_every_frequency_and_fully_at_zero():
    for w in (0.2, 1.0, 2.0, 5.0):
        plain = compute(w, -2.0, -3.0, -4.0, False, False)["predicted"]
        integ = compute(w, -2.0, -3.0, -4.0, True, False)["predicted"]
        assert integ < plain    # |G_e,I| = |G_e| |jw / (jw + 4)|
    assert compute(0.2, -2.0, -3.0, -4.0, True, False)["predicted"] < 0.03


def test_low_frequency_error_is_still_measured():
    # at omega = 0.2 three periods (94 s) do not fit in 25 s: the fit uses the second half
    for integrator in (False, True):
        d = compute(0.2, -2.0, -3.0, -4.0, integrator, False)
        assert d["simulated"] == pytest.approx(d["predicted"], rel=1e-6)


def test_unstable_poles_are_flagged():
    d = compute(2.0, 0.5, -3.0, -4.0, False, False)
    assert "warning" in d and np.isnan(d["simulated"])


def test_explorer_set_and_sweep():
    ex = ex_mod.explorer()
    assert ex.last_error is None and ex.data["predicted"] == pytest.approx(0.4043, abs=1e-4)
    ex.set(integrator=True, p3=-6.0)
    assert ex.data["poles"].size == 3 and ex.last_error is None
    ex.set(p1=1.0)
    assert ex.banner.startswith("Warning")
    assert all(err is None for _name, _value, err in sweep(ex_mod.explorer()))


def test_explorer_overrides():
    ex = ex_mod.explorer(omega=4.0, feedforward=True)
    assert ex.values["omega"] == 4.0 and ex.data["predicted"] < 1e-10
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(k=1.0)


def test_slow_poles_say_the_simulation_has_not_settled():
    # p1 = -0.1: e^(-0.1 * 12.5) = 0.29 of the transient is left when the fit window opens,
    # and the fit read 4.7090 against the predicted 4.4428
    d = compute(0.2, -0.1, -3.0, -4.0, False, False)
    assert not d["settled"] and abs(d["simulated"] - d["predicted"]) > 1e-3
    assert "not settled by t = 25 s" in d["text"]
    assert f"{d['simulated']:.4f}" not in d["text"]
    d = compute(0.2, -2.0, -3.0, -4.0, False, False)                # the default poles
    assert d["settled"] and f"simulated {d['simulated']:.4f}" in d["text"]


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_the_fit_never_opens_before_half_the_run():
    # at omega = 0.2 three periods (94 s) do not fit in 25 s: the window opens at t = 12.5,
    # where a pole at -0.6 has decayed to e^-7.5 = 5.5e-4 < 1e-3 (at t = 25/3 it had not)
    assert np.exp(-0.6 * 12.5) < 1e-3 < np.exp(-0.6 * 25 / 3)
    d = compute(0.2, -0.6, -3.0, -4.0, False, False)
    assert d["settled"] and f"simulated {d['simulated']:.4f}" in d["text"]


def test_the_readout_gives_the_lecture_amplitudes_to_four_decimals():
    # the notes' 0.4043 (no integrator) and 0.1808 (integrator), predicted and simulated
    assert "predicted 0.4043, simulated 0.4043" in compute(2.0, -2.0, -3.0, -4.0, False,
                                                           False)["text"]
    assert "predicted 0.1808, simulated 0.1808" in compute(2.0, -2.0, -3.0, -4.0, True,
                                                           False)["text"]


@pytest.mark.parametrize("args", [(3.0, -0.4, -0.4, -0.4, True, True),
                                  (2.0, -0.5, -0.5, -0.5, True, True),
                                  (0.2, -0.6, -0.6, -0.6, True, False)])
def test_a_repeated_slow_pole_is_not_read_as_settled(args):
    # an audit's finding: exp(-0.4 * 18.7) = 6e-4 passed the settled test, but a triple pole's
    # t^2 e^(-0.4 t) still held 2 % of the transient, and the readout showed "predicted
    # 0.0000, simulated 0.0077" with the feedforward that removes the error
    d = compute(*args)
    assert not d["settled"] and "not settled by t = 25 s" in d["text"]


def test_distinct_fast_poles_still_show_the_fit():
    d = compute(2.0, -2.0, -3.0, -4.0, True, False)
    assert d["settled"] and d["text"].endswith(f"simulated {d['simulated']:.4f}")
    assert d["simulated"] == pytest.approx(d["predicted"], abs=1e-3)
