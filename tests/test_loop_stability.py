"""ctrlnb.explorers.loop_stability: one wording of "not stable" for every explorer's banner,
with the rounding-aware boundary test of ctrlnb.is_stable."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from ctrlnb import ControlInputError, IllConditionedWarning, acker, closed_loop_poles, is_stable
from ctrlnb.examples import spring_mass_damper
from ctrlnb.explorers import loop_stability, verdict_first

A2, B2 = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])


def test_a_stable_loop_has_no_verdict_and_the_poles_of_closed_loop_poles():
    s = loop_stability(A2, B2, [[6.0, 5.0]])
    assert s.kind == "stable" and s.verdict is None
    np.testing.assert_array_equal(s.poles, closed_loop_poles(A2, B2, [[6.0, 5.0]]))


def test_a_pole_placed_at_0_reads_at_0_not_a_rounding_residue():
    A, B = spring_mass_damper(2.0, 3.0)
    K = acker(A, B, [0.0, -3.0])
    s = loop_stability(A, B, K)
    assert s.kind == "boundary"
    assert s.verdict == "on the stability boundary: a closed-loop pole at 0"


def test_a_double_pole_at_0_is_on_the_boundary_not_a_pair():
    # K = 0 leaves the Jordan block: its computed eigenvalues may split by ~sqrt(eps)
    s = loop_stability(A2, B2, [[0.0, 0.0]])
    assert s.kind == "boundary" and s.verdict.endswith("a closed-loop pole at 0")


def test_a_pair_on_the_axis_is_named_with_its_frequency():
    s = loop_stability(A2, B2, [[6.25, 0.0]], stays=": it never decays")
    assert s.verdict == "on the stability boundary: a closed-loop pair at ±2.5i: it never decays"


def test_a_pole_right_of_the_axis_outranks_one_on_it():
    # poles 0 and +1: x'' - x' = u with K = 0
    s = loop_stability([[0.0, 1.0], [0.0, 1.0]], B2, [[0.0, 0.0]], loop=" with integrator",
                       grows=", so x grows")
    assert s.kind == "unstable"
    assert s.verdict == "unstable with integrator: a closed-loop pole at Re = +1 > 0, so x grows"


def test_the_kind_agrees_with_is_stable_on_random_loops():
    rng = np.random.default_rng(3)
    for _ in range(200):
        n = int(rng.integers(2, 6))
        A, B = rng.normal(size=(n, n)), rng.normal(size=(n, 1))
        K = rng.normal(size=(1, n))
        assert (loop_stability(A, B, K).kind == "stable") == is_stable(A - B @ K)


def test_poles_placed_on_the_axis_are_on_the_boundary_and_named_there():
    # random plants, acker putting a pole at 0 or a pair at +-j w beside stable ones: the
    # cases where rounding decides between "at 0" and "Re = +1e-15"
    rng = np.random.default_rng(7)
    for trial in range(60):
        n = int(rng.integers(3, 6))
        A, B = rng.normal(size=(n, n)), rng.normal(size=(n, 1))
        w = float(rng.uniform(0.5, 3.0))
        on_axis = [0.0] if trial % 2 else [1j * w, -1j * w]
        poles = on_axis + list(-rng.uniform(0.5, 4.0, size=n - len(on_axis)))
        s = loop_stability(A, B, acker(A, B, poles))
        assert s.kind == "boundary", (trial, s.verdict)
        assert s.verdict.endswith("pole at 0" if trial % 2 else f"pair at ±{w:.4g}i"), s.verdict


def test_mixed_complex_and_slow_cases_are_named_as_they_are():
    chain, b3 = np.diag([1.0, 1.0], k=1), np.array([[0.0], [0.0], [1.0]])
    assert loop_stability(chain, b3, [[0.0, 4.0, 0.0]]).verdict.endswith("poles at 0 and ±2i")
    # a complex loop's pole without its conjugate is not a pair
    assert loop_stability(np.array([[2j]]), np.eye(1), [[0.0]]).verdict.endswith("pole at 2i")
    # a very slow pair keeps its frequency (it had read "±0i")
    assert loop_stability(A2, B2, [[1e-12, 0.0]]).verdict.endswith("pair at ±1e-06i")


def test_a_readout_does_not_call_a_boundary_loop_unstable():
    from ctrlnb.explorers import set_point

    assert loop_stability(A2, B2, [[0.0, 1.0]]).none_text == "none (on the boundary)"
    assert loop_stability(A2, B2, [[-1.0, 0.0]]).none_text == "none (unstable)"
    assert set_point.compute(0.0, -3.0, 4.0)["text"].endswith("none (on the boundary)")
    assert set_point.compute(1.0, -3.0, 4.0)["text"].endswith("none (unstable)")


def test_the_grey_loop_is_unstable_too_only_when_the_drawn_one_is():
    from ctrlnb.explorers import integral

    both = integral.compute(-2.0, 1.0, -4.0, 1.0, False)["warning"]     # both unstable
    assert "; the grey loop is unstable too" in both
    mixed = integral.compute(0.0, -3.0, 1.0, 1.0, False)["warning"]     # boundary, grey unstable
    assert mixed.startswith("on the stability boundary without integrator")
    assert "; the grey loop is unstable" in mixed and "too" not in mixed


AT_0 = "on the stability boundary: a closed-loop pole at 0"


@pytest.mark.parametrize("stem, call, start", [
    ("regulator", ("real", 0.0, -3.0, 0.7, 3.0), AT_0),
    ("regulator", ("real", 1.0, -3.0, 0.7, 3.0), "unstable: a closed-loop pole at Re = +1 > 0"),
    ("set_point", (0.0, -3.0, 4.0), AT_0),
    ("integral", (-2.0, -3.0, 0.0, 1.0, True),
     "on the stability boundary with integrator: a closed-loop pole at 0"),
    ("sinusoid", (2.0, 0.0, -3.0, -4.0, False, False), AT_0),
    ("sinusoid", (2.0, -2.0, -3.0, 0.5, True, False), "unstable: a closed-loop pole at Re = +0.5"),
    ("actuator", (0.6, "ignore", "u_ss"),
     "on the stability boundary: a closed-loop pair at ±2.449i"),
])
def test_every_explorer_words_its_verdict_the_same_way(stem, call, start):
    import importlib

    compute = importlib.import_module(f"ctrlnb.explorers.{stem}").compute
    assert compute(*call)["warning"].startswith(start)


def test_bad_calls_are_explained():
    with pytest.raises(ControlInputError, match="K must have shape"):
        loop_stability(A2, B2, [[1.0, 2.0, 3.0]])
    with pytest.raises(ControlInputError, match="grows is text"):
        loop_stability(A2, B2, [[6.0, 5.0]], grows=3)


# ------------------------------------------- a repeated pole reads as placed (04's p1 = p2 = p3)
def _chain(n: int) -> tuple[np.ndarray, np.ndarray]:
    A = np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    return A, B


@pytest.mark.parametrize("n", [2, 3, 4, 5])
@pytest.mark.parametrize("pole", [-0.5, -2.0, -3.7, -8.0])
def test_a_pole_placed_n_times_reads_n_times_as_placed(n, pole):
    # LAPACK splits an n-fold pole by about eps**(1/n) |pole|: 04's triple pole at -2 had read
    # "-2-1.6e-05i, -2+1.6e-05i and -2" in the explorer's title
    A, B = _chain(n)
    K = acker(A, B, [pole] * n)
    raw = closed_loop_poles(A, B, K)
    shown = loop_stability(A, B, K).poles
    if n >= 3:
        assert np.max(np.abs(raw - pole)) > 1e-7          # the solver does split it
    assert np.isrealobj(shown) and np.all(shown == shown[0])
    assert abs(shown[0] - pole) <= 1e-9 * max(abs(pole), 1)


DISTINCT = [[-2.0, -2.1, -2.2], [-2.0, -2.0, -2.1], [-1.0, -1.05, -1.1, -1.15],
            [-1 + 2j, -1 - 2j, -1 + 2j, -1 - 2j], [-3.0, -0.5 + 1e-3j, -0.5 - 1e-3j]]


@pytest.mark.parametrize("poles", DISTINCT)
def test_distinct_poles_are_not_merged(poles):
    # a slider moves a pole by 0.1 at least; a pair 2e-3 apart is a pair, and a repeated complex
    # pair is two copies of each conjugate, not their real mean
    A, B = _chain(len(poles))
    K = acker(A, B, poles)
    shown = np.sort_complex(np.asarray(loop_stability(A, B, K).poles, dtype=complex))
    np.testing.assert_allclose(shown, np.sort_complex(np.asarray(poles, dtype=complex)), atol=5e-4)
    assert len(set(np.round(shown, 6))) == len(set(np.round(np.asarray(poles, complex), 6)))


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_a_pole_placed_three_times_on_a_full_plant_reads_as_placed():
    # Notebook 04's p1 = p2 = p3 on a plant that is not a chain of integrators: the
    # copies LAPACK returns are spread by ~eps**(1/3) times the conditioning of A - BK, and the
    # explorer must still show one triple pole at -1, not three nearby ones
    A = np.array([[-3.0, -1.0, 1.0], [-3.0, 3.0, -1.0], [-2.0, 0.0, 3.0]])
    B = np.array([[3.0], [3.0], [-1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        K = acker(A, B, [-1.0] * 3)
    shown = loop_stability(A, B, K).poles
    assert np.isrealobj(shown) and np.all(shown == shown[0])
    assert abs(shown[0] + 1.0) <= 1e-6


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_diverged_run_without_samples_still_leads_with_the_verdict():
    # the banner is cut to one line, so the verdict comes first even when the run stopped
    # before its first sample (nothing to say about where it stopped); without a verdict the
    # run's own message is the banner
    run = SimpleNamespace(diverged=True, t=np.array([]), message="the solver stopped at once")
    verdict = "unstable: a closed-loop pole at Re = +1 > 0"
    assert verdict_first(verdict, run) == verdict
    assert verdict_first(None, run) == "the solver stopped at once"


@pytest.mark.parametrize("verdict, result, match", [
    ("unstable", SimpleNamespace(diverged=True), r"result must be what a ctrlnb simulator "
                                                 r"returns .*got a SimpleNamespace"),
    ("unstable", SimpleNamespace(diverged=True, t=3.0, message="m"), "result must be"),
    (3, SimpleNamespace(diverged=False), r"verdict must be text .* or None; got 3\."),
])
def test_verdict_first_of_something_else_says_what_it_needs(verdict, result, match):
    # a made-up result raised AttributeError from inside the function
    with pytest.raises(ControlInputError, match=match):
        verdict_first(verdict, result)


# From a mutation review of the explorers' shared readouts: each test below fails on a slip
# the tests above let through

def test_a_fit_counts_as_settled_once_the_slowest_mode_is_down_to_1e_3_by_t_from():
    # SETTLED = 1e-3 of its start by the fit window's first time: exp(-5.3) = 5e-3 is not,
    # exp(-7) = 9e-4 is, whatever the run's end
    from ctrlnb.explorers import SETTLED, fitted_text
    assert SETTLED == 1e-3
    assert fitted_text(0.4, [-1.0, -5.0], 5.3, 25.0) == (False,
                                                         "simulated: not settled by t = 25 s")
    assert fitted_text(0.4, [-1.0, -5.0], 7.0, 25.0) == (True, "simulated 0.4000")


def test_a_settled_fit_is_shown_with_its_sign_and_never_as_minus_zero():
    from ctrlnb.explorers import fitted_text
    assert fitted_text(-0.40427, [-2.0, -3.0], 15.0, 25.0) == (True, "simulated -0.4043")
    assert fitted_text(-1e-6, [-2.0, -3.0], 15.0, 25.0) == (True, "simulated 0.0000")


def test_a_failed_fit_of_a_loop_that_has_not_settled_reads_as_missing():
    # NaN: the fit failed (the run diverged), so there is no amplitude to wait for
    from ctrlnb.explorers import fitted_text
    assert fitted_text(np.nan, [0.5, -2.0], 10.0, 20.0) == (False, "simulated none (unstable)")


def test_a_double_pole_at_0_computed_as_a_tiny_pair_reads_at_0():
    # [[-1, 1], [-1, 1]] is nilpotent (a double pole at 0); eigvals gives 3e-17 +- 1.6e-16i,
    # an imaginary part within the rounding: it is a pole at 0, not a pair at +-1.6e-16i
    A = np.array([[-1.0, 1.0], [-1.0, 1.0]])
    found = loop_stability(A, [[0.0], [1.0]], [[0.0, 0.0]])
    assert found.kind == "boundary"
    assert found.verdict == "on the stability boundary: a closed-loop pole at 0"


def test_a_pair_on_the_axis_is_named_once_though_it_is_computed_twice():
    # two identical oscillators at 2 rad/s, mixed by a rotation: eigvals gives the pair twice,
    # equal to rounding (1e-15); the banner names the frequency once
    R, Z = np.array([[0.0, 2.0], [-2.0, 0.0]]), np.zeros((2, 2))
    Q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(4, 4)))
    A = Q @ np.block([[R, Z], [Z, R]]) @ Q.T
    assert len(np.unique(np.linalg.eigvals(A).imag)) == 4       # four different floats
    found = loop_stability(A, np.zeros((4, 1)), np.zeros((1, 4)))
    assert found.verdict == "on the stability boundary: a closed-loop pair at ±2i"
