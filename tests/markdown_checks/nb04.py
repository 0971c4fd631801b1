"""The numbers in the Markdown of ``notebooks/04-integral-action.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import ast
import functools

import control as ct
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
import sympy as sp

import ctrlnb
from ctrlnb import examples
from ctrlnb.explorers import integral
from markdown_checks import check, comments, matlab_grid


@functools.cache
def _sliders() -> dict:
    """The integral explorer's sliders by name (the cell that shows it is not run)."""
    return {c.name: c for c in integral.explorer().controls if hasattr(c, "min")}


def _constants(ns):
    """The constants of the notebook's characteristic polynomial and Routh conditions, as the
    text writes them: s^3 + (c2 + k2) s^2 + (c1 + k1) s + kI; c2 + k2 > z1, kI > z2,
    (f2 + k2)(f1 + k1) > kI."""
    kI, k1, k2 = ns["kI"], ns["k1"], ns["k2"]
    lead, a2, a1, a0 = ns["char_poly"].all_coeffs()
    assert sp.expand(lead - 1) == 0 and sp.expand(a0 - kI) == 0, ns["char_poly"]
    assert sp.diff(a2, k2) == 1 and sp.diff(a1, k1) == 1, ns["char_poly"]
    c2, c1 = float(a2.subs(k2, 0)), float(a1.subs(k1, 0))
    cond = ns["conditions"]
    z1, z2 = float(cond[0].rhs), float(cond[1].rhs)
    by_gain = {f.free_symbols.pop(): f for f in cond[2].lhs.as_ordered_factors()}
    f2, f1 = float(by_gain[k2].subs(k2, 0)), float(by_gain[k1].subs(k1, 0))
    return c2, c1, z1, z2, f2, f1


def _routh_bound(ns, K):
    """k_I on the Routh boundary for K's k1, k2: from the notebook's condition, and where the
    eigenvalues of the closed loop cross the imaginary axis."""
    k1, k2 = ns["k1"], ns["k2"]
    routh = float(ns["conditions"][2].lhs.subs({k1: K[0, 1], k2: K[0, 2]}))
    A_aug, B_aug = ns["A_aug"], ns["B_aug"]

    def growth(ki):
        return np.linalg.eigvals(A_aug - B_aug @ [[ki, K[0, 1], K[0, 2]]]).real.max()

    crossing = scipy.optimize.brentq(growth, K[0, 0], 10 * routh, xtol=1e-10)
    return routh, crossing


@check("04-04-00")
def _header(md, ns):
    """What you will learn: the lecture's poles and gain, as the cell under "Check" places them."""
    placed = ns.after("04-09")
    md.design(r"poles ${-2}, {-3}, {-4}$", sorted(placed["poles"], reverse=True))
    md.design(r"($K = [{24},\ {23},\ {7}]$ with", placed["K"])
    md.design(r"($K = [{24},\ {23},\ {7}]$ with", placed["K_acker"])


@check("04-04-02")
def _derivation(md, ns):
    """Derivation: the augmented system, against the matrices ctrlnb builds and the notes'."""
    A, A_aug, B_aug, B_ref = ns["A"], ns["A_aug"], ns["B_aug"], ns["B_ref"]
    A_notes, B_notes = ns["A_notes"], ns["B_notes"]
    long = ns.after("04-13")
    K, xd, res, res_long = long["K"], long["xd"], long["res"], long["res_long"]
    md.states("Notebook {03} showed", "course")
    C = A_aug[0, 1:]                                    # the integrator row: e_I' = C x - r
    md.design(r"position, $C = [{1},\ {0}]$, and", C)
    md.design(r"{0} & C \\ 0 & A", A_aug[0, 0])
    md.design(r"0 & C \\ {0} & A", A_aug[1:, 0])
    md.design(r"{0} \\ B", B_aug[0])
    md.design(r"r \\ {0}", B_ref[1:])
    # the e_I entry of the reference: u = -K (z - z_ref) with z_ref = [e_ref, x_des, 0]
    z = res.x
    e_ref = (res.u[:, 0] + z @ K[0] - K[0, 1] * xd) / K[0, 0]
    md.design(r"- \begin{{bmatrix}} {0} \\ x_", e_ref)
    md.design(r"Cx - r \to {0}$", res_long.x[-1, 1] - xd)
    spring = -K[0, 0] * res_long.x[-1, 0] / xd          # -k_I e_I / x_des at the end
    md.design(r"the spring force ${3}x", spring, stiffness=-A[1, 0])
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$", [-A[1, 1], -A[1, 0]])
    md.design(r"with $C = [{1},\ {0}]$ this", C)
    md.design(r"{0} & {1} & {0} \\ {0} & {0} & {1} \\ {0} & {-3} & {-2}", A_notes)
    md.design(r"{0} & {1} & {0} \\ {0} & {0} & {1} \\ {0} & {-3} & {-2}", A_aug)
    md.design(r"\begin{{bmatrix}} {0} \\ {0} \\ {1} \end", B_notes)
    md.design(r"\begin{{bmatrix}} {0} \\ {0} \\ {1} \end", B_aug)
    md.design(r"-x_{{des}} \\ {0} \\ {0} \end", B_ref[1:])
    md.design(r"= [-I;\ {0}]$", B_ref[1:])
    md.design(r"whose first row is {0}, so", B_notes[0], B_aug[0])


