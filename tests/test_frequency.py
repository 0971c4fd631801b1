"""ctrlnb.frequency: the reference-to-error frequency response of a tracking loop."""

import warnings

import control as ct
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb import Sinusoid, acker, simulate_feedback, stack, steady_state_error
from ctrlnb.errors import ControlInputError, IllConditionedWarning
from ctrlnb.examples import smd_with_integrator, spring_mass_damper
from ctrlnb.frequency import (
    error_gain,
    error_transfer_function,
    fit_sinusoid,
    sinusoid_error,
    sinusoid_response,
)

A, B = spring_mass_damper()
K = np.array([[3.0, 3.0]])
AI, BI = smd_with_integrator()
KI = np.array([[24.0, 23.0, 7.0]])
MI = np.array([[0, 0], [1, 0], [0, 1]])
EI = np.array([[-1.0], [0.0], [0.0]])


def test_lecture_gain_by_hand():
    # G_e(s) = -(s^2 + 2s + 3) / (s^2 + 5s + 6): at s = 2j, (1 - 4j) / (2 + 10j)
    g = error_gain(A, B, K, np.eye(2), 2.0)
    assert g == pytest.approx((1 - 4j) / (2 + 10j))
    assert abs(g) == pytest.approx(np.sqrt(17 / 104))


def test_integrator_gain_by_hand():
    s = 2j
    expected = -s * (s**2 + 2 * s + 3) / ((s + 2) * (s + 3) * (s + 4))
    assert error_gain(AI, BI, KI, MI, 2.0, E=EI) == pytest.approx(expected)
    assert error_gain(AI, BI, KI, MI, 0.0, E=EI) == pytest.approx(0.0)   # integrator: G_e(0) = 0


def test_zero_frequency_is_the_set_point_error():
    # notebook 03: x1 settles at half the set point, e = -1/2 per unit of r
    assert error_gain(A, B, K, np.eye(2), 0.0) == pytest.approx(-0.5)


def test_feedforward_removes_the_error():
    for w in (0.5, 2.0, 7.0):
        assert abs(error_gain(A, B, K, np.eye(2), w, u_ff=[[3, 2, 1]])) < 1e-12


def test_transfer_function_matches_gain_and_is_named():
    G = error_transfer_function(AI, BI, KI, MI, E=EI, name="r_to_e")
    assert G.name == "r_to_e" and G.input_labels == ["r"] and G.output_labels == ["e"]
    for w in (0.3, 2.0, 11.0):
        assert ct.evalfr(G, 1j * w) == pytest.approx(error_gain(AI, BI, KI, MI, w, E=EI))
    assert np.allclose(G.den[0][0], [1, 9, 26, 24])


@settings(max_examples=25, deadline=None, derandomize=True)
@given(p1=st.floats(-8, -0.5), p2=st.floats(-8, -0.5), w=st.floats(0.1, 10))
def test_gain_matches_closed_form_for_any_poles(p1, p2, w):
    Kp = np.array([[p1 * p2 - 3, -p1 - p2 - 2]])
    s = 1j * w
    expected = -(s**2 + 2 * s + 3) / ((s - p1) * (s - p2))
    assert error_gain(A, B, Kp, np.eye(2), w) == pytest.approx(expected, rel=1e-9)


def test_prediction_matches_simulation():
    t = np.linspace(0, 25, 501)
    r = Sinusoid(omega=2.0)
    res = simulate_feedback(AI, BI, KI, np.zeros(3), t, x_ref=stack(0.0, r, r.diff()),
                            disturbance=r, E=EI)
    amp, phase, _ = fit_sinusoid(t, res.x[:, 1] - r(t), 2.0, t_from=15)
    err = sinusoid_error(AI, BI, KI, MI, 2.0, E=EI)
    assert err.stable
    assert amp == pytest.approx(err.amplitude, rel=1e-6)
    assert phase == pytest.approx(err.phase, abs=1e-6)


