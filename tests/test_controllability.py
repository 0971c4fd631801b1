"""Tests for ctrlnb.controllability: M_A, PBH test, output controllability, state transforms."""

import warnings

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
    controllable_canonical_form,
    ctrb,
    is_controllable,
    is_output_controllable,
    obsv,
    output_ctrb,
    similarity_transform,
    uncontrollable_modes,
)

SETTINGS = settings(max_examples=40, derandomize=True, deadline=None)
DOUBLE_INTEGRATOR = ([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0])


def assert_same_multiset(actual, expected, tol):
    """Eigenvalue multisets equal: same count, optimal one-to-one matching within tol."""
    actual, expected = np.asarray(actual, complex), np.asarray(expected, complex)
    assert actual.shape == expected.shape
    rows, cols = linear_sum_assignment(np.abs(actual[:, None] - expected[None, :]))
    assert np.max(np.abs(actual[rows] - expected[cols]), initial=0.0) <= tol


def well_conditioned(rng, n):
    """A random invertible P with cond(P) <= 4: orthogonal times a diagonal in [0.5, 2]."""
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return Q @ np.diag(rng.uniform(0.5, 2.0, n))


@st.composite
def controllable_systems(draw, max_inputs=2):
    """Seeded random controllable (A, B) with bounded integer entries, n in 2..6."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n, m = draw(st.integers(2, 6)), draw(st.integers(1, max_inputs))
    while True:
        A = rng.integers(-3, 4, (n, n)).astype(float)
        B = rng.integers(-3, 4, (n, m)).astype(float)
        if np.linalg.matrix_rank(ctrb(A, B)) == n:  # small integer systems: the rank is exact
            return A, B, rng


@st.composite
def uncontrollable_systems(draw):
    """Q [[A11, A12], [0, A22]] Q^T, Q [B1; 0] with orthogonal Q: modes eig(A22) unreachable."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(2, 6))
    r = draw(st.integers(0, n - 1))  # dimension of the controllable part
    m = draw(st.integers(1, 2))
    while True:
        A11 = rng.standard_normal((r, r))
        B1 = rng.standard_normal((r, m))
        if r == 0 or is_controllable(A11, B1):
            break
    A22 = rng.integers(-3, 4, (n - r, n - r)).astype(float)
    top = np.hstack([A11, rng.standard_normal((r, n - r))])
    M = np.vstack([top, np.hstack([np.zeros((n - r, r)), A22])])
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    B = Q @ np.vstack([B1, np.zeros((n - r, m))])
    return Q @ M @ Q.T, B, np.linalg.eigvals(A22), rng


# ----------------------------------------------------------------------------- ctrb, obsv
def test_ctrb_pinned_tiny_case():
    np.testing.assert_array_equal(ctrb([[1, 2], [3, 4]], [[5], [7]]), [[5, 19], [7, 43]])


def test_ctrb_reads_1d_b_as_a_column():
    np.testing.assert_array_equal(ctrb([[1, 2], [3, 4]], [5, 7]), [[5, 19], [7, 43]])


def test_ctrb_double_integrator_is_the_notes_m_a():
    np.testing.assert_array_equal(ctrb(*DOUBLE_INTEGRATOR), [[0, 1], [1, 0]])


def test_ctrb_multi_input_shape():
    M = ctrb(np.eye(3), np.ones((3, 2)))
    assert M.shape == (3, 6)
    np.testing.assert_array_equal(M[:, 2:4], np.ones((3, 2)))


def test_obsv_pinned_tiny_case():
    np.testing.assert_array_equal(obsv([[1, 2], [3, 4]], [5, 7]), [[5, 7], [26, 38]])


@pytest.mark.parametrize(
    ("A", "B", "match"),
    [
        ([[1, 2, 3], [4, 5, 6]], [1, 1], "square"),
        ([[1, 2], [3, 4]], [1, 2, 3], "rows"),
        ([[1, 2], [3, np.nan]], [1, 2], "NaN"),
        ([[1j, 0], [0, 1]], [1, 2], "real"),
        ("abc", [1, 2], "matrix of numbers"),
    ],
)
def test_ctrb_rejects_bad_input(A, B, match):
    with pytest.raises(ControlInputError, match=match):
        ctrb(A, B)


