"""ctrlnb.antiwindup: the saturated integrator loop, windup, and the two anti-windup fixes."""

import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb import simulate_feedback
from ctrlnb.antiwindup import METHODS, antiwindup_dynamics, response_metrics, simulate_antiwindup
from ctrlnb.errors import ControlInputError
from ctrlnb.examples import smd_with_integrator

A, B = smd_with_integrator()
K = np.array([[24.0, 23.0, 7.0]])
E = np.array([[-1.0], [0.0], [0.0]])
T = np.linspace(0, 15, 151)


def run(x_des, method, limit=10.0, t=T, **kw):
    return simulate_antiwindup(A, B, K, np.zeros(3), t, limit=limit, x_ref=[0, x_des, 0],
                               disturbance=x_des, E=E, method=method, **kw)


def test_none_matches_simulate_feedback_with_limit():
    ours = run(2.0, "none")
    ref = simulate_feedback(A, B, K, np.zeros(3), T, x_ref=[0, 2, 0], disturbance=2.0, E=E,
                            limit=10)
    assert np.allclose(ours.x, ref.x, atol=1e-6)
    assert np.allclose(ours.u_cmd, ref.u_cmd, atol=1e-5) and np.allclose(ours.u, ref.u, atol=1e-5)


def test_every_method_is_the_linear_loop_when_never_saturated():
    lin = simulate_feedback(A, B, K, np.zeros(3), T, x_ref=[0, 2, 0], disturbance=2.0, E=E)
    for m in METHODS:
        assert np.allclose(run(2.0, m, limit=100.0).x, lin.x, atol=1e-6)


def test_windup_rate_for_an_unreachable_set_point():
    # x_des = 4 needs u = 12 > 10: x1 -> 10/3, e_I' = 10/3 - 4, u_cmd' = 24 * (4 - 10/3) = 16
    res = run(4.0, "none")
    late = res.t >= 10
    assert np.polyfit(res.t[late], res.x[late, 0], 1)[0] == pytest.approx(-2 / 3, abs=1e-4)
    assert np.polyfit(res.t[late], res.u_cmd[late, 0], 1)[0] == pytest.approx(16.0, abs=1e-3)
    assert np.all(np.abs(res.u) <= 10 + 1e-12)
    assert res.x[-1, 1] == pytest.approx(10 / 3, abs=1e-4)


@pytest.mark.parametrize("method", ["conditional", "back-calculation"])
def test_anti_windup_keeps_the_integrator_bounded(method):
    res = run(4.0, method)
    late = res.t >= 10
    assert abs(np.polyfit(res.t[late], res.x[late, 0], 1)[0]) < 1e-3     # no ramp
    assert res.x[-1, 1] == pytest.approx(10 / 3, abs=1e-3)
    assert res.u_cmd[-1, 0] < 30


def test_anti_windup_reduces_overshoot_and_settles_faster():
    m = {meth: response_metrics(T, run(2.0, meth).x[:, 1], 2.0) for meth in METHODS}
    assert m["none"].overshoot > 30
    assert m["conditional"].overshoot < 5 and m["back-calculation"].overshoot < 2
    assert m["conditional"].settling_time < m["none"].settling_time
    assert m["back-calculation"].settling_time < m["none"].settling_time
    for meth in METHODS:
        assert abs(m[meth].final_error) < 1e-4


def test_conditional_freezes_only_when_pushing_further():
    f, command = antiwindup_dynamics(A, B, K, limit=10, x_ref=[0, 4, 0], disturbance=4.0, E=E,
                                     method="conditional")
    z = np.zeros(3)                                     # u = 92, e_I' = -4 would push u up
    assert command(0.0, z)[0] == pytest.approx(92.0) and f(0.0, z)[0] == 0.0
    z = np.array([0.0, 5.0, 0.0])                       # u = -23 < -10, e_I' = +1 pushes down
    assert f(0.0, z)[0] == 0.0
    z = np.array([-2.0, 4.5, 0.0])                      # u = 36.5 > 10, but e_I' = +0.5 pulls
    assert command(0.0, z)[0] == pytest.approx(36.5)    # u back toward the limit: integrate
    assert f(0.0, z)[0] == pytest.approx(0.5)
    z = np.array([0.0, 4.2, 0.0])                       # |u| = 4.6 < 10: integrate normally
    assert f(0.0, z)[0] == pytest.approx(0.2)


def test_back_calculation_relaxes_the_command():
    f, command = antiwindup_dynamics(A, B, K, limit=10, x_ref=[0, 4, 0], disturbance=4.0, E=E,
                                     method="back-calculation", k_aw=2.0)
    z = np.zeros(3)
    u = command(0.0, z)[0]
    # e_I' = (x1 - 4) + (k_aw / k_1)(u - 10), so d(u)/dt from e_I is -24 e_I'
    assert f(0.0, z)[0] == pytest.approx(-4.0 + 2.0 / 24.0 * (u - 10.0))


