"""The numbers in the Markdown of ``notebooks/06-actuator-saturation.ipynb``, checked against
what the notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import functools
import inspect

import numpy as np
import sympy as sp

import ctrlnb
from ctrlnb import antiwindup, examples
from ctrlnb.antiwindup import response_metrics, simulate_antiwindup
from ctrlnb.explorers import saturation
from markdown_checks import check, comments, matlab_grid


@functools.cache
def _sliders() -> dict:
    """The saturation explorer's sliders by name (the cell that shows it is not run)."""
    return {c.name: c for c in saturation.explorer().controls if hasattr(c, "min")}


def _lecture(ns):
    """The sympy results of the cell "the equilibria and the windup rate", at the lecture's
    numbers: resting x1 under u_max, e_I', u', the holding input u_ss; and u_ss / x_des."""
    ns = ns.after("cell-04")
    x1, xd, lecture = ns["x1"], ns["xd"], ns["lecture"]
    rest, rates = ns["sat_rest"][x1], (ns["eI_rate"], ns["u_rate"])
    per_xd = ns["u_hold"] / xd
    assert per_xd.is_number, ns["u_hold"]
    return {"rest": rest.subs(lecture), "eI_rate": rates[0].subs(lecture),
            "u_rate": rates[1].subs(lecture), "u_hold": ns["u_hold"].subs(lecture),
            "per_xd": float(per_xd), "u_hold_of": sp.lambdify(xd, ns["u_hold"]),
            "limit": lecture[ns["L"]], "xd": lecture[xd], "kI": lecture[ns["kI"]]}


def _set_point(res, K) -> float:
    """The set point a run of the loop was given, from its first command u(0) = k1 x_des."""
    return float(res.u_cmd[0, 0] / K[0, 1])


def _limit(ns) -> float:
    """The actuator limit the anti-windup runs use (``kw``)."""
    return ns.after("cell-14")["kw"]["limit"]


def _held_set_point(ns) -> float:
    """The reachable set point the x_des = 2 runs and the anti-windup table use (``kw``)."""
    return float(ns.after("cell-14")["kw"]["x_ref"][1])


def _saturated_until(t, u_cmd, limit) -> float:
    """When the command first falls back inside the limit (interpolated between samples)."""
    inside = np.flatnonzero(np.abs(u_cmd) <= limit)[0]
    a, b = inside - 1, inside
    return float(t[a] + (t[b] - t[a]) * (u_cmd[a] - limit) / (u_cmd[a] - u_cmd[b]))


def _step_down_runs(ns):
    """The step-down runs of the cell under "Windup also delays recovery", again: for each
    method, e_I at the step and the time to within 2 % of the new set point after it."""
    ns = ns.after("fig-step-down")
    t2, after, kw2 = ns["t2"], ns["after"], ns["kw2"]
    step = float(t2[after][0])
    out = {}
    for m in antiwindup.METHODS:
        r = simulate_antiwindup(ns["A_i"], ns["B_i"], ns["K"], [0, 0, 0], t2, method=m, **kw2)
        settle = response_metrics(t2[after], r.x[after, 1],
                                  ns["step_down"](step)).settling_time - step
        out[m] = (float(np.interp(step, t2, r.x[:, 0])), settle)
    return out


@check("06-cell-00")
def _header(md, ns):
    """What you will learn: the lecture's limit and the set point it cannot hold."""
    later = ns.after("cell-16")
    limit, lec = _limit(ns), _lecture(ns)
    md.design(r"actuator limit $|u| \le {10}$, and", limit, lec["limit"])
    md.design(r"the lecture's $x_{{des}} = {4}$ cannot",
            _set_point(later["res4"], later["K"]), lec["xd"])
    md.design(r"cannot be held with $|u| \le {10}$)", limit, later["res4"].u.max())
    md.holds("cannot be held", abs(later["res4"].x[-1, 1] - lec["xd"]) > 0.1,
             f"x1(15) = {later['res4'].x[-1, 1]:.4g}")


