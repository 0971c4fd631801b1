"""Bad input at the public boundary: a ControlInputError that names the argument and says what
to give, never a raw TypeError/ValueError from numpy or scipy, a solver's cryptic message, or a
silently wrong answer (cases from an adversarial review of the public API)."""

from __future__ import annotations

import warnings

import control as ct
import numpy as np
import pytest
import sympy as sp

import ctrlnb
from ctrlnb import examples, symbolic
from ctrlnb.antiwindup import response_metrics, simulate_antiwindup
from ctrlnb.arm import (
    Hold,
    JointSinusoid,
    Quintic,
    TwoLinkArm,
    compare_under_payload,
    computed_torque,
    computed_torque_law,
    passivity_based_law,
    routh_column,
    simulate,
    slotine_li_law,
    table_markdown,
)
from ctrlnb.arm.controllers import Controller
from ctrlnb.discrete import c2d
from ctrlnb.energy import gramian, minimum_energy, minimum_energy_control, steer_discrete
from ctrlnb.errors import ControlInputError
from ctrlnb.explorers import UnknownControlError, fitted_text, get, start_values
from ctrlnb.frequency import error_transfer_function, fit_sinusoid
from ctrlnb.handouts.build import HandoutBuildError, build_handouts
from ctrlnb.placement import acker, place
from ctrlnb.plotting import eigenvalue_title, format_eigenvalue
from ctrlnb.references import Sinusoid, Step, saturate, stack
from ctrlnb.simulate import simulate_feedback, simulate_lti, simulate_nonlinear
from ctrlnb.tracking import augment_integrator
from ctrlnb.widgets import Choice, Explorer, Slider, Toggle, slider_moves, sweep, time_redraw

ARM = TwoLinkArm()
CT = computed_torque(ARM, 100, 20)
Z = np.zeros(2)
_MCN = (ARM.M(Z), ARM.C(Z, Z), ARM.N(Z))
G = ct.tf([1], [1, 2, 3])
SYS = ct.ss([[0, 1], [-3, -2]], [[0], [1]], [[1, 0]], 0)
T = np.linspace(0.0, 1.0, 11)
SMD = ([[0.0, 1.0], [-3.0, -2.0]], [0.0, 1.0])
DI = ([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0])
SMD_EXACT = ([[0, 1], [-3, -2]], [0, 1])               # integers: exact sympy results


def _explorer(**kwargs):
    return Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
                    [Slider("k", 0.0, 1.0, 0.5)], **kwargs)


