"""The numbers in the Markdown of ``notebooks/05-sinusoid-tracking.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import inspect

import numpy as np
import sympy as sp

import ctrlnb
from ctrlnb import examples
from ctrlnb.explorers import sinusoid
from ctrlnb.frequency import error_gain, sinusoid_error
from markdown_checks import check, comments, matlab_grid
from markdown_checks.nb03 import on_slider

_S = sp.Symbol("s")


def _u_d(A, B) -> list[float]:
    """The coefficients of r, r', r'' in the input u_d that moves the plant along
    x_d = [r; r']: B u_d = x_d' - A x_d (the first row is 0 = 0)."""
    r, rd, rdd = sp.symbols("r rd rdd")
    x_d, x_d_dot = sp.Matrix([r, rd]), sp.Matrix([rd, rdd])
    rest = x_d_dot - sp.Matrix(A) * x_d
    assert sp.simplify(rest[0]) == 0 and B[0, 0] == 0
    u_d = sp.expand(rest[1] / sp.nsimplify(B[1, 0]))
    return [float(u_d.coeff(v)) for v in (r, rd, rdd)]


def _forcing_rows(A) -> tuple:
    """The two rows of A x_d - x_d' for x_d = [r; r']: the first, and the second's
    coefficients of r and r'."""
    r, rd, rdd = sp.symbols("r rd rdd")
    rows = sp.Matrix(A) * sp.Matrix([r, rd]) - sp.Matrix([rd, rdd])
    return float(sp.simplify(rows[0])), [float(sp.expand(rows[1]).coeff(v)) for v in (r, rd)]


def _monic(expr) -> tuple[list[float], list[float]]:
    """Numerator and denominator coefficients of a rational function of s, the denominator
    made monic."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    num, den = sp.Poly(num, _S), sp.Poly(den, _S)
    lead = den.LC()
    return ([float(c / lead) for c in num.all_coeffs()],
            [float(c / lead) for c in den.all_coeffs()])


def _lecture_tf(ns):
    """G_e(s) of the lecture's loop (poles -2, -3), from the notebook's K, and the transfer
    function C (sI - A + BK)^-1 B."""
    lec = ns.after("cell-06")
    A, B, K = (sp.Matrix(np.round(lec[n], 12)).applyfunc(sp.nsimplify) for n in "ABK")
    C = ns.after("cell-04")["C_s"]
    inner = sp.cancel((C * (_S * sp.eye(2) - A + B * K).inv() * B)[0])
    return inner, lec["G_lec"].subs(ns.after("cell-04")["s"], _S)


def _sliders() -> dict:
    """The sinusoid explorer's controls (cell 05-cell-24, not run by the tests), by name."""
    return {c.name: c for c in sinusoid.explorer().controls}


@check("05-cell-00")
def _header(md, ns):
    """What you will learn: the feedforward u_d, as the plant of cell cell-06 needs it."""
    lec = ns.after("cell-06")
    c_r, c_rd, c_rdd = _u_d(lec["A"], lec["B"])
    md.design(r"$u_d = \ddot x_d + {2}\dot x_d + {3}x_d$", [c_rd, c_r])
    md.holds("removes the error completely", ns.after("cell-16")["pred_ff"] < 1e-12,
             f"predicted amplitude {ns.after('cell-16')['pred_ff']:.2g}")