@check("06-cell-02")
def _derivation(md, ns):
    """Derivation: the saturated loop, the set points it can hold, the windup rates."""
    later = ns.after("cell-16")
    K, t, res2, res4, lin2 = later["K"], later["t"], later["res2"], later["res4"], later["lin2"]
    A_i, B_i, B_ref = later["A_i"], later["B_i"], later["B_ref"]
    lec, limit = _lecture(ns), _limit(ns)
    md.states("notebook {04}'s integrator", "course")
    stated = examples.LECTURE_POLES["saturation"]          # the notes' order: -3, -4, -2
    eig = later["poles"]
    placed = [eig[np.argmin(np.abs(eig - p))].real for p in stated]
    md.design(r"poles ${-3}, {-4}, {-2}$", placed)
    md.holds("poles", np.allclose(np.sort(placed), np.sort(eig.real)), str(eig))
    md.design(r"($K = [{24},\ {23},\ {7}]$)", K)
    md.design(r"x_{{des}} \\ {0} \\ {0} \end", B_ref[1:])
    x_ref = later["kw"]["x_ref"]                                   # [0, x_des, 0]
    md.design(r"\begin{{bmatrix}} {0} \\ x_{{des}} \\ {0} \end", [x_ref[0], x_ref[2]])
    md.states("with notebook {04}'s names", "course")
    z, u = res2.x[-1], res2.u[-1]                                  # x_des = 2, settled
    dz = A_i @ z + B_i @ u + B_ref[:, 0] * x_ref[1]
    md.design(r"x_1 - x_{{des}} = {0}$ and", dz[0], z[1] - x_ref[1])
    md.design(r"$\dot x_2 = {-3}x_1 - {2}x_2", [A_i[2, 1], -A_i[2, 2]])
    md.design(r"\mathrm{{sat}}(u) = {0}$ with", dz[2])
    md.design(r"with $x_2 = {0}$, so", z[2], float(later["sat_rest"][later["x2"]]))
    md.design(r"$u_{{ss}} = {3}x_{{des}}$ for ever", lec["per_xd"], u[0] / x_ref[1])
    md.design(r"only if $|{3}x_{{des}}| \le", lec["per_xd"])
    md.design(r"with $u_{{max}} = {10}$, the", limit, lec["limit"])
    md.design(r"lecture's $x_{{des}} = {2}$ ($u", x_ref[1])
    md.design(r"($u_{{ss}} = {6}$) can be held", u[0], lec["u_hold_of"](x_ref[1]))
    md.design(r"held, $x_{{des}} = {4}$ ($u", _set_point(res4, K), lec["xd"])
    md.design(r"($u_{{ss}} = {12}$) **cannot**", float(lec["u_hold"]))
    md.exact(r"/3 = {3.33}$.", res4.x[-1, 1], float(lec["rest"]))
    md.design(r"($u({0}) = k_1", t[0])
    md.design(r"k_1 x_{{des}} = {92}$ for", res4.u_cmd[0, 0])
    md.design(r"= 92$ for $x_{{des}} = {4}$), so", _set_point(res4, K))
    md.design(r"For $x_{{des}} = {4}$ the plant", _set_point(res4, K))
    e_rate = later["eI_rate"]
    md.design(r"\dot e_I = \frac{{u_{{max}}}}{{{3}}} - x_{{des}} <",
            1 / float(sp.diff(e_rate, later["L"])))
    md.less(r"- x_{{des}} < {0}, \qquad", float(lec["eI_rate"]), later["slope_eI"])
    md.greater(r"\right) > {0},$$", float(lec["u_rate"]), later["slope_u"])
    u_rate = later["u_rate"] / later["kI"]                         # x_des - u_max / 3
    md.design(r"- \frac{{u_{{max}}}}{{{3}}}\right) > 0", 1 / float(sp.diff(-u_rate, later["L"])))
    md.design(r"$\dot e_I = {-2/3}$ and", float(lec["eI_rate"]))
    md.about(r"$\dot e_I = {-2/3}$ and", later["slope_eI"])
    md.close(r"$\dot u = {16}$ per second", float(lec["u_rate"]), later["slope_u"])
    md.design(r"For $x_{{des}} = {2}$ the saturation", _set_point(res2, K), x_ref[1])
    md.holds("overshoots", response_metrics(t, res2.x[:, 1], x_ref[1]).overshoot
             > response_metrics(t, lin2.x[:, 1], x_ref[1]).overshoot, "no more overshoot")


