"""The numbers in the Markdown of ``notebooks/07-actuator-dynamics.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import functools
import re

import numpy as np
import sympy as sp
from matplotlib.figure import Figure
from scipy.optimize import brentq

import ctrlnb
from ctrlnb import examples, plotting
from ctrlnb.explorers import actuator
from ctrlnb.frequency import sinusoid_error
from markdown_checks import check, comments, matlab_grid

PRIME = "(a')"           # the case (a') of Erratum 7.2
OMEGA_CHECK = 1.0       # "at other frequencies the two differ": one other frequency


# --------------------------------------------------------------------------- helpers


def _k_u(A) -> float:
    """The actuator bandwidth of an augmented system: A[3, 3] = -K_u."""
    return -float(A[3, 3])


def _stiffness(A) -> float:
    return -float(A[2, 1])


def _damping(A) -> float:
    return -float(A[2, 2])


def _trig_coefficients(expr, w, t):
    """(cos, sin) coefficients of ``a w cos(wt) + (b - w^2) sin(wt)``: a and b (the 2 and 3
    of ``-w^2 sin + 2 w cos + 3 sin``)."""
    expr = sp.expand(expr)
    cos_c = sp.simplify(expr.coeff(sp.cos(w * t)) / w)
    sin_c = expr.coeff(sp.sin(w * t)).subs(w, 0)
    return float(cos_c), float(sin_c)


def _amplitudes(ns, k_u: float) -> tuple[float, float, float]:
    """Predicted error amplitudes with the poles re-placed for ``k_u``, as cell 6c7c5dd3:
    u_ref = 0, u_ref = u_ss, and the commanded feedforward."""
    A, B = examples.smd_with_integrator_and_actuator(k_u)
    K = ctrlnb.place(A, B, ns["p"])
    F = [[3, 2 + 3 / k_u, 1 + 2 / k_u, 1 / k_u]]
    return tuple(sinusoid_error(A, B, K, M, ns["r"].omega, E=ns["E"], u_ff=f).amplitude
                 for M, f in ((ns["M_0"], None), (ns["M_uss"], None), (ns["M_uss"], F)))


def _crossover(ns) -> float:
    """The K_u from which the reference u_ss does worse than none (poles re-placed)."""
    def gap(k_u):
        amp = _amplitudes(ns, k_u)
        return amp[1] - amp[0]
    return brentq(gap, 5.0, 50.0, xtol=1e-10)


def _errors(ns) -> dict[str, float]:
    """The predicted error amplitudes of cell 18's cases, by their letter, and at the
    lecture's K_u = 5 with u_ref = 0 ("0") and u_ref = u_ss ("u_ss")."""
    n = ns.after("cell-18")
    amp = {name.split()[0]: sinusoid_error(A_c, n["B"], K_c, M, n["r"].omega, E=n["E"]).amplitude
           for name, (A_c, K_c, _zr, M) in n["cases"].items()}
    amp["0"] = sinusoid_error(n["A"], n["B"], n["K"], n["M_0"], n["r"].omega, E=n["E"]).amplitude
    amp["u_ss"] = amp["(c)"]
    return amp


@functools.cache
def _slider():
    """The explorer's K_u slider (its range, step and marks)."""
    return actuator.explorer().controls[0]


def _drawn_far(poles) -> list[str]:
    """The far poles' labels a pole plot (:class:`ctrlnb.plotting.PolesArtist`, as the
    explorer's) shows for ``poles``: "← -165.25 (off scale)"; none when all are to scale."""
    art = plotting.PolesArtist(Figure().add_subplot(), poles)
    return [label.get_text() for label in art.far_labels if label.get_visible()]


def _threshold(far, lo: float, hi: float) -> float:
    """Where ``far(x)`` turns True between ``lo`` (False) and ``hi`` (True), by bisection."""
    assert not far(lo) and far(hi)
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if far(mid) else (mid, hi)
    return hi


def _far_from(k_lo: float, k_hi: float) -> float:
    """The K_u above which the lecture's gain puts the actuator's pole off the pole plot's
    scale."""
    K = actuator.gain(5.0, "lecture")

    def far(k_u):
        A, B = examples.smd_with_integrator_and_actuator(k_u)
        return bool(_drawn_far(ctrlnb.closed_loop_poles(A, B, K)))
    return _threshold(far, k_lo, k_hi)