def test_sinusoid_response_equals_simulate_feedback():
    t = np.linspace(0, 20, 401)
    r = Sinusoid(amplitude=0.7, omega=3.0, phase=0.4)
    u_ff = r.diff(2) + 2 * r.diff() + 3 * r
    fr = sinusoid_response(AI, BI, KI, MI, 3.0, [0.1, -0.2, 0.3], t, amplitude=0.7, phase=0.4,
                           u_ff=[[3, 2, 1]], E=EI)
    sim = simulate_feedback(AI, BI, KI, [0.1, -0.2, 0.3], t, x_ref=stack(0.0, r, r.diff()),
                            u_ff=u_ff, disturbance=r, E=EI)
    assert np.allclose(fr.x, sim.x, atol=1e-9) and np.allclose(fr.u, sim.u, atol=1e-9)


def test_unstable_loop_is_flagged_and_stops():
    Kbad = -K                                      # poles 0 and +1
    assert not sinusoid_error(A, B, Kbad, np.eye(2), 2.0).stable
    res = sinusoid_response(A, B, Kbad, np.eye(2), 2.0, [0, 0], np.linspace(0, 25, 251))
    assert res.diverged and res.t[-1] < 25 and "unstable" in res.message


def test_resonance_raises():
    Kosc = np.array([[1.0, -2.0]])                   # exactly s^2 + 4
    with pytest.raises(ControlInputError, match="resonates"):
        sinusoid_response(A, B, Kosc, np.eye(2), 2.0, [0, 0], np.linspace(0, 1, 11))
    # the predictions refuse it too, instead of numpy's "Singular matrix"
    for predict in (error_gain, sinusoid_error):
        with pytest.raises(ControlInputError, match="resonates"):
            predict(A, B, Kosc, np.eye(2), 2.0)
    with pytest.raises(ControlInputError, match="resonates"):       # a pole at 0, omega = 0
        sinusoid_error([[0, 1], [0, 0]], [0, 1], [[0, 0]], np.eye(2), 0.0)


def test_sinusoid_response_checks_amplitude_phase_and_blowup():
    t = np.linspace(0, 1, 11)
    for kwargs, what in [({"amplitude": "a"}, "amplitude"), ({"amplitude": np.nan}, "amplitude"),
                         ({"phase": None}, "phase"), ({"blowup": -1}, "blowup")]:
        with pytest.raises(ControlInputError, match=what):
            sinusoid_response(A, B, K, np.eye(2), 2.0, [0, 0], t, **kwargs)


def test_fit_sinusoid_is_exact_and_checks_inputs():
    t = np.linspace(0, 10, 201)
    a, ph, c = fit_sinusoid(t, 1.5 * np.sin(3 * t + 2.0) - 0.25, 3.0, t_from=2)
    assert (a, ph, c) == pytest.approx((1.5, 2.0, -0.25))
    with pytest.raises(ControlInputError, match="at least 3 samples"):
        fit_sinusoid(t, np.sin(t), 1.0, t_from=20)


@pytest.mark.parametrize("omega", [0.7, 1.0, 2.0])
def test_fit_sinusoid_phase_of_a_negated_sine_is_pi_not_minus_pi(omega):
    # the documented range is (-pi, pi]; arctan2 of a q rounded below 0 gave -pi
    t = np.arange(0, 10, 0.1)
    a, ph, c = fit_sinusoid(t, -np.sin(omega * t), omega)
    assert -np.pi < ph <= np.pi
    assert (a, ph) == pytest.approx((1.0, np.pi))


def test_input_errors_name_the_argument():
    with pytest.raises(ControlInputError, match="x_ref"):
        error_gain(A, B, K, np.eye(3), 1.0)
    with pytest.raises(ControlInputError, match="C .the tracked output. was not given"):
        error_gain(AI, BI, KI, np.zeros((3, 2)), 1.0)
    with pytest.raises(ControlInputError, match="omega"):
        error_gain(A, B, K, np.eye(2), -1.0)
    with pytest.raises(ControlInputError, match="K"):
        error_gain(A, B, [[1, 2, 3]], np.eye(2), 1.0)


def test_a_one_state_plant_takes_numbers_for_its_1x1_coefficients():
    # x' = -x + u, u = 2 (r - x) (+ 3 r): numbers are the 1 x 1 matrices (a review caught a
    # refusal of them); closed form |G_e(jw)| = |(jw + 3 - 2) / (jw + 3) - 1| etc.
    w = 2.0
    plain = sinusoid_error([[-1.0]], [[1.0]], [[2.0]], 1.0, w).amplitude
    fed = sinusoid_error([[-1.0]], [[1.0]], [[2.0]], np.float64(1.0), w, u_ff=3.0).amplitude
    assert plain == pytest.approx(abs(2 / (1j * w + 3) - 1))
    assert fed == pytest.approx(abs(5 / (1j * w + 3) - 1))


