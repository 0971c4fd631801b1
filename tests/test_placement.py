"""Tests for ctrlnb.placement: Ackermann's formula, place, closed-loop poles."""

import re
import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from ctrlnb import (
    ControlInputError,
    IllConditionedWarning,
    NotControllableError,
    acker,
    closed_loop_poles,
    ctrb,
    is_controllable,
    place,
    similarity_transform,
)

SETTINGS = settings(max_examples=40, derandomize=True, deadline=None)
DOUBLE_INTEGRATOR = ([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0])
SPRING_MASS_DAMPER = ([[0.0, 1.0], [-3.0, -2.0]], [0.0, 1.0])
INTEGRATOR_DESIGN = ([[0.0, 1, 0], [0, 0, 1], [0, -3, -2]], [0.0, 0, 1])
BOTH = pytest.mark.parametrize("design", [acker, place], ids=["acker", "place"])


def assert_poles_placed(A, B, K, poles, rtol=1e-3):
    """eig(A - BK) equals ``poles`` as a multiset (optimal matching, multiplicity counted).

    A pole repeated k times is a k-fold root, as sensitive as rtol**(1/k); a wrong gain moves
    poles by O(1), far outside these tolerances.
    """
    eigs = np.linalg.eigvals(np.asarray(A) - np.asarray(B, float).reshape(len(A), -1) @ K)
    poles = np.asarray(poles, complex)
    assert eigs.shape == poles.shape
    rows, cols = linear_sum_assignment(np.abs(eigs[:, None] - poles[None, :]))
    mult = np.array([np.sum(poles == q) for q in poles[cols]])
    err = np.abs(eigs[rows] - poles[cols]) / np.maximum(1.0, np.abs(poles[cols]))
    assert np.all(err <= rtol ** (1.0 / mult)), (eigs, poles)
    # the characteristic polynomial is well conditioned even for repeated poles
    want = np.real(np.poly(poles))
    np.testing.assert_allclose(np.real(np.poly(eigs)), want, atol=1e-6 * np.abs(want).max())


def random_poles(rng, n, *, repeats):
    """Integer poles in [-5, -1] (with repetition if ``repeats``), maybe one complex pair."""
    if repeats:
        poles = rng.integers(-5, 0, n).astype(complex)
    else:
        poles = rng.choice(np.arange(-2 * n, 0), n, replace=False).astype(complex)
    if n >= 3 and rng.random() < 0.5:
        re, im = -rng.integers(1, 4) - 0.5, rng.integers(1, 4)
        poles[:2] = [re + 1j * im, re - 1j * im]
    return poles


@st.composite
def controllable_systems(draw, max_inputs=1):
    """Seeded random controllable (A, B), integer entries in [-3, 3], n in 2..6.

    Single-input pairs are kept to cond(M_A) <= 1e6, so the expected accuracy of Ackermann's
    formula is known; the poles are drawn from the same generator.
    """
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n, m = draw(st.integers(2, 6)), draw(st.integers(1, max_inputs))
    while True:
        A = rng.integers(-3, 4, (n, n)).astype(float)
        B = rng.integers(-3, 4, (n, m)).astype(float)
        M = ctrb(A, B)
        if np.linalg.matrix_rank(M) == n and (m > 1 or np.linalg.cond(M) <= 1e6):
            return A, B, rng


# ----------------------------------------------------------------------------- the notes' numbers
@BOTH
def test_double_integrator_poles_minus_2_minus_3(design):
    np.testing.assert_allclose(design(*DOUBLE_INTEGRATOR, [-2, -3]), [[6, 5]], atol=1e-12)


@BOTH
def test_spring_mass_damper_poles_minus_2_minus_3(design):
    np.testing.assert_allclose(design(*SPRING_MASS_DAMPER, [-2, -3]), [[3, 3]], atol=1e-12)


@BOTH
def test_integrator_design_poles_minus_2_3_4(design):
    np.testing.assert_allclose(design(*INTEGRATOR_DESIGN, [-2, -3, -4]), [[24, 23, 7]],
                               atol=1e-10)


def test_acker_returns_a_row_and_place_returns_m_by_n():
    assert acker(*INTEGRATOR_DESIGN, [-2, -3, -4]).shape == (1, 3)
    assert place(np.diag([1.0, 2.0, 3.0]), np.ones((3, 2)) + np.eye(3)[:, :2],
                 [-1, -2, -3]).shape == (2, 3)


