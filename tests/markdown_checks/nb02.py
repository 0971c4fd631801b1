"""The numbers in the Markdown of ``notebooks/02-regulator.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import builtins
from functools import cache

import numpy as np
import pytest
import sympy as sp

import ctrlnb
from ctrlnb import examples
from ctrlnb.explorers import regulator
from markdown_checks import check, comments, matlab_grid

# --------------------------------------------------------------------------- helpers


def _ackermann_row(A, B, poles) -> np.ndarray:
    """The row that picks the gain out of M_A^{-1} Phi(A): K (M_A^{-1} Phi(A))^{-1}, with K
    from ``ctrlnb.acker`` and Phi(A) = sum c_k A^(n-k) (A^0 = I)."""
    coeffs = np.poly(poles).real
    n = len(coeffs) - 1
    phi = sum(c * np.linalg.matrix_power(A, n - k) for k, c in enumerate(coeffs))
    stacked = np.linalg.inv(ctrlnb.ctrb(A, B)) @ phi
    return (ctrlnb.acker(A, B, poles) @ np.linalg.inv(stacked)).ravel()


def _selector_rows(ns) -> tuple[np.ndarray, np.ndarray]:
    """Ackermann's [0 ... 0 1] for the lecture's double integrator (n = 2) and, for the dots,
    for a third-order plant (the spring-mass-damper with an integrator, n = 3)."""
    lecture = ns.after("f361653c")
    return (_ackermann_row(lecture["A"], lecture["B"], lecture["poles"]),
            _ackermann_row(*examples.smd_with_integrator(), examples.LECTURE_POLES["integrator"]))


def _claim_selector(md, ns, phrase_first: str, phrase_second: str, phrase_one: str):
    """The three numbers of [0 ... 0 1]: the first entry, the one before last, the last."""
    two, three = _selector_rows(ns)
    md.design(phrase_first, two[0], three[0])
    md.design(phrase_second, two[-2], three[1:-1])
    md.design(phrase_one, two[-1], three[-1])


def _shift(x: np.ndarray, step) -> float:
    """The n for which x[k+n] = step(x[k], k) along a discrete run (nan if none of 1, 2, 3)."""
    for n in (1, 2, 3):
        predicted = np.array([step(x[k], k) for k in range(len(x) - n)])
        if np.allclose(x[n:], predicted, rtol=1e-9, atol=1e-12):
            return float(n)
    return np.nan


def _closed_loop_shift(ns) -> float:
    sampled = ns.after("fig-sampled-regulator")
    a_cl = sampled["Ad"] - sampled["Bd"] @ sampled["K_d"]
    return _shift(sampled["res_d"].x, lambda xk, k: a_cl @ xk)


def _open_loop_shift(ns) -> float:
    sampled = ns.after("fig-sampled-regulator")
    res_d, Ad, Bd = sampled["res_d"], sampled["Ad"], sampled["Bd"]
    return _shift(res_d.x, lambda xk, k: Ad @ xk + Bd @ res_d.u[k])


def _final_norm(ns) -> float:
    """|x(8)| of the lecture's regulator run."""
    return float(np.linalg.norm(ns.after("fig-regulator")["res"].x[-1]))


def _x1_modes(ns) -> list[float]:
    """sympy's x_1(t) = [e^{(A-BK)t} x_0]_1 as a sum of modes c e^{r t}: [c1, r1, c2, r2], the
    slower mode first (the text's "3e^{-2t} - 2e^{-3t}" is [3, -2, -2, -3])."""
    closed = ns.after("82c0eabc")
    t, x1 = closed["t_s"], sp.expand(closed["x_sym"][0])
    modes = sorted(((float(sp.diff(e.args[0], t)), float(x1.coeff(e)))
                    for e in x1.atoms(sp.exp)), reverse=True)
    return [number for rate, coefficient in modes for number in (coefficient, rate)]


