"""The integral-action explorer's numbers: K = [24, 23, 7], zero final error even under a load."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb.explorers import integral as ex_mod
from ctrlnb.explorers.integral import T_DISTURBANCE, X_DES, compute, proportional_error
from ctrlnb.plotting import legend_band
from ctrlnb.widgets import sweep

POLE = st.floats(-6.0, -1.5, allow_nan=False)
LOAD = st.floats(-10.0, 10.0, allow_nan=False)


def test_lecture_poles_give_the_lecture_gains():
    d = compute(-2.0, -3.0, -4.0, 0.0, True)
    assert np.allclose(d["K_I"], [[24.0, 23.0, 7.0]])
    assert np.allclose(d["K_P"], [[3.0, 3.0]])               # notebook 03's loop
    assert np.allclose(d["poles"].real, [-4.0, -3.0, -2.0]) and np.allclose(d["poles"].imag, 0)
    assert d["title"] == r"$\lambda_A$ are -4, -3 and -2"
    assert "warning" not in d


def test_augmented_matrices_are_the_notes():
    assert np.allclose(ex_mod._A_AUG, [[0, 1, 0], [0, 0, 1], [0, -3, -2]])
    assert np.allclose(ex_mod._B_AUG.ravel(), [0, 0, 1])
    assert np.allclose(ex_mod._B_REF.ravel(), [-1, 0, 0])   # e_I' = x1 - x_des


@pytest.mark.parametrize("load", [-10.0, -3.0, 0.0, 5.0, 10.0])
def test_integrator_removes_the_error_also_under_a_load(load):
    d = compute(-2.0, -3.0, -4.0, load, True)
    assert abs(d["final_error"]["integrator"]) < 1e-4
    # without the integrator the error persists: -(A - BK)^-1 (A x_des + B d), here -(12 - d)/6
    assert d["final_error"]["proportional"] == pytest.approx(-(12.0 - load) / 6.0, abs=1e-4)
    assert d["predicted_error"] == pytest.approx(-(12.0 - load) / 6.0, rel=1e-12)


def test_before_the_load_the_lecture_response():
    d = compute(-2.0, -3.0, -4.0, 5.0, True)
    before = d["t"] <= T_DISTURBANCE
    assert d["t"][0] == 0.0 and d["t"][-1] == pytest.approx(2 * T_DISTURBANCE)
    assert np.all(np.diff(d["t"]) > 0)
    assert d["x"][0] == 0.0 and d["u"][0, 0] == pytest.approx(23.0 * X_DES)   # u(0) = k1 x_des
    assert d["x"][before][-1] == pytest.approx(X_DES, abs=1e-3)
    assert d["refs"][before, 1][-1] == pytest.approx(X_DES / 2, abs=1e-4)      # P-loop: half


@settings(max_examples=30, deadline=None, derandomize=True)
@given(p1=POLE, p2=POLE, p3=POLE, load=LOAD)
def test_zero_final_error_for_any_stable_poles(p1, p2, p3, load):
    d = compute(p1, p2, p3, load, True)
    assert "warning" not in d
    scale = 1.0 + abs(load) + X_DES
    assert abs(d["final_error"]["integrator"]) < 1e-2 * scale
    assert d["final_error"]["proportional"] == pytest.approx(
        proportional_error(d["K_P"], load)[0], abs=1e-2 * scale)
    assert np.allclose(np.sort(d["poles"].real), np.sort([p1, p2, p3]), atol=1e-4)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(kI=st.floats(-20, 300), k1=st.floats(-10, 60), k2=st.floats(-10, 30))
def test_characteristic_polynomial_and_routh_hurwitz(kI, k1, k2):
    A_cl = ex_mod._A_AUG - ex_mod._B_AUG @ np.array([[kI, k1, k2]])
    assert np.allclose(np.poly(A_cl), [1.0, 2 + k2, 3 + k1, kI], rtol=1e-7, atol=1e-6)
    margin = min(abs(2 + k2), abs(kI), abs((2 + k2) * (3 + k1) - kI))
    if margin > 1e-3:          # away from the boundary, where rounding decides
        routh = (2 + k2 > 0) and (kI > 0) and ((2 + k2) * (3 + k1) > kI)
        assert routh == bool(np.all(np.linalg.eigvals(A_cl).real < 0))


def test_toggle_swaps_the_drawn_loop():
    on, off = compute(-2.0, -3.0, -4.0, -3.0, True), compute(-2.0, -3.0, -4.0, -3.0, False)
    assert np.allclose(on["x"], off["refs"][:, 1]) and np.allclose(off["x"], on["refs"][:, 1])
    assert np.allclose(on["u"][:, ::-1], off["u"])
    assert np.allclose(off["poles"].real, [-3.0, -2.0])
    assert "p3 unused" in off["text"]


def test_unstable_choices_are_flagged():
    assert compute(-2.0, -3.0, 0.5, 0.0, True)["warning"].startswith("unstable with integrator")
    d = compute(0.5, -3.0, -4.0, 0.0, False)
    assert d["warning"].startswith("unstable without integrator")
    assert np.isnan(d["predicted_error"])
    assert np.isfinite(compute(1.0, 1.0, 1.0, 10.0, True)["x"][0])        # no exception


def test_explorer_defaults_set_and_sweep():
    ex = ex_mod.explorer()
    assert ex.values == {"p1": -2.0, "p2": -3.0, "p3": -4.0, "d": -3.0, "integrator": True}
    assert ex.last_error is None and np.allclose(ex.data["K_I"], [[24.0, 23.0, 7.0]])
    ex.set(d=5.0, integrator=False)
    assert ex.last_error is None
    assert ex.data["final_error"]["proportional"] == pytest.approx(-7.0 / 6.0, abs=1e-4)
    assert np.allclose(ex.artists["states"][0].get_ydata(), ex.data["x"], equal_nan=True)
    assert all(err is None for _name, _value, err in sweep(ex))
    assert ex_mod.explorer(integrator=False).values["integrator"] is False
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(x_des=2.0)


def test_a_diverging_grey_loop_does_not_squash_the_selected_one():
    # integrator off, p3 = 1: the drawn loop (poles -3, -2) is stable, the grey one with the
    # integrator diverges to -4e5; the limits used to follow the grey line
    ex = ex_mod.explorer(integrator=False, p3=1.0)
    lo, hi = ex.data["ylim"][0]                                    # below the legend's band
    assert -1.0 < lo < 0.0 and X_DES < hi < X_DES + 1.0           # x1 in [0, 2] and x_des = 4
    assert ex.artists["ax_states"].get_ylim() == legend_band(lo, hi)
    u = ex.data["u"][:, 0]
    assert ex.artists["ax_control"].get_ylim()[1] < 2 * np.nanmax(u)
    assert np.nanmin(ex.data["refs"][:, 1]) < lo                   # the grey line runs off
    legend = [t.get_text() for t in ex.artists["ax_states"].get_legend().get_texts()]
    assert legend[-1] == "$x_1$ (other loop, unstable, off scale)"
    assert "unstable" in ex.data["text"].split("\n")[1]           # with integrator: unstable
    ex.set(p3=-4.0)                                                # both stable: both in view
    lo, _ = ex.artists["ax_states"].get_ylim()
    assert np.nanmin(ex.data["refs"][:, 1]) >= lo
    legend = [t.get_text() for t in ex.artists["ax_states"].get_legend().get_texts()]
    assert legend[-1] == "$x_1$ (other loop)"


@pytest.mark.parametrize("integrator", [True, False])
def test_a_diverged_run_reads_diverged_and_the_banner_leads_with_the_verdict(integrator):
    d = compute(-2.0, 1.0, -4.0, -3.0, integrator)
    assert "nan" not in d["text"] and "nan" not in d["warning"]
    assert d["warning"].startswith("unstable with" if integrator else "unstable without")
    final = d["text"].split("\n")[1]
    if not integrator:   # the loop without integrator stops early (|x| > 1e6 near t = 12 s)
        assert "diverged, the run stops at t = " in d["warning"]
        assert final.endswith("without diverged")
    assert "with integrator unstable" in final
    assert all(len(line) < 80 for line in d["text"].split("\n"))   # two lines that fit


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_the_readout_shows_the_three_lecture_gains():
    # K = [24, 23, 7] for the poles -2, -3, -4 (notes' In [21])
    assert compute(-2.0, -3.0, -4.0, 0.0, True)["text"].startswith("K = [24, 23, 7]   ")


def test_a_loop_on_the_boundary_is_not_called_unstable_in_the_readout():
    # a pole at 0 with the integrator: the banner says "on the stability boundary", so the
    # final-error line must not call the loop unstable (as none_text does for e_ss)
    d = compute(-2.0, -3.0, 0.0, 1.0, True)
    assert d["warning"].startswith("on the stability boundary with integrator")
    final = d["text"].split("\n")[1]
    assert "unstable" not in final and "diverged" not in final