def test_acker_places_a_complex_pair():
    K = acker(*DOUBLE_INTEGRATOR, [-1 + 2j, -1 - 2j])  # s^2 + 2 s + 5
    assert K.dtype == float
    np.testing.assert_allclose(K, [[5, 2]], atol=1e-12)


def test_a_conjugate_within_rounding_is_accepted():
    K = acker(*DOUBLE_INTEGRATOR, [-1 + 2j, -1 - 2j + 1e-13])
    np.testing.assert_allclose(K, [[5, 2]], atol=1e-9)


def test_acker_places_repeated_poles():
    np.testing.assert_allclose(acker(*DOUBLE_INTEGRATOR, [-2, -2]), [[4, 4]], atol=1e-12)


def test_place_places_a_pole_repeated_up_to_rank_b():
    A, B = np.diag([1.0, 2.0, 3.0]), [[1, 0], [0, 1], [1, 1]]
    assert_poles_placed(A, B, place(A, B, [-1, -1, -2]), [-1, -1, -2])


def test_place_handles_dependent_input_columns():
    A, B = np.array(INTEGRATOR_DESIGN[0]), np.array([[0, 0], [0, 0], [1, 2.0]])  # rank(B) = 1
    K = place(A, B, [-2, -3, -4])
    assert K.shape == (2, 3)
    assert_poles_placed(A, B, K, [-2, -3, -4])


def test_place_recovers_when_scipy_returns_a_gain_that_misses_the_poles():
    # scipy's place_poles (YT) returns a gain ~1e14 here whose poles are near +-2e6 j
    A = np.array([[2.0, 3, 1], [-1, -3, 2], [-3, -2, 1]])
    B = np.array([[2.0, -1], [-2, 2], [-2, 2]])
    poles = [-2.5 + 2j, -2.5 - 2j, -5]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's "Convergence was not reached"
        K = place(A, B, poles)
    assert_poles_placed(A, B, K, poles, rtol=1e-6)



def test_place_falls_back_on_a_mixed_input_direction(monkeypatch):
    # Guards the random input directions of place's fallback: with B = I and distinct modes,
    # neither column alone reaches both modes, so only a mix of the inputs gives an Ackermann
    # gain once scipy's place_poles fails (here forced to raise).
    def broken(*args, **kwargs):
        raise ValueError("forced failure")

    monkeypatch.setattr("ctrlnb.placement.control.place", broken)
    A, B = np.diag([1.0, 2.0]), np.eye(2)
    K = place(A, B, [-1, -3])
    assert_poles_placed(A, B, K, [-1, -3], rtol=1e-6)


def test_place_rejects_a_partly_nan_gain_from_scipy(monkeypatch):
    # Guards the finiteness check of the placement score: a gain with one NaN entry (not all)
    # must count as a failure and send place to its fallback, not into eig's LinAlgError.
    monkeypatch.setattr("ctrlnb.placement.control.place",
                        lambda *args, **kwargs: np.array([[np.nan, 1.0]]))
    A, B = DOUBLE_INTEGRATOR
    K = place(A, B, [-2, -3])
    np.testing.assert_allclose(K, [[6, 5]], atol=1e-9)   # det(sI - A + BK) = s^2 + 5 s + 6


@pytest.mark.parametrize("gap", [1e-13, 1e-11, 1e-9])
def test_place_nearly_repeated_poles_gets_the_unique_gain(gap):
    # one input: the gain is unique, K = [4, 4] up to the gap; a gain that puts the poles at
    # -2 and -1.98 passed the looser test for repeated roots, so the polynomial is checked too
    K = place([[0, 1], [0, 0]], [0, 1], [-2, -2 - gap])
    np.testing.assert_allclose(K, [[4, 4]], atol=1e-6)
    np.testing.assert_allclose(np.poly(closed_loop_poles([[0, 1], [0, 0]], [0, 1], K)),
                               [1, 4, 4], atol=1e-8)


# ----------------------------------------------------------------------------- bad input
def test_place_with_b_zero_says_not_controllable():
    with pytest.raises(NotControllableError):
        place([[1.0]], [0.0], [-1.0])


def test_complex_numpy_arrays_keep_their_imaginary_part():
    # a complex ndarray cast to float would drop its imaginary part with only a warning
    with pytest.raises(ControlInputError, match="A must be real; got complex entries"):
        acker(np.array([[0, 1j], [0, 0]]), [0, 1], [-1, -2])
    with pytest.raises(ControlInputError, match="A must be real; got complex entries"):
        ctrb(np.array([[0, 1j], [0, 0]]), [0, 1])
    # complex dtype with real values loses nothing and is accepted
    np.testing.assert_allclose(acker(np.array([[0, 1 + 0j], [0, 0]]), [0, 1], [-2, -3]), [[6, 5]])