@check("05-cell-02")
def _derivation(md, ns):
    """Derivation: the error dynamics, u_d and G_e(s), with and without the integrator."""
    lec, sim = ns.after("cell-06"), ns.after("fig-sinusoid")
    A, B, K, w = lec["A"], lec["B"], lec["K"], sim["w"]
    first, second = _forcing_rows(A)
    c_r, c_rd, c_rdd = _u_d(A, B)
    C_s = ns.after("cell-04")["C_s"]
    inner, G_lec = _lecture_tf(ns)
    inner_num, inner_den = _monic(inner)
    g_num, g_den = _monic(G_lec)
    poly = sp.Poly(-sp.fraction(sp.cancel(G_lec))[0], _S)      # s^2 + 2s + 3
    at = complex(poly.as_expr().subs(_S, sp.I * sp.nsimplify(w)))
    den_at = complex(sp.fraction(sp.cancel(G_lec))[1].subs(_S, sp.I * sp.nsimplify(w)))
    den_at *= np.sign(sp.Poly(sp.fraction(sp.cancel(G_lec))[1], _S).LC())
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$, state", -A[1, [1, 0]] / B[1, 0])
    md.design(r"$\dot r - \dot r = {0}$", first)
    md.design(r"the second is ${-3}r - {2}\dot r", [second[0], -second[1]])
    md.design(r"u_d = \ddot r + {2}\dot r + {3}r ,$$", [c_rd, c_r])
    md.design(r"set point $u_d = {3}x_{{des}}$", c_r)
    md.states(r"(notebook {03})", "course")
    md.design(r"$U_d(s) = (s^2 + {2}s + {3})R(s)$", [c_rd / c_rdd, c_r / c_rdd])
    md.design(r"B\,(s^2 + {2}s + {3}), \qquad C = [{1}\ \ {0}] .$$",
              [c_rd / c_rdd, c_r / c_rdd, *np.ravel(np.array(C_s, dtype=float))])
    md.design(r"For the lecture's poles ${-2}, {-3}$ ($K = [{3},\ {3}]$)",
              [*np.sort(np.linalg.eigvals(A - B @ K).real)[::-1], *K.ravel()])
    md.design(r"B = {1}/(s^2 + {5}s + {6})$", [*inner_num, *inner_den[1:]])
    md.design(r"$$G_e(s) = -\frac{{s^2 + {2}s + {3}}}{{s^2 + {5}s + {6}}}",
              [g_num[1] / g_num[0], g_num[2] / g_num[0], *g_den[1:]])
    md.design(r"|G_e({2}j)| = \frac{{|{-1} + {4}j|}}{{|{2} + {10}j|}}",
              [w, at.real, at.imag, den_at.real, den_at.imag])
    md.design(r"\sqrt{{\tfrac{{{17}}}{{{104}}}}} \approx", [abs(at) ** 2, abs(den_at) ** 2])
    md.exact(r"}}}} \approx {0.404} .$$", lec["err"].amplitude, abs(at / den_at))
    md.exact("a\n{40} % error", 100 * lec["err"].amplitude)
    md.design(r"error at $\omega = {2}$. ctrlnb", w, lec["err"].omega)
    md.states(r"the lecture's In [{21}]", "notes")
    # the integrator row of A_i x_d,i - x_d,i' + B_ref r, x_d,i = [0; r; r']
    integ = ns.after("fig-sinusoid-integrator")
    r, rd, rdd = sp.symbols("r rd rdd")
    row = (sp.Matrix(integ["A_i"]) * sp.Matrix([0, r, rd]) - sp.Matrix([0, rd, rdd])
           + sp.Matrix(integ["B_ref"]) * r)[0]
    md.design(r"$x_{{d,1}} - \sin\omega t = {0}$", float(sp.simplify(row)))
    G_i = ns.after("cell-14")["G_i"]
    num_i, den_i = G_i.num[0][0] / G_i.den[0][0][0], G_i.den[0][0] / G_i.den[0][0][0]
    md.design(r"-\frac{{s\,(s^2 + {2}s + {3})}}{{(s + {2})(s + {3})(s + {4})}}",
              [num_i[1] / num_i[0], num_i[2] / num_i[0],
               *np.sort(-np.roots(den_i).real)])
    err_i = ns.after("cell-14")["err_i"]
    md.design(r"\qquad |G_e({2}j)| \approx 0.181", w, err_i.omega)
    md.exact(r"|G_e(2j)| \approx {0.181} .$$", err_i.amplitude)
    s0 = md.given(r"it makes $G_e({0}) = 0$")
    md.design(r"$G_e(0) = {0}$ (no", abs(complex(G_i(s0))))
    md.design(r"not $G_e({2}j)$", w)
    md.holds("The factor $s$ is the integrator's", num_i[-1] == 0 and num_i[-2] != 0,
             f"G_e of the integrator loop has numerator {num_i}")
    # -C (sI - A + BK)^-1 B U_d(s)/R(s), U_d from the plant (not from G_lec's own numerator)
    G_formula = sp.cancel(-inner * sp.nsimplify(c_rdd * _S**2 + c_rd * _S + c_r))
    md.holds("tracking error", sp.simplify(G_formula - G_lec) == 0,
             f"-C(sI - A + BK)^-1 B (s^2 + 2s + 3) = {G_formula}, not {G_lec}")


