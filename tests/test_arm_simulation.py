"""ctrlnb.arm.simulate against closed forms, an independent integration, and Lyapunov's V."""

import re
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ctrlnb.arm import (
    Hold,
    JointSinusoid,
    Quintic,
    TwoLinkArm,
    compare_under_payload,
    computed_torque,
    passivity_based,
    simulate,
    slotine_li,
    table_markdown,
)
from ctrlnb.arm.plotting import animate, draw_arm, plot_lyapunov, plot_tracking
from ctrlnb.arm.simulation import _closed_loop, _divergence_message, _inline_form
from ctrlnb.errors import ControlInputError

ARM = TwoLinkArm()
T = np.linspace(0.0, 3.0, 301)
REF = JointSinusoid(amplitude=[0.6, 0.4], omega=[1.0, 2.0], offset=[0.2, -0.3])


def test_computed_torque_pd_error_is_the_closed_form():
    # exact model: e'' + Kd e' + Kp e = 0 per joint; Kp = 100, Kd = 20 is critically damped
    qd0, dqd0, _ = REF(0.0)
    q0, dq0 = qd0 + [0.1, -0.2], dqd0 + [0.3, 0.0]
    res = simulate(ARM, computed_torque(ARM, Kp=100, Kd=20), REF, T, q0, dq0)
    e0, de0 = q0 - qd0, dq0 - dqd0
    closed = (e0 + (de0 + 10 * e0) * T[:, None]) * np.exp(-10 * T[:, None])
    np.testing.assert_allclose(res.e, closed, atol=1e-7)
    assert not res.diverged and res.message.startswith("simulated")


def test_computed_torque_pid_error_is_the_linear_third_order_system():
    Kp, Kd, Ki = 40.0, 12.0, 30.0
    qd0, dqd0, _ = REF(0.0)
    q0, dq0 = qd0 + [0.2, 0.1], dqd0
    res = simulate(ARM, computed_torque(ARM, Kp=Kp, Kd=Kd, Ki=Ki), REF, T, q0, dq0)
    # state (z, e, e') with e = q_d - q, z' = e:  e'' = -Kd e' - Kp e - Ki z
    A = np.array([[0, 1, 0], [0, 0, 1], [-Ki, -Kp, -Kd]])
    for j in range(2):
        x0 = np.array([0.0, -(q0 - qd0)[j], 0.0])
        closed = np.array([expm(A * t) @ x0 for t in T])
        np.testing.assert_allclose(-res.e[:, j], closed[:, 1], atol=1e-7)
        np.testing.assert_allclose(res.z[:, j], closed[:, 0], atol=1e-7)
        # the grid torques include K_I z: they give q'' = q_d'' - e~'' of the closed form
        ddq = ARM.forward_dynamics(res.q, res.dq, res.tau)[:, j]
        np.testing.assert_allclose(ddq, res.ddqd[:, j] - (closed @ A.T)[:, 2], atol=1e-5)


def independent_rhs(arm, model, Kp, Kd, ref):
    """The computed-torque closed loop written with NumPy matrices and np.linalg.solve."""
    def f(t, x):
        q, dq = x[:2], x[2:]
        qd, dqd, ddqd = ref(t)
        tau = model.M(q) @ (ddqd + Kd * (dqd - dq) + Kp * (qd - q)) + model.C(q, dq) @ dq \
            + model.N(q)
        return np.concatenate([dq, np.linalg.solve(arm.M(q), tau - arm.C(q, dq) @ dq - arm.N(q))])
    return f


def test_matches_a_tight_independent_integration_under_mismatch():
    heavy = ARM.with_payload(0.4)
    res = simulate(heavy, computed_torque(ARM, Kp=100, Kd=20), REF, T, [0.0, 0.0], [0.0, 0.0])
    sol = solve_ivp(independent_rhs(heavy, ARM, 100, 20, REF), (0, 3), [0, 0, 0, 0],
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=T)
    np.testing.assert_allclose(res.q, sol.y[:2].T, atol=1e-6)
    np.testing.assert_allclose(res.dq, sol.y[2:].T, atol=1e-6)
    assert res.peak_error() > 1e-3                 # the mismatch is visible


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_the_simulated_arm_conserves_energy_without_torque_and_balances_power_with_it(g):
    # the simulator's own generated dynamics (not forward_dynamics): with the torque clipped to
    # +-1e-300 N m no work is done and E = T + P stays constant; with the torque clipped to
    # [3, 1] N m (saturating at times), E(t) - E(0) is the work int q'^T tau dt
    arm = TwoLinkArm(m1=1.3, m2=0.8, l1=1.1, l2=0.7, lc1=0.4, lc2=0.35, I1=0.1, I2=0.05, g=g)
    t = np.linspace(0.0, 5.0, 5001)
    free = simulate(arm, computed_torque(arm, 100, 20, limit=1e-300), REF, t, [0.4, -0.8],
                    [1.5, -2.0], rtol=1e-11, atol=1e-12)
    E = np.sum(arm.energy(free.q, free.dq), axis=0)
    assert np.ptp(free.dq[:, 1]) > 0.5 and np.max(np.abs(free.tau)) <= 1e-300
    assert np.max(np.abs(E - E[0])) < 1e-8 * max(1.0, abs(E[0]))
    ctl = computed_torque(arm, 400, 40, limit=[3.0, 1.0])
    res = simulate(arm, ctl, REF, t, [0.4, -0.8], [1.5, -2.0], rtol=1e-11, atol=1e-12)
    E = np.sum(arm.energy(res.q, res.dq), axis=0)
    power = np.einsum("ki,ki->k", res.dq, res.tau)
    work = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(t))])
    assert np.mean(np.abs(res.tau_command) > [3.0, 1.0]) > 0.05        # it saturates
    assert np.max(np.abs(work)) > 1.0
    np.testing.assert_allclose(E - E[0], work, atol=5e-3)    # trapezoid rule on 1 ms steps


