"""Exact LTI simulation, closed loops and the guarded nonlinear simulator (ctrlnb.simulate)."""

import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm, solve_sylvester

from ctrlnb import (
    ControlInputError,
    SimResult,
    Sinusoid,
    Step,
    augment_actuator,
    augment_integrator,
    simulate_discrete,
    simulate_feedback,
    simulate_lti,
    simulate_nonlinear,
    stack,
)

DI_A = np.array([[0.0, 1.0], [0.0, 0.0]])
SMD_A = np.array([[0.0, 1.0], [-3.0, -2.0]])
B2 = np.array([[0.0], [1.0]])
HYP = settings(max_examples=25, derandomize=True, deadline=None)


def closed_form_sinusoid(A_cl, F, omega, x0, t):
    """x' = A_cl x + F [sin wt, cos wt]: x = expm(A_cl t)(x0 - P w0) + P w(t), A_cl P - P S = -F."""
    S = np.array([[0.0, omega], [-omega, 0.0]])
    P = solve_sylvester(A_cl, -S, -F)
    W = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    return np.array([expm(A_cl * tk) @ (x0 - P @ W[0]) for tk in t]) + W @ P.T


# --------------------------------------------------------------------------- closed forms
def test_regulator_closed_form():
    t = np.arange(0, 8.05, 0.1)
    res = simulate_feedback(DI_A, B2, [6, 5], [1, 0], t)
    assert isinstance(res, SimResult) and not res.diverged and res.message == ""
    np.testing.assert_allclose(res.x[:, 0], 3 * np.exp(-2 * t) - 2 * np.exp(-3 * t), atol=1e-13)
    np.testing.assert_allclose(res.x[:, 1], -6 * np.exp(-2 * t) + 6 * np.exp(-3 * t), atol=1e-13)
    np.testing.assert_allclose(res.u[:, 0], -(6 * res.x[:, 0] + 5 * res.x[:, 1]), atol=1e-13)
    assert res.x.shape == (t.size, 2) and res.u.shape == (t.size, 1)


def test_set_point_closed_form_settles_at_half():
    t = np.linspace(0, 10, 201)
    res = simulate_feedback(SMD_A, B2, [3, 3], [0, 0], t, x_ref=[4, 0])
    np.testing.assert_allclose(res.x[:, 0], 2 - 6 * np.exp(-2 * t) + 4 * np.exp(-3 * t),
                               atol=1e-12)
    assert res.x[-1, 0] == pytest.approx(2.0, abs=1e-7)
    # a scalar reference means [r, r', ...]: the same loop
    res2 = simulate_feedback(SMD_A, B2, [3, 3], [0, 0], t, x_ref=Step(4.0))
    np.testing.assert_allclose(res2.x, res.x, atol=1e-13)


def test_sinusoid_steady_state_amplitude_from_frequency_response():
    w = 2.0
    K = np.array([[3.0, 3.0]])
    A_cl = SMD_A - B2 @ K
    t = np.linspace(0, 25, 2501)
    res = simulate_feedback(SMD_A, B2, K, [0, 0], t, x_ref=Sinusoid(omega=w))
    # G(s) = e1^T (sI - A_cl)^-1 B K [1, s]^T from r to x1
    G = np.linalg.solve(1j * w * np.eye(2) - A_cl, B2 @ K @ np.array([1.0, 1j * w]))[0]
    late = t > 15
    np.testing.assert_allclose(res.x[late, 0], abs(G) * np.sin(w * t[late] + np.angle(G)),
                               atol=1e-10)
    assert abs(G) < 1  # the notes' tracking lags and shrinks the sinusoid


def test_integrator_sinusoid_tracking_closed_form():
    w = 2.0
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, B2)
    K = np.array([[24.0, 23.0, 7.0]])
    r = Sinusoid(omega=w)
    t = np.arange(0, 25.05, 0.1)
    res = simulate_feedback(A_aug, B_aug, K, [0, 0, 0], t, x_ref=stack(0, r, r.diff()),
                            disturbance=r, E=B_ref)
    # forcing B K [0, sin, w cos] - B_ref... written on w = [sin, cos]
    F = B_aug @ K @ np.array([[0, 0], [1, 0], [0, w]]) + B_ref @ np.array([[1.0, 0.0]])
    expected = closed_form_sinusoid(A_aug - B_aug @ K, F, w, np.zeros(3), t)
    np.testing.assert_allclose(res.x, expected, atol=1e-11)


@pytest.mark.parametrize("b", [1e8, 1e20])
def test_a_large_input_matrix_keeps_the_exact_path_exact(b):
    # x' = -x + b u, u = 1: x = b (1 - e^-t). The augmented exponential's squarings used to be
    # set by b alone: 27 % to 58 % off for b = 1e20
    t = np.linspace(0, 1, 5)
    res = simulate_lti([[-1.0]], [[b]], [0.0], t, u=1.0, blowup=1e300)
    assert np.allclose(res.x[:, 0], b * (1 - np.exp(-t)), rtol=1e-12, atol=0)


def test_the_block_scaling_is_only_for_a_block_triangular_matrix():
    # scaling the upper-right block alone is a similarity only when the lower-left one is 0
    from ctrlnb._exponential import expm as ours
    coupled = np.array([[1.0, 1e6], [-1e-6, 0.0]])
    assert np.array_equal(ours(coupled, split=1), ours(coupled))
    # and where it applies, it agrees with scipy (which is exact on a 2 x 2 triangle)
    triangle = np.array([[1.0, 1e20], [0.0, -0.5]])
    assert np.allclose(ours(triangle, split=1), expm(triangle), rtol=1e-13, atol=0)