@check("06-cell-05")
def _windup_check(md, ns):
    """The check of the windup rate: the set point and the fitted window."""
    lec = _lecture(ns)
    md.design(r"loop for $x_{{des}} = {4}$, and", _set_point(ns["res4"], ns["K"]),
            lec["xd"])
    window = ns["t"][ns["late"]]
    md.design(r"over ${10} \le t \le 15$ s", window.min())
    md.design(r"over $10 \le t \le {15}$ s", window.max())


@check("06-cell-07")
def _lecture_example_4(md, ns):
    """The lecture's example for x_des = 4: its set point and the notes' cells."""
    md.design(r"example: $x_{{des}} = {4}$ (In", _set_point(ns["res4"], ns["K"]))
    md.states("(In [{23}], In [{25}])", "notes")


@check("06-cell-09")
def _stalls(md, ns):
    """Under the x_des = 4 figure: the stall, the limit, the windup slope; the x_des = 2 heading."""
    res4, lec = ns["res4"], _lecture(ns)
    md.exact("stalls at ${3.33}$, the", res4.x[-1, 1])
    md.design("at the limit ${10}$, and", res4.u[-1, 0])
    md.design("at the limit ${10}$, and", _limit(ns))
    md.close("(slope {16} per second)", ns["slope_u"], float(lec["u_rate"]))
    md.design(r"example: $x_{{des}} = {2}$ (In", _set_point(ns["res2"], ns["K"]))
    md.states("(In [{27}], In [{28}])", "notes")


@check("06-cell-11")
def _held(md, ns):
    """Under the x_des = 2 figure: the holding input against the limit."""
    res2, lec = ns["res2"], _lecture(ns)
    md.design(r"($u_{{ss}} = {6} < 10$)", res2.u[-1, 0],
            lec["u_hold_of"](_set_point(res2, ns["K"])))
    md.design(r"($u_{{ss}} = 6 < {10}$)", _limit(ns), res2.u.max())
    md.holds("a large overshoot", ns["m_sat"].overshoot > 20, f"{ns['m_sat'].overshoot:.3g} %")