@pytest.mark.parametrize("make", [
    lambda m: slotine_li(m, Lambda=[5.0, 3.0], Kd=[20.0, 15.0]),
    lambda m: passivity_based(m, Lambda=[5.0, 3.0], Kv=[20.0, 15.0]),
])
def test_lyapunov_function_non_increasing_for_exact_model(make):
    ctl = make(ARM)
    res = simulate(ARM, ctl, REF, T, [0.5, -0.5], [1.0, 0.0])
    assert res.V[0] > 1.0
    assert np.max(np.diff(res.V)) <= 1e-9
    assert np.max(res.Vdot) <= 1e-9
    # V' is the derivative of V: compare with finite differences of V on the grid
    np.testing.assert_allclose(np.gradient(res.V, T)[5:-5], res.Vdot[5:-5],
                               atol=2e-3 * np.max(np.abs(res.Vdot)))


def test_slotine_li_vdot_is_the_textbook_negative_definite_form():
    Lam, Kd = np.diag([5.0, 3.0]), np.diag([20.0, 15.0])
    res = simulate(ARM, slotine_li(ARM, Lambda=Lam, Kd=Kd), REF, T, [0.5, -0.5], [1.0, 0.0])
    e, de = res.e, res.de
    expected = -np.einsum("ki,ij,kj->k", de, Kd, de) \
        - np.einsum("ki,ij,kj->k", e, Lam.T @ Kd @ Lam, e)
    np.testing.assert_allclose(res.Vdot, expected, atol=1e-6)


def test_passivity_vdot_is_minus_r_kv_r():
    Lam, Kv = np.diag([5.0, 3.0]), np.diag([20.0, 15.0])
    res = simulate(ARM, passivity_based(ARM, Lambda=Lam, Kv=Kv), REF, T, [0.5, -0.5], [1., 0.])
    r = res.de + res.e @ Lam.T
    np.testing.assert_allclose(res.Vdot, -np.einsum("ki,ij,kj->k", r, Kv, r), atol=1e-6)


def test_storage_function_under_mismatch_uses_the_simulated_arms_inertia():
    # guards Controller.lyapunov: V = 1/2 r^T M(q) r with the simulated (true) arm's M, not the
    # controller's model's (whose V' would be consistent with its own V, so only V shows it)
    heavy, Lam = ARM.with_payload(1.0), np.diag([5.0, 3.0])
    res = simulate(heavy, passivity_based(ARM, Lambda=Lam, Kv=[20.0, 15.0]), REF, T,
                   [0.5, -0.5], [1.0, 0.0])
    r = res.de + res.e @ Lam.T
    np.testing.assert_allclose(res.V, 0.5 * np.einsum("ki,kij,kj->k", r, heavy.M(res.q), r),
                               rtol=1e-12, atol=1e-14)


def test_vdot_under_saturation_is_the_derivative_of_v():
    # guards simulate: V' uses the acceleration of the applied (saturated) torque, not of the
    # commanded one
    ctl = slotine_li(ARM, Lambda=[5.0, 3.0], Kd=[20.0, 15.0], limit=[8.0, 3.0])
    t = np.linspace(0.0, 3.0, 3001)
    res = simulate(ARM, ctl, REF, t, [0.5, -0.5], [1.0, 0.0], rtol=1e-10, atol=1e-12)
    assert np.mean(np.abs(res.tau_command) > [8.0, 3.0]) > 0.05        # it saturates
    np.testing.assert_allclose(np.gradient(res.V, t)[5:-5], res.Vdot[5:-5],
                               atol=1e-3 * np.max(np.abs(res.Vdot)))


def test_the_right_hand_side_is_frozen_from_the_bound_on():
    # guards the generated code: x' = 0 once |(q, q')| reaches blowup (10 here), not before
    rhs = _closed_loop(ARM, computed_torque(ARM, 100, 20, Ki=5), REF, 10.0)
    assert list(rhs(np.array([6.0, 0.0, 8.0, 0.0, 1.0, 1.0]), 0.5)) == [0.0] * 6
    assert np.all(np.asarray(rhs(np.array([6.0, 0.0, 7.9, 0.0, 1.0, 1.0]), 0.5))[[0, 2, 4, 5]])
    assert list(rhs(np.array([0.0, 0.0, 0.0, 10.0, 1.0, 1.0]), 0.5)) == [0.0] * 6   # q2' counts


def test_lyapunov_can_increase_under_mismatch():
    res = simulate(ARM.with_payload(1.0), slotine_li(ARM, Lambda=5, Kd=20), REF,
                   np.linspace(0, 6, 601), [0.2, -0.3], [0.6, 0.8])
    assert np.max(np.diff(res.V)) > 1e-6
    assert computed_torque(ARM, 1, 1).has_lyapunov is False
    res_ct = simulate(ARM, computed_torque(ARM, 100, 20), REF, T, [0, 0], [0, 0])
    assert res_ct.V is None and res_ct.Vdot is None and res_ct.z is None