@check("05-cell-03")
def _sympy_transfer_function(md, ns):
    """Sympy: G_e(s) = C (sI - A + BK)^-1 BK [1; s] - 1, any poles."""
    sym = ns.after("cell-04")
    s, A_s, B_s, K_s, C_s, G_e = (sym[n] for n in ("s", "A_s", "B_s", "K_s", "C_s", "G_e"))
    t, w = sp.symbols("t omega", positive=True)
    r = sp.sin(w * t)                                    # x_d = [r; r'] in the Laplace domain
    R = sp.laplace_transform(r, t, s, noconds=True)
    ratio = [sp.simplify(sp.laplace_transform(x, t, s, noconds=True) / R)
             for x in (r, sp.diff(r, t))]
    x1_over_r = (C_s * (s * sp.eye(2) - A_s + B_s * K_s).inv() * B_s * K_s
                 * sp.Matrix(ratio))[0]
    minus = sp.simplify(x1_over_r - G_e)                 # e1 = x1 - r: G_e = X1/R - 1
    md.design(r"BK\,[{1};\ s] - {1}$", [float(ratio[0]), float(minus)])
    md.design(r"$[{1};\ s]R(s)$", float(ratio[0]))
    md.holds("i.e.", sp.simplify(ratio[1] - s) == 0, f"x_d,2 / r = {ratio[1]}")


@check("05-cell-05")
def _any_poles(md, ns):
    """G_e(s) for every choice of poles, and the lecture's numbers compared three ways."""
    sym = ns.after("cell-04")
    num, den = sp.fraction(sp.factor(sym["G_e"]))
    s, p1, p2 = sym["s"], sym["p1"], sym["p2"]
    sign = 1 if sp.expand(den - (s - p1) * (s - p2)) == 0 else -1
    assert sp.expand(sign * den - (s - p1) * (s - p2)) == 0
    coeffs = sp.Poly(-sign * num, s).all_coeffs()            # s^2 + 2s + 3
    md.design(r"$G_e(s) = -(s^2 + {2}s + {3})/\big((s - p_1)(s - p_2)\big)$",
              [float(coeffs[1] / coeffs[0]), float(coeffs[2] / coeffs[0])])
    md.design(r"magnitude at $\omega = {2}$", ns["err"].omega)
    mags = [float(ns["mag_sym"]), float(ns["mag_ct"]), float(ns["err"].amplitude)]
    md.holds("must agree", bool(mags[0] > 0 and np.allclose(mags, mags[0])),
             f"sympy, evalfr, ctrlnb: {mags}")


@check("05-cell-07")
def _lecture_example(md, ns):
    """The lecture's example: tracking sin 2t without the integrator."""
    w, r, t = ns["w"], ns["r"], ns["t"]
    md.design(r"tracking $\sin {2}t$", w, r.omega)
    md.states(r"(In [{18}], In [{19}])", "notes")
    md.design(r"Poles ${-2}, {-3}$", np.sort(ns["poles"].real)[::-1])
    md.design(r"$\omega = {2}$, from rest", w, r.omega)
    md.holds("from rest", np.allclose(ns["res"].x[0], 0), f"x(0) = {ns['res'].x[0]}")
    md.holds("over\n`0:0.1:25`", np.isclose(t[-1], 25) and np.allclose(np.diff(t), 0.1),
             f"t from {t[0]:g} to {t[-1]:g}")