@check("06-cell-13")
def _windup_and_fixes(md, ns):
    """Under the integrator-state figure, and the two anti-windup fixes."""
    t, res2, res4, lin2, K = ns["t"], ns["res2"], ns["res4"], ns["lin2"], ns["K"]
    limit = _limit(ns)
    md.exact("(the first {0.8} s)", _saturated_until(t, res2.u_cmd[:, 0], limit))
    md.design("need\n(${-0.25}$)", res2.x[-1, 0], lin2.x[-1, 0])
    md.exact("to ${-1.06}$ against", res2.x[:, 0].min())
    md.exact("against ${-0.64}$ in", lin2.x[:, 0].min())
    md.close("from {16} % to", ns["m_lin"].overshoot)
    md.close("to {32} %.", ns["m_sat"].overshoot)
    ratio = ns["m_sat"].overshoot / ns["m_lin"].overshoot
    md.holds("the overshoot doubles", 1.8 < ratio < 2.2, f"{ratio:.3g} times")
    md.design(r"For $x_{{des}} = {4}$, $e_I$ winds", _set_point(res4, K))
    late = ns["t"] >= 10
    fit = np.polyfit(t[late], res4.x[late, 0], 1)
    bend = np.abs(np.polyval(fit, t[late]) - res4.x[late, 0]).max()
    md.holds("winds up along a straight line", bend < 1e-3, f"{bend:.2g} off a line")
    # the rule at a saturated state that integrating pushes further: u(0) = 92 at rest
    A_i, B_i, B_ref = ns["A_i"], ns["B_i"], ns["B_ref"]
    f, _ = antiwindup.antiwindup_dynamics(A_i, B_i, K, limit=limit, x_ref=[0, 4, 0],
                                          disturbance=4.0, E=B_ref, method="conditional")
    md.design(r"$\dot e_I = {0}$ if", f(0.0, np.zeros(3))[0])
    md.states(r"e_I^{{\,raw}}) > {0}$, else", "convention")
    band = inspect.signature(antiwindup.simulate_antiwindup).parameters["band"].default
    md.design("limit, {0.1} % of it", 100 * band)
    md.design(r"pole's, ${4}\ \mathrm", np.abs(ns["poles"]).max())
    # back-calculation at the unreachable x_des = 4
    bc = simulate_antiwindup(A_i, B_i, K, [0, 0, 0], t, method="back-calculation",
                             limit=limit, x_ref=[0, 4, 0], disturbance=4.0, E=B_ref)
    md.exact(r"set point $\dot e_I = {0}$ holds", np.diff(bc.x[late, 0]).max() / np.diff(t)[0])
    k_aw = np.abs(ns["poles"]).max()
    # the rate the back-calculation run used, from where it holds the excess:
    # k_I (x_des - x1) / k_aw = u - sat(u)
    k_aw_run = K[0, 0] * (_set_point(bc, K) - bc.x[-1, 1]) / (bc.u_cmd[-1, 0] - limit)
    md.about(r"pole's, ${4}\ \mathrm", k_aw_run)
    md.design(r"at ${10} + 6 \cdot", limit)
    md.design(r"+ {6} \cdot", K[0, 0] / k_aw)
    md.close(r"\tfrac23 = {14}$", bc.u_cmd[-1, 0])
    md.design(r"= 14$ for $x_{{des}} = {4}$)", _set_point(bc, K))


@check("06-cell-17")
def _recovery(md, ns):
    """Under the anti-windup table, and the step-down from an unreachable set point."""
    t, lin2, res4, K = ns["t"], ns["lin2"], ns["res4"], ns["K"]
    x_des = _held_set_point(ns)
    metrics = {m: response_metrics(t, r.x[:, 1], x_des) for m, r in ns["runs"].items()}
    linear = response_metrics(t, lin2.x[:, 1], x_des)
    fixes = [metrics["conditional"], metrics["back-calculation"]]
    md.holds("Both fixes bring the overshoot below even the linear design's",
             all(m.overshoot < linear.overshoot for m in fixes),
             f"{[round(m.overshoot, 1) for m in fixes]} against {linear.overshoot:.1f} %")
    md.holds("settle faster", all(m.settling_time < metrics["none"].settling_time
                                  and m.settling_time < linear.settling_time for m in fixes),
             f"{[m.settling_time for m in fixes]}")
    md.design("$u({0}) = 46$", t[0])
    md.design("$u(0) = {46}$", lin2.u[0, 0])
    md.design(r"For $x_{{des}} = {4}$, $x_1$ never", _set_point(res4, K))
    md.exact("peaks at {3.69} and", res4.x[:, 1].max())
    md.design("settles at ${10/3}$", float(_lecture(ns)["rest"]))
    md.about("settles at ${10/3}$", res4.x[-1, 1])
    step = ns["t2"][ns["after"]][0]
    md.design("by $t = {10}$ s.", step)
    md.about(r"stores $\approx {-9}$ by", np.interp(step, t, res4.x[:, 0]),
             step_down=_step_down_runs(ns)["none"][0])
    md.design("reachable ${2}$, the", ns["step_down"](step))