@settings(max_examples=15, deadline=None, derandomize=True)
@given(limit=st.floats(4.0, 30.0), x_des=st.floats(0.5, 3.0))
def test_applied_input_respects_the_limit(limit, x_des):
    for m in METHODS:
        res = run(x_des, m, limit=limit, t=np.linspace(0, 6, 61), rtol=1e-6, atol=1e-8)
        assert not res.diverged
        assert np.all(np.abs(res.u) <= limit + 1e-12)
        assert np.allclose(res.u, np.clip(res.u_cmd, -limit, limit))


def test_callable_reference_and_disturbance():
    t = np.linspace(0, 20, 201)
    step = lambda tt: 4.0 if tt < 10 else 2.0  # noqa: E731
    res = {m: simulate_antiwindup(A, B, K, np.zeros(3), t, limit=10,
                                  x_ref=lambda tt: [0, step(tt), 0], disturbance=step, E=E,
                                  method=m) for m in METHODS}
    after = t >= 10
    settle = {m: response_metrics(t[after], r.x[after, 1], 2.0).settling_time
              for m, r in res.items()}
    assert settle["conditional"] < settle["none"] - 3
    assert settle["back-calculation"] < settle["none"] - 3


def test_response_metrics_by_hand():
    t = np.arange(6.0)
    m = response_metrics(t, [0.0, 1.5, 1.2, 1.01, 1.0, 1.0], 1.0)
    assert m.overshoot == pytest.approx(50.0) and m.peak == 1.5 and m.settling_time == 3.0
    neg = response_metrics(t, [0.0, -1.5, -1.0, -1.0, -1.0, -1.0], -1.0)
    assert neg.overshoot == pytest.approx(50.0) and neg.settling_time == 2.0
    assert math.isnan(response_metrics(t, np.zeros(6), 1.0).settling_time)
    with pytest.raises(ControlInputError, match="non-zero"):
        response_metrics(t, np.zeros(6), 0.0)


def test_input_errors():
    with pytest.raises(ControlInputError, match="method"):
        run(2.0, "clamp")
    with pytest.raises(ControlInputError, match="integrators"):
        simulate_antiwindup(A, B, K, np.zeros(3), T, limit=10, integrators=[5])
    with pytest.raises(ControlInputError, match="must not be driven"):
        simulate_antiwindup(A, B, K, np.zeros(3), T, limit=10, integrators=[2])
    with pytest.raises(ControlInputError, match="limit"):
        run(2.0, "none", limit=-1.0)


def test_reference_and_disturbance_errors_say_what_to_give():
    def sim(**kw):
        return simulate_antiwindup(A, B, K, np.zeros(3), T, limit=10, **kw)

    # a scalar x_ref was spread over every state here, but means [x, 0, ...] in
    # simulate_feedback: it is refused with the notes' form instead
    with pytest.raises(ControlInputError, match=r"x_ref must list all 3 states.*\[0, 4, 0\]"):
        sim(x_ref=4.0)
    with pytest.raises(ControlInputError, match=r"x_ref must have 3 entries \(one per state\)"):
        sim(x_ref=[4.0, 0.0])
    with pytest.raises(ControlInputError, match=r"one per column of E"):
        sim(x_ref=[0, 4, 0], disturbance=[1.0, 2.0], E=E)
    with pytest.raises(ControlInputError, match=r"disturbance\(t\) returned None \(no numbers"):
        sim(x_ref=[0, 4, 0], disturbance=lambda t: None, E=E)
    with pytest.raises(ControlInputError, match=r"x_ref\(t\) returned NaN"):
        sim(x_ref=lambda t: [0.0, np.nan, 0.0])
    # one number stands for every channel of a disturbance
    spread = sim(x_ref=[0, 4, 0], disturbance=4.0, E=np.hstack([E, 0 * E]))
    np.testing.assert_allclose(spread.x, sim(x_ref=[0, 4, 0], disturbance=4.0, E=E).x)


def test_integrators_must_be_whole_state_indices():
    # 3 = n: one past the last state (guards the upper bound of 0..n-1)
    for bad in (0.9, "0", None, "abc", np.nan, np.inf, {0: 1}, 10 ** 400, True, [0, 0], [],
                [0, -1], (0.5,), 3, [0, 3]):
        with pytest.raises(ControlInputError, match=r"integrators .* state 0: integrators=\(0,\)"):
            simulate_antiwindup(A, B, K, np.zeros(3), T, limit=10, integrators=bad)
    ref = run(2.0, "conditional")
    for good in (0, 0.0, np.array([0]), [np.int64(0)]):
        np.testing.assert_array_equal(run(2.0, "conditional", integrators=good).x, ref.x)