def test_exact_path_agrees_with_solve_ivp_on_the_actuator_example():
    w = 2.0
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, B2)
    A4, B4 = augment_actuator(A_aug, B_aug, 5.0)
    E4 = np.vstack([B_ref, [[0.0]]])
    from ctrlnb import place

    K = place(A4, B4, [-2, -3, -4, -10])
    r = Sinusoid(omega=w)
    x_ref = stack(0, r, r.diff(), r.diff(2) + 2 * r.diff() + 3 * r)
    t = np.arange(0, 20.05, 0.1)
    exact = simulate_feedback(A4, B4, K, np.zeros(4), t, x_ref=x_ref, disturbance=r, E=E4)
    ode = simulate_feedback(A4, B4, K, np.zeros(4), t, x_ref=x_ref, disturbance=r, E=E4,
                            method="RK45", rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(exact.x, ode.x, atol=1e-7)
    np.testing.assert_allclose(exact.u, ode.u, atol=1e-6)
    # the notes: "the performance with u_ss is slightly better than without"
    without = simulate_feedback(A4, B4, K, np.zeros(4), t, x_ref=stack(0, r, r.diff(), 0),
                                disturbance=r, E=E4)
    late = t > 10
    err_with = np.max(np.abs(exact.x[late, 1] - np.sin(w * t[late])))
    err_without = np.max(np.abs(without.x[late, 1] - np.sin(w * t[late])))
    assert err_with < err_without


def test_callable_reference_takes_the_ode_path_and_agrees():
    r = Sinusoid(omega=2.0)
    t = np.linspace(0, 10, 201)
    exact = simulate_feedback(SMD_A, B2, [3, 3], [0.5, 0], t, x_ref=r)
    ode = simulate_feedback(SMD_A, B2, [3, 3], [0.5, 0], t, x_ref=lambda tt: r.state(tt, 2))
    np.testing.assert_allclose(exact.x, ode.x, atol=1e-7)


def test_input_disturbance_defaults_to_B():
    t = np.linspace(0, 12, 121)
    K = np.array([[3.0, 3.0]])
    res = simulate_feedback(SMD_A, B2, K, [0, 0], t, disturbance=Step(1.0))
    x_ss = -np.linalg.solve(SMD_A - B2 @ K, B2[:, 0])
    np.testing.assert_allclose(res.x[-1], x_ss, atol=1e-7)
    # feed-forward of -1 cancels the disturbance exactly
    res2 = simulate_feedback(SMD_A, B2, K, [0, 0], t, disturbance=Step(1.0), u_ff=-1.0)
    np.testing.assert_allclose(res2.x, 0, atol=1e-14)


def test_nonuniform_grid_matches_uniform():
    t = np.linspace(0, 5, 51)
    rng = np.random.default_rng(0)
    t2 = np.unique(np.concatenate([t, rng.uniform(0, 5, 30)]))
    a = simulate_feedback(SMD_A, B2, [3, 3], [1, 0], t, x_ref=Sinusoid(omega=1.5))
    b = simulate_feedback(SMD_A, B2, [3, 3], [1, 0], t2, x_ref=Sinusoid(omega=1.5))
    idx = np.searchsorted(t2, t)
    np.testing.assert_allclose(b.x[idx], a.x, atol=1e-12)


def test_grid_not_starting_at_zero_uses_absolute_time():
    r = Sinusoid(omega=1.0)
    full = simulate_feedback(SMD_A, B2, [3, 3], [0, 0], np.linspace(0, 6, 61), x_ref=r)
    late = simulate_feedback(SMD_A, B2, [3, 3], full.x[30], np.linspace(3, 6, 31), x_ref=r)
    np.testing.assert_allclose(late.x, full.x[30:], atol=1e-12)


# --------------------------------------------------------------------------- saturation
@pytest.mark.parametrize("x_des, settles_at", [(4.0, 10.0 / 3.0), (2.0, 2.0)])
def test_saturation_limits_the_applied_input(x_des, settles_at):
    # the notes' actuator-constraint example: holding x1 = 4 needs u = 3 * 4 = 12 > 10, so x1
    # can only reach 10 / 3; the set point 2 (u = 6) is reachable
    A_aug, B_aug, B_ref = augment_integrator(SMD_A, B2)
    K = np.array([[24.0, 23.0, 7.0]])
    t = np.arange(0, 15.05, 0.1)
    res = simulate_feedback(A_aug, B_aug, K, [0, 0, 0], t, x_ref=stack(0, x_des, 0),
                            disturbance=Step(x_des), E=B_ref, limit=10.0)
    assert not res.diverged
    assert np.max(np.abs(res.u)) <= 10.0 + 1e-12
    np.testing.assert_allclose(res.u, np.clip(res.u_cmd, -10, 10))
    assert res.u_cmd is not res.u
    assert res.x[-1, 1] == pytest.approx(settles_at, abs=1e-2)


# --------------------------------------------------------------------------- simulate_lti
def test_free_response_is_the_matrix_exponential():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 3))
    x0 = rng.normal(size=3)
    t = np.linspace(0, 2, 21)
    res = simulate_lti(A, np.zeros((3, 1)), x0, t)
    expected = np.array([expm(A * tk) @ x0 for tk in t])
    np.testing.assert_allclose(res.x, expected, rtol=1e-11, atol=1e-12)


def test_first_order_hold_is_exact_for_a_ramp():
    t = np.linspace(0, 2, 11)
    res = simulate_lti(DI_A, B2, [0, 0], t, u=t)          # x'' = t
    np.testing.assert_allclose(res.x[:, 0], t ** 3 / 6, atol=1e-13)
    np.testing.assert_allclose(res.x[:, 1], t ** 2 / 2, atol=1e-13)
    np.testing.assert_array_equal(res.u[:, 0], t)