def test_obsv_rejects_wrong_number_of_columns():
    with pytest.raises(ControlInputError, match="one column per state: expected 2"):
        obsv([[1, 2], [3, 4]], [1, 0, 0])


# ----------------------------------------------------------------------------- PBH test
@pytest.mark.parametrize("n", range(12, 21))
def test_pbh_gets_separated_diagonal_systems_right_where_matrix_rank_fails(n):
    A, B = np.diag(-np.arange(1.0, n + 1)), np.ones(n)
    # the motivation: M_A is a Vandermonde matrix, numerically singular from order 12 on
    assert np.linalg.matrix_rank(ctrb(A, B)) < n
    assert is_controllable(A, B)
    assert uncontrollable_modes(A, B).size == 0


def test_repeated_diagonal_eigenvalue_with_one_input_is_uncontrollable():
    modes = uncontrollable_modes([[-1, 0], [0, -1]], [1, 1])
    np.testing.assert_allclose(modes, [-1.0])
    assert not is_controllable([[-1, 0], [0, -1]], [1, 1])


def test_geometric_multiplicity_above_inputs_is_uncontrollable():
    B = np.random.default_rng(0).standard_normal((3, 2))
    np.testing.assert_allclose(uncontrollable_modes(-np.eye(3), B), [-1.0])
    assert is_controllable(-np.eye(3), np.eye(3))


def test_jordan_block_driven_at_its_end_is_controllable():
    assert is_controllable([[-1, 1], [0, -1]], [0, 1])


def test_jordan_block_driven_at_its_start_has_one_uncontrollable_mode():
    np.testing.assert_allclose(uncontrollable_modes([[-1, 1], [0, -1]], [1, 0]), [-1.0])


def test_undriven_jordan_block_counts_the_mode_twice():
    np.testing.assert_allclose(uncontrollable_modes([[-1, 1], [0, -1]], [0, 0]), [-1.0, -1.0])


@pytest.mark.parametrize("seed", range(5))
def test_unreachable_jordan_block_of_three_in_rotated_coordinates(seed):
    # Guards the clustering of a defective eigenvalue (its tolerance eps**0.25 and the test of
    # the cluster mean): a 3-fold Jordan block at -1 that B never reaches is computed as three
    # eigenvalues ~eps**(1/3) apart; the modes must still come out at -1 (to ~1e-8, not 1e-5).
    A = np.block([[-np.eye(3) + np.eye(3, k=1), np.zeros((3, 1))], [np.zeros((1, 3)), -2.0]])
    B = np.array([0.0, 0, 0, 1])
    Q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((4, 4)))
    modes = uncontrollable_modes(Q @ A @ Q.T, Q @ B)
    assert modes.shape == (3,)
    assert np.max(np.abs(modes + 1)) < 1e-6


def test_a_loose_tolerance_counts_each_mode_with_its_own_multiplicity():
    # Guards the cap of the rank deficiency at the eigenvalue's cluster size: with B = 0 every
    # mode is unreachable, and a tol above |(-1) - (-2)| must not count -1 twice instead of -2.
    np.testing.assert_allclose(uncontrollable_modes(np.diag([-1.0, -2.0]), [0, 0], tol=2),
                               [-2.0, -1.0])


def test_uncontrollable_mode_of_a_full_integer_matrix():
    # left eigenvector [2, 1] of eigenvalue -1 is orthogonal to B = [1, -2]
    np.testing.assert_allclose(uncontrollable_modes([[0, 1], [-2, -3]], [1, -2]), [-1.0],
                               atol=1e-12)
    np.testing.assert_allclose(uncontrollable_modes([[0, 1], [-2, -3]], [1, -1]), [-2.0],
                               atol=1e-12)