def test_method_must_be_a_name():
    with pytest.raises(ControlInputError, match=r"method must be one of .* got array"):
        run(2.0, np.ones(3))


def test_k_aw_is_derived_only_for_back_calculation():
    # every closed-loop pole at 0: there is no default rate, but only back-calculation needs one
    A0, B0, K0 = [[0, 1], [0, 0]], [0, 1], [[0, 0]]
    t = np.linspace(0, 1, 11)
    for m in ("none", "conditional"):
        assert not simulate_antiwindup(A0, B0, K0, [0, 0], t, limit=1, method=m).diverged
    with pytest.raises(ControlInputError, match=r"k_aw .* is 0 here .* Give it explicitly"):
        simulate_antiwindup(A0, B0, K0, [0, 0], t, limit=1, method="back-calculation")
    assert simulate_antiwindup(A0, B0, K0, [0, 0], t, limit=1, method="back-calculation",
                               k_aw=1.0).t.size == 11


def test_a_scalar_disturbance_enters_through_b_as_in_simulate_feedback():
    # E defaults to B (an input disturbance) here too, not the identity (every state, e_I too)
    t = np.linspace(0, 5, 51)
    ours = simulate_antiwindup(A, B, K, np.zeros(3), t, limit=100, disturbance=1.0)
    ref = simulate_feedback(A, B, K, np.zeros(3), t, disturbance=1.0)
    np.testing.assert_allclose(ours.x, ref.x, atol=1e-6)
    with pytest.raises(ControlInputError, match=r"one per column of E; E defaults to B"):
        simulate_antiwindup(A, B, K, np.zeros(3), t, limit=100, disturbance=[1.0, 0.0, 0.0])


def test_a_callable_signal_is_checked_at_the_runs_first_time():
    # a reference defined only for t >= 1 was called at t = 0, returned NaN and was refused
    A, B, K = [[0, 1, 0], [0, 0, 1], [0, -3, -2]], [[0], [0], [1]], [[24, 23, 7]]
    t = np.linspace(1.0, 6.0, 51)
    res = simulate_antiwindup(A, B, K, [0, 0, 0], t, limit=100,
                              x_ref=lambda tt: [0.0, 4.0, 0.0] if tt >= 1 else [np.nan] * 3)
    assert not res.diverged and res.t[0] == 1.0
    with pytest.raises(ControlInputError, match="at t = 1"):
        simulate_antiwindup(A, B, K, [0, 0, 0], t, limit=100, x_ref=lambda tt: [np.nan] * 3)


def test_a_callable_signal_is_checked_at_every_time_as_simulate_feedback_checks_it():
    # antiwindup takes simulate's checked signal (review): a real 1+0j is 1 at every time, not a
    # TypeError from the second call on; a function that changes shape or returns text later in
    # the run is named with the time; NaN later in the run is refused, not a solver failure
    A, B, K = [[0, 1, 0], [0, 0, 1], [0, -3, -2]], [[0], [0], [1]], [[24, 23, 7]]
    t = np.linspace(0.0, 3.0, 31)
    run = functools.partial(simulate_antiwindup, A, B, K, [0, 0, 0], t, limit=10)
    np.testing.assert_allclose(run(x_ref=lambda tt: [0, 1 + 0j, 0]).x, run(x_ref=[0, 1, 0]).x,
                               atol=1e-9)
    for bad, match in ((lambda tt: [0, 1, 0] if tt < 1 else [0, 1], r"at t = 1\.\d+ it returned "
                        r"shape \(2,\)"),
                       (lambda tt: [0, 1, 0] if tt < 1 else "x", "must be numbers; got 'x'"),
                       (lambda tt: [0, 1, 0] if tt < 1 else [0, np.nan, 0], "NaN or infinite")):
        with pytest.raises(ControlInputError, match=match):
            run(x_ref=bad)
    with pytest.raises(ControlInputError, match="NaN or infinite"):
        run(x_ref=[0, 1, 0], disturbance=lambda tt: 0.0 if tt < 1 else np.inf)


# From a mutation review: each test below fails on a small slip in the code that the tests above
# let through (a boundary, a scale, a sign test)

def test_conditional_integration_fades_over_band_times_limit():
    # "fades out over band * limit past the limit": with limit = 10 and band = 1e-3 a command
    # 0.005 past the limit (half the band of 0.01) halves e_I' = x1 - r = -4 (x1 = 0, r = 4)
    f, command = antiwindup_dynamics(A, B, K, limit=10, x_ref=[0, 4, 0], disturbance=4.0, E=E,
                                     method="conditional")
    z = np.array([(92 - 10.005) / 24, 0, 0])          # u = 24 (0 - z0) + 23 * 4 = 10.005
    assert command(0.0, z)[0] == pytest.approx(10.005)
    assert f(0.0, z)[0] == pytest.approx(-2.0)