@check("04-04-06")
def _routh_hurwitz(md, ns):
    """The characteristic polynomial and the Routh-Hurwitz conditions, against sympy's."""
    c2, c1, z1, z2, f2, f1 = _constants(ns)
    md.design(r"= s^3 + ({2} + k_2)\,s^2 + ({3} + k_1)\,s + k_I .$$", c2, c1)
    md.holds("The integral gain $k_I$ is the constant coefficient",
             sp.expand(ns["char_poly"].all_coeffs()[-1] - ns["kI"]) == 0, str(ns["char_poly"]))
    md.design(r"Routh array is" + "\n" + r"${1},\ a_2", float(ns["routh"][0]))
    md.design(r"$${2} + k_2 > {0}, \qquad k_I > {0}, \qquad ({2} + k_2)({3} + k_1) > k_I .$$",
             [c2, z1, z2, f2, f1])


@check("04-04-08")
def _check_place(md, ns):
    """Check: place, acker and python-control agree; the Routh boundary at the lecture's K."""
    md.design(r"the same $K = [{24},\ {23},\ {7}]$", ns["K"])
    md.design(r"the same $K = [{24},\ {23},\ {7}]$", ns["K_acker"])
    md.design(r"the same $K = [{24},\ {23},\ {7}]$", ns["K_ct"])
    A_aug, B_aug, poles = ns["A_aug"], ns["B_aug"], ns["poles"]
    md.holds("ctrlnb's `place` returns python-control's gain",
             np.array_equal(ctrlnb.place(A_aug, B_aug, poles),
                            np.asarray(ct.place(A_aug, B_aug, poles)) + 0.0),
             f"ctrlnb.place: {ctrlnb.place(A_aug, B_aug, poles).tolist()}, control.place: "
             f"{np.asarray(ct.place(A_aug, B_aug, poles)).tolist()}")
    eig = np.linalg.eigvals(A_aug - B_aug @ ns["K"])
    md.holds("the closed-loop eigenvalues are the poles asked for",
             np.allclose(np.sort_complex(eig), np.sort_complex(poles), rtol=1e-6),
             f"eig(A_aug - B_aug K) = {eig}, poles {poles}")
    _, _, _, _, f2, f1 = _constants(ns)
    routh, crossing = _routh_bound(ns, ns["K"])
    md.design(r"$k_I = ({2}+k_2)({3}+k_1) = {234}$", [f2, f1, routh])
    md.design(r"({3}+k_1) = {234}$", [f1, crossing])
    md.holds("Routh conditions agree with the eigenvalues",
             ns["routh_ok"] == ns["eig_ok"], f"{ns['routh_ok']} and {ns['eig_ok']}")


@check("04-04-10")
def _lecture_example(md, ns):
    """The lecture's example: set point, start, poles."""
    md.design(r"$x_{{des}} = {4}$", ns["xd"])
    md.design(r"$x_0 = {0}$", ns["res"].x[0])
    md.design(r"poles ${-2}, {-3}, {-4}$", sorted(ns["poles"], reverse=True))
    md.states("Unlike notebook {03}", "course")
    final = ns.after("04-13")["res_long"].x[-1, 1] - ns["xd"]
    md.holds("goes\nto the set point itself", abs(final) < 1e-6, f"x1(20) - x_des = {final:.3g}")


