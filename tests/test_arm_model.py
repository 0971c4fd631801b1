"""ctrlnb.arm.model against formulations written independently here (Spong's closed form, RNE)."""

import math
import re
import warnings

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from ctrlnb.arm import TwoLinkArm, derive
from ctrlnb.errors import ControlInputError

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)
angle = st.floats(-2 * math.pi, 2 * math.pi)
rate = st.floats(-5.0, 5.0)


@st.composite
def arms(draw):
    l1, l2 = draw(st.floats(0.2, 2.0)), draw(st.floats(0.2, 2.0))
    return TwoLinkArm(m1=draw(st.floats(0.1, 10.0)), m2=draw(st.floats(0.1, 10.0)), l1=l1, l2=l2,
                      lc1=draw(st.floats(0.05, 1.0)) * l1, lc2=draw(st.floats(0.05, 1.0)) * l2,
                      I1=draw(st.floats(0.0, 1.0)), I2=draw(st.floats(0.0, 1.0)),
                      g=draw(st.floats(0.0, 20.0)))


joints = st.tuples(angle, angle).map(np.array)
rates = st.tuples(rate, rate).map(np.array)


# -- the independent formulations -----------------------------------------------------------

def spong_matrices(arm, q, dq):
    """Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, eq. (7.87)-(7.88)."""
    m1, m2, l1, lc1, lc2, I1, I2, g = (arm.m1, arm.m2, arm.l1, arm.lc1, arm.lc2, arm.I1, arm.I2,
                                       arm.g)
    c2 = math.cos(q[1])
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = m2 * lc2**2 + I2
    h = -m2 * l1 * lc2 * math.sin(q[1])
    C = np.array([[h * dq[1], h * dq[1] + h * dq[0]], [-h * dq[0], 0.0]])
    phi1 = (m1 * lc1 + m2 * l1) * g * math.cos(q[0]) + m2 * lc2 * g * math.cos(q[0] + q[1])
    phi2 = m2 * lc2 * g * math.cos(q[0] + q[1])
    return np.array([[d11, d12], [d12, d22]]), C, np.array([phi1, phi2])


def cross_z(a, b):
    return a[0] * b[1] - a[1] * b[0]


def omega_cross(w, r):
    return w * np.array([-r[1], r[0]])


def newton_euler(arm, q, dq, ddq):
    """Planar recursive Newton-Euler: outward kinematics, inward forces and moments."""
    u1 = np.array([math.cos(q[0]), math.sin(q[0])])
    u2 = np.array([math.cos(q[0] + q[1]), math.sin(q[0] + q[1])])
    w1, w2 = dq[0], dq[0] + dq[1]
    a1, a2 = ddq[0], ddq[0] + ddq[1]
    base = np.array([0.0, arm.g])            # gravity as an upward acceleration of the base
    acc_c1 = base + omega_cross(a1, arm.lc1 * u1) - w1**2 * arm.lc1 * u1
    acc_elbow = base + omega_cross(a1, arm.l1 * u1) - w1**2 * arm.l1 * u1
    acc_c2 = acc_elbow + omega_cross(a2, arm.lc2 * u2) - w2**2 * arm.lc2 * u2
    f2 = arm.m2 * acc_c2                      # force of link 1 on link 2 at the elbow
    n2 = arm.I2 * a2 + cross_z(arm.lc2 * u2, f2)
    f1c = arm.m1 * acc_c1
    n1 = arm.I1 * a1 + cross_z(arm.lc1 * u1, f1c) + cross_z(arm.l1 * u1, f2) + n2
    return np.array([n1, n2])


def tip_jacobian(arm, q):
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array([[-arm.l1 * s1 - arm.l2 * s12, -arm.l2 * s12],
                     [arm.l1 * c1 + arm.l2 * c12, arm.l2 * c12]])


# -- tests ----------------------------------------------------------------------------------

def test_defaults_are_a_uniform_rod_pair():
    arm = TwoLinkArm()
    assert arm.params == (1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 1 / 12, 1 / 12, 9.81)