def test_fit_sinusoid_refuses_aliased_samples_and_warns_near_them():
    # 2 samples per period: sin(2 t) is 0 at every sample, and the fit returned (0.236, pi/2)
    # for 0.8 sin(2t + 0.3)
    t = np.arange(0, 20, np.pi / 2)
    with pytest.raises(ControlInputError, match=r"too sparse for omega = 2 .*2 samples per "
                                                r"period.*more than 2 samples per period"):
        fit_sinusoid(t, 0.8 * np.sin(2 * t + 0.3), 2.0)
    with pytest.raises(ControlInputError, match="1 samples per period"):
        fit_sinusoid(2 * t, np.sin(2 * t), 2.0)
    # fewer than 2: the fit was "exact" for an alias, amplitude 1 at 64.8 rad/s for sin(2 t)
    t_fine = np.arange(0, 10, 0.1)
    for w in (2 + 20 * np.pi, 40.0, np.pi / 0.1 * (1 - 1e-13)):
        with pytest.raises(ControlInputError, match="too sparse .*aliasing"):
            fit_sinusoid(t_fine, np.sin(2 * t_fine), w)
    assert fit_sinusoid(t_fine, np.sin(30 * t_fine), 30.0)[0] == pytest.approx(1.0)  # 2.09
    with pytest.warns(IllConditionedWarning, match="much shorter than a period"):
        fit_sinusoid(np.linspace(0, 1e-6, 10), np.sin(np.linspace(0, 1e-6, 10)), 1.0)


def test_fast_stable_loops_are_not_resonant_at_omega_zero():
    # cond(A - BK) > 1e12 was taken for j*0 being a pole; a chain of integrators tracking all
    # derivatives of r has G_e(0) = 0
    for n, poles in [(6, -np.arange(100.0, 106.0)), (4, [-1000.0, -1001.0, -1002.0, -1003.0])]:
        A6, B6 = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IllConditionedWarning)
            Kn = acker(A6, B6, poles)
        err = sinusoid_error(A6, B6, Kn, np.eye(n), 0.0)
        assert err.stable and err.amplitude < 1e-9


def test_error_transfer_function_stays_proper():
    # a chain of integrators tracking every derivative of r: exact G_e = -s^n / den, but
    # rounding left 1.6e-12 s^5 + ... for n = 4, which control calls non-proper, and for
    # n = 6 more noise above s^6 than any cleaning threshold would remove
    for n in (4, 6):
        An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
        G = error_transfer_function(An, Bn, acker(An, Bn, -10.0 - np.arange(n)), np.eye(n))
        num = G.num[0][0]
        assert num.size == n + 1 and num[0] == pytest.approx(-1) and np.all(num[1:] == 0)
        assert ct.step_response(G, 1.0).outputs.shape[-1] > 1
    # a G_e that really is improper keeps its degree: u_ff = r''' on a double integrator
    G = error_transfer_function([[0, 1], [0, 0]], [0, 1], [[6, 5]], [[1], [0]],
                                u_ff=[[0, 0, 0, 1]])
    np.testing.assert_allclose(G.num[0][0], [1, -1, -5, 0], atol=1e-12)


def test_omega_zero_and_negative_amplitudes_are_read_alike():
    # sinusoid_error took omega = 0 but refused amplitude < 0; sinusoid_response the opposite
    neg = sinusoid_error(A, B, K, np.eye(2), 2.0, amplitude=-2.0)
    pos = sinusoid_error(A, B, K, np.eye(2), 2.0, amplitude=2.0)
    assert neg == pos and neg.amplitude == pytest.approx(2 * np.sqrt(17 / 104))
    t = np.linspace(0, 10, 101)
    fr = sinusoid_response(A, B, K, np.eye(2), 0.0, [0.1, 0], t, amplitude=0.7, phase=0.5)
    sim = simulate_feedback(A, B, K, [0.1, 0], t,
                            x_ref=Sinusoid(amplitude=0.7, omega=0.0, phase=0.5))
    assert np.allclose(fr.x, sim.x, atol=1e-12) and np.allclose(fr.u, sim.u, atol=1e-12)
    assert fr.x[-1, 0] == pytest.approx(0.7 * np.sin(0.5) / 2, abs=1e-8)   # half the set point


