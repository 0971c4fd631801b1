"""Set-point error, integrator and actuator augmentation (ctrlnb.tracking)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb import (
    ControlInputError,
    IllConditionedWarning,
    Step,
    acker,
    augment_actuator,
    augment_integrator,
    simulate_feedback,
    stack,
    steady_state_error,
)
from ctrlnb.examples import smd_with_integrator, smd_with_integrator_and_actuator

SMD_A = np.array([[0.0, 1.0], [-3.0, -2.0]])
SMD_B = np.array([[0.0], [1.0]])
HYP = settings(max_examples=60, derandomize=True, deadline=None)


def companion_gain(a_coeffs, poles):
    """Gain for a companion-form plant: desired minus open-loop coefficients (hand formula)."""
    desired = np.real(np.poly(poles))[1:][::-1]      # [c0, c1, ..., c_{n-1}]
    return (desired - np.asarray(a_coeffs, float))[None, :]


def test_notes_steady_state_error_is_half_the_set_point():
    e_ss = steady_state_error(SMD_A, SMD_B, [3, 3], [4, 0])
    np.testing.assert_allclose(e_ss, [-2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.array([4.0, 0.0]) + e_ss, [2.0, 0.0], atol=1e-12)


def test_hand_gain_matches_notes():
    np.testing.assert_allclose(companion_gain([3, 2], [-2, -3]), [[3, 3]])


def test_no_error_when_set_point_is_an_equilibrium():
    # double integrator: A x_des = 0 for x_des = [1, 0], so the error vanishes
    e = steady_state_error([[0, 1], [0, 0]], [0, 1], [6, 5], [1, 0])
    np.testing.assert_allclose(e, [0, 0], atol=1e-14)


@HYP
@given(a0=st.integers(1, 20), a1=st.integers(-5, 10), r=st.integers(1, 10),
       scales=st.lists(st.floats(1.0, 50.0), min_size=2, max_size=5, unique=True))
def test_larger_gains_shrink_the_error_but_never_remove_it(a0, a1, r, scales):
    A = np.array([[0.0, 1.0], [-a0, -a1]])
    errors = []
    for c in sorted(scales):
        K = companion_gain([a0, a1], [-2 * c, -3 * c])
        e = steady_state_error(A, SMD_B, K, [r, 0])
        # closed form: e1 = -a0 r / (a0 + k1)
        assert e[0] == pytest.approx(-a0 * r / (a0 + K[0, 0]), rel=1e-9)
        errors.append(abs(e[0]))
    assert all(err > 0 for err in errors)
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False))


def test_singular_closed_loop_raises_with_advice():
    with pytest.raises(ControlInputError, match="closed-loop pole at 0.*away from 0"):
        steady_state_error(SMD_A, SMD_B, [-3, 0], [4, 0])


def test_nearly_singular_closed_loop_warns():
    with pytest.warns(IllConditionedWarning, match="nearly singular"):
        steady_state_error(SMD_A, SMD_B, [-3 + 1e-12, 0], [4, 0])


def test_well_conditioned_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        steady_state_error(SMD_A, SMD_B, [3, 3], [4, 0])


@pytest.mark.parametrize("K, x_des, match", [
    ([3, 3, 3], [4, 0], "K has the wrong number of columns"),
    ([[3, 3], [1, 1]], [4, 0], "K has the wrong number of rows"),
    ([3, 3], [4, 0, 0], "x_des must have 2 entries"),
    ([3, np.nan], [4, 0], "NaN"),
])
def test_steady_state_error_bad_inputs(K, x_des, match):
    with pytest.raises(ControlInputError, match=match):
        steady_state_error(SMD_A, SMD_B, K, x_des)


def test_augment_integrator_matches_the_notes():
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, SMD_B)
    A_notes, B_notes = smd_with_integrator()
    np.testing.assert_array_equal(A_aug, A_notes)
    np.testing.assert_array_equal(B_aug, B_notes)
    np.testing.assert_array_equal(B_ref, [[-1.0], [0.0], [0.0]])


def test_integrator_gain_24_23_7():
    A_aug, B_aug, _ = augment_integrator(SMD_A, SMD_B)
    # A_aug is in companion form with characteristic polynomial s^3 + 2 s^2 + 3 s + 0
    np.testing.assert_allclose(np.poly(A_aug), [1, 2, 3, 0], atol=1e-12)
    K = companion_gain([0, 3, 2], [-2, -3, -4])
    np.testing.assert_allclose(K, [[24, 23, 7]])
    poles = np.sort(np.linalg.eigvals(A_aug - B_aug @ K).real)
    np.testing.assert_allclose(poles, [-4, -3, -2], atol=1e-9)


def test_integrator_gain_agrees_with_place():
    from ctrlnb import place

    A_aug, B_aug, _ = augment_integrator(SMD_A, SMD_B)
    np.testing.assert_allclose(place(A_aug, B_aug, [-2, -3, -4]), [[24, 23, 7]], atol=1e-9)


@pytest.mark.parametrize("C", [1, [0, 1], [[0.0, 1.0]]])
def test_integrator_tracks_a_chosen_output(C):
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, SMD_B, C=C)
    np.testing.assert_array_equal(A_aug[0], [0, 0, 1])
    assert B_ref.shape == (3, 1)


def test_integrator_with_two_outputs():
    A = np.diag([-1.0, -2.0, -3.0])
    B = np.eye(3)[:, :2]
    A_aug, B_aug, B_ref = augment_integrator(A, B, C=[[1, 0, 0], [0, 1, 0]])
    assert A_aug.shape == (5, 5) and B_aug.shape == (5, 2) and B_ref.shape == (5, 2)
    np.testing.assert_array_equal(B_ref[:2], -np.eye(2))
    np.testing.assert_array_equal(A_aug[2:, 2:], A)


@pytest.mark.parametrize("C, match", [(5, "must be in 0..1"), ([1, 0, 0], "columns")])
def test_integrator_bad_output(C, match):
    with pytest.raises(ControlInputError, match=match):
        augment_integrator(SMD_A, SMD_B, C=C)


def test_integrator_removes_the_steady_state_error():
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, SMD_B)
    K = companion_gain([0, 3, 2], [-2, -3, -4])
    t = np.linspace(0, 15, 301)
    res = simulate_feedback(A_aug, B_aug, K, [0, 0, 0], t, x_ref=stack(0, Step(4.0), 0),
                            disturbance=Step(4.0), E=B_ref)
    assert not res.diverged
    assert res.x[-1, 1] == pytest.approx(4.0, abs=1e-6)
    # without the integrator the same plant settles at half the set point
    plain = simulate_feedback(SMD_A, SMD_B, [3, 3], [0, 0], t, x_ref=[4, 0])
    assert plain.x[-1, 0] == pytest.approx(2.0, abs=1e-6)


def test_augment_actuator_matches_the_notes_code():
    A_aug, B_aug, _ = augment_integrator(SMD_A, SMD_B)
    A_act, B_act = augment_actuator(A_aug, B_aug, 5.0)
    A_ex, B_ex = smd_with_integrator_and_actuator(5.0)
    np.testing.assert_array_equal(A_act, A_ex)
    np.testing.assert_array_equal(B_act, B_ex)
    # erratum: the input vector is [0; 0; 0; k_u], not [0; 0; 0; 1]
    assert B_act[-1, 0] == 5.0


def test_augment_actuator_multi_input():
    A_act, B_act = augment_actuator(np.zeros((2, 2)), np.eye(2), 2.0)
    np.testing.assert_array_equal(A_act[2:, 2:], -2 * np.eye(2))
    np.testing.assert_array_equal(B_act[2:], 2 * np.eye(2))


@pytest.mark.parametrize("k_u", [0, -1, np.inf, "fast"])
def test_augment_actuator_rejects_bad_bandwidth(k_u):
    with pytest.raises(ControlInputError, match="k_u"):
        augment_actuator(SMD_A, SMD_B, k_u)


def test_steady_state_error_of_a_number_is_the_first_states_and_has_no_negative_zero():
    A, B, K = [[0.0, 1.0], [-3.0, -2.0]], [0.0, 1.0], [3.0, 3.0]
    e = steady_state_error(A, B, K, 4)
    np.testing.assert_array_equal(e, steady_state_error(A, B, K, [4.0, 0.0]))
    assert not np.signbit(e[1])                     # 0.0, not -0.0 (printed as "-0.")


def test_no_steady_state_error_for_an_unstable_or_oscillating_loop():
    # K = [-10, 0]: poles -3.83 and +1.83; the formula gives [1.714, 0], an equilibrium the
    # state runs away from (a review found it returned as the answer)
    with pytest.raises(ControlInputError, match=r"not stable.*\[1\.828\].*\[1\.7143, 0\.0\].*"
                                                r"moves away.*negative real part"):
        steady_state_error(SMD_A, SMD_B, [[-10, 0]], [4, 0])
    with pytest.raises(ControlInputError, match=r"\[0-1j, 0\+1j\].*oscillates"):   # s^2 + 1
        steady_state_error(SMD_A, SMD_B, [[-2, -2]], [4, 0])
    # the boundary allows for the rounding of each eigenvalue, not 1e-9 of the largest one:
    # a slow pole beside a fast one, and a pole at -5e-13 computed to 1e-16, are stable
    e = steady_state_error(np.diag([-1e-3, -2e6]), np.eye(2), np.zeros((2, 2)), [1, 1])
    np.testing.assert_allclose(e, [-1, -1])
    with pytest.warns(IllConditionedWarning, match="nearly singular"):
        steady_state_error(SMD_A, SMD_B, [-3 + 1e-12, 0], [4, 0])


def test_integrator_reference_input_has_no_negative_zero():
    _, _, B_ref = augment_integrator(np.diag([-1.0, -2.0, -3.0]), np.eye(3),
                                     C=[[1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(B_ref[:2], -np.eye(2))
    assert not np.any(np.signbit(B_ref[B_ref == 0]))          # 0., not -0. off the diagonal


# ------------------------------------------------- a constant disturbance (instructor review)
@HYP
@given(poles=st.lists(st.floats(-6, -0.5), min_size=2, max_size=2),
       x1=st.floats(-5, 5), d=st.floats(-5, 5))
def test_error_under_a_constant_load_equals_the_simulated_final_state(poles, x1, d):
    """e_ss = -(A - BK)^-1 (A x_des + B d), against an exact simulation with the same load, and
    the symbolic formula in exact arithmetic."""
    import sympy as sp

    from ctrlnb import place
    from ctrlnb.symbolic import steady_state_error as sym_error

    poles = [poles[0], poles[1] - 0.5]                    # distinct, for place
    K = place(SMD_A, SMD_B, poles)
    e = steady_state_error(SMD_A, SMD_B, K, [x1, 0.0], disturbance=d)
    t = np.linspace(0, 40 / min(abs(p) for p in poles), 401)
    run = simulate_feedback(SMD_A, SMD_B, K, [0.0, 0.0], t, x_ref=[x1, 0.0], disturbance=d)
    np.testing.assert_allclose(run.x[-1], np.array([x1, 0.0]) + e, atol=1e-7)
    exact = sym_error(sp.Matrix(SMD_A), sp.Matrix(SMD_B), sp.Matrix(K), [x1, 0.0],
                      disturbance=d)
    np.testing.assert_allclose(np.array(exact, dtype=float).ravel(), e, atol=1e-9)


def test_a_load_through_its_own_matrix_and_on_every_column():
    K = [[3.0, 3.0]]
    E = [[0.0, 1.0], [1.0, 0.0]]                          # the load, and a velocity push
    e = steady_state_error(SMD_A, SMD_B, K, [4, 0], disturbance=[1.5, 0.0], E=E)
    np.testing.assert_allclose(e, steady_state_error(SMD_A, SMD_B, K, [4, 0], disturbance=1.5))
    both = steady_state_error(SMD_A, SMD_B, K, [4, 0], disturbance=2.0, E=E)   # 2 on each
    np.testing.assert_allclose(both, -np.linalg.solve(SMD_A - SMD_B @ K,
                                                      SMD_A @ [4, 0] + np.array(E) @ [2, 2]))
    np.testing.assert_array_equal(steady_state_error(SMD_A, SMD_B, K, [4, 0], disturbance=0.0),
                                  steady_state_error(SMD_A, SMD_B, K, [4, 0]))


@pytest.mark.parametrize("kwargs, match", [
    ({"E": [[0.0], [1.0]]}, "without a disturbance"),
    ({"disturbance": [1.0, 2.0]}, "1 entry .one per column of E"),
    ({"disturbance": 1.0, "E": [[1.0, 2.0, 3.0]]}, "rows"),
    ({"disturbance": "1"}, "without quotes"),
    ({"disturbance": np.nan}, "finite"),
])
def test_bad_disturbances_are_named(kwargs, match):
    with pytest.raises(ControlInputError, match=match):
        steady_state_error(SMD_A, SMD_B, [[3.0, 3.0]], [4, 0], **kwargs)


def test_symbolic_bad_disturbances_are_named():
    from ctrlnb.symbolic import steady_state_error as sym_error

    for kwargs, match in [({"E": [[0], [1]]}, "without a disturbance"),
                          ({"disturbance": [1, 2]}, "1 entry "),
                          ({"disturbance": 1, "E": [[1, 2, 3]]}, "2 rows")]:
        with pytest.raises(ControlInputError, match=match):
            sym_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0], **kwargs)


def test_symbolic_and_numeric_errors_agree_with_a_matrix_E_and_each_form_of_d():
    import sympy as sp

    from ctrlnb.symbolic import steady_state_error as sym_error

    E = [[1.0, 0.0], [0.0, 1.0]]
    for d in ([1.0, 2.0], 2.0, np.float64(2.0), np.array(2.0)):
        numeric = steady_state_error(SMD_A, SMD_B, [[3.0, 3.0]], [4, 0], disturbance=d, E=E)
        exact = sym_error(sp.Matrix(SMD_A), sp.Matrix(SMD_B), [3, 3], [4, 0], disturbance=d,
                          E=E)
        np.testing.assert_allclose(np.array(exact, dtype=float).ravel(), numeric, atol=1e-12)
    # the integrator loop: the reference through B_ref, a load through B_aug; x1 is exact
    A_i, B_i, B_ref = augment_integrator(SMD_A, SMD_B)
    e = steady_state_error(A_i, B_i, [[24, 23, 7]], [0, 4, 0], disturbance=[4, 1.5],
                           E=np.hstack([B_ref, B_i]))
    t = np.linspace(0, 30, 301)
    run = simulate_feedback(A_i, B_i, [[24, 23, 7]], [0, 0, 0], t, x_ref=[0, 4, 0],
                            disturbance=[4, 1.5], E=np.hstack([B_ref, B_i]))
    np.testing.assert_allclose(run.x[-1] - [0, 4, 0], e, atol=1e-9)
    np.testing.assert_allclose(e, [-(12 - 1.5) / 24, 0, 0])


def test_a_signal_or_a_complex_disturbance_is_refused_with_what_to_pass():
    from ctrlnb import Sinusoid
    from ctrlnb.symbolic import steady_state_error as sym_error

    with pytest.raises(ControlInputError, match="Pass its level: disturbance=1.5"):
        steady_state_error(SMD_A, SMD_B, [[3, 3]], [4, 0], disturbance=Step(1.5))
    with pytest.raises(ControlInputError, match="simulate it"):
        steady_state_error(SMD_A, SMD_B, [[3, 3]], [4, 0], disturbance=Sinusoid(1.0))
    for d in (1j, __import__("sympy").I):
        with pytest.raises(ControlInputError, match="must be real"):
            sym_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0], disturbance=d)
    with pytest.raises(ControlInputError, match="one column"):        # as numeric
        sym_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0], disturbance=[[1, 2]],
                  E=[[1, 0], [0, 1]])
    with pytest.raises(ControlInputError, match="2 entries"):        # as numeric: no spread
        sym_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0], disturbance=[1.5],
                  E=[[1, 0], [0, 1]])


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_the_nearly_singular_warning_starts_at_cond_1e10():
    # Warns: "If cond(A - BK) > 1e10". K = [-3 + d, 0] leaves a closed-loop pole at
    # about -d / 2 next to -2, so cond(A - BK) ~ 5 / d: 1.7e10 for d = 3e-10 (warn), 1.7e9 for
    # d = 3e-9 (quiet); both loops are stable (poles ~ -d/2 and -2), so e_ss exists
    d = 3e-10
    assert np.linalg.cond(SMD_A - SMD_B @ [[-3 + d, 0]]) > 1e10
    with pytest.warns(IllConditionedWarning, match="nearly singular"):
        e = steady_state_error(SMD_A, SMD_B, [[-3 + d, 0]], [4, 0])
    assert e[0] == pytest.approx(-3 * 4 / (3 + (-3 + d)), rel=1e-5)    # -a0 r / (a0 + k1)
    assert e[1] == 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        steady_state_error(SMD_A, SMD_B, [[-3 + 10 * d, 0]], [4, 0])


def test_an_integrator_index_one_past_the_last_state_is_refused():
    # "an int i tracks state x[i], counted from 0": for n = 2 the indices are 0 and
    # 1; C = 2 is refused with the range, not an IndexError
    with pytest.raises(ControlInputError, match=r"must be in 0\.\.1 for n = 2 states; got 2"):
        augment_integrator(SMD_A, SMD_B, C=2)
    A_aug, _, _ = augment_integrator(SMD_A, SMD_B, C=1)            # the last valid index
    np.testing.assert_array_equal(A_aug[0], [0, 0, 1])


def test_a_pole_below_n_eps_of_the_others_counts_as_singular():
    # Guards the singularity threshold cond(A - BK) > 1 / (n eps): A - BK = diag(-1, -1e-16)
    # has cond 1e16 > 1 / (2 eps) = 2.3e15, so it is "singular", not a stable loop nor merely
    # "not stable" (what a 100x looser threshold lets it fall through to)
    with pytest.raises(ControlInputError, match="A - BK is singular"):
        steady_state_error(np.diag([-1.0, -1e-16]), [1, 0], [0, 0], [1, 1])


def test_a_one_state_plant_takes_a_number_as_its_output_row():
    # Guards the n > 1 of the "a number is not an output row" refusal: for n = 1, C = 2.0 is
    # the 1 x 1 row [[2.0]] (y = 2 x), so A_aug = [[0, 2], [0, a]]
    A_aug, _, _ = augment_integrator([[-1.0]], [1.0], C=2.0)
    np.testing.assert_array_equal(A_aug, [[0, 2], [0, -1]])


def test_the_nearly_singular_warning_names_the_pole_near_0():
    # poles -1e-10 and -3 (s^2 + (3 + 1e-10) s + 3e-10 on the double integrator): the
    # warning must point at the slow pole, not at the fast one
    with pytest.warns(IllConditionedWarning, match=r"a closed-loop pole at -1e-10 is close to 0"):
        steady_state_error([[0, 1], [0, 0]], [0, 1], [3e-10, 3 + 1e-10], [1, 0])


@pytest.mark.parametrize("scale", [1e5, 1e8, 1e12])
def test_a_fast_loop_is_not_called_nearly_singular(scale):
    # poles -scale, -2 scale: A - BK = [[0, 1], [-2 scale^2 + 3, -3 scale + 2]] has cond ~ scale^2
    # from its scale alone (1e16 for 1e8: it was refused as "singular"; 1e5 warned "a pole at
    # -1e+05 is close to 0"); in other units it is well conditioned, and e_ss is exact
    from fractions import Fraction
    A, B = [[0, 1], [-3, -2]], [0, 1]
    K = acker(A, B, [-scale, -2 * scale])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = steady_state_error(A, B, K, [1, 1])
    k1, k2 = (Fraction(float(v)) for v in np.ravel(K))
    x2 = Fraction(-1)                          # row 1: x2 = -(A x_des)_1 = -1
    x1 = (Fraction(5) - (-2 - k2) * x2) / (-3 - k1)   # row 2: (-3-k1) x1 + (-2-k2) x2 = 5
    np.testing.assert_allclose(e, [float(x1), float(x2)], rtol=1e-14)


def test_a_well_posed_loop_in_extreme_units_is_accepted():
    # [[-1, 1e30], [1e-30, -2]]: poles -0.38 and -2.6, cond 1e60 in these units and about 7
    # in others; e_ss = -(A)^-1 A x_des = -x_des exactly
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = steady_state_error([[-1, 1e30], [1e-30, -2]], [0, 1], [[0, 0]], [1, 0])
    np.testing.assert_allclose(e, [-1.0, 0.0], rtol=1e-15, atol=0)


def test_a_gain_that_nearly_cancels_the_plant_warns_in_any_units():
    # poles -1e-6, -2e-6: K ~ [-3, -2] cancels A's stiffness and damping, so A - BK =
    # [[0, 1], [-2e-12, -3e-6]] is well conditioned once rescaled, but its entries are
    # differences of numbers near 3 and 2: rounding of A and BK moves e_ss by ~1e-16 x 3e12
    K = acker(SMD_A, SMD_B, [-1e-6, -2e-6])
    with pytest.warns(IllConditionedWarning,
                      match=r"nearly singular \(condition number 3\.00e\+12"):
        steady_state_error(SMD_A, SMD_B, K, [1, 0])