@check("06-cell-19")
def _errata_and_explore(md, ns):
    """Errata (none; an observation on the x_des = 4 example) and Explore."""
    res4, K, lec = ns["res4"], ns["K"], _lecture(ns)
    md.design(r"example ($x_{{des}} = {4}$) asks", _set_point(res4, K))
    md.design(r"(${3} \cdot 4 = 12 > 10$)", lec["per_xd"])
    md.design(r"($3 \cdot {4} = 12 > 10$)", _set_point(res4, K), lec["xd"])
    md.design(r"($3 \cdot 4 = {12} > 10$)", float(lec["u_hold"]))
    md.design(r"($3 \cdot 4 = 12 > {10}$)", _limit(ns), res4.u.max())
    md.design("stuck at ${10/3}$ rather", float(lec["rest"]))
    md.about("stuck at ${10/3}$ rather", res4.x[-1, 1])
    md.design(r"($|{3}x_{{des}}| >$ limit)", lec["per_xd"])


@check("06-cell-21")
def _try_this(md, ns):
    """Try this: the saturation explorer's settings."""
    sliders, lec = _sliders(), _lecture(ns)
    limit, x_des = sliders["limit"], sliders["x_des"]
    md.design("raise the limit from {10} to 50", limit.value, _limit(ns))
    md.design("from 10 to {50} at", limit.max)
    md.design(r"to 50 at $x_{{des}} = {2}$:", x_des.value)
    md.close("linear design's {16} %", ns["m_lin"].overshoot)
    md.design(r"$u({0}) = 23\,x", ns["t"][0])
    md.design(r"$u(0) = {23}\,x", ns["lin2"].u[0, 0] / _held_set_point(ns), ns["K"][0, 1])
    phrase = r"Set $x_{{des}} = {3.4}$ with"
    md.greater(phrase, x_des.max)                   # inside the slider's range ...
    md.less(phrase, x_des.min)
    md.less(phrase, float(lec["rest"]))             # ... and just past u_max / 3
    md.design("with limit {10} (", limit.value)
    u_ss = lec["u_hold_of"](md.given(phrase))
    md.design(r"($u_{{ss}} = {10.2}$, just", u_ss)
    md.holds("just out of reach", limit.value < u_ss < 1.05 * limit.value, f"u_ss = {u_ss:g}")
    md.greater("Lower the limit to {4} at", limit.max)
    md.less("Lower the limit to {4} at", limit.min)
    md.less("Lower the limit to {4} at",                            # x_des = 1 stays reachable
            lec["u_hold_of"](md.given(r"to 4 at $x_{{des}} = {1}$ and")))
    md.greater(r"to 4 at $x_{{des}} = {1}$ and", x_des.max)
    md.less(r"to 4 at $x_{{des}} = {1}$ and", x_des.min)
    md.design(r"change for $x_{{des}} = {4}$?", _set_point(ns["res4"], ns["K"]),
            lec["xd"])
    md.design("at $t = {15}$.)", ns["t"][-1])



@check("06-cell-22")
def _summary(md, ns):
    """Summary: reachability, windup rate and recovery, and the two fixes' overshoot."""
    t, res2, res4, K, lec = ns["t"], ns["res2"], ns["res4"], ns["K"], _lecture(ns)
    md.design(r"$|{3}x_{{des}}| \le u", lec["per_xd"])
    md.design(r"lecture's $x_{{des}} = {4}$ is not", _set_point(res4, K), lec["xd"])
    md.exact(r"/3 = {3.33}$);", res4.x[-1, 1], float(lec["rest"]))
    md.design(r"$x_{{des}} = {2}$ is.", _set_point(res2, K))
    md.close(r"/3) = {16}\ \mathrm", ns["slope_u"], float(lec["u_rate"]))
    recovery = _step_down_runs(ns)
    md.design("unwinds ({8.0} s against", recovery["none"][1])
    md.design("against {2.7}-{2.8} s", recovery["conditional"][1],
             recovery["back-calculation"][1])
    md.close("overshoot ({32} % against", ns["m_sat"].overshoot)
    md.close("against {16} % without", ns["m_lin"].overshoot)
    metrics = {m: response_metrics(t, r.x[:, 1], _held_set_point(ns))
               for m, r in ns["runs"].items()}
    md.about("overshoot about {4} % and", metrics["conditional"].overshoot)
    md.about("and {1} %, faster", metrics["back-calculation"].overshoot)
    md.holds("faster settling", all(metrics[m].settling_time < metrics["none"].settling_time
                                    for m in ("conditional", "back-calculation")),
             str({m: v.settling_time for m, v in metrics.items()}))