def test_x_ref_errors_show_an_x_ref_that_fits():
    with pytest.raises(ControlInputError, match=r"got 1 \(shape \(1, 2\)\)\. A flat list is read "
                                                r"as one row: did you mean x_ref = "
                                                r"\[\[1\], \[0\]\] \(a column\)\?"):
        sinusoid_error(A, B, K, [1, 0], 2.0)
    with pytest.raises(ControlInputError, match=r"got 1 \(shape \(1, 2\)\)\. Its transpose has 2 "
                                                r"rows: did you mean x_ref = \[\[1\], \[0\]\]"):
        sinusoid_error(A, B, K, [[1, 0]], 2.0)
    with pytest.raises(ControlInputError, match=r"x_ref is missing.*x_ref = np\.eye\(2\)"):
        sinusoid_error(A, B, K, None, 2.0)
    with pytest.raises(ControlInputError, match=r"expected 2 .*For example x_ref = np\.eye\(2\)"):
        sinusoid_error(A, B, K, np.eye(3), 2.0)


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_the_default_output_is_the_first_state_that_follows_r():
    # C's default: "the first state whose row of x_ref is [1, 0, ...]". With
    # x_ref = [r; r] both rows are [1]; the error is that of x1, not x2
    A, B = spring_mass_damper()
    K = np.array([[3.0, 3.0]])
    for w in (0.0, 0.5, 2.0):
        g = error_gain(A, B, K, [[1.0], [1.0]], w)
        assert g == pytest.approx(error_gain(A, B, K, [[1.0], [1.0]], w, C=[[1.0, 0.0]]))
        assert g != pytest.approx(error_gain(A, B, K, [[1.0], [1.0]], w, C=[[0.0, 1.0]]))


def test_a_pure_integrator_resonates_at_omega_zero():
    # x' = u with K = 0 has its closed-loop pole exactly at 0 = j omega for omega = 0:
    # it resonates (a constant reference leaves an error growing like t), and sinusoid_error says
    # so instead of numpy's "Singular matrix" (the rounding radius of the zero matrix is 0)
    for predict in (error_gain, sinusoid_error):
        with pytest.raises(ControlInputError, match="resonates"):
            predict([[0.0]], [[1.0]], [[0.0]], 1.0, 0.0)


def test_sinusoid_response_of_a_triangular_loop_with_nearly_equal_poles_is_exact():
    # A - BK = [[-4, 1], [0, -4 + 9e-16]]: scipy's expm of a triangular matrix cancels in its
    # (e^b - e^a) / (b - a) shortcut, and x1(1) came out 0.01953 for t e^(-4t) = 0.01832
    Acl = [[-4.0, 1.0], [0.0, -4.0 + 9e-16]]
    t = np.arange(0.0, 4.0, 1.0)
    res = sinusoid_response(Acl, [[0.0], [1.0]], [[0.0, 0.0]], [[0.0], [0.0]], 1.0, [0, 1], t)
    exact = np.column_stack([t, np.ones_like(t)]) * np.exp(-4 * t)[:, None]
    np.testing.assert_allclose(res.x, exact, rtol=1e-12, atol=1e-300)