CASES = {
    "simulate_lti u text": (lambda: simulate_lti(*DI, [0, 0], T, u="abc"),
                            r"u must be None, a number, an array of samples"),
    "simulate_lti u list of references": (lambda: simulate_lti(*DI, [0, 0], T, u=[Step(1.0)]),
                                          r"stack\(\.\.\.\)"),
    "simulate_nonlinear atol": (lambda: simulate_nonlinear(lambda t, x: -x, [1.0], T, atol=-1),
                                r"atol .* finite, positive"),
    "simulate_nonlinear rtol": (lambda: simulate_nonlinear(lambda t, x: -x, [1.0], T, rtol="x"),
                                r"rtol .* must be a number"),
    "simulate_nonlinear method list": (
        lambda: simulate_nonlinear(lambda t, x: -x, [1.0], T, method=["RK45"]), "method must be"),
    "simulate_nonlinear f gives inf": (
        lambda: simulate_nonlinear(lambda t, x: np.full_like(x, np.inf), [1.0], T),
        "returned NaN or infinite"),
    "simulate_feedback u_ff None": (
        lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T, u_ff=lambda t: None),
        r"u_ff\(t\) returned None \(no numbers\) at t = 0; it must return 1 number"),
    "simulate_feedback atol": (lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T, atol=0),
                               r"atol .* finite, positive"),
    "response_metrics target": (lambda: response_metrics(T, T, None), "target .* number"),
    "response_metrics decreasing t": (lambda: response_metrics(T[::-1], T, 1.0),
                                      "strictly increasing"),
    "steer_discrete steps nan": (lambda: steer_discrete(*DI, [0, 0], [1, 0], steps=np.nan),
                                 "steps must be a whole number"),
    "steer_discrete steps list": (lambda: steer_discrete(*DI, [0, 0], [1, 0], steps=[2]),
                                  "steps must be a whole number"),
    "minimum_energy_control t nan": (
        lambda: minimum_energy_control(*DI, [1, 0], [0, 0], 1.0, t=[0, np.nan, 1]),
        "t contains NaN"),
    "c2d overflow": (lambda: c2d([[1.0]], [1.0], 1e6), "dt = 1e.06 is too long"),
    "gramian overflow": (lambda: gramian([[1.0]], [1.0], 1e4), "T = 10000 is too long"),
    "spring_mass_damper text": (lambda: examples.spring_mass_damper("a"), "k .* must be a number"),
    "eigenvalue_title text": (lambda: eigenvalue_title("ab"), "poles must be numbers"),
    "eigenvalue_title None": (lambda: eigenvalue_title(None), "poles must be numbers"),
    "error_transfer_function name": (
        lambda: error_transfer_function(*SMD, [[3, 3]], np.eye(2), name=5),
        "name must be a non-empty string"),
    "saturate None": (lambda: saturate(None, 1.0), "u must be a number"),
    "augment_integrator negative index": (lambda: augment_integrator(*SMD, C=-1),
                                          r"in 0\.\.1"),
    "augment_integrator float": (lambda: augment_integrator(*SMD, C=1.0),
                                 r"state index .* or an output row"),
    "arm limit text": (lambda: computed_torque(ARM, 10, 5, limit="a"),
                       "limit .* must be a number; got the text 'a'"),
    "arm limit number as text": (lambda: computed_torque(ARM, 10, 5, limit="10"),
                                 "got the text '10'. Write the number without quotes"),
    "arm mass as text": (lambda: TwoLinkArm(m1="2"), "TwoLinkArm: m1 must be a number; got the "
                         "text '2'"),
    "A as text": (lambda: acker([["0", "1"], ["0", "0"]], [0, 1], [-2, -3]),
                  "A must be a matrix of numbers"),
    "B as booleans": (lambda: acker([[0, 1], [0, 0]], [False, True], [-2, -3]),
                      "B must be a matrix of numbers"),
    "poles as booleans": (lambda: acker([[0, 1], [0, 0]], [0, 1], [True, False]),
                          "poles must be a list of numbers"),
    "poles as text": (lambda: place([[0, 1], [0, 0]], [0, 1], ["-1", "-2"]),
                      "poles must be a list of numbers"),
    "poles None": (lambda: acker([[0, 1], [0, 0]], [0, 1], None), r"poles are missing \(None\)"),
    "conjugate typed to other digits": (
        lambda: place([[0, 1], [0, 0]], [0, 1], [-1 + 1.41421j, -1 - 1.414213j]),
        r"The nearest candidate, \(-1-1.414213j\), is 3e-06 away .* poles = \[z, np.conj\(z\)"),
    "set-point level as text": (lambda: Step("1"), "level must be a number; got the text '1'"),
    "Explorer control misspelt": (
        lambda: Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
                         [Slider("kk", 0, 1, 0.5)]),
        r"takes \(k\); no parameter for \['kk'\]; no control for its required \['k'\]"),
    "x_ref NaN after the start": (
        lambda: simulate_feedback(*SMD, [[3, 3]], [0, 0], np.linspace(0, 5, 51),
                                  x_ref=lambda t: [np.nan if t > 1 else 4, 0]),
        r"x_ref\(t\) returned NaN or infinite values at t = 1.0"),
    "sinusoid_error given a signal": (
        lambda: ctrlnb.sinusoid_error(*SMD, [[3, 3]], Sinusoid(omega=2.0), 2.0),
        r"x_ref here is a matrix of coefficients \(2 row\(s\)\) on \[r, r', r'', ...\]"),
    "sinusoid_error x_ref a number for two states": (
        lambda: ctrlnb.sinusoid_error(*SMD, [[3, 3]], 1.0, 2.0),
        r"x_ref here is a matrix .* not a signal or a number: e.g. x_ref = np.eye\(2\)"),
    "plot_poles given poles first": (lambda: ctrlnb.plot_poles([-1, -2]),
                                     r"the first argument is the matplotlib axes .* "
                                     r"plot_poles\(poles=\[-1, -2\]\)"),
    "plot_response text": (lambda: ctrlnb.plot_response(np.linspace(0, 1, 5), "x", np.zeros(5)),
                           "plot_response: x must be numbers"),
    "plot_response without u": (lambda: ctrlnb.plot_response(np.linspace(0, 1, 5), np.zeros(5)),
                                r"u is missing; .* plot_response\(res\)"),
    "canonical form of an uncontrollable pair": (
        lambda: ctrlnb.controllable_canonical_form([[-1, 0], [0, -2]], [1, 0]),
        "so there is no controllable canonical form"),
    "poles mixing True with numbers": (lambda: acker([[0, 1], [0, 0]], [0, 1], [True, -3]),
                                       "poles must be a list of numbers"),
    "gain mixing True with numbers": (
        lambda: simulate_feedback([[0, 1], [0, 0]], [0, 1], [True, 3], [1, 0], T),
        "K must be a matrix of numbers .* without quotes or True/False"),
    "arm mass as a 0-d text array": (lambda: TwoLinkArm(m1=np.array("2")), "got the text '2'"),
    "u one column for two inputs": (lambda: simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0],
                                                         T, u=np.ones(T.size)),
                                    r"B has 2 inputs: give shape \(\d+, 2\)"),
    "u transposed": (lambda: simulate_lti(np.zeros((2, 2)), np.eye(2), [0, 0], T,
                                          u=np.ones((2, T.size))), r"transposed: pass u.T"),
    "gramian of a huge B": (lambda: gramian([[-1.0]], [[1e200]], 1.0),
                            "B B\\^T is too large .* Rescale the input"),
    "gramian of a huge A T": (lambda: gramian([[1e200]], [[1.0]], 1e108),
                              "beyond double precision"),
    "u samples one short": (lambda: simulate_lti([[0, 1], [0, 0]], [0, 1], [1, 0],
                                                 np.linspace(0, 5, 51), u=np.ones(50)),
                            r"u has 50 samples \(rows\) but t has 51 times"),
    "arm reference class": (lambda: simulate(ARM, CT, JointSinusoid, T, [0, 0], [0, 0]),
                            r"the class JointSinusoid, .* call it: JointSinusoid\(\)"),
    "arm gain rows say joints": (lambda: computed_torque(ARM, [[1, 2]], 10),
                                 r"expected 2 \(one per joint\)"),
    "arm M text": (lambda: ARM.M("a"), "q must be real numbers, one per joint"),
    "arm M nan stack": (lambda: ARM.M([[np.nan, 0.0], [0.0, 0.0]]), "q contains NaN"),
    "arm C mismatched stacks": (lambda: ARM.C(np.zeros((3, 2)), np.zeros((4, 2))),
                                "the stacks q and dq must have the same number of rows"),
    "arm forward_dynamics tau stack": (
        lambda: ARM.forward_dynamics(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((2, 2))),
        r"the stacks q, dq and tau must .* got q of shape \(3, 2\), dq of shape \(3, 2\) and "
        r"tau of shape \(2, 2\)"),
    "compare_under_payload list": (
        lambda: compare_under_payload(ARM, [computed_torque(ARM, 100, 20)], None, T, [0, 0],
                                      [0, 0]), r"controllers must be a dict \{label: controller\}"),
    "K rows say inputs": (lambda: simulate_feedback(*SMD, [[3, 3], [1, 1]], [0, 0], T),
                          r"expected 1 \(one per input\)"),
    "Explorer dpi": (lambda: _explorer(dpi="a"), r"dpi .* must be a number"),
    "Explorer dpi inf": (lambda: _explorer(dpi=np.inf), "dpi .* finite, positive"),
    "Explorer handout_frames": (lambda: _explorer(handout_frames=2.5), "whole number"),
    "Explorer handout_dpi": (lambda: _explorer(handout_dpi=-5), "handout_dpi .* positive"),
    "Explorer controls None": (lambda: Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
                                                None), "controls must be a list"),
    "to_html dpi": (lambda: _explorer().to_html(dpi=0), "dpi must be a finite, positive"),
    "to_html frames": (lambda: _explorer().to_html(frames=1), "at least 2"),
    "sweep points": (lambda: sweep(_explorer(), "a"), "points .* whole number"),
    "sweep setting of a slider": (lambda: sweep(_explorer(), setting={"k": 1.0}),
                                  r"'k', which is not a toggle or choice"),
    "sweep setting 0 for False": (
        lambda: sweep(Explorer(lambda k, on: {}, lambda fig: {}, lambda a, d: None,
                               [Slider("k", 0.0, 1.0, 0.5), Toggle("on")]), setting={"on": 0}),
        r"Toggle 'on'"),
    "sweep setting list": (lambda: sweep(_explorer(), setting=[True]),
                           r"setting must be a dict such as \{'integrator': True\}"),
    "slider_moves explorer": (lambda: slider_moves(3), "slider_moves needs an Explorer"),
    "switch given text": (lambda: get("04-integral-action")(integrator="False"),
                          "integrator is a switch; give True or False"),
    "arm switch given text": (lambda: get("08-two-link-tracking")(saturate="no"),
                              "saturate is a switch"),
    "slider given text": (lambda: get("02-regulator")(p1="abc"), "p1 is a slider; give a number"),
    "slider given True": (lambda: get("02-regulator")(p1=True), "p1 is a slider"),
    "slider out of range": (lambda: get("02-regulator")(p1=5.0), "Start it at a value from -8"),
    "unknown override": (lambda: get("02-regulator")(unknown=1), "unknown overrides"),
    "lecture_typo text": (lambda: examples.smd_with_integrator_and_actuator(5, lecture_typo="no"),
                          "lecture_typo is True or False"),
    "k_u text": (lambda: examples.smd_with_integrator_and_actuator("a"), "got 'a'"),
    "arm symbolic numeric text": (lambda: ARM.symbolic(numeric="no"), "numeric is True or False"),
    "symbolic s a number": (lambda: symbolic.characteristic_polynomial([[0, 1], [-3, -2]], 5),
                            "s must be a sympy Symbol"),
    "symbolic s inside A": (lambda: symbolic.characteristic_polynomial(
        [[0, 1], [-sp.Symbol("a0"), -2]], sp.Symbol("a0")), "already appears in A"),
    "symbolic acker poles None": (lambda: symbolic.acker(*DI, None), "poles must be a list"),
    "symbolic acker pole nan": (lambda: symbolic.acker(*DI, [np.nan, -1]), "finite"),
    "symbolic acker poles dict": (lambda: symbolic.acker(*DI, {1: 2, 3: 4}), "poles must be"),
    "symbolic A nan": (lambda: symbolic.acker([[np.nan, 1], [0, 0]], [0, 1], [-1, -2]),
                       "A contains NaN"),
    "companion_plant text": (lambda: symbolic.companion_plant("1+", 2), "a0 .* must be a number"),
    "companion_plant nan": (lambda: symbolic.companion_plant(np.nan, 2), "must be finite"),
    "routh_column symbol": (lambda: routh_column(sp.Symbol("s") ** 2 + 1, 5),
                            "variable as a sympy Symbol"),
    "routh_column None": (lambda: routh_column(None, sp.Symbol("s")), "got None"),
    "minimum_energy_control nearly uncontrollable": (
        lambda: minimum_energy_control([[-1, 0], [0, -1 - 1e-7]], [[1], [1]], [0, 0], [1, 0],
                                       1.0), "controllable, but over T = 1 the Gramian"),
    "steer_discrete overflow": (lambda: steer_discrete([[2.0]], [1.0], [1], [0], steps=1100),
                                "overflows"),
    "controller torque None": (lambda: CT.torque(None, Z, Z, Z, Z), "q is missing"),
    "controller torque short": (lambda: CT.torque([0], Z, Z, Z, Z), "q must have 2 entries"),
    "controller stacks": (lambda: CT.torque(np.zeros((3, 2)), np.zeros((4, 2)), Z, Z, Z),
                          "the stacks q and dq must have the same number of rows"),
    "controller z stack": (lambda: CT.torque(np.zeros((3, 2)), Z, Z, Z, Z, z=np.zeros((4, 2))),
                           r"the stacks q and z must .* or a single joint vector"),
    "controller saturate": (lambda: CT.saturate([5, 5, 5]), "tau must have 2 entries"),
    "controller limit matrix": (lambda: computed_torque(ARM, 100, 20, limit=[[5, 5], [6, 6]]),
                                "limit .* must be positive"),
    "inverse_dynamics stacks": (lambda: ARM.inverse_dynamics(np.zeros((3, 2)), np.zeros((3, 2)),
                                                             np.zeros((4, 2))),
                                r"the stacks q, dq and ddq must have the same number of rows .* "
                                r"ddq of shape \(4, 2\)"),
    "arm q0 beyond blowup": (lambda: simulate(ARM, CT, JointSinusoid(), T, [1e5, 0], [0, 0]),
                             "already at least blowup"),
    "arm given a state-space reference": (
        lambda: simulate(ARM, CT, ctrlnb.Sinusoid(0.5, 2.0), T, [0, 0], [0, 0]),
        r"Sinusoid is a state-space reference .* ctrlnb\.arm\.JointSinusoid\(amplitude"),
    "compare fractions": (lambda: compare_under_payload(ARM, {"PD": CT}, JointSinusoid(), T,
                                                        [0, 0], [0, 0], fractions=0.5),
                          "fractions must be a list"),
    "compare fractions empty": (lambda: compare_under_payload(ARM, {"PD": CT}, JointSinusoid(),
                                                              T, [0, 0], [0, 0], fractions=[]),
                                "fractions is empty"),
    "table_markdown": (lambda: table_markdown(5), "needs a list of dicts"),
    # float() reads text and True as numbers: a phase of True was 1 rad, silently
    "arm phase switch": (lambda: JointSinusoid(phase=True), "phase must be a number; got True"),
    "arm amplitude text": (lambda: JointSinusoid(amplitude="0.5"), "got the text '0.5'"),
    "arm quintic switch": (lambda: Quintic(True, [1, 1]), "q_start must be a number; got True"),
    "arm quintic t_start text": (lambda: Quintic([0, 0], [1, 1], t_start="1"),
                                 "t_start must be a number; got the text '1'"),
    "arm pair of switches": (lambda: JointSinusoid(phase=[True, 0]),
                             r"phase must be a vector of numbers .* e\.g\. \[1, 0\]\.$"),
    "arm pair too long": (lambda: JointSinusoid(phase=[1, 2, 3]),
                          r"got 3\. For example phase = \[0, 0\]\.$"),
    "canonical form of a row": (lambda: ctrlnb.controllable_canonical_form([[0, 1], [0, 0]],
                                                                           [[0, 1], [1, 0]]),
                                "needs a single input"),
    "symbolic subs": (lambda: ARM.symbolic().subs(None), "subs needs a TwoLinkArm"),
    "Choice of arrays": (lambda: Choice("K", {"slow": np.array([1, 2])}), "single item"),
    "Slider readout_format": (lambda: Slider("k", 0.0, 1.0, 0.5, readout_format="zz"),
                              "readout_format must be a format string"),
    "Slider huge range": (lambda: Slider("k", -1e308, 1e308, 0.0), "too wide"),
    "Slider tiny step": (lambda: Slider("k", 0.0, 1.0, 0.5, step=1e-300), "at least"),
    "Explorer huge dpi": (lambda: _explorer(dpi=1e6), "pixels wide"),
    "time_redraw dict": (lambda: time_redraw(_explorer(), {"k": 0.0}), "list of .*dicts"),
    "time_redraw repeats": (lambda: time_redraw(_explorer(), repeats=2.7), "whole number"),
    "fit_sinusoid t_from": (lambda: fit_sinusoid(T, np.sin(T), 1.0, t_from="a"),
                            "t_from must be a number"),
    "fit_sinusoid decreasing": (lambda: fit_sinusoid(T[::-1], np.sin(T), 1.0),
                                "strictly increasing"),
    "reference at None": (lambda: Sinusoid()(None), "t must be a time"),
    "format_eigenvalue text": (lambda: format_eigenvalue("a"), "z must be a number"),
    "eigenvalue_title digits": (lambda: eigenvalue_title([-1], digits=1.5), "whole number"),
    "complex samples of u": (lambda: simulate_lti(*DI, [0, 0], T, u=np.full(11, 1j)),
                             "u must be real"),
    "complex joint angles": (lambda: ARM.M([[1j, 0], [0, 0]]), "q must be real numbers"),
    "complex u(t)": (lambda: simulate_lti(*DI, [0, 0], T, u=lambda t: [1j]), "must be real"),
    "integer override fraction": (lambda: start_values({"n": 3}, {"n": 2.5}),
                                  "n takes whole numbers"),
    "gramian complex B": (lambda: gramian([[-1.0]], [1j], 1.0), "B must be real"),
    "minimum_energy complex x0": (lambda: minimum_energy(*DI, [1j, 0], [0, 0], 1.0),
                                  "x0 must be real"),
    "arm complex gain": (lambda: computed_torque(ARM, 1 + 1j, 10), "Kp must be real"),
    "steady_state_error complex K": (
        lambda: ctrlnb.steady_state_error(*SMD, [3 + 1j, 3], [4, 0]), "K must be real"),
    "error_transfer_function complex K": (
        lambda: error_transfer_function(*SMD, [[3 + 1j, 3]], np.eye(2)), "K must be real"),
    # ragged nested lists: numpy's "inhomogeneous shape" ValueError must not get through
    "simulate_feedback x_ref ragged": (
        lambda: simulate_feedback(*SMD, [[3, 3]], [0, 0], T, x_ref=[[4, 0], [1]]),
        r"x_ref has rows of different lengths \(\[\[4, 0\], \[1\]\]\)"),
    "simulate_feedback u_ff ragged": (
        lambda: simulate_feedback(*SMD, [[3, 3]], [0, 0], T, u_ff=[[4, 0], [1]]),
        "u_ff has rows of different lengths"),
    "simulate_feedback disturbance ragged": (
        lambda: simulate_feedback(*SMD, [[3, 3]], [0, 0], T, disturbance=[[4, 0], [1]]),
        "disturbance has rows of different lengths"),
    "simulate_antiwindup x_ref ragged": (
        lambda: ctrlnb.simulate_antiwindup(*examples.smd_with_integrator(), [[24, 23, 7]],
                                           [0, 0, 0], T, limit=10, x_ref=[[0, 4], [0]]),
        "x_ref has rows of different lengths"),
    "simulate_antiwindup disturbance ragged": (
        lambda: ctrlnb.simulate_antiwindup(*examples.smd_with_integrator(), [[24, 23, 7]],
                                           [0, 0, 0], T, limit=10, disturbance=[[0, 4], [0]]),
        "disturbance has rows of different lengths"),
    "simulate_lti u ragged": (lambda: simulate_lti(*DI, [0, 0], T, u=[[0, 1], [1]]),
                              "u has rows of different lengths"),
    "B ragged": (lambda: acker([[0, 1], [0, 0]], [[0], [1, 2]], [-1, -2]),
                 r"B has rows of different lengths .* same number of entries"),
    # a Python int beyond floating point: no raw OverflowError
    "x0 huge int": (lambda: simulate_lti(*DI, [10 ** 400, 0], T),
                    "x0 holds a number too large for floating point"),
    "t huge int": (lambda: simulate_nonlinear(lambda t, x: -x, [1.0], [0, 10 ** 400]),
                   "t holds a number too large"),
    "limit huge int": (lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T, limit=10 ** 400),
                       "limit holds a number too large"),
    "disturbance huge int": (lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T,
                                                       disturbance=10 ** 400),
                             "disturbance holds a number too large"),
    "steps huge int": (lambda: ctrlnb.simulate_discrete([[1.0]], [1.0], [0.5], [1.0], 10 ** 400),
                       "steps .* holds a number too large"),
    "c2d dt huge int": (lambda: c2d(*DI, 10 ** 400), "dt holds a number too large"),
    # from a fuzz of the public API (6000 calls): each of these was a raw error, a NaN, a hang
    # or a silently wrong answer
    "fit_sinusoid aliased": (lambda: fit_sinusoid(T, np.sin(2 * T), 2 + 20 * np.pi),
                             "too sparse for omega = 64.83.*aliasing"),
    "JointSinusoid t None": (lambda: JointSinusoid()(None), "t must be a time"),
    "JointSinusoid t text": (lambda: JointSinusoid()("1"), "t must be a time .* got str"),
    "Quintic t complex": (lambda: Quintic([0, 0], [1, 1])(1j), "t must be a time"),
    "Hold t None": (lambda: Hold([0, 0])(None), "t must be a time"),
    "Quintic duration tiny": (lambda: Quintic([0, 0], [1, 1], duration=1e-300),
                              "duration must be at least 1e-6 s"),
    "arm dq None": (lambda: ARM.forward_dynamics([0, 1], None, [0, 0]), "dq is missing"),
    "arm C dq None": (lambda: ARM.C([0, 1], None), "dq is missing"),
    "saturate None entry": (lambda: saturate([None, 1.0], 2.0), "u must be a number"),
    "eigenvalue_title None entry": (lambda: eigenvalue_title([None, -1]),
                                    "poles must be numbers"),
    "eigenvalue_title symbol": (lambda: eigenvalue_title([-1], symbol=None),
                                "symbol is the text before 'are'"),
    "matrix None entry": (lambda: acker([[0, 1], [0, None]], [0, 1], [-1, -2]),
                          "A must be a matrix of numbers"),
    "similarity D without C": (lambda: ctrlnb.similarity_transform(*SMD, np.eye(2), D=[[5]]),
                               "D was given without C"),
    "simulate_discrete steps 1e200": (
        lambda: ctrlnb.simulate_discrete([[0.5]], [[1]], [[0.1]], [1], 1e200),
        "steps .* must be at most 1,000,000; got 1e\\+200. Use fewer steps"),
    "steer_discrete steps 1e200": (lambda: steer_discrete([[0.5]], [[1]], [0], [1], steps=1e200),
                                   "steps must be at most 1,000,000"),
    "plot_response figsize zero": (lambda: ctrlnb.plot_response(
        simulate_feedback(*SMD, [3, 3], [1, 0], T), figsize=(0, 0)),
        r"plot_response: figsize must be positive"),
    "plot_response figsize text": (lambda: ctrlnb.plot_response(
        simulate_feedback(*SMD, [3, 3], [1, 0], T), figsize="big"), "figsize must be"),
    "payload fractions 0-d": (lambda: compare_under_payload(
        ARM, {"CT": CT}, JointSinusoid(), T, Z, Z, fractions=np.array(0.5)),
        "fractions must be a list"),
    "payload fractions bytes": (lambda: compare_under_payload(
        ARM, {"CT": CT}, JointSinusoid(), T, Z, Z, fractions=b"1"), "fractions must be a list"),
    "arm length huge": (lambda: TwoLinkArm.uniform_rods(l1=1e160), "beyond any arm"),
    "arm mass huge": (lambda: TwoLinkArm(m1=1e200), "m1 = 1e\\+200 \\[kg\\] is beyond"),
    "symbolic None entry": (lambda: symbolic.ctrb([[None, 1], [0, 0]], [[0], [1]]),
                            "no None or True/False"),
    "symbolic True": (lambda: symbolic.characteristic_polynomial(True), "no None or True"),
    "symbolic 3-D": (lambda: symbolic.characteristic_polynomial(np.zeros((2, 2, 2))),
                     "1D and 2D"),
    "symbolic poles 0-d": (lambda: symbolic.acker(*DI, np.array(1.0)), "poles must be a list"),
    "symbolic bytes": (lambda: symbolic.acker(DI[0], b"12", [-1, -2]), "B must be a sympy"),
    "routh_column set": (lambda: routh_column({3, 1, 2}, sp.Symbol("s")),
                         "needs a polynomial in s"),
    "explorers start_values None": (lambda: start_values(None, {}), "defaults must be a dict"),
    "explorers get list": (lambda: get(["02-regulator"]), "stem is a notebook's name"),
    "max_step on the exact path": (lambda: simulate_feedback(*SMD, [3, 3], [1, 0], T,
                                                             max_step="abc"),
                                   "max_step must be a number"),
    "antiwindup E without disturbance": (lambda: simulate_antiwindup(
        *examples.smd_with_integrator(), [[24, 23, 7]], [0, 0, 0], T, limit=1, E="abc"),
        "E must be a matrix"),
    "table_markdown digits": (lambda: table_markdown([{"a": 1.0}], digits=10 ** 20),
                              "digits .* at most 17"),
    "Controller kind": (lambda: Controller("ct", ARM, {}), "kind must be one of"),
    "Slider keyword name": (lambda: Slider("lambda", 0, 1, 0.5), "not a keyword"),
    # a python-control system is callable (its frequency response), not a signal of t
    "simulate_lti u a transfer function": (lambda: simulate_lti(*DI, [0, 0], T, u=G),
                                           r"u must be a signal .*\(TransferFunction\)"),
    "simulate_feedback x_ref a system": (lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T,
                                                                   x_ref=SYS),
                                         r"x_ref must be a signal .*\(StateSpace\)"),
    "simulate_feedback u_ff a system": (lambda: simulate_feedback(*SMD, [3, 3], [0, 0], T,
                                                                  u_ff=G), "u_ff must be a signal"),
    "simulate_feedback disturbance a system": (lambda: simulate_feedback(
        *SMD, [3, 3], [0, 0], T, disturbance=G), "disturbance must be a signal"),
    "antiwindup x_ref a system": (lambda: simulate_antiwindup(
        *examples.smd_with_integrator(), [[24, 23, 7]], [0, 0, 0], T, limit=10, x_ref=G),
        "x_ref must be a signal"),
    "simulate_nonlinear f a system": (lambda: simulate_nonlinear(SYS, [0, 0], T),
                                      r"f must be a function .*\(StateSpace\)\. .*simulate_lti"),
    "arm gain ragged": (lambda: computed_torque(ARM, Kp=[[100, 0], [0]], Kd=20),
                        "Kp has rows of different lengths"),
    "arm law shapes": (lambda: computed_torque_law(*_MCN, [0, 0, 0], Z, Z, Z, Z, Z, 1, 1, 1),
                       r"computed_torque_law: the shapes do not fit .*q \(3,\)"),
    "arm law three gains": (lambda: slotine_li_law(*_MCN, Z, Z, Z, Z, Z, [1, 2, 3], 1),
                            "Lam as a list gives the two joints' gains"),
    "arm law text": (lambda: passivity_based_law(*_MCN, Z, Z, Z, Z, Z, "a", 1),
                     "Lam must be numbers"),
    "fitted_text poles text": (lambda: fitted_text(0.4, "poles", 15, 25), "must be numbers"),
    "fitted_text no poles": (lambda: fitted_text(0.4, [], 15, 25), "at least one"),
    "fitted_text t_from text": (lambda: fitted_text(0.4, [-2, -3], "15", 25),
                                "t_from must be a number"),
    "symbolic acker unpaired complex": (lambda: symbolic.acker(SMD[0], SMD[1], [-1 + 2j, -3]),
                                        "without its conjugate"),
    "symbolic acker unpaired sympy complex": (lambda: symbolic.acker(
        SMD[0], SMD[1], [-1 + 2 * sp.I, -3]), "without its conjugate"),
    "symbolic e_ss unstable loop": (lambda: symbolic.steady_state_error(
        *SMD_EXACT, [[-10, 0]], [4, 0]), r"not stable: .*1\.828.* e_ss = \[12/7, 0\]"),
    "symbolic e_ss oscillating loop": (lambda: symbolic.steady_state_error(
        SMD[0], SMD[1], [[0, -2]], [4, 0]), "not stable"),
    # messages that give the fix (a review's "weak" cases)
    "obsv C a column": (lambda: ctrlnb.obsv(SMD[0], [[1], [0]]),
                        r"did you mean C = \[\[1, 0\]\] \(one row\)\?"),
    "closed_loop_poles K a column": (lambda: ctrlnb.closed_loop_poles(*DI, [[6], [5]]),
                                     r"did you mean K = \[\[6, 5\]\]\?"),
    "K the tuple lqr returns": (lambda: ctrlnb.closed_loop_poles(
        *SMD, ct.lqr(SMD[0], [[0], [1]], np.eye(2), 1)), r"control\.lqr returns.*\[0\]"),
    "e_ss set point a Step": (lambda: ctrlnb.steady_state_error(*SMD, [3, 3], Step(4)),
                              r"x_des=4 for Step\(4\)"),
    "e_ss set point a Sinusoid": (lambda: ctrlnb.steady_state_error(*SMD, [3, 3], Sinusoid()),
                                  "sinusoid_error"),
    "is_stable of a discrete system": (lambda: ctrlnb.is_stable(ct.c2d(SYS, 0.1)),
                                       r"discrete-time system \(dt = 0\.1\).*is_stable_discrete"),
    "simulate_nonlinear f(x, t)": (lambda: simulate_nonlinear(lambda x, t: -x, [1.0, 2.0], T),
                                   r"time first, then the state: def f\(t, x\)"),
    "fit_sinusoid y one short": (lambda: fit_sinusoid(np.linspace(0, 10, 101),
                                                      np.zeros(100), 2.0),
                                 r"For example y = np\.zeros\(101\)\.$"),
    "saturate per-input limits": (lambda: saturate([1.0, 20.0], [10, 5]),
                                  "one number, the same for every input"),
    "simulate_feedback per-input limits": (lambda: simulate_feedback(
        *SMD, [3, 3], [0, 0], T, limit=[10, 5]), "one number, the same for every input"),
    "response_metrics tol in percent": (lambda: response_metrics(T, T, 1.0, tol=2),
                                        r"For a 2 % band write tol=0\.02"),
    "TwoLinkArm misspelt parameter": (lambda: TwoLinkArm(M1=1.0), "Did you mean m1= for M1=?"),
    "arm method missing argument": (lambda: ARM.C([0, 0]), r"TwoLinkArm\.C\(\): dq is missing"),
    "with_payload payload=": (lambda: ARM.with_payload(payload=0.1), "did you mean mass=?"),
    "Explorer.set misspelt control": (lambda: _explorer().set(kk=0.5), "did you mean k=?"),
    "eigenvalue_title NaN": (lambda: eigenvalue_title([np.nan]), "poles contain NaN"),
    "plot_poles discrete text": (lambda: ctrlnb.plot_poles(_axes(), [-1.0], discrete="yes"),
                                 "discrete is True"),
    "simulate_feedback x_ref samples": (lambda: simulate_feedback(
        *SMD, [3, 3], [0, 0], T, x_ref=np.full(T.size, 4.0)),
        r"x_ref has 11 values, one per time of t: samples are not taken here.*np\.interp"),
    "simulate_feedback u_ff samples": (lambda: simulate_feedback(
        *SMD, [3, 3], [0, 0], T, u_ff=np.full((T.size, 1), 3.0)), "u_ff has 11 rows"),
    "antiwindup x_ref one Step": (lambda: simulate_antiwindup(
        *examples.smd_with_integrator(), [[24, 23, 7]], [0, 0, 0], T, limit=10,
        x_ref=Step(4.0)), r"x_ref=ctrlnb\.stack\(0, Step\(4\.0\), 0\)"),
    "symbolic A one symbol": (lambda: symbolic.ctrb(sp.Symbol("A"), [0, 1]),
                              r"A is one symbol \(A\).*sp\.Matrix"),
    "arm joints transposed": (lambda: ARM.M(np.zeros((2, 5))), r"did you mean q\.T\?"),
    "plot_response refs one short of t": (lambda: ctrlnb.plot_response(
        T, np.zeros((T.size, 2)), np.zeros(T.size), refs=np.zeros(T.size - 1), fig=_figure()),
        r"refs has 10 values, neither one per time sample \(11\) nor a set point per state"),
    # a set point that is one number was checked as Step's level, and named so
    "simulate_feedback x_ref NaN": (lambda: simulate_feedback(*DI, [6, 5], [0, 0], T,
                                                              x_ref=np.nan),
                                    r"^x_ref must be a finite number; got nan"),
    "simulate_feedback x_ref inf": (lambda: simulate_feedback(*DI, [6, 5], [0, 0], T,
                                                              x_ref=np.inf),
                                    r"^x_ref must be a finite number; got inf"),
    "simulate_feedback x_ref 10**400": (lambda: simulate_feedback(*DI, [6, 5], [0, 0], T,
                                                                  x_ref=10**400),
                                        r"^x_ref holds a number too large for floating point"),
    # a list of references and numbers was "not a vector of numbers, e.g. [1, 0]"
    "simulate_feedback x_ref [Step, 0]": (lambda: simulate_feedback(
        *DI, [6, 5], [0, 0], T, x_ref=[Step(4), 0]),
        r"x_ref mixes references and numbers .* x_ref=ctrlnb\.stack\(ctrlnb\.Step\(4\.0\), 0\)\.$"),
    "simulate_feedback u_ff [Sinusoid]": (lambda: simulate_feedback(
        *DI, [6, 5], [0, 0], T, u_ff=(Sinusoid(omega=2.0),)),
        r"u_ff=ctrlnb\.stack\(ctrlnb\.Sinusoid\(amplitude=1\.0, omega=2\.0, phase=0\.0\)\)"),
    "antiwindup x_ref [0, Step, 0]": (lambda: simulate_antiwindup(
        *examples.smd_with_integrator(), [[24, 23, 7]], [0, 0, 0], T, limit=10,
        x_ref=[0, Step(1), 0]), r"x_ref=ctrlnb\.stack\(0, ctrlnb\.Step\(1\.0\), 0\)\.$"),
    # from a mutation review of ctrlnb._validate and ctrlnb.examples: each message's key content
    "B as a NumPy bool array": (lambda: acker([[0, 1], [0, 0]], np.array([False, True]),
                                              [-2, -3]), "B must be a matrix of numbers"),
    "A 3-D": (lambda: ctrlnb.ctrb(np.zeros((2, 2, 2)), [0, 1]),
              r"A must be 2-D \(a matrix\); got an array of shape \(2, 2, 2\)\.$"),
    "A empty": (lambda: ctrlnb.ctrb(np.zeros((0, 0)), np.zeros((0, 1))),
                r"A is empty \(shape \(0, 0\)\); it needs at least one row and one column"),
    "A complex, the complex entry shown": (lambda: ctrlnb.ctrb([[0, 1], [0, 2j]], [0, 1]),
                                           r"A must be real; got complex entries \(e\.g\. 0\+2j\)"),
    "B rows to match A": (lambda: ctrlnb.ctrb(DI[0], [0, 1, 0]),
                          r"B has the wrong number of rows: expected 2 \(one per state, to "
                          r"match A\), got 3 \(shape \(3, 1\)\)"),
    "x0 short for three states": (lambda: simulate_lti(np.eye(3), [0, 0, 1], [0, 0], T),
                                  r"x0 must have 3 entries \(one per state\); got 2\. For "
                                  r"example x0 = \[0, 0, 0\]\.$"),
    "spring_mass_damper c text": (lambda: examples.spring_mass_damper(c="a"),
                                  r"c \(the damping\) must be a number; got the text 'a'"),
    "spring_mass_damper c NaN": (lambda: examples.spring_mass_damper(c=np.nan),
                                 r"c \(the damping\) must be a finite number; got nan"),
    "spring_mass_damper c True": (lambda: examples.spring_mass_damper(c=True),
                                  r"c \(the damping\) must be a number; got True"),
    "k_u zero": (lambda: examples.smd_with_integrator_and_actuator(0),
                 r"k_u \(the actuator bandwidth\) must be a positive number; got 0\. Try k_u = 5 "
                 r"as in the notes\."),
    "k_u infinite": (lambda: examples.smd_with_integrator_and_actuator(np.inf),
                     r"must be a positive number; got inf\. Try k_u = 5"),
    "lecture_typo 1": (lambda: examples.smd_with_integrator_and_actuator(5, lecture_typo=1),
                       r"lecture_typo is True or False; got 1\.$"),
}