@check("05-cell-09")
def _prediction(md, ns):
    """The prediction: after the transient the error is |G_e(2j)| sin(2t + angle G_e(2j))."""
    w, err = ns["w"], ns["err"]
    poles = ctrlnb.closed_loop_poles(ns["A"], ns["B"], ns["K"])
    t_after = md.given(r"at $t = {10}$)")
    left = np.exp(np.max(poles.real) * t_after)                  # e^{-2t} at t = 10
    md.design(r"($e^{{{-2}t}} \approx", np.max(poles.real))     # the slowest mode
    md.about(r"\approx {2e-9}$ at", left)
    fit_from = ns["t"][-1] - 3 * 2 * np.pi / w                   # the last three periods
    md.holds("A least-squares fit", fit_from > t_after, f"the fit starts at t = {fit_from:.3g}")
    md.design(r"$x_1 - \sin {2}t$ is", w)
    md.design("amplitude\n$|G_e({2}j)|$", err.omega)
    md.design(r"\angle G_e({2}j)$. A", err.omega)
    md.design(r"$a\sin({2}t + \phi) + c$", w)
    md.holds("measures the simulated one", np.isclose(ns["amp"], err.amplitude, rtol=1e-6),
             f"fitted {ns['amp']:.6g}, predicted {err.amplitude:.6g}")


@check("05-cell-11")
def _integrator(md, ns):
    """With the error integrator: poles -2, -3, -4, K = [24, 23, 7], the reference terms."""
    K_i, B_ref, x_ref_i, t = ns["K_i"], ns["B_ref"], ns["x_ref_i"], ns["t"]
    md.states(r"(In [{21}], In [{22}])", "notes")
    md.design(r"poles ${-2}, {-3}, {-4}$", np.sort(ns["poles_i"].real)[::-1])
    md.design(r"($K = [{24},\ {23},\ {7}]$)", K_i)
    md.design(r"state $[{0};\ \sin", np.abs(x_ref_i(t)[:, 0]).max())
    md.holds("reference\nstate", np.allclose(x_ref_i(t)[:, 1:], np.c_[ns["r"](t),
                                                                       ns["r"].diff()(t)]),
             "x_ref,i is not [0; sin wt; w cos wt]")
    md.design(r"$-[\sin\omega t;\ {0};\ {0}]$ term", -B_ref[1:, 0])
    md.holds("term", -B_ref[0, 0] == 1, f"B_ref = {B_ref.ravel()}")
    md.design(r"$B_{{ref}} = [{-1};\ {0};\ {0}]$", B_ref.ravel())


@check("05-cell-13")
def _integrator_prediction(md, ns):
    """The prediction with the integrator: M, E and the tracked state C."""
    A_i, B_i, K_i, B_ref, M_i, w = (ns[n] for n in ("A_i", "B_i", "K_i", "B_ref", "M_i", "w"))
    md.design(r"$M = [{0}\ {0};\ {1}\ {0};\ {0}\ {1}]$", M_i)
    r, t = ns["r"], ns["t"]
    md.holds("with", np.allclose(ns["x_ref_i"](t), np.c_[r(t), r.diff()(t)] @ M_i.T),
             "x_ref,i(t) is not M [r; r']")
    md.design(r"$E = [{-1};\ {0};\ {0}]$", B_ref.ravel())
    # the state G_e measures when C is not given: the unit row whose error gain it matches
    found = error_gain(A_i, B_i, K_i, M_i, w, E=B_ref)
    C = [float(np.isclose(error_gain(A_i, B_i, K_i, M_i, w, C=row, E=B_ref), found))
         for row in np.eye(3)]
    md.design(r"$C = [{0}\ {1}\ {0}]$", C)


@check("05-cell-15")
def _feedforward(md, ns):
    """Feedforward removes the error: u_d for r = sin 2t, F = [3, 2, 1]."""
    A, B, w, t = ns["A"], ns["B"], ns["w"], ns["t"]
    c_r, c_rd, c_rdd = _u_d(A, B)
    u_d = ns["u_d"](t)                                   # the notebook's u_d on sin, cos
    coef = np.linalg.lstsq(np.c_[np.sin(w * t), np.cos(w * t)], u_d, rcond=None)[0]
    F = sinusoid.loop(w, False, True)["F"]
    md.design(r"$u_d = \ddot r + {2}\dot r + {3}r$ with", [c_rd, c_r])
    md.design(r"(for $r = \sin {2}t$: $u_d = -\sin {2}t + {4}\cos {2}t$)",
              [w, w, coef[1], w])
    md.holds("to the feedback", np.isclose(coef[0], -1) and np.allclose(
        u_d, coef[0] * np.sin(w * t) + coef[1] * np.cos(w * t)), f"u_d = {coef} on sin, cos")
    md.design(r"$F = [{3},\ {2},\ {1}]$", [c_r, c_rd, c_rdd])
    md.design(r"$F = [{3},\ {2},\ {1}]$", F)
    defaults = inspect.signature(examples.spring_mass_damper).parameters
    md.design(r"the lecture's ${3}, {2}, {1}$ are its",
              [defaults[p].default for p in ("k", "c", "m")])
    md.design(r"decays like $e^{{{-2}t}}$.", np.max(
        ctrlnb.closed_loop_poles(A, B, ns["K"]).real))                # the slowest mode of A - BK
    md.holds("the error decays", ns["pred_ff"] < 1e-12 and np.abs(ns["e_ff"][ns["late"]]).max()
             < 1e-8, f"predicted {ns['pred_ff']:.2g}")