def _routh_window(ns) -> list[float]:
    """The K_u where Routh's conditions fail for the gain that ignores the actuator, on the
    notebook's symbolic augmented system (cell 04): the positive roots of the third Hurwitz
    determinant of det(sI - (A_z - B_z K))."""
    Ku, s = ns["Ku"], sp.Symbol("s")
    K_ignore = sp.Matrix(actuator.gain(1.0, "ignore")).applyfunc(sp.nsimplify)
    closed = ns["A_z"] - ns["B_z"] * K_ignore
    a4, a3, a2, a1, a0 = sp.Poly((s * sp.eye(4) - closed).det(), s).all_coeffs()
    assert a4 == 1
    hurwitz3 = sp.factor(a3 * a2 * a1 - a1**2 - a3**2 * a0)
    roots = [sp.nsimplify(x) for x in sp.solve(hurwitz3, Ku) if x.is_real and x > 0]
    return sorted(float(x) for x in roots)


# --------------------------------------------------------------------------- the checks


@check("07-cell-00")
def _header(md, ns):
    """What you will learn (the header): the lecture's example and the five errata."""
    lec, cons = ns.after("cell-07"), ns.after("cell-10")
    md.design(r"($K_u = {5}$, poles", _k_u(lec["A_lec"]), float(lec["B_lec"][3, 0]))
    md.design(r"poles ${-2}, {-3}, {-4}, {-10}$, tracking", lec["p"])
    md.design(r"tracking $\sin {2}t$", lec["r"].omega)
    md.design(r"input vector is $[{0};\ {0};\ {0};\ K_u]$", cons["B"][:3, 0])
    md.design(r"the code's ${-5}$ should", lec["A_lec"][2, 1])
    md.design(r"should be ${-3}$, the law", cons["A"][2, 1])


@check("07-cell-02")
def _derivation(md, ns):
    """Derivation: the augmented system, the lecture's z, u_ss and the residual it leaves."""
    sym, num, lec, cons = (ns.after(c) for c in ("cell-04", "cell-05", "cell-07", "cell-10"))
    A_act, B_act, Ku = sym["A_act"], sym["B_act"], sym["Ku"]
    md.design(r"A & B \\ {0} & -K_u \end", np.array(A_act[2, :2], dtype=float))
    md.holds("a first-order system with bandwidth", A_act[2, 2] == -Ku and B_act[2] == Ku,
              f"u' = {A_act[2, 2]} u + {B_act[2]} u_c")
    md.design(r"\begin{{bmatrix}} {0} \\ K_u \end", np.array(B_act[:2], dtype=float))
    md.design(r"u]$ and $K_u = {5}$:", _k_u(num["A_num"]), float(num["B_num"][3, 0]))
    md.design(r"{0} & {1} & {0} & {0} \\ {0} & {0} & {1} & {0} \\ "
              r"{0} & {-3} & {-2} & {1} \\ {0} & {0} & {0} & {-5} \end", num["A_num"])
    md.design(r"{0} \\ {0} \\ {0} \\ {5} \end", num["B_num"])
    md.design(r"x_{{des}} \\ {0} \\ {0} \\ {0} \end", lec["E"][1:, 0])
    md.design(r"{0} \\ x_", cons["M_uss"][0], cons["M_0"][0])        # the e_I reference
    # u_ss: the u that holds x1 = x_des in the plant x2' = -3 x1 - 2 x2 + u (cell 04's A_p)
    A_p = sym["A_p"]
    md.design(r"+ {2}\dot x_", -float(A_p[1, 1]))
    md.design(r"+ {3}x_", -float(A_p[1, 0]))
    md.design(r"+ {2}\omega\cos\omega t + {3}\sin\omega t$, the",
              _trig_coefficients(sym["u_ss"], sym["w"], sym["t_s"]))
    md.design(r"{0}$ the feedback", cons["M_0"][3])
    md.design(r";\ {0};\ {0};\ {0}]\big)", lec["E"][1:, 0])
    # the residual of e' = (A - BK) e + (A z_ref - z_ref' - [x_des; 0; 0; 0]), u_ref = u_ss
    t_s, x_d, u_ss = sym["t_s"], sym["x_d"], sym["u_ss"]
    z_r = sp.Matrix([0, x_d, sp.diff(x_d, t_s), u_ss])
    residual = sp.simplify(sym["A_z"] * z_r - z_r.diff(t_s) - sp.Matrix([x_d, 0, 0, 0]))
    md.holds("only non-zero row is the last",
             all(residual[k] == 0 for k in range(3))
             and sp.simplify(residual[3] - (-Ku * u_ss - sp.diff(u_ss, t_s))) == 0,
             f"residual {list(residual)}")
    fed = sp.simplify(residual + sym["B_z"] * (u_ss + sp.diff(u_ss, t_s) / Ku))
    md.holds("the feedforward", all(x == 0 for x in fed), f"left {list(fed)}")
    amp = _errors(ns)
    md.close(r"by a factor {3.2} at", amp["0"] / amp["u_ss"])
    md.design(r"$K_u = {5}$; with", _k_u(cons["A"]))


