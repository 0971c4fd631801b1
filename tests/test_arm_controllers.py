"""ctrlnb.arm.controllers: the laws against formulas written here, gains, Routh, sympy."""

import math
import warnings

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from ctrlnb.arm import (
    TwoLinkArm,
    UnstableGainsWarning,
    computed_torque,
    passivity_based,
    pid_error_dynamics,
    routh_column,
    slotine_li,
)
from ctrlnb.arm.controllers import _symbolic_law
from ctrlnb.errors import ControlInputError

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)
vec = st.tuples(st.floats(-2, 2), st.floats(-2, 2)).map(np.array)
signals = st.tuples(vec, vec, vec, vec, vec)
ARM = TwoLinkArm()
MODEL = TwoLinkArm(m2=1.4, lc2=0.6, I2=0.1)     # a different (mismatched) model


@SETTINGS
@given(signals)
def test_computed_torque_is_the_lecture_law(sig):
    q, dq, qd, dqd, ddqd = sig
    Kp, Kd = np.array([[90.0, 5.0], [5.0, 60.0]]), np.diag([18.0, 14.0])
    ctl = computed_torque(MODEL, Kp=Kp, Kd=Kd)
    a_q = ddqd + Kd @ (dqd - dq) + Kp @ (qd - q)
    expected = MODEL.M(q) @ a_q + MODEL.C(q, dq) @ dq + MODEL.N(q)
    np.testing.assert_allclose(ctl.torque(q, dq, qd, dqd, ddqd), expected, rtol=1e-10, atol=1e-9)


@SETTINGS
@given(signals, vec)
def test_computed_torque_pid_linearises_exact_model(sig, z):
    q, dq, qd, dqd, ddqd = sig
    Kp, Kd, Ki = 100.0, 20.0, 50.0
    ctl = computed_torque(ARM, Kp=Kp, Kd=Kd, Ki=Ki)
    ddq = ARM.forward_dynamics(q, dq, ctl.torque(q, dq, qd, dqd, ddqd, z))
    expected = ddqd + Kd * (dqd - dq) + Kp * (qd - q) + Ki * z      # q'' = a_q exactly
    np.testing.assert_allclose(ddq, expected, rtol=1e-9, atol=1e-8)


@SETTINGS
@given(signals)
def test_slotine_li_is_the_lecture_law_and_closes_the_loop(sig):
    q, dq, qd, dqd, ddqd = sig
    Lam, Kd = np.diag([4.0, 6.0]), np.diag([20.0, 10.0])
    ctl = slotine_li(ARM, Lambda=Lam, Kd=Kd)
    e, de = q - qd, dq - dqd
    dxi, ddxi, sigma = dqd - Lam @ e, ddqd - Lam @ de, de + Lam @ e
    u = ARM.M(q) @ ddxi + ARM.C(q, dq) @ dxi + ARM.N(q) - Kd @ sigma
    tau = ctl.torque(q, dq, qd, dqd, ddqd)
    np.testing.assert_allclose(tau, u, rtol=1e-10, atol=1e-9)
    # closed loop with the exact model: M sigma' + C sigma + Kd sigma = 0
    ddq = ARM.forward_dynamics(q, dq, tau)
    dsigma = (ddq - ddqd) + Lam @ de
    residual = ARM.M(q) @ dsigma + ARM.C(q, dq) @ sigma + Kd @ sigma
    np.testing.assert_allclose(residual, 0.0, atol=1e-8)


@SETTINGS
@given(signals)
def test_passivity_based_equals_slotine_li(sig):
    a = slotine_li(MODEL, Lambda=[3.0, 5.0], Kd=[12.0, 8.0])
    b = passivity_based(MODEL, Lambda=[3.0, 5.0], Kv=[12.0, 8.0])
    np.testing.assert_allclose(a.torque(*sig), b.torque(*sig), rtol=1e-12, atol=1e-10)