def test_a_missing_matrix_is_named():
    with pytest.raises(ControlInputError, match="A is missing"):
        acker(None, [0, 1], [-1, -2])


@BOTH
def test_wrong_number_of_poles(design):
    with pytest.raises(ControlInputError, match="expected 2 poles, one per state"):
        design(*DOUBLE_INTEGRATOR, [-1, -2, -3])
    with pytest.raises(ControlInputError, match="expected 2 poles.*got 1"):
        design(*DOUBLE_INTEGRATOR, [-1])


@BOTH
def test_nan_pole(design):
    with pytest.raises(ControlInputError, match="finite"):
        design(*DOUBLE_INTEGRATOR, [-1, np.nan])


@BOTH
def test_complex_pole_without_its_conjugate(design):
    with pytest.raises(ControlInputError, match="conjugates: .*has no partner"):
        design(*DOUBLE_INTEGRATOR, [-1 + 2j, -3])
    with pytest.raises(ControlInputError, match="conjugates"):
        design(*DOUBLE_INTEGRATOR, [-1 + 2j, -1 - 3j])


@BOTH
def test_poles_that_are_not_numbers(design):
    with pytest.raises(ControlInputError, match="list of numbers"):
        design(*DOUBLE_INTEGRATOR, ["a", "b"])


def test_acker_rejects_multi_input_and_points_to_place():
    with pytest.raises(ControlInputError, match=r"single input.*ctrlnb\.place"):
        acker(np.eye(2), np.eye(2), [-1, -2])


@BOTH
def test_uncontrollable_pair_raises_with_the_modes(design):
    with pytest.raises(NotControllableError, match="not controllable") as info:
        design([[-1, 0], [0, -2]], [1, 0], [-3, -4])
    np.testing.assert_allclose(info.value.modes, [-2.0])
    assert isinstance(info.value, ControlInputError)


def test_repeated_diagonal_eigenvalue_cannot_be_placed_with_one_input():
    with pytest.raises(NotControllableError) as info:
        acker([[-1, 0], [0, -1]], [1, 1], [-2, -3])
    np.testing.assert_allclose(info.value.modes, [-1.0])


def test_place_rejects_a_pole_repeated_more_than_rank_b():
    with pytest.raises(ControlInputError, match=r"repeated 2 times.*rank\(B\) = 1.*acker"):
        place(*DOUBLE_INTEGRATOR, [-2, -2])


@BOTH
def test_shape_mismatch(design):
    with pytest.raises(ControlInputError, match="B has the wrong number of rows"):
        design([[0, 1], [0, 0]], [0, 0, 1], [-1, -2])
    with pytest.raises(ControlInputError, match="A must be square"):
        design([[0, 1, 0], [0, 0, 1]], [0, 1], [-1, -2])


def test_acker_warns_when_m_a_is_ill_conditioned():
    A, B = np.diag(np.arange(1.0, 10.0)), np.ones(9)  # cond(M_A) ~ 4e10
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        K = acker(A, B, -np.arange(1.0, 10.0))
    assert K.shape == (1, 9)
    assert len(caught) == 1 and caught[0].category is IllConditionedWarning   # one, not two
    assert re.search(r"not the poles .*cond\(M_A\) = 4.2e\+10.*ctrlnb\.place",
                     str(caught[0].message))


def _nearly_shared_mode(eps):
    """Two unstable modes 1 and 1 + eps pushed by one input: nearly uncontrollable as eps -> 0."""
    return np.diag([1.0, 1.0 + eps]), np.array([1.0, 1.0])


def test_acker_warns_when_rounding_keeps_the_gain_from_placing_the_poles():
    # cond(M_A) ~ 4e7 is far below the 1e10 of the solve's warning, yet with |K| ~ 1e8 the
    # closed-loop poles come out as [-2.27, -0.73]: before the check, silently.
    with pytest.warns(IllConditionedWarning, match=r"eig\(A - BK\) = \[-2.267, -0.7325\], are "
                      r"not the poles \[-2, -1\].*barely reaches the mode at s = 1"):
        K = acker(*_nearly_shared_mode(1e-7), [-1, -2])
    assert K.shape == (1, 2)
    with pytest.raises(ControlInputError, match=r"nearly uncontrollable.*s = 1"):
        place(*_nearly_shared_mode(1e-7), [-1, -2])