@check("05-cell-19")
def _erratum_missing_gain(md, ns):
    """Erratum 5.1: the tracking law is missing -K; the two nearest readings fail."""
    A, B, K, w, readings = ns["A"], ns["B"], ns["K"], ns["w"], ns["readings"]
    summed, none = readings["+(e1 + e2), i.e. K = -[1, 1]"], readings["no control, u = 0"]
    md.states(r"own code In [{18}] has", "notes")
    md.design(r"$u$ is a {2}-vector", A.shape[0])
    md.holds("one input", B.shape[1] == 1, f"B is {B.shape}")
    md.design(r"(gain $K = -[{1},\ {1}]$", -summed)
    amp_summed = sinusoid_error(A, B, summed, np.eye(2), w)
    amp_none = sinusoid_error(A, B, none, np.eye(2), w)
    md.exact(r"(error amplitude {1.46} against", amp_summed.amplitude)
    md.design("against\n> {1} for", amp_none.amplitude)
    md.design(r"for $u = {0}$);", none)
    md.holds("is stable but tracks", amp_summed.stable, "K = -[1, 1] is not stable")
    md.design(r"keeping $K = [{3},\ {3}]$", K)
    flipped = np.sort(ctrlnb.closed_loop_poles(A, B, -K).real)
    md.design(r"poles at ${0}$ and $+{1}$", flipped)
    run = ctrlnb.simulate_feedback(A, B, -K, [0, 0], ns["t"], x_ref=ns["r"])
    md.holds("the response diverges", run.diverged, "u = +Ke ran to the end")