@check("07-cell-06")
def _lecture_example(md, ns):
    """The lecture's example (In [33], In [32]), with its -5 in row 3."""
    A_num = ns.after("cell-05")["A_num"]
    md.states("(In [{33}], In [{32}])", "notes")
    md.design(r"including its ${-5}$ in", ns["A_lec"][2, 1])
    rows = np.argwhere(ns["A_lec"] != A_num)
    md.holds("including its", rows.shape[0] == 1, f"A_lec differs in {rows.tolist()}")
    md.design("in row {3} (see", rows[0, 0] + 1)
    md.states("as In [{19}] and In [{22}] do", "notes")       # Erratum 5.2's legend
    md.design(r"it is $\sin({2}t)$", ns["r"].omega)
    md.states("of [notebook {05}]", "course")


@check("07-cell-09")
def _consistent_plant(md, ns):
    """The lecture's figure, then the consistent plant with and without u_ss."""
    md.design(r"**consistent plant** (${-3}$)", ns["A"][2, 1])
    md.design(r"{0}$ and with", ns["M_0"][3])
    md.holds("three of the four", ns["A_lec"].shape[0] == 4
             and ctrlnb.closed_loop_poles(ns["A_lec"], ns["B_lec"], ns["K_lec"]).size == 4,
             f"{ns['A_lec'].shape[0]} states")


@check("07-5a84fab5")
def _always_better(md, ns):
    """Is u_ref = u_ss always better? The error amplitudes against K_u."""
    md.design(r"at ${-2}, {-3}, {-4}, {-10}$ for each", ns["p"])
    md.design(r"{0}$ it does not depend", ns["M_0"][3])
    k_us = (0.5, 5.0, 17.0, 50.0)
    amps = np.array([_amplitudes(ns, k) for k in k_us])
    md.holds("it does not depend on", np.ptp(amps[:, 0]) < 1e-9,
             f"u_ref = 0 amplitudes {amps[:, 0]} at K_u = {k_us}")
    md.holds("grows with", bool(np.all(np.diff(amps[1:, 1]) > 0)),
             f"u_ref = u_ss amplitudes {amps[1:, 1]} at K_u = {k_us[1:]}")
    md.about(r"from $K_u \approx {17}$ on", _crossover(ns))
    md.holds("removes the error for every", amps[:, 2].max() < 1e-9,
             f"feedforward amplitudes {amps[:, 2]}")
    lecture = _errors(ns)                                     # the consistent plant, K_u = 5
    md.design(r"at the lecture's $K_u = {5}$ the", _k_u(ns.after("cell-18")["A"]))
    md.close(r"by a factor of {3.2}, and", lecture["0"] / lecture["u_ss"])
    md.holds("it makes it worse", amps[3, 1] > amps[3, 0],
             f"at K_u = {k_us[3]}: {amps[3, 1]} with u_ss against {amps[3, 0]} without")


@check("07-cell-15")
def _erratum_input_vector(md, ns):
    """Erratum 7.1: the input vector of the augmented system is [0; 0; 0; K_u]."""
    B, B_one, sym = ns["B"], ns["B_one"], ns.after("cell-04")
    md.design(r"is $[{0};\ {0};\ {0};\ K_u]$.**", B[:3, 0])
    md.design(r"{0} \\ {0} \\ {0} \\ {1} \end", B_one)            # the notes' vector, cell 16
    md.design(r"A & B \\ {0} & -K_u \end", np.array(sym["A_act"][2, :2], dtype=float))
    md.design(r"+ \begin{{bmatrix}} {0} \\ K_u \end", np.array(sym["B_act"][:2],
                                                                        dtype=float))
    md.design(r"{0} \\ {0} \\ {0} \\ K_u \end", np.array(sym["B_z"][:3], dtype=float))
    md.holds("the input term is", sym["B_z"][3] == sym["Ku"], f"B_z[3] = {sym['B_z'][3]}")
    md.design(r"with $K_u = {5}$, $[", _k_u(ns["A"]))
    md.design(r"$[{0};\ {0};\ {0};\ {5}]\,u_c$", B)
    md.design(r"With $[{0};\ {0};\ {0};\ {1}]$ the model", B_one)
    md.design(r"$\dot u = {-5}u + u_c$", ns["act_notes"].A[0, 0])
    md.design(r"DC gain ${1/5}$", ns["ct"].dcgain(ns["act_notes"]))
    moved = ctrlnb.closed_loop_poles(ns["A"], B_one, ns["K"])
    md.holds("lands its poles elsewhere",
             not np.allclose(np.sort(moved.real), np.sort(ns["p"]), atol=0.1),
             f"poles {moved}")