def _comparison_errors(ns) -> dict[float, tuple[float, float]]:
    """The comparison cell's two errors at each of its steps h: max |x[k] - x(k dt)| with K_d,
    and with K held. The cell keeps only its last step's runs, so its simulators' calls are
    recorded (:meth:`NotebookRun.calls`): per step, two discrete runs (with K_d, with K held)
    and one continuous."""
    log = ns.run.calls("c1e61c12", None, ("simulate_discrete", "simulate_feedback"),
                       watch=("h",))
    discrete, continuous = log["simulate_discrete"], log["simulate_feedback"]
    assert len(discrete) == 2 * len(continuous), f"{len(discrete)}, {len(continuous)} runs"
    errors = {}
    for with_kd, held, exact in zip(discrete[0::2], discrete[1::2], continuous, strict=True):
        assert with_kd.watched["h"] == held.watched["h"] == exact.watched["h"]
        x_c = exact.result.x
        errors[float(exact.watched["h"])] = (float(np.abs(with_kd.result.x - x_c).max()),
                                             float(np.abs(held.result.x - x_c).max()))
    return errors


@cache
def _explorer_sliders() -> dict:
    """The regulator explorer's sliders, by name."""
    return {c.name: c for c in regulator.explorer().controls if hasattr(c, "min")}


def _in_range(md, phrase: str, *sliders):
    """A value the reader is asked to set: inside each slider's range."""
    for s in sliders:
        md.below_about(phrase, s.min)
        md.greater(phrase, s.max)


# --------------------------------------------------------------------------- the cells


@check("02-6ab5e4d2")
def _header(md, ns):
    """What you will learn (only the imports have run under the header)."""
    lecture, run = ns.after("f361653c"), ns.after("fig-regulator")
    md.design("$x[k+{1}] = (A-BK)x[k]$", _closed_loop_shift(ns))
    _claim_selector(md, ns, r"$K = [{0} \cdots 0\ 1]", r"$K = [0 \cdots {0}\ 1]",
                    r"$K = [0 \cdots 0\ {1}]")
    md.design("poles ${-2}, {-3}$ give", lecture["poles"])
    md.design("$K = [{6}, {5}]$", lecture["K"])
    md.design("response from $x_0 = [{1}, {0}]$", run["res"].x[0])


