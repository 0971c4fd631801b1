"""The controllability explorer's numbers: the carts drift toward uncontrollability as k -> 0."""

import numpy as np
import pytest

from ctrlnb import ctrb, is_controllable, uncontrollable_modes
from ctrlnb.explorers import controllability as ex_mod
from ctrlnb.explorers.controllability import TARGET, compute, energy_curve, two_carts


def test_two_carts_model():
    A, B = two_carts(0.7)
    assert B.ravel().tolist() == [0.0, 1.0, 0.0, 0.0]
    # momentum is conserved by the spring: the accelerations sum to zero
    assert np.allclose(A[1] + A[3], 0.0)
    assert is_controllable(A, B)
    assert np.allclose(uncontrollable_modes(*two_carts(0.0)), [0.0, 0.0])


def test_smallest_singular_value_shrinks_with_the_coupling():
    ks = [2.0, 1.0, 0.5, 0.1, 0.01, 0.001]
    sigmas = [compute(k, 3.0)["sigma_min"] for k in ks]
    assert all(a > b for a, b in zip(sigmas, sigmas[1:], strict=False))
    # proportional to k near 0, and exactly 0 at k = 0
    assert sigmas[-1] / sigmas[-2] == pytest.approx(0.1, rel=1e-2)
    assert compute(0.0, 3.0)["sigma_min"] == 0.0
    assert sigmas[0] == pytest.approx(np.linalg.svd(ctrb(*two_carts(2.0)),
                                                    compute_uv=False)[-1])


def test_energy_grows_without_bound_as_the_coupling_vanishes():
    energies = [compute(k, 3.0)["energy"] for k in (1.0, 0.1, 0.01, 0.001)]
    assert all(a < b for a, b in zip(energies, energies[1:], strict=False))
    assert energies[-1] / energies[-2] == pytest.approx(100, rel=0.05)   # ~ 1 / k^2
    assert compute(0.0, 3.0)["energy"] == np.inf


def test_more_time_costs_less_energy():
    assert compute(0.5, 6.0)["energy"] < compute(0.5, 3.0)["energy"] < compute(0.5, 1.0)["energy"]
    k, E3 = energy_curve(3.0)
    _, E6 = energy_curve(6.0)
    assert k[0] == pytest.approx(1e-3) and k[-1] == pytest.approx(2.0)
    assert np.all(E6 < E3)
    assert np.all(np.diff(E3) < 0)


def test_steering_reaches_the_target_with_the_stated_energy():
    d = compute(0.5, 3.0)
    assert np.allclose(d["q"][0], [0.0, 0.0])
    assert np.allclose(d["q"][-1], TARGET[[0, 2]])
    energy = np.trapezoid(d["u"] ** 2, d["t"])
    assert energy == pytest.approx(d["energy"], rel=1e-2)     # trapezoid on 81 samples
    assert d["peak_u"] == pytest.approx(np.max(np.abs(d["u"])))
    assert "warning" not in d


def test_uncoupled_carts_are_flagged_not_raised():
    d = compute(0.0, 3.0)
    assert d["warning"].startswith("k = 0")
    assert "0, 0" in d["warning"]
    assert np.all(np.isnan(d["q"]))


def test_explorer_moves_and_reports():
    ex = ex_mod.explorer(k=1.0)
    assert ex.last_error is None
    e1 = ex.data["energy"]
    ex.set(k=0.05)
    assert ex.data["energy"] > 100 * e1
    ex.set(k=0.0)
    assert ex.last_error is None and ex.banner.startswith("Warning: k = 0")
    ex.set(T=6.0, k=2.0)
    assert ex.data["energy"] < e1


def test_explorer_rejects_unknown_override():
    with pytest.raises(TypeError, match="unknown overrides"):
        ex_mod.explorer(stiffness=1.0)


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

@pytest.mark.parametrize("k, shown", [(0.05, "k = 0.05:"), (0.01, "k = 0.01:"),
                                      (1.25, "k = 1.25:"), (2.0, "k = 2.00:")])
def test_the_summary_shows_k_as_the_slider_steps_it(k, shown):
    # the k slider steps by 0.01: its readout needs two decimals (0.05 is not "0.1")
    assert compute(k, 3.0)["summary"].startswith(shown)
