"""Calls with a misspelt keyword, a missing or an extra argument, or a python-control system
where matrices belong: an ArgumentError (a TypeError and a ControlInputError) that says what to
write, from every public function (ctrlnb._calls.explains_bad_calls)."""

from __future__ import annotations

import importlib
import inspect

import control as ct
import numpy as np
import pytest

import ctrlnb
from ctrlnb import ArgumentError, ControlInputError, examples, symbolic
from ctrlnb.antiwindup import simulate_antiwindup
from ctrlnb.arm import TwoLinkArm, computed_torque
from ctrlnb.frequency import sinusoid_error

A, B = examples.spring_mass_damper()
K = np.array([[3.0, 3.0]])
T = np.linspace(0.0, 1.0, 11)

#: Public functions that need no wrapper: they take **kwargs (Python's message is all there
#: is to say), or they take no arguments at all (handout_mode, derivation_time).
UNWRAPPED = {"plot_poles", "draw_arm", "handout_mode",
             "derivation_time"}

#: Every module with public functions (its __all__); a new module goes here.
MODULES = ["ctrlnb", "ctrlnb.antiwindup", "ctrlnb.controllability", "ctrlnb.discrete",
           "ctrlnb.energy", "ctrlnb.examples", "ctrlnb.explorers", "ctrlnb.frequency",
           "ctrlnb.placement", "ctrlnb.plotting", "ctrlnb.references", "ctrlnb.simulate",
           "ctrlnb.symbolic", "ctrlnb.tracking", "ctrlnb.widgets", "ctrlnb.arm",
           "ctrlnb.arm.controllers", "ctrlnb.arm.model", "ctrlnb.arm.plotting",
           "ctrlnb.arm.references", "ctrlnb.arm.simulation"]


def test_every_module_with_public_functions_is_listed():
    import pkgutil

    listed = set(MODULES)
    for info in pkgutil.walk_packages(ctrlnb.__path__, "ctrlnb."):
        if info.name.rsplit(".", 1)[-1].startswith("_") or ".handouts" in info.name \
                or ".tools" in info.name or info.name.startswith("ctrlnb.explorers."):
            continue        # private; build tools; the explorers' explorer(**overrides)
        module = importlib.import_module(info.name)
        if any(inspect.isfunction(getattr(module, n)) for n in getattr(module, "__all__", [])):
            assert info.name in listed, f"{info.name} has public functions: add it to MODULES"


def test_warnings_go_through_ctrlnb_errors_warn():
    from pathlib import Path

    root = Path(ctrlnb.__file__).parent
    raw = [str(f.relative_to(root)) for f in root.rglob("*.py")
           if f.name != "errors.py" and "warnings.warn(" in f.read_text(encoding="utf-8")]
    assert not raw, f"use ctrlnb.errors.warn (it points at the caller's line) in {raw}"


def _public_functions():
    found = {}
    for name in MODULES:
        module = importlib.import_module(name)
        for attr in module.__all__:
            obj = getattr(module, attr)
            if inspect.isfunction(obj):
                found[f"{obj.__module__}.{obj.__name__}"] = obj
    return sorted(found.items())


@pytest.mark.parametrize(("name", "func"), _public_functions())
def test_every_public_function_explains_a_bad_call(name, func):
    if func.__name__ in UNWRAPPED:
        return
    assert hasattr(func, "__wrapped__"), f"{name} lacks @explains_bad_calls"
    assert "__tracebackhide__" in func.__code__.co_varnames     # no extra frame in IPython
    assert inspect.signature(func) == inspect.signature(func.__wrapped__)
    assert func.__doc__ == func.__wrapped__.__doc__
    with pytest.raises(ArgumentError, match=rf"{func.__name__}\(\): There is no argument "
                                            r"'no_such_argument'\. .*The call is "):
        func(no_such_argument=1)