@check("02-f7ec732f")
def _feedback_and_ackermann(md, ns):
    """Sections 1 and 2: the closed loop, stability, Ackermann's formula and its proof."""
    symbolic = ns.after("9d44b069")
    sampled, bad = ns.after("fig-sampled-regulator"), ns.after("7f9cabe6")
    md.exact("the states go to {0} when", _final_norm(ns))
    md.design("$x[k+{1}] = Ax[k] + Bu[k]$", _open_loop_shift(ns))
    md.exact("$ goes to {0} when every", np.linalg.norm(sampled["res_d"].x[-1]))
    bound = md.given("less than {1} (the notes")
    md.holds("**modulus** less than",
             bool(np.all(np.abs(sampled["lam_d"]) < bound) and np.all(np.abs(bad["z_bad"]) > bound)
                  and np.linalg.norm(sampled["res_d"].x[-1]) < 1e-3
                  and np.linalg.norm(bad["res_bad"].x[-1]) > 10),
             f"|z| = {np.abs(sampled['lam_d'])} (decays) and {np.abs(bad['z_bad'])} (diverges)")
    md.states("[notebook {01}]", "course")
    _claim_selector(md, ns, r" {0} & \cdots & 0 & 1\end", r" 0 & \cdots & {0} & 1\end",
                    r" 0 & \cdots & 0 & {1}\end")
    A_s, B_s, K_s = symbolic["A_s"], symbolic["B_s"], symbolic["K_s"]
    p1, p2 = symbolic["p1"], symbolic["p2"]
    md.design("(for $n = {2}$;", A_s.shape[0])
    A_cl = A_s - B_s * K_s
    cayley = (A_cl**2 - (p1 + p2) * A_cl + p1 * p2 * sp.eye(2)).applyfunc(sp.expand)
    residual = max(abs(float(e)) for e in cayley)
    md.design(r"\alpha_0 I = {0}$.", residual)
    md.design(r"$${0} = \Phi(A_", residual)
    # the two steps of the proof, quoted whole (an edited formula no longer matches) and checked
    # with symbolic A, B, K and symbolic coefficients alpha
    md.holds("Expand with $A_{cl}^2 = A^2 - ABK - BKA_{cl}$",
             sp.expand(A_cl**2 - (A_s**2 - A_s * B_s * K_s - B_s * K_s * A_cl)) == sp.zeros(2, 2),
             "A_cl^2 != A^2 - ABK - BK A_cl")
    alpha0, alpha1 = sp.symbols("alpha0 alpha1")
    phi_A = A_s**2 + alpha1 * A_s + alpha0 * sp.eye(2)
    phi_Acl = A_cl**2 + alpha1 * A_cl + alpha0 * sp.eye(2)
    md.holds(r"_{\Phi(A)} - B\,(KA_{cl} + \alpha_1 K) - AB\,K",
             sp.expand(phi_Acl - (phi_A - B_s * (K_s * A_cl + alpha1 * K_s) - A_s * B_s * K_s))
             == sp.zeros(2, 2), "Phi(A_cl) != Phi(A) - B (K A_cl + alpha_1 K) - AB K")
    stacked = sp.Matrix.vstack(K_s * A_cl + alpha1 * K_s, K_s)
    md.holds(r"= \Phi(A) - \begin{bmatrix} B & AB\end{bmatrix}\begin{bmatrix} KA_{cl} + "
             r"\alpha_1 K \\ K\end{bmatrix}",
             sp.expand(sp.Matrix.hstack(B_s, A_s * B_s) * stacked
                       - B_s * (K_s * A_cl + alpha1 * K_s) - A_s * B_s * K_s) == sp.zeros(2, 2),
             "[B AB][K A_cl + alpha_1 K; K] != B (K A_cl + alpha_1 K) + AB K")
    row = (K_s * (symbolic["M_s"].inv() * symbolic["Phi_A"]).inv()).applyfunc(sp.simplify)
    md.design(r"what $[{0}\ \ {1}]$ picks out", [float(e) for e in row])
    md.design(r"{0}&{1}\\-a_0&-a_1\end", [float(e) for e in A_s[0, :]])
    md.holds("symbolic poles", list(A_s[1, :]) == [-symbolic["a0"], -symbolic["a1"]],
             f"A's last row is {list(A_s[1, :])}")
    md.design("$B = [{0}, {1}]^", [float(e) for e in B_s])


@check("02-57c855ec")
def _numeric_cases(md, ns):
    """The three numeric cases of the symbolic gain."""
    (di, _), (smd, _), (pair_plant, _) = ns["cases"]
    md.design("($a_0 = a_1 = {0}$)", *di, -examples.double_integrator()[0][1])
    smd_plant = -examples.spring_mass_damper()[0][1]            # [a0, a1] = [k, c] for m = 1
    md.design("($a_0 = {3}$, $a_1 = {2}$)", smd)
    md.design("($a_0 = {3}$, $a_1 = {2}$)", smd_plant)
    md.design("($a_0 = {3}$, $a_1 = {2}$)", pair_plant)
    md.holds("a complex\npair of poles", bool(np.iscomplexobj(ns["cases"][2][1])
                                              and all(ns["agree"])), "not a complex pair")