@HYP
@given(a=st.floats(0.1, 3), w=st.floats(0.1, 4), p=st.floats(-3, 3))
def test_sinusoid_input_is_exact(a, w, p):
    t = np.linspace(0, 4, 41)
    res = simulate_lti(DI_A, B2, [0, 0], t, u=Sinusoid(a, w, p))
    # x'' = a sin(w t + p), x(0) = x'(0) = 0
    x1 = (a / w ** 2) * (np.sin(p) - np.sin(w * t + p) + w * t * np.cos(p))
    np.testing.assert_allclose(res.x[:, 0], x1, atol=1e-10)


def test_callable_and_grid_inputs():
    t = np.linspace(0, 3, 31)
    a = simulate_lti(SMD_A, B2, [1, 0], t, u=lambda tt: [np.sin(tt)])
    b = simulate_lti(SMD_A, B2, [1, 0], t, u=np.sin(t))
    np.testing.assert_array_equal(a.x, b.x)
    c = simulate_lti(SMD_A, B2, [1, 0], t, u=Sinusoid())
    np.testing.assert_allclose(b.x, c.x, atol=2e-3)      # hold error of a sampled sine, dt = 0.1
    fine = np.linspace(0, 3, 3001)
    d = simulate_lti(SMD_A, B2, [1, 0], fine, u=np.sin(fine))
    np.testing.assert_allclose(d.x[::100], c.x, atol=1e-6)   # FOH error shrinks as dt^2


def test_simulate_lti_equals_open_loop_feedback():
    t = np.linspace(0, 3, 31)
    a = simulate_lti(SMD_A, B2, [1, 0], t, u=Step(2.0))
    b = simulate_feedback(SMD_A, B2, [0, 0], [1, 0], t, u_ff=Step(2.0))
    np.testing.assert_allclose(a.x, b.x, atol=1e-13)
    np.testing.assert_allclose(a.u, b.u, atol=1e-13)


# --------------------------------------------------------------------------- divergence
@pytest.mark.parametrize("kwargs", [{}, {"method": "RK45"}, {"limit": 50.0, "blowup": 1e4}])
def test_unstable_closed_loop_stops_early(kwargs):
    t = np.linspace(0, 60, 601)
    # K = [-6, 5] puts a pole at +1: x grows like e^t and passes 1e6 near t = 14
    res = simulate_feedback(DI_A, B2, [-6, 5], [1, 0], t, **kwargs)
    assert res.diverged
    assert "stopped early" in res.message and "unstable" in res.message
    assert 1 < res.t[-1] < 40          # stopped well before the end of the grid (60 s)
    assert res.x.shape == (res.t.size, 2) and res.u.shape == (res.t.size, 1)
    assert np.max(np.abs(res.x)) <= kwargs.get("blowup", 1e6)


def test_finite_time_blowup_in_nonlinear_system():
    res = simulate_nonlinear(lambda t, x: x ** 2, [1.0], np.linspace(0, 2, 201))
    assert res.diverged and res.t[-1] < 1.0 and "near t =" in res.message
    np.testing.assert_allclose(res.x[:, 0], 1 / (1 - res.t), rtol=1e-6)


def test_stiff_system_stops_on_the_wall_time_budget():
    res = simulate_nonlinear(lambda t, x: -1e8 * x, [1.0], np.linspace(0, 100, 11),
                             max_wall_time=0.2)
    assert res.diverged and "max_wall_time" in res.message and "Radau" in res.message
    ok = simulate_nonlinear(lambda t, x: -1e8 * x, [1.0], np.linspace(0, 100, 11),
                            method="Radau")
    assert not ok.diverged and abs(ok.x[-1, 0]) < 1e-6


def test_max_step_defaults_to_the_grid_spacing():
    # a narrow pulse at t = 5 between samples would be stepped over by an unconstrained solver
    def f(t, x):
        return [1.0 if 5.0 <= t <= 5.02 else 0.0]

    t = np.linspace(0, 10, 501)                     # spacing 0.02
    res = simulate_nonlinear(f, [0.0], t)
    assert res.x[-1, 0] == pytest.approx(0.02, rel=0.05)


def test_nonlinear_pendulum_energy_is_conserved():
    def f(t, x):
        return [x[1], -np.sin(x[0])]

    res = simulate_nonlinear(f, [1.0, 0.0], np.linspace(0, 20, 401))
    energy = 0.5 * res.x[:, 1] ** 2 - np.cos(res.x[:, 0])
    np.testing.assert_allclose(energy, energy[0], atol=1e-7)
    assert res.u.shape == (401, 0)


# --------------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("kwargs, match", [
    ({"t": [0, 2, 1]}, "strictly increasing"),
    ({"t": [[0, 1]]}, "1-D"),
    ({"x0": [1, 0, 0]}, "x0 must have 2 entries"),
    ({"K": [1, 2, 3]}, "K has the wrong number of columns"),
    ({"x_ref": [1, 2, 3]}, "x_ref must have 2 entries"),
    ({"x_ref": stack(1, 2, 3)}, "x_ref has 3 components"),
    ({"x_ref": lambda t: [1, 2, 3]}, r"x_ref\(t\) must return 2"),
    ({"u_ff": "big"}, "u_ff"),
    ({"limit": -1}, "limit"),
    ({"method": "euler"}, "method must be"),
    ({"method": "exact", "limit": 1.0}, "method='exact'"),
    ({"E": [[1, 0, 0]]}, "E has the wrong number of rows"),
    ({"x0": [2e6, 0]}, "blowup"),
])
def test_feedback_bad_inputs(kwargs, match):
    args = {"A": SMD_A, "B": B2, "K": [3, 3], "x0": [0, 0], "t": np.linspace(0, 1, 11)}
    args.update(kwargs)
    with pytest.raises(ControlInputError, match=match):
        simulate_feedback(**args)


def test_scalar_reference_for_two_inputs_is_rejected():
    with pytest.raises(ControlInputError, match="stack"):
        simulate_feedback(np.zeros((2, 2)), np.eye(2), np.eye(2), [0, 0], [0, 1], u_ff=Step(1.0))