@check("07-cell-17")
def _erratum_stiffness(md, ns):
    """Erratum 7.2: the lecture's code has stiffness -5 where the plant has -3."""
    A, A_lec = ns["A"], ns["A_lec"]
    md.design(r"stiffness ${-5}$ where", A_lec[2, 1])
    md.design(r"plant has ${-3}$.**", A[2, 1])
    md.states("In [{33}]: `A", "notes")
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$", _damping(A), _stiffness(A))
    sym = ns.after("cell-05")
    md.design(r"+ {2}\omega\cos\omega t + {3}\sin\omega t$", _trig_coefficients(
        sym["lecture_u_ss"], sym["w"], sym["t_s"]))
    md.design(r"(with ${3}\sin\omega t$)", _trig_coefficients(
        sym["lecture_u_ss"], sym["w"], sym["t_s"])[1], _stiffness(A))
    md.design(r"(a') the ${-5}$ plant", A_lec[2, 1])
    md.design(r"(b) the ${-5}$ design", A_lec[2, 1])


@check("07-cell-19")
def _stiffness_cases(md, ns):
    """The four cases of Erratum 7.2 compared: (a) 37 % worse, (b) 16 % larger than (c)."""
    amp, A, A_lec = _errors(ns), ns["A"], ns["A_lec"]
    md.close("(a) is {37} % worse", 100 * (amp["(a)"] / amp["(c)"] - 1))
    md.design(r"with the ${-5}$ plant's own", A_lec[2, 1])
    md.holds("exactly that of (c)", np.isclose(amp[PRIME], amp["(c)"], rtol=1e-9, atol=0),
             f"(a') {amp[PRIME]:.6g}, (c) {amp['(c)']:.6g}")
    md.design(r"at this $\omega = {2}$", ns["r"].omega)
    md.design(r"$|{5} - \omega^2 + {2}j\omega| = |{3} - \omega^2 + {2}j\omega|$",
              _stiffness(A_lec), _damping(A_lec), _stiffness(A), _damping(A))
    w = ns["r"].omega
    md.holds("at this", np.isclose(abs(_stiffness(A_lec) - w**2 + 1j * _damping(A_lec) * w),
                                   abs(_stiffness(A) - w**2 + 1j * _damping(A) * w)),
             "the two moduli differ at omega = 2")
    other = [sinusoid_error(A_c, ns["B"], K_c, M, OMEGA_CHECK, E=ns["E"]).amplitude
             for A_c, K_c, _zr, M in (ns["cases"]["(a') -5 plant, its own u_ss"],
                                      ns["cases"]["(c)  consistent: -3, -3"])]
    md.holds("at other frequencies the two differ", not np.isclose(*other, rtol=1e-3),
             f"(a') {other[0]:.6g}, (c) {other[1]:.6g} at omega = {OMEGA_CHECK:g}")
    md.design(r"designed ${-2}, {-3}, {-4}, {-10}$ (a", ns["p"])
    wrong = ctrlnb.closed_loop_poles(A, ns["B"], ns["K_lec"])
    md.holds("a complex pair appears", int(np.count_nonzero(np.abs(wrong.imag) > 1e-6)) == 2,
             f"poles {wrong}")
    md.close("would be {16} % larger", 100 * (amp["(b)"] / amp["(c)"] - 1))