def test_a_negative_reference_on_an_integrator_state_is_warned_about():
    # the notes' e_I has the reference 0; -1 is as suspicious as +1 (guards "!= 0", not "> 0")
    with pytest.warns(UserWarning, match=r"x_ref sets state\(s\) \[0\] to \[-1\.0\]"):
        simulate_antiwindup(A, B, K, np.zeros(3), T, limit=10, x_ref=[-1, 4, 0],
                            method="conditional")


def test_an_integrator_state_feeding_only_some_states_is_warned_about():
    # in the chain e_I' = x1, x1' = x2, x2' = -2 x2 + u, x1 drives e_I (A[0, 1] = 1) but not
    # x2 (A[2, 1] = 0): one nonzero entry of its column outside the integrators' rows is
    # enough (guards np.any, not np.all)
    chain = [[0.0, 1, 0], [0, 0, 1], [0, 0, -2]]
    with pytest.warns(UserWarning, match=r"state\(s\) \[1\] drive the other states"):
        simulate_antiwindup(chain, B, K, np.zeros(3), T, limit=10, integrators=1,
                            method="conditional")


def test_response_metrics_edge_cases():
    # no overshoot is 0, never negative; a sample on the band's edge is inside it; a response
    # inside the band from the first sample settles at t[0], not at 0
    assert response_metrics([0.0, 1, 2], [0.0, 0.5, 0.9], 1.0).overshoot == 0.0
    assert response_metrics([0.0, 1, 2, 3], [0.0, 1.5, 1.25, 1.0], 1.0,
                            tol=0.5).settling_time == 1.0
    assert response_metrics([5.0, 6, 7], [1.0, 1.0, 1.0], 1.0).settling_time == 5.0
    # "t must be strictly increasing"; tol is "in (0, 1)"
    with pytest.raises(ControlInputError, match="strictly increasing"):
        response_metrics([0.0, 1, 1, 2], [0.0, 1, 1, 1], 1.0)
    with pytest.raises(ControlInputError, match="below 1"):
        response_metrics([0.0, 1], [0.0, 1], 1.0, tol=1)


def test_back_calculation_by_default_settles_the_command_at_the_documented_excess():
    # module docstring: k_aw defaults to the fastest closed-loop pole's |eigenvalue| (4 for
    # poles -2, -3, -4), and at the infeasible x_des = 4 the command settles at
    # u_max + (k_I / k_aw) (x_des - x1) = 10 + (24 / 4) (4 - 10/3) = 14, not ramping
    default = run(4.0, "back-calculation")
    assert default.u_cmd[-1, 0] == pytest.approx(14.0, abs=1e-4)
    assert default.x[-1, 1] == pytest.approx(10 / 3, abs=1e-4)
    np.testing.assert_allclose(default.x, run(4.0, "back-calculation", k_aw=4.0).x, atol=1e-6)
    # a slower rate leaves a larger excess: 10 + (24 / 2) (2/3) = 18
    assert run(4.0, "back-calculation", k_aw=2.0).u_cmd[-1, 0] == pytest.approx(18.0, abs=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_a_negative_set_point_saturates_at_minus_the_limit(method):
    # |u| <= limit both ways: x_des = -4 needs u = -12 < -10; the applied input is the command
    # clipped to [-10, 10] and sits at -10
    res = run(-4.0, method)
    assert res.u.min() == -10.0 and np.all(res.u <= 10.0)
    np.testing.assert_array_equal(res.u, np.clip(res.u_cmd, -10.0, 10.0))
    assert res.x[-1, 1] == pytest.approx(-10 / 3, abs=1e-3)


@pytest.mark.parametrize("method, advice", [
    ("none", "fast closed-loop pole: move the poles of A - BK closer to 0"),
    ("conditional", "sharp conditional integration: raise band"),
    ("back-calculation", "fast back-calculation: lower k_aw")])
def test_a_stiff_run_advises_what_the_method_can_change_not_a_solver(monkeypatch, method,
                                                                      advice):
    # simulate_antiwindup has no solver option: a run too slow for max_wall_time (made tiny
    # here) said "try method='Radau'", which its method= (the anti-windup's) refuses
    from ctrlnb import antiwindup, simulate
    monkeypatch.setattr(antiwindup, "_simulate_nonlinear",
                        functools.partial(simulate._simulate_nonlinear, max_wall_time=1e-9))
    res = run(4.0, method)
    assert res.diverged and "longer than max_wall_time" in res.message
    assert advice in res.message and "loosen rtol and atol" in res.message
    assert "method=" not in res.message
