"""Discretisation, stability tests and discrete full-state feedback (ctrlnb.discrete)."""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb import (
    ControlInputError,
    acker,
    c2d,
    is_stable,
    is_stable_discrete,
    simulate_discrete,
    simulate_lti,
)
from ctrlnb.explorers import loop_stability

HYP = settings(max_examples=40, derandomize=True, deadline=None)
ERRATUM_A = np.array([[0.5, 0.95], [-0.95, 0.5]])      # eigenvalues 0.5 +- 0.95j


def test_c2d_double_integrator_closed_form():
    dt = 0.25
    Ad, Bd = c2d([[0, 1], [0, 0]], [0, 1], dt)
    np.testing.assert_allclose(Ad, [[1, dt], [0, 1]], atol=1e-15)
    np.testing.assert_allclose(Bd, [[dt ** 2 / 2], [dt]], atol=1e-15)


@pytest.mark.parametrize("seed", range(5))
def test_c2d_matches_python_control(seed):
    rng = np.random.default_rng(seed)
    n, m = 3, 2
    A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    dt = float(rng.uniform(0.01, 0.5))
    sysd = control.c2d(control.ss(A, B, np.eye(n), np.zeros((n, m)), name="plant"), dt, "zoh")
    Ad, Bd = c2d(A, B, dt)
    np.testing.assert_allclose(Ad, sysd.A, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(Bd, sysd.B, rtol=1e-10, atol=1e-12)


def test_c2d_agrees_with_the_exact_simulator_under_a_held_input():
    A, B = np.array([[0.0, 1.0], [-3.0, -2.0]]), np.array([[0.0], [1.0]])
    dt = 0.1
    Ad, Bd = c2d(A, B, dt)
    x0 = np.array([1.0, -0.5])
    # a constant input over one step is a first-order hold of two equal samples
    res = simulate_lti(A, B, x0, [0.0, dt], u=[2.0, 2.0])
    np.testing.assert_allclose(res.x[1], Ad @ x0 + Bd[:, 0] * 2.0, atol=1e-14)


@HYP
@given(re=st.floats(-3, 3), im=st.floats(0, 3), dt=st.floats(0.01, 1))
def test_eigenvalues_map_through_exp(re, im, dt):
    A = np.array([[re, im], [-im, re]])
    Ad, _ = c2d(A, [0, 1], dt)
    # a continuous eigenvalue lambda becomes exp(lambda dt): stable maps to stable
    if abs(re) > 1e-6:
        assert is_stable(A) == is_stable_discrete(Ad)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(Ad)),
                               np.sort_complex(np.exp(np.linalg.eigvals(A) * dt)), atol=1e-9)


def test_stability_tests():
    assert is_stable([[-1.0]]) and not is_stable([[0.0]]) and not is_stable([[0, 1], [-1, 0]])
    assert is_stable_discrete([[0.5, 0], [0, -0.9]])
    assert not is_stable_discrete([[1.0]]) and not is_stable_discrete([[-1.01]])


def test_a_nilpotent_matrix_is_not_stable_and_raises_no_warning():
    # its eigenvectors are orthogonal to its left ones (kappa infinite): no division warning
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not is_stable([[0, 1, 0], [0, 0, 1], [0, 0, 0]])


@pytest.mark.parametrize("a", [1e300, -1e300])
def test_c2d_of_an_exponent_beyond_the_floats_is_too_long(a):
    # A dt is inf in floating point, growing or decaying: it is A dt that overflows (a stable A
    # was told that e^(A dt), which is near 0, overflows: mutation review)
    with pytest.raises(ControlInputError, match=r"dt = 1e\+10 is too long for this A: A dt "
                                                r"itself overflows floating point \(the largest "
                                                r"entry of A is 1e\+300\), so Ad and Bd cannot "
                                                r"be computed\. Use a smaller dt"):
        c2d([[a]], [1.0], 1e10)
    with pytest.raises(ControlInputError, match=r"B dt itself overflows floating point \(the "
                                                r"largest entry of B is 1e\+300\)"):
        c2d([[-1.0]], [[1e300]], 1e10)


