"""Reference signals, their exosystems, stacking and saturation (ctrlnb.references)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from ctrlnb import ControlInputError, Sinusoid, Step, saturate, stack
from ctrlnb.references import ReferenceSum

HYP = settings(max_examples=50, derandomize=True, deadline=None)
finite = st.floats(-5, 5, allow_nan=False)
omegas = st.floats(0, 5, allow_nan=False)


def exo_value(ref, t):
    S, w0, L = ref.exosystem()
    return L @ expm(S * t) @ w0


def test_step_values_and_shapes():
    r = Step(4.0)
    assert r(0.3) == 4.0 and isinstance(r(0.3), float)
    t = np.linspace(0, 1, 7)
    assert r(t).shape == (7,)
    assert r.state(t, 2).shape == (7, 2)
    np.testing.assert_array_equal(r.state(t, 2), np.column_stack([np.full(7, 4.0), np.zeros(7)]))
    assert r.derivative(t, 2).shape == (7,)


def test_sinusoid_notes_x_des():
    # the notes' x_des = [sin(w t), w cos(w t)] with w = 2
    r = Sinusoid(omega=2.0)
    t = np.linspace(0, 3, 11)
    np.testing.assert_allclose(r.state(t, 2), np.column_stack([np.sin(2 * t), 2 * np.cos(2 * t)]),
                               atol=1e-14)
    assert r.state(0.5, 3).shape == (3,)


@HYP
@given(a=finite, w=omegas, p=finite, t=st.floats(0, 10), k=st.integers(0, 4))
def test_sinusoid_derivative_matches_closed_form(a, w, p, t, k):
    r = Sinusoid(a, w, p)
    # d^k/dt^k sin = omega^k sin(. + k pi/2); check k = 1 against cos explicitly
    assert r.derivative(t, k) == pytest.approx(a * w ** k * np.sin(w * t + p + k * np.pi / 2),
                                               abs=1e-9)
    assert r.diff(k)(t) == pytest.approx(r.derivative(t, k), abs=1e-9)
    assert r.derivative(t, 1) == pytest.approx(a * w * np.cos(w * t + p), abs=1e-9)


def test_derivative_by_finite_differences():
    r = Sinusoid(1.5, 2.0, 0.3) + Step(1.0)
    t, h = 0.7, 1e-6
    assert (r(t + h) - r(t - h)) / (2 * h) == pytest.approx(r.derivative(t), rel=1e-7)


@HYP
@given(a=finite, w=omegas, p=finite, level=finite, t=st.floats(0, 10))
def test_exosystem_reproduces_the_signal(a, w, p, level, t):
    for ref in (Step(level), Sinusoid(a, w, p), Step(level) + Sinusoid(a, w, p)):
        np.testing.assert_allclose(exo_value(ref, t), [ref(t)], atol=1e-9)
        S, w0, L = ref.exosystem()
        # derivatives are L S^k expm(S t) w0
        np.testing.assert_allclose(L @ S @ expm(S * t) @ w0, [ref.derivative(t)], atol=1e-8)


def test_arithmetic_of_references():
    r = Sinusoid(omega=2.0)
    u_ss = r.diff(2) + 2 * r.diff() + 3 * r          # the notes' actuator feed-forward
    t = np.linspace(0, 2, 9)
    expected = -4 * np.sin(2 * t) + 4 * np.cos(2 * t) + 3 * np.sin(2 * t)
    np.testing.assert_allclose(u_ss(t), expected, atol=1e-12)
    assert isinstance(u_ss, ReferenceSum)
    np.testing.assert_allclose((r - 1.0)(t), np.sin(2 * t) - 1, atol=1e-14)
    np.testing.assert_allclose((1.0 - r)(t), 1 - np.sin(2 * t), atol=1e-14)
    np.testing.assert_allclose((-r)(t), -np.sin(2 * t), atol=1e-14)
    assert sum([Step(1.0), Step(2.0)])(0.0) == 3.0
    np.testing.assert_allclose(exo_value(u_ss, 0.9), [u_ss(0.9)], atol=1e-12)


def test_stack_values_and_exosystem():
    r = Sinusoid(omega=2.0)
    x_des = stack(0, r, r.diff(), 2.5)
    t = np.linspace(0, 2, 5)
    vals = x_des(t)
    assert vals.shape == (5, 4) and x_des(0.1).shape == (4,)
    np.testing.assert_allclose(vals[:, 1:3], r.state(t, 2), atol=1e-14)
    np.testing.assert_allclose(vals[:, 3], 2.5)
    S, w0, L = x_des.exosystem()
    for tk in t:
        np.testing.assert_allclose(L @ expm(S * tk) @ w0, x_des(tk), atol=1e-12)


def test_stack_of_constants_only():
    S, w0, L = stack(1.0, 2.0).exosystem()
    np.testing.assert_allclose(L @ expm(S * 3.0) @ w0, [1.0, 2.0])
    S, w0, L = stack(0.0, 0.0).exosystem()
    assert S.shape == (0, 0) and L.shape == (2, 0)


@HYP
@given(u=st.lists(st.floats(-100, 100), min_size=1, max_size=8), limit=st.floats(0.1, 50))
def test_saturate_equals_the_notes_formula(u, limit):
    u = np.array(u)
    np.testing.assert_allclose(saturate(u, limit), np.sign(u) * np.minimum(np.abs(u), limit))


def test_saturate_scalar():
    assert saturate(25.0, 10) == 10.0 and saturate(-25.0, 10) == -10.0


@pytest.mark.parametrize("make, match", [
    (lambda: Sinusoid(omega=-1.0), "omega"),
    (lambda: Step("high"), "level must be a number"),
    (lambda: Step(np.inf), "finite"),
    (lambda: Sinusoid(amplitude=np.nan), "amplitude"),
    (lambda: Step(1.0).state(0.0, 0), "n"),
    (lambda: Step(1.0).derivative(0.0, -1), "order"),
    (lambda: saturate([1.0], 0), "limit"),
    (lambda: saturate([1.0], -3), "limit"),
    (lambda: stack(0, "x"), "component 1"),
    (lambda: stack(), "at least one"),
])
def test_bad_inputs(make, match):
    with pytest.raises(ControlInputError, match=match):
        make()


def test_division_by_a_number_scales_like_multiplication():
    r = Step(1.0) + Sinusoid(omega=2.0)
    half = r / 2
    assert isinstance(Step(1) / 2, Step) and (Step(1) / np.float64(4)).level == 0.25
    np.testing.assert_allclose(half(np.linspace(0, 3, 7)), 0.5 * r(np.linspace(0, 3, 7)))
    with pytest.raises(ControlInputError, match="cannot be divided by zero"):
        Step(1.0) / 0
    with pytest.raises(TypeError):                      # r / "2" is not a number: Python says so
        Step(1.0) / "2"


def test_a_number_beyond_floating_point_is_a_clear_error():
    for make in (lambda: 10 ** 400 * Step(1.0), lambda: Step(1.0) / 10 ** 400,
                 lambda: Step(10 ** 400), lambda: Sinusoid(omega=10 ** 400)):
        with pytest.raises(ControlInputError, match="too large for floating point"):
            make()


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

def test_a_number_plus_a_reference_adds_the_number():
    # 2 + r is a set point plus a sinusoid, as r + 2 is; only 0 + r (sum's start) is r
    r = Sinusoid(omega=2.0)
    t = np.linspace(0, 2, 5)
    np.testing.assert_allclose((2.0 + r)(t), 2.0 + np.sin(2 * t), atol=1e-14)
    np.testing.assert_allclose((2.0 + r)(t), (r + 2.0)(t), atol=1e-14)
    assert (0 + r) is r


def test_a_derivative_beyond_floating_point_is_refused_with_the_omega_that_works():
    # an audit: Sinusoid(1, 1e300).derivative(1.0, 3) raised Python's OverflowError from
    # omega ** 3; the error says which omega keeps that derivative finite
    import warnings

    r = Sinusoid(1, 1e300)
    for call in (lambda: r.derivative(1.0, 3), lambda: r.diff(3)):
        with pytest.raises(ControlInputError, match=r"r''' has the amplitude \|amplitude\| "
                           r"omega\^3 = 1 x \(1e\+300\)\^3, about 1e900, beyond floating point.*"
                           r"finite for omega up to about 5\.64e\+102 rad/s"):
            call()
    with pytest.raises(ControlInputError, match=r"order=2\): r'' has .* up to about 1\.34e\+154"):
        r.state([0.0, 1.0], 4)                            # the first derivative that overflows
    limit = (np.finfo(float).max / 2.0) ** (1 / 3)       # just inside the range it names
    assert np.isfinite(Sinusoid(2.0, limit).derivative(0.0, 3))
    with pytest.raises(ControlInputError, match="about 1.22 rad/s"):
        Sinusoid(1e308, 2.0).derivative(0.0, 3)          # the amplitude alone is close
    with warnings.catch_warnings():
        warnings.simplefilter("error")                    # no numpy overflow on the way
        with pytest.raises(ControlInputError, match="omega t overflows floating point"):
            r(1e10)
        # a tiny amplitude keeps a derivative finite although omega ** 2 alone overflows
        assert Sinusoid(1e-300, 1e200).derivative(0.0, 2) == pytest.approx(
            1e100 * np.sin(np.pi))
    assert r.derivative(0.0, 1) == 1e300 and Sinusoid(3.0, 2.0).diff(2).amplitude == 12.0


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_a_sum_differentiated_to_any_order_is_the_sum_of_the_terms_derivatives(order):
    r = Step(1.5) + Sinusoid(2.0, 3.0, 0.4) - 0.5 * Sinusoid(1.0, 0.5)
    t = np.linspace(0, 4, 9)
    expected = ((1.5 if order == 0 else 0.0)
                + 2.0 * 3.0 ** order * np.sin(3.0 * t + 0.4 + order * np.pi / 2)
                - 0.5 * 0.5 ** order * np.sin(0.5 * t + order * np.pi / 2))
    np.testing.assert_allclose(r.diff(order)(t), expected, atol=1e-12)
    np.testing.assert_allclose(r.derivative(t, order), expected, atol=1e-12)



@pytest.mark.parametrize("call", [lambda t: Step(1.0)(t), lambda t: Sinusoid().derivative(t, 2),
                                  lambda t: Sinusoid().state(t, 2), lambda t: stack(1.0)(t)])
@pytest.mark.parametrize("t", [np.nan, [0.0, np.inf]])
def test_a_time_that_is_not_finite_is_refused(call, t):
    # a Step would otherwise say it is 1.0 at t = NaN
    with pytest.raises(ControlInputError, match="t contains NaN or infinite times"):
        call(t)