def _figure():
    from matplotlib.figure import Figure
    return Figure()


def _axes():
    from matplotlib.figure import Figure
    return Figure().add_subplot()


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_is_a_clear_control_input_error(case):
    call, match = CASES[case]
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # no numpy/scipy warning on the way either
        with pytest.raises(ControlInputError, match=match):
            call()


def test_ndim_refuses_ragged_lists_by_name():
    from ctrlnb._validate import ndim
    assert [ndim(v, "v") for v in (4.0, [1, 2], [[1, 2], [3, 4]], np.zeros((2, 3)), None)] \
        == [0, 1, 2, 2, 0]
    for ragged in ([[4, 0], [1]], [1, [2, 3]], [np.zeros(2), np.zeros(3)]):
        with pytest.raises(ControlInputError, match=r"x_des has rows of different lengths"):
            ndim(ragged, "x_des")


def test_nearly_uncontrollable_energy_warns_instead_of_saying_unreachable():
    with pytest.warns(ctrlnb.IllConditionedWarning, match="controllable, but over T"):
        assert minimum_energy([[-1, 0], [0, -1 - 1e-7]], [[1], [1]], [0, 0], [1, 0], 1.0) \
            == float("inf")
    with warnings.catch_warnings():                  # truly unreachable: inf, no warning
        warnings.simplefilter("error")
        assert minimum_energy([[-1, 0], [0, -2]], [[1], [0]], [0, 0], [0, 1], 1.0) == float("inf")