@pytest.mark.parametrize(("call", "message"), [
    (lambda: ctrlnb.simulate_feedback(A, B, K, [0, 0], T, x_des=[1, 0]),
     r"There is no argument 'x_des'; did you mean x_ref=\? The call is simulate_feedback\(A, "
     r"B, K, x0, t, x_ref=None"),
    (lambda: ctrlnb.simulate_feedback(A, B, K, [0, 0], T, xref=[1, 0]), "did you mean x_ref="),
    (lambda: ctrlnb.steady_state_error(A, B, K, xdes=[1, 0]),
     r"There is no argument 'xdes'; did you mean x_des=\? x_des is missing: the 3 values "
     r"given in order were taken as A, B, K\."),
    (lambda: computed_torque(TwoLinkArm(), kp=64, kd=16),
     r"did you mean Kp=\? There is no argument 'kd'; did you mean Kd=\? Kp and Kd are "
     r"missing: the value given in order was taken as model\."),
    (lambda: TwoLinkArm.uniform_rods(mass1=1.5), r"uniform_rods\(\): There is no argument "
     r"'mass1'; did you mean m1=\? The call is TwoLinkArm.uniform_rods\(m1=1.0"),
    (lambda: examples.spring_mass_damper(mass=2), r"did you mean m=\? The call is "
     r"spring_mass_damper\(k=3.0, c=2.0, \*, m=1.0\)\."),
    (lambda: sinusoid_error(A, B, K, 3.0), r"omega is missing: the 4 values given in order "
     r"were taken as A, B, K, x_ref\. The call is sinusoid_error\(A, B, K, x_ref, omega, \*"),
    (lambda: ctrlnb.steady_state_error(A, B, K, [1, 0], x_des=[1, 0]),  # given twice
     r"x_des was given twice: as value 4 in order and as x_des=; give it once\. The call is "),
    (lambda: TwoLinkArm().with_payload(1, mass=2), r"mass was given twice: as value 1 in order"),
    (lambda: ctrlnb.acker(A, B, [-1, -2], [0]),
     r"It takes at most 3 values in order \(A, B, poles\); got 4\."),
    (lambda: ctrlnb.ctrb(ct.ss(A, B, np.eye(2), 0)), r"B is missing: .* A python-control "
     r"system was given: pass its matrices instead, e\.g\. ctrb\(sys\.A, sys\.B\)\."),
    (lambda: ctrlnb.acker(ct.ss(A, B, np.eye(2), 0), [-2, -3]),
     r"e\.g\. acker\(sys\.A, sys\.B, poles\)\."),
    (lambda: simulate_antiwindup(A, B, K, [0, 0], T, limt=1),          # keyword-only, missing
     r"did you mean limit=\? limit is missing: the 5 values given in order were taken as A, "
     r"B, K, x0, t\. The call is simulate_antiwindup\(A, B, K, x0, t, \*, limit, x_ref=None"),
    (lambda: ctrlnb.stack(1.0, bad=2), r"The call is stack\(\*components\)\.$"),
    (lambda: ctrlnb.Step(level=1, lvl=2), r"There is no argument 'lvl'\. The call is "),  # given
    (lambda: TwoLinkArm().with_payload(1, 2), r"It takes at most 1 value in order \(mass\); "
     r"got 2\. The call is TwoLinkArm\.with_payload\(mass\)\."),
    (lambda: ctrlnb.Slider("k", 0.0, 1.0, 0.5, mark=(0.2,)),           # the controls' dataclasses
     r"Slider\(\): There is no argument 'mark'; did you mean marks=\?"),
    (lambda: ctrlnb.Toggle("on", True, desc="x"), r"did you mean description=\?"),
    (lambda: ctrlnb.Choice("c", ["a", "b"], valu="a"), r"did you mean value=\?"),
    (lambda: symbolic.companion_plant([6, 11, 6]),   # a list for values taken one by one
     r"a1 is missing: .* If \[6, 11, 6\] are the values of a0, a1, \.\.\., pass them one by "
     r"one: companion_plant\(6, 11, 6\), or companion_plant\(\*values\) for a list named "
     r"values\. The call is companion_plant\(a0, a1, \*higher\)\.$"),
    (lambda: ctrlnb.steady_state_error([1, 2, 3, 4]),  # not where the values are one by one
     r"B, K and x_des are missing: the value given in order was taken as A\. The call is "),
    (lambda: symbolic.companion_plant([6, 11]),       # as many values as it requires: the hint
     r"If \[6, 11\] are the values of a0, a1, \.\.\., pass them one by one: "
     r"companion_plant\(6, 11\)"),
    (lambda: symbolic.companion_plant([True, False]),  # switches are not values: no hint
     r"a1 is missing: the value given in order was taken as a0\. The call is "
     r"companion_plant\(a0, a1, \*higher\)\.$"),
    (lambda: ctrlnb.simulate_nonlinear(lambda t, x: -x, [1.0], T, metod="RK23"),  # text default
     r"did you mean method=\? The call is simulate_nonlinear\(.*method='RK45'"),
    (lambda: ctrlnb.ctrb(A=ct.ss(A, B, np.eye(2), 0)),                 # a system by keyword
     r"B is missing\. A python-control system was given: pass its matrices instead, e\.g\. "
     r"ctrb\(sys\.A, sys\.B\)\."),
    (lambda: simulate_antiwindup(A, B, K, [0, 0], T, x_ref=[1, 0]),  # keyword-only, left out
     r"limit is missing: the 5 values given in order were taken as A, B, K, x0, t\. The call is "
     r"simulate_antiwindup\(A, B, K, x0, t, \*, limit, "),
])
def test_a_bad_call_says_what_to_write(call, message):
    with pytest.raises(ArgumentError, match=message) as info:
        call()
    assert isinstance(info.value, TypeError) and isinstance(info.value, ControlInputError)