def test_uncontrollable_complex_pair():
    A = [[-1, 2, 0], [-2, -1, 0], [0, 0, -3]]
    modes = uncontrollable_modes(A, [0, 0, 1])
    np.testing.assert_allclose(modes, [-1 - 2j, -1 + 2j], atol=1e-12)


def test_tolerance_decides_nearly_uncontrollable_systems():
    A, B = np.diag([1.0, 1.0 + 1e-9]), [1.0, 1.0]
    assert is_controllable(A, B)  # distance to uncontrollability ~5e-10 >> default tol
    modes = uncontrollable_modes(A, B, tol=1e-6)
    assert modes.size == 1 and abs(modes[0] - 1.0) < 1e-6


def test_negative_tolerance_is_rejected():
    with pytest.raises(ControlInputError, match="tol must be a finite, zero or positive"):
        uncontrollable_modes(*DOUBLE_INTEGRATOR, tol=-1.0)


def test_pbh_rejects_mismatched_shapes():
    with pytest.raises(ControlInputError, match="B has the wrong number of rows"):
        is_controllable(np.eye(3), [1, 1])


@SETTINGS
@given(uncontrollable_systems())
def test_pbh_finds_the_uncontrollable_modes_with_multiplicity(system):
    A, B, expected, _ = system
    assert_same_multiset(uncontrollable_modes(A, B), expected, 1e-6)
    assert is_controllable(A, B) == (expected.size == 0)


@SETTINGS
@given(uncontrollable_systems())
def test_uncontrollable_modes_are_invariant_under_similarity(system):
    A, B, expected, rng = system
    A_hat, B_hat, _, _ = similarity_transform(A, B, well_conditioned(rng, A.shape[0]))
    assert_same_multiset(uncontrollable_modes(A_hat, B_hat), expected, 1e-6)


@SETTINGS
@given(controllable_systems())
def test_controllability_is_invariant_under_similarity(system):
    A, B, rng = system
    assert is_controllable(A, B)
    A_hat, B_hat, _, _ = similarity_transform(A, B, well_conditioned(rng, A.shape[0]))
    assert is_controllable(A_hat, B_hat)
    assert_same_multiset(np.linalg.eigvals(A_hat), np.linalg.eigvals(A), 1e-6)


# ------------------------------------------------------------------- output controllability
def test_output_ctrb_layout():
    A, B = [[1, 2], [3, 4]], [5, 7]
    np.testing.assert_array_equal(output_ctrb(A, B, [1, 0], [[2]]), [[5, 19, 2]])
    assert output_ctrb(np.eye(3), np.ones((3, 2)), np.ones((2, 3))).shape == (2, 3 * 2 + 2)


def test_output_controllable_with_fewer_outputs_than_states():
    # p = 1 < n = 2: rank n (the notes' erratum) is impossible, rank p = 1 is reached
    A, B = DOUBLE_INTEGRATOR
    Mo = output_ctrb(A, B, [1, 0])
    assert np.linalg.matrix_rank(Mo) == 1 < len(A)
    assert is_output_controllable(A, B, [1, 0])


def test_output_not_controllable_when_c_sees_only_unreachable_states():
    A, B, C = np.diag([-1.0, -2.0]), [1, 0], [0, 1]
    assert not is_output_controllable(A, B, C)
    assert is_output_controllable(A, B, C, [[1.0]])  # a direct feedthrough reaches it


@pytest.mark.parametrize("theta", [0.3, 1.0, 2.5])
def test_output_not_controllable_in_rotated_coordinates(theta):
    # the same system as above in x_hat = Q x: C Q_c is rounding (1e-16), not a reachable output
    Q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    A, B, C = Q @ np.diag([-1.0, -2.0]) @ Q.T, Q @ [[1.0], [0.0]], np.array([[0.0, 1.0]]) @ Q.T
    assert not is_output_controllable(A, B, C)
    assert is_output_controllable(A, B, C, [[1.0]])
    assert is_output_controllable(A, B, np.array([[1.0, 1.0]]) @ Q.T)