def test_a_reference_that_turns_nan_is_named():
    ref = JointSinusoid()

    def broken(t):
        qd, dqd, ddqd = ref(t)
        return (qd * np.nan if np.ndim(t) == 0 and t > 0.5 else qd), dqd, ddqd

    res = simulate(ARM, CT, broken, np.linspace(0, 1, 101), [0, 0], [0, 0])
    assert res.diverged and "the reference returned NaN" in res.message


def test_antiwindup_default_reference_is_zero():
    A, B = [[0, 1, 0], [0, 0, 1], [0, -3, -2]], [0, 0, 1]
    res = ctrlnb.antiwindup.simulate_antiwindup(A, B, [[24, 23, 7]], [0, 1, 0], T, limit=10)
    zero = ctrlnb.antiwindup.simulate_antiwindup(A, B, [[24, 23, 7]], [0, 1, 0], T, limit=10,
                                                 x_ref=[0, 0, 0])
    np.testing.assert_array_equal(res.x, zero.x)


def test_valid_numpy_and_sympy_scalars_still_pass():
    assert format_eigenvalue(-2.5, digits=np.int64(3)) == "-2.5"
    assert steer_discrete(*DI, [0, 0], [1, 0], steps=np.array(2)).shape == (2, 1)
    assert symbolic.steady_state_error([[-1]], [1], np.int64(2), [1]).shape == (1, 1)
    r = minimum_energy_control(*DI, [1, 0], [0, 0], 1.0, t=np.linspace(0, 1, 5)[None, :])
    assert r.x.shape == (5, 2)
    ex = Explorer(lambda k: {}, lambda fig: {}, lambda a, d: None,
                  (c for c in [Slider("k", 0.0, 1.0, 0.5)]))
    assert time_redraw(ex, ({"k": v} for v in (0.0, 1.0)), repeats=1)["ratio"] > 0