def test_an_unstable_loop_over_a_coarse_grid_stops_in_words_without_a_numpy_warning():
    # e^{sqrt(50) 50} overflows in one step: the response says so, and numpy stays quiet
    A, B = np.array([[0.0, 1.0], [50.0, 0.0]]), np.array([[0.0], [1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = sinusoid_response(A, B, [[0.0, 0.0]], [[1.0], [0.0]], omega=1.0,
                                t=np.linspace(0.0, 200.0, 5), x0=[1.0, 0.0])
    assert res.diverged and "unstable" in res.message and res.t.size == 1


# From a mutation review: each test below fails on a small slip in the code that the tests above
# let through

def test_sinusoid_response_on_a_jittered_grid_equals_simulate_feedback():
    # Guards the per-step exponential of a non-uniform grid (e^(Acl h_k), not e^(Acl h_0)) and
    # the 1e-12 test for "uniform": steps of 0.1 s +- 1e-5 s must not reuse one step's matrix
    A, B, K = [[0, 1], [-3, -2]], [[0], [1]], [[3, 3]]
    t = np.linspace(0, 10, 101)
    t[1:-1] += 1e-5 * np.random.default_rng(0).uniform(-1, 1, 99)
    fr = sinusoid_response(A, B, K, np.eye(2), 2.0, [1, 0], t)
    sim = simulate_feedback(A, B, K, [1, 0], t, x_ref=Sinusoid(omega=2.0))
    np.testing.assert_allclose(fr.x, sim.x, atol=1e-8)


def test_error_transfer_function_keeps_a_small_true_coefficient():
    # Guards the 1e-10 cleaning threshold: feedforward r'' + 2 r' + 3 r with r'' off by d leaves
    # G_e(s) = d s^2 / (s^2 + 5 s + 6) (from (s^2 + 5s + 6) x1 = ((1 + d) s^2 + 5 s + 6) r);
    # d = 1e-9 is 6e-10 of the denominator at the poles' scale, above 1e-10: it is kept
    d = 1e-9
    G = error_transfer_function([[0, 1], [-3, -2]], [[0], [1]], [[3, 3]], np.eye(2),
                                u_ff=[[3, 2, 1 + d]])
    np.testing.assert_allclose(G.num[0][0], [d, 0, 0], rtol=1e-4, atol=1e-18)
    np.testing.assert_allclose(G.den[0][0], [1, 5, 6])


def test_fit_sinusoid_says_why_too_few_or_too_short_samples_are_refused():
    # 2 samples: "at least 3 samples" (guards the count, not a later rank failure); samples over
    # 1e-9 s of a 6.3 s period: cos(t) is 1 to the last digit, the matrix singular to rounding,
    # refused (guards rank < 3) as too short a stretch, not as too sparse sampling
    with pytest.raises(ControlInputError, match="at least 3 samples"):
        fit_sinusoid([0.0, 1.0], [0.0, 0.8], 1.0)
    t = np.linspace(0, 1e-9, 5)
    with pytest.raises(ControlInputError, match="too small a part of the period 6.28 s"):
        fit_sinusoid(t, np.sin(t), 1.0)


def test_a_frequency_whose_derivatives_overflow_is_refused_with_the_range_that_works():
    # an audit: sinusoid_error(..., 1e200, u_ff=[[3, 2, 1]]) returned gain = nan with only
    # numpy's RuntimeWarnings ((j omega)^2 = 1e400); the loop uses r'', finite for omega up to
    # about 1.34e154 at amplitude 1
    loop = (A, B, K, np.eye(2))
    calls = {"sinusoid_error": lambda w, a: sinusoid_error(*loop, w, u_ff=[[3, 2, 1]],
                                                           amplitude=a),
             "error_gain": lambda w, a: error_gain(*loop, w, u_ff=[[3, 2, 1]]),
             "sinusoid_response": lambda w, a: sinusoid_response(
                 *loop, w, [0, 0], np.linspace(0, 1, 5), u_ff=[[3, 2, 1]], amplitude=a)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name, call in calls.items():
            with pytest.raises(ControlInputError, match=rf"{name}: r'', which the loop uses .*"
                               r"beyond floating point.*finite for omega up to about "
                               r"1\.34e\+154 rad/s"):
                call(1e200, 1.0)
        with pytest.raises(ControlInputError, match=r"At amplitude 1e\+100, r'' is finite for "
                           r"omega up to about 1\.34e\+104"):
            sinusoid_error(*loop, 1e150, u_ff=[[3, 2, 1]], amplitude=1e100)
        # a zero coefficient on r'' does not use it: (j omega)^2 is not formed (0 * inf = nan)
        err = sinusoid_error(*loop, 1e200, u_ff=[[3, 2, 0]])
        assert np.isfinite(err.gain) and err.gain == error_gain(*loop, 1e200, u_ff=[[3, 2]])
        assert np.isfinite(sinusoid_error(*loop, 1e150, u_ff=[[3, 2, 1]]).amplitude)


def test_error_transfer_function_keeps_a_true_coefficient_beside_poles_six_decades_apart():
    # an audit's case: the cleaning threshold, at the poles' scale, set the true 1e-5 constant
    # of G_e to zero, so G_e(0) = 0 where steady_state_error gives -1e-5. The exact
    # polynomials (sympy, rational): G_e = -(1e5 s^2 + 100000100 s + 1) / (1e5 s^2 + ...)
    A2, B2 = np.array([[0, 1], [-1e-5, -1.0]]), np.array([[0], [1.0]])
    K2 = acker(A2, B2, [-0.001, -1000])
    G = error_transfer_function(A2, B2, K2, [[1], [0]])
    s_ = sp.symbols("s")
    Acl = sp.Matrix(sp.nsimplify(A2 - B2 @ K2, rational=True))
    exact = sp.cancel((sp.Matrix([[1, 0]]) * (s_ * sp.eye(2) - Acl).inv()
                       * sp.Matrix(sp.nsimplify(B2 @ K2 @ [[1], [0]], rational=True)))[0] - 1)
    for point in (0, 0.01j, 3.0j):
        assert complex(G(point)) == pytest.approx(complex(exact.subs(s_, point)), rel=1e-9)
    assert complex(G(0)).real == pytest.approx(steady_state_error(A2, B2, K2, [1, 0])[0],
                                               rel=1e-9)


def test_error_transfer_function_beyond_the_exact_sizes_agrees_with_error_gain():
    # past _exact.MAX_STATES the polynomials come from eigenvalues (and are cleaned)
    from ctrlnb import _exact
    n = _exact.MAX_STATES + 1
    An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
    Kn = acker(An, Bn, -1.0 - 0.1 * np.arange(n))
    x_ref = np.eye(n, 1)
    G = error_transfer_function(An, Bn, Kn, x_ref)
    for w in (0.0, 0.5, 2.0):
        assert complex(G(1j * w)) == pytest.approx(complex(error_gain(An, Bn, Kn, x_ref, w)),
                                                   rel=1e-7, abs=1e-12)


def test_the_exact_polynomials_reach_max_states_and_the_fallback_keeps_its_cleaning():
    # a mutation review: the boundary n = MAX_STATES and the fallback's u_ff, E and cleaning
    # were untested
    from ctrlnb import _exact
    for n in (_exact.MAX_STATES, _exact.MAX_STATES + 1):
        An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
        Kn = acker(An, Bn, -1.0 - 0.1 * np.arange(n))
        G = error_transfer_function(An, Bn, Kn, np.eye(n))      # exact G_e = -s^n / den
        num = G.num[0][0]
        assert num.size == n + 1 and num[0] == pytest.approx(-1)
        assert np.all(num[1:] == 0)               # exact zeros, or cleaned to zero
        assert ct.step_response(G, 1.0).outputs.shape[-1] > 1   # proper
        # u_ff and E on the same path, against the frequency response itself
        x_ref, u_ff, E = np.eye(n, 1), [[0.5, 0.2]], np.eye(n)[:, [0]]
        G = error_transfer_function(An, Bn, Kn, x_ref, u_ff=u_ff, E=E)
        for w in (0.0, 0.7):
            assert complex(G(1j * w)) == pytest.approx(
                complex(error_gain(An, Bn, Kn, x_ref, w, u_ff=u_ff, E=E)), rel=1e-7, abs=1e-12)


def test_max_states_is_the_largest_system_computed_exactly(monkeypatch):
    from ctrlnb import _exact
    calls = []
    real = _exact.error_polynomials
    monkeypatch.setattr(_exact, "error_polynomials", lambda *a: calls.append(1) or real(*a))
    for n in (_exact.MAX_STATES, _exact.MAX_STATES + 1):
        An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
        error_transfer_function(An, Bn, acker(An, Bn, -1.0 - 0.1 * np.arange(n)), np.eye(n, 1))
    assert calls == [1]


def test_error_polynomials_drop_the_powers_that_cancel_exactly():
    from ctrlnb._exact import error_polynomials
    n = 4
    An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
    num, den = error_polynomials(An, Bn, acker(An, Bn, [-1, -2, -3, -4]), np.eye(n), None,
                                 None, np.eye(1, n))
    assert num == [-1.0, 0.0, 0.0, 0.0, 0.0] and den == [1.0, 10.0, 35.0, 50.0, 24.0]


def test_polynomials_past_the_floats_are_a_clear_error():
    with pytest.raises(ControlInputError, match=r"coefficient of the transfer function is too "
                                                r"large for floating point .* Rescale"):
        error_transfer_function([[1e200, 1], [0, 1e200]], [[0], [1]], [[0, 0]], [[1], [0]])


def test_sinusoid_response_reports_a_feedforward_on_an_input_that_moves_nothing():
    # u = u_ff - K (x - x_ref) as returned, for every input: here the second input's column of
    # B is zero, so its feedforward r' never reaches the state (the loop's B K x_ref + B u_ff
    # has no r' column) but is still part of u (amplitude 2 for r = sin 2t)
    A2, B2 = np.array([[0.0, 1.0], [-3.0, -2.0]]), np.array([[0.0, 0.0], [1.0, 0.0]])
    K2 = np.array([[3.0, 3.0], [0.0, 0.0]])
    t = np.linspace(0, 5, 51)
    r = Sinusoid(omega=2.0)
    fr = sinusoid_response(A2, B2, K2, [[1], [0]], 2.0, [0, 0], t, u_ff=[[0, 0], [0, 1]])
    sim = simulate_feedback(A2, B2, K2, [0, 0], t, x_ref=stack(r, 0.0), u_ff=stack(0.0, r.diff()))
    np.testing.assert_allclose(fr.x, sim.x, atol=1e-9)
    np.testing.assert_allclose(fr.u, sim.u, atol=1e-9)
    np.testing.assert_allclose(fr.u[:, 1], 2.0 * np.cos(2.0 * t), atol=1e-12)


def test_resonance_is_judged_within_the_rounding_of_the_eigenvalues_not_exactly():
    # Raises: j omega within 100 eps ||A - BK|| (times the condition number, 1 for this normal
    # A - BK = [[0, 2], [-2, 0]]) of a pole is resonance; twice that away it is not
    A2, B2, K2 = np.array([[0.0, 2.0], [-3.0, -2.0]]), np.array([[0.0], [1.0]]), [[-1.0, -2.0]]
    radius = 100 * np.finfo(float).eps * np.linalg.norm([[0.0, 2.0], [-2.0, 0.0]])
    for w in (2.0, 2.0 + 0.6 * radius):
        with pytest.raises(ControlInputError, match="resonates"):
            error_gain(A2, B2, K2, np.eye(2), w)
    assert np.isfinite(error_gain(A2, B2, K2, np.eye(2), 2.0 + 2 * radius))


def test_the_fallback_polynomials_keep_a_coefficient_above_1e_10_of_the_denominators():
    # beyond MAX_STATES a numerator coefficient below 1e-10 of the denominator's largest, both at
    # the poles' scale (as coefficients of z = s / rho), is rounding noise and dropped; one at
    # 3e-10 is kept: here the constant term u_ff = c puts G_e(0) = c / den(0)
    from ctrlnb import _exact
    n = _exact.MAX_STATES + 1
    An, Bn = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
    poles = -1.0 - 0.1 * np.arange(n)
    Kn, den = acker(An, Bn, poles), np.poly(poles)
    scale = np.max(np.abs(den) * np.max(np.abs(poles)) ** np.arange(n, -1, -1))
    for fraction, kept in ((3e-10, True), (3e-11, False)):
        c = fraction * scale
        G = error_transfer_function(An, Bn, Kn, np.eye(n, 1), u_ff=[[c]])
        expected = c / den[-1] if kept else 0.0
        assert complex(G(0)) == pytest.approx(expected, rel=1e-6, abs=1e-300)


def test_the_fallback_transfer_function_of_a_proper_loop_stays_proper_in_any_basis():
    # Returns: beyond MAX_STATES the numerator "is never of higher degree than the exact one (a
    # proper G_e stays proper)". The chain of 11 integrators in a rotated basis (x = Q z) makes
    # C A^j B, zero in exact arithmetic for j < 10, rounding noise of ~1e-16 instead of exact
    # zeros; x_ref on r .. r''' keeps G_e = C (sI - A + BK)^-1 (...) [1, s, s^2, s^3] - 1 proper
    from ctrlnb import _exact
    n = _exact.MAX_STATES + 1
    A0, B0 = np.eye(n, k=1), np.eye(n)[:, [n - 1]]
    K0 = acker(A0, B0, -1.0 - 0.3 * np.arange(n))
    Q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(n, n)))
    A2, B2, K2, C2 = Q @ A0 @ Q.T, Q @ B0, K0 @ Q.T, np.eye(1, n) @ Q.T
    x_ref = np.random.default_rng(1).normal(size=(n, 4))
    G = error_transfer_function(A2, B2, K2, x_ref, C=C2)
    assert G.num[0][0].size <= G.den[0][0].size == n + 1
    for w in (0.0, 0.5, 2.0):
        assert complex(G(1j * w)) == pytest.approx(
            complex(error_gain(A2, B2, K2, x_ref, w, C=C2)), rel=1e-6, abs=1e-9)


# From a mutation review of _exact.py: the exact polynomials against sympy's exact algebra

def _sympy_error_polynomials(A, B, K, M, F, E, C):
    """C (sI - A + BK)^-1 (BKM + BF + E) [1, s, ...]^T - 1 over sympy's rationals (each float
    read as the dyadic fraction it is), as (numerator, denominator), highest power first."""
    s = sp.Symbol("s")
    R = [sp.Matrix(np.atleast_2d(X).tolist()).applyfunc(sp.Rational) if X is not None else None
         for X in (A, B, K, M, F, E, C)]
    A_, B_, K_, M_, F_, E_, C_ = R
    Acl = A_ - B_ * K_
    Bref = B_ * K_ * M_
    if F_ is not None:
        Bref += B_ * F_
    if E_ is not None:
        Bref += E_
    n, q = Acl.rows, M_.cols
    den = (s * sp.eye(n) - Acl).det(method="berkowitz")
    powers = sp.Matrix([s**k for k in range(q)])
    num = sp.expand((C_ * (s * sp.eye(n) - Acl).adjugate() * Bref * powers)[0] - den)
    return ([float(c) for c in sp.Poly(num, s).all_coeffs()],
            [float(c) for c in sp.Poly(sp.expand(den), s).all_coeffs()])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_exact_error_polynomials_equal_sympys_rounded_once(seed):
    # "computed exactly ... and rounded once at the end": every coefficient is the float
    # nearest the exact one, with entries spread over six decades (1e-6 .. 1) as the notes'
    # poles can be, and a feedforward F and disturbance path E on r and r'
    from ctrlnb._exact import error_polynomials
    rng = np.random.default_rng(seed)
    n, q = 3, 2
    scale = 10.0 ** rng.integers(-6, 1, size=(n, n))
    A_ = rng.normal(size=(n, n)) * scale
    B_ = rng.normal(size=(n, 1))
    K_ = rng.normal(size=(1, n))
    M_ = rng.normal(size=(n, q))
    F_ = rng.normal(size=(1, q)) * 1e-6
    E_ = rng.normal(size=(n, q))
    C_ = np.eye(n)[[0]]
    for F, E in ((None, None), (F_, None), (None, E_), (F_, E_)):
        num, den = error_polynomials(A_, B_, K_, M_, F, E, C_)
        exact_num, exact_den = _sympy_error_polynomials(A_, B_, K_, M_, F, E, C_)
        assert den == exact_den
        assert num == exact_num


def test_a_coefficient_that_underflows_is_zero_not_minus_zero():
    # det(sI - diag(1e-200, -1e-200)) = s^2 - 1e-400: the constant term underflows, and is
    # written 0.0, not -0.0 (which a printed polynomial would show as "-0")
    import math

    from ctrlnb._exact import error_polynomials
    num, den = error_polynomials([[1e-200, 0], [0, -1e-200]], [[0], [1]], [[0, 0]], [[1], [0]],
                                 None, None, [[1, 0]])
    assert den == [1.0, 0.0, 0.0] and num[-1] == 0.0
    assert all(math.copysign(1.0, c) == 1.0 for c in num + den if c == 0)