def test_a_right_call_goes_through_unchanged():
    np.testing.assert_allclose(ctrlnb.acker(A, B, poles=[-2, -3]), K)
    np.testing.assert_allclose(ctrlnb.steady_state_error(A, B, K, x_des=[4, 0]), [-2, 0])
    arm = TwoLinkArm.uniform_rods(m1=1.5, m2=1.0, l1=0.8, l2=0.6)
    assert arm.lc1 == pytest.approx(0.4) and arm.with_payload(0) is arm


def test_a_python_control_system_for_a_matrix_names_the_matrix_to_take():
    sys = ct.ss(A, B, np.eye(2), 0, name="smd")
    with pytest.raises(ControlInputError, match=r"A must be a matrix of numbers; got a "
                       r"python-control system \(StateSpace 'smd'\)\. Pass its matrix "
                       r"instead: A = sys\.A"):
        ctrlnb.acker(sys, B, [-2, -3])
    with pytest.raises(ControlInputError, match=r"B = sys\.B"):
        ctrlnb.acker(A, sys, [-2, -3])
    with pytest.raises(ControlInputError, match=r"TransferFunction .* ct\.ss\(G\) first"):
        ctrlnb.simulate_lti(ct.tf([1], [1, 2]), B, [0, 0], T)


def test_only_a_discrete_time_system_is_pointed_to_is_stable_discrete():
    with pytest.raises(ControlInputError, match=r"It is a discrete-time system \(dt = 0\.1\): its "
                       r"stability is ctrlnb\.is_stable_discrete\(sys\.A\)"):
        ctrlnb.acker(ct.ss(A, B, np.eye(2), 0, 0.1), B, [-2, -3])
    with pytest.raises(ControlInputError, match=r"A = sys\.A") as info:   # dt = 0: continuous
        ctrlnb.acker(ct.ss(A, B, np.eye(2), 0), B, [-2, -3])
    assert "discrete" not in str(info.value)


@pytest.mark.parametrize(("func", "test"), [(ctrlnb.is_stable, r"np\.all\(np\.real\(p\) < 0\)"),
                                             (ctrlnb.is_stable_discrete,
                                              r"np\.all\(np\.abs\(p\) < 1\)")])
def test_eigenvalues_given_for_the_matrix_are_explained(func, test):
    with pytest.raises(ControlInputError, match=rf"{func.__name__}\(A\) takes the matrix, e\.g\. "
                       rf"A - B @ K, not its eigenvalues; got a flat list of numbers, "
                       rf"\[0\.5, 0\.6\]\. To test eigenvalues p yourself: {test}\."):
        func([0.5, 0.6])
    with pytest.raises(ControlInputError, match=r"must be square \(n x n\); got shape "
                       r"\(1, 3\)\.$"):
        func([[1, 2, 3]])


def test_spring_mass_damper_takes_the_mass():
    A2, B2 = examples.spring_mass_damper(5, 1, m=2)
    np.testing.assert_allclose(A2, [[0, 1], [-2.5, -0.5]])
    np.testing.assert_allclose(B2, [[0], [0.5]])
    # m x'' + c x' + k x = u with poles -1 +- 2j: (k + K1)/m = 5, (c + K2)/m = 2 -> K = [5, 3]
    np.testing.assert_allclose(ctrlnb.acker(A2, B2, [-1 + 2j, -1 - 2j]), [[5, 3]], atol=1e-12)
    for bad in (0, -1, np.nan, "2"):
        with pytest.raises(ControlInputError, match="m"):
            examples.spring_mass_damper(m=bad)


def test_warnings_point_at_the_callers_line_not_inside_ctrlnb():
    import warnings

    from ctrlnb import IllConditionedWarning

    A1, B1 = np.diag([-1.0, -1.0 - 1e-9]), np.ones((2, 1))   # M_A nearly singular
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        ctrlnb.acker(A1, B1, [-2, -3])                # wrapper, acker, its helpers: then here
    assert seen and {w.category for w in seen} == {IllConditionedWarning}
    assert {w.filename for w in seen} == {__file__}


def test_the_warnings_and_errors_are_of_the_documented_kinds():
    from ctrlnb import HandoutSizeWarning, IllConditionedWarning, NotControllableError

    # a UserWarning filter ("ignore", UserWarning) silences them too
    assert issubclass(IllConditionedWarning, UserWarning)
    assert issubclass(HandoutSizeWarning, UserWarning)
    assert NotControllableError("not controllable").modes.shape == (0,)     # default: no modes