def test_unstable_pid_diverges_and_says_so():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ctl = computed_torque(ARM, Kp=1.0, Kd=1.0, Ki=5.0)
    t = np.linspace(0, 40, 801)
    res = simulate(ARM, ctl, REF, t, [0.2, 0.0], [0.0, 0.0])
    assert res.diverged and "diverged" in res.message
    n = len(res.t)
    assert 10 < n < len(t)
    assert res.q.shape == res.tau.shape == res.e.shape == (n, 2)
    assert np.all(np.hypot(np.linalg.norm(res.q, axis=1), np.linalg.norm(res.dq, axis=1)) < 1e4)
    # the message names the last time kept (res.t[-1]) and the first one beyond the bound
    assert f"results stop at t = {res.t[-1]:g} s." in res.message
    assert f"near t = {t[n]:g} s" in res.message


def test_torque_limit_is_respected():
    ctl = computed_torque(ARM, Kp=400, Kd=40, limit=[25.0, 8.0])
    res = simulate(ARM, ctl, REF, T, [1.0, -1.0], [0.0, 0.0])
    assert np.all(np.abs(res.tau) <= np.array([25.0, 8.0]) + 1e-12)
    assert np.max(np.abs(res.tau_command[:, 0])) > 25.0
    free = simulate(ARM, computed_torque(ARM, Kp=400, Kd=40), REF, T, [1.0, -1.0], [0.0, 0.0])
    assert res.rms_error() > free.rms_error()


def test_plain_callable_reference_gives_the_same_result():
    def ref(t):
        return REF(t)

    a = simulate(ARM, slotine_li(ARM, 5, 20), REF, T, [0.1, 0.1], [0.0, 0.0])
    b = simulate(ARM, slotine_li(ARM, 5, 20), ref, T, [0.1, 0.1], [0.0, 0.0])
    np.testing.assert_allclose(a.q, b.q, atol=1e-7)       # integrator-level differences only
    np.testing.assert_allclose(a.V, b.V, atol=1e-7)


@pytest.mark.parametrize("reference", [REF, Quintic([0.1, -0.2], [1.0, 0.5], 2.0, t_start=0.3)])
@pytest.mark.parametrize("make", [
    lambda: computed_torque(ARM, Kp=[90, 60], Kd=[18, 14], Ki=[30, 20], limit=[30, 10]),
    lambda: slotine_li(ARM, Lambda=[4, 6], Kd=[20, 10]),
])
def test_inlined_reference_code_equals_the_callable_path(reference, make):
    # the generated right-hand side with the reference's expressions inlined, against the
    # same code calling reference(t), at random states and times (model != arm)
    ctl, heavy = make(), ARM.with_payload(0.3)
    inlined = _closed_loop(heavy, ctl, reference, 1e4)
    called = _closed_loop(heavy, ctl, lambda t: reference(t), 1e4)
    rng = np.random.default_rng(3)
    for x, tk in zip(rng.normal(size=(20, 4 + ctl.n_states)), rng.uniform(0, 3, 20),
                     strict=True):
        np.testing.assert_allclose(inlined(x, tk), called(x, tk), rtol=1e-12, atol=1e-12)


class Shifted(JointSinusoid):
    """Overrides __call__ but inherits JointSinusoid's _symbolic_form."""

    def __call__(self, t):
        qd, dqd, ddqd = super().__call__(t)
        return qd + 1.0, dqd, ddqd


class SlowQuintic(Quintic):
    """Overrides the helper Quintic.__call__ uses."""

    def _profile(self, t):
        return tuple(0.5 * v for v in super()._profile(t))


def test_a_subclass_that_overrides_call_is_tracked_as_it_says():
    # the simulator used to inline the parent's formula: the arm followed JointSinusoid while
    # res.qd came from Shifted.__call__, so e was -1 throughout
    res = simulate(ARM, computed_torque(ARM, 100, 20), Shifted(), T, [1.0, 1.0], [0.5, 0.5])
    assert np.max(np.abs(res.e)) < 1e-6
    assert _inline_form(Shifted()) is None and _inline_form(SlowQuintic([0, 0], [1, 1])) is None
    assert _inline_form(Hold([0.1, 0.2])) is JointSinusoid       # Hold keeps the fast path
    assert _inline_form(REF) is JointSinusoid and _inline_form(lambda t: REF(t)) is None


def test_a_callable_reference_on_two_output_times_is_not_read_transposed():
    # a plain callable that, given an array of times, returns one row per joint (shape (2, k)):
    # for k = 2 that is (2, 2) like one row per time, and res.qd (so e and tau) came out
    # transposed, qd = [[0, 0.42], [0.2, 0.2]] instead of [[0, 0.2], [0.42, 0.2]]
    def ref(t):
        t = np.asarray(t, dtype=float)
        return (np.array([0.5 * np.sin(t), 0.2 + 0 * t]), np.array([0.5 * np.cos(t), 0 * t]),
                np.array([-0.5 * np.sin(t), 0 * t]))

    for t in (np.array([0.0, 1.0]), np.array([0.0, 0.5, 1.0])):
        with warnings.catch_warnings():          # (two output times are warned about)
            warnings.filterwarnings("ignore", "simulate: t has only 2 times")
            res = simulate(ARM, computed_torque(ARM, 100, 20), ref, t, [0.0, 0.2], [0.5, 0.0])
        for k, tk in enumerate(t):
            for got, want in zip((res.qd, res.dqd, res.ddqd), ref(tk), strict=True):
                np.testing.assert_allclose(got[k], want, rtol=1e-15)
        assert np.max(np.abs(res.e)) < 1e-7          # it starts on the reference and stays


