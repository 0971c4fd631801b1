"""The numbers in the Markdown of ``notebooks/03-set-point-error.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import numpy as np
import sympy as sp

import ctrlnb
from ctrlnb.explorers import set_point
from markdown_checks import check, comments, matlab_grid


def _rerun(ns, cell: str, names: tuple[str, ...], watch: tuple[str, ...] = ()) -> dict:
    """Every call of ``ctrlnb.<name>`` that the code cell ``cell`` makes, by name: a list of
    (args, result, the cell's variables ``watch`` at the call), for the values a cell passes
    as literals or loop variables (the table's c and poles, the plants of a loop):
    :meth:`NotebookRun.calls`."""
    return {name: [(c.args, c.result, c.watched) for c in made]
            for name, made in ns.run.calls(cell, ctrlnb, names, watch).items()}


def _gain_table(ns) -> dict[str, np.ndarray]:
    """The table under "Larger gains shrink the error" (cell 03-12), as the cell computes it:
    its factors c, the closed-loop poles of each gain it places, k1 and e_1,ss."""
    log = _rerun(ns, "03-12", ("acker", "steady_state_error"), watch=("c",))
    A, B = ns.after("03-06")["A"], ns.after("03-06")["B"]
    c = np.array([w["c"] for _, _, w in log["acker"]], dtype=float)
    K = [K for _, K, _ in log["acker"]]
    cl = np.array([np.sort(ctrlnb.closed_loop_poles(A, B, Kc).real)[::-1] for Kc in K])
    e1 = np.array([e[0] for _, e, _ in log["steady_state_error"]])
    assert len(e1) == len(c), "one e_1,ss per gain"
    return {"c": c, "cl": cl, "k1": np.array([Kc[0, 0] for Kc in K]), "e1": e1, "K": K}


def on_slider(md, phrase: str, slider):
    """A value the text suggests to try lies strictly inside the slider's range."""
    md.less(phrase, slider.min)
    md.greater(phrase, slider.max)


def _sliders() -> dict:
    """The set-point explorer's controls (cell 03-23, not run by the tests), by name."""
    return {c.name: c for c in set_point.explorer().controls}


def _symbolic(ns) -> dict:
    """The numbers of the symbolic e_1,ss (cell 03-04), in both of the text's forms:
    ``-3 x_des / (p1 p2)`` and ``-3 x_des / (3 + k1)``."""
    sym = ns.after("03-04")
    K_s, e1, p1, p2, x_des = (sym[n] for n in ("K_s", "e_ss_s", "p1", "p2", "x_des"))
    e1 = e1[0]
    over_poles = sp.simplify(e1 * p1 * p2 / x_des)            # -3, free of p1, p2, x_des
    k1 = sp.Symbol("k1")
    (p1_of_k1,) = sp.solve(sp.Eq(K_s[0], k1), p1)
    num, den = sp.fraction(sp.together(sp.simplify(e1.subs(p1, p1_of_k1))))
    scale = den.coeff(k1)                                     # den = scale (k1 + const)
    num, den = sp.expand(num / scale), sp.expand(den / scale)
    product = sp.Symbol("P")                                  # k1 < 0 for p1 p2 < P0
    (k1_zero,) = sp.solve(K_s[0].subs(p1, product / p2), product)
    return {"over_poles": float(over_poles), "free": not over_poles.free_symbols,
            "over_k1": float(sp.simplify(num / x_des)), "k1_den": float(den.subs(k1, 0)),
            "k1_den_ok": sp.simplify(den - den.subs(k1, 0) - k1) == 0,
            "k1_const": -float(K_s[0].subs({p1: 0, p2: 0})),
            "k2_const": -float(K_s[1].subs({p1: 0, p2: 0})),
            "e2": float(sym["e_ss_s"][1]), "k1_zero": float(k1_zero),
            "stiffness": float(sp.expand(-(sym["A_s"] - sym["B_s"] * K_s)[1, 0] - K_s[0]))}


def _zero_error_plants(ns) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(A, A x_des, e_ss) of the plants of cell 03-19 with no spring (A's stiffness entry 0:
    the double integrator and the spring-mass-damper without a spring), as the cell computes
    them; the text says these track x_des with zero error."""
    log = _rerun(ns, "03-19", ("steady_state_error",))
    out = [(args[0], args[0] @ np.asarray(args[3], dtype=float), e)
           for args, e, _ in log["steady_state_error"] if args[0][1, 0] == 0]
    return out


def _no_spring_kinds(plants) -> set[str]:
    """Which of the two unsprung plants the text names are among ``plants``: the double
    integrator (no damper either) and a spring-mass-damper without a spring (a damper)."""
    return {"double integrator" if A[1, 1] == 0 else "damper only" for A, _, _ in plants}


@check("03-03-00")
def _header(md, ns):
    """What you will learn: the lecture's example, as the cell under "The lecture's example"
    computes it (only the imports have run under the header)."""
    lecture = ns.after("03-06")
    md.design("poles ${-2}, {-3}$", sorted(lecture["poles"], reverse=True))
    md.design(r"$K = [{3},\ {3}]$", lecture["K"])
    md.design(r"settling at ${2}$ instead", lecture["xd"][0] + lecture["e_num"][0])
    md.design(r"instead of ${4}$", lecture["xd"][0])


@check("03-03-02")
def _derivation(md, ns):
    """Derivation: the error dynamics and e_ss = -(A-BK)^-1 A x_des for the spring-mass-damper."""
    lecture, final = ns.after("03-06"), ns.after("03-10")
    A, B, K, xd, e_num = (lecture[n] for n in ("A", "B", "K", "xd", "e_num"))
    Acl = A - B @ K
    md.states(r"($\dot x_{{des}} = {0}$)", "convention")       # what "constant" means
    e_end = final["res_long"].x[-1] - xd                     # e at t = 20
    md.design(r"$\dot e = {0}$:", Acl @ e_end + A @ xd)
    md.design(r"$${0} = (A-BK)", Acl @ e_num + A @ xd)
    md.greater(r"no eigenvalue at ${0}$", np.abs(np.linalg.eigvals(Acl)))
    unsprung = _zero_error_plants(ns)
    md.design(r"$A\,x_{{des}} = {0}$. For", *[Axd for _, Axd, _ in unsprung])
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$", -A[1, [1, 0]] / B[1, 0])
    md.design(r"$x_{{des}} = [x_{{des}},\ {0}]$", xd[1])
    md.design(r"$A\,x_{{des}} = [{0},\ {-3}x_{{des}}]$", A @ xd / xd[0])
    md.design(r"spring force ${3}x_{{des}}$", -(A @ xd)[1] / B[1, 0] / xd[0])
    md.holds("so $e$ cannot be zero", abs(e_num[0]) > 1e-6, f"e_ss = {e_num}")


@check("03-03-05")
def _symbolic_error(md, ns):
    """The symbolic k_1, k_2 and e_1,ss, and the lecture's numbers in them."""
    sym = _symbolic(ns)
    lecture = ns.after("03-06")
    poles, xd = lecture["poles"], lecture["xd"]
    md.design(r"$k_1 = p_1p_2 - {3}$", sym["k1_const"])
    md.design(r"$k_2 = -(p_1+p_2) - {2}$", sym["k2_const"])
    md.design(r"-\frac{{{3}\,x_{{des}}}}{{p_1 p_2}}", -sym["over_poles"])
    md.design(r"-\frac{{{3}\,x_{{des}}}}{{{3} + k_1}}", [-sym["over_k1"], sym["k1_den"]])
    md.design(r"e_{{2,ss}} = {0} .$$", sym["e2"])
    md.design(r"stiffness ${3} + k_1$", sym["stiffness"])
    md.design(r"For $p_1 = {-2}$, $p_2 = {-3}$ and $x_{{des}} = {4}$", [*poles, xd[0]])
    md.holds("depends only on the product", sym["free"] and sym["k1_den_ok"],
             "e_1,ss p1 p2 / x_des still holds a symbol")
    md.design(r"= {-12/6} = -2$", lecture["e_sym"][0])
    md.design(r"= -12/6 = {-2}$", lecture["e_sym"][0], lecture["e_num"][0], lecture["e_ct"][0])
    md.holds("half the set\npoint", np.isclose(lecture["e_num"][0], -xd[0] / 2),
             f"e_1,ss = {lecture['e_num'][0]:.4g} for x_des = {xd[0]:g}")


@check("03-03-07")
def _lecture_example(md, ns):
    """The lecture's example: the simulated set-point response."""
    res, K, poles, xd = ns["res"], ns["K"], ns["poles"], ns["xd"]
    md.design(r"Poles ${-2}, {-3}$ give", sorted(poles, reverse=True))
    md.design(r"Poles ${-2}, {-3}$ give", sorted(ns["eig"].real, reverse=True))
    md.design(r"give $K = [{3},\ {3}]$", K)
    md.design(r"$x_0 = {0}$ with", res.x[0])
    md.design(r"$x_{{des}} = {4}$ over", xd[0])
    md.close(r"settles at ${2}$ —", res.x[-1, 0])
    md.holds("half the desired value", np.isclose(res.x[-1, 0] / xd[0], 0.5, atol=1e-3),
             f"x1(5) = {res.x[-1, 0]:.4g} of x_des = {xd[0]:g}")


@check("03-03-09")
def _simulation_agrees(md, ns):
    """The simulation agrees with the formula: x1(5), the transient, u(0) and u's end."""
    A, B, K, res, long, x_ss = (ns[n] for n in ("A", "B", "K", "res", "res_long", "x_ss"))
    md.design(r"x_{{des}} + e_{{1,ss}} = {2}$", x_ss[0], long.x[-1, 0])
    dev_5 = abs(res.x[-1, 0] - x_ss[0])
    md.less(r"(within ${1e-3}$ at", dev_5)
    md.design(r"at $t = {5}$, where", res.t[-1])
    # the transient x1 - x1_ss as a sum of the two modes, fitted on the simulation
    lam = np.sort(np.linalg.eigvals(A - B @ K).real)[::-1]           # -2, -3
    modes = np.exp(np.outer(res.t, lam))
    coef = np.linalg.lstsq(modes, res.x[:, 0] - x_ss[0], rcond=None)[0]
    md.design(r"${-6}e^{{{-2}t}} + {4}e^{{{-3}t}}$", [coef[0], lam[0], coef[1], lam[1]])
    md.about("about\n${3e-4}$;", abs(np.exp(lam * res.t[-1]) @ coef), dev_5)
    dev_20 = np.abs(long.x[-1] - x_ss).max()
    md.less(r"to ${1e-8}$ at", dev_20)
    md.design(r"at $t = {20}$)", long.t[-1])
    md.design(r"$u({0}) = k_1x_{{des}} = {12}$", [res.t[0], res.u[0, 0]])
    md.design(r"x_{{des}} = {12}$ and", K[0, 0] * ns["xd"][0])
    md.close(r"settles at ${6}$:", res.u[-1, 0], long.u[-1, 0])
    md.design(r"force ${3}x_1$", -A[1, 0] / B[1, 0])
    md.design(r"at $x_1 = {2}$, which", x_ss[0])


@check("03-03-11")
def _larger_gains(md, ns):
    """Larger gains shrink the error, but never remove it: poles -2c, -3c."""
    A, B, xd = ns["A"], ns["B"], ns["xd"]
    table = _gain_table(ns)
    c, cl, k1, e1 = table["c"], table["cl"], table["k1"], table["e1"]
    md.design(r"(poles ${-2}c, -3c$)", cl[:, 0] / c)
    md.design(r"(poles $-2c, {-3}c$)", cl[:, 1] / c)
    md.design(r"$p_1p_2 = {6}c^2$", cl.prod(axis=1) / c**2)
    md.design(r"$e_{{1,ss}} = {-2}/c^2$", e1 * c**2)
    md.design(r"for $x_{{des}} = {4}$", xd[0])
    slope, const = np.polyfit(c**2, k1, 1)
    md.design(r"$k_1 = {6}c^2 - {3}$", [slope, -const])
    tenfold = [(i, j) for i in range(len(c)) for j in range(len(c)) if np.isclose(c[j], 10 * c[i])]
    md.holds("ten times faster poles give a hundred times smaller error",
             bool(tenfold) and all(np.isclose(e1[i] / e1[j], 100) for i, j in tenfold),
             f"c = {c}, e_1,ss = {e1}")
    Kc = table["K"][1]                                       # the table's second row
    r = ctrlnb.simulate_feedback(A, B, Kc, [0.0, 0.0], ns["t"], x_ref=xd)
    md.design(r"$u({0}) = k_1 x", r.t[0])
    # u(0) = k1 x_des, and k1 grows like c^2, as fast as e_1,ss shrinks
    like_c2 = abs((k1[-1] / k1[-2]) / (c[-1] / c[-2]) ** 2 - 1) < 0.05
    md.holds("grow just as fast", bool(np.isclose(r.u[0, 0], Kc[0, 0] * xd[0]) and like_c2),
             f"u(0) = {r.u[0, 0]:.4g}, k1 x_des = {Kc[0, 0] * xd[0]:.4g}, k1 = {k1} for c = {c}")


@check("03-03-13")
def _no_finite_gain(md, ns):
    """Symbolically: e_1,ss tends to zero only as c grows without bound."""
    sym = ns.after("03-04")
    zero = md.given(r"$e_{{1,ss}} = {0}$ has no solution")
    solutions = sp.solve(sp.Eq(sym["e_ss_s"][0], zero), sym["p1"])
    md.holds("has no solution", solutions == [], f"solutions p1 = {solutions}")
    md.holds("tends to zero", sp.limit(ns["e1_c"], ns["c"], sp.oo) == 0,
             f"limit {sp.limit(ns['e1_c'], ns['c'], sp.oo)}")


@check("03-03-18")
def _erratum_zero_error(md, ns):
    """Erratum 3.2: the error is zero when A x_des = 0 (double integrator, no spring)."""
    unsprung = _zero_error_plants(ns)
    zero_x = [Axd for _, Axd, _ in unsprung]
    A, xd = ns["A"], ns["xd"]                            # the spring-mass-damper's, cell 03-06
    md.design(r"zero when $A\,x_{{des}} = {0}$.**", *zero_x, errors=[e for _, _, e in unsprung])
    md.states('the steady state error is not {0}"', "notes")
    md.greater(r"$A\,x_{{des}} \neq {0}$; when", np.abs(A @ xd).max())
    md.design(r"($A\,x_{{des}} = {0}$) proportional", *zero_x)
    md.states(r"notebook {02} (and", "course")
    md.holds("and a spring-mass-damper without a spring",
             _no_spring_kinds(unsprung) == {"double integrator", "damper only"},
             f"the unsprung plants of the cell: {[A_i.tolist() for A_i, _, _ in unsprung]}")
    md.design(r"$A\,[x_{{des}},\ {0}]^T", xd[1])
    md.design(r"]^T = {0}$: nothing", *zero_x)
    e_smd = ctrlnb.steady_state_error(A, ns["B"], ns["K"], xd)
    md.holds("is non-zero only when", abs(e_smd[0]) > 1e-6, f"e_ss = {e_smd}")


@check("03-03-20")
def _erratum_no_finite_gain(md, ns):
    """Erratum 3.3: no finite gain drives the error to zero; the feedforward u_ss does."""
    A, B, K, xd, u_ss = (ns[n] for n in ("A", "B", "K", "xd", "u_ss"))
    sym = _symbolic(ns)
    md.states(r"driving the error to {0} will", "notes")
    md.greater(r"$A\,x_{{des}} \neq {0}$ the error", np.abs(A @ xd).max())
    md.design(r"B\,u_{{ss}} = {0}$ (here", A @ xd + B[:, 0] * u_ss)
    needed = np.linalg.lstsq(B, -A @ xd, rcond=None)[0][0]        # A x_des + B u = 0
    md.design(r"(here $u_{{ss}} = {3}x_{{des}}$)", u_ss / xd[0], needed / xd[0])
    md.states(r"(notebook {04})", "course")
    md.design(r"$e_{{1,ss}} = {-3}x_{{des}}/({3}+k_1)$", [sym["over_k1"], sym["k1_den"]])
    md.holds("Zero error needs a different structure",
             np.isclose(ns["r_ff"].x[-1, 0], xd[0], atol=1e-6),
             f"x1(20) = {ns['r_ff'].x[-1, 0]:.6g} with the feedforward")
    e_k2 = [ctrlnb.steady_state_error(A, B, np.array([[3.0, k2]]), xd)[0] for k2 in (3.0, 30.0)]
    md.holds("does not depend on $k_2$ at all", np.isclose(*e_k2),
             f"e_1,ss = {e_k2[0]:.4g} for k2 = 3, {e_k2[1]:.4g} for k2 = 30")


@check("03-03-24")
def _try_this(md, ns):
    """Try this: the poles, the set point and the feedforward to try on the explorer."""
    sliders = _sliders()
    lecture = ns.after("03-06")
    poles, xd, A, B = lecture["poles"], lecture["xd"], lecture["A"], lecture["B"]
    sym = _symbolic(ns)
    # 1. the same p1 p2 as the lecture's poles
    on_slider(md, r"$p_1 = {-1}$, $p_2", sliders["p1"])
    on_slider(md, r"$p_2 = {-6}$ against", sliders["p2"])
    same = [md.given(r"$p_1 = {-1}$, $p_2"), md.given(r"$p_2 = {-6}$ against")]
    md.design(r"against ${-2}, {-3}$", sorted(poles, reverse=True))
    md.holds("Keep $p_1 p_2$ fixed", np.isclose(np.prod(same), np.prod(poles)),
             f"p1 p2 = {np.prod(same):g} against {np.prod(poles):g}")
    # 2. both poles at the sliders' end
    ends = [sliders["p1"].min, sliders["p2"].min]
    md.design(r"sliders' end, ${-8}$", ends)
    md.design(r"sliders stop at ${-8}$", ends)
    band = md.given(r"below {1} %") / 100
    e_end = set_point.compute(*ends, xd[0])
    md.holds("The sliders stop at", abs(e_end["e_ss"][0]) / xd[0] > band,
             f"|e1_ss| / x_des = {abs(e_end['e_ss'][0]) / xd[0]:.3g} at the sliders' end")
    md.design(r"$e_{{1,ss}} = {-3}x_{{des}}/(p_1p_2)$", sym["over_poles"])
    md.design(r"What is $u({0})$ then?", e_end["t"][0])
    # 3. p1 p2 < 3: k1 < 0
    md.design(r"$p_1p_2 < {3}$", sym["k1_zero"])
    # the mark of p1 drawn offline for this step: the one with p1 p2 < 3 (-1 is step 1's)
    (mark,) = [m for m in sliders["p1"].marks if m * poles[1] < sym["k1_zero"]]
    md.design(r"e.g. ${-0.8}$ and", mark)
    on_slider(md, r"e.g. ${-0.8}$ and", sliders["p1"])
    md.design(r"and ${-3}$: now", poles[1])
    low = set_point.compute(mark, poles[1], xd[0])
    md.less(r"now $k_1 < {0}$", low["K"][0, 0])
    md.holds("why does it move *away* from the set point", low["x"][-1, 0] < low["x"][0, 0],
             f"x1 from {low['x'][0, 0]:g} to {low['x'][-1, 0]:.3g}, x_des = {xd[0]:g}")
    # 4. x_des = 0
    on_slider(md, r"Set $x_{{des}} = {0}$", sliders["x_des"])
    # 6. the feedforward of cell 03-21, u_ss = 3 x_des
    u_ss = ns.after("03-21")["u_ss"]
    md.design(r"keep $u_{{ss}} = {3}x_{{des}}$", u_ss / xd[0],
              np.linalg.lstsq(B, -A @ xd, rcond=None)[0][0] / xd[0])
    md.states(r"(Notebook {04}'s", "course")


@check("03-03-25")
def _summary(md, ns):
    """Summary: e_1,ss for the spring-mass-damper, the lecture's poles, the zero-error plants."""
    sym = _symbolic(ns)
    lecture = ns.after("03-06")
    xd = lecture["xd"]
    md.design(r"$e_{{1,ss}} = {-3}x_{{des}}/(p_1p_2) = {-3}x_{{des}}/({3}+k_1)$",
              [sym["over_poles"], sym["over_k1"], sym["k1_den"]])
    md.design(r"poles ${-2}, {-3}$", sorted(lecture["poles"], reverse=True))
    md.design(r"($K = [{3},\ {3}]$)", lecture["K"])
    x1 = ns.after("fig-set-point")["res"].x[-1, 0]
    md.holds("leave $x_1$ at half the set point", np.isclose(x1 / xd[0], 0.5, atol=1e-3),
             f"x1(5) = {x1:.4g}")
    # the error against the pole product over the table's rows: the slope of log|e| on log(p1 p2)
    rows = _gain_table(ns)
    slope = np.polyfit(np.log(rows["cl"].prod(axis=1)), np.log(np.abs(rows["e1"])), 1)[0]
    md.design(r"like ${1}/(p_1p_2)$", -slope)
    md.design(r"$A\,x_{{des}} = {0}$ (e.g. the double integrator)",
             *[Axd for _, Axd, _ in _zero_error_plants(ns)])


# --------------------------------------------------------------------------- code comments


@comments("03-03-01")
def _comments_tidy(md, ns):
    """The imports and ``tidy``: what it prints for the two values the comment names."""
    values = np.array([md.given("so that {-0.0} and"), md.given("and {1e-17} both")])
    printed = [str(v) for v in ns["tidy"](values)]
    md.design("both print as {0}", [float(p) for p in printed])
    md.holds("both print as", all(p == "0.0" for p in printed),
             f"tidy({values.tolist()}) prints {printed}")


@comments("03-03-04")
def _comments_companion_plant(md, ns):
    """The symbolic spring-mass-damper: its ODE's coefficients."""
    A_s, B_s = ns["A_s"], ns["B_s"]
    md.design("# x'' + {2} x' + {3} x = u", [float(-A_s[1, 1] / B_s[1]),
                                              float(-A_s[1, 0] / B_s[1])])


@comments("03-03-06")
def _comments_lecture_poles(md, ns):
    """The lecture's set-point design: its poles."""
    md.design("# ({-2}, {-3})", ns["poles"])
    md.design("# ({-2}, {-3})", sorted(ctrlnb.closed_loop_poles(ns["A"], ns["B"], ns["K"]).real,
                                       reverse=True))


@comments("03-fig-set-point")
def _comments_lecture_grid(md, ns):
    """The lecture's simulation: the notes' time grid 0:0.1:5 and axis([0 5 0 5])."""
    for t in (ns["t"], ns["res"].t):
        matlab_grid(md, "# {0}:{0.1}:{5}", t)
    ax = ns["ax1"]
    md.design("# axis([{0} {5} {0} {5}])", [*ax.get_xlim(), *ax.get_ylim()])


@comments("03-03-17")
def _comments_general_gain(md, ns):
    """Erratum 3.1: the substitution, with a general gain row."""
    md.design("# a {1} x {2} row", ns["K_gen"].shape)
    md.design("# a {1} x {2} row", [ns["B_s"].shape[1], ns["A_s"].shape[0]])    # m x n


@comments("03-03-21")
def _comments_feedforward(md, ns):
    """Erratum 3.3: the feedforward u_ss balances the spring."""
    A, B, xd = ns["A"], ns["B"], ns["xd"]
    md.design("# A x_des + B u_ss = {0}", A @ xd + B[:, 0] * ns["u_ss"])