def test_nonlinear_bad_inputs():
    with pytest.raises(ControlInputError, match="f must be a function"):
        simulate_nonlinear("f", [0.0], [0, 1])
    with pytest.raises(ControlInputError, match="must return 2"):
        simulate_nonlinear(lambda t, x: [0.0], [0.0, 1.0], [0, 1])
    with pytest.raises(ControlInputError, match="method"):
        simulate_nonlinear(lambda t, x: -x, [1.0], [0, 1], method="euler")


def test_single_sample_grid():
    res = simulate_feedback(SMD_A, B2, [3, 3], [1, 0], [0.0])
    assert res.x.shape == (1, 2) and not res.diverged
    assert simulate_nonlinear(lambda t, x: -x, [1.0], [0.0]).x.shape == (1, 1)


def test_a_constant_input_written_as_one_row_is_a_constant():
    t = np.linspace(0.0, 1.0, 11)
    row = simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=[[1.0, 2.0]])
    flat = simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=[1.0, 2.0])
    np.testing.assert_allclose(row.x, flat.x)
    np.testing.assert_allclose(row.x[-1], [1.0, 2.0])


# --------------------------------------------------------------------------- review fixes
@pytest.mark.parametrize("t", [np.sort(np.r_[np.linspace(0, 10, 101), 5.00001]),
                               np.r_[0, np.logspace(-3, 1, 100)]],
                         ids=["one close pair", "logarithmic"])
def test_default_max_step_is_not_set_by_the_closest_samples(t):
    # min(diff(t)) made the solver take ~1e6 steps here and run out of wall time
    res = simulate_nonlinear(lambda tt, x: -x, [1.0], t, max_wall_time=2.0)
    assert not res.diverged and res.t.size == t.size
    np.testing.assert_allclose(res.x[:, 0], np.exp(-t), rtol=1e-6)
    u = np.linspace(0, 10, 101)              # a uniform grid keeps its step (same results)
    np.testing.assert_array_equal(simulate_nonlinear(lambda tt, x: -x, [1.0], u).x,
                                  simulate_nonlinear(lambda tt, x: -x, [1.0], u,
                                                     max_step=np.min(np.diff(u))).x)


def test_out_of_time_message_names_the_step_budget_not_gains():
    res = simulate_nonlinear(lambda tt, x: -x, [1.0], np.linspace(0, 10, 11), max_step=1e-7,
                             max_wall_time=0.2)
    assert res.diverged and "max_wall_time" in res.message
    assert "max_step = 1e-07 s" in res.message and "raise it" in res.message


@pytest.mark.parametrize("t, match", [
    (["0", "1", "2"], "without quotes or True/False"),
    ([False, True], "without quotes or True/False"),
    (np.array([0, 1j, 2j]), "t must be real"),
    ([[0, 1], [2]], "t has rows of different lengths"),
    (np.linspace(0, 1, 5)[None, :], r"shape \(1, 5\) \(for a row of times pass t.ravel\(\)\)"),
])
def test_time_grid_is_checked_like_other_arrays(t, match):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")                       # no ComplexWarning either
        for call in (lambda: simulate_lti(SMD_A, B2, [1, 0], t),
                     lambda: simulate_nonlinear(lambda tt, x: -x, [1.0], t),
                     lambda: simulate_feedback(SMD_A, B2, [3, 3], [1, 0], t, limit=5)):
            with pytest.raises(ControlInputError, match=match):
                call()


def test_a_column_of_times_is_taken_everywhere():
    t = np.linspace(0, 2, 21)
    flat = simulate_lti(SMD_A, B2, [1, 0], t, u=Step(1.0))
    col = simulate_lti(SMD_A, B2, [1, 0], t[:, None], u=Step(1.0))
    np.testing.assert_array_equal(col.t, t)
    np.testing.assert_array_equal(col.x, flat.x)
    assert simulate_nonlinear(lambda tt, x: -x, [1.0], t[:, None]).t.shape == (21,)


def test_overflow_of_the_step_exponential_is_reported_without_a_warning():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")                       # expm's overflow stays inside
        res = simulate_lti([[1.0]], [1.0], [1.0], [0.0, 1.0, 1000.0])
        fb = simulate_feedback([[1.0]], [1.0], [0.0], [1.0], [0.0, 1000.0])
    assert res.diverged and res.t.size == 2 and fb.diverged and fb.t.size == 1
    assert "from t = 1 to 1000 s the matrix exponential overflows" in res.message
    assert "overflows" in fb.message


def test_a_step_whose_exponent_overflows_is_an_overflow_only_when_it_grows():
    import warnings
    big = [0.0, 5e9, 1e10]                                   # A h = +-inf in floating point
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        grows = simulate_lti([[1e300]], [1.0], [1.0], big)
        decays = simulate_lti([[-1e300]], [1.0], [1.0], big)  # e^(A h) = 0: the state is gone
    assert grows.diverged and "the matrix exponential overflows" in grows.message
    assert not decays.diverged and decays.message == ""
    np.testing.assert_array_equal(decays.x, [[1.0], [0.0], [0.0]])


@pytest.mark.parametrize("run, call", [
    (lambda f: simulate_lti(SMD_A, B2, [0, 0], np.linspace(0, 1, 11), u=f), r"u\(t\)"),
    (lambda f: simulate_feedback(SMD_A, B2, [3, 3], [0, 0], np.linspace(0, 1, 11), u_ff=f,
                                 limit=5), r"u_ff\(t\)"),
])
def test_a_signal_function_that_returns_none_is_named(run, call):
    with pytest.raises(ControlInputError,
                       match=call + r" returned None \(no numbers\) at t = 0; it must return "
                                    r"1 number\(s\) \(shape \(1,\)"):
        run(lambda t: None)
    with pytest.raises(ControlInputError, match=call + r" returned None .* at t = 0\.5"):
        run(lambda t: 1.0 if t < 0.5 else None)          # a branch without a return