def test_passivity_based_equals_slotine_li_symbolically():
    tau_sl, args_sl = _symbolic_law("slotine_li")
    tau_pb, args_pb = _symbolic_law("passivity_based")
    rename = {a: b for a, b in zip(args_pb, args_sl, strict=True)}   # Kv_ij -> Kd_ij
    assert sp.expand(tau_sl - tau_pb.subs(rename)) == sp.zeros(2, 1)
    tau_ct, _ = _symbolic_law("computed_torque")
    assert sp.expand(tau_ct - tau_sl) != sp.zeros(2, 1)


def test_model_mismatch_changes_the_torque():
    q, dq = np.array([0.3, 0.4]), np.array([0.5, -0.2])
    exact, wrong = computed_torque(ARM, 100, 20), computed_torque(MODEL, 100, 20)
    assert not np.allclose(exact.torque(q, dq, q, dq, dq), wrong.torque(q, dq, q, dq, dq))
    np.testing.assert_allclose(wrong.torque(q, 0 * q, q, 0 * q, 0 * q), MODEL.N(q))


@pytest.mark.parametrize("value, expected", [
    (5.0, 5.0 * np.eye(2)),
    ([2.0, 3.0], np.diag([2.0, 3.0])),
    ([[4.0, 1.0], [1.0, 3.0]], np.array([[4.0, 1.0], [1.0, 3.0]])),
])
def test_gain_forms(value, expected):
    assert np.array_equal(computed_torque(ARM, Kp=value, Kd=1.0).gains["Kp"], expected)


@pytest.mark.parametrize("kwargs, match", [
    ({"Kp": 0.0, "Kd": 1.0}, "Kp must be positive definite"),
    ({"Kp": [[1.0, 2.0], [2.0, 1.0]], "Kd": 1.0}, r"eigenvalues are \[-1.0, 3.0\]"),
    ({"Kp": [[1.0, 0.5], [0.0, 1.0]], "Kd": 1.0}, "Kp must be symmetric"),
    ({"Kp": 1.0, "Kd": [1.0, 2.0, 3.0]}, r"Kd as a list gives the two joints. gains .* got 3"),
    ({"Kp": 1.0, "Kd": "big"}, "Kd must be a matrix of numbers"),
    ({"Kp": 1.0, "Kd": 1.0, "Ki": -1.0}, "Ki must be positive semi-definite"),
    ({"Kp": 1.0, "Kd": 1.0, "limit": 0.0}, "limit"),
])
def test_bad_gains_are_rejected(kwargs, match):
    with pytest.raises(ControlInputError, match=match):
        computed_torque(ARM, **kwargs)


def test_a_singular_semi_definite_ki_is_accepted_despite_rounding():
    """[[2, 0.2], [0.2, 0.02]] is singular and semi-definite; in floating point its small
    eigenvalue is about -3e-18, which must not read as a negative gain."""
    Ki = [[2.0, 0.2], [0.2, 0.02]]
    assert np.linalg.eigvalsh(Ki).min() < 0                     # the rounding the check absorbs
    assert np.array_equal(computed_torque(ARM, 100, 20, Ki=Ki).gains["Ki"], Ki)
    with pytest.raises(ControlInputError, match="Ki must be positive semi-definite"):
        computed_torque(ARM, 100, 20, Ki=[[2.0, 0.2], [0.2, 0.0199]])    # truly indefinite
    with pytest.raises(ControlInputError, match="Kp must be positive definite"):
        computed_torque(ARM, Kp=Ki, Kd=20)                      # singular: not definite


def test_lyapunov_holds_a_single_joint_vector_at_every_sample():
    ctl = slotine_li(ARM, Lambda=2, Kd=10)
    rng = np.random.default_rng(3)
    q0, stack = np.array([0.1, -0.2]), rng.normal(size=(3, 2))
    V, Vdot = ctl.lyapunov(ARM, q0, stack, stack, stack, stack, stack)
    V3, Vdot3 = ctl.lyapunov(ARM, np.tile(q0, (3, 1)), stack, stack, stack, stack, stack)
    assert V.shape == (3,) and np.array_equal(V, V3) and np.array_equal(Vdot, Vdot3)