@check("02-9d2989b2")
def _lecture_example(md, ns):
    """Section 3: the lecture's double integrator, by hand."""
    A, B, M_A, phi_A, K = ns["A"], ns["B"], ns["M_A"], ns["phi_A"], ns["K"]
    coeffs, poles = ns["coeffs"], ns["poles"]
    md.design("poles ${-2}$ and ${-3}$", poles)
    md.design(r"$A = \begin{{bmatrix}}{0}&{1}\\{0}&{0}\end{{bmatrix}}$", A.ravel())
    md.design(r"$B = \begin{{bmatrix}}{0}\\{1}\end{{bmatrix}}$", B.ravel())
    md.design("(with ${6}I$ where", coeffs[2])
    md.design("they write $+{6}$", coeffs[2])
    md.design(r"AB] = \begin{{bmatrix}}{0}&{1}\\{1}&{0}\end{{bmatrix}},", M_A.ravel())
    md.design(r"(\lambda + {2})(\lambda + {3}) = \lambda^2 + {5}\lambda + {6},",
              [-poles[0], -poles[1], coeffs[1], coeffs[2]])
    md.design(r"A^2 + {5}A + {6}I = \begin{{bmatrix}}{6}&{5}\\{0}&{6}\end{{bmatrix}},",
              [coeffs[1], coeffs[2], *phi_A.ravel()])
    row = _ackermann_row(A, B, poles)
    md.design(r"$$K = \begin{{bmatrix}}{0}&{1}\end{{bmatrix}}\begin{{bmatrix}}{0}&{1}\\{1}&{0}"
              r"\end{{bmatrix}}^{{-1}}\begin{{bmatrix}}{6}&{5}\\{0}&{6}\end{{bmatrix}} = "
              r"\begin{{bmatrix}}{6}&{5}\end{{bmatrix}}.$$",
              [*row, *M_A.ravel(), *phi_A.ravel(), *K.ravel()])


@check("02-bea0a40d")
def _acker_against_place(md, ns):
    """acker against place: both give the lecture's gain."""
    md.design("Both give $K = [{6}, {5}]$", ns["K_acker"])
    md.design("Both give $K = [{6}, {5}]$", ns["K_place"])


@check("02-a7f04e8e")
def _closed_form(md, ns):
    """The closed loop's ODE, its closed form x_1(t) and u(0)."""
    A, B, K, res = ns["A"], ns["B"], ns["K"], ns["res"]
    char = np.poly(A - B @ K)
    t, x1 = ns["t_s"], ns["x_sym"][0]
    ode = sp.diff(x1, t, 2) + char[1] * sp.diff(x1, t) + char[2] * x1
    grid = np.linspace(0, 8, 81)
    residual = np.abs(np.broadcast_to(sp.lambdify(t, ode, "numpy")(grid), grid.shape)).max()
    md.design(r"$\ddot x + {5}\dot x + {6}x = {0}$", [char[1], char[2], residual])
    md.design(r"from $x({0}) = {1}$, $\dot x({0}) = {0}$",
             [res.t[0], res.x[0, 0], res.t[0], res.x[0, 1]])
    c1, r1, c2, r2 = _x1_modes(ns)
    md.design(r"$x_1(t) = {3}e^{{{-2}t}} - {2}e^{{{-3}t}}$", [c1, r1, -c2, r2])
    md.design("$u({0}) = -Kx_0 = {-6}$", [res.t[0], res.u[0, 0]])
    md.holds("agree", bool(np.allclose(res.x[:, 0], ns["x1_exact"])
                           and np.allclose(ns["resp"].states[0], ns["x1_exact"], atol=1e-6)),
             "the simulations and the closed form differ")


@check("02-5cea6cc6")
def _discrete_feedback(md, ns):
    """Section 4: the sampled plant and the discrete poles e^{p dt}."""
    md.design("$x[k+{1}] = A_d x[k] + B_d u[k]$", _open_loop_shift(ns))
    stable_p = md.given(r"p < {0} \iff |z|")
    stable_z = md.given(r"\iff |z| < {1}$")
    dt = ns["dt"]
    p = np.concatenate([np.asarray(ns["poles"], dtype=complex),
                        np.log(ns.after("7f9cabe6")["z_bad"]) / dt, [0.5, -0.01 + 3j]])
    same = (p.real < stable_p) == (np.abs(np.exp(p * dt)) < stable_z)
    # and the notebook's discrete design: the poles of Ad - Bd K_d are e^{p dt} of its p
    placed = np.sort_complex(ns["lam_d"])
    mapped = np.sort_complex(np.exp(np.asarray(ns["poles"], dtype=complex) * dt))
    md.holds("corresponds to the discrete pole", bool(np.all(same) and np.allclose(placed, mapped)),
             f"Re p and |e^(p dt)| for p = {p}; z = {placed} against e^(p dt) = {mapped}")
    md.design(r"with $\Delta t = {0.1}$:", dt)
    # the rates of the placed discrete poles: z = e^{p dt}, so p = log(z) / dt
    rates = np.sort(np.log(ns["lam_d"]).real / dt)[::-1]
    md.design(r"$z_{{1,2}} = e^{{{-2}\Delta t}}, e^{{{-3}\Delta t}}$", rates)
    sample_times = ns.after("fig-sampled-regulator")["res_d"].t
    md.design(r"with $\Delta t = {0.1}$:", np.unique(np.diff(sample_times).round(12)))