@pytest.mark.parametrize("b", [1.0, 1e4, 1e8, 1e20])
def test_c2d_of_a_large_b_keeps_ad(b):
    # x' = x + b u: Ad = e, Bd = b (e - 1). A large B used to set the number of squarings
    # alone, and e^(A dt / 2^k) rounded to 1: Ad = 1 and Bd = b for b = 1e20
    Ad, Bd = c2d([[1.0]], [[b]], 1.0)
    assert Ad[0, 0] == pytest.approx(np.e, rel=1e-14, abs=0)
    assert Bd[0, 0] == pytest.approx(b * (np.e - 1), rel=1e-14, abs=0)


def test_c2d_of_a_very_fast_stable_a_is_computed():
    # A dt = -1e308 is a float (its 1-norm over 1/2 is not): e^(A dt) = 0, Bd = 1 / |A|
    Ad, Bd = c2d([[-1e300]], [[1.0]], 1e8)
    assert Ad[0, 0] == 0.0 and Bd[0, 0] == pytest.approx(1e-300, rel=1e-14, abs=0)


def test_c2d_of_a_b_whose_norm_is_beyond_the_floats_is_computed():
    # B's column sums 2e308 are not floats, its entries are: Bd = (1 - e^-1) B, no OverflowError
    Ad, Bd = c2d([[-1.0, 0.0], [0.0, -1.0]], [[1e308], [1e308]], 1.0)
    assert np.allclose(Ad, np.exp(-1) * np.eye(2), rtol=1e-14, atol=1e-15)
    assert np.allclose(Bd[:, 0], (1 - np.exp(-1)) * 1e308, rtol=1e-14, atol=0)


def test_c2d_whose_exponential_overflows_says_so():
    with pytest.raises(ControlInputError, match=r"dt = 1000 is too long for this A: e\^\(A dt\) "
                                                r"overflows\. Use a smaller dt"):
        c2d([[1.0]], [1.0], 1000)


def test_poles_on_the_boundary_are_not_stable_despite_round_off():
    # s^3 + 2 s^2 + 10 s + 20 = (s + 2)(s^2 + 10): eigvals gives Re = -4e-16 for +-j sqrt(10)
    companion = [[0, 1, 0], [0, 0, 1], [-20, -10, -2]]
    assert np.max(np.linalg.eigvals(companion).real) < 0 and not is_stable(companion)
    assert is_stable([[0, 1, 0], [0, 0, 1], [-19.9, -10, -2]])          # just inside
    for angle in np.linspace(0.1, 3.0, 30):                               # rotations: |lambda| = 1
        c, s = np.cos(angle), np.sin(angle)
        assert not is_stable_discrete([[c, -s], [s, c]])
    assert is_stable_discrete([[0.999999, 0], [0, 0.5]])


def test_notes_discrete_stability_test_is_an_erratum():
    lam = np.linalg.eigvals(ERRATUM_A)
    notes_test = bool(np.all(np.abs(lam.real) < 1))     # "absolute value of the real part < 1"
    assert notes_test                                    # the notes call it stable
    assert np.all(np.abs(lam) > 1)                       # but the modulus is ~1.07
    assert not is_stable_discrete(ERRATUM_A)
    res = simulate_discrete(ERRATUM_A, [[0.0], [0.0]], [[0.0, 0.0]], [1.0, 0.0], 60)
    norms = np.linalg.norm(res.x, axis=1)
    assert norms[-1] > 50 * norms[0]                    # it diverges


def test_simulate_discrete_is_the_matrix_power():
    rng = np.random.default_rng(3)
    A, B = rng.normal(size=(3, 3)) * 0.5, rng.normal(size=(3, 1))
    K = rng.normal(size=(1, 3)) * 0.2
    x0 = rng.normal(size=3)
    res = simulate_discrete(A, B, K, x0, 12)
    assert res.x.shape == (13, 3) and res.u.shape == (13, 1) and res.t.shape == (13,)
    A_cl = A - B @ K
    for k in range(13):
        np.testing.assert_allclose(res.x[k], np.linalg.matrix_power(A_cl, k) @ x0, atol=1e-10)