def test_acker_does_not_warn_on_well_spread_random_designs():
    # eigvals' own error on A - BK with a large gain is not a wrong K (a review found warnings
    # and refusals on such designs with score 1-2 and even > 1e3, from 3000 random systems)
    rng = np.random.default_rng(7)
    warned = 0
    for n in range(2, 7):
        for _ in range(40):
            A = rng.integers(-4, 5, size=(n, n)).astype(float)
            b = rng.integers(-4, 5, size=(n, 1)).astype(float)
            if np.linalg.matrix_rank(np.hstack([np.linalg.matrix_power(A, k) @ b
                                                for k in range(n)])) < n:
                continue
            poles = -np.sort(rng.choice(np.arange(1, 2 * n + 1), size=n, replace=False))
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                acker(A, b, poles)
            warned += any("hypersensitive" in str(w.message) for w in caught)
    assert warned == 0


def test_acker_warns_when_rounding_moves_the_poles_a_little():
    with pytest.warns(IllConditionedWarning, match="nearly uncontrollable"):
        K = acker(*_nearly_shared_mode(3e-7), [-1, -2])
    with pytest.warns(IllConditionedWarning, match="are not reliable"):   # and says so too
        poles = closed_loop_poles(*_nearly_shared_mode(3e-7), K)
    np.testing.assert_allclose(np.sort(poles.real), [-2, -1], rtol=5e-2)


def test_acker_does_not_warn_when_well_conditioned():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        acker(*INTEGRATOR_DESIGN, [-2, -3, -4])


# ----------------------------------------------------------------------------- closed-loop poles
def test_closed_loop_poles_sorted_by_real_then_imaginary():
    poles = closed_loop_poles(*DOUBLE_INTEGRATOR, [[5, 2]])
    np.testing.assert_allclose(poles, [-1 - 2j, -1 + 2j], atol=1e-12)
    np.testing.assert_allclose(closed_loop_poles(*INTEGRATOR_DESIGN, [24, 23, 7]), [-4, -3, -2],
                               atol=1e-10)


def test_closed_loop_poles_rejects_a_gain_of_the_wrong_shape():
    with pytest.raises(ControlInputError, match=r"K must have shape \(inputs, states\) = \(1, 2\)"):
        closed_loop_poles(*DOUBLE_INTEGRATOR, [1, 2, 3])
    with pytest.raises(ControlInputError, match=r"= \(1, 2\)"):
        closed_loop_poles(*DOUBLE_INTEGRATOR, [[1, 2], [3, 4]])


# ----------------------------------------------------------------------------- properties
@SETTINGS
@given(controllable_systems())
def test_acker_places_poles_with_multiplicity(system):
    A, B, rng = system
    poles = random_poles(rng, A.shape[0], repeats=True)
    K = acker(A, B, poles)
    assert K.shape == (1, A.shape[0]) and K.dtype == float
    assert_poles_placed(A, B, K, poles)


@SETTINGS
@given(controllable_systems(max_inputs=3))
def test_place_places_poles(system):
    A, B, rng = system
    poles = random_poles(rng, A.shape[0], repeats=False)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Convergence was not reached", UserWarning)
        K = place(A, B, poles)
    assert K.shape == (B.shape[1], A.shape[0])
    assert_poles_placed(A, B, K, poles)
    assert_poles_placed(A, B, K, closed_loop_poles(A, B, K), rtol=1e-12)


@SETTINGS
@given(controllable_systems())
def test_acker_and_place_agree_for_one_input(system):
    A, B, rng = system
    poles = random_poles(rng, A.shape[0], repeats=False)
    K_a, K_p = acker(A, B, poles), place(A, B, poles)
    np.testing.assert_allclose(K_a, K_p, rtol=1e-6, atol=1e-6 * np.abs(K_p).max())