@check("02-1bb40f59")
def _sampled_error(md, ns):
    """How the sampled response's error shrinks with dt, with K_d and with K held."""
    errors = _comparison_errors(ns)
    steps = tuple(errors)
    # the modes the sampled loop shares with the continuous one: z = e^{p dt} of both
    sampled = ns.after("fig-sampled-regulator")
    rates = np.sort(np.log(sampled["lam_d"]).real / sampled["dt"])[::-1]
    continuous = np.sort(np.linalg.eigvals(ns["A"] - ns["B"] @ ns["K"]).real)[::-1]
    phrase = r"sequences $e^{{{-2}k\Delta t}}$ and" "\n" r"$e^{{{-3}k\Delta t}}$"
    md.design(phrase, rates)
    md.design(phrase, continuous)
    md.design(r"from $\Delta t = {0.05}$ to", steps[-2])
    md.design(r"to ${0.01}$, five times", steps[-1], ns["h"])
    md.holds("five times smaller", abs(steps[-2] / steps[-1] - 5) < 1e-9,
             f"{steps[-2]} / {steps[-1]}")
    md.about("it falls about {5.5} times", errors[steps[-2]][1] / errors[steps[-1]][1])
    pairs = list(zip(steps[:-1], steps[1:], strict=True))
    md.holds("shrinks like $\\Delta t^2$",
             all(abs(errors[a][0] / errors[b][0] / (a / b) ** 2 - 1) < 0.2 for a, b in pairs),
             str({h: e[0] for h, e in errors.items()}))
    md.holds("still falls faster",
             all(errors[a][1] / errors[b][1] > a / b for a, b in pairs[:2]),
             str({h: e[1] for h, e in errors.items()}))


@check("02-a98164dc")
def _notes_discrete_test(md, ns):
    """The notes' discrete test (|Re z| < 1) accepts poles that diverge."""
    z_bad, res_bad = ns["z_bad"], ns["res_bad"]
    bound = md.given('(A-BK)$ are less than {1}")')
    md.holds("would accept", bool(np.all(np.abs(z_bad.real) < bound)), f"z = {z_bad}")
    md.design(r"$z = {0.5} \pm", z_bad.real)
    md.design(r"\pm {0.95}j$", np.abs(z_bad.imag))
    md.holds("diverge", bool(np.all(np.abs(z_bad) > 1)
                             and np.linalg.norm(res_bad.x[-1]) > 10 * np.linalg.norm(res_bad.x[0])),
             f"|z| = {np.abs(z_bad)}, |x[40]| = {np.linalg.norm(res_bad.x[-1]):.3g}")


@check("02-7d67aa53")
def _erratum_single_input(md, ns):
    """Erratum 2.1: Ackermann's formula is for a single input."""
    A, B, B_two, K_two, poles = ns["A"], ns["B"], ns["B_two"], ns["K_two"], ns["poles"]
    _claim_selector(md, ns, r"$K = [{0} \;\dots", r"\dots\; {0} \;\; 1]", r"\;\; {1}]")
    works = []
    for b in (B, B_two):
        try:
            ctrlnb.acker(A, b, poles)
        except ctrlnb.ControlInputError:
            continue
        works.append(b.shape[1])
    md.design("($m = {1}$)", works)
    placed = np.sort(ctrlnb.closed_loop_poles(A, B_two, K_two).real)[::-1]
    md.design("the poles at ${-2}, {-3}$ with", placed)
    md.design(r"${2} \times {2}$ gain", K_two.shape)
    md.holds("`ctrlnb.acker` refuses", B_two.shape[1] not in works, "acker took B_two")