def test_notes_discrete_solution_formula():
    # x[k] = A^k x[0] + sum_{i=0}^{k-1} A^{k-i-1} B u[i] with u[i] = -K x[i]
    Ad, Bd = c2d([[0, 1], [0, 0]], [0, 1], 0.1)
    K = np.array([[6.0, 5.0]]) * 0.1
    x0 = np.array([1.0, 0.0])
    res = simulate_discrete(Ad, Bd, K, x0, 25)
    mp = np.linalg.matrix_power
    for k in range(26):
        xk = mp(Ad, k) @ x0 + sum((mp(Ad, k - i - 1) @ Bd @ res.u[i] for i in range(k)),
                                  np.zeros(2))
        np.testing.assert_allclose(res.x[k], xk, atol=1e-12)


def test_simulate_discrete_time_axis_and_divergence():
    res = simulate_discrete([[2.0]], [[1.0]], [[0.0]], [1.0], 100, dt=0.5, blowup=1e3)
    assert res.diverged and "step k = 10" in res.message
    np.testing.assert_allclose(res.t, 0.5 * np.arange(10))
    assert np.max(np.abs(res.x)) <= 1e3



def test_simulate_discrete_divergence_is_in_absolute_value_and_strict():
    # "once any |x_i| exceeds" blowup: a state growing negative, -2^k, diverges too (guards
    # the abs), and 10^2 = 100 equals blowup = 100 without exceeding it: stop at k = 3, not 2
    neg = simulate_discrete([[2.0]], [1.0], [0.0], [-1.0], 100, blowup=1e3)
    assert neg.diverged and "step k = 10" in neg.message and neg.x.shape == (10, 1)
    edge = simulate_discrete([[10.0]], [1.0], [0.0], [1.0], 5, blowup=100.0)
    assert edge.diverged and "step k = 3" in edge.message
    np.testing.assert_array_equal(edge.x[:, 0], [1.0, 10.0, 100.0])


@pytest.mark.parametrize("call, match", [
    (lambda: c2d([[0, 1], [0, 0]], [0, 1], 0), "dt"),
    (lambda: c2d([[0, 1], [0, 0]], [0, 1, 2], 0.1), "B has the wrong number of rows"),
    (lambda: is_stable([[1, 2, 3]]), "square"),
    (lambda: simulate_discrete([[1.0]], [1.0], [0.5], [1.0], -1), "steps"),
    (lambda: simulate_discrete([[1.0]], [1.0], [0.5], [1.0], 2.5), "steps"),
    (lambda: simulate_discrete([[1.0]], [1.0], [0.5, 1], [1.0], 2), "K has the wrong"),
])
def test_bad_inputs(call, match):
    with pytest.raises(ControlInputError, match=match):
        call()


def test_x0_beyond_blowup_is_refused_as_in_simulate_lti():
    for simulate in (lambda b: simulate_discrete([[0.5]], [1.0], [0.0], [10.0], 3, blowup=b),
                     lambda b: simulate_lti([[-0.5]], [1.0], [10.0], [0.0, 1.0], blowup=b)):
        with pytest.raises(ControlInputError, match=r"x0 is already at least blowup = 5"):
            simulate(5.0)


def test_a_slow_pole_beside_a_fast_one_is_stable():
    # the old margin, 1e-9 of the largest modulus (0.2 here), called -1e-3 "on the boundary"
    assert is_stable(np.diag([-1e-3, -2e8]))
    R = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    assert is_stable(R @ np.diag([-1e-3, -2e8]) @ R.T)          # the same, not diagonal
    assert not is_stable(np.diag([1e-3, -2e8]))
    assert is_stable_discrete(np.diag([1 - 1e-10, 0.5]))
    assert not is_stable_discrete(np.diag([1 + 1e-10, 0.5]))