@SETTINGS
@given(controllable_systems())
def test_acker_gain_transforms_with_the_state(system):
    # x_hat = P x turns u = -K x into u = -(K P^-1) x_hat: the single-input gain is unique
    A, B, rng = system
    n = A.shape[0]
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    P = Q @ np.diag(rng.uniform(0.5, 2.0, n))
    A_hat, B_hat, _, _ = similarity_transform(A, B, P)
    assert is_controllable(A_hat, B_hat)
    poles = random_poles(rng, n, repeats=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        K_hat = acker(A_hat, B_hat, poles)
    K = acker(A, B, poles)
    expected = np.linalg.solve(P.T, K.T).T
    np.testing.assert_allclose(K_hat, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())
    assert_poles_placed(A_hat, B_hat, K_hat, poles)


# an 8-state design whose poles eig(A - BK) misses by up to 7e-4 (A = diag(1..8), B = ones,
# poles -1..-8, cond(M_A) = 1e9): a placement score of 22 to 72 over OpenBLAS's CPU kernels,
# clear of both the warning (1) and the refusal (1e3); a 6-state design with a score of 1.27 on
# one kernel had scored 0.1 on another and not warned there
BADLY_CONDITIONED_8 = (np.diag(np.arange(1.0, 9.0)), np.ones((8, 1)), -np.arange(1.0, 9.0))


def test_place_warning_does_not_send_the_user_to_place():
    with pytest.warns(IllConditionedWarning) as caught:
        place(*BADLY_CONDITIONED_8)
    text = " ".join(str(w.message) for w in caught)
    assert "badly conditioned" in text and "poles closer to the eigenvalues of A" in text
    assert "ctrlnb.place" not in text


def test_a_zero_gain_has_no_negative_zero():
    K = place(np.diag([-1.0, -2.0]), [1, 1], [-1, -2])       # the poles are A's own: K = 0
    np.testing.assert_array_equal(K, 0)
    assert not np.any(np.signbit(K))


def test_closed_loop_poles_refuses_a_complex_gain():
    with pytest.raises(ControlInputError, match="K must be real; got complex entries"):
        closed_loop_poles(*DOUBLE_INTEGRATOR, [[6 + 1j, 5]])


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

@BOTH
def test_a_partner_off_by_more_than_the_conjugate_tolerance_is_refused(design):
    # A partner must equal the conjugate to 1e-10 of max(1, |pole|) (CONJ_RTOL): a
    # pair 1e-9 apart (4.5e-10 of |pole| = 2.24) is a typing or computing error, not rounding,
    # and is refused; 1e-13 apart (test_a_conjugate_within_rounding_is_accepted) is rounding.
    with pytest.raises(ControlInputError, match=r"has no partner.*must match to 2e-10"):
        design(*DOUBLE_INTEGRATOR, [-1 + 2j, -1 - 2j + 1e-9])


def test_acker_warns_when_and_only_when_eig_misses_the_poles_beyond_rounding():
    # The Warns section: acker warns when the placement score (the largest relative
    # miss of eig(A - BK) in units of 1e-4) is above 10. The miss is measured here, from the
    # returned gain, over a family of nearly uncontrollable pairs; the margins (a miss above
    # 2e-3 must warn, one below 1e-4 must not) keep clear of the threshold itself.
    seen = set()
    for eps in (1e-7, 3e-7, 5e-7, 3e-6, 1e-5, 1e-4):
        A, B = _nearly_shared_mode(eps)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            K = acker(A, B, [-1, -2])
        warned = any(issubclass(w.category, IllConditionedWarning) for w in caught)
        with warnings.catch_warnings():              # "not reliable" where acker warns
            warnings.simplefilter("ignore", IllConditionedWarning)
            eigs = np.sort(closed_loop_poles(A, B, K).real)
        miss = float(np.max(np.abs(eigs - [-2.0, -1.0]) / [2.0, 1.0]))
        if miss > 2e-3:
            assert warned, (eps, miss)
            seen.add("warn")
        elif miss < 1e-4:
            assert not warned, (eps, miss)
            seen.add("quiet")
    assert seen == {"warn", "quiet"}          # both sides of the threshold were exercised


@pytest.mark.parametrize("n", [2, 4, 6])
def test_acker_places_a_pole_repeated_n_times_without_a_false_alarm(n):
    # A k-fold root moves by about rtol**(1/k) (a 6-fold pole placed by acker comes
    # back spread by ~4e-3): that is the formula's exactness, not a hypersensitive placement,
    # and acker must return the gain silently (the chain of integrators is well conditioned).
    A, B = np.diag(np.ones(n - 1), 1), np.eye(n)[:, [n - 1]]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        K = acker(A, B, [-2.0] * n)
    # the companion gain is the desired coefficients: (s + 2)^n
    np.testing.assert_allclose(K.ravel(), np.poly([-2.0] * n)[1:][::-1], rtol=1e-12)


def test_closed_loop_poles_are_sorted_by_real_part_before_imaginary_part():
    # "sorted by real part, then imaginary part": -3 comes before the pair -1 +- 2j
    # (sorting by the imaginary part first would put -1 - 2j first and -3 in the middle)
    A = np.diag([1.0, 1.0], k=1)
    B = np.array([[0.0], [0.0], [1.0]])
    K = [[15.0, 11.0, 5.0]]                  # (s + 3)(s^2 + 2 s + 5) = s^3 + 5 s^2 + 11 s + 15
    np.testing.assert_allclose(closed_loop_poles(A, B, K), [-3, -1 - 2j, -1 + 2j], atol=1e-12)


def _exact_diagonal_gain(lam, poles):
    """Ackermann's gain for A = diag(lam), B = ones, in exact rational arithmetic: for a
    diagonal single-input pair K_i = prod_j (lam_i - p_j) / prod_{j != i} (lam_i - lam_j)."""
    K = []
    for i, li in enumerate(lam):
        num = np.prod([Fraction(li) - Fraction(p) for p in poles])
        den = np.prod([Fraction(li) - Fraction(lj) for j, lj in enumerate(lam) if j != i])
        K.append(float(num / den))
    return np.array(K)


@pytest.mark.parametrize("n", range(3, 12))
def test_acker_on_a_vandermonde_controllability_matrix_is_exact_to_its_conditioning(n):
    # diag(1..n) with B = ones has the Vandermonde M_A (cond 50 to 1e14 for n = 3..11) and a
    # gain known exactly in rational arithmetic; the error of acker's gain is bounded by
    # cond(M_A) eps (measured: 1e-9 to 2e-2 of that bound on five OpenBLAS CPU kernels). The
    # benefit of the iterative refinement itself is rounding-level and kernel-dependent, so it
    # is measured by make bench (acker against python-control), not asserted here.
    lam = np.arange(1.0, n + 1)
    A, b = np.diag(lam), np.ones((n, 1))
    exact = _exact_diagonal_gain(lam, -lam)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        K = acker(A, b, -lam).ravel()
    bound = np.linalg.cond(ctrb(A, b)) * np.finfo(float).eps
    assert np.max(np.abs(K - exact)) / np.max(np.abs(exact)) <= bound


# Far poles (an audit): the placement check overflowed (r ** k in the coefficient test) and the
# caller got OverflowError or LinAlgError instead of the gain or a ControlInputError

def _chain(n):
    return np.eye(n, k=1), np.eye(n)[:, [-1]]


@BOTH
@pytest.mark.parametrize("n, poles", [
    (10, -1000.0 * np.arange(1, 11)),
    (12, -100.0 * np.arange(1, 13)),
    (3, np.array([-1e60, -1.1e60, -1.2e60])),
    (2, np.array([-1e150, -1.2e150])),
], ids=["n10-1e4", "n12-1200", "n3-1e60", "n2-1e150"])
def test_far_poles_on_a_chain_of_integrators_give_the_companion_gain(design, n, poles):
    # the companion gain of a chain of integrators is the desired coefficients, exactly
    # computable; the check of eig(A - BK) is scaled, so it neither overflows nor warns
    A, B = _chain(n)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        K = design(A, B, poles)
    np.testing.assert_allclose(K.ravel(), np.poly(poles)[1:][::-1], rtol=1e-9)


@BOTH
def test_poles_whose_gain_overflows_are_refused_as_too_far(design):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError, match=r"too far from the origin for floating "
                           r"point.*closer to the origin"):
            design(*_chain(2), [-1e155, -1.2e155])