def test_a_reference_that_becomes_nan_is_blamed_not_the_gains():
    def ref(t):
        v = np.nan if t > 2.0 else np.sin(t)
        return np.array([v, 0.0]), np.array([np.cos(t), 0.0]), np.array([-np.sin(t), 0.0])

    res = simulate(ARM, computed_torque(ARM, 100, 20), ref, np.linspace(0, 4, 401), [0, 0],
                   [1, 0])
    assert res.diverged and res.t[-1] <= 2.0
    assert re.search(r"reference returned NaN or infinite values at t = 2\.\d+ s", res.message)
    assert "exceeded" not in res.message and "gains" not in res.message
    # a state that becomes NaN by itself is not said to have exceeded the bound either
    text = _divergence_message(T, 5, np.nan, 1e4, None, [])
    assert "state became NaN" in text and "without |(q, q')| exceeding" in text
    assert "exceeded" not in text


def test_tolerances_too_small_advise_larger_tolerances():
    res = simulate(ARM, computed_torque(ARM, 100, 20), REF, T, [0, 0], [0, 0], rtol=1e-20,
                   atol=1e-20)
    assert res.diverged and "tolerances too small" in res.message
    assert "Try larger tolerances" in res.message and "gains" not in res.message


def test_compare_under_payload_rows():
    ctls = {"CT": computed_torque(ARM, 100, 20), "SL": slotine_li(ARM, 5, 20)}
    rows = compare_under_payload(ARM, ctls, REF, T, [0.2, -0.3], [0.6, 0.8],
                                 fractions=(0.0, 0.5))
    assert [(r["controller"], r["payload"]) for r in rows] == [
        ("CT", 0.0), ("CT", 0.5), ("SL", 0.0), ("SL", 0.5)]
    assert rows[1]["rms_error"] > rows[0]["rms_error"]
    assert all(r["peak_error"] >= r["rms_error"] and not r["diverged"] for r in rows)
    text = table_markdown(rows)
    assert text.count("\n") == 5 and text.startswith("| controller | payload |")
    with pytest.raises(ControlInputError, match=r"^controllers is empty: give at least one"):
        compare_under_payload(ARM, {}, REF, T, [0, 0], [0, 0])
    with pytest.raises(ControlInputError, match="There is no argument 'foo'.*blowup=10000"):
        compare_under_payload(ARM, ctls, REF, T, [0, 0], [0, 0], foo=1)
    with pytest.raises(ControlInputError, match="no argument 'rtl'; did you mean rtol="):
        compare_under_payload(ARM, ctls, REF, T, [0, 0], [0, 0], rtl=1e-6)
    # a payload at the tip of a link whose centre of mass is at its tip (lc2 = l2)
    tip_heavy = TwoLinkArm(l2=0.9, lc2=0.9, I2=0.0)
    rows = compare_under_payload(tip_heavy, {"CT": computed_torque(tip_heavy, 100, 20)}, REF,
                                 T, [0, 0], [0, 0], fractions=(0.2,))
    assert not rows[0]["diverged"]


def test_compare_under_payload_fractions_are_of_m2():
    # guards compare_under_payload: the payload is fraction * m2 [kg] (m2 = 2 here, not 1)
    arm = TwoLinkArm(m2=2.0)
    ctl = computed_torque(arm, 100, 20)
    (row,) = compare_under_payload(arm, {"CT": ctl}, REF, T, [0.2, -0.3], [0.6, 0.8],
                                   fractions=(0.25,))
    res = simulate(arm.with_payload(0.5), ctl, REF, T, [0.2, -0.3], [0.6, 0.8])
    assert row["rms_error"] == res.rms_error() and row["peak_torque"] == res.peak_torque()


def test_the_code_printer_squares_a_compound_base_in_parentheses():
    # guards _Printer: (x*x) is only for a name; (a + b)**2 must not print as (a + b*a + b)
    from ctrlnb.arm.simulation import _Printer

    a, b = sp.symbols("a b")
    for expr in ((a + b) ** 2, (a * b) ** 2 / (a - b) ** 2, sp.sin(a) ** 2):
        code = _Printer({"fully_qualified_modules": False}).doprint(expr)
        value = eval(code, {"sin": np.sin, "a": 0.3, "b": -1.7})
        assert value == pytest.approx(float(expr.subs({a: 0.3, b: -1.7})), rel=1e-14)


def test_table_markdown_names_the_row_with_other_keys():
    with pytest.raises(ControlInputError,
                       match=r"rows\[1\] lacks \['a'\] and has the extra \['b'\]"):
        table_markdown([{"a": 1}, {"b": 2}])
    with pytest.raises(ControlInputError, match=r"rows\[2\] lacks \['b'\]\. Give every"):
        table_markdown([{"a": 1, "b": 2}, {"b": 3, "a": 4}, {"a": 5}])
    assert table_markdown([{"a": 1, "b": 2}, {"b": 3, "a": 4}]).endswith("| 4 | 3 |")


def test_plotting_helpers_check_their_arguments():
    from matplotlib.figure import Figure

    res = simulate(ARM, slotine_li(ARM, 5, 20), REF, np.linspace(0, 1, 11), [0, 0], [0, 0])
    ax = Figure().add_subplot()
    for frames, match in [(0, "must be at least 1; got 0"), (-5, "must be at least 1"),
                          ("a", "must be a whole number")]:
        with pytest.raises(ControlInputError, match=r"frames \(the number of frames.*" + match):
            animate(ARM, res, frames=frames)
    with pytest.raises(ControlInputError, match=r"one configuration.*shape \(11, 2\).*res\.q\[k\]"):
        draw_arm(ax, ARM, res.q)
    with pytest.raises(ControlInputError, match="result must be an ArmSimResult .* got str"):
        plot_tracking("x")
    with pytest.raises(ControlInputError, match="result must be an ArmSimResult .* got list"):
        plot_lyapunov([1, 2])
    with pytest.raises(ControlInputError, match=r"arm must be a TwoLinkArm \(e\.g\."):
        animate(None, res)
    assert draw_arm(ax, ARM, res.q[-1]).get_xdata().shape == (3,)
    html = animate(ARM, res, frames=3.0, dpi=20, figsize=(1, 1)).to_jshtml()
    assert len(re.findall(r"frames\[\d+\] = ", html)) == 3