@pytest.mark.parametrize("A", [
    [[0.0, 1.0], [0.0, 0.0]],                                   # double integrator, K = 0
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-20.0, -10.0, -2.0]],   # poles -2, +-j sqrt(10)
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2000.0, -100.0, -20.0]],   # PID at Kd Kp = Ki
])
def test_poles_on_the_imaginary_axis_stay_unstable(A):
    assert not is_stable(A)
    assert not is_stable(np.asarray(A) * 1e6)                   # whatever the scale
    assert not is_stable(np.asarray(A) * 1e-6)


@pytest.mark.parametrize("poles", [[-1.0, -1.0, -1e6], [-1e-3, -1e-3, -1000.0]])
def test_a_repeated_slow_pole_beside_a_fast_one_is_stable(poles):
    # the rounding margin of a double root is sqrt(eps) ||A|| (1.5e-2 here), not 100 times it
    # (1.5, which called the double pole at -1 "on the boundary")
    from ctrlnb import acker, sinusoid_error, steady_state_error

    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -3.0, -2.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    K = acker(A, B, poles)
    assert is_stable(A - B @ K)
    assert np.allclose(steady_state_error(A, B, K, [1.0, 0.0, 0.0]), 0.0, atol=1e-6)
    assert sinusoid_error(A, B, K, [[1.0], [0.0], [0.0]], 0.0).stable


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

# a 5-state loop from a search of random designs (acker, one pole placed at 0) whose computed
# eigenvalue for that pole lands far from 0 for its conditioning: about 50 times the first-order
# rounding estimate eps ||A - BK||_F kappa on one OpenBLAS kernel, about 9 times on others (the
# sign of its real part changes with the kernel too)
AXIS_5 = (np.array([[0.685, 0.117, 1.51, -0.103, -1.425], [-0.901, 0.791, -1.34, 0.808, 0.715],
                    [0.914, -0.417, -1.112, 1.205, -0.315], [0.001, -1.597, -1.106, -1.455, -0.413],
                    [-2.516, 0.204, -2.062, 0.573, -0.302]]),
          np.array([[-1.009], [-0.411], [-0.884], [0.058], [0.786]]),
          [0.0, -3.115, -2.4, -1.516, -2.157])


def test_a_pole_placed_at_0_that_computes_far_left_of_the_axis_is_not_stable():
    # A pole placed on the imaginary axis is not stable, however rounding moves the computed
    # eigenvalue: this one lands up to 50 x its first-order estimate from 0, inside the margin
    # of 100 (ctrlnb._spectrum's rounding radius)
    A, B, poles = AXIS_5
    K = acker(A, B, poles)
    assert not is_stable(A - B @ K)
    assert loop_stability(A, B, K).kind == "boundary"


def test_a_well_conditioned_pair_just_left_of_the_axis_is_stable():
    # The rounding radius is ~100 eps ||A|| kappa, kappa = 1 / |y^H x| (unit left and
    # right eigenvectors): a normal matrix has kappa = 1, so the pair -1e-9 +- 1j is 1e-9 from
    # the axis against a radius of ~3e-14, and stable (with |y^T x| instead, which is 0 for the
    # complex eigenvectors of a real normal matrix, kappa is "infinite" and the pair is called
    # "on the boundary")
    assert is_stable([[-1e-9, 1.0], [-1.0, -1e-9]])
    assert is_stable(1e6 * np.array([[-1e-9, 1.0], [-1.0, -1e-9]]))
    assert not is_stable([[0.0, 1.0], [-1.0, 0.0]])