def test_f_returning_none_is_named():
    with pytest.raises(ControlInputError, match=r"f\(t, x\) returned None .* 2 derivative"):
        simulate_nonlinear(lambda t, x: None, [1.0, 0.0], np.linspace(0, 1, 5))


def test_a_scalar_disturbance_is_the_same_on_every_input():
    # E = B with two inputs: d stands for [d, d], as in simulate_antiwindup
    t = np.linspace(0, 2, 21)
    one = simulate_feedback(np.zeros((2, 2)), np.eye(2), np.eye(2), [0, 0], t, disturbance=1.0)
    both = simulate_feedback(np.zeros((2, 2)), np.eye(2), np.eye(2), [0, 0], t,
                             disturbance=[1.0, 1.0])
    np.testing.assert_array_equal(one.x, both.x)
    np.testing.assert_allclose(one.x[-1], 1 - np.exp(-2.0) * np.ones(2), rtol=1e-9)


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_x0_exactly_at_blowup_is_refused():
    # "an x0 already that large is refused": the message says "at least blowup", so
    # |x0| = blowup is refused, by every simulator that takes blowup
    runs = (lambda: simulate_lti([[-0.5]], [1.0], [5.0], [0.0, 1.0], blowup=5.0),
            lambda: simulate_discrete([[0.5]], [1.0], [0.0], [-5.0], 3, blowup=5.0),
            lambda: simulate_feedback([[-0.5]], [1.0], [0.0], [5.0], [0.0, 1.0], blowup=5.0))
    for run in runs:
        with pytest.raises(ControlInputError, match=r"x0 is already at least blowup = 5"):
            run()
    assert not simulate_lti([[-0.5]], [1.0], [4.999], [0.0, 1.0], blowup=5.0).diverged


# --------------------------------------------------------------------------- against python-control
@HYP
@given(seed=st.integers(0, 10**6), n=st.integers(1, 4), m=st.integers(1, 2))
def test_simulate_lti_is_python_controls_forced_response(seed, n, m):
    """For samples on a uniform grid, simulate_lti's first-order hold is what
    control.forced_response computes (python-control interpolates the input linearly between
    the samples and propagates with matrix exponentials): the same states."""
    import control as ct

    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n)) - 0.5 * np.eye(n)
    B = rng.normal(size=(n, m))
    t = np.linspace(0.0, 2.0, 41)
    u = rng.normal(size=(t.size, m))
    x0 = rng.normal(size=n)
    ours = simulate_lti(A, B, x0, t, u=u if m > 1 else u[:, 0])
    sys = ct.ss(A, B, np.eye(n), np.zeros((n, m)), name="plant")
    # time, inputs, initial state in order: python-control 0.10.1 names them T, U, X0 and
    # 0.10.2 timepts, inputs, initial_state (pyproject.toml allows both)
    theirs = ct.forced_response(sys, t, u.T, x0)
    scale = 1.0 + np.abs(theirs.states).max()
    np.testing.assert_allclose(ours.x, theirs.states.T, rtol=0, atol=1e-9 * scale)


def test_simulate_lti_takes_an_uneven_grid_where_forced_response_does_not():
    """python-control 0.10 refuses an uneven grid for a continuous system ("time values must
    be equally spaced"); simulate_lti propagates each step with its own exponential, and
    agrees with a tight solve_ivp of the same linearly interpolated input."""
    import control as ct
    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(5)
    A, B = SMD_A, B2
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.2, 30))])
    u = rng.normal(size=t.size)
    with pytest.raises(ValueError, match="equally spaced"):
        ct.forced_response(ct.ss(A, B, np.eye(2), 0, name="smd"), t, u, [1, 0])  # in order
    ours = simulate_lti(A, B, [1, 0], t, u=u)
    ode = solve_ivp(lambda tk, x: A @ x + B[:, 0] * np.interp(tk, t, u), (t[0], t[-1]),
                    [1.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-13, max_step=0.01)
    np.testing.assert_allclose(ours.x, ode.y.T, rtol=0, atol=1e-8)


@pytest.mark.parametrize("t", [np.linspace(0.0, 20.0, 3), np.array([0.0, 10.0, 20.0, 23.0])],
                         ids=["uniform", "uneven"])
def test_a_triangular_system_with_nearly_equal_poles_is_exact(t):
    # scipy 1.17's expm of a triangular matrix cancels when two diagonal entries nearly agree:
    # here -0.1 * 3 and -0.3, one bit apart, gave x1(10) = 0.46875 for 10 e^-3 = 0.4979
    a = -0.3
    A = np.array([[-0.1 * 3, 1.0], [0.0, a]])
    B = np.array([[0.0], [1.0]])
    closed = np.column_stack([t * np.exp(a * t), np.exp(a * t)])
    free = simulate_lti(A, B, [0.0, 1.0], t)
    np.testing.assert_allclose(free.x, closed, rtol=1e-12, atol=1e-15)
    # the same loop closed by feedback: A - BK = [[-0.3, 1], [0, -0.1 * 3]]
    loop = simulate_feedback(np.array([[a, 1.0], [0.0, 0.0]]), B, [[0.0, 0.1 * 3]],
                             [0.0, 1.0], t)
    np.testing.assert_allclose(loop.x, closed, rtol=1e-12, atol=1e-15)


# --------------------------------------------------------------------------- a second audit
# a student's function checked at the run's first time only: later it gave a bare IndexError,
# a reshape ValueError, a solver failure or dropped imaginary parts; now a ControlInputError
# that names the time and what came back (warnings are errors: no ComplexWarning either)
T21 = np.linspace(0.0, 2.0, 21)
ORDER = r"def f\(t, x\) \(scipy's solve_ivp order; odeint's f\(x, t\) is the other way round\)"


def _pendulum_odeint(x, t):
    th, om = x
    return [om, -np.sin(th)]


@pytest.mark.parametrize("f", [lambda x, t: [x[1], -np.sin(x[0])], _pendulum_odeint],
                         ids=["indexing", "unpacking"])
def test_f_in_odeints_order_is_named_when_it_raises(f):
    # f(t0, x0) indexed or unpacked the time: a bare IndexError, or a message about the return
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError,
                           match=r"raised (IndexError|TypeError) when called at t = 0 with x = "
                                 r"x0 .* Called as f\(x, t\) it returns 2 number\(s\): f is "
                                 r"written in odeint's order\. .*" + ORDER) as err:
            simulate_nonlinear(f, [1.0, 0.0], T21)
    assert isinstance(err.value.__cause__, IndexError | TypeError)   # its traceback is kept