@check("02-b056747e")
def _erratum_regulation(md, ns):
    """Erratum 2.2: the first synthesis task is regulation."""
    res = ns["res"]
    md.states("synthesis {1}. Regularization {2}. Set-point tracking {3}. Tracking {4}. "
              "Trajectory", "notes")
    md.exact(r"$x(t) \to {0}$", _final_norm(ns))
    md.design("leaves $x_0 = [{1}, {0}]$", res.x[0])
    md.exact("and reaches {0}, while", _final_norm(ns))
    md.states("(notebook {03})", "course")
    md.states(r"\neq {0}$.", "convention")                   # what a set point is


@check("02-868ca2ad")
def _erratum_phi_constant(md, ns):
    """Erratum 2.3: the constant term of Phi(A) is 6I."""
    A, coeffs, K = ns["A_di"], np.poly(ns["poles"]), ns["K"]
    identity = np.linalg.matrix_power(A, 0)                     # the constant term's A^0
    md.design("is ${6}I$, not", coeffs[2])
    md.design("not ${6}$.**", coeffs[2])
    matrix = r"\begin{{bmatrix}}{0}&{1}\\{0}&{0}\end{{bmatrix}}"
    eye = r"\begin{{bmatrix}}{1}&{0}\\{0}&{1}\end{{bmatrix}}"
    md.design(r"$\Phi(A) = A^2 + {5}A + {6} = " + matrix + "^2 + {5}" + matrix + " + {6}" + eye
             + "$",
             [coeffs[1], coeffs[2], *A.ravel(), coeffs[1], *A.ravel(), coeffs[2],
              *identity.ravel()])
    md.design(r"*Correct:* $\Phi(A) = A^2 + {5}A + {6}I$.", coeffs[1:])
    md.design("step uses ${6}I$ and", coeffs[2])
    md.design("and $K = [{6}, {5}]$, and so", K)
    added = np.unique(ns["phi"] - (A @ A + coeffs[1] * A))      # the loop's last phi: + 6
    md.design("adds {6} to *every* entry", added)
    wrong = np.sort(ctrlnb.closed_loop_poles(A, ns["B_di"], ns["K_phi"]).real)
    md.holds("places other poles", not np.allclose(wrong, np.sort(ns["poles"])),
             f"poles {wrong}")


@check("02-581dd7fe")
def _explore(md, ns):
    """Section 6: the explorer."""
    zeta, wn = 0.7, 3.0
    pair = regulator.design_poles("complex", 0.0, 0.0, zeta, wn)
    md.design(r"$s^2 + {2}\zeta\omega_n s", -pair.sum().real / (zeta * wn))
    data = regulator.compute("real", *ns["poles"], zeta, wn)
    md.design("from\n$x_0 = [{1}, {0}]$", data["x"][0])