def test_c2d_of_a_triangular_a_with_nearly_equal_poles_is_exact():
    # two cascaded lags with the "same" rate written two ways, 0.1 * 3 and 0.3 (they differ in
    # the last bit): scipy's expm squares a triangular matrix with a (e^b - e^a) / (b - a)
    # shortcut that cancels, and gave Ad[0, 1] = 0.46875 for e^(-3) * 10 = 0.4979 (6 % off)
    for dt in (2.0, 10.0, 30.0):
        Ad, Bd = c2d([[-0.1 * 3, 1.0], [0.0, -0.3]], [0, 1], dt)
        e = np.exp(-0.3 * dt)
        np.testing.assert_allclose(Ad, [[e, dt * e], [0.0, e]], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(Bd.ravel(), [(1 - e - 0.3 * dt * e) / 0.09, (1 - e) / 0.3],
                                   rtol=1e-10)


@pytest.mark.parametrize("scale", [1e140, 1e200, 1e250, 1e300])
def test_stability_of_a_matrix_of_huge_entries(scale):
    # scipy 1.17's eig returns wrong eigenvalues for entries beyond about 1e137
    # (diag(1e150, 2e150) came back as 7.4e137 and 1.5e138), and the rounding radius, from
    # ||A||, then swamped them: is_stable(1e250 * [[0, 1], [-6, -5]]) was False
    S = np.array([[0.0, 1.0], [-6.0, -5.0]])                 # poles -2, -3
    assert is_stable(scale * S) and not is_stable(-scale * S)
    assert not is_stable(scale * np.array([[0.0, 1.0], [-1.0, 0.0]]))       # +-j scale


def test_stability_of_a_matrix_of_tiny_entries():
    # the same for entries below about 1e-100: eig gave -3.4e-139 for a pole at -3e-200
    from ctrlnb._spectrum import _eig_rounding

    S = np.array([[0.0, 1.0], [-6.0, -5.0]])
    for scale in (1e-150, 1e-200, 1e-300):
        lam = np.sort(_eig_rounding(scale * S)[0].real)
        np.testing.assert_allclose(lam, [-3 * scale, -2 * scale], rtol=1e-12)
        assert is_stable(scale * S) and not is_stable(-scale * S)


# From a mutation review: each test below fails on a slip that the tests above let through

def test_the_discrete_margin_is_the_rounding_of_the_eigenvalue_not_more():
    # "a modulus within the distance rounding may have moved that eigenvalue counts as 1":
    # that distance is about 100 eps ||A|| (a normal matrix: condition number 1), 2.2e-14
    # here; a pole 5 times further inside the unit circle is stable, one 5 times closer not
    eps = np.finfo(float).eps
    assert is_stable_discrete([[1.0 - 500 * eps]])
    assert not is_stable_discrete([[1.0 - 20 * eps]])
    rotation = np.array([[0.6, -0.8], [0.8, 0.6]])                   # modulus 1, complex pair
    assert is_stable_discrete((1.0 - 700 * eps) * rotation)
    assert not is_stable_discrete((1.0 - 28 * eps) * rotation)


@pytest.mark.parametrize("eigenvalues", [[-0.5], [-0.5, 1.2]])
@pytest.mark.parametrize("test, hint", [(is_stable, r"np\.all\(np\.real\(p\) < 0\)"),
                                        (is_stable_discrete, r"np\.all\(np\.abs\(p\) < 1\)")])
def test_the_stability_tests_refuse_a_list_of_eigenvalues(test, hint, eigenvalues):
    # [-0.5] would otherwise be read as the 1 x 1 matrix [[-0.5]] and pass silently
    with pytest.raises(ControlInputError, match=r"takes the matrix.*" + hint):
        test(eigenvalues)


def test_c2d_in_badly_scaled_units_keeps_its_digits():
    # The loop s^2 + 3 s + 2 with x2 in units 1e8 times smaller: ||A||_1 = 2e8 for a spectral
    # radius of 2. Scaling by the 1-norm alone took 30 squarings, and Bd[1] came out 4539.4156
    # (8e-5 off); the exponential is now taken of the balanced matrix (an exact similarity).
    # Reference: scipy.signal.cont2discrete (scipy's expm) agrees with 50-digit mpmath here.
    from scipy.signal import cont2discrete

    A, B = [[0, 1e-8], [-2e8, -3]], [[0], [1e8]]
    Ad, Bd = c2d(A, B, 10.0)
    Ad_ref, Bd_ref = cont2discrete((np.array(A), np.array(B), np.eye(2), np.zeros((2, 1))), 10.0,
                                   method="zoh")[:2]
    np.testing.assert_allclose(Bd, Bd_ref, rtol=1e-10)
    np.testing.assert_allclose(Ad, Ad_ref, rtol=1e-9)
    assert np.isclose(Bd[1, 0], 4539.786860886241, rtol=1e-12)