@pytest.mark.parametrize("kwargs, match", [
    ({"t": [0.0, 1.0, 0.5]}, "strictly increasing"),
    ({"t": [0.0]}, "at least two"),
    ({"q0": [0.0]}, "q0 must have 2 entries"),
    ({"rtol": 0.0}, "rtol .* must be a finite, positive number"),
    ({"rtol": "a"}, "rtol .* must be a number"),
    ({"atol": None}, "atol .* must be a number"),
    ({"blowup": -1.0}, "blowup must be a finite, positive number"),
    ({"blowup": 1e160}, r"blowup = 1e\+160 is too large: .* try blowup=1e6"),
    ({"reference": 3.0}, "reference must be a callable"),
    ({"reference": lambda t: (0.0, 0.0, 0.0)}, "three joint vectors"),
    ({"reference": lambda t: 3}, r"three joint vectors .* got a int"),
    ({"reference": lambda t: (np.array([np.nan, 0.0]), np.zeros(2), np.zeros(2))},
     "returned NaN or infinite values at t = 0"),
    ({"reference": lambda t: (["0", "1"], [0, 0], [0, 0])},
     r"must return real numbers .* qd must be numbers; got \['0', '1'\]"),
    ({"reference": lambda t: ([0, 0], np.array([1j, 0]), [0, 0])}, "dqd must be real"),
    ({"reference": lambda t: ([0, 0], [0, 0], [True, False])}, "ddqd must be numbers"),
    ({"controller": "pd"}, "controller must come from"),
    ({"q0": [3.0, 4.0], "blowup": 5.0}, r"already at least blowup = 5 in size"),   # |x0| = 5
])
def test_bad_inputs(kwargs, match):
    args = {"arm": ARM, "controller": computed_torque(ARM, 1, 1), "reference": REF, "t": T,
            "q0": [0.0, 0.0], "dq0": [0.0, 0.0]} | kwargs
    with pytest.raises(ControlInputError, match=match):
        simulate(**args)


# -- references -------------------------------------------------------------------------------

def finite_difference_check(ref, t):
    q, dq, ddq = ref(t)
    h = 1e-5
    np.testing.assert_allclose(dq, (ref(t + h)[0] - ref(t - h)[0]) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(ddq, (ref(t + h)[1] - ref(t - h)[1]) / (2 * h), atol=1e-5)
    tsym = sp.Symbol("t")
    exprs, params = type(ref)._symbolic_form(tsym)       # what the simulator inlines
    inlined = sp.lambdify([tsym, *params], exprs, modules="math")(float(t), *ref._values)
    np.testing.assert_allclose(inlined, np.concatenate([q, dq, ddq]), atol=1e-13)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.floats(0.01, 5.0), st.floats(-2, 2), st.floats(0.1, 3.0), st.floats(0, 6))
def test_reference_derivatives(t, amp, omega, phase):
    finite_difference_check(JointSinusoid(amplitude=[amp, 0.3], omega=[omega, 1.0],
                                          phase=[phase, 0.0], offset=0.1), t)
    finite_difference_check(Quintic([amp, 0.0], [0.0, 1.0], duration=omega + 5.0, t_start=0.0), t)


def test_joint_sinusoid_is_offset_plus_amplitude_sin_of_omega_t_plus_phase():
    # guards the phase's sign as documented (the called and the inlined forms agree with each
    # other even when both have it wrong; finite_difference_check compares them)
    a, w, c, p = np.array([0.7, -0.4]), np.array([2.0, 0.5]), np.array([0.1, 0.2]), \
        np.array([0.3, -1.2])
    ref = JointSinusoid(amplitude=a, omega=w, offset=c, phase=p)
    t = 0.9
    expected = (c + a * np.sin(w * t + p), a * w * np.cos(w * t + p), -a * w**2 * np.sin(w * t + p))
    for got, want in zip(ref(t), expected, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-14)
    finite_difference_check(ref, t)


def test_quintic_boundary_conditions_and_vectorisation():
    ref = Quintic([0.5, -0.5], [1.5, 0.5], duration=2.0, t_start=1.0)
    for t, q in [(0.0, [0.5, -0.5]), (1.0, [0.5, -0.5]), (3.0, [1.5, 0.5]), (9.0, [1.5, 0.5])]:
        qd, dqd, ddqd = ref(t)
        np.testing.assert_allclose(qd, q, atol=1e-15)
        np.testing.assert_allclose(dqd, 0.0, atol=1e-15)
        np.testing.assert_allclose(ddqd, 0.0, atol=1e-15)
    np.testing.assert_allclose(ref(2.0)[0], [1.0, 0.0])
    t = np.linspace(0, 4, 9)
    qd, dqd, ddqd = ref(t)
    assert qd.shape == dqd.shape == ddqd.shape == (9, 2)
    np.testing.assert_allclose(qd[4], ref(t[4])[0])
    assert np.all(np.diff(qd[:, 0]) >= 0)          # a monotone move