def test_an_error_inside_f_keeps_its_cause_and_the_order_hint():
    def f(t, x):
        return [x[1], -np.sin(x[0]) / undefined_gain]                 # noqa: F821

    with pytest.raises(ControlInputError, match="raised NameError") as err:
        simulate_nonlinear(f, [1.0, 0.0], T21)
    text = str(err.value)
    assert "time first, then the state" in text and "error is inside f" in text
    assert "written in odeint's order" not in text                    # it is not swapped
    assert isinstance(err.value.__cause__, NameError)


def _none_after_one(t, x):
    if t < 1:
        return -x


@pytest.mark.parametrize("f, x0, match", [
    (_none_after_one, [1.0, 0.0], r"f\(t, x\) returned None \(no numbers\) at t = 1\.\d*; it "
                                  r"must return 2 derivative\(s\).*every branch .* return"),
    (_none_after_one, [1.0], r"returned None \(no numbers\) at t = 1\.\d*; it must return 1 "),
    (lambda t, x: -x if t < 1 else np.zeros(3), [1.0, 0.0],
     r"must return 2 derivative\(s\) \(shape \(2,\)\) at every time of the run; at t = 1\.\d* "
     r"it returned shape \(3,\)"),
    (lambda t, x: -x if t < 1 else -x + 1j, [1.0, 0.0],
     r"f\(t, x\) must be real; at t = 1\.\d* it returned complex values"),
    (lambda t, x: -x + 1j, [1.0, 0.0], r"must be real; at t = 0 it returned complex values"),
    (lambda t, x: -x if t < 1 else ["0", "1"], [1.0, 0.0],
     r"f\(t, x\) must be numbers; got \['0', '1'\] at t = 1\.\d*"),
    (lambda t, x: -x if t < 1 else [1.0, [2.0, 3.0]], [1.0, 0.0], r"at t = 1\.\d*, which holds"),
    (lambda t, x: -x if t < 1 else [10**400, 0], [1.0, 0.0],
     r"^f\(t, x\) returned a number too large for floating point at t = 1\.\d* \(got about "
     r"1e400; the largest float is about 1\.8e308\)\. It must return 2 derivative\(s\).* "
     r"grows without bound\.$"),
], ids=["None", "None, one state", "wrong length", "complex later", "complex", "text",
        "ragged", "past the floats"])
def test_what_f_returns_is_checked_at_every_time(f, x0, match):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError, match=match):
            simulate_nonlinear(f, x0, T21)


@pytest.mark.parametrize("f, match", [
    (lambda t, x: -x if t < 1 else np.array([np.nan, 0.0]),
     r"^f\(t, x\) returned NaN or infinite values at t = 1(\.\d*)? s \(for x = \[.*\], it "
     r"returned \[nan +0\.\]\), so the RK45 solver could not go on: 10 of 21 samples "
     r"returned\. Check the function for a division by zero"),
    (lambda t, x: -x if t < 1 else np.array([np.inf, 0.0]), r"returned \[inf +0\.\]"),
    (lambda t, x: np.array([x[1], -np.sqrt(x[0])]), r"at t = 1\.\d* s \(for x = \[-.*nan\]"),
], ids=["NaN later", "inf later", "sqrt of a negative state"])
def test_a_run_stopped_by_nan_from_f_names_f_and_the_time(f, match):
    # NaN from f mid-run made every step fail: "Required step size is less than spacing
    # between numbers", which named neither f nor the time
    res = simulate_nonlinear(f, [1.0, 0.0], T21)
    assert res.diverged and np.all(np.isfinite(res.x))
    assert re.search(match, res.message), res.message


@pytest.mark.parametrize("method", ["RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"])
@pytest.mark.parametrize("bad", [np.nan, np.inf], ids=["NaN", "inf"])
def test_every_solver_names_f_when_it_returns_nan_later(method, bad):
    # BDF raised scipy's "array must not contain infs or NaNs" from deep in its step; LSODA
    # given inf stepped in place (step size 0) until max_wall_time, 20 s, then blamed stiffness
    res = simulate_nonlinear(lambda t, x: -x if t < 1 else np.array([bad, 0.0]), [1.0, 0.0],
                             T21, method=method)
    assert res.diverged and np.all(np.isfinite(res.x)) and res.t[-1] < 1.0
    assert re.search(rf"^f\(t, x\) returned NaN or infinite values at t = 1(\.\d*)? s .*so "
                     rf"the {method} solver could not go on: {res.t.size} of 21 samples",
                     res.message), res.message


@pytest.mark.parametrize("method", ["RK45", "BDF", "LSODA"])
def test_an_error_raised_by_f_itself_reaches_the_student(method):
    # the diagnosis of a failed step must not swallow f's own exception and its traceback
    import math
    with pytest.raises(ValueError, match="math domain error"):
        simulate_nonlinear(lambda t, x: [x[1], -math.sqrt(x[0])], [1.0, 0.0], T21,
                           method=method)