def test_a_whole_number_may_equal_its_maximum():
    # the largest count allowed is allowed (a float holds 17 significant digits), one more is not
    assert format_eigenvalue(-2.5, digits=17) == "-2.5"
    with pytest.raises(ControlInputError, match=r"digits \(decimals kept\) must be at most 17; "
                                                r"got 18\.$"):
        format_eigenvalue(-2.5, digits=18)


def test_handout_arguments_that_would_fail_late_fail_first(tmp_path):
    (tmp_path / "nbs").mkdir()
    with pytest.raises(HandoutBuildError, match="jobs .* must be"):
        build_handouts(tmp_path / "out", tmp_path / "nbs", jobs=float("inf"), progress=None)
    odd = tmp_path / "odd"
    (odd / "x.html").mkdir(parents=True)                 # a folder named like a page
    (tmp_path / "nbs" / "01-a.ipynb").write_text("{}")
    with pytest.raises(HandoutBuildError, match="not handouts .*x.html"):
        build_handouts(odd, tmp_path / "nbs", progress=None)


def test_slow_but_stable_systems_are_stable():
    # the boundary tolerance scales with A, so time scales of 1e10 s are not "marginal"
    assert ctrlnb.is_stable(1e-10 * np.diag([-1.0, -2.0]))
    assert not ctrlnb.is_stable(np.zeros((2, 2)))
    assert not ctrlnb.is_stable(1e-10 * np.array([[0.0, 1.0], [0.0, 0.0]]))
    # and fast, lightly damped ones too (round-off is about eps ||A||, not 1e-9 ||A||)
    assert ctrlnb.is_stable([[0.0, 1.0], [-1e8, -0.1]])
    assert ctrlnb.is_stable([[0.0, 1.0], [-1e4, -1e-5]])
    assert not ctrlnb.is_stable([[0.0, 1.0], [-1e4, 0.0]])