def test_hold_and_reference_validation():
    qd, dqd, ddqd = Hold([0.3, 0.4])(np.array([0.0, 1.0]))
    np.testing.assert_allclose(qd, [[0.3, 0.4], [0.3, 0.4]])
    assert not dqd.any() and not ddqd.any()
    with pytest.raises(ControlInputError, match="duration must be a finite, positive"):
        Quintic([0, 0], [1, 1], duration=0.0)
    with pytest.raises(ControlInputError, match="amplitude must have 2 entries"):
        JointSinusoid(amplitude=[1.0, 2.0, 3.0])
    with pytest.raises(ControlInputError, match="omega must be a finite"):
        JointSinusoid(omega=-1.0)
    with pytest.raises(ControlInputError, match="t_start must be a finite number"):
        Quintic([0, 0], [1, 1], t_start=np.nan)
    with pytest.raises(ControlInputError, match=r"amplitude must be a number; got the text 'a'"):
        JointSinusoid(amplitude="a")
    with pytest.raises(ControlInputError, match=r"amplitude must be a number or one number per"):
        JointSinusoid(amplitude=None)


def test_table_markdown_rounds_numpy_numbers_as_numbers():
    # np.float32 and np.int64 are not float or int: they were printed as text, unrounded and
    # left-aligned ("| 0.12345679 |" for digits=3)
    text = table_markdown([{"a": np.float32(0.123456789), "b": np.int64(3), "c": np.bool_(True)}],
                          digits=3)
    assert text.splitlines()[1:] == ["| ---: | ---: | :--- |", "| 0.123 | 3 | True |"]


@pytest.mark.parametrize("make", [
    lambda: computed_torque(ARM, Kp=[90, 60], Kd=[18, 14]),
    lambda: computed_torque(ARM, Kp=[90, 60], Kd=[18, 14], Ki=[30, 20], limit=[30, 10]),
    lambda: slotine_li(ARM, Lambda=[4, 6], Kd=[20, 10], limit=[25, 8]),
    lambda: passivity_based(ARM, Lambda=[4, 6], Kv=[20, 10]),
    lambda: computed_torque(ARM, Kp=[[90, 8], [8, 60]], Kd=[[18, -3], [-3, 14]],
                            Ki=[[30, 2], [2, 20]]),
    lambda: slotine_li(ARM, Lambda=[[4, 1], [1, 6]], Kd=[[10, 2], [2, 14]]),
], ids=["CT", "CT PID saturated", "Slotine-Li saturated", "passivity", "CT PID full gains",
        "Slotine-Li full gains"])