@check("04-04-12")
def _integrator_settles(md, ns):
    """Under the lecture's example: the residual error at t = 5, the settled integrator, u,
    and the zero of the transfer function from x_des to x1."""
    A, B, K, xd = ns["A"], ns["B"], ns["K"], ns["xd"]
    res, res_long = ns["res"], ns["res_long"]
    md.design("At $t = {5}$ the", res.t[-1])
    above = res.x[-1, 1] - xd
    md.exact(r"still ${1e-3}$ above", above)
    md.holds("above", above > 0, f"x1(5) - x_des = {above:.3g}")
    later = ns.after("04-15")
    e_03 = ctrlnb.steady_state_error(A, B, later["K_P"], [xd, 0.0])[0]     # notebook 03's loop
    # exactly -3 x_des / (3 + k1) = -2: "rounds to it" would also pass -1.5 or -2.5
    md.design(r"error of ${-2}$ in notebook 03", e_03)
    md.states(r"in notebook {03}. The", "course")
    spring = -K[0, 0] * res_long.x[-1, 0] / xd                              # -k_I e_I / x_des
    md.design("the spring force\n${3}x", spring, stiffness=-A[1, 0])
    md.design(r"$k_1x_{{des}} = {23} \cdot {4} = {92}$", [K[0, 1], xd, res.u[0, 0]])
    md.design(r"settles at ${12} = {3}x", [res_long.u[-1, 0], res_long.u[-1, 0] / xd])
    md.design(r"settles at $12 = {3}x", -A[1, 0])
    md.holds("overshoots the set point", res_long.x[:, 1].max() > xd,
             f"peak x1 = {res_long.x[:, 1].max():.4g}")
    md.holds("all three poles are real", bool(np.all(ns["eig"].imag == 0)), str(ns["eig"]))
    # the transfer function from x_des to x1 of u = -K (z - [0, x_des, 0]), with gains symbolic
    s, kI, k1, k2 = ns["s"], ns["kI"], ns["k1"], ns["k2"]
    b = sp.Matrix(ns["B_notes"].astype(int)) * ns["K_s"] * sp.Matrix([0, 1, 0]) \
        + sp.Matrix(ns["B_ref"].astype(int))
    G = (sp.Matrix([[0, 1, 0]]) * (s * sp.eye(3) - ns["A_cl_s"]).inv() * b)[0]
    num, den = sp.fraction(sp.cancel(sp.together(G)))
    den_p = sp.Poly(den, s)
    lead = den_p.all_coeffs()[0]
    num, den_p = sp.expand(num / lead), sp.Poly(sp.expand(den / lead), s)
    md.holds("$(k_1s + k_I)/", sp.expand(num - (k1 * s + kI)) == 0, str(num))
    _, a2, a1, a0 = den_p.all_coeffs()
    md.design(r"(s^3 + ({2} + k_2)s^2 + ({3} + k_1)s + k_I)$", [a2.subs(k2, 0), a1.subs(k1, 0)])
    numeric = _zero_of_x1(ns["A_aug"] - ns["B_aug"] @ K,
                          ns["B_aug"] @ K @ [[0], [1], [0]] + ns["B_ref"])
    md.design(r"$-k_I/k_1 = {-24/23}$", numeric)
    md.holds("slower than\nevery pole", abs(numeric) < np.abs(ns["eig"]).min(),
             f"zero {numeric:.4g}, poles {ns['eig']}")


def _zero_of_x1(A_cl, b) -> float:
    """The one finite zero of x1 / x_des for the closed loop z' = A_cl z + b x_des."""
    c = np.array([[0.0, 1.0, 0.0]])
    n = A_cl.shape[0]
    # invariant zeros: the finite generalised eigenvalues of [[A, b], [c, 0]] against diag(I, 0)
    M = np.block([[A_cl, b], [c, np.zeros((1, 1))]])
    N = np.block([[np.eye(n), np.zeros((n, 1))], [np.zeros((1, n + 1))]])
    w = scipy.linalg.eigvals(M, N)
    finite = w[np.isfinite(w)]
    assert finite.size == 1, finite
    return float(finite[0].real)