def test_an_unknown_override_is_also_a_type_error():
    # like any unexpected keyword argument, and like a bad value
    with pytest.raises(TypeError):
        get("03-set-point-error")(pole=-1.0)
    assert issubclass(UnknownControlError, ControlInputError)


def test_an_input_matrix_typed_as_a_row_suggests_its_transpose():
    with pytest.raises(ControlInputError, match=r"did you mean B = \[\[0\], \[1\]\] \(a column\)"):
        ctrlnb.ctrb([[0, 1], [-3, -2]], [[0, 1]])
    with pytest.raises(ControlInputError) as err:          # no transpose would fit: no hint
        ctrlnb.ctrb([[0, 1, 0], [0, 0, 1], [1, 2, 3]], [[0, 1], [1, 0]])
    assert "transpose" not in str(err.value)


def test_a_flat_input_matrix_is_said_to_be_read_as_the_column_it_is():
    # for B a flat list is a column (the printed shape says so); the message said "one row"
    for call in (lambda: ctrlnb.place([[1.0]], [1, 2], [-1]),
                 lambda: ctrlnb.ctrb([[1.0]], [1, 2])):
        with pytest.raises(ControlInputError, match=r"got 2 \(shape \(2, 1\)\)\. A flat list "
                                                    r"is read as one column: did you mean "
                                                    r"B = \[\[1, 2\]\]\?"):
            call()


def test_a_zero_dimensional_array_set_point_is_the_number_it_holds():
    # steady_state_error took np.array(4.0) as 4, simulate_feedback refused it ("1 entry")
    A, B, K, t = [[0, 1], [-3, -2]], [0, 1], [[3, 3]], np.linspace(0, 5, 51)
    as_array = simulate_feedback(A, B, K, [0, 0], t, x_ref=np.array(4.0))
    as_number = simulate_feedback(A, B, K, [0, 0], t, x_ref=4.0)
    assert np.array_equal(as_array.x, as_number.x)


@pytest.mark.parametrize(("target", "match"), [
    ("ctrlnb.explorers.regulator", r"expected the text 'module:function'"),
    (None, r"is None; expected the text 'module:function'"),
    ("ctrlnb.explorers.regulatr:explorer", r"module 'ctrlnb\.explorers\.regulatr', which cannot "
                                           r"be found"),
    ("ctrlnb.explorers.regulator:explore", r"has no such function; expected the factory, e\.g\. "
                                           r"'ctrlnb\.explorers\.regulator:explorer'"),
    ("ctrlnb.explorers.regulator:np", r"'np' .* is not a function"),
])
def test_a_mistyped_registry_entry_is_named(monkeypatch, target, match):
    import ctrlnb.explorers as explorers

    monkeypatch.setitem(explorers.REGISTRY, "09-draft", target)
    with pytest.raises(ControlInputError, match=match):
        get("09-draft")
    assert callable(get("02-regulator"))


def test_gain_and_output_shape_errors_show_a_shape_that_fits():
    from ctrlnb.arm import slotine_li

    with pytest.raises(ControlInputError, match=r"got 3 numbers\. Give one number, two"):
        slotine_li(ARM, [5, 5, 5], 20)
    with pytest.raises(ControlInputError, match=r"got 1 \(shape \(1, 2\)\)\. For example "
                                                r"Lambda = \[\[10, 0\], \[0, 5\]\]"):
        slotine_li(ARM, [[5, 0]], 20)                 # its transpose, a column, would not fit
    with pytest.raises(ControlInputError, match=r"expected 2, got 1 \(shape \(1, 1\)\)\. For "
                                                r"example C = \[\[1, 0\]\] \(track x1\)"):
        ctrlnb.augment_integrator([[0, 1], [-3, -2]], [0, 1], C=[[1]])


def test_an_integrator_state_that_drives_the_plant_is_warned_about():
    # the default integrators=(0,) on a plant with no integrator would freeze its position
    t = np.linspace(0, 10, 101)
    with pytest.warns(UserWarning, match=r"integrators=\[0\] looks like the plant's own states: "
                      r"state\(s\) \[0\] drive the other states"):
        simulate_antiwindup(*SMD, [[3, 3]], [0, 0], t, limit=1, x_ref=[4, 0],
                            method="conditional")
    # a double integrator's position drives nothing (its column is zero), but it has a set point
    with pytest.warns(UserWarning, match=r"x_ref sets state\(s\) \[0\] to \[1\.0\]"):
        simulate_antiwindup(*DI, [[1, 2]], [0, 0], t, limit=1, x_ref=[1, 0],
                            method="conditional")
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # the notes' layout, and no anti-windup: silent
        A_i, B_i = examples.smd_with_integrator()
        for method in ("conditional", "back-calculation"):
            simulate_antiwindup(A_i, B_i, [[24, 23, 7]], [0, 0, 0], t, limit=10,
                                x_ref=[0, 4, 0], method=method)
        leaky = np.array(A_i, dtype=float)
        leaky[0, 0] = -0.1                       # e_I' = -0.1 e_I + x1 - r: still an integrator
        simulate_antiwindup(leaky, B_i, [[24, 23, 7]], [0, 0, 0], t, limit=10,
                            x_ref=[0, 4, 0], method="conditional")
        simulate_antiwindup(*SMD, [[3, 3]], [0, 0], t, limit=1, x_ref=[4, 0], method="none")


def test_the_arm_laws_take_lists_and_scalar_gains_as_arrays():
    q, dq, qd = np.array([0.3, -0.5]), np.array([0.2, 0.1]), np.array([0.5, 0.0])
    M, C, N = ARM.M(q), ARM.C(q, dq), ARM.N(q)
    args = (q, dq, qd, Z, [1.0, -1.0])
    assert np.allclose(computed_torque_law(M.tolist(), C, N, *map(list, args), list(Z), 100, 20, 0),
                       computed_torque_law(M, C, N, *args, Z, 100 * np.eye(2), 20 * np.eye(2),
                                           np.zeros((2, 2))))
    assert np.allclose(slotine_li_law(M, C, N, *args, [5, 2], 20),
                       slotine_li_law(M, C, N, *args, np.diag([5.0, 2.0]), 20 * np.eye(2)))
    assert np.allclose(passivity_based_law(M, C, N, *args, 5, [20, 10]),
                       passivity_based_law(M, C, N, *args, 5 * np.eye(2), np.diag([20.0, 10.0])))
    # on symbols the formula runs unchanged (the derivations use it); one number is k I there too
    e = sp.Matrix(sp.symbols("e1 e2"))
    K = sp.Matrix(2, 2, sp.symbols("k1:5"))
    zero = [sp.zeros(2, 1)] * 5
    assert computed_torque_law(sp.eye(2), sp.zeros(2), sp.zeros(2, 1), -e, *zero,
                               K, sp.zeros(2), sp.zeros(2)) == K * e
    assert computed_torque_law(sp.eye(2), sp.zeros(2), sp.zeros(2, 1), -e, *zero,
                               100, 20, 0) == 100 * e
    assert slotine_li_law(sp.eye(2), sp.zeros(2), sp.zeros(2, 1), -e, *zero[:4], [5, 2],
                          1) == sp.Matrix([5 * e[0], 2 * e[1]])         # K_D Lambda e
    # a NumPy array of symbols is symbolic too (it had been refused as "not numbers")
    tau = computed_torque_law(M, C, N, np.array(sp.symbols("q1 q2")), Z, Z, Z, Z, Z,
                              100 * np.eye(2), 20 * np.eye(2), np.zeros((2, 2)))
    assert all(isinstance(v, sp.Expr) for v in tau)