@pytest.mark.parametrize("reference", [REF, lambda t: REF(t)], ids=["inlined", "called"])
def test_generated_right_hand_side_equals_the_law_and_the_dynamics(make, reference):
    # the generated, constant-hoisted scalar code against the public numeric path: the
    # controller's torque, its saturation and the arm's forward dynamics (model != arm)
    ctl, heavy = make(), ARM.with_payload(0.3)
    rhs = _closed_loop(heavy, ctl, reference, 1e4)
    rng = np.random.default_rng(11)
    for x, tk in zip(rng.normal(size=(20, 4 + ctl.n_states)), rng.uniform(0, 3, 20),
                     strict=True):
        q, dq = x[:2], x[2:4]
        qd, dqd, ddqd = REF(tk)
        z = x[4:6] if ctl.n_states else None
        tau = ctl.saturate(ctl.torque(q, dq, qd, dqd, ddqd, z))
        expected = np.concatenate([dq, heavy.forward_dynamics(q, dq, tau),
                                   qd - q if ctl.n_states else []])
        np.testing.assert_allclose(rhs(x, tk), expected, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("make, zero", [
    (lambda: computed_torque(ARM, Kp=[90, 60], Kd=[18, 14]),
     {"Kp_12", "Kp_21", "Kd_12", "Kd_21", "Ki_12", "Ki_21"}),
    (lambda: computed_torque(ARM, Kp=[90, 60], Kd=[18, 14], Ki=[0, 20]),
     {"Kp_12", "Kp_21", "Kd_12", "Kd_21", "Ki_12", "Ki_21"}),      # a diagonal 0 is kept
    (lambda: computed_torque(ARM, Kp=[[90, 8], [8, 60]], Kd=[18, 14], Ki=[30, 20]),
     {"Kd_12", "Kd_21", "Ki_12", "Ki_21"}),
    (lambda: slotine_li(ARM, Lambda=[[4, 1], [1, 6]], Kd=[[10, 2], [2, 14]]), set()),
], ids=["diagonal PD", "Ki_11 = 0", "full Kp, diagonal Kd and Ki", "full"])
def test_zero_gain_entries_are_left_out_of_the_code_and_change_no_number(make, zero):
    # the off-diagonal zeros of diagonal gains are generated as 0 (fewer products per call);
    # the code is the general one's at random states, and so are the grid torques
    from ctrlnb.arm.controllers import _compiled
    from ctrlnb.arm.simulation import _closed_loop_code, _scalar_reference

    ctl, heavy = make(), ARM.with_payload(0.3)
    assert ctl._zero_gains == zero
    limited, integral = ctl.limit is not None, ctl.n_states == 2
    consts = ctl._args + heavy.params
    general = _closed_loop_code(ctl.kind, limited, integral)(_scalar_reference(REF), 1e8,
                                                              *consts)
    special = _closed_loop(heavy, ctl, lambda t: REF(t), 1e4)
    rng = np.random.default_rng(5)
    for x, tk in zip(rng.normal(size=(20, 4 + ctl.n_states)), rng.uniform(0, 3, 20),
                     strict=True):
        np.testing.assert_allclose(special(x, tk), general(x, tk), rtol=1e-13, atol=1e-13)
    cols = [rng.normal(size=7) for _ in range(12)]
    np.testing.assert_allclose(_compiled(ctl.kind, "numpy", ctl._zero_gains)(*cols, *ctl._args),
                               _compiled(ctl.kind, "numpy")(*cols, *ctl._args),
                               rtol=1e-13, atol=1e-13)
    if zero:
        fewer = _closed_loop_code(ctl.kind, limited, integral, None, frozenset(zero))
        assert fewer is not _closed_loop_code(ctl.kind, limited, integral)


def test_the_right_hand_side_returns_its_own_array_and_odeint_keeps_every_value():
    # rhs reuses one output array (odeint copies it); two loops do not share it, and the
    # simulation equals one with a right-hand side that returns a fresh list
    from scipy.integrate import odeint

    ctl = computed_torque(ARM, Kp=[90, 60], Kd=[18, 14])
    a, b = _closed_loop(ARM, ctl, REF, 1e4), _closed_loop(ARM, ctl, REF, 1e4)
    x = np.array([0.3, -0.2, 0.1, 0.4])
    assert a(x, 0.1) is not b(x, 0.1)
    t = np.linspace(0, 3, 301)
    x0 = np.array([0.3, 0.0, 0.0, 0.0])
    fresh = odeint(lambda y, tt: list(a(y, tt)), x0, t, rtol=1e-8, atol=1e-10)
    np.testing.assert_array_equal(odeint(b, x0, t, rtol=1e-8, atol=1e-10), fresh)
    res = simulate(ARM, ctl, REF, t, x0[:2], x0[2:])
    np.testing.assert_array_equal(np.hstack([res.q, res.dq]), fresh)


# -- a reference that misbehaves later in the run (second audit) ----------------------------
# checked at t[0] only, it gave a TypeError or an unpacking ValueError from the generated code
# ("expected 6, got 3") or a "must be real number" TypeError; now each call is checked, and
# the error names the time and what came back
_Z = np.zeros(2)


def _none_later(t):
    if t < 1:
        return (_Z, _Z, _Z)


@pytest.mark.parametrize("reference, match", [
    (_none_later, r"reference\(t\) returned None \(no numbers\) at t = 1\.\d*; .* every branch"),
    (lambda t: (_Z, _Z, _Z) if t < 1 else [0] * 6,
     r"got 6 numbers \(\[0, 0, 0, 0, 0, 0\]\) at t = 1\.\d*\. Group the six numbers"),
    (lambda t: (_Z, _Z, _Z) if t < 1 else (0.0, 0.0, 0.0),
     r"got 3 numbers \(\(0\.0, 0\.0, 0\.0\)\) at t = 1\.\d*\. Each of qd, dqd and ddqd"),
    (lambda t: (_Z, _Z, _Z) if t < 1 else (_Z + 1j, _Z, _Z),
     r"must return real numbers \(qd, dqd, ddqd\); at t = 1\.\d*, qd must be real"),
    (lambda t: (_Z, _Z, _Z) if t < 1 else (_Z, ["0", "0"], _Z),
     r"at t = 1\.\d*, dqd must be numbers; got \['0', '0'\]"),
    (lambda t: (_Z, _Z, _Z) if t < 1 else (_Z, _Z, np.zeros((2, 1))),
     r"got 3 item\(s\) of shapes \[\(2,\), \(2,\), \(2, 1\)\] .* at t = 1\.\d*"),
], ids=["None", "six numbers", "three numbers", "complex", "text", "a column"])
def test_a_reference_is_checked_at_every_call(reference, match):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError, match=match):
            simulate(ARM, computed_torque(ARM, 100, 20), reference, np.linspace(0, 2, 101),
                     [0.2, 0], [0, 0])


def test_a_reference_of_lists_and_integers_is_tracked_as_one_of_arrays():
    # the per-call check lets lists and integers through as numbers (the quick path), and the
    # output grid's reference is read the same way
    def arrays(t):
        return (np.array([0.3 * np.sin(t), 0.2]), np.array([0.3 * np.cos(t), 0.0]),
                np.array([-0.3 * np.sin(t), 0.0]))

    def lists(t):
        return [0.3 * np.sin(t), 0.2], [0.3 * np.cos(t), 0], [-0.3 * np.sin(t), 0]

    ctl = computed_torque(ARM, 100, 20)
    a = simulate(ARM, ctl, arrays, T, [0.0, 0.2], [0.3, 0.0])
    b = simulate(ARM, ctl, lists, T, [0.0, 0.2], [0.3, 0.0])
    assert not b.diverged
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.qd, b.qd)
    np.testing.assert_array_equal(a.tau, b.tau)


def test_a_reference_that_misbehaves_only_on_the_output_grid_is_named():
    # the integrator may never call it at exactly t = 1; reading it on the output grid did
    # (a TypeError from iterating None)
    def ref(t):
        return None if np.ndim(t) == 0 and t == 1.0 else (_Z, _Z, _Z)

    with pytest.raises(ControlInputError, match=r"returned None \(no numbers\) at t = 1;"):
        simulate(ARM, computed_torque(ARM, 100, 20), ref, np.linspace(0, 2, 3), [0, 0], [0, 0])


def test_table_markdown_escapes_a_bar_and_a_line_break_in_text():
    # an audit: table_markdown([{"a": "x|y"}]) wrote "| x|y |", a row of two cells
    assert table_markdown([{"a": "x|y"}]) == "| a |\n| :--- |\n| x\\|y |"
    text = table_markdown([{"gain | note": "two\nlines", "k": 2.0}])
    assert text.splitlines()[0] == "| gain \\| note | k |"
    assert text.splitlines()[2] == "| two lines | 2 |"
    # inside $...$ a bar is TeX's \vert: \| would draw a norm, ||e||
    assert table_markdown([{"peak $|e|$ | rad": 1.0}]).splitlines()[0] == \
        "| peak $\\vert e\\vert $ \\| rad |"