def test_lambda_kd_must_give_a_symmetric_p():
    with pytest.raises(ControlInputError, match="must be symmetric for V"):
        slotine_li(ARM, Lambda=[[3.0, 1.0], [1.0, 3.0]], Kd=[10.0, 20.0])
    slotine_li(ARM, Lambda=[[3.0, 1.0], [1.0, 3.0]], Kd=10.0)       # commuting: fine
    with pytest.raises(ControlInputError, match="Kv must be positive definite"):
        passivity_based(ARM, Lambda=1.0, Kv=-2.0)
    with pytest.raises(ControlInputError, match="model must be a TwoLinkArm"):
        slotine_li("arm", Lambda=1.0, Kd=1.0)


def test_zero_ki_is_the_pd_law():
    assert computed_torque(ARM, 100, 20, Ki=0.0).n_states == 0
    assert computed_torque(ARM, 100, 20, Ki=5.0).n_states == 2


def test_saturation():
    ctl = computed_torque(ARM, 100, 20, limit=[10.0, 2.0])
    np.testing.assert_array_equal(ctl.saturate([[30.0, -5.0], [1.0, 1.0]]),
                                  [[10.0, -2.0], [1.0, 1.0]])
    assert computed_torque(ARM, 100, 20).saturate([99.0, -99.0]).tolist() == [99.0, -99.0]


def test_pid_error_polynomial_and_routh_condition():
    pid = pid_error_dynamics()
    s, Kp, Kd, Ki = pid.s, pid.Kp, pid.Kd, pid.Ki
    assert sp.expand(pid.polynomial - (s**3 + Kd * s**2 + Kp * s + Ki)) == 0
    e = sp.Function("e")
    t = list(pid.equation.free_symbols - {Kp, Kd, Ki})[0]
    expected = (sp.diff(e(t), t, 3) + Kd * sp.diff(e(t), t, 2) + Kp * sp.diff(e(t), t)
                + Ki * e(t))
    assert sp.expand(pid.equation - expected) == 0
    assert pid.routh == [1, Kd, (Kd * Kp - Ki) / Kd, Ki]
    assert bool(pid.condition.subs({Kp: 100, Kd: 20, Ki: 50}))
    assert not bool(pid.condition.subs({Kp: 1, Kd: 1, Ki: 5}))


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.floats(0.1, 50), st.floats(0.1, 50), st.floats(0.1, 500))
def test_routh_condition_agrees_with_the_roots(kp, kd, ki):
    pid = pid_error_dynamics()
    roots = np.roots([1.0, kd, kp, ki])
    if abs(kd * kp - ki) < 1e-6 * ki:
        return                                   # on the boundary: a root on the axis
    hurwitz = bool(np.all(roots.real < 0))
    assert bool(pid.condition.subs({pid.Kp: kp, pid.Kd: kd, pid.Ki: ki})) == hurwitz


def test_routh_column_of_known_polynomials():
    s = sp.Symbol("s")
    column = routh_column(sp.expand((s + 1) * (s + 2) * (s + 3) * (s + 4)), s)
    assert all(c > 0 for c in column) and len(column) == 5
    unstable = routh_column(sp.expand((s - 1) * (s + 2) * (s + 3)), s)
    assert any(c < 0 for c in unstable)


def test_routh_column_refuses_the_special_case_and_non_polynomials():
    s = sp.Symbol("s")
    # (s + 1)(s^2 + 1): a zero in the first column, where nan/zoo used to come out
    with pytest.raises(ControlInputError, match="zero in its first column"):
        routh_column(sp.expand((s + 1) * (s**2 + 1)), s)
    with pytest.raises(ControlInputError, match="polynomial in the symbol s"):
        routh_column(sp.sin(s), s)
    with pytest.raises(ControlInputError, match="degree 1 or more"):
        routh_column(sp.Integer(5), s)