def test_a_controllable_pair_too_ill_conditioned_to_steer_is_not_called_uncontrollable():
    n = 10
    Ad, Bd = c2d(np.eye(n, k=1), np.eye(n)[:, [-1]], 1e-2)      # a chain of integrators, fast
    assert ctrlnb.is_controllable(Ad, Bd)
    with pytest.raises(ControlInputError, match="is controllable, but .* too badly conditioned") \
            as err:
        steer_discrete(Ad, Bd, np.zeros(n), np.ones(n))
    assert not isinstance(err.value, ctrlnb.NotControllableError)
    with pytest.raises(ctrlnb.NotControllableError):            # a lost direction still is
        steer_discrete(np.eye(2), [[1], [1]], [0, 0], [1, 0])


def test_the_symbolic_set_point_may_be_one_number_or_symbol():
    r = sp.Symbol("r")
    half = sp.Matrix([-2, 0])
    for x_des in (4, [4, 0], np.array(4), sp.Integer(4), sp.ImmutableMatrix([4, 0]),
                  sp.Matrix([4, 0])):
        assert symbolic.steady_state_error(*SMD_EXACT, [3, 3], x_des) == half, x_des
    assert symbolic.steady_state_error(*SMD_EXACT, [3, 3], r) == sp.Matrix([-r / 2, 0])
    for complex_set_point in (1 + 2 * sp.I, 2j):
        with pytest.raises(ControlInputError, match="x_des must be real"):
            symbolic.steady_state_error(*SMD_EXACT, [3, 3], complex_set_point)


def test_symbolic_acker_leaves_symbolic_pairs_to_the_caller():
    p = sp.Symbol("p")
    assert symbolic.acker(*SMD_EXACT, [-1 + 2 * sp.I, -1 - 2 * sp.I]) == sp.Matrix([[2, 0]])
    assert symbolic.acker(*SMD_EXACT, [-1 + 2 * sp.I, p]).shape == (1, 2)
    # an exact pole and its conjugate typed as floats are a pair
    K = symbolic.acker(*SMD_EXACT, [-1 + 2 * sp.I, -1.0 - 2.0 * sp.I])
    assert np.allclose(np.array(K, dtype=complex), [[2, 0]])


def test_one_limit_in_a_list_is_that_limit():
    A_i, B_i = examples.smd_with_integrator()
    for limit in ([10], np.array(10.0), np.array([10.0])):
        a = simulate_antiwindup(A_i, B_i, [[24, 23, 7]], [0, 0, 0], T, limit=limit,
                                x_ref=[0, 4, 0])
        assert np.max(np.abs(a.u)) <= 10.0
        assert saturate(20.0, limit) == 10.0
    with pytest.raises(ControlInputError, match="Give it as a number, e.g. limit=10"):
        saturate(20.0, [])


def test_suggested_fixes_run_when_copied():
    # the fix a message suggests, pasted as it is, runs (samples on t, a time response)
    t = np.linspace(0.0, 5.0, 51)
    for name, samples in (("x_ref", np.full(51, 4.0)), ("x_ref", np.tile([4.0, 0.0], (51, 1))),
                          ("u_ff", np.full(51, 3.0)), ("disturbance", np.full(51, 1.0))):
        with pytest.raises(ControlInputError) as err:
            simulate_feedback(*SMD, [3, 3], [0, 0], t, **{name: samples})
        fix = str(err.value).split("interpolate them: ")[1].split("=", 1)[1][:-1]
        use = eval(fix, {"np": np, "t": t, "samples": samples})                 # noqa: S307
        res = simulate_feedback(*SMD, [3, 3], [0, 0], t, **{name: use})
        assert not res.diverged and res.x.shape == (51, 2)
    resp = ct.step_response(SYS, t)
    with pytest.raises(ControlInputError, match="python-control time response") as err:
        simulate_lti(*SMD, [0, 0], t, u=resp)
    fix = str(err.value).split("interpolate it: u=")[1].split(" (resp")[0]
    use = eval(fix, {"np": np, "resp": resp})                                 # noqa: S307
    assert simulate_lti(*SMD, [0, 0], t, u=use).x.shape == (51, 2)


def test_a_suggested_stack_runs_when_copied():
    # the stack(...) that a list of references and numbers is told to be runs as it is written,
    # and gives the loop that stack gives
    A_i, B_i = examples.smd_with_integrator()
    runs = {"feedback": (lambda **kw: simulate_feedback(*DI, [6, 5], [0, 0], T, **kw),
                         [Step(4), 0], stack(Step(4), 0)),
            "antiwindup": (lambda **kw: simulate_antiwindup(A_i, B_i, [[24, 23, 7]], [0, 0, 0], T,
                                                            limit=10, **kw),
                           [0, Step(1), 0.5], stack(0, Step(1), 0.5))}
    for run, listed, stacked in runs.values():
        with pytest.raises(ControlInputError) as err:
            run(x_ref=listed)
        fix = str(err.value).split("x_ref=", 1)[1][:-1]
        copied = eval(fix, {"ctrlnb": ctrlnb})                              # noqa: S307
        np.testing.assert_array_equal(run(x_ref=copied).x, run(x_ref=stacked).x)
    # a list of references only is named as that, with the same stack to copy
    with pytest.raises(ControlInputError, match=r"x_ref is a list of references \(.*x_ref="
                                                r"ctrlnb\.stack\(ctrlnb\.Step\(1\.0\), "):
        simulate_feedback(*DI, [6, 5], [0, 0], T, x_ref=[Step(1), Sinusoid(1, 2)])
    # a number beside an array of one entry, as in [x[1], -K @ x]: take the number out
    K = np.array([[3.0, 3.0]])
    with pytest.raises(ControlInputError, match=r"a list that mixes numbers with arrays of one "
                                                r"entry .* \(-K @ x\)\[0\]"):
        ctrlnb.simulate_nonlinear(lambda t, x: [x[1], -K @ x], [1.0, 0.0], T)
    # a list with text or NaN beside the reference is named as before, without a stack to copy
    for listed in ([Step(4), "0"], [Step(4), np.nan]):
        with pytest.raises(ControlInputError, match="x_ref") as err:
            simulate_feedback(*DI, [6, 5], [0, 0], T, x_ref=listed)
        assert "stack(" not in str(err.value)


def test_an_arm_simulation_passed_to_plot_response_is_sent_to_the_arm_figure():
    # an audit: plot_response(res) of ctrlnb.arm.simulate said "x is missing; ... or pass the
    # whole result: plot_response(res)", what was done; now both fixes it names run as written
    import types

    from matplotlib.figure import Figure

    import ctrlnb.arm.plotting

    res = simulate(ARM, CT, Hold([0.1, 0.0]), T, [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ControlInputError, match=r"res is an arm simulation \(ArmSimResult") as err:
        ctrlnb.plot_response(res)
    text = str(err.value)
    assert "pass the whole result" not in text
    own = text.split("own figure, ")[1].split(" (")[0]
    assert len(eval(own, {"ctrlnb": ctrlnb, "res": res}).axes) == 3               # noqa: S307
    arrays = text.split("pass its arrays: ")[1][:-2] + ", fig=Figure())"
    _, (ax1, ax2) = eval("ctrlnb." + arrays, {"ctrlnb": ctrlnb, "res": res,         # noqa: S307
                                              "Figure": Figure})
    assert [line.get_label() for line in ax2.lines] == [r"$\tau_1$", r"$\tau_2$"]
    np.testing.assert_array_equal(ax1.lines[1].get_ydata(), res.q[:, 1])
    with pytest.raises(ControlInputError, match=r"has times t but no states x and control u"):
        ctrlnb.plot_response(types.SimpleNamespace(t=T))


def test_hints_appear_only_where_they_apply():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ControlInputError) as err:             # f(t, x), but the wrong size
        simulate_nonlinear(lambda tt, x: np.zeros(3), [1.0, 2.0], t)
    assert "time first" not in str(err.value)
    with pytest.raises(ControlInputError) as err:             # a percentage no fraction fixes
        response_metrics(T, T, 1.0, tol=100)
    assert "write tol=" not in str(err.value)
    with pytest.raises(ControlInputError) as err:             # lqr's tuple where A belongs
        ctrlnb.is_stable(ct.lqr(SMD[0], [[0], [1]], np.eye(2), 1))
    assert "lqr" not in str(err.value)
    with pytest.raises(ControlInputError, match=r"did you mean q\.ravel\(\)\?"):
        ARM.M(np.zeros((2, 1)))
    with pytest.raises(ControlInputError, match="Did you mean m1= for M1=, l2= for L2=?"):
        TwoLinkArm(M1=2.0, L2=1.0)