def test_a_repeated_output_time_is_refused():
    with pytest.raises(ControlInputError, match=r"at least two strictly increasing times; got "
                       r"4 values that are not increasing\. Try t = np\.linspace"):
        simulate(ARM, computed_torque(ARM, 100, 20), REF, [0.0, 0.5, 0.5, 1.0], [0, 0], [0, 0])


@pytest.mark.parametrize("make, name", [
    (lambda: JointSinusoid(amplitude=np.nan), "amplitude"),
    (lambda: JointSinusoid(offset=np.inf), "offset"),
    (lambda: JointSinusoid(phase=-np.inf), "phase"),
    (lambda: Quintic(np.nan, [1.0, 1.0]), "q_start"),
    (lambda: Quintic([0.0, 0.0], np.inf), "q_end"),
])
def test_a_reference_parameter_that_is_not_finite_is_refused(make, name):
    # one number for both joints: an inlined reference would otherwise drive the arm to NaN
    with pytest.raises(ControlInputError, match=rf"{name} must be finite numbers"):
        make()


# -- a title or label given in order to the arm's plots lands in fig / ax: told to name it

@pytest.fixture(scope="module")
def result():
    arm = TwoLinkArm()
    return simulate(arm, slotine_li(arm, 5, 20), JointSinusoid(), np.linspace(0, 0.5, 26),
                    [0.1, 0], [0, 0])


def test_title_given_in_order(result):
    with pytest.raises(ControlInputError, match=r"title='Slotine-Li'"):
        plot_tracking(result, "Slotine-Li")
    plt.close("all")


def test_axes_for_fig(result):
    _, ax = plt.subplots()
    with pytest.raises(ControlInputError, match=r"fig=ax.figure"):
        plot_tracking(result, fig=ax)
    plt.close("all")


def test_label_given_in_order_and_figure_for_ax(result):
    with pytest.raises(ControlInputError, match=r"label='Slotine-Li'"):
        plot_lyapunov(result, "Slotine-Li")
    with pytest.raises(ControlInputError, match=r"add_subplot"):
        plot_lyapunov(result, ax=plt.figure())
    plt.close("all")


def test_right_calls_still_draw(result):
    assert len(plot_tracking(result, title="ok").axes) == 3
    ax = plot_lyapunov(result, label="V")
    assert plot_lyapunov(result, ax=ax, label="again") is ax
    plt.close("all")


# -- MATLAB habits that ran silently: joint angles in degrees, a time span (0, 5) as t

_PD = computed_torque(ARM, Kp=100, Kd=20)
_T1 = np.linspace(0, 1, 101)                    # one second: enough for a warning


def test_initial_angles_in_degrees_warn():
    with pytest.warns(UserWarning, match=r"q0 reaches 45 rad.*np\.radians"):
        simulate(ARM, _PD, REF, _T1, [45, 30], [0, 0])


def test_a_reference_in_degrees_warns():
    with pytest.warns(UserWarning, match=r"reference q_d\(t\) reaches .* rad.*radians"):
        simulate(ARM, _PD, Quintic([0, 0], [90, 45], duration=3.0), T, [0, 0], [0, 0])


def test_a_time_span_warns():
    with pytest.warns(UserWarning, match=r"only 2 times.*np\.linspace\(0, 5, 501\)"):
        simulate(ARM, _PD, REF, (0, 5), [0.2, 0.1], [0, 0])


def test_radians_on_a_grid_are_silent():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = simulate(ARM, _PD, REF, _T1, REF(0.0)[0] + [0.2, -0.2], [0, 0])
    assert not res.diverged


@pytest.mark.parametrize("call, message", [
    (lambda ax: draw_arm(ARM, [0.0, 0.0]), r"the axes to draw on come first.*plt\.gca\(\)"),
    (lambda ax: draw_arm(ax, ARM), r"q, the 2 joint angles \[rad\], is missing"),
    (lambda ax: draw_arm("ax", ARM, [0, 0]), r"ax must be the matplotlib Axes.*got str"),
])
def test_draw_arm_called_the_wrong_way_says_the_call(call, message):
    # draw_arm(arm, q) raised "missing 1 required positional argument: 'q'" (the student
    # walk-through), which does not say that the axes come first
    from matplotlib.figure import Figure
    with pytest.raises(ControlInputError, match=message):
        call(Figure().add_subplot())


def test_payload_fractions_that_look_like_percentages_are_warned_about():
    # fractions=(0, 10, 25), the percentages of 08's table and slider, ran at 1000 % and
    # 2500 % of m2 without a word (the student walk-through); a real fraction stays silent
    pd = computed_torque(ARM, 100, 20)
    t = np.linspace(0, 0.2, 21)
    with pytest.warns(UserWarning, match=r"25 is a payload 25 times link 2's mass.*divide by "
                                         r"100"):
        compare_under_payload(ARM, {"PD": pd}, REF, t, [0.2, -0.3], [0, 0], fractions=(0, 10, 25))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compare_under_payload(ARM, {"PD": pd}, REF, t, [0.2, -0.3], [0, 0],
                              fractions=(0, 0.5, 2.5))


def test_whole_multiples_of_m2_are_not_taken_for_percentages():
    # fractions=(0, 1, 2), no payload, one and two link masses, was told "If these are
    # percentages, divide by 100"
    pd = computed_torque(ARM, 100, 20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compare_under_payload(ARM, {"PD": pd}, REF, np.linspace(0, 0.2, 21), [0.2, -0.3],
                              [0, 0], fractions=(0, 1, 2))