def test_output_not_controllable_with_unreachable_block_mixed_in():
    rng = np.random.default_rng(4)
    Q, _ = np.linalg.qr(rng.standard_normal((4, 4)))
    A = np.block([[rng.standard_normal((2, 2)), rng.standard_normal((2, 2))],
                  [np.zeros((2, 2)), np.diag([-1.0, -3.0])]])
    B = np.vstack([rng.standard_normal((2, 1)), np.zeros((2, 1))])
    C = np.hstack([np.zeros((2, 2)), rng.standard_normal((2, 2))])
    for p in (1, 2):
        assert not is_output_controllable(Q @ A @ Q.T, Q @ B, C[:p] @ Q.T)


def test_output_controllability_with_two_outputs():
    A = np.diag([-1.0, -2.0, -3.0])
    assert is_output_controllable(A, [1, 1, 0], [[1, 0, 0], [0, 1, 0]])
    assert not is_output_controllable(A, [1, 1, 0], [[1, 0, 0], [0, 0, 1]])


def test_output_controllability_rejects_bad_d():
    with pytest.raises(ControlInputError, match=r"D must have shape \(outputs, inputs\)"):
        is_output_controllable(*DOUBLE_INTEGRATOR, [1, 0], [[1, 2]])


@SETTINGS
@given(controllable_systems(), st.integers(1, 3))
def test_output_controllability_agrees_with_rank_of_output_ctrb(system, p):
    A, B, rng = system
    n, m = B.shape
    C = rng.integers(-2, 3, (p, n)).astype(float)
    D = rng.integers(-1, 2, (p, m)).astype(float) * rng.integers(0, 2)
    expected = np.linalg.matrix_rank(output_ctrb(A, B, C, D)) == p
    assert is_output_controllable(A, B, C, D) == expected


# -------------------------------------------------------------------- similarity transforms
def test_similarity_transform_convention_x_hat_is_p_x():
    A, B = np.array([[0.0, 1], [-2, -3]]), np.array([[0.0], [1]])
    C, D = np.array([[1.0, 0]]), [[0.5]]
    P = np.array([[1.0, 2], [0, 1]])
    A_hat, B_hat, C_hat, D_hat = similarity_transform(A, B, P, C, D)
    P_inv = np.linalg.inv(P)
    np.testing.assert_allclose(A_hat, P @ A @ P_inv, atol=1e-14)
    np.testing.assert_allclose(B_hat, P @ B, atol=1e-14)
    np.testing.assert_allclose(C_hat, C @ P_inv, atol=1e-14)
    np.testing.assert_array_equal(D_hat, D)