@check("04-04-14")
def _disturbance(md, ns):
    """Zero steady-state error under a constant disturbance: notebook 03's gain, d, the span."""
    md.states("(notebook {03}'s", "course")
    md.design(r"$K = [{3},\ {3}]$", ns["K_P"])
    md.design(r"Here $d = {-3}$, over", ns["d"])
    md.design(r"over {20} s:", ns["t_long"][-1])
    md.holds("the disturbance adds to the error",
             abs(ns["e_P"][0]) > abs(ctrlnb.steady_state_error(ns["A"], ns["B"], ns["K_P"],
                                                               [ns["xd"], 0.0])[0]),
             f"e_ss = {ns['e_P'][0]:.3g} with d")


@check("04-04-18")
def _erratum_integrator_row(md, ns):
    """Erratum 4.1: the integrator row is C, not 1."""
    A, B, A_aug, B_aug, B_ref = ns["A"], ns["B"], ns["A_aug"], ns["B_aug"], ns["B_ref"]
    md.states("The integrator row is C, not {1}.", "notes")
    md.states(r"{0} & {1} \\ {0} & A", "notes")
    md.states(r"\begin{{bmatrix}} {0} \\ B \end{{bmatrix}} U", "notes")
    md.states(r'x_{{des}} \\ {0} \end{{bmatrix}}$"; then', "notes")
    md.design(r"{0} & C \\ 0 & A", A_aug[0, 0])
    md.design(r"0 & C \\ {0} & A", A_aug[1:, 0])
    md.design(r"[{0};\ B]\,u", B_aug[0])
    md.design(r"[r;\ {0}]$", B_ref[1:])
    md.states('the "{1}" is the identity', "notes")
    A_all, B_all, _ = ctrlnb.augment_integrator(A, B, np.eye(2))               # C = I
    md.holds("**uncontrollable**", not ctrlnb.is_controllable(A_all, B_all), "controllable")
    modes = ctrlnb.uncontrollable_modes(A_all, B_all)
    md.design(r"uncontrollable mode at $s = {0}$", modes)
    # every equilibrium of x' = A x + B u: the null space of [A B]; its x2 entries
    equilibria = scipy.linalg.null_space(np.hstack([A, B]))
    md.design(r"$x_2 = \dot x_1 = {0}$", equilibria[1])
    md.design(r"\neq {0}$ is never", equilibria[1])
    md.states('the "{1}" has the wrong size', "notes")
    md.design(r"its $[{0}\ {1}\ {0}]$ row", ns["A_notes"][0])
    md.design(r"is $[{0}\ C]$", A_aug[0, 0])
    md.design(r"with $C = [{1},\ {0}]$, which", A_aug[0, 1:])
    md.holds("which is controllable", ctrlnb.is_controllable(A_aug, B_aug), "uncontrollable")
    velocity = A[0]                                     # x1' = A[0] x (B's first row is 0)
    assert B[0, 0] == 0, B
    md.design(r"($C = [{0},\ {1}]$)", velocity)
    A_v, B_v, _ = ctrlnb.augment_integrator(A, B, [velocity])
    md.design(r"same mode at $s = {0}$", ctrlnb.uncontrollable_modes(A_v, B_v))


@check("04-04-20")
def _explore(md, ns):
    """Explore: when the explorer's load switches on."""
    md.design("switches on at $t = {6}$ s", integral.T_DISTURBANCE)