@check("07-cell-20")
def _erratum_commanded_input(md, ns):
    """Erratum 7.3: the control law defines u_c, not u (and u lags u_c)."""
    M_0, M_uss = ns["M_0"], ns["M_uss"]
    md.design(r"{0} \\ x_{{des}} \\ \dot x_{{des}} \\ {0} \end",
            np.abs(M_0[0]).max(), np.abs(M_0[3]).max())
    md.design(r"{0} \\ x_{{des}} \\ \dot x_{{des}} \\ u_{{ss}}", M_uss[0])
    k_u, w = float(ns["B"][3, 0]), ns["r"].omega
    md.design(r"scaled by ${5}/\sqrt", k_u, _k_u(ns["A"]))
    md.design(r"\sqrt{{{29}}}", k_u**2 + w**2)
    g = ns["g"]
    md.exact(r"= {0.93}$ and", abs(g), ns["a_u"] / ns["a_c"])
    md.exact(r"${21.8}°$ at", -np.degrees(np.angle(g)),
             -np.degrees(ns["ph_u"] - ns["ph_c"]))
    md.design(r"at $\omega = {2}$.", w)


@check("07-cell-22")
def _erratum_coupling(md, ns):
    """Erratum 7.4: the printed augmented matrix drops the actuator's coupling to the plant."""
    A, A_printed, B = ns["A"], ns["A_printed"], ns["B"]
    md.design(r"{0} & {1} & {0} & {0} \\ {0} & {0} & {1} & {0} \\ "
              r"{0} & {-3} & {-2} & {0} \\ {0} & {0} & {0} & {-5} \end", A_printed)
    md.design(r"$[{0}\ \ {{{-3}}}\ \ {{{-2}}}\ \ {1}]$", A[2])
    md.design(r"= {-3}x_1 - {2}x_2 + u$", A[2, 1], -A[2, 2])
    A_act = ns.after("cell-04")["A_act"]
    md.design(r"A & B \\ {0} & -K_u \end", np.array(A_act[2, :2], dtype=float))
    md.design(r"code has the ${1}$.", ns["A_lec"][2, 3])
    md.design(r"With a ${0}$ there", A_printed[2, 3])
    md.holds("the system is uncontrollable", not ctrlnb.is_controllable(A_printed, B),
             "controllable")
    modes = ctrlnb.uncontrollable_modes(A_printed, B)
    pair, real = modes[np.abs(modes.imag) > 1e-9], modes[np.abs(modes.imag) <= 1e-9]
    md.holds("no gain can move", pair.size == 2 and real.size == 1, f"modes {modes}")
    md.design(r"(${-1} \pm", pair.real)
    md.exact(r"\pm {1.414}j$)", np.abs(pair.imag))
    md.design(r"integrator's (${0}$)", real.real)


@check("07-cell-23a")
def _erratum_title(md, ns):
    """Erratum 7.5: the plot title lists three of the four closed-loop eigenvalues."""
    d = ns["d"]
    md.states("In [{32}]: `title", "notes")
    md.states("loop of In [{33}] (", "notes")
    md.design(r"`d` is {4} x {4};", (ns["A_lec"] - ns["B_lec"] @ ns["K_lec"]).shape)
    md.design(r"$ are {-10}, {-4}, {-3} and {-2}", np.sort(d.real))
    title = ctrlnb.eigenvalue_title(d)
    md.holds("as ours does", len(re.findall(r"-?\d+", title)) == d.size, title)
    md.states("poles of In [{33}] cannot", "notes")
    md.design(r"own ${-10}$, the pole", d.real.min())
    md.holds("must add up to its trace", np.isclose(
        np.trace(ns["A_lec"] - ns["B_lec"] @ ns["K_lec"]), d.real.sum()), "they do not")