def test_complex_arrays_and_lists_give_the_same_answer():
    # a complex ndarray used to lose its imaginary part on the way in (numpy only warns)
    P = [[1, 1j], [1j, 1]]
    A, B = [[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0]
    from_list, from_array = similarity_transform(A, B, P), similarity_transform(A, B, np.array(P))
    for a, b in zip(from_list[:2], from_array[:2], strict=True):
        np.testing.assert_allclose(a, b)
    assert np.iscomplexobj(from_array[0]) and np.abs(from_array[0].imag).max() > 0.1
    np.testing.assert_allclose(uncontrollable_modes(np.diag([1j, -1j]), [1, 1]),
                               uncontrollable_modes([[1j, 0], [0, -1j]], [1, 1]))


def test_similarity_transform_without_c_returns_none():
    assert similarity_transform(*DOUBLE_INTEGRATOR, np.eye(2))[2:] == (None, None)


def test_similarity_transform_rejects_singular_p():
    with pytest.raises(ControlInputError, match="P is singular"):
        similarity_transform(*DOUBLE_INTEGRATOR, [[1, 2], [2, 4]])


def test_similarity_transform_rejects_wrong_shape():
    with pytest.raises(ControlInputError, match=r"expected \(2, 2\)"):
        similarity_transform(*DOUBLE_INTEGRATOR, np.eye(3))


def test_similarity_transform_warns_for_ill_conditioned_p():
    with pytest.warns(IllConditionedWarning, match="cond = 1.0e\\+12"):
        similarity_transform(*DOUBLE_INTEGRATOR, np.diag([1.0, 1e-12]))


def test_similarity_transform_accepts_an_invertible_p_with_cond_1e15():
    # Guards the singularity threshold n eps s_max: cond(P) = 1e15 is ill-conditioned (a
    # warning) but invertible; A_hat[i, j] = p_i a_ij / p_j for a diagonal P.
    A, p = np.array([[1.0, 2], [3, 4]]), np.array([1.0, 1e-15])
    with pytest.warns(IllConditionedWarning):
        A_hat, _, _, _ = similarity_transform(A, [1, 1], np.diag(p))
    np.testing.assert_allclose(A_hat, p[:, None] * A / p[None, :], rtol=1e-12)


def test_well_conditioned_transform_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        similarity_transform(*DOUBLE_INTEGRATOR, [[1, 1], [0, 1]])


# ----------------------------------------------------------------------------- canonical form
def test_canonical_form_of_the_spring_mass_damper_is_itself():
    Ac, Bc, T = controllable_canonical_form([[0, 1], [-3, -2]], [0, 1])
    np.testing.assert_allclose(Ac, [[0, 1], [-3, -2]], atol=1e-14)
    np.testing.assert_array_equal(Bc, [[0], [1]])
    np.testing.assert_allclose(T, np.eye(2), atol=1e-14)


@SETTINGS
@given(controllable_systems(max_inputs=1))
def test_canonical_form_properties(system):
    A, B, _ = system
    n = A.shape[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IllConditionedWarning)
        Ac, Bc, T = controllable_canonical_form(A, B)
    # structure: ones on the superdiagonal, last row -a, Bc = e_n
    np.testing.assert_array_equal(Ac[:-1], np.eye(n, k=1)[:-1])
    np.testing.assert_array_equal(Bc.ravel(), np.eye(n)[-1])
    np.testing.assert_allclose(Ac[-1], -np.poly(A)[:0:-1], atol=1e-8 * max(1, np.abs(A).max()) ** n)
    # x_hat = T x: Ac = T A T^-1, Bc = T B (checked without inverting: Ac T = T A)
    scale = np.linalg.norm(T) * max(1.0, np.linalg.norm(A))
    np.testing.assert_allclose(Ac @ T, T @ A, atol=1e-8 * scale)
    np.testing.assert_allclose(T @ B, Bc, atol=1e-8 * np.linalg.norm(T) * np.linalg.norm(B))
    # eigenvalues and controllability are invariant
    assert is_controllable(Ac, Bc)
    assert np.allclose(np.poly(Ac), np.poly(A), atol=1e-8 * max(1, np.abs(A).max()) ** n)


def test_canonical_form_rejects_multi_input():
    with pytest.raises(ControlInputError, match="single input"):
        controllable_canonical_form(np.eye(2), np.eye(2))


def test_canonical_form_rejects_uncontrollable_pair():
    with pytest.raises(NotControllableError, match="not controllable") as info:
        controllable_canonical_form([[-1, 0], [0, -2]], [1, 0])
    np.testing.assert_allclose(info.value.modes, [-2.0])


def test_an_exactly_singular_m_a_is_refused():
    # Guards the zero-pivot check of _last_row_of_inverse: A B underflows to 0, so M_A is
    # exactly singular in floating point although the PBH test (relative to ||[A, B]||) finds
    # the pair controllable; the canonical form must say so instead of returning inf/NaN.
    A, B = [[0, 1e-170], [0, 0]], [0, 1e-170]
    assert is_controllable(A, B)
    with pytest.warns(IllConditionedWarning), \
            pytest.raises(ControlInputError, match="exactly singular"):
        controllable_canonical_form(A, B)


def test_uncontrollable_complex_pairs_are_exact_conjugates_in_sorted_order():
    # each member of a pair is found separately, with real parts that differ in the last
    # digits, so the +imag member came first about a third of the time
    rng = np.random.default_rng(1)
    for _ in range(30):
        A22 = rng.integers(-3, 4, (3, 3)).astype(float)
        A = np.block([[np.array([[-1.0]]), rng.integers(-3, 4, (1, 3))], [np.zeros((3, 1)), A22]])
        Q, _ = np.linalg.qr(rng.standard_normal((4, 4)))
        modes = uncontrollable_modes(Q @ A @ Q.T, Q @ np.array([1.0, 0, 0, 0]))
        assert_same_multiset(modes, np.linalg.eigvals(A22), 1e-6)
        np.testing.assert_array_equal(modes, modes[np.lexsort((modes.imag, modes.real))])
        upper = modes[modes.imag > 0]
        np.testing.assert_array_equal(np.conj(upper), modes[modes.imag < 0])


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_the_default_tolerance_is_the_documented_one():
    # Default tol = (n + m) * eps * ||[A, B]||_2 (the docstring). First the formula itself, on
    # a pair where n + m, n, the 2-norm, the Frobenius norm and ||A|| all differ; then two modes
    # 1 and 1 + d driven by one input, as far from uncontrollable as sigma ~ d / 2: d sweeps
    # the distance through the default tolerance, where the verdicts with tol=None and with
    # the documented formula must agree
    from ctrlnb.controllability import _default_tol

    A, B = np.array([[1.0, 2.0], [0.0, 3.0]]), np.array([[4.0, 0.0], [5.0, 1.0]])
    assert _default_tol(A, B) == pytest.approx(
        4 * np.finfo(float).eps * np.linalg.svd(np.hstack([A, B]), compute_uv=False)[0],
        rel=1e-12, abs=0)              # abs=0: approx's default abs=1e-12 dwarfs a tol of 7e-15
    verdicts = set()
    for d in (1e-15, 3e-15, 1e-14, 3e-14, 1e-12):
        A, B = np.diag([1.0, 1.0 + d]), np.array([[1.0], [1.0]])
        n, m = B.shape
        tol = (n + m) * np.finfo(float).eps * np.linalg.norm(np.hstack([A, B]), 2)
        verdict = is_controllable(A, B)
        assert verdict == is_controllable(A, B, tol=tol), d
        verdicts.add(verdict)
    assert verdicts == {True, False}          # the sweep crossed the tolerance


def test_zero_tolerance_still_finds_an_exactly_unreachable_mode():
    # "A mode lambda is uncontrollable when the smallest singular value of
    # [A - lambda I, B] is at most tol": with tol = 0 a mode no input touches (singular value
    # exactly 0) is still uncontrollable, with its multiplicity for the undriven Jordan block
    np.testing.assert_array_equal(uncontrollable_modes(np.diag([-1.0, -2.0]), [1, 0], tol=0),
                                  [-2.0])
    np.testing.assert_array_equal(uncontrollable_modes([[-1, 1], [0, -1]], [0, 0], tol=0.0),
                                  [-1.0, -1.0])
    assert not is_controllable(np.diag([-1.0, -2.0]), [1, 0], tol=0)


def test_similarity_transform_warns_just_above_1e10():
    # The Warns section: IllConditionedWarning if cond(P) > 1e10; cond = 3e10 is
    # past it (and loses ~10 digits), cond = 3e9 is not
    with pytest.warns(IllConditionedWarning, match=r"cond = 3\.0e\+10 > 1e\+10"):
        similarity_transform(*DOUBLE_INTEGRATOR, np.diag([1.0, 1.0 / 3e10]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        similarity_transform(*DOUBLE_INTEGRATOR, np.diag([1.0, 1.0 / 3e9]))


# Scale (an audit): the default tolerance is relative to ||[A, B]||, so units decided verdicts

def test_a_verdict_that_rests_on_the_units_is_kept_with_a_warning():
    # the double integrator with x1 in other units: [[0, 1e200], [0, 0]], B = [0, 1] is "not
    # controllable" with the default tolerance, its input 1e-200 of ||[A, B]||; rescaled, the
    # input reaches every mode: the verdict stands, and a warning says it rests on the units
    A, B = [[0, 1e200], [0, 0]], [0, 1]
    with pytest.warns(IllConditionedWarning, match=r"is_controllable: the PBH test finds that "
                      r"the input does not reach 2 of the 2 modes of A \(\[0, 0\]\), with a "
                      r"tolerance relative to \|\|\[A, B\]\|\| = 1e\+200\. Rescaled .* the "
                      r"input reaches them all\. So the verdict rests on"):
        assert not is_controllable(A, B)
    with pytest.warns(IllConditionedWarning, match="uncontrollable_modes: the PBH test finds"):
        assert uncontrollable_modes(A, B).size == 2
    with pytest.warns(IllConditionedWarning, match="is_output_controllable: the PBH test"):
        is_output_controllable(A, B, [1, 0])
    # a coupling that is rounding noise looks the same rescaled: it stays unreachable, and
    # acker refuses rather than return a gain of 1e17 (the review's case)
    noise = [[0, 0], [0.1 + 0.2 - 0.3, 0]]
    with pytest.warns(IllConditionedWarning, match=r"does not reach 1 of the 2 modes of A "
                      r"\(\[0\]\).* the input reaches it\. .*0\.1 \+ 0\.2 - 0\.3"):
        np.testing.assert_array_equal(uncontrollable_modes(noise, [1, 0]), [0.0])
    with pytest.raises(NotControllableError), pytest.warns(IllConditionedWarning):
        acker(noise, [1, 0], [-1, -2])
    # some reached there and some not: the message says which are still not reached
    A3 = [[0, 1e200, 0], [0, 0, 0], [0, 0, -1]]
    with pytest.warns(IllConditionedWarning, match=r"reaches 2 of them; it still does not "
                                                   r"reach \[-1\]\."):
        assert uncontrollable_modes(A3, [0, 1, 0]).size == 3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert uncontrollable_modes(A, B, tol=10.0).size > 0     # a given tol: no retest
        # truly uncontrollable pairs, at any scale, raise no warning: the retest agrees
        for c in (1e-200, 1.0, 1e200):
            np.testing.assert_array_equal(uncontrollable_modes(c * np.diag([-1.0, -2.0]),
                                                               [c, 0]), [-2.0 * c])
            assert not is_controllable(c * np.eye(2), [c, c])


def test_entries_near_the_largest_float_do_not_overflow_the_pbh_test():
    # acker([[1.5e308]], [1], ...) found the mode "inf" unreachable (the norms overflowed)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert is_controllable([[1.5e308]], [[1e308]])
        assert is_controllable([[1.5e308, 0], [0, -1.5e308]], [[1e308], [1e308]])
        # an input of 1 beside 1.5e308 is at the rounding level: not reached, and named
        assert not is_controllable([[1.5e308]], [[1.0]])
    assert not [w for w in seen if w.category is RuntimeWarning]
    assert [str(w.message).split(" (")[1][:9] for w in seen] == ["[1.5e+308"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_allclose(uncontrollable_modes(np.diag([1.5e308, -1e308]), [1e308, 0]),
                                   [-1e308])


def test_similarity_transform_refuses_a_p_that_numpy_calls_rank_deficient():
    # The error's own advice is np.linalg.matrix_rank(P) == n: a P of rank 3 by that test
    # (smallest singular value 2.5 eps, below numpy's 4 eps s_max) must be refused, not
    # transformed with a cond(P) ~ 2e15 warning
    P = np.diag([1.0, 1.0, 1.0, 2.5 * np.finfo(float).eps])
    assert np.linalg.matrix_rank(P) == 3
    with pytest.raises(ControlInputError, match="P is singular"):
        similarity_transform(np.eye(4), np.ones(4), P)