@check("04-04-22")
def _try_this(md, ns):
    """Try this: the explorer's settings, the Routh bound and notebook 03's loop."""
    A, B, K, xd = ns["A"], ns["B"], ns["K"], ns["xd"]
    sliders = _sliders()
    for phrase in ("on, set $d = {5}$ and", "then $d = {-5}$."):
        md.greater(phrase, sliders["d"].max)
        md.less(phrase, sliders["d"].min)
    for pole in ("p1", "p2", "p3"):
        md.greater(r"(e.g. ${-0.5}$)", sliders[pole].max)
        md.less(r"(e.g. ${-0.5}$)", sliders[pole].min)
    md.design(r"Keep $k_1 = {23}$, $k_2 = {7}$", K[0, 1:])
    routh, crossing = _routh_bound(ns, K)
    md.design(r"past ${234}$, the Routh bound", routh, eigenvalues=crossing)
    md.greater("(and {233}, 235)", routh, eigenvalues=crossing)
    md.less("(and 233, {235})", routh, eigenvalues=crossing)
    md.design(r"exactly at $k_I = {234}$?", routh, eigenvalues=crossing)
    by_index = ctrlnb.augment_integrator(A, B, C=1)
    by_row = ctrlnb.augment_integrator(A, B, C=[[0, 1]])
    md.holds("does the same", all(np.array_equal(a, b) for a, b in zip(by_index, by_row,
                                                                        strict=True)),
             "C=1 and C=[[0, 1]] differ")
    md.states("counting states from {0}", "convention")
    md.states("with notebook {03}'s gain", "course")
    K_P = ns["K_P"]
    md.design(r"gain for ${-2}, {-3}$", sorted(ctrlnb.closed_loop_poles(A, B, K_P).real,
                                                reverse=True))
    md.design(r"gain for ${-2}, {-3}$", sorted(examples.LECTURE_POLES["set_point"],
                                                reverse=True))
    md.design("after $t = {6}$ s vanish", integral.T_DISTURBANCE)
    d_max = sliders["d"].max
    md.design("the slider's end at {10}:", d_max)
    md.design("set $d = {10}$ and check", d_max)

    def error(d):
        return ctrlnb.steady_state_error(A, B, K_P, [xd, 0.0], disturbance=d)[0]

    vanishes = scipy.optimize.brentq(error, -100.0, 100.0, xtol=1e-12)
    md.holds("It lies just beyond the slider's end", d_max < vanishes < 1.5 * d_max,
             f"the error vanishes at d = {vanishes:.4g}")
    u_ss = np.linalg.lstsq(B, -A @ [xd, 0.0], rcond=None)[0][0]    # A x_des + B u_ss = 0
    md.design(r"$u_{{ss}} = {3}x", u_ss / xd, vanishes / xd)
    md.states("of notebook {03}.", "course")


@check("04-04-23")
def _summary(md, ns):
    """Summary: the augmented matrices, the lecture's gain, the polynomial and its conditions."""
    last = ns.after("04-15")
    A_aug, B_aug = last["A_aug"], last["B_aug"]
    md.design(r"{0} & C \\ 0 & A", A_aug[0, 0])
    md.design(r"0 & C \\ {0} & A", A_aug[1:, 0])
    md.design(r"= [{0};\ B]$", B_aug[0])
    md.design(r"the poles ${-2}, {-3}, {-4}$", sorted(last["poles"], reverse=True))
    md.design(r"give $K = [{24},\ {23},\ {7}]$", last["K"])
    md.design(r"give $K = [{24},\ {23},\ {7}]$", last["K_acker"])
    md.design(r"$\dot e_I = {0}$ forces", last["res_long"].x[-1, 1] - last["xd"],
             disturbed=last["with_I"].x[-1, 1] - last["xd"])
    c2, c1, z1, z2, f2, f1 = _constants(last)
    md.design(r"$s^3 + ({2}+k_2)s^2 + ({3}+k_1)s + k_I$", [c2, c1])
    md.design(r"$2+k_2 > {0}$, $k_I > {0}$", [z1, z2])
    md.design(r"iff ${2}+k_2", c2)
    md.design(r"$({2}+k_2)({3}+k_1) > k_I$", [f2, f1])
    md.states('The notes\' "{1}" in', "notes")


# --------------------------------------------------------------------------- code comments


@comments("04-04-07")
def _comments_target_polynomial(md, ns):
    """The sympy cell matching the characteristic polynomial to the target's."""
    roots = sorted((float(r) for r in sp.roots(ns["target"].as_expr(), ns["s"])), reverse=True)
    md.design("# poles {-2}, {-3}, {-4}", roots)


@comments("04-04-09")
def _comments_lecture_poles(md, ns):
    """The lecture's design: its poles."""
    md.design("# ({-2}, {-3}, {-4})", sorted(ns["poles"], reverse=True))


@comments("04-04-01")
def _comments_tidy(md, ns):
    """The setup cell: what ``tidy`` does to a negative zero and a rounding residue."""
    tidy = ns["tidy"]
    negative_zero, residue = md.given("so that {-0.0} and"), md.given("and {1e-17} both")
    md.design("both print as {0}", tidy(negative_zero), tidy(residue))
    printed = [str(tidy(v)) for v in (negative_zero, residue)]
    raw = [str(v) for v in (negative_zero, residue)]
    md.holds("print as", printed == ["0.0", "0.0"] and all(r != "0.0" for r in raw),
             f"{raw} print as {printed}")