def test_a_solver_that_stops_advancing_is_stopped_at_once():
    # LSODA near this singularity takes steps of size 0 (about 900,000 in max_wall_time's 20 s)
    res = simulate_nonlinear(lambda t, x: np.array([x[1], 1 / (1.2 - t)]), [1.0, 0.0], T21,
                             method="LSODA")
    assert res.diverged and res.t[-1] <= 1.2
    assert re.search(r"^The LSODA solver stopped advancing at t = 1\.2 s \(its step size fell "
                     r"to 0: the derivative may be unbounded near there\); 12 of 21 samples "
                     r"returned\. ", res.message), res.message
    assert "max_wall_time" not in res.message


def test_the_nan_diagnosis_gives_up_after_its_step_budget():
    # the replay that names f's NaN is bounded: NaN beyond 200 steps of the last good point
    # is not looked for (the run keeps the solver's own message)
    from ctrlnb.simulate import _first_not_finite

    def f(t, x):
        return -x if t < 1 else np.array([np.nan])

    # max_step 0.01: at least 100 steps to reach t = 1
    near = _first_not_finite(f, "RK45", 0.0, np.array([1.0]), 5.0, 0.01, 1e-8, 1e-10)
    assert near is not None and 1.0 <= near[0] < 1.01 and np.isnan(near[2][0])
    assert _first_not_finite(f, "RK45", 0.0, np.array([1.0]), 5.0, 0.01, 1e-8, 1e-10,
                             steps=90) is None


def test_a_run_stopped_by_a_singularity_keeps_the_solvers_message():
    # no NaN: the derivative grows without bound near t = 1.2, which the solver reports itself
    res = simulate_nonlinear(lambda t, x: np.array([x[1], 1 / (1.2 - t)]), [1.0, 0.0], T21)
    assert res.diverged and "solver failed near t = 1.2" in res.message


def test_f_may_return_integers_or_a_column_later():
    # what is not a float vector of n is converted when it is numbers (the check's slow path)
    want = simulate_nonlinear(lambda t, x: -x if t < 1 else np.zeros(2), [1.0, 0.0], T21)
    for later in (lambda x: [0, 0], lambda x: np.zeros((2, 1)), lambda x: (0, 0.0)):
        got = simulate_nonlinear(lambda t, x, g=later: -x if t < 1 else g(x), [1.0, 0.0], T21)
        np.testing.assert_array_equal(got.x, want.x)


@pytest.mark.parametrize("later, match", [
    ([True, 0], r"x_ref\(t\) must be numbers; got \[True, 0\] at t = 1\.\d*"),
    (["4", 0], r"x_ref\(t\) must be numbers; got \['4', 0\] at t = 1\.\d*"),
    ([4.0, True], r"got \[4\.0, True\] at t = 1\.\d*"),              # numpy: a float array
    ([4.0, 1j], r"x_ref\(t\) must be real; at t = 1\.\d* it returned complex values"),
    (None, r"x_ref\(t\) returned None \(no numbers\) at t = 1\.\d*"),
    ([4.0, [0.0]], r"got \[4\.0, \[0\.0\]\] at t = 1\.\d*"),
])
def test_a_signal_function_is_checked_as_strictly_later_as_at_the_start(later, match):
    # at t0 these were refused; later in the run True was 1 and "4" was 4
    t = np.linspace(0, 5, 51)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError, match=match):
            simulate_feedback(DI_A, B2, [6, 5], [0, 0], t,
                              x_ref=lambda tt: [4, 0] if tt < 1 else later)


def test_a_signal_function_of_integers_is_still_numbers():
    t = np.linspace(0, 5, 51)
    ints = simulate_feedback(DI_A, B2, [6, 5], [0, 0], t, x_ref=lambda tt: [4, 0])
    floats = simulate_feedback(DI_A, B2, [6, 5], [0, 0], t, x_ref=lambda tt: np.array([4.0, 0]))
    np.testing.assert_array_equal(ints.x, floats.x)


@pytest.mark.parametrize("T", [2, 3, 5])
def test_a_constant_input_written_as_a_column_is_a_constant_on_every_grid(T):
    # u = [[1], [2]] for two inputs was a constant on 5 times and "the wrong number of
    # columns" on 2 (where it has one row per time); a column cannot be samples (those have m
    # columns), so it is the constant [1, 2], as a row [[1, 2]] and a flat [1, 2] are
    t = np.linspace(0.0, 1.0, T)
    flat = simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=[1.0, 2.0])
    for u in ([[1], [2]], np.array([[1.0], [2.0]])):
        col = simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=u)
        np.testing.assert_array_equal(col.x, flat.x)
        np.testing.assert_array_equal(col.u, flat.u)
    np.testing.assert_allclose(flat.x[-1], [1.0, 2.0])
    # samples of two inputs are still samples, and one column of samples is still refused
    ramp = np.column_stack([t, 2 * t])
    np.testing.assert_allclose(simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=ramp).u,
                               ramp)
    column = t[:, None]
    if T == 2:     # two times, two inputs: the column [[0], [1]] is the constant u = [0, 1]
        np.testing.assert_array_equal(
            simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=column).u, [[0, 1], [0, 1]])
    else:
        with pytest.raises(ControlInputError, match="wrong number of columns"):
            simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], t, u=column)