@check("02-bbc26721")
def _try_this(md, ns):
    """Try this: the explorer's prompts, dt and the spring-mass-damper."""
    s = _explorer_sliders()
    defaults = {name: slider.value for name, slider in s.items()}
    # 1. p2 stays at its start value, p1 moves from its start to 0 and +0.5
    md.design("Keep $p_2 = {-3}$", defaults["p2"])
    md.design("move $p_1$ from ${-2}$", defaults["p1"])
    _in_range(md, "towards ${0}$", s["p1"])
    _in_range(md, "$+{0.5}$.", s["p1"])
    unstable = regulator.compute("real", 0.5, defaults["p2"], defaults["zeta"], defaults["wn"])
    md.holds("Then move it to", "warning" in unstable, "no warning for p1 = +0.5")
    # 2. both poles at -8: |u(0)| = p1 p2 = 64
    _in_range(md, "both poles at ${-8}$", s["p1"], s["p2"])
    both = md.given("both poles at ${-8}$")
    fast = regulator.compute("real", both, both, defaults["zeta"], defaults["wn"])
    md.design("The peak $|u|$ is {64}", fast["peak_u"], abs(fast["u"][0, 0]))
    md.design("that $|u({0})| =", fast["t"][0])
    md.holds("Fast poles cost effort", bool(np.isclose(abs(fast["u"][0, 0]), both * both)),
             f"|u(0)| = {abs(fast['u'][0, 0]):.4g}, p1 p2 = {both * both:g}")
    md.design("for $x_0 = [{1}, {0}]$", fast["x"][0])
    # 3. complex pair, wn = 3, zeta from 0.1 to 1.5; K = [wn^2, 2 zeta wn]
    _in_range(md, r"fix $\omega_n = {3}$", s["wn"])
    _in_range(md, r"from {0.1} to 1.5.", s["zeta"])
    _in_range(md, r"from 0.1 to {1.5}.", s["zeta"])
    ends = (md.given(r"from {0.1} to 1.5."), md.given(r"from 0.1 to {1.5}."))
    md.holds("slide $\\zeta$", all(abs(v / s["zeta"].step - round(v / s["zeta"].step)) < 1e-9
                                   for v in ends), f"{ends} off the slider's steps")
    zeta, wn = 0.7, md.given(r"fix $\omega_n = {3}$")
    K_pair = regulator.compute("complex", 0.0, 0.0, zeta, wn)["K"]
    md.design(r"\ {2}\zeta\omega_n]$", K_pair[0, 1] / (zeta * wn))
    md.holds("against the plot's label", abs(K_pair[0, 0] - wn**2) < 1e-9, f"K = {K_pair}")
    # 4. coarser steps in section 4
    md.states("In section {4} set", "course")
    md.states("(Or add {0.5} and {1} to the list", "suggestion")
    # 5. the spring-mass-damper with the lecture's poles
    md.design("with poles ${-2}, {-3}$. You", ns["poles"])
    md.design("should get $K = [{3}, {3}]$",
              ctrlnb.acker(*examples.spring_mass_damper(), ns["poles"]))
    md.states("the start of notebook {03}.", "course")


@check("02-093bec72")
def _summary(md, ns):
    """Summary (no code under it: the variables are the notebook's last)."""
    lecture, run = ns.after("f361653c"), ns.after("fig-regulator")
    sampled, bad = ns.after("fig-sampled-regulator"), ns.after("7f9cabe6")
    bound = md.given("discrete: $|z| < {1}$")
    md.holds("discrete:", bool(np.all(np.abs(sampled["lam_d"]) < bound)
                               and np.all(np.abs(bad["z_bad"]) > bound)),
             f"|z| = {np.abs(sampled['lam_d'])} and {np.abs(bad['z_bad'])}")
    _claim_selector(md, ns, r"$K = [{0} \cdots 0\ 1]M", r"$K = [0 \cdots {0}\ 1]M",
                    r"$K = [0 \cdots 0\ {1}]M")
    md.design("with poles ${-2}, {-3}$:", lecture["poles"])
    md.design(r"$M_A = \begin{{bmatrix}}{0}&{1}\\{1}&{0}\end{{bmatrix}}$",
         lecture["M_A"].ravel())
    md.design(r"$\Phi(A) = \begin{{bmatrix}}{6}&{5}\\{0}&{6}\end{{bmatrix}}$",
         lecture["phi_A"].ravel())
    md.design("$K = [{6}, {5}]$, and", lecture["K"])
    c1, r1, c2, r2 = _x1_modes(ns)
    md.design(r"$x_1 = {3}e^{{{-2}t}} - {2}e^{{{-3}t}}$", [c1, r1, -c2, r2])
    md.design("from $x_0 = [{1}, {0}]$.", run["res"].x[0])
    md.exact(r"($x \to {0}$)", _final_norm(ns))
    md.design(r"$\Phi(A)$ is ${6}I$.", lecture["coeffs"][2])


# --------------------------------------------------------------------------- code comments


@comments("02-f361653c")
def _comments_lecture_by_hand(md, ns):
    """The lecture's steps by hand: its poles and the coefficients of Phi."""
    A, B, K = ns["A"], ns["B"], ns["K"]
    md.design("# ({-2}, {-3})", ns["poles"])
    md.design("# ({-2}, {-3})", sorted(np.linalg.eigvals(A - B @ K).real, reverse=True))
    md.design("# [{1}, {5}, {6}]", ns["coeffs"])
    md.design("# [{1}, {5}, {6}]", np.poly(A - B @ K).real)      # of the gain it gives