@check("07-cell-24")
def _explore(md, ns):
    """Explore: the explorer's gains, flags and the off-scale actuator pole."""
    slider = _slider()
    md.design(r"lecture's $K_u = {5}$, one", _k_u(ns["A"]))
    md.holds("the one designed for the", np.allclose(actuator.gain(0.5, "lecture"), ns["K"]),
             f"{actuator.gain(0.5, 'lecture')} against {ns['K']}")
    for k_u in (slider.min, slider.max):               # the explorer's re-placed gain
        replaced = actuator.compute(k_u, "replace", "u_ss")["poles"]
        md.design(r"re-placed at ${-2}, {-3}, {-4}, {-10}$ for the current",
                  np.sort(replaced.real)[::-1])
    md.states("notebook {04}'s", "course")
    K04 = ctrlnb.place(*examples.smd_with_integrator(), examples.LECTURE_POLES["integrator"])
    md.design(r"$[{24},\ {23},\ {7}]$ that ignores", K04)
    md.holds("that ignores the actuator",
             np.allclose(actuator.gain(0.5, "ignore"), np.c_[K04, [[0.0]]]),
             f"{actuator.gain(0.5, 'ignore')}")
    md.design(r"reference (${0}$ or", actuator.reference_matrices(5.0, "none")[0][3])
    # the explorer's flag, read from its banner at a lightly damped loop (no public constant)
    banner = actuator.compute(0.5, "lecture", "u_ss").get("warning", "")
    flag = re.search(r"lightly damped: damping ratio -?[\d.]+ < ([\d.]+)", banner)
    md.design(r"(damping ratio below {0.2})", float(flag[1]) if flag else np.nan)
    md.about(r"above about {12})", _far_from(5.0, slider.max))
    # the plot's rule, measured: a pole at -r beside one at -1 goes off scale once r > 12
    md.design(r"more than {12} times", _threshold(lambda r: bool(_drawn_far([-1.0, -r])), 2, 100))
    k_u = md.given(r"at $K_u = {50}$)")
    md.less(r"at $K_u = {50}$)", slider.min)
    md.holds("(off scale)", k_u <= slider.max, f"the slider ends at {slider.max:g}")
    poles = actuator.compute(k_u, "lecture", "u_ss")["poles"]
    art = plotting.PolesArtist(Figure().add_subplot(), poles)
    paths = art.scatter.get_paths()
    corners = [len(np.unique(path.vertices.round(9), axis=0)) for path in paths]
    # one path for all the poles when none is far; else one each, a far one's a triangle
    triangles = [k for k, n in enumerate(corners) if len(paths) == poles.size and n == 3]
    md.holds("draws the fast one as a triangle",
             len(triangles) == 1 and abs(poles[triangles[0]].real) == abs(poles.real).max(),
             f"triangle markers at {poles[triangles]}")
    (label,) = _drawn_far(poles) or ["(none)"]
    md.exact(r'"← {-165.25} (off scale)"', float(re.search(r"-?[\d.]+", label)[0]),
             poles.real.min())


@check("07-cell-26")
def _try_this(md, ns):
    """Try this: slow and fast actuators with the three gains."""
    slider = _slider()
    # 1. the lecture's gain at K_u = 0.5, then re-placed
    md.design(r"designed for $K_u = {5}$ and slide", _k_u(ns["A"]))
    k_slow = md.given(r"down to ${0.5}$:")
    md.less(r"down to ${0.5}$:", slider.min)
    md.greater(r"down to ${0.5}$:", slider.max)
    md.holds("Keep the gain designed", k_slow in slider.marks, f"marks {slider.marks}")
    slow = actuator.compute(k_slow, "lecture", "u_ss")
    md.holds("the loop stays stable", slow["poles"].real.max() < 0, f"poles {slow['poles']}")
    md.about("(about {0.14})", slow["damping"])
    back = actuator.compute(k_slow, "replace", "u_ss")["poles"]
    md.design(r"return to ${-2}, {-3}, {-4}, {-10}$", np.sort(back.real)[::-1])
    # 2. the gain that ignores the actuator, K_u through 0.4 ... 0.7
    lo, hi = _routh_window(ns.after("cell-04"))
    for phrase in (r"through ${0.4} \dots", r"\dots {0.7}$:"):
        md.less(phrase, slider.min)
        md.greater(phrase, slider.max)
    md.holds("slide $K_u$ through", {0.4, 0.7} <= set(slider.marks), f"marks {slider.marks}")
    md.greater(r"through ${0.4} \dots", lo)
    md.less(r"\dots {0.7}$:", hi)
    md.design(r"$K_u = {10/21} \approx", lo)
    md.exact(r"\approx {0.476}$ and", lo)
    md.design(r"and ${3/5}$ (where", hi)
    inside = actuator.compute(0.5 * (lo + hi), "ignore", "u_ss")["poles"]
    md.holds("a pole pair sits (just) in the right half-plane",
             np.count_nonzero(inside.real > 0) == 2 and 0 < inside.real.max() < 0.01,
             f"poles {inside}")
    k_top = md.given("slider up to {2})")
    grid = np.round(np.arange(slider.min, k_top + slider.step / 2, slider.step), 10)
    damping = [actuator.compute(k, "ignore", "u_ss")["damping"] for k in grid]
    md.less("below {0.1} for every", max(damping))
    md.states("[notebook {01}]", "course")
    # 3. re-placed with u_ref = u_ss up to K_u = 50
    md.design("up to {50}: the error", slider.max)
    grows = [actuator.compute(k, "replace", "u_ss")["predicted"] for k in (5.0, slider.max)]
    md.holds("the error *grows*", grows[1] > grows[0], f"amplitudes {grows}")
    exact = [actuator.compute(k, "replace", "exact")["predicted"]
             for k in (slider.min, 5.0, slider.max)]
    md.holds("removes it\n   for every", max(exact) < 1e-9, f"amplitudes {exact}")
    # 4. u_ref = 0 against u_ref = u_ss
    md.design(r"= {0}$ and $u_", actuator.reference_matrices(5.0, "none")[0][3])
    md.design(r"at $K_u = {5}$: is", _k_u(ns["A"]))
    md.design("equal at $K_u = {17}$ (the table", _crossover(ns.after("6c7c5dd3")))