@comments("04-04-03")
def _comments_augmented(md, ns):
    """The augmented matrices: the tracked output, the notes' sizes, the reference term."""
    A_aug, A_notes, B_ref = ns["A_aug"], ns["A_notes"], ns["B_ref"]
    md.design("# C = [{1}, {0}]: track x1", A_aug[0, 1:])        # the integrator row is C
    md.design("# the notes' {3} x {3} matrices", A_notes.shape)
    md.design("# the notes' {3} x {3} matrices", A_aug.shape)
    md.design("- [x_des;{0};{0}]", (B_ref * ns["xd"]).ravel()[1:])
    # and the vector the cell's e_I' line subtracts (it keeps only the first row of the result)
    subtracted = _subtracted_in_eI_dot(ns)
    md.design("- [x_des;{0};{0}]", subtracted[1:])
    md.holds("- [x_des;0;0]", np.isclose(subtracted[0], ns["xd"])
             and np.allclose(-B_ref.ravel() * ns["xd"], subtracted),
             f"the cell subtracts {subtracted.tolist()}, B_ref x_des = "
             f"{(B_ref.ravel() * ns['xd']).tolist()}")


def _subtracted_in_eI_dot(ns) -> np.ndarray:
    """The vector the setup cell's ``eI_dot = (A_notes @ z - [...])[0]`` subtracts, evaluated
    from the cell's own expression with its variables (only its first entry reaches
    ``eI_dot``, so no value of the run shows the others)."""
    (line,) = [node for node in ast.walk(ast.parse(ns.run.code[ns.cell]))
               if isinstance(node, ast.Assign) and [ast.unparse(t) for t in node.targets]
               == ["eI_dot"]]
    value = line.value
    assert isinstance(value, ast.Subscript) and isinstance(value.value, ast.BinOp) \
        and isinstance(value.value.op, ast.Sub), ast.unparse(value)
    expression = ast.Expression(value.value.right)
    return np.asarray(eval(compile(expression, "eI_dot's subtrahend", "eval"), dict(ns)),
                      dtype=float).ravel()


@comments("04-fig-integral-action")
def _comments_lecture_run(md, ns):
    """The lecture's simulation: the notes' time grid and the reference term."""
    t, B_ref = ns["t"], ns["B_ref"]
    matlab_grid(md, "# {0}:{0.1}:{5}", t)
    (run,) = ns.run.calls("fig-integral-action", ctrlnb, ("simulate_feedback",))[
        "simulate_feedback"]
    term = (np.asarray(run.kwargs["E"]) * run.kwargs["disturbance"]).ravel()   # E w
    md.design("= -[x_des; {0}; {0}]", term[1:])
    md.design("= -[x_des; {0}; {0}]", (B_ref * ns["xd"]).ravel()[1:])
    md.holds("= -[x_des; 0; 0]", np.isclose(term[0], -ns["xd"]),
             f"E w = {term.tolist()} for x_des = {ns['xd']}")


@comments("04-04-15")
def _comments_disturbance(md, ns):
    """The disturbance run: notebook 03's gain, without an integrator."""
    K_P = ns["K_P"]
    md.design("# [{3}, {3}], no integrator", K_P)
    md.holds("no integrator", K_P.shape == ns["B"].T.shape, f"K_P is {K_P.shape}")


@comments("04-04-19")
def _comments_integrator_row(md, ns):
    """The three choices of C, and the notes' "1" read as a scalar: the top right block the
    cell's ``np.block`` is given (recorded as the cell runs again; the call raises)."""
    given = []
    block = np.block

    def recorded(arrays):
        given.append(arrays)
        return block(arrays)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(np, "block", recorded)
        ns.run.calls(ns.cell, ctrlnb, ("augment_integrator",))     # the cell, run again
    ((e_I, one), _), = given                                       # [[0, "1"], [0, A]]
    e_I, one = np.asarray(e_I), np.asarray(one)
    md.design('# "{1}" read as a number', one.ravel())
    md.holds("read as a number", one.shape == (1, 1) and e_I.shape == (1, 1),
             f"the top row's blocks are {e_I.shape} (e_I) and {one.shape} (the \"1\")")