def test_a_failed_refs_check_leaves_no_figure_behind():
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    with pytest.raises(ControlInputError):
        ctrlnb.plot_response(T, np.zeros((T.size, 2)), np.zeros(T.size), refs=np.zeros(10))
    assert plt.get_fignums() == before


def test_fitted_text_shows_a_failed_fit_as_missing():
    assert fitted_text(np.nan, [-2.0, -3.0], 15.0, 25.0) == (True, "simulated none (unstable)")


def test_ctrlnb_imports_without_docstrings():
    # python -OO strips docstrings; the shared parameter text must not be filled into None
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-OO", "-c", "import ctrlnb, ctrlnb.frequency"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


# From a second mutation review (what students see): each test below catches a slip in a
# readout, a title, a control or the handout builder that the tests above let through

@pytest.mark.parametrize("size", [(0, 3), (4, 0), (-1, 3)])
def test_a_figure_size_with_a_side_that_is_not_positive_is_refused(size):
    # (0, 0) is refused already; a zero width alone made an empty figure
    with pytest.raises(ControlInputError, match="Explorer: figsize must be positive"):
        _explorer(figsize=size)


def test_fitted_text_waits_longer_for_poles_close_together():
    # a triple pole decays as t^2 e^(pt): by t = 18.7 s, exp(-0.4 t) is 6e-4 but the mode 2 %
    assert fitted_text(0.4, [-0.4], 18.72, 25)[0]
    assert not fitted_text(0.4, [-0.4, -0.4, -0.4], 18.72, 25)[0]
    assert not fitted_text(0.4, [-0.4, -0.41, -0.42], 18.72, 25)[0]     # nearly repeated too
    assert fitted_text(0.4, [-0.4, -4.0, -8.0], 18.72, 25)[0]            # far apart: one pole
    assert fitted_text(0.4, [-0.5 + 2j, -0.5 - 2j], 18.72, 25)[0]        # a pair is not a block


def test_the_transient_bound_pins_its_cluster_radius_and_unstable_poles():
    from math import exp

    from ctrlnb.explorers import _transient_bound
    t = 10.0
    assert _transient_bound(np.array([-1.0, -2.5]), t) == pytest.approx(exp(-t))   # apart
    assert _transient_bound(np.array([-0.4, -0.6]), t) == pytest.approx(            # a block
        exp(-0.4 * t) * (1 + 0.4 * t))
    assert not fitted_text(0.4, [0.1, -2.0], 15, 25)[0]                # an unstable pole
    # a conjugate pair is two poles 4 apart, not a block: settled where exp(-0.5 t) alone is
    assert fitted_text(0.4, [-0.5 + 2j, -0.5 - 2j], 14.5, 25)[0]


def test_verdict_first_checks_what_it_reads():
    from types import SimpleNamespace

    from ctrlnb.explorers import verdict_first
    with pytest.raises(ControlInputError, match="verdict must be text"):
        verdict_first(0, SimpleNamespace(diverged=False))
    with pytest.raises(ControlInputError, match="result must be"):
        verdict_first(None, SimpleNamespace(diverged=True, t=np.array([0.0])))


# -- sympy symbols given to a numeric function (a student walk-through): the message names them

p1, p2, a0, a1, h = sp.symbols("p1 p2 a0 a1 h")


def _message(call):
    with pytest.raises(ControlInputError) as info:
        call()
    return str(info.value)


def test_symbolic_gain_in_steady_state_error_names_the_symbols():
    A, B = examples.spring_mass_damper()
    K_s = symbolic.acker(*symbolic.companion_plant(3, 2), [p1, p2])
    text = _message(lambda: ctrlnb.steady_state_error(A, B, K_s, [4, 0]))
    assert "p1, p2" in text and "K.subs(" in text and "ctrlnb.symbolic" in text
    assert "without quotes" not in text


def test_symbolic_plant_in_ctrb_and_poles_and_scalars():
    A_s, B_s = symbolic.companion_plant(a0, a1)
    assert "a0, a1" in _message(lambda: ctrlnb.ctrb(A_s, B_s))
    A, B = examples.double_integrator()
    assert "symbol p1" in _message(lambda: ctrlnb.acker(A, B, [p1, -3]))
    assert "symbol h" in _message(lambda: ctrlnb.c2d(A, B, h))


def test_numbers_in_sympy_still_work():
    A, B = examples.spring_mass_damper()
    K_num = symbolic.acker(*symbolic.companion_plant(3, 2), [-2, -3])
    assert ctrlnb.steady_state_error(A, B, K_num, [4, 0]).tolist() == [-2.0, 0.0]


# -- a misspelt key of examples.LECTURE_POLES names the nearest key (still a KeyError)

@pytest.mark.parametrize("typo, meant", [("setpoint", "set_point"), ("integral", "integrator"),
                                         ("Regulator", "regulator")])
def test_misspelt_key_names_the_nearest(typo, meant):
    with pytest.raises(ControlInputError, match=f"did you mean '{meant}'") as info:
        examples.LECTURE_POLES[typo]
    assert isinstance(info.value, KeyError) and "'actuator'" in str(info.value)


def test_dict_behaviour_is_kept():
    poles = examples.LECTURE_POLES
    assert poles["set_point"] == (-2.0, -3.0) and poles.get("nope") is None
    assert "integrator" in poles and "nope" not in poles and isinstance(poles, dict)


# -- arguments in the wrong order (the student walk-through): the message blamed B's rows or
# A's shape, without the call's order

@pytest.mark.parametrize("call, message", [
    (lambda: c2d(0.1, *DI), r"c2d\(A, B, dt\): A is the single number 0\.1 and dt an array "
                            r"of shape \(2,\).*out of order.*with dt last"),
    (lambda: ctrlnb.augment_actuator(5.0, *SMD), r"augment_actuator\(A, B, k_u\): A is the "
                                                 r"single number 5\.0.*with k_u last"),
    (lambda: ctrlnb.closed_loop_poles([[6, 5]], [[0, 1], [0, 0]], [[0], [1]]),
     r"A has shape \(1, 2\), a gain's shape, and B is square \(2, 2\).*closed_loop_poles\(A, "
     r"B, K\)"),
])
def test_arguments_out_of_order_are_named_as_such(call, message):
    with pytest.raises(ControlInputError, match=message):
        call()


def test_a_one_state_system_is_not_out_of_order():
    Ad, Bd = c2d(-1.0, 1.0, 0.1)
    assert Ad[0, 0] == pytest.approx(np.exp(-0.1)) and Bd[0, 0] == pytest.approx(1 - np.exp(-0.1))


@pytest.mark.parametrize("call", [lambda: c2d(-1.0, 1.0, [0.1]),
                                  lambda: ctrlnb.augment_actuator(-1.0, 1.0, [5.0])])
def test_a_one_state_system_with_a_listed_last_argument_is_not_out_of_order(call):
    # c2d(-1, 1, [0.1]) is in order (a one-state plant, dt in brackets): it was told "the
    # arguments look out of order. The call is c2d(A, B, dt), with dt last", the call it was
    with pytest.raises(ControlInputError, match=r"must be a number") as info:
        call()
    assert "out of order" not in str(info.value)


def test_a_plant_of_one_state_and_two_inputs_is_not_out_of_order():
    with pytest.raises(ControlInputError) as info:
        c2d(-1.0, [[1.0, 2.0]], [0.1])
    assert "out of order" not in str(info.value)


def test_a_flat_gain_first_in_closed_loop_poles_is_out_of_order():
    # closed_loop_poles([6, 5], A, B), K as its own docstring writes it, was told "A must be
    # square ... read as one row"; [[6, 5]] was told the order
    with pytest.raises(ControlInputError, match=r"A has shape \(1, 2\), a gain's shape.*"
                                                r"out of order"):
        ctrlnb.closed_loop_poles([6, 5], [[0, 1], [0, 0]], [[0], [1]])
    assert np.allclose(sorted(ctrlnb.closed_loop_poles([[-1]], [1], [2]).real), [-3])