@check("07-cell-27")
def _summary(md, ns):
    """Summary."""
    sym, table, amp = ns.after("cell-04"), ns.after("6c7c5dd3"), _errors(ns)
    A, A_lec = ns["A"], ns["A_lec"]
    md.design(r"A & B \\ {0} & -K_u \end", np.array(sym["A_act"][2, :2], dtype=float))
    md.design(r"$[{0};\ K_u]\,u_c$", np.array(sym["B_act"][:2], dtype=float))
    md.design(r"($K_u = {5}$, poles", _k_u(A))
    md.design(r"poles ${-2}, {-3}, {-4}, {-10}$), on", ns["p"])
    md.design("(stiffness {3}), tracks", _stiffness(A))
    md.design(r"$\sin {2}t$ with a residual", ns["r"].omega)
    md.exact("amplitude {0.3035} with", amp["0"], _amplitudes(table, 5.0)[0])
    md.design(r"= {0}$ and 0.0955", ns["M_0"][3])
    md.exact(r"$ and {0.0955} with", amp["u_ss"])
    md.design("(stiffness {5} in its plant", _stiffness(A_lec))
    md.design("stiffness {3}) leaves", ns["M_uss"][3, 0])
    md.exact("leaves {0.1308} with", amp["(a)"])
    md.close("({3.2} times less", amp["0"] / amp["u_ss"])
    md.design(r"error at $K_u = {5}$)", _k_u(A))
    md.about(r"from $K_u \approx {17}$ on", _crossover(table))
    md.design(r"at $K_u = {50}$):", table["k_u"])
    md.exact("({0.8872} against", table["amp"][1], _amplitudes(table, table["k_u"])[1])
    md.exact("against {0.3035} at", table["amp"][0], _amplitudes(table, table["k_u"])[0])
    md.holds("removes\n  the error completely", table["amp"][2] < 1e-9, f"{table['amp'][2]:.3g}")
    md.design(r"is $[{0};\ {0};\ {0};\ K_u]$ (7.1)", ns["B"][:3, 0])
    md.states(r"K_u]$ ({7.1});", "course")
    md.design(r"stiffness ${-5}$ should", A_lec[2, 1])
    md.design(r"should be ${-3}$ (7.2", A[2, 1])
    md.states("({7.2}: the", "course")
    md.close("run is {37} % worse", 100 * (amp["(a)"] / amp["(c)"] - 1))
    md.states("({7.3}); the printed", "course")
    md.design(r"needs the ${1}$ coupling", A[2, 3])
    md.states(r"x_2$ ({7.4});", "course")
    md.states("eigenvalues ({7.5}).", "course")


# --------------------------------------------------------------------------- code comments


@comments("07-cell-04")
def _comments_sympy_augmented(md, ns):
    """Cell 04, the sympy augmented system: the plant and the u_ss that holds x1 = x_des."""
    A_p, B_p = ns["A_p"], ns["B_p"]
    md.design("# x'' + {2}x' + {3}x = u", -float(A_p[1, 1]), -float(A_p[1, 0]))
    x_d, t_s = ns["x_d"], ns["t_s"]
    needed = (sp.diff(x_d, t_s, 2) - A_p[1, 0] * x_d - A_p[1, 1] * sp.diff(x_d, t_s)) / B_p[1]
    md.holds("# u that keeps x1 = x_des", sp.simplify(ns["u_ss"] - needed) == 0,
             f"u_ss = {ns['u_ss']}, the plant needs {needed}")