def test_unstable_pid_gains_warn_but_build():
    with pytest.warns(UnstableGainsWarning, match="Kd Kp > Ki"):
        ctl = computed_torque(ARM, Kp=1.0, Kd=1.0, Ki=5.0)
    assert ctl.n_states == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        computed_torque(ARM, Kp=100.0, Kd=20.0, Ki=50.0)


def test_marginal_pid_gains_warn_as_routh_is_strict():
    # Kd Kp = Ki: s^3 + 2 s^2 + 10 s + 20 = (s + 2)(s^2 + 10), poles on the imaginary axis whose
    # computed real parts are round-off; just inside the condition there is no warning
    with pytest.warns(UnstableGainsWarning, match="oscillate without decaying"):
        computed_torque(ARM, Kp=10.0, Kd=2.0, Ki=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        computed_torque(ARM, Kp=10.0, Kd=2.0, Ki=19.9)
    from ctrlnb.explorers.arm import compute
    data = compute("computed torque PID", 10.0, 2.0, 20.0, 5.0, 0.0, False)
    assert "marginal" in data["warning"]


def test_names_and_lyapunov_flags():
    assert computed_torque(ARM, 1, 1).name == "computed torque PD"
    assert not computed_torque(ARM, 1, 1).has_lyapunov
    assert slotine_li(ARM, 1, 1).has_lyapunov and passivity_based(ARM, 1, 1).has_lyapunov
    assert math.isclose(passivity_based(ARM, 2, 3).gains["Kv"][1, 1], 3.0)


def test_integral_on_one_joint_only_is_judged_by_the_joints_error_dynamics():
    # Ki = diag(50, 0): joint 1 is PID (s^3 + 20 s^2 + 100 s + 50, Hurwitz), joint 2 is PD; the
    # unused integral of joint 2 (an eigenvalue at 0 of the full state matrix) is not instability
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctl = computed_torque(ARM, Kp=100.0, Kd=20.0, Ki=[50.0, 0.0])
    assert ctl.n_states == 2
    with pytest.warns(UnstableGainsWarning):
        computed_torque(ARM, Kp=[1.0, 100.0], Kd=[1.0, 20.0], Ki=[5.0, 0.0])   # joint 1 fails
    with pytest.warns(UnstableGainsWarning):
        computed_torque(ARM, Kp=[100.0, 1.0], Kd=[20.0, 1.0], Ki=[0.0, 5.0])   # joint 2 fails


def test_coupled_pid_gains_warn_with_the_roots_not_the_per_joint_products():
    # Kp = [[100, 99], [99, 100]], Kd = 20, Ki = 50: every per-joint product Kd Kp = 2000 > 50,
    # yet the coupled error dynamics have roots 0.037 +- 1.58j
    with pytest.warns(UnstableGainsWarning) as caught:
        computed_torque(ARM, Kp=[[100, 99], [99, 100]], Kd=20, Ki=50)
    text = str(caught[0].message)
    assert "0.03713-1.578j, 0.03713+1.578j" in text and "per-joint Routh test" in text
    assert "Kd Kp = [" not in text
    with pytest.warns(UnstableGainsWarning, match=r"Kd Kp = \[1\.0, 2000\.0\]"):
        computed_torque(ARM, Kp=[1.0, 100.0], Kd=[1.0, 20.0], Ki=[5.0, 0.0])   # diagonal


def test_gains_are_read_only_as_the_simulation_would_ignore_a_change():
    Lam = np.diag([5.0, 5.0])
    ctl = slotine_li(ARM, Lambda=Lam, Kd=20)
    with pytest.raises(ValueError, match="read-only"):
        ctl.gains["Kd"][:] = 200 * np.eye(2)
    with pytest.raises(ValueError, match="read-only"):
        computed_torque(ARM, 100, 20, Ki=5).gains["Ki"][0, 0] = 1.0
    Lam[0, 0] = 1.0                                  # the caller's own array stays writable
    assert ctl.gains["Lambda"][0, 0] == 5.0
    with pytest.raises(TypeError, match="does not support item assignment"):
        ctl.gains["Kd"] = 200 * np.eye(2)            # nor can a whole gain be swapped in
    with pytest.raises(TypeError):
        del ctl.gains["Kd"]
    assert ctl.gains["Kd"][0, 0] == 20.0 and dict(ctl.gains).keys() == {"Lambda", "Kd"}


def test_a_missing_gain_suggests_a_gain_that_would_be_accepted():
    with pytest.raises(ControlInputError, match=r"Kp is missing \(None\); give a positive gain, "
                                                r"e\.g\. Kp=10") as err:
        computed_torque(ARM, None, 20)
    assert "[[0, 1]" not in str(err.value)
    with pytest.raises(ControlInputError, match="Lambda is missing"):
        slotine_li(ARM, None, 20)


def test_repr_is_short_and_shows_every_gain():
    text = repr(slotine_li(ARM.with_payload(0.2), Lambda=[[5, 1], [1, 5]], Kd=20))
    assert text.startswith("<Slotine-Li: Lambda = [[5.0, 1.0], [1.0, 5.0]], Kd = diag(20, 20); ")
    assert "m2=1.2" in text and "limit" not in text and "array" not in text and len(text) < 200


# From a mutation review: each test below catches a plausible slip in the code (a threshold,
# a boundary, a transpose, a default) that the tests above let through

def test_a_refused_lambda_kd_pair_quotes_lambda_transpose_kd():
    # The refusal quotes P = Lambda^T K_D, the matrix of V's term e^T P e; for Lambda = [[3, 1],
    # [1, 3]] and K_D = diag(10, 20) that is [[30, 20], [10, 60]], not its transpose (only the
    # message tells the two apart: the decision is the same for K_D Lambda^T)
    from ctrlnb.arm import TwoLinkArm, slotine_li

    with pytest.raises(ControlInputError, match=r"Lambda\^T Kd must be symmetric.*got "
                                                r"\[\[30\.0, 20\.0\], \[10\.0, 60\.0\]\]"):
        slotine_li(TwoLinkArm(), Lambda=[[3.0, 1.0], [1.0, 3.0]], Kd=[10.0, 20.0])


def test_a_law_refuses_a_column_among_vectors_instead_of_broadcasting_it():
    # q as a (2, 1) column among (2,) vectors broadcast q_d - q to 2 x 2: the law returned a
    # 2 x 2 "torque" ([[80.6, -198.7], [45.5, -57.0]] where the torque is [18.88, 4.80])
    from ctrlnb.arm import computed_torque_law, passivity_based_law, slotine_li_law

    q, dq, z = np.array([0.3, -0.5]), np.array([0.2, 0.1]), np.zeros(2)
    M, C, N = ARM.M(q), ARM.C(q, dq), ARM.N(q)
    column = q.reshape(2, 1)
    with pytest.raises(ControlInputError, match=r"computed_torque_law: the shapes do not fit "
                                                r"\(.*q \(2, 1\), dq \(2,\)"):
        computed_torque_law(M, C, N, column, dq, q, dq, z, z, 100, 20, 0)
    with pytest.raises(ControlInputError, match="slotine_li_law: the shapes do not fit"):
        slotine_li_law(M, C, N, q, dq, column, dq, z, 5, 20)
    with pytest.raises(ControlInputError, match="passivity_based_law: the shapes do not fit"):
        passivity_based_law(M, C, N.reshape(2, 1), q, dq, q, dq, z, 5, 20)
    with pytest.raises(ControlInputError, match=r"M \(2,\)"):
        slotine_li_law(np.diag(M), C, N, q, dq, q, dq, z, 5, 20)       # M @ a was a number
    # all columns are one shape: the torque as a column, the same numbers
    tau = slotine_li_law(M, C, N, q, dq, 0 * q, dq, z, 5, 20)
    cols = slotine_li_law(M, C, N.reshape(2, 1), column, dq.reshape(2, 1), np.zeros((2, 1)),
                          dq.reshape(2, 1), np.zeros((2, 1)), 5, 20)
    assert cols.shape == (2, 1)
    np.testing.assert_allclose(cols.ravel(), tau, rtol=1e-15)