def test_the_placement_score_of_an_overflowing_closed_loop_is_unknown_not_an_error():
    from ctrlnb.placement import _placement_score

    A, B = np.array([[1e308]]), np.array([[1.0]])
    assert np.isnan(_placement_score(A, B, np.array([[-1e308]]), np.array([-1.0])))
    assert _placement_score(A, B, np.array([[np.inf]]), np.array([-1.0])) == np.inf
    # scaled by a power of two, it still tells a placed design from a miss, at any scale
    for size in (1.0, 1e100):
        A, B = np.array([[0.0, size], [0.0, 0.0]]), np.array([[0.0], [1.0]])
        poles = size * np.array([-2.0, -3.0])
        K = np.array([[6.0 * size, 5.0 * size]])
        assert _placement_score(A, B, K, poles) < 1e-6
        assert _placement_score(A, B, 1.01 * K, poles) > 1.0



def test_a_gain_whose_closed_loop_cannot_be_checked_is_returned_with_a_warning(monkeypatch):
    # a finite gain whose A - BK overflows: returned, with a warning that says why unchecked
    import ctrlnb.placement as placement

    K_far = np.array([[-1e308, 0.0]])
    monkeypatch.setattr(placement, "_ackermann", lambda A, b, p: K_far)
    monkeypatch.setattr(placement.control, "place", lambda A, B, p: K_far)
    A, B = [[1e308, 0.0], [0.0, -1e308]], [1e308, 1e308]
    for design in (acker, place):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            K = design(A, B, [-1.0, -2.0])
        np.testing.assert_array_equal(K, K_far)
        texts = [str(w.message) for w in seen if w.category is IllConditionedWarning]
        assert any(t.startswith(f"{design.__name__}: the gain is finite") and
                   "A - BK overflows floating point" in t for t in texts), texts
        assert not [w for w in seen if w.category is RuntimeWarning]