@comments("07-cell-07")
def _comments_lecture_example(md, ns):
    """Cell 07, the lecture's example: u_ss, z_ref, the disturbance term and the time grid."""
    r, t = ns["r"], ns["t"]
    w = r.omega
    # u_ss = -w^2 sin + a w cos + b sin, fitted on the reference the cell builds
    basis = np.stack([w * np.cos(w * t), np.sin(w * t)], 1)
    (a, b), *_ = np.linalg.lstsq(basis, ns["u_ss_ref"](t) + w**2 * np.sin(w * t), rcond=None)
    md.design("# -w^2 sin + {2} w cos + {3} sin", a, b)
    z = ns["z_ref"](t)
    md.design("# [{0}; sin; w cos; u_ss]", np.abs(z[:, 0]).max())
    md.holds("[0; sin; w cos; u_ss]", np.allclose(z[:, 1:], np.stack(
        [np.sin(w * t), w * np.cos(w * t), ns["u_ss_ref"](t)], 1)), "other entries")
    E = ns["E"]
    md.design("# the -[sin(wt); {0}; {0}; {0}] term", E[1:, 0])
    md.holds("the -[sin(wt)", E[0, 0] == -1, f"E = {E.ravel()}")
    matlab_grid(md, "# Tspan = {0}:{0.1}:{20}", t)


@comments("07-cell-10")
def _comments_consistent_plant(md, ns):
    """Cell 10, the consistent plant and the reference matrices with and without u_ss."""
    A, M_uss, M_0 = ns["A"], ns["M_uss"], ns["M_0"]
    where = np.argwhere(A != ns["A_lec"])            # the one entry the lecture's code differs in
    md.holds("# A(3,2) = -3", where.shape[0] == 1, f"A and A_lec differ at {where.tolist()}")
    at = [where[0, 0] + 1, where[0, 1] + 1, A[tuple(where[0])]] if where.size else [np.nan] * 3
    md.design("# A({3},{2}) = {-3}", at)
    md.design("# [{0}; r; r'", np.abs(M_uss[0]).max())
    md.design("; {3}r + 2r'", M_uss[3, 0], stiffness=_stiffness(A))
    md.design("+ {2}r' + r''", M_uss[3, 1], damping=_damping(A))
    md.holds("+ r''", M_uss[3, 2] == A[2, 3], f"M_uss[3] = {M_uss[3]}, A[2, 3] = {A[2, 3]}")
    md.design("# u_ref = {0}", M_0[3], z_ref0=ns["z_ref0"](ns["t"])[:, 3])


@comments("07-cell-13")
def _comments_feedforward(md, ns):
    """Cell 13, the commanded feedforward and its coefficients F on r and its derivatives."""
    r, t, F = ns["r"], ns["t"], np.asarray(ns["F"], dtype=float)
    basis = np.stack([r(t)] + [r.diff(k)(t) for k in range(1, F.shape[1])])
    md.holds("# the same, on", np.allclose(F @ basis, ns["u_c_ff"](t)), "F differs from u_c_ff")
    md.design("r^({3})", F.shape[1] - 1)


@comments("07-cell-18")
def _comments_lecture_u_ss(md, ns):
    """Cell 18, the four cases of Erratum 7.2: the u_ss of the -5 plant."""
    r, t, A_lec = ns["r"], ns["t"], ns["A_lec"]
    u = ns["z_ref5"](t)[:, 3]
    # u = r'' + c1 r' + c0 r (r'' and r are collinear on one sinusoid: r'' is taken out first)
    (c1, c0), *_ = np.linalg.lstsq(np.stack([r.diff()(t), r(t)], 1), u - r.diff(2)(t), rcond=None)
    md.design("# u_ss of the {-5} plant", A_lec[2, 1], z_ref5=-c0)
    needed = r.diff(2)(t) + _damping(A_lec) * r.diff()(t) + _stiffness(A_lec) * r(t)
    md.holds("u_ss of the", np.allclose(u, needed), f"z_ref5's u = r'' + {c1:.6g} r' + {c0:.6g} r")


@comments("07-cell-21")
def _comments_commanded_and_actual(md, ns):
    """Cell 21, the commanded u_c against the actual u, the actuator's state."""
    res, B = ns["res"], ns["B"]
    fits = ns.run.calls("cell-21", None, ("fit_sinusoid",))["fit_sinusoid"]
    column = [k for k in range(res.x.shape[1]) if np.array_equal(res.x[:, k], fits[1].args[1])]
    md.holds("# commanded u_c", np.array_equal(fits[0].args[1], res.u[:, 0]), "another signal")
    md.design("(state {4})", column[0] + 1 if len(column) == 1 else np.nan,
              driven=np.flatnonzero(B[:, 0])[0] + 1)