@comments("02-fig-regulator")
def _comments_lecture_grid(md, ns):
    """The lecture's simulation: the notes' time grid Tspan = 0:0.1:8."""
    for t in (ns["t"], ns["res"].t):
        matlab_grid(md, "# Tspan = {0}:{0.1}:{8}", t)


@comments("02-fig-sampled-regulator")
def _comments_sampled_span(md, ns):
    """The sampled regulator's plot: the discrete run's time span."""
    t = ns["res_d"].t
    md.design("# {0} to {8} s", [t[0], t[-1]])


def _printed_gain(ns, residue: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """What the cell's ``print("place: K =", ...)`` prints for the gain (its second argument),
    recorded from the cell's own call (:meth:`NotebookRun.calls`), and the ``K_two`` it printed.

    With ``residue``, the cell runs with a ``ctrlnb.place`` whose entries that round to 0 are
    that residue instead (``-1e-17``, which rounds to -0.0): place's gain for this plant has no
    negative zero to print, so this is how the cell's own print expression shows what it does
    with one."""
    with pytest.MonkeyPatch.context() as mp:
        if residue is not None:
            place = ctrlnb.place

            def place_with_residue(*args, **kwargs):
                K = np.asarray(place(*args, **kwargs), dtype=float)
                return np.where(np.round(K, 4) == 0, residue, K)

            mp.setattr(ctrlnb, "place", place_with_residue)
        made = ns.run.calls(ns.cell, builtins, ("print",), watch=("K_two",))["print"]
    (call,) = [c for c in made if str(c.args[0]).startswith("place: K")]
    return np.asarray(call.args[1]), np.asarray(call.watched["K_two"])


@comments("02-9eab40b2")
def _comments_two_inputs(md, ns):
    """Erratum 2.1's two-input plant, and the print of place's gain."""
    B_two, force = ns["B_two"], ns["B"][:, 0]                  # the double integrator's force
    columns = range(B_two.shape[1])
    md.design("# input {1} drives x1'", [j + 1 for j in columns
                                        if B_two[0, j] != 0 and B_two[1, j] == 0])
    md.design("input {2} is the force", [j + 1 for j in columns
                                        if np.allclose(B_two[:, j], force)])
    printed, K_two = _printed_gain(ns)
    assert np.array_equal(K_two, ns["K_two"]), (K_two, ns["K_two"])
    md.design("# + {0.0} prints", printed - K_two.round(4))
    # the same print, once place's zero entries are a residue that rounds to -0.0
    printed, K_two = _printed_gain(ns, residue=-1e-17)
    rounded = K_two.round(4)
    zero = rounded == 0
    md.design("# + {0.0} prints", printed - rounded)
    md.design("a rounded {-0.0} as", rounded[zero])
    md.design("-0.0 as {0.0}", printed[zero])
    md.holds("prints a rounded", bool(zero.any()) and bool(np.all(np.signbit(rounded[zero])))
             and not np.any(np.signbit(printed[zero]))
             and all(str(v) == "0.0" for v in printed[zero]),
             f"place's gain {K_two.tolist()} rounds to {rounded.tolist()} and prints as "
             f"{[str(v) for v in printed.ravel()]}")


@comments("02-c37022b9")
def _comments_phi_constant(md, ns):
    """Erratum 2.3: Phi(A) both ways."""
    A, B = ns["A_di"], ns["B_di"]
    md.design("# [{0} {1}] M_A^-1", ns["to_last_row"] @ ctrlnb.ctrb(A, B))
    md.design("# [{0} {1}] M_A^-1", _ackermann_row(A, B, ns["poles"]))
    added = np.unique(ns["phi"] - (A @ A + np.poly(ns["poles"])[1] * A))   # the loop's last phi
    md.design("# + {6}: every entry", added)