def test_closed_loop_poles_warn_when_rounding_swamps_a_pole():
    # an audit: K = [1e300, 1e300] on [[0, 1], [-2, -3]] gave the poles [-1e300, 0] in silence
    # (the second is about -1, lost to rounding at ||A - BK|| = 1e300)
    A, B = [[0, 1], [-2, -3]], [0, 1]
    with pytest.warns(IllConditionedWarning, match=r"closed_loop_poles: the pole\(s\) \[0\] of "
                      r"A - BK are not reliable: rounding may have moved them by up to 2\.2e\+286"):
        closed_loop_poles(A, B, [1e300, 1e300])
    with pytest.raises(ControlInputError, match="A - BK overflows floating point"):
        closed_loop_poles([[0, 1], [-1e308, -1e308]], B, [1e308, 1e308])    # -2e308: inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # reliable poles stay silent, however different their sizes or scales
        for K in ([3, 3], [0, 0], [1e6, 1e3], [1e12, 2e6]):
            closed_loop_poles(A, B, K)
        closed_loop_poles(np.diag([-1e-3, -2e8]), [1, 1], [0, 0])
        closed_loop_poles(1e-10 * np.diag([-1.0, -2.0]), [1, 1], [0, 0])
        closed_loop_poles(*DOUBLE_INTEGRATOR, [0, 0])            # a double pole at 0, exact
        closed_loop_poles(*DOUBLE_INTEGRATOR, [1e200, 2e100])    # (s + 1e100)^2, scaled alike


# From a second mutation review: each test below fails on a slip that all the tests above let
# through (named after the line it guards)

@BOTH
def test_a_lone_pole_with_a_negative_imaginary_part_is_refused(design):
    # Guards the check for a conjugate left unmatched: -1 - 2j alone (its +2j partner missing)
    # was otherwise dropped to its real part by np.real(np.poly(p)), and acker returned a gain
    # placing -1 and -3 with only a hypersensitivity warning.
    with pytest.raises(ControlInputError, match=r"\(-1-2j\) has no partner \(-1\+2j\)"):
        design(*DOUBLE_INTEGRATOR, [-1 - 2j, -3])


def test_a_conjugate_within_rounding_gives_place_the_same_gain_as_the_exact_one():
    # Guards the snapping of a partner onto the exact conjugate: without it scipy's
    # place_poles refuses the pair, and place returns a (different, single-direction) gain
    A = np.array([[0.0, 1, 0], [0, 0, 1], [1, -2, 3]])
    B = np.array([[1.0, 0], [0, 0], [0, 1]])
    z = -1 + 2j
    exact = place(A, B, [z, np.conj(z), -3])
    np.testing.assert_allclose(place(A, B, [z, np.conj(z) + 1e-12, -3]), exact, atol=1e-9)


def test_acker_passes_on_the_m_a_warning_when_the_poles_are_placed():
    # "Warns ... If cond(M_A) > 1e10": here cond(M_A) = 4.2e10, but poles next to the
    # eigenvalues of A need a small gain that places them, so it is the only warning
    A, B = np.diag(-np.arange(1.0, 10.0)), np.ones(9)
    poles = np.r_[-np.arange(1.0, 9.0), -9.5]
    with pytest.warns(IllConditionedWarning, match=r"M_A is badly conditioned \(cond = 4.2e\+10"):
        K = acker(A, B, poles)
    assert_poles_placed(A, B, K, poles, rtol=1e-6)