@SETTINGS
@given(arms(), joints, rates)
def test_matches_spong_closed_form(arm, q, dq):
    M, C, N = spong_matrices(arm, q, dq)
    np.testing.assert_allclose(arm.M(q), M, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(arm.C(q, dq), C, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(arm.N(q), N, rtol=1e-12, atol=1e-12)


@SETTINGS
@given(arms(), joints, rates, rates)
def test_inverse_dynamics_matches_newton_euler(arm, q, dq, ddq):
    np.testing.assert_allclose(arm.inverse_dynamics(q, dq, ddq), newton_euler(arm, q, dq, ddq),
                               rtol=1e-10, atol=1e-9)


@SETTINGS
@given(arms(), joints)
def test_inertia_symmetric_positive_definite(arm, q):
    M = arm.M(q)
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0


@SETTINGS
@given(arms(), joints, rates)
def test_mdot_minus_2c_is_skew_symmetric(arm, q, dq):
    h = 1e-6
    Mdot_fd = (arm.M(q + h * dq) - arm.M(q - h * dq)) / (2 * h)     # chain rule: dM/dq . q'
    np.testing.assert_allclose(arm.Mdot(q, dq), Mdot_fd, atol=1e-6)
    S = Mdot_fd - 2 * arm.C(q, dq)
    np.testing.assert_allclose(S, -S.T, atol=1e-6)
    x = np.array([0.3, -1.7])
    assert abs(x @ (arm.Mdot(q, dq) - 2 * arm.C(q, dq)) @ x) < 1e-9


def test_mdot_minus_2c_skew_symbolically():
    sym = derive()
    S = sym.Mdot - 2 * sym.C
    assert sp.expand(S + S.T) == sp.zeros(2, 2)
    assert sp.expand(S) != sp.zeros(2, 2)          # skew, not zero: the test can fail


@SETTINGS
@given(arms(), joints, rates, rates)
def test_forward_and_inverse_dynamics_are_inverse(arm, q, dq, ddq):
    tau = arm.inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(arm.forward_dynamics(q, dq, tau), ddq, rtol=1e-8, atol=1e-8)
    back = arm.inverse_dynamics(q, dq, arm.forward_dynamics(q, dq, ddq))
    np.testing.assert_allclose(back, ddq, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_energy_conserved_without_torque(g):
    arm = TwoLinkArm(m1=1.3, m2=0.8, l1=1.1, l2=0.7, lc1=0.4, lc2=0.35, I1=0.1, I2=0.05, g=g)

    def f(t, x):
        return np.concatenate([x[2:], arm.forward_dynamics(x[:2], x[2:], [0.0, 0.0])])

    sol = solve_ivp(f, (0, 5), [0.4, -0.8, 1.5, -2.0], method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=np.linspace(0, 5, 101))
    T, P = arm.energy(sol.y[:2].T, sol.y[2:].T)
    E = T + P
    assert np.ptp(sol.y[3]) > 0.5                # a real motion: the joint velocities change
    assert np.max(np.abs(E - E[0])) < 1e-8 * max(1.0, abs(E[0]))


@SETTINGS
@given(arms(), joints, rates)
def test_kinetic_energy_is_quadratic_form(arm, q, dq):
    T, _ = arm.energy(q, dq)
    assert float(T) == pytest.approx(0.5 * dq @ arm.M(q) @ dq, rel=1e-12, abs=1e-12)


@SETTINGS
@given(arms(), joints, st.floats(0.0, 5.0))
def test_payload_adds_a_point_mass_at_the_tip(arm, q, mass):
    heavy = arm.with_payload(mass)
    J = tip_jacobian(arm, q)
    np.testing.assert_allclose(heavy.M(q), arm.M(q) + mass * J.T @ J, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(heavy.N(q), arm.N(q) + mass * arm.g * J[1], rtol=1e-10,
                               atol=1e-10)
    assert heavy.m2 == pytest.approx(arm.m2 + mass)
    assert 0 <= heavy.lc2 <= heavy.l2


@pytest.mark.parametrize("l2", [0.9, 0.3, 1.7, 0.7])
def test_payload_on_a_link_whose_mass_is_at_its_tip(l2):
    # lc2 = l2: the new centre of mass is l2 in exact arithmetic; rounded to l2 + 1 ulp it was
    # refused as outside the link (l2 = 0.9, mass 0.2 among others)
    for mass in (0.2, 0.1, 0.7, 3.3):
        heavy = TwoLinkArm(l2=l2, lc2=l2, I2=0.0).with_payload(mass)
        assert heavy.lc2 <= l2 and heavy.lc2 == pytest.approx(l2, rel=1e-15)
        assert heavy.I2 == pytest.approx(0.0, abs=1e-15)


def test_parameters_must_be_named():
    with pytest.raises(ControlInputError, match=r"by name, e\.g\. TwoLinkArm\(m1=1\.0.*"
                                                r"1 unnamed value\(s\) \(1\.0,\)"):
        TwoLinkArm(1.0)
    with pytest.raises(ControlInputError, match=r"the unknown \['mass'\]\. The names are m1"):
        TwoLinkArm(mass=2.0)
    assert TwoLinkArm(m1=2.0).m1 == 2.0


def test_symbolic_equals_numeric():
    arm = TwoLinkArm(m1=2.0, l2=0.8, lc2=0.3, g=3.0)
    sym = arm.symbolic(numeric=True)
    assert not (sym.M.free_symbols & set(derive().params.values()))
    rng = np.random.default_rng(0)
    for q, dq in rng.uniform(-3, 3, size=(5, 2, 2)):
        values = dict(zip(sym.q + sym.dq, [*q, *dq], strict=True))
        np.testing.assert_allclose(np.array(sym.M.subs(values), dtype=float), arm.M(q))
        np.testing.assert_allclose(np.array(sym.C.subs(values), dtype=float), arm.C(q, dq))
        np.testing.assert_allclose(np.array(sym.N.subs(values), dtype=float).ravel(), arm.N(q))


def test_symbolic_mass_matrix_is_the_textbook_one():
    sym = derive()
    p = sym.params
    q2 = sym.q[1]
    d11 = (p["m1"] * p["lc1"] ** 2 + p["m2"] * (p["l1"] ** 2 + p["lc2"] ** 2
           + 2 * p["l1"] * p["lc2"] * sp.cos(q2)) + p["I1"] + p["I2"])
    assert sp.expand(sym.M[0, 0] - d11) == 0
    assert sym.M[0, 1] == sym.M[1, 0]
    assert derive() is derive()                   # cached: derived once per process


def test_stacks_of_joint_vectors():
    arm = TwoLinkArm()
    rng = np.random.default_rng(1)
    q, dq, ddq = rng.normal(size=(3, 7, 2))
    assert arm.M(q).shape == (7, 2, 2) and arm.C(q, dq).shape == (7, 2, 2)
    assert arm.N(q).shape == (7, 2)
    tau = arm.inverse_dynamics(q, dq, ddq)
    for k in range(7):
        np.testing.assert_allclose(tau[k], arm.inverse_dynamics(q[k], dq[k], ddq[k]))
        np.testing.assert_allclose(arm.M(q)[k], arm.M(q[k]))


def test_positions():
    elbow, tip = TwoLinkArm(l1=2.0, l2=1.0).positions([0.0, math.pi / 2])
    np.testing.assert_allclose(elbow, [2.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(tip, [2.0, 1.0], atol=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    ({"m1": 0.0}, "m1 must be a finite, positive"),
    ({"m2": -1.0}, "m2 must be a finite, positive"),
    ({"l1": 0.0}, "l1 must be a finite, positive"),
    ({"lc2": 1.5}, "outside link 2"),
    ({"lc1": -0.1}, "lc1 must be a finite, zero or positive"),
    ({"I1": -0.01}, "I1 must be a finite, zero or positive"),
    ({"g": float("nan")}, "g must be a finite"),
    ({"m1": "heavy"}, "m1 must be a number"),
    ({"lc2": 0.0, "I2": 0.0}, r"link 2 has no inertia about its joint .* at every q"),
    ({"lc1": 0.0, "I1": 0.0, "I2": 0.0}, r"link 1 has no inertia about its joint .* \(I2 = 0\)"
                                         r", which makes M\(q\) singular with the arm "
                                         r"stretched out or folded"),
    ({"m1": 1.1e12}, r"m1 = 1\.1e\+12 \[kg\] is beyond any arm \(at most 1e12\)"),
])
def test_non_physical_parameters_are_rejected(kwargs, match):
    with pytest.raises(ControlInputError, match=match):
        TwoLinkArm(**kwargs)


@pytest.mark.parametrize("q2", [0.0, np.pi / 2, np.pi, 2.0])
def test_a_first_link_with_no_inertia_about_its_joint_is_a_valid_arm(q2):
    # m1 lc1^2 + I1 = 0 was refused as "M(q) singular": det M = m2 l1^2 (I2 + m2 lc2^2 sin^2 q2)
    # stays positive while I2 > 0 (an audit's hand derivation); only I2 = 0 as well is singular
    arm = TwoLinkArm(lc1=0.0, I1=0.0)
    M = arm.M([0.3, q2])
    det = arm.m2 * arm.l1**2 * (arm.I2 + arm.m2 * arm.lc2**2 * np.sin(q2) ** 2)
    assert np.linalg.det(M) == pytest.approx(det, rel=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    singular = TwoLinkArm(lc1=1e-9, I1=0.0, I2=0.0).M([0.3, 0.0])   # the refused arm's limit
    assert abs(np.linalg.det(singular)) < 1e-15
    rod_about_its_centre = TwoLinkArm(lc2=0.0, I2=0.1)     # link 2's mass on its joint: valid
    assert np.all(np.linalg.eigvalsh(rod_about_its_centre.M([0.3, q2])) > 0)


def test_bad_joint_vectors_and_payload():
    arm = TwoLinkArm()
    with pytest.raises(ControlInputError, match="q must have 2 entries"):
        arm.M([0.0, 0.0, 0.0])
    with pytest.raises(ControlInputError, match="shape"):
        arm.M(np.zeros((3, 3)))
    with pytest.raises(ControlInputError, match="payload mass"):
        arm.with_payload(-1.0)


HEAVY = TwoLinkArm(m1=1e12, m2=1e12)   # C and Mdot are linear in q': only a heavy arm overflows


@pytest.mark.parametrize("call, largest", [
    (lambda a: a.forward_dynamics([0, 0], [0, 0], [1e308, 1e308]), "1e+308"),
    (lambda a: a.inverse_dynamics([0, 0], [1e200, 0], [1e308, 0]), "1e+308"),
    (lambda a: a.energy([0, 0], [1e200, 0]), "1e+200"),
    (lambda a: HEAVY.Mdot([0.0, 1.0], [1e300, 1e300]), "1e+300"),
    (lambda a: HEAVY.C([[0.0, 1.0], [0.0, 0.0]], [[1e300, 1e300], [0.0, 0.0]]), "1e+300"),
], ids=["forward", "inverse", "energy", "Mdot", "C of a stack"])
def test_a_result_past_the_floats_is_an_error_not_inf(call, largest):
    arm = TwoLinkArm()
    # they returned inf (inverse_dynamics without a word), behind numpy's overflow warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ControlInputError, match=r"too large for floating point .* largest "
                                                    rf"entry is {re.escape(largest)}\. Check "
                                                    r"the units"):
            call(arm)
    # values that big but with a representable result still pass
    np.testing.assert_allclose(arm.forward_dynamics([0, 0], [0, 0], [1e300, 0]),
                               np.linalg.solve(arm.M([0, 0]), [1e300, 0]), rtol=1e-12)


def test_point_mass_links_are_allowed():
    arm = TwoLinkArm(lc1=1.0, lc2=1.0, I1=0.0, I2=0.0)      # Spong's point masses at the ends
    assert np.linalg.eigvalsh(arm.M([0.3, 0.2])).min() > 0


def test_uniform_rods_put_the_centre_and_inertia_where_a_rod_has_them():
    arm = TwoLinkArm.uniform_rods(m1=2.0, m2=3.0, l1=1.2, l2=0.8, g=0.0)
    assert (arm.lc1, arm.lc2, arm.g) == (0.6, 0.4, 0.0)
    assert math.isclose(arm.I1, 2.0 * 1.2**2 / 12) and math.isclose(arm.I2, 3.0 * 0.8**2 / 12)
    # link 2 about joint 2 is a rod about its end: m l^2 / 3 = M22 at any q
    assert math.isclose(arm.M([0.3, -1.1])[1, 1], 3.0 * 0.8**2 / 3)
    with pytest.raises(ControlInputError, match="m2 must be a number; got the text"):
        TwoLinkArm.uniform_rods(m2="3")


def test_no_payload_is_the_same_arm():
    arm = TwoLinkArm.uniform_rods(m2=3.0, l2=0.8)
    assert arm.with_payload(0.0) == arm          # 3 * 0.4 / 3 rounds to 0.4000000000000001
    assert arm.with_payload(1e-12) != arm


def test_help_shows_the_arms_keyword_parameters():
    # __new__(*args, **kwargs) explains a value given by position; help() and Shift-Tab must
    # still show the nine named parameters and their defaults
    import inspect

    sig = inspect.signature(TwoLinkArm)
    assert list(sig.parameters) == ["m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g"]
    assert all(p.kind is p.KEYWORD_ONLY for p in sig.parameters.values())
    assert sig.parameters["g"].default == 9.81
    assert sig.return_annotation is inspect.Signature.empty


def test_symbolic_numeric_substitutes_the_numbers_in_every_part():
    # guards SymbolicModel.subs: Mdot and the energies get the arm's numbers too, not only M, C, N
    arm = TwoLinkArm(m1=2.0, l2=0.8, lc2=0.3, g=3.0)
    sym = arm.symbolic(numeric=True)
    parameters = set(derive().params.values())
    for part in (sym.M, sym.C, sym.N, sym.Mdot, sym.T, sym.P):
        assert not (part.free_symbols & parameters)
    (q1, q2), (dq1, dq2) = sym.q, sym.dq
    at = {q1: 0.4, q2: -1.1, dq1: 0.7, dq2: 1.3}
    # P = g (m1 lc1 sin q1 + m2 (l1 sin q1 + lc2 sin(q1 + q2))), written out with the numbers
    P = 3.0 * (2.0 * 0.5 * math.sin(0.4) + 1.0 * (math.sin(0.4) + 0.3 * math.sin(0.4 - 1.1)))
    assert float(sym.P.subs(at)) == pytest.approx(P, rel=1e-12)
    Mdot = sym.M.diff(q1) * dq1 + sym.M.diff(q2) * dq2          # the chain rule on M(q)
    np.testing.assert_allclose(np.array(sym.Mdot.subs(at), dtype=float),
                               np.array(Mdot.subs(at), dtype=float), rtol=1e-12, atol=1e-12)
