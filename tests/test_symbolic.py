"""Symbolic Ackermann, steady-state error and characteristic polynomial (ctrlnb.symbolic)."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ctrlnb
from ctrlnb import ControlInputError, NotControllableError
from ctrlnb import symbolic as sym
from ctrlnb.examples import spring_mass_damper

SMD_A, SMD_B = spring_mass_damper()            # the notes' spring-mass-damper

HYP = settings(max_examples=30, derandomize=True, deadline=None)
a0, a1, a2, p1, p2, p3, s = sp.symbols("a0 a1 a2 p1 p2 p3 s")
rationals = st.fractions(min_value=-6, max_value=6, max_denominator=4)
neg_rationals = st.fractions(min_value=-8, max_value=-1, max_denominator=3)


def test_symbolic_package_is_not_imported_by_ctrlnb():
    assert "symbolic" not in ctrlnb.__all__


def test_general_second_order_gain():
    A, B = sym.companion_plant(a0, a1)
    K = sym.acker(A, B, [p1, p2])
    assert K.shape == (1, 2)
    assert sp.expand(K[0] - (p1 * p2 - a0)) == 0
    assert sp.expand(K[1] - (-(p1 + p2) - a1)) == 0


def test_companion_plant_of_any_order_gives_the_bass_gura_gain():
    # K = (desired coefficients) - (plant coefficients), for x^(3) + a2 x" + a1 x' + a0 x = u
    A, B = sym.companion_plant(a0, a1, a2)
    assert sp.expand(sym.characteristic_polynomial(A, s) - (s**3 + a2 * s**2 + a1 * s + a0)) == 0
    K = sym.acker(A, B, [p1, p2, p3])
    desired = sp.Poly(sp.expand((s - p1) * (s - p2) * (s - p3)), s).all_coeffs()[::-1][:3]
    assert all(sp.expand(k - (d - a)) == 0
               for k, d, a in zip(K, desired, (a0, a1, a2), strict=True))
    # numbers: symbolic = ctrlnb.acker = python-control's place, [24, 20, 4] for -2, -3, -5
    A3, B3 = sym.companion_plant(6, 11, 6)
    K3 = sym.acker(A3, B3, [-2, -3, -5])
    assert K3 == sp.Matrix([[24, 20, 4]])
    numeric = ctrlnb.acker(np.array(A3, float), np.array(B3, float), [-2, -3, -5])
    np.testing.assert_allclose(numeric, np.array(K3, float), atol=1e-12)
    import control as ct
    np.testing.assert_allclose(ct.place(np.array(A3, float), np.array(B3, float),
                                        [-2, -3, -5]), numeric, atol=1e-9)
    assert sym.companion_plant(3, 2, 0, 0)[0].shape == (4, 4)


def test_double_integrator_gain_6_5():
    assert sym.acker([[0, 1], [0, 0]], [0, 1], [-2, -3]) == sp.Matrix([[6, 5]])
    assert sym.acker(*sym.companion_plant(0, 0), [-2, -3]) == sp.Matrix([[6, 5]])


def test_spring_mass_damper_numbers():
    A, B = sym.companion_plant(3, 2)
    K = sym.acker(A, B, [-2, -3])
    assert K == sp.Matrix([[3, 3]])
    assert sym.steady_state_error(A, B, K, [4, 0]) == sp.Matrix([-2, 0])


def test_characteristic_polynomial():
    A, _ = sym.companion_plant(a0, a1)
    assert sp.expand(sym.characteristic_polynomial(A, s) - (s ** 2 + a1 * s + a0)) == 0
    M = [[1, 2, 0], [0, 3, 1], [4, 0, -1]]
    coeffs = sp.Poly(sym.characteristic_polynomial(M, "s"), sp.Symbol("s")).all_coeffs()
    np.testing.assert_allclose([float(c) for c in coeffs], np.poly(np.array(M, float)),
                               atol=1e-10)


@HYP
@given(c0=rationals, c1=rationals, q1=neg_rationals, q2=neg_rationals)
def test_substituted_gain_equals_numeric(c0, c1, q1, q2):
    A, B = sym.companion_plant(a0, a1)
    K = sym.acker(A, B, [p1, p2])
    values = {a0: sp.Rational(c0), a1: sp.Rational(c1), p1: sp.Rational(q1), p2: sp.Rational(q2)}
    K_num = np.array(K.subs(values), dtype=float)
    A_num = np.array(A.subs(values), dtype=float)
    B_num = np.array(B, dtype=float)
    np.testing.assert_allclose(K_num, ctrlnb.acker(A_num, B_num, [float(q1), float(q2)]),
                               rtol=1e-9, atol=1e-9)
    poles = np.sort(np.linalg.eigvals(A_num - B_num @ K_num).real)
    np.testing.assert_allclose(poles, np.sort([float(q1), float(q2)]), atol=1e-6)


@HYP
@given(c0=st.fractions(1, 6, max_denominator=4), c1=rationals,
       k1=st.fractions(0, 10, max_denominator=3), k2=st.fractions(0, 10, max_denominator=3),
       r=st.integers(-5, 5))
def test_substituted_steady_state_error_equals_numeric(c0, c1, k1, k2, r):
    k1s, k2s, rs = sp.symbols("k1 k2 r")
    A, B = sym.companion_plant(a0, a1)
    e = sym.steady_state_error(A, B, [k1s, k2s], [rs, 0])
    values = {a0: sp.Rational(c0), a1: sp.Rational(c1), k1s: sp.Rational(k1),
              k2s: sp.Rational(k2), rs: r}
    e_num = np.array(e.subs(values), dtype=float).ravel()
    args = (np.array(A.subs(values), dtype=float), [0, 1], [float(k1), float(k2)], [r, 0])
    if not (c0 + k1 > 0 and c1 + k2 > 0):     # s^2 + (a1 + k2) s + (a0 + k1) is not Hurwitz
        with pytest.raises(ctrlnb.ControlInputError, match="no steady state"):
            ctrlnb.steady_state_error(*args)  # the formula's value is no steady state
        return
    np.testing.assert_allclose(e_num, ctrlnb.steady_state_error(*args), rtol=1e-9, atol=1e-12)


def test_general_third_order_companion_gain_is_small_and_right():
    A = sp.Matrix([[0, 1, 0], [0, 0, 1], [-a0, -a1, -a2]])
    B = sp.Matrix([0, 0, 1])
    K = sym.acker(A, B, [p1, p2, p3])
    desired = sp.Poly(sp.expand((s - p1) * (s - p2) * (s - p3)), s).all_coeffs()[::-1]
    expected = [desired[0] - a0, desired[1] - a1, desired[2] - a2]
    for k, e in zip(K, expected, strict=True):
        assert sp.expand(k - e) == 0
    assert sum(sp.count_ops(k) for k in K) < 40          # no expression swell


def test_integrator_augmented_gain_is_24_23_7():
    A_aug = sp.Matrix([[0, 1, 0], [0, 0, 1], [0, -3, -2]])
    assert sym.acker(A_aug, [0, 0, 1], [-2, -3, -4]) == sp.Matrix([[24, 23, 7]])


def test_non_companion_plant_with_symbols():
    # x1' = x2, x2' = -a0 x1 + b u (input gain b): K scales with 1/b
    b = sp.Symbol("b", nonzero=True)
    A = sp.Matrix([[0, 1], [-a0, 0]])
    K = sym.acker(A, sp.Matrix([0, b]), [p1, p2])
    assert sp.simplify(K[0] - (p1 * p2 - a0) / b) == 0
    assert sp.simplify(K[1] + (p1 + p2) / b) == 0


def test_symbolic_errors():
    A, B = sym.companion_plant(a0, a1)
    with pytest.raises(ControlInputError, match="poles must have n = 2"):
        sym.acker(A, B, [p1])
    with pytest.raises(ControlInputError, match="single input"):
        sym.acker(A, sp.eye(2), [p1, p2])
    with pytest.raises(NotControllableError, match="not controllable"):
        sym.acker(sp.diag(a0, a0), [1, 1], [p1, p2])
    with pytest.raises(ControlInputError, match="singular"):
        sym.steady_state_error(A, B, [-a0, 0], [1, 0])
    with pytest.raises(ControlInputError, match="square"):
        sym.characteristic_polynomial([[1, 2, 3]])
    with pytest.raises(ControlInputError, match="B has the wrong number of rows"):
        sym.acker(A, [0, 0, 1], [p1, p2])
    with pytest.raises(ControlInputError, match="K must have shape"):
        sym.steady_state_error(A, B, [1, 2, 3], [1, 0])


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_acker_on_a_plant_whose_controllability_matrix_is_not_symmetric():
    # Every plant in test_symbolic.py has a symmetric (Hankel) M_A, for which
    # [0 ... 0 1] M_A^-1 is the same row whether M_A^T y = e_n or M_A y = e_n is solved. Here
    # M_A = [[5, 19], [7, 43]]: the gain must equal ctrlnb.acker and place the poles exactly.
    A, B, lam = sp.Matrix([[1, 2], [3, 4]]), sp.Matrix([5, 7]), sp.Symbol("lam")
    K = sym.acker(A, B, [-2, -3])
    assert sp.expand((A - B * K).charpoly(lam).as_expr() - (lam**2 + 5 * lam + 6)) == 0
    np.testing.assert_allclose(np.array(K, dtype=float),
                               ctrlnb.acker([[1, 2], [3, 4]], [5, 7], [-2, -3]), rtol=1e-12)


def test_symbolic_set_point_as_a_number_is_the_first_states():
    # "one number or symbol r stands for [r, 0, ..., 0] (as in
    # ctrlnb.tracking.steady_state_error)": the notes' x_des = 4 settles x1 at 2
    r = sp.Symbol("r")
    A, B = sym.companion_plant(3, 2)
    assert sym.steady_state_error(A, B, [3, 3], 4) == sym.steady_state_error(A, B, [3, 3], [4, 0])
    assert sym.steady_state_error(A, B, [3, 3], 4) == sp.Matrix([-2, 0])
    assert sym.steady_state_error(A, B, [3, 3], r) == sym.steady_state_error(A, B, [3, 3], [r, 0])
    np.testing.assert_allclose(np.array(sym.steady_state_error(A, B, [3, 3], 4), dtype=float)
                               .ravel(), ctrlnb.steady_state_error(SMD_A, SMD_B, [3, 3], 4))


def test_symbolic_gain_of_two_inputs_on_one_state_keeps_its_shape():
    # K of shape (m, n) = (2, 1) was transposed as if it were a flat list, then refused
    k1, k2 = sp.symbols("k1 k2")
    e_ss = sym.steady_state_error([[-1]], [[2, -1]], sp.Matrix([[k1], [k2]]), [1])
    assert sp.simplify(e_ss[0] - 1 / (-1 - 2 * k1 + k2)) == 0
    numbers = sym.steady_state_error([[-1]], [[2, -1]], [[3], [-2]], [1])
    np.testing.assert_allclose(np.array(numbers, dtype=float).ravel(),
                               ctrlnb.steady_state_error([[-1]], [[2, -1]], [[3], [-2]], [1]))
    assert sym.steady_state_error(*sym.companion_plant(3, 2), sp.Matrix([3, 3]), 4) == \
        sp.Matrix([-2, 0])                       # a column K for one input is still its row


def test_symbolic_error_of_an_unstable_numeric_loop_is_refused_like_the_numeric_one():
    # Raises: "the matrices are numbers and A - BK is not stable (no steady
    # state)", as ctrlnb.steady_state_error: K = [-10, 0] puts a pole at +1.83
    with pytest.raises(ControlInputError, match="not stable.*no steady state"):
        sym.steady_state_error([[0, 1], [-3, -2]], [0, 1], [-10, 0], [4, 0])
    with pytest.raises(ControlInputError, match="not stable"):
        ctrlnb.steady_state_error(SMD_A, SMD_B, [[-10, 0]], [4, 0])
    with pytest.raises(ControlInputError, match="not stable"):        # s^2 + 1: on the axis
        sym.steady_state_error([[0, 1], [-3, -2]], [0, 1], [-2, -2], [4, 0])


# From a numerical audit of ctrlnb.symbolic: each test below is a wrong or unclear answer it found

def test_an_uncontrollable_pair_of_floats_is_refused_as_the_numeric_acker_refuses_it():
    # det(M_A) of floats is never exactly zero (0.1 I gave -4.3e-19 and a gain of 1e17)
    with pytest.raises(NotControllableError, match=r"symbolic acker: .*not controllable.*0\.1"):
        sym.acker([[0.1, 0], [0, 0.1]], [0.1, 0.3], [-1, -2])
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 3))
    w, V = np.linalg.eig(A)
    b = np.real(V[:, [int(np.argmin(abs(w.imag)))]])            # an eigenvector: unreachable
    with pytest.raises(NotControllableError):
        sym.acker(A.tolist(), b.tolist(), [-1, -2, -3])
    with pytest.raises(NotControllableError):                    # exact numbers: det(M_A) = 0
        sym.acker([[sp.Rational(1, 10), 0], [0, sp.Rational(1, 10)]], [1, 3], [-1, -2])
    K = sym.acker([[0.5, 1.0], [0.0, -2.0]], [[0.0], [1.0]], [-1.5, -2.5])   # floats, fine
    np.testing.assert_allclose(np.array(K, dtype=float),
                               ctrlnb.acker([[0.5, 1.0], [0.0, -2.0]], [[0], [1]], [-1.5, -2.5]))


def test_poles_conjugate_to_rounding_give_a_real_gain():
    A, B = sym.companion_plant(0.3, -1.2, 0.5, 0.7)
    poles = [-0.37 + 1.23j, -0.37 - 1.2300000000000002j, -3.1, -2]
    K = sym.acker(A, B, poles)
    assert not K.has(sp.I)
    np.testing.assert_allclose(np.array(K, dtype=float),
                               ctrlnb.acker(np.array(A, dtype=float), np.array(B, dtype=float),
                                            poles), rtol=1e-10)


def test_the_characteristic_polynomial_is_in_the_callers_own_symbol():
    s_real = sp.Symbol("s", real=True)
    p = sym.characteristic_polynomial([[0, 1], [-3, -2]], s_real)
    assert p.subs(s_real, 1) == 6 and sp.Poly(p, s_real).degree() == 2
    lam = sp.Symbol("lam", complex=True)
    assert len(sp.solve(sym.characteristic_polynomial([[0, 1], [-3, -2]], lam), lam)) == 2
    with pytest.raises(ControlInputError, match="already appears in A"):   # a namesake of s
        sym.characteristic_polynomial([[s_real, 1], [-3, -2]])


@pytest.mark.parametrize("call, match", [
    (lambda: sym.acker([[0, 1], [-3, -2]], [0, 1], [[-1, -2], -3]),
     r"each pole must be one number or sympy expression; got list \[-1, -2\]"),
    (lambda: sym.acker([[0, 1], [-3, -2]], [0, 1], [-1, [-2]]), "each pole must be one number"),
    (lambda: sym.companion_plant(sp.Matrix([1, 2]), 2), r"a0 .* must be one number"),
    (lambda: sym.companion_plant(sp.Matrix([1]), 2), r"a0 .* must be one number"),
    (lambda: sym.acker([[0, 1], [-3, -2]], [0, 1], ["-E", "-3"]),
     r"not the text '-E': sympy would read text .* E is Euler's number"),
    (lambda: sym.acker([["0", "1"], ["-3", "I"]], [0, 1], [-1, -2]), r"A holds text"),
    (lambda: sym.companion_plant("a0", 2), r"not the text 'a0'.*sp\.symbols"),
    (lambda: sym.steady_state_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4j, 0]),
     r"x_des must be real; got complex entries"),
    (lambda: sym.steady_state_error([[0, 1], [-3, -2]], [0, 1], [3, 3], [4, 0],
                                    disturbance=[1j]), r"disturbance must be real"),
    (lambda: sym.acker([[0, 1j], [1, 2]], [0, 1], [-1, -2]), r"A must be real"),
    (lambda: sym.steady_state_error([[-1]], [[1, 1]], [1, 2], 1),
     r"K must have shape \(2, 1\) .*got \(1, 2\)\. Its transpose fits: did you mean "
     r"K = \[\[1\], \[2\]\]\?"),
], ids=["nested pole", "pole in a list", "matrix coefficient", "1x1 matrix coefficient",
        "text pole", "text matrix", "text coefficient", "complex x_des", "complex disturbance",
        "complex A", "flat K for two inputs"])
def test_symbolic_input_the_numeric_functions_refuse_is_refused(call, match):
    with pytest.raises(ControlInputError, match=match):
        call()


def test_a_pole_list_may_be_a_sympy_matrix():
    assert sym.acker([[0, 1], [0, 0]], [0, 1], sp.ImmutableMatrix([-2, -3])) == sp.Matrix([[6, 5]])
    assert sym.acker([[0, 1], [0, 0]], [0, 1], sp.Matrix([-2, -3])) == sp.Matrix([[6, 5]])


def test_the_symbolic_input_rules_at_their_edges():
    # from a mutation review of the rules above
    A, B = sym.companion_plant(5, 4, 6, 4)                     # (s^2 + 2s + 2)... any plant
    p, q = -1 + 1j, -1 - 1.0000000000001j                      # conjugate to rounding
    K = sym.acker(A, B, [p, p, q, q])                          # a repeated pair
    assert not K.has(sp.I)
    with pytest.raises(NotControllableError):                  # exact A, float B
        sym.acker([[1, 0], [0, 1]], [[0.5], [0.25]], [-1, -2])
    a = sp.Symbol("a")
    K = sym.acker([[0, 1], [a, 0.5]], [0, 1], [-1, -2])        # symbols and floats: a gain
    assert K.free_symbols == {a}
    A2, B2 = sym.companion_plant(np.array(2.0), 1)             # a 0-d array is its number
    assert float(A2[1, 0]) == -2.0
    with pytest.raises(ControlInputError, match=r"got \(2, 1\)"):   # two inputs: no transpose
        sym.steady_state_error([[0, 1], [-3, -2]], [[0, 1], [1, 0]], sp.Matrix([1, 2]), [4, 0])
    with pytest.raises(ControlInputError, match=r"got \(1, 2\)\. Its transpose fits"):
        sym.steady_state_error([[-1]], [[1, 1]], np.array([1, 2]), 1)   # 1-D: a row


# From a mutation review of symbolic.py: each test below fails on a slip the tests above let
# through

def test_a_gain_s_denominators_are_factored_where_controllability_is_lost():
    # "its denominator factored": for diag(a, b, c) and B = [1, 1, 1], det(M_A) is the
    # Vandermonde (a - b)(a - c)(b - c), and each gain's denominator shows those factors
    a, b, c = sp.symbols("a b c")
    K = sym.acker(sp.diag(a, b, c), [1, 1, 1], [p1, p2, p3])
    lost = {a - b, a - c, b - c}
    for k in K:
        den = sp.fraction(k)[1]
        assert den.is_Mul and set(den.args) <= lost and len(den.args) == 2
    assert sp.expand(sym.ctrb(sp.diag(a, b, c), [1, 1, 1]).det() ** 2 - sp.prod(lost) ** 2) == 0


def test_a_loop_on_the_axis_is_refused_whatever_the_sign_of_its_rounding():
    # (s + 5)(s^2 + 5): numpy puts the pair at +-2.236i with real parts of -1.6e-15, within
    # their rounding; the numeric steady_state_error refuses the loop, and so must this one
    A, B = sym.companion_plant(1, 2, 3)
    K = [24, 3, 2]                                   # s^3 + 5 s^2 + 5 s + 25
    assert sp.factor(sym.characteristic_polynomial(A - B * sp.Matrix([K]), s)) == \
        (s + 5) * (s**2 + 5)
    with pytest.raises(ControlInputError, match="not stable"):
        ctrlnb.steady_state_error(np.array(A, dtype=float), np.array(B, dtype=float), [K],
                                  [1, 0, 0])
    with pytest.raises(ControlInputError, match="not stable"):
        sym.steady_state_error(A, B, K, [1, 0, 0])