@pytest.mark.parametrize("run, verdict", [
    (lambda: simulate_lti([[-1.0]], [1.0], [0.0], np.linspace(0, 5, 51), u=2e6),
     r"The system is stable \(every pole, eigenvalue of A, has a negative real part\): the "
     r"state is large, not diverging, .* a large transient .* pass a larger blowup, e\.g\. "
     r"blowup=1e8\.$"),
    (lambda: simulate_feedback([[0, 1], [-3, -2]], [0, 1], [[3, 3]], [0, 0],
                               np.linspace(0, 5, 51), x_ref=[3e6, 0]),
     r"stable \(every pole, eigenvalue of A - BK, .* blowup=1e8"),
    (lambda: simulate_feedback([[0, 1], [0, 0]], [0, 1], [[-1, 3]], [1, 0],
                               np.linspace(0, 50, 51)),
     r"The system is unstable: A - BK has a pole with real part >= 0 \(0\.3028\)\. If a state "
     r"this large is expected .* blowup=1e8\.$"),
    (lambda: simulate_lti([[0, 1], [0, 0]], [0, 1], [0, 0], np.linspace(0, 5000, 51), u=1.0,
                          blowup=3e5),
     r"unstable: A has poles with real part >= 0 \(0, 0\)\. .* blowup=3e7\.$"),
    (lambda: simulate_feedback([[0, 1], [-3, -2]], [0, 1], [[3, 3]], [0, 0],
                               np.linspace(0, 5, 51), x_ref=lambda tt: [3e6, 0]),
     r"stable \(every pole, eigenvalue of A - BK, .* blowup=1e8"),         # solver path
    (lambda: simulate_feedback([[0, 1], [0, 1]], [0, 1], [[3, 3]], [0, 0],
                               np.linspace(0, 5, 51), x_ref=[4e6, 0], limit=1e7),
     r"The loop is probably unstable: with the actuator limit, .* Check the eigenvalues of A "
     r"and of A - BK, or raise the limit\. .* blowup=1e8\.$"),
    (lambda: simulate_nonlinear(lambda tt, x: x**2, [1.0], np.linspace(0, 2, 21)),
     r"probably unstable, or f\(t, x\) grows faster than the state .* blowup=1e8\.$"),
    (lambda: simulate_lti([[-1, 1e8], [0, -1]], [[0], [1]], [0, 1], np.linspace(0, 5, 51)),
     r"stable .* or a large transient on its way to the steady state"),    # no input at all
    (lambda: simulate_lti([[1.0]], [[1.0]], [1.0], np.linspace(0, 800, 801), blowup=1e307),
     r"A has a pole with real part >= 0 \(1\)\.$"),     # no larger blowup to suggest
], ids=["stable plant, large input", "stable loop, large set point", "unstable loop",
        "double integrator", "stable loop, callable reference", "saturated loop", "nonlinear",
        "stable, a large transient", "blowup near the largest float"])
def test_a_run_stopped_at_blowup_says_whether_the_system_is_unstable(run, verdict):
    # a stable system with a steady state beyond blowup was told "probably unstable", with no
    # word of blowup (an audit's finding)
    res = run()
    assert res.diverged and "The state exceeded" in res.message
    assert re.search(verdict, res.message), res.message


@pytest.mark.parametrize("run", [
    lambda: simulate_feedback([[0, 1], [-3, -2]], [0, 1], [-150, -150], [1, 0],
                              np.linspace(0, 20, 21), method="BDF", blowup=1e308),
    lambda: simulate_nonlinear(lambda t, x: 200.0 * x, [1.0], np.linspace(0, 20, 5),
                               method="Radau", blowup=1e308),
], ids=["BDF loop", "Radau"])
def test_an_implicit_solver_on_an_overflowing_state_stops_the_run(run):
    # with a blowup near the largest float the state overflows inside a step, and scipy's
    # linear algebra raised its own "array must not contain infs or NaNs"
    res = run()
    assert res.diverged and np.all(np.isfinite(res.x))
    assert re.search(r"^The (BDF|Radau) solver failed near t = [\d.]+ s \(scipy: array must "
                     r"not contain infs or NaNs\); \d+ of \d+ samples returned", res.message)


@pytest.mark.parametrize("method", ["Radau", "BDF", "LSODA"])
def test_a_stiff_run_does_not_advise_the_solver_it_used(monkeypatch, method):
    # a run that runs out of time (max_wall_time made tiny) said "try method='Radau'" to a
    # Radau run; it names another solver, or looser tolerances
    monkeypatch.setattr("ctrlnb.simulate.MAX_WALL_TIME", 1e-9)
    K = [[2e6 - 3, 3e3 - 2]]                                     # poles -1e3, -2e3
    res = simulate_feedback([[0, 1], [-3, -2]], [0, 1], K, [0, 0], np.linspace(0, 0.1, 11),
                            x_ref=lambda tt: [1.0, 0.0], method=method)
    assert res.diverged and "longer than max_wall_time" in res.message
    assert "try method='" in res.message and f"method='{method}'" not in res.message
    assert "looser rtol and atol" in res.message


def test_an_rtol_below_the_solvers_resolution_is_raised_with_a_warning():
    # scipy raised it itself, with a UserWarning that points inside scipy
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = simulate_nonlinear(lambda t, x: -x, [1.0], T21, rtol=1e-15)
    assert [str(w.message) for w in caught] == [
        "rtol = 1e-15 is smaller than the solvers can use (about 2.2e-14, 100 times the "
        "rounding of a float); using rtol = 2.2e-14."]
    assert caught[0].filename == __file__
    np.testing.assert_allclose(res.x[:, 0], np.exp(-T21), rtol=1e-9)
    # the exact path runs no solver: nothing to warn about
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate_feedback([[0, 1], [-3, -2]], [0, 1], [[3, 3]], [1, 0], T21, rtol=1e-16)


def test_f_overflowing_on_an_enormous_state_blames_the_state_not_a_division():
    # BDF with blowup 1e308 on x' = 50 x: f's 50 x overflows at x ~ 4e306; the old advice was to
    # look for a division by zero
    res = simulate_nonlinear(lambda t, x: 50.0 * x, [1.0], np.linspace(0, 20, 5), method="BDF",
                             blowup=1e308)
    assert res.diverged and "returned NaN or infinite values" in res.message
    assert "The state itself is enormous there" in res.message
    assert "division by zero" not in res.message