def test_place_handles_dependent_columns_no_single_one_of_which_suffices():
    # Guards the rank(B) < m branch: rank(B) = 2 < 3 columns (scipy's place_poles refuses
    # it), and the double mode at -1 needs two independent inputs, so the single-direction
    # fallback cannot place the poles either
    A = np.diag([-1.0, -1.0, -2.0])
    B = np.array([[1.0, 0, 1], [0, 1, 1], [1, 1, 2]])
    K = place(A, B, [-2, -3, -4])
    assert K.shape == (3, 3)
    assert_poles_placed(A, B, K, [-2, -3, -4], rtol=1e-6)


def test_place_fallback_skips_an_ill_conditioned_direction_without_a_warning(monkeypatch):
    # Guards the cond(M_A) test of the fallback: the first input alone reaches the double
    # integrator only through 1e-12 (cond(M_A) ~ 1e24); the second places the poles exactly,
    # so place returns that gain with no warning ("warns if no gain found places the poles")
    def broken(*args, **kwargs):
        raise ValueError("forced failure")

    monkeypatch.setattr("ctrlnb.placement.control.place", broken)
    A, B = np.array(DOUBLE_INTEGRATOR[0]), np.array([[1.0, 0.0], [1e-12, 1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        K = place(A, B, [-2, -3])
    assert_poles_placed(A, B, K, [-2, -3], rtol=1e-9)


def test_place_handles_dependent_columns_with_an_unused_first_input():
    # Guards the basis of B's column directions: here the first column is 0 (an input not
    # connected), so a basis made of B's first rank(B) columns would not reach any mode
    A, B = np.array(INTEGRATOR_DESIGN[0]), np.array([[0.0, 0], [0, 0], [0, 1]])
    K = place(A, B, [-2, -3, -4])
    assert K.shape == (2, 3)
    assert_poles_placed(A, B, K, [-2, -3, -4], rtol=1e-9)


def test_a_slow_pole_is_matched_to_its_conjugate_on_the_absolute_scale():
    # "to 1e-10 of max(1, |pole|)": for |z| = 0.022 a partner 1e-11 off is still rounding
    z = -0.01 + 0.02j
    K = acker(*DOUBLE_INTEGRATOR, [z, np.conj(z) + 1e-11])       # s^2 + 0.02 s + 5e-4
    np.testing.assert_allclose(K, [[5e-4, 0.02]], atol=1e-10)


@pytest.mark.parametrize("miss, verdict", [(6e-6, "warn"), (1e-4, "raise")])
def test_place_returns_a_close_gain_with_a_warning_and_refuses_a_far_one(monkeypatch, miss,
                                                                        verdict):
    # "If no gain found places the poles ... but the best one is close (a score of at most
    # 1000)": scipy (forced) returns a gain that puts the pole -2 at -2 (1 + miss), and no
    # single input reaches the double mode of A = -I, so there is no fallback. A relative
    # miss of 6e-6 scores about 400 (returned, with a warning); 1e-4 about 6700 (refused).
    def off(A, B, p):
        return np.diag([1 + 2 * miss, 2.0])

    monkeypatch.setattr("ctrlnb.placement.control.place", off)
    if verdict == "warn":
        with pytest.warns(IllConditionedWarning, match=r"differ from \[-3, -2\]"):
            K = place(-np.eye(2), np.eye(2), [-2, -3])
        np.testing.assert_array_equal(K, np.diag([1 + 2 * miss, 2.0]))
    else:
        with pytest.raises(ControlInputError, match="could not place the poles"):
            place(-np.eye(2), np.eye(2), [-2, -3])


def test_closed_loop_poles_judge_a_pole_at_0_on_the_absolute_scale():
    # "more than 10 % of max(|pole|, 1)": the pole 0 beside -1e7 may be off by ~2e-7, far
    # below 10 % of 1, so no warning (relative to |0| every radius would be too large)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        poles = closed_loop_poles(np.diag([0.0, -1e7]), [1.0, 0.0], [[0.0, 0.0]])
    np.testing.assert_array_equal(poles, [-1e7, 0.0])


def test_place_says_it_could_not_place_when_scipy_fails_and_no_direction_is_tried(monkeypatch):
    # scipy raising (forced) for A = -I, B = I, where no single input reaches the double mode:
    # no gain was computed at all, so "the gain overflows floating point" would be false
    def broken(*args, **kwargs):
        raise ValueError("forced failure")

    monkeypatch.setattr("ctrlnb.placement.control.place", broken)
    with pytest.raises(ControlInputError, match=r"^place could not place the poles \[-3, -2\]: "
                                                r"scipy's place_poles did not converge"):
        place(-np.eye(2), np.eye(2), [-2, -3])