@check("05-cell-21")
def _erratum_legend(md, ns):
    """Erratum 5.2: the legend says sin(t), the reference is sin(2t)."""
    w, t = ns["w"], ns["t"]
    md.design(r"the reference is sin({2}t).**", w)
    md.states(r"*Notes:* In [{19}]", "notes")
    md.states(r"in In [{22}] and in In [{32}]", "notes")
    md.design(r"= \sin({2}t)$", w)
    md.design(r"the curve is $\sin {2}t$", w)
    md.design(r"over the {25} s", t[-1])
    md.holds("counting the zero crossings", ns["crossings"] == int(t[-1] // (np.pi / w))
             and ns["crossings"] > 2 * int(t[-1] // np.pi), f"{ns['crossings']} crossings")


@check("05-cell-25")
def _try_this(md, ns):
    """Try this: frequency, poles, integrator and feedforward on the explorer."""
    sliders = _sliders()
    sym = ns.after("cell-04")
    s, p1, p2, G_e = sym["s"], sym["p1"], sym["p2"], sym["G_e"]
    lec = ns.after("fig-sinusoid")
    A, B, w, poles = lec["A"], lec["B"], lec["w"], np.sort(lec["poles"].real)[::-1]
    omega = sliders["omega"]
    # 1. low and high frequency, without the integrator
    md.design(r"set $\omega$ to ${0.2}$ and then to ${6}$", [omega.min, omega.max])
    s0 = md.given(r"$|G_e({0})| = 3/")
    md.design(r"$|G_e(0)| = {3}/(p_1p_2)$", float(sp.simplify(-G_e.subs(s, s0) * p1 * p2)))
    md.states(r"(notebook {03}'s", "course")
    dc = abs(float(G_e.subs({s: s0, p1: poles[0], p2: poles[1]})))
    set_point = abs(ctrlnb.steady_state_error(A, B, lec["K"], [1.0, 0.0])[0])
    md.design(r"error: ${0.5}$ for", dc, set_point)
    md.design(r"for ${-2}, {-3}$) and", poles)
    md.design(r"$|G_e(\infty)| = {1}$", abs(float(sp.limit(G_e, s, sp.oo))))
    high = sinusoid.compute(omega.max, *poles, -4.0, False, False)["predicted"]
    md.exact(r"({0.83} at", high)
    md.design(r"$\omega = {6}$, the slider's end", omega.max)
    grid = np.linspace(omega.min, omega.max, 200)
    gains = [abs(error_gain(A, B, lec["K"], np.eye(2), x)) for x in grid]
    md.holds("never larger than the reference itself for these poles", max(gains) < 1,
             f"|G_e| up to {max(gains):.3g}")
    # 2. both poles at -8
    on_slider(md, r"Move $p_1, p_2$ to ${-8}$", sliders["p1"])
    on_slider(md, r"Move $p_1, p_2$ to ${-8}$", sliders["p2"])
    fast = md.given(r"Move $p_1, p_2$ to ${-8}$")
    md.design(r"error at $\omega = {2}$ shrink", w)
    num2 = complex(sp.expand(-sp.fraction(sp.factor(G_e))[0]).subs(s, sp.I * sp.nsimplify(w)))
    phrase = r"$|G_e({2}j)| = \sqrt{{{17}}}/|({2}j - p_1)({2}j - p_2)|$"
    md.design(phrase, [w, abs(num2) ** 2, w, w])
    formula = abs(num2) / abs((1j * w - fast) ** 2)
    explorer = sinusoid.compute(w, fast, fast, -4.0, False, False)["predicted"]
    md.holds("Compare with the\n   sympy formula", np.isclose(formula, explorer),
             f"formula {formula:.4g}, explorer {explorer:.4g}")
    # 3. the integrator
    md.design(r"slide $\omega \to {0.2}$", omega.min)
    G_i = ns.after("cell-14")["G_i"]
    zeros_i = np.roots(G_i.num[0][0])
    md.design(r"vanishes as $\omega \to {0}$", np.abs(zeros_i).min())
    p3 = sliders["p3"].value
    integ = ns.after("cell-14")
    A_i, B_i = integ["A_i"], integ["B_i"]
    ratio = [abs(sinusoid_error(A_i, B_i, ctrlnb.acker(A_i, B_i, [*poles, p3]), integ["M_i"], x,
                                E=integ["B_ref"]).amplitude)
             / abs(error_gain(A, B, lec["K"], np.eye(2), x)) for x in grid]
    md.less(r"$|j\omega/(j\omega - p_3)| < {1}$", max(ratio))
    md.holds("the integrator multiplies the error by",
             np.allclose(ratio, np.abs(1j * grid / (1j * grid - p3))), "another factor")
    on_slider(md, r"Move $p_3$ toward ${0}$", sliders["p3"])
    # 4. the feedforward with a wrong stiffness
    md.states(r"(say ${5}$ instead", "suggestion")
    md.design(r"instead of ${3}$)?", -A[1, 0] / B[1, 0])
    md.states(r"(Notebook {07} meets", "course")


@check("05-cell-26")
def _summary(md, ns):
    """Summary: u_d, G_e, the two residual amplitudes, the errata."""
    lec, integ = ns.after("cell-10"), ns.after("cell-14")
    A, B, w = lec["A"], lec["B"], lec["w"]
    c_r, c_rd, _ = _u_d(A, B)
    sym = ns.after("cell-04")
    num = sp.Poly(-sp.fraction(sp.factor(sym["G_e"]))[0], sym["s"]).all_coeffs()
    md.design(r"$u_d = \ddot r + {2}\dot r + {3}r$ ($r", [c_rd, c_r])
    md.design(r"$G_e(s) = -(s^2 + {2}s + {3})/\big", [float(num[1] / num[0]),
                                                      float(num[2] / num[0])])
    md.exact(r"${0.404}$ at", lec["err"].amplitude, lec["amp"])
    md.design(r"at $\omega = {2}$ for poles", w)
    md.design(r"for poles ${-2}, {-3}$,", np.sort(lec["poles"].real)[::-1])
    md.exact(r"${0.181}$ with the integrator", integ["err_i"].amplitude, integ["amp_i"])
    md.design(r"(poles ${-2}, {-3}, {-4}$)", np.sort(integ["poles_i"].real)[::-1])
    md.design(r"only the error at $\omega = {0}$", np.abs(np.roots(integ["G_i"].num[0][0])).min())
    md.states(r"missing $-K$ ({5.1})", "course")
    md.design(r"is $\sin {2}t$ (5.2)", w)
    md.states(r"is $\sin 2t$ ({5.2})", "course")


# --------------------------------------------------------------------------- code comments


@comments("05-cell-04")
def _comments_symbolic_plant(md, ns):
    """The sympy cell: G_e(s) of the spring-mass-damper for any poles p1, p2."""
    A_s, B_s = ns["A_s"], ns["B_s"]
    md.design("# x'' + {2}x' + {3}x = u",
              [float(-A_s[1, 1] / B_s[1, 0]), float(-A_s[1, 0] / B_s[1, 0])])


@comments("05-cell-06")
def _comments_lecture_gain(md, ns):
    """The lecture's gain for the poles -2, -3 and |G_e(2j)| three ways."""
    md.design("# [[{3}, {3}]]", ns["K"])
    # the same gain from the symbolic acker of cell-04 at the poles the cell places
    (place,) = ns.run.calls("cell-06", ctrlnb, ("place",))["place"]
    first, second = place.args[2]
    K_sym = ns["K_s"].subs({ns["p1"]: first, ns["p2"]: second})
    md.design("# [[{3}, {3}]]", np.array(K_sym, dtype=float))


@comments("05-fig-sinusoid")
def _comments_time_grid(md, ns):
    """The lecture's simulation of sin 2t without the integrator, on the notes' Tspan."""
    t = ns["t"]
    matlab_grid(md, "# Tspan = {0}:{0.1}:{25}", t)


@comments("05-fig-sinusoid-integrator")
def _comments_integrator_loop(md, ns):
    """The loop with the error integrator: its gain and reference state."""
    md.design("# [[{24}, {23}, {7}]]", ns["K_i"])
    t, r, x_ref = ns["t"], ns["r"], ns["x_ref_i"](ns["t"])
    md.design("# [{0}; sin(wt); w cos(wt)]", np.abs(x_ref[:, 0]).max())
    md.holds("sin(wt); w cos(wt)", np.allclose(x_ref[:, 1], np.sin(ns["w"] * t))
             and np.allclose(x_ref[:, 2], r.diff()(t)), "x_ref,i is not [0; sin wt; w cos wt]")


@comments("05-cell-14")
def _comments_integrator_transfer_function(md, ns):
    """The integrator loop's G_e(s), predicted against simulated."""
    num, den = ns["G_i"].num[0][0], ns["G_i"].den[0][0]
    num, den = num / den[0], den / den[0]
    md.design("# -s(s^2+{2}s+{3}) / (s+{2})(s+{3})(s+{4})",
              [num[1] / num[0], num[2] / num[0], *np.sort(-np.roots(den).real)])
    md.holds("-s(s^2", num[0] < 0 and num[-1] == 0 and num[-2] != 0, f"numerator {num}")


@comments("05-cell-22")
def _comments_zero_crossings(md, ns):
    """Erratum 5.2: counting the zero crossings of the plotted reference."""
    t, r = ns["t"], ns["r"]
    # the samples the cell evaluates r at: the one of the plotted grid it leaves out
    (sampled,) = ns.run.calls("cell-22", None, ("r",))["r"]
    skipped = np.setdiff1d(t, sampled.args[0])
    md.holds("# skip t", skipped.size == 1, f"the cell leaves out t = {skipped} of the grid")
    shown = [skipped[0], r(skipped[:1])[0]] if skipped.size else [np.nan, np.nan]
    md.design("# skip t = {0}, where sin = {0}", shown)
