"""ctrlnb.arm.derive (the hand-written Lagrangian) against sympy.physics.mechanics' derivation."""

import math
from dataclasses import replace

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from test_arm_model import arms, joints, rates

from ctrlnb.arm import Agreement, MechanicsModel, TwoLinkArm, derive, derive_with_mechanics
from ctrlnb.arm.model import PARAMETER_NAMES
from ctrlnb.errors import ArgumentError, ControlInputError

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)
torques = st.tuples(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0)).map(np.array)


@pytest.fixture(scope="module")
def mech() -> MechanicsModel:
    return derive_with_mechanics()


def test_the_two_derivations_agree_exactly(mech):
    result = mech.agreement(derive())
    assert result == Agreement(mass_matrix=True, forcing=True)
    assert bool(result)
    assert derive_with_mechanics() is mech                     # built once per process


@pytest.fixture(scope="module")
def numeric(mech):
    """The mechanics' M and f as NumPy functions of (q, dq, tau, parameters): built once."""
    sym = derive()
    args = [*mech.q, *mech.dq, *mech.tau, *(sym.params[k] for k in PARAMETER_NAMES)]
    return (sp.lambdify(args, mech.mass_matrix, "numpy"),
            sp.lambdify(args, mech.forcing, "numpy"))


@SETTINGS
@given(arm=arms(), q=joints, dq=rates, tau=torques)
def test_mechanics_numbers_are_the_arm_numbers(numeric, arm, q, dq, tau):
    """The mechanics' M and f, evaluated, are TwoLinkArm's M and tau - C q' - N; solving
    M q'' = f is its forward dynamics."""
    mass, forcing = numeric
    values = [*q, *dq, *tau, *arm.params]
    M, f = np.asarray(mass(*values), dtype=float), np.asarray(forcing(*values), float).ravel()
    np.testing.assert_allclose(M, arm.M(q), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f, tau - arm.C(q, dq) @ dq - arm.N(q), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(np.linalg.solve(M, f), arm.forward_dynamics(q, dq, tau),
                               rtol=1e-8, atol=1e-8)


def _skew_rotation(sym):
    """A matrix S with S q' = 0 for every q': adding it to C keeps C q' (and the equations of
    motion) but breaks the Christoffel form."""
    dq1, dq2 = sym.dq
    return sp.ImmutableMatrix([[dq2, -dq1], [0, 0]]) * sp.sin(sym.q[1])


@pytest.mark.parametrize("change, expected", [
    (lambda s: replace(s, M=s.M + sp.ImmutableMatrix([[0, 0], [0, s.params["I2"]]])),
     Agreement(mass_matrix=False, forcing=True)),            # I2 counted twice in m22
    (lambda s: replace(s, N=2 * s.N), Agreement(mass_matrix=True, forcing=False)),
    (lambda s: replace(s, C=s.C.T), Agreement(mass_matrix=True, forcing=False)),
    (lambda s: replace(s, C=s.C.subs(s.params["l1"], s.params["l2"])),
     Agreement(mass_matrix=True, forcing=False)),
    (lambda s: replace(s, N=s.N.subs(sp.cos(s.q[0] + s.q[1]), sp.cos(s.q[0] - s.q[1]))),
     Agreement(mass_matrix=True, forcing=False)),
    (lambda s: replace(s, C=s.C + _skew_rotation(s)), Agreement(mass_matrix=True, forcing=True)),
], ids=["m22 with 2 I2", "gravity doubled", "C transposed", "C with l2 for l1",
        "N with q1 - q2", "C + S with S dq = 0"])
def test_a_wrong_derivation_is_found(mech, change, expected):
    """Each wrong model fails the part it breaks. A C that differs by a matrix S with S q' = 0
    agrees: the equations of motion only hold C q', which is why the notebook checks the
    Christoffel form's skew-symmetry (Mdot - 2C) separately."""
    sym = change(derive())
    assert mech.agreement(sym) == expected
    assert bool(mech.agreement(sym)) is all(expected)


def test_numbers_for_the_parameters_are_refused(mech):
    """A model with numbers substituted would differ from the symbols everywhere: refused,
    not reported as a wrong derivation."""
    with pytest.raises(ControlInputError, match=r"numbers in their place \(derive\(\)\.subs"
                                                r"\(arm\)\)\. Compare derive\(\) itself"):
        mech.agreement(derive().subs(TwoLinkArm()))
    # numbers in M alone (N still in the parameters) is a wrong M, found as such, not refused
    sym = derive()
    assert mech.agreement(replace(sym, M=sym.subs(TwoLinkArm()).M)) == Agreement(
        mass_matrix=False, forcing=True)


def test_differences_show_what_differs(mech):
    sym = derive()
    same = mech.differences(sym)
    assert same["mass_matrix"] == sp.zeros(2, 2) and same["forcing"] == sp.zeros(2, 1)
    doubled = mech.differences(replace(sym, N=2 * sym.N))
    assert doubled["mass_matrix"] == sp.zeros(2, 2)
    assert [sp.simplify(d - n) for d, n in zip(doubled["forcing"], sym.N, strict=True)] == [0, 0]
    with pytest.raises(ControlInputError, match="SymbolicModel of ctrlnb.arm.derive"):
        mech.differences(sym.M)


def test_agreement_is_false_when_either_part_is():
    assert [bool(Agreement(*pair)) for pair in
            [(True, True), (True, False), (False, True), (False, False)]] == [
        True, False, False, False]


def test_agreement_refuses_what_is_not_a_model(mech):
    with pytest.raises(ControlInputError, match=r"SymbolicModel of ctrlnb.arm.derive\(\).*got "
                                                r"ImmutableDenseMatrix.*agreement\(derive\(\)\)"):
        mech.agreement(derive().M)
    with pytest.raises(ArgumentError, match="There is no argument 'model'; did you mean sym="):
        mech.agreement(model=derive())


def test_agreement_needs_the_same_joint_symbols(mech):
    sym = derive()
    other = replace(sym, q=sp.symbols("theta1 theta2", real=True))
    with pytest.raises(ControlInputError, match=r"same joint symbols.*q = \(q1, q2\).*theta1"):
        mech.agreement(other)
    rates = replace(sym, dq=sp.symbols("w1 w2", real=True))       # the same q, other rates
    with pytest.raises(ControlInputError, match=r"same joint symbols.*the SymbolicModel has "
                                                r"q = \(q1, q2\) and dq = \(w1, w2\)"):
        mech.agreement(rates)


def test_agreement_needs_the_arms_shapes(mech):
    sym = derive()
    with pytest.raises(ControlInputError, match=r"C \(2 x 2\).*N is 1 x 2, not 2 x 1.*derive"):
        mech.agreement(replace(sym, N=sym.N.T))
    with pytest.raises(ControlInputError, match=r"M is 1 x 1, not 2 x 2, C is 2 x 1, not 2 x 2"):
        mech.agreement(replace(sym, M=sp.ImmutableMatrix([1]), C=sym.N))


def test_the_models_share_only_symbols(mech):
    """The mechanics' equations are in derive()'s symbols and nothing else (no function of
    time is left behind by the substitution)."""
    sym = derive()
    allowed = set(sym.q) | set(sym.dq) | set(mech.tau) | set(sym.params.values())
    assert mech.mass_matrix.free_symbols <= allowed
    assert mech.forcing.free_symbols <= allowed
    assert not mech.forcing.atoms(sp.Function) - mech.forcing.atoms(sp.sin, sp.cos)
    assert mech.mass_matrix.is_symmetric()
    assert math.isfinite(mech.seconds) and mech.seconds > 0