# --------------------------------------------------------------------------- code comments


def _switch_time(f, a: float, b: float) -> float:
    """Where the piecewise-constant f changes value between a and b (bisection, to 1e-9)."""
    left = f(a)
    assert f(b) != left, (a, b)
    while b - a > 1e-9:
        mid = 0.5 * (a + b)
        a, b = (mid, b) if f(mid) == left else (a, mid)
    return b


@comments("06-cell-04")
def _comments_saturated_rest(md, ns):
    """The sympy cell: the plant's rest under u = u_max, against the plant's own matrices."""
    A, B = examples.spring_mass_damper()
    x1, x2, L, lecture = ns["x1"], ns["x2"], ns["L"], ns["lecture"]
    rest = np.array([float(ns["sat_rest"][v].subs(lecture)) for v in (x1, x2)])
    rate = A @ rest + B[:, 0] * lecture[L]                   # x' at the solved rest point
    md.design("x2 = {0}, -3 x1", float(ns["sat_rest"][x2]), x1_rate=rate[0])
    md.design("{-3} x1 - {2} x2 + u_max", [A[1, 0], -A[1, 1]])
    md.design("+ u_max = {0}", rate[1])
    # and the equation the cell solves, as it writes it (its x2 term is 0 at rest: only here)
    solved = [c.args[0] for c in ns.run.calls("cell-04", sp, ("solve",))["solve"]
              if isinstance(c.args[1], list) and c.args[1] == [x1, x2]]
    eq = sp.sympify(solved[0][1]) if len(solved) == 1 else sp.nan
    md.design("{-3} x1 - {2} x2 + u_max", [float(eq.coeff(x1)), -float(eq.coeff(x2))])
    md.holds("+ u_max = 0", sp.expand(eq - eq.coeff(x1) * x1 - eq.coeff(x2) * x2) == L,
             f"the cell solves {eq} = 0")


@comments("06-cell-06")
def _comments_lecture_loop(md, ns):
    """The lecture's loop for x_des = 4: the reference term, the gain, the notes' Tspan."""
    _, _, B_ref = ctrlnb.augment_integrator(*examples.spring_mass_damper())
    md.design("# the -[x_des; {0}; {0}] term", ns["B_ref"][1:])
    md.design("# the -[x_des; {0}; {0}] term", B_ref[1:])
    md.design("# [[{24}, {23}, {7}]]", ns["K"])
    t = ns["t"]
    matlab_grid(md, "# Tspan = {0}:{0.1}:{15}", t)


@comments("06-fig-step-down")
def _comments_step_down(md, ns):
    """The step-down run: the set point before and after the step, and when it steps."""
    t2, step_down, x_ref = ns["t2"], ns["step_down"], ns["kw2"]["x_ref"]
    switch = _switch_time(step_down, float(t2[0]), float(t2[-1]))
    md.design("# x_des = {4}, then", step_down(t2[0]), x_ref=x_ref(t2[0])[1])
    md.design("then {2} from t", step_down(t2[-1]), x_ref=x_ref(t2[-1])[1])
    md.design("from t = {10} s", switch, after=t2[ns["after"]][0])
