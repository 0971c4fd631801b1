"""The numbers in the Markdown of ``notebooks/01-controllability.ipynb``, checked against what the
notebook computes (rules: the Notes of ``tests/test_markdown_numbers.py``)."""

from __future__ import annotations

import builtins
from functools import lru_cache

import nbformat
import numpy as np
import scipy.linalg
import sympy as sp

import ctrlnb
import ctrlnb.symbolic as sym
from ctrlnb import energy, examples
from ctrlnb.discrete import is_stable_discrete
from ctrlnb.explorers import controllability as carts
from markdown_checks import check, comments

# --------------------------------------------------------------------------- helpers


@lru_cache(maxsize=4)
def _sources(path) -> dict[str, str]:
    return {cell.id: cell.source for cell in nbformat.read(path, as_version=4).cells
            if cell.cell_type == "code"}


def _calls(ns, cell: str, module, name: str) -> list[tuple[tuple, object]]:
    """(args, result) of every call of ``module.name`` the code cell ``cell`` makes, for the
    values a cell passes as literals (a time ``T``, a target state): :meth:`NotebookRun.calls`."""
    return [(c.args, c.result) for c in ns.run.calls(cell, module, (name,))[name]]


def _start_time(result, x0) -> float:
    """The time of a simulated trajectory's first sample, once it is the initial state x0."""
    assert np.allclose(result.x[0], x0), "the trajectory does not start at x0"
    return float(result.t[0])


def _discrete_steps(ns) -> dict:
    """The steps of the notebook's discrete steering (the cell under "reaching a target
    exactly in n steps"), as the simulation's times over dt: the step of the initial state,
    of each input, of one update x[k+1] = Ad x[k] + Bd u[k], and of the target."""
    s = ns.after("b0c48f97")
    resp, dt = s["resp"], s["dt"]
    steps = resp.time / dt
    X, U = resp.states, resp.inputs.reshape(-1, steps.size)[0]
    start = np.flatnonzero(np.all(np.isclose(X.T, s["x0"]), axis=1))[0]
    assert np.allclose(X[:, start + 1], s["Ad"] @ X[:, start] + s["Bd"][:, 0] * U[start])
    inputs = [steps[np.flatnonzero(np.isclose(U, u))[0]] for u in s["u_seq"]]
    reached = np.flatnonzero(np.all(np.isclose(X.T, s["x_target"]), axis=1))[0]
    return {"x0": steps[start], "u": inputs, "one": steps[start + 1] - steps[start],
            "target": steps[reached]}


def _minimum_energy_start(ns) -> float:
    """The start time of section 1's minimum-energy steering (the x(0) of the formulas)."""
    s = ns.after("fig-minimum-energy")
    return _start_time(s["steer"], s["x0"])


def _unit_radius() -> float:
    """Where ctrlnb's discrete stability test changes its verdict on |lambda| (bisection)."""
    lo, hi = 0.0, 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if is_stable_discrete(np.array([[mid]])) else (lo, mid)
    return 0.5 * (lo + hi)


def _rank_loss(make) -> list[complex]:
    """The values of K_u where det M_A of ``make(K_u)`` vanishes: the pair is affine in K_u
    (checked at a third value), so det M_A is a polynomial in K_u, solved exactly."""
    (A1, B1), (A2, B2), (A3, B3) = make(1.0), make(2.0), make(0.5)
    dA, dB = A2 - A1, B2 - B1
    assert np.allclose(A3, A1 - 0.5 * dA) and np.allclose(B3, B1 - 0.5 * dB), "not affine"
    k = sp.Symbol("K_u")
    exact = lambda M: sp.Matrix(M.tolist()).applyfunc(sp.nsimplify)   # noqa: E731
    A = exact(A1 - dA) + k * exact(dA)
    B = exact(B1 - dB) + k * exact(dB)
    roots = sp.Poly(sp.expand(sym.ctrb(A, B).det()), k).all_roots()
    return [complex(r) for r in roots]


def _uncoupled_k() -> float:
    """The stiffness at which cart 2 stops feeling cart 1: the root of the coupling entry of
    ``two_carts(k)``, linear in k."""
    c1, c2 = carts.two_carts(1.0)[0][3, 0], carts.two_carts(2.0)[0][3, 0]
    return 1.0 - c1 * (2.0 - 1.0) / (c2 - c1)


def _cart_numbers(k0: float) -> tuple[int, list[int]]:
    """(the cart the force pushes, the carts no input can move at k0), numbered from 1 as in
    the text (state [q1, q1', q2, q2'])."""
    A, B = carts.two_carts(k0)
    pushed = int(np.flatnonzero(B[:, 0])[0] // 2 + 1)
    U, s, _ = np.linalg.svd(ctrlnb.ctrb(A, B))
    unreached = U[:, int(np.sum(s > 1e-12 * s[0])):]                 # the left null space
    stuck = sorted({int(i // 2 + 1) for i in np.flatnonzero(np.abs(unreached).sum(axis=1) > 1e-9)})
    return pushed, stuck


@lru_cache(maxsize=1)
def _explorer_sliders() -> dict:
    """The explorer's sliders (the explorer cell is not run): name -> (min, max, step, value)."""
    ex = carts.explorer()
    return {c.name: (c.min, c.max, c.step, c.value) for c in ex.controls}


def _on_slider(md, phrase: str, slider: tuple, count: int):
    """The numbers of a phrase are positions of the slider: strictly inside its range."""
    lo, hi = slider[:2]
    md.less(phrase, [lo] * count)
    md.greater(phrase, [hi] * count)


def _energy_k2_ratio(ks, energies) -> float:
    """E k^2 at the smallest k over E k^2 at the next: 1 when E grows like 1/k^2."""
    order = np.argsort(ks)
    (k1, e1), (k2, e2) = [(ks[i], energies[i]) for i in order[:2]]
    return float(e1 * k1**2 / (e2 * k2**2))


# --------------------------------------------------------------------------- the cells


@check("01-2d86aa0b")
def _header(md, ns):
    """What you will learn: the discrete steering equation, indexed as section 1's steering
    simulation steps."""
    steps = _discrete_steps(ns)
    md.design(r"A^n x[{0}] = M_A\,[u[n-1];\dots;u[{0}]]$", [steps["x0"], steps["u"][0]])


@check("01-1f6caa3d")
def _what_controllability_means(md, ns):
    """Section 1: the definition and the discrete derivation."""
    t0, steps = _minimum_energy_start(ns), _discrete_steps(ns)
    md.design("initial state $x({0})$ and any", t0)
    md.design("takes the state from $x({0})$ to $x_f$ in finite time", t0)
    md.design("system $x[k+{1}] = A x[k] + B u[k]$ is", steps["one"])
    md.design(r"x[{0}] + \sum", steps["x0"])
    md.design(r"x[{0}] = A^", steps["x0"])
    md.design(r"B\,u[{0}] + A^", steps["u"][0])
    md.design(r"B\,u[{1}] + \dots", steps["u"][1])
    md.design(r"\vdots \\ u[{0}]\end", steps["u"][0])
    md.design("exists for every $x[{0}]$ and $x_f$", steps["x0"])


@check("01-5f40e86a")
def _sympy_derivation(md, ns):
    """The same derivation in sympy: a general third-order system stepped three times."""
    md.design("system ($n = {3}$: symbolic", ns["n"], ns["A_s"].shape[0])
    indices = [int(u.name[1:]) for u in ns["u_s"]]             # u0, u1, u2: u[0], u[1], u[2]
    # x[0] is the state the first input, u_s[0], acts on
    md.design("$x[{0}]$ and inputs $u[{0}], u[{1}], u[{2}]$", [indices[0], *indices])


@check("01-aed35779")
def _general_pair(md, ns):
    """The controllability matrix of a general second-order pair."""
    md.design("For $n = {2}$ the", ns["A2_s"].shape[0])


@check("01-860c849c")
def _numbers_substituted(md, ns):
    """The symbolic matrix with the spring-mass-damper-with-integrator numbers."""
    md.design("a {3}-state system", ns["A3"].shape[0])


@check("01-1331263b")
def _steer_in_n_steps(md, ns):
    """Reaching a target exactly in n steps, checked by simulation."""
    A, B = ns["examples"].spring_mass_damper()                 # discretised by the cell
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$", [-A[1, 1], -A[1, 0]])
    # a zero-order hold: Ad = e^{A dt}, Bd = int_0^dt e^{As} ds B, the top blocks of the
    # exponential of [[A, B], [0, 0]] dt
    n, dt = A.shape[0], ns["dt"]
    held = scipy.linalg.expm(np.block([[A, B], [np.zeros((B.shape[1], n + B.shape[1]))]]) * dt)
    md.holds("= u$ with a zero-order hold",
             B[1, 0] == 1.0 and A[0, 1] == 1.0 and np.allclose(ns["Ad"], held[:n, :n])
             and np.allclose(ns["Bd"], held[:n, n:]), f"A={A}, B={B}, Ad={ns['Ad']}, Bd={ns['Bd']}")
    md.design(r"($\Delta t = {0.5}$)", dt)
    resp, steps = ns["resp"], _discrete_steps(ns)
    md.design("from rest at ${0}$ to", resp.states[:, 0])
    md.design("$x_f = [{1}, {0}]$", ns["x_target"])
    md.design("(position {1}, velocity {0}) at step {2}, and",
             [*resp.states[:, -1], steps["target"]])


@check("01-eded2d37")
def _continuous_derivation(md, ns):
    """The continuous derivation, the Gramian and the minimum-energy input."""
    t0 = _minimum_energy_start(ns)
    md.design(r"x({0}) + \int_0^", t0)
    md.design(r"x({0}) = \begin", t0)
    md.design("${0}$ to $t_f$ for each power", t0)                 # the integrals start at t = 0
    md.design("x({0})$,\nreaches", t0)
    md.design("from rest at $x({0}) = [", t0)
    md.design("$x(0) = [{1}, {0}]$ to rest at the origin", ns["x0"])
    md.holds("to rest at the origin", np.allclose(ns["check"].x[-1], 0.0, atol=1e-8),
             f"x(T) = {ns['check'].x[-1]}")
    md.design("$T = {2}$:", ns["T"], ns["steer"].t[-1])


@check("01-59511cde")
def _pbh(md, ns):
    """Section 2: rank and the PBH test, the example with an uncontrollable mode."""
    A, B = ns["A_u"], ns["B_u"]
    md.design(r"{0}&{1}\\{-2}&{-3}\end", A.ravel())
    eigvals, eigvecs = np.linalg.eig(A)
    md.design("(modes ${-1}$ and ${-2}$)", np.sort(eigvals.real)[::-1])
    md.design(r"$B = [{1}, {-1}]^", B.ravel())
    along_b = [lam for lam, v in zip(eigvals, eigvecs.T, strict=True)
               if abs(v[0] * B[1, 0] - v[1] * B[0, 0]) < 1e-9]    # v parallel to B
    md.design("eigenvector of the mode ${-1}$", along_b)
    md.design("one, ${-2}$, is the mode", ctrlnb.uncontrollable_modes(A, B))


@check("01-30b1fa12")
def _lecture_systems(md, ns):
    """The lecture's M_A for the double integrator, and the lecture's systems."""
    M = ctrlnb.ctrb(ns["A"], ns["B"])
    md.design(r"{0}&{1}\\{1}&{0}\end", M.ravel())
    md.design("$, rank {2}. Every", np.linalg.matrix_rank(M))
    md.states("corrected in notebook {07};", "course")
    A4 = ns["lecture"]["with integrator and actuator"][0]
    md.design(r"the ${4}\times4$ matrix", A4.shape[0])


@check("01-7bbf1dd9")
def _canonical_form(md, ns):
    """The controllable canonical form of the transformed spring-mass-damper."""
    md.design("$s^2 + {2}s + {3}$", np.poly(ns["Ac"])[1:])
    md.states("- a_1]$ in notebook {02}:", "course")


@check("01-725e9b77")
def _output_controllability(md, ns):
    """Section 4: output controllability of section 2's system."""
    md.states("system of section {2} is still", "course")
    md.design("even though the mode ${-2}$ cannot",
             ctrlnb.uncontrollable_modes(ns["A_u"], ns["B_u"]))
    md.holds("is still output controllable",
             ctrlnb.is_output_controllable(ns["A_u"], ns["B_u"], ns["C_u"]), "not")


@check("01-bf12dfd9")
def _causes(md, ns):
    """Section 5: the notes' five causes of uncontrollability."""
    md.states("(notebook {07} appends actuator", "course")
    md.states("Only {1} makes the rank", "notes")                 # the notes' list items
    md.states("below). {4} adds nothing", "notes")
    md.states("{2} is a practical limit", "notes")
    md.states("{3} is not a cause at all", "notes")
    md.states("{5} is about the motion left", "notes")
    md.states("the actuator appended in notebook {07} leaves", "course")
    k_us = [args[0] for args, _ in
            _calls(ns, "63fd6af2", examples, "smd_with_integrator_and_actuator")]
    loss = _rank_loss(examples.smd_with_integrator_and_actuator)
    md.design("controllable for every $K_u > {0}$ (the input", np.real(loss), np.imag(loss))
    md.design(r"full rank because $K_u \neq {0}$;", np.real(loss), np.imag(loss))
    pairs = [examples.smd_with_integrator_and_actuator(k) for k in k_us]
    md.holds("the next cell checks a range of",
             min(k_us) > 0 and all(ctrlnb.is_controllable(A, B) for A, B in pairs),
             f"K_u = {k_us}")


@check("01-c8926d7d")
def _repeated_state(md, ns):
    """A repeated state: two identical tanks, and a redundant third state."""
    md.design("an uncontrollable mode at {0})", ctrlnb.uncontrollable_modes(ns["A_r"], ns["B_r"]))


@check("01-c3c7a663")
def _fading_coupling(md, ns):
    """A fading coupling: two carts joined by a spring of stiffness k."""
    runs = _calls(ns, "3fd69376", energy, "minimum_energy")          # (A, B, x0, xf, T)
    ks = np.array([args[0][3, 0] for args, _ in runs])               # A[3, 0] = k
    E = np.array([e for _, e in runs])
    pushed, stuck = _cart_numbers(ks[np.isinf(E)][0])
    md.design("acting on cart {1} only", pushed)
    md.design("at $k = {0}$ cart {2} cannot", [ks[np.isinf(E)][0], *stuck])
    sigma = _calls(ns, "3fd69376", carts, "smallest_singular_value")
    (k1, s1), (k2, s2) = sorted((args[0], s) for args, s in sigma if s > 0)[:2]
    md.exact(r"As $k \to {0}$ the smallest", k1 - s1 * (k2 - k1) / (s2 - s1))   # sigma = 0
    md.holds("shrinks like $k$", abs(s1 / k1 - 1) < 0.01 and abs(s2 / k2 - 1) < 0.01,
             f"sigma/k = {s1 / k1:.3g}, {s2 / k2:.3g}")
    md.design("move both carts\nby {1} m in", [args[3][[0, 2]] for args, _ in runs])
    md.design("in $T = {3}$ s grows", [args[4] for args, _ in runs])
    finite = np.isfinite(E) & (ks > 0)
    md.about("grows like ${1}/k^2$", _energy_k2_ratio(ks[finite], E[finite]))


@check("01-8b00fea8")
def _erratum_discrete_stability(md, ns):
    """Erratum 1.1: discrete stability is |lambda| < 1."""
    md.design("stability is |λ| < {1}, not", _unit_radius())
    md.design(r"**modulus** $|\lambda| < {1}$ (it lies", _unit_radius())
    md.states("not |Re λ| < {1}.", "notes")
    md.states("less than {1}, the states converge to {0}, for continuous system $x[k+{1}]",
              "notes")
    md.states("are less than {1}, the states $x$ of the system go to {0}", "notes")
    k, x, lam = ns["k"], ns["x"], ns["lam"]
    assert np.allclose(x[0], [1.0, 0.0]) and np.allclose(x[1], ns["A_spiral"] @ x[0])
    Ad = ns.after("b0c48f97")["Ad"]                                   # a stable discrete A
    assert is_stable_discrete(Ad)
    decayed = np.abs(np.linalg.matrix_power(Ad, 200)).max()
    md.design(r"$x[k] = A^k x[{0}] \to {0}$ for every $x[{0}]$", [k[0], decayed, k[0]])
    upper = lam[lam.imag > 0][0]
    md.design(r"${0.5} \pm {0.95}j$ passes", [upper.real, upper.imag])
    md.design(r"\lambda| = {0.5}$) but", np.abs(lam.real))
    md.exact(r"has $|\lambda| = {1.07}$", np.abs(lam))
    growth = (np.linalg.norm(x[-1]) / np.linalg.norm(x[0])) ** (1 / (k[-1] - k[0]))
    md.exact("spirals outwards like ${1.07}^k$", growth)


@check("01-8b8138d1")
def _erratum_discrete_solution(md, ns):
    """Erratum 1.2: the sum formula is the discrete solution."""
    md.states(r"x[{0}] + \sum", "notes")
    md.design("system $x[k+{1}] = Ax[k] + Bu[k]$.", _discrete_steps(ns)["one"])
    md.design(r"x({0}) + \int_0^t", _minimum_energy_start(ns))


@check("01-96646bd4")
def _erratum_output_controllability(md, ns):
    """Erratum 1.4: output controllability needs rank p."""
    md.states("the system of section {2} with", "course")
    md.design("($p = {1} < n = {2}$)", [ns["p"], ns["n"]])
    md.design("The rank is {1}, the", ns["rank"])
    y = ns["C_u"] @ ns["steer_y"].x.T
    md.design("here from {0} to {1}.", [y[0, 0], y[0, -1]])


@check("01-7e449a07")
def _erratum_invertible(md, ns):
    """Erratum 1.5: M_A is invertible only for a single input."""
    M_A = ns.after("b0c48f97")["M_A"]                   # section 1: one input, M_A square
    md.design("Only for $m = {1}$ is", M_A.shape[1] // M_A.shape[0])
    md.holds("is $n \\times nm$, not square", ns["M_two"].shape[0] != ns["M_two"].shape[1],
             f"M_A of shape {ns['M_two'].shape}")


@check("01-4b561dff")
def _erratum_continuous_derivation(md, ns):
    """Erratum 1.6: the continuous derivation integrates up to t_f."""
    md.states(r"x({0}) + \int_0^t", "notes")
    # the lower limit L for which the Cayley-Hamilton form gives x_f - e^{A t_f} x_0 for every
    # input c0 + c1 lambda
    L, lam_, u_l = sp.Symbol("L"), ns["lam_"], ns["u_l"]
    gap = sp.expand(ns["M_di"] * sp.Matrix([sp.integrate(a_i * u_l, (lam_, L, ns["t_f"]))
                                             for a_i in ns["a"]]) - ns["exact"])
    lower = sp.solve([c for e in gap for c in sp.Poly(e, ns["c0"], ns["c1"]).coeffs()], L,
                     dict=True)
    md.design("integral runs from ${0}$ to $t_f$", [float(s[L]) for s in lower])
    A_di = ns["A_di"]
    md.design("($n = {2}$, $A^2 = {0}$, so $a_0 = {1}$ and",
             [A_di.shape[0], float(max(abs(v) for v in A_di**2)), float(ns["a"][0])])
    md.holds("a_1 = t_f - \\lambda", sp.simplify(ns["a"][1] - (ns["t_f"] - lam_)) == 0,
             str(ns["a"][1]))


@check("01-bd629b0b")
def _erratum_zero_dynamics(md, ns):
    """Erratum 1.7: zero dynamics do not make a system uncontrollable."""
    A, B, C, held = ns["A_z"], ns["B_z"], ns["C_z"], ns["held"]
    y = held.x @ C.T
    md.exact("holding $y = {0}$ lets the other", y)
    md.design(r"$\ddot x + {3}\dot x + {2}x = u$", [-A[1, 1], -A[1, 0]])
    zero = np.real(_zeros(ns))
    md.design("zero at $s = +{1}$", zero)
    md.exact("Holding $y = {0}$ forces", y)
    # the input that holds y = 0: along C v = 0, v' = s v = A v + B u
    v = np.array([-C[0, 1], C[0, 0]])
    u_per_x1 = ((zero[0] * np.eye(2) - A) @ v)[1] / B[1, 0] / v[0]
    ratio = held.u[:, 0] / held.x[:, 0]                              # the simulated input
    md.close("it is $u = {6}x_1$", u_per_x1, ratio.min(), ratio.max())
    T = [args[4] for args, _ in _calls(ns, "5e7d94c9", energy, "minimum_energy")]
    md.design("to the origin in {2} s with finite", T)


def _zeros(ns):
    """The zeros of y/u of Erratum 1.7's plant, as the notebook computes them."""
    return ns["ct"].zeros(ns["plant_z"])


@check("01-fc90c46a")
def _erratum_slow_actuator(md, ns):
    """Erratum 1.8: a slow actuator does not make a system uncontrollable."""
    md.states("uncontrollable? ... {3}. Actuator", "notes")
    runs = _calls(ns, "05793dcd", energy, "minimum_energy")          # (A, B, x0, xf, T)
    k_us = np.array([-args[0][-1, -1] for args, _ in runs])          # A[-1, -1] = -K_u
    E = np.array([e for _, e in runs])
    A_p, B_p = ns["A_p"], ns["B_p"]
    loss = _rank_loss(lambda k: ns["augment_actuator"](A_p, B_p, k))
    md.design("pair for every $K_u > {0}$, however slow", np.real(loss), np.imag(loss))
    md.design(r"through $K_u \neq {0}$, and", np.real(loss), np.imag(loss))
    md.about("growing like ${1}/K_u^2$, but", _energy_k2_ratio(k_us, E))
    md.design("finite for every $K_u > {0}$, just", np.real(loss), np.imag(loss))
    md.holds("it stays finite", bool(np.all(np.isfinite(E))), f"E_min = {E}")
    md.states("coupling of section {5}.", "course")
    md.design("Only $K_u = {0}$, an actuator", np.real(loss), np.imag(loss))
    md.states("notebooks {03}-{07} with", "course")
    md.design("steered from $x = {1}$ to rest at the origin in $T = {2}$ s",
              [runs[0][0][2][0], runs[0][0][4]])
    md.holds("to rest at the origin",
             all(np.allclose(args[2][1:], 0) and np.allclose(args[3], 0) for args, _ in runs)
             and len({args[4] for args, _ in runs}) == 1, "another start, target or T")
    slowest = np.argsort(k_us)[:2]
    tenfold = E[slowest[0]] / E[slowest[1]]
    md.holds("costs about a hundred times the energy",
             np.isclose(k_us[slowest[1]] / k_us[slowest[0]], 10) and abs(tenfold / 100 - 1) < 0.05,
             f"{tenfold:.3g} times")
    md.about("energy (${1}/K_u^2$); none", _energy_k2_ratio(k_us, E))


@check("01-36fb6d11")
def _erratum_inputs_alike(md, ns):
    """Erratum 1.9: inputs that act alike do not by themselves make a system uncontrollable."""
    md.states("identical tanks of section {5})", "course")
    B = ns["B_alike"]
    md.design(r"$B = [b,\ {2}b]$", B[:, 1][B[:, 0] != 0] / B[:, 0][B[:, 0] != 0])


@check("01-ade966b1")
def _erratum_stable_eigenvalues(md, ns):
    """Erratum 1.10: stable eigenvalues bring the state to 0 only when the input dies out."""
    free, pushed, A = ns["free"], ns["pushed"], ns["A_p"]
    md.exact("bring the state to {0} only when", free.x[-1])
    md.states("parts, the states converge to {0}, for continuous", "notes")
    md.design("x({0})$ (with $u = {0}$)", [free.t[0], np.abs(free.u).max()])
    md.exact("keeps the state away from {0}: a", free.x[-1])
    md.holds("A persistent input keeps the state away",
             np.linalg.norm(pushed.x[-1]) > 0.1, f"x(20) = {pushed.x[-1]}")
    md.states("the regulator of notebook {02};", "course")
    md.states("and notebook {03} shows", "course")
    lam = np.linalg.eigvals(A)
    md.design(r"$\ddot x + {2}\dot x + {3}x = u$", [-A[1, 1], -A[1, 0]])
    md.design(r"(eigenvalues ${-1} \pm j\sqrt {2}$, stable)", [lam.real.max(), lam.imag.max()**2])
    md.design("from $x({0}) = [{1}, {0}]$, without", [free.t[0], *free.x[0]])
    u = pushed.x[-1, 0] / (-np.linalg.solve(A, ns["B_p"])[0, 0])     # x_eq = -A^-1 B u
    md.close("the constant input $u = {1}$.", u, np.abs(pushed.u).max())


@check("01-3228abe7")
def _erratum_steered_anywhere(md, ns):
    """Erratum 1.11: only a controllable system can be steered from any x(0) to any x_f."""
    t0 = _minimum_energy_start(ns)
    md.design("steered from any $x({0})$ to any", t0)
    md.states("So for any $x({0})$ and $x_f$", "notes")
    md.states("the system from $x({0})$ to $x_f$\"", "notes")
    md.design("input exists for every $x({0})$ and", t0)
    md.design("x({0})$ must lie", t0)
    md.states("the input of section {1}.", "course")
    md.states("two tanks of section {5}, filled", "course")
    runs = _calls(ns, "f050affa", energy, "minimum_energy")        # (A, B, x0, xf, T)
    both = [args for args, e in runs if np.isfinite(e)]
    md.design("Filling both to {1} in $T = {2}$ takes", [*np.unique(both[0][3]), both[0][4]])
    (W_args, W), = _calls(ns, "f050affa", energy, "gramian")
    md.design("because $W({2})$ has", W_args[2])
    md.design("has rank {1}.", np.linalg.matrix_rank(W))


@check("01-76dde794")
def _explore(md, ns):
    """Explore: a coupling that fades (the explorer's description)."""
    pushed, _ = _cart_numbers(1.0)
    md.design("force pushes cart {1} only", pushed)
    md.design("carts by {1} m, from rest", ns["TARGET"][[0, 2]])
    md.design("Slide $k$ towards {0}.", _explorer_sliders()["k"][0])


@check("01-e02b5121")
def _try_this(md, ns):
    """Try this."""
    sliders = _explorer_sliders()
    k_slider, T_slider = sliders["k"], sliders["T"]
    # 1. halving k: the suggested values are slider positions
    _on_slider(md, "Starting from $k = {0.32}$", k_slider, 1)
    _on_slider(md, "({0.16}, {0.08}, {0.04}, {0.02})", k_slider, 4)
    halved = [md.given("Starting from $k = {0.32}$"), md.given("({0.16}, 0.08"),
              md.given("0.16, {0.08}, 0.04"), md.given("0.08, {0.04}, 0.02"),
              md.given("0.04, {0.02})")]
    on_steps = (all(np.isclose(v / k_slider[2], round(v / k_slider[2])) for v in halved)
                and np.allclose(np.divide(halved[:-1], halved[1:]), 2))
    md.holds("halve $k$ a few times", on_steps, "off the slider's steps")
    T = T_slider[3]                                                  # the explorer's default
    small = [0.002, 0.001]
    sig = [carts.smallest_singular_value(k) for k in small]
    E = [energy.minimum_energy(*carts.two_carts(k), np.zeros(4), carts.TARGET, T) for k in small]
    md.about("factors they approach, {2} and {4}:", [sig[0] / sig[1], E[1] / E[0]])
    md.about(r"\propto {1}/k^2$", _energy_k2_ratio(small, E))
    md.states("/k^2$ (section {5}).", "course")
    pushed, stuck = _cart_numbers(_uncoupled_k())
    md.design("for cart {1} alone", pushed)
    ks = [md.given("at $k = {0.1}, 0.01"), md.given("0.1, {0.01}, 0.001$"),
          md.given("0.01, {0.001}$. Why")]
    T_alone = md.given("[1, 0, 0, 0], {3})`")
    alone = carts.TARGET * np.array([1.0, 1.0, 0.0, 0.0])            # cart 2 stays at 0
    E_alone = [energy.minimum_energy(*carts.two_carts(k), np.zeros(4), alone, T_alone)
               for k in ks]
    E_0 = energy.minimum_energy(*carts.two_carts(_uncoupled_k()), np.zeros(4), alone, T_alone)
    md.holds("Why does that energy stay finite", bool(np.all(np.isfinite(E_alone))), str(E_alone))
    md.design(r"finite as $k \to {0}$", _uncoupled_k())
    md.about("about {100} times the", np.array(E_alone) / E_0)
    md.exact("the {0.44} it takes", E_0)
    md.design("at $k = {0}$, where cart {2} does not feel cart {1}",
             [_uncoupled_k(), *stuck, pushed])
    md.design("(Cart {2} must end", stuck)
    # 2. a small k, T over the slider's range
    _on_slider(md, "(say {0.05})", k_slider, 1)
    md.design("move $T$ from {1} to {6}.", [T_slider[0], T_slider[1]])
    md.design("(Cart {2} can only", stuck)
    # 3.
    md.design("At $k = {0}$, which modes", _uncoupled_k())
    # 4. another B for section 2's A
    md.states("In section {2} replace", "course")
    md.design(r"replace $B = [{1}, {-1}]^", ns["B_u"].ravel())
    B_new = np.array([[md.given(r"by $B = [{1}, -2]")], [md.given(r"by $B = [1, {-2}]")]])
    modes = ctrlnb.uncontrollable_modes(ns["A_u"], B_new)
    md.holds("Which mode becomes uncontrollable", len(modes) == 1, f"modes {modes}")
    # 5. two complex pairs for Erratum 1.1: both pass the notes' test, one converges
    pairs = [(md.given(r"${0.9} \pm 0.5j$"), md.given(r"$0.9 \pm {0.5}j$")),
             (md.given(r"${-0.3} \pm 0.9j$"), md.given(r"$-0.3 \pm {0.9}j$"))]
    stable = [is_stable_discrete(np.array([[a, -b], [b, a]])) for a, b in pairs]
    md.holds("which converge?", sorted(stable) == [False, True]
             and all(abs(a) < 1 for a, _ in pairs), f"stable: {stable}")
    # 6. two tanks with different time constants
    md.states("example of section {5} different", "course")
    A_t, B_t = ns["A_t"], ns["B_t"]
    md.design("({-1}, -2)$, with", A_t[0, 0])
    A_new = np.diag([A_t[0, 0], md.given("(-1, {-2})$, with")])
    md.design("one pump $B = [{1}, {1}]^", B_t.ravel())
    md.holds("Is it controllable now?", ctrlnb.is_controllable(A_new, B_t), "not controllable")


@check("01-6df12d5f")
def _summary(md, ns):
    """Summary."""
    steps = _discrete_steps(ns)
    md.design(r"$x[n] - A^nx[{0}] = M_A[u[n-1];\dots;u[{0}]]$", [steps["x0"], steps["u"][0]])
    sigma = _calls(ns, "3fd69376", carts, "smallest_singular_value")
    (k1, s1), (k2, s2) = sorted((args[0], s) for args, s in sigma if s > 0)[:2]
    md.exact(r"(M_A) \to {0}$ and", k1 - s1 * (k2 - k1) / (s2 - s1), sigma[-1][1])
    md.design("(moving cart {2})", _cart_numbers(_uncoupled_k())[1])
    md.design(r"$|\lambda| < {1}$;", _unit_radius())
    for label in ("Errata: {1.1} discrete", "{1.2} the sum", "{1.3} $\\hat x", "{1.4} output",
                  "{1.5} with several", "{1.6} the continuous", "{1.7} zero dynamics",
                  "{1.8} a slow", "{1.9} inputs", "{1.10} with stable", "{1.11} only a"):
        md.states(label, "course")
    md.exact("the state goes to {0} only when", ns.after("52b26eae")["free"].x[-1])


# --------------------------------------------------------------------------- code comments


def _a_degree(expr, A_s) -> int:
    """The power of A in a term of the symbolic stepping: its total degree in A's entries."""
    return sp.Poly(sp.expand(expr), *A_s).total_degree()


def _sympy_steps(ns) -> tuple[int, dict]:
    """Section 1's symbolic stepping: the step x_n is (the power of A on x[0] once the inputs
    are 0) and the step each input symbol enters at (u[i] reaches x[n] through A^{n-1-i} B)."""
    A_s, u_s, x_n = ns["A_s"], ns["u_s"], ns["x_n"]
    free = x_n.subs({u: 0 for u in u_s})
    state = max(_a_degree(e, A_s) for e in free)
    enters = {u: state - 1 - max(_a_degree(e, A_s) for e in x_n.diff(u)) for u in u_s}
    return state, enters


def _input_steps(s, values) -> list[float]:
    """The step at which section 1's discrete simulation applies each of ``values``."""
    resp, dt = s["resp"], s["dt"]
    steps = resp.time / dt
    U = resp.inputs.reshape(-1, steps.size)[0]
    return [steps[np.flatnonzero(np.isclose(U, u))[0]] for u in values]


def _section_of(ns, cell: str) -> float:
    """The number of the numbered heading ("## 3. ...") the code cell ``cell`` is under."""
    number = np.nan
    for kind, cell_id in ns.run.order:
        if kind == "markdown":
            for line in ns.run.markdown[cell_id].splitlines():
                head, dot, _ = line.removeprefix("## ").partition(". ")
                if line.startswith("## ") and dot and head.isdigit():
                    number = float(head)
        elif cell_id == cell:
            return number
    raise KeyError(cell)


def _plant_coefficients(A, B) -> list[float]:
    """c and k of x'' + c x' + k x = u for a plant in companion form."""
    return list(-A[1, [1, 0]] / B[1, 0])


@comments("01-91635970")
def _comments_sympy_stepping(md, ns):
    """The sympy cell stepping a general third-order system n times."""
    state, enters = _sympy_steps(ns)
    md.design("# u[{0}], u[{1}], u[{2}]", [enters[u] for u in ns["u_s"]])
    md.design("# x[k+{1}] = A x[k] + B u[k]", state / len(range(ns["n"])),
             _discrete_steps(ns)["one"])
    # the input each column of M_A multiplies in rhs: d rhs / d u is that column
    M_s, rhs = ns["M_s"], ns["rhs"]
    by_column = [next(u for u in ns["u_s"] if sp.expand(rhs.diff(u) - M_s[:, j]) == sp.zeros(3, 1))
                 for j in range(M_s.shape[1])]
    md.design("# M_A [u[{2}]; u[{1}]; u[{0}]]", [enters[u] for u in by_column])


@comments("01-b0c48f97")
def _comments_steer_in_n_steps(md, ns):
    """The discrete steering to x_f in two steps, simulated with forced_response."""
    md.design("# [u[{1}], u[{0}]]", _input_steps(ns, ns["u_rev"]))
    resp, dt = ns["resp"], ns["dt"]
    md.design("the last one, at x[{2}], is never applied", resp.time[-1] / dt,
             _discrete_steps(ns)["target"])
    md.holds("is never applied", np.allclose(resp.states[:, -1], ns["x_target"]),
             f"x at the last step {resp.states[:, -1]}, not the target")


@comments("01-63fd6af2")
def _comments_lecture_actuator(md, ns):
    """The lecture's system with the actuator, over a range of K_u."""
    md.states("# notebook {07}'s actuator", "course")
    k_us = [args[0] for args, _ in
            _calls(ns, "63fd6af2", examples, "smd_with_integrator_and_actuator")]
    md.holds("slow to fast", bool(np.all(np.diff(k_us) > 0)), f"K_u = {k_us}")


@comments("01-fig-discrete-spiral")
def _comments_discrete_spiral(md, ns):
    """Erratum 1.1's discrete spiral: |Re lambda| < 1 but |lambda| > 1."""
    lam = ns["lam"]
    upper, lower = lam[lam.imag > 0][0], lam[lam.imag < 0][0]
    md.design("# eigenvalues {0.5} +- {0.95}j", [upper.real, upper.imag])
    md.design("# eigenvalues {0.5} +- {0.95}j", [lower.real, -lower.imag])
    x, A = ns["x"], ns["A_spiral"]
    later = [next(j for j in range(len(x)) if np.allclose(x[j], A @ x[m])) - m
             for m in range(len(x) - 1)]
    md.design("# x[k+{1}] = A x[k]", later)


@comments("01-b891498a")
def _comments_notes_sum(md, ns):
    """Erratum 1.2: the notes' sum with A, B and with Ad, Bd against the continuous x(k dt)."""
    (run,) = ns.run.calls("b891498a", None, ("simulate_lti",))["simulate_lti"]
    md.design("# continuous x(k dt), u = {1}", run.kwargs["u"])
    k, x0 = ns["k"], ns["x0"]

    def constant_input(F, G, x_k) -> tuple[float, bool]:
        """The u[i] of a sum x_k = F^k x0 + sum_i F^(k-i-1) G u[i], and whether it is one
        constant: the forced part parallel to the sum with u[i] = 1."""
        unit = sum(np.linalg.matrix_power(F, k - i - 1) @ G[:, 0] for i in range(k))
        forced = x_k - np.linalg.matrix_power(F, k) @ x0
        u = float(unit @ forced / (unit @ unit))
        return u, bool(np.allclose(forced, u * unit, rtol=0.0,
                                   atol=1e-9 * np.abs(forced).max()))

    # the sum each pass of the loop computes (A, B, then Ad, Bd), as it is at the pass's print
    passes = ns.run.calls("b891498a", builtins, ("print",), watch=("F", "G", "x_k"))["print"]
    assert len(passes) == 2, passes
    sums = [constant_input(*(c.watched[w] for w in ("F", "G", "x_k"))) for c in passes]
    md.design("# the notes' sum, u[i] = {1}", [u for u, _ in sums])
    md.holds("# the notes' sum, u[i]", all(constant for _, constant in sums),
             f"the loop's sums are not of one constant u[i]: {sums}")
    # and the u[i] for which the notes' sum with Ad, Bd gives the continuous x(k dt)
    u, constant = constant_input(ns["Ad"], ns["Bd"], ns["x_cont"])
    md.design("# the notes' sum, u[i] = {1}", u)
    md.holds("# the notes' sum, u[i]", constant, f"x_cont is no sum of one constant u[i]: {u}")


@comments("01-fig-similarity")
def _comments_similarity_simulation(md, ns):
    """Erratum 1.3: simulating x_hat = P x with the right and the notes' formulas."""
    P3 = ns.after("cf19f65e")["P"]                                  # section 3's P
    md.design("# P = [[{1}, {1}], [{1}, {2}]] from", P3.ravel())
    md.states("from section {3}", "course")
    md.holds("from section", np.array_equal(ns["P"], P3)
             and _section_of(ns, "cf19f65e") == md.given("from section {3}"),
             f"P = {ns['P'].tolist()}, section 3's cell is under {_section_of(ns, 'cf19f65e')}")


@comments("01-c6e77e5f")
def _comments_two_pumps(md, ns):
    """Erratum 1.5: the two tanks with a pump each, steered in two steps."""
    (args, _), = _calls(ns, "c6e77e5f", None, "c2d")
    md.design("sampled every {0.5} s", args[2])
    (steer_args, _), = _calls(ns, "c6e77e5f", energy, "steer_discrete")
    A, B, x0, x_f = (np.asarray(a, dtype=float) for a in steer_args)
    u = ns["u_two"]
    # the order of the rows that reaches x_f: the step each row is applied at
    order = [o for o in ((0, 1), (1, 0))
             if np.allclose(A @ (A @ x0 + B @ u[o[0]]) + B @ u[o[1]], x_f)]
    assert len(order) == 1, order
    md.design("# least-norm u[{0}], u[{1}]", [order[0].index(0), order[0].index(1)])
    md.design("({2} inputs each)", u.shape[1], B.shape[1])
    M = ns["M_two"]                                                  # M_A [u[1]; u[0]] = x_f
    d = x_f - A @ A @ x0
    first, second = order[0]
    md.holds("least-norm", np.allclose(np.linalg.pinv(M) @ d, np.r_[u[second], u[first]]),
             f"u = {u.tolist()}")


@comments("01-5e7d94c9")
def _comments_zero_dynamics(md, ns):
    """Erratum 1.7: a plant with a zero at +1, held at y = 0."""
    A, B, C, held = ns["A_z"], ns["B_z"], ns["C_z"], ns["held"]
    md.design("# x'' + {3}x' + {2}x = u", _plant_coefficients(A, B))
    zero = np.real(_zeros(ns))
    v = np.array([-C[0, 1], C[0, 0]])                               # along C v = 0
    u_per_x1 = ((zero[0] * np.eye(2) - A) @ v)[1] / B[1, 0] / v[0]
    ratio = held.u[:, 0] / held.x[:, 0]
    md.close("# u = {6} x1", u_per_x1, ratio.min(), ratio.max())


@comments("01-05793dcd")
def _comments_slow_actuator(md, ns):
    """Erratum 1.8: the spring-mass-damper with an actuator of falling K_u, and K_u = 0."""
    A_p, B_p = ns["A_p"], ns["B_p"]
    md.design("# x'' + {2}x' + {3}x = u", _plant_coefficients(A_p, B_p))
    # the K_u that A_0 is, on the line A_act(K_u) (affine in K_u)
    A1, A2 = ns["augment_actuator"](A_p, B_p, 1.0)[0], ns["augment_actuator"](A_p, B_p, 2.0)[0]
    dA = A2 - A1
    k_0 = 1.0 + float(np.sum((ns["A_0"] - A1) * dA) / np.sum(dA * dA))
    md.design("# K_u = {0}: u never moves", k_0)
    md.holds("u never moves", np.allclose(ns["A_0"], A1 + (k_0 - 1.0) * dA)
             and not np.any(ns["A_0"][-1]), f"A_0 = {ns['A_0'].tolist()}")


@comments("01-52b26eae")
def _comments_stable_eigenvalues(md, ns):
    """Erratum 1.10: the spring-mass-damper without an input and with u = 1."""
    A, B, free, pushed = ns["A_p"], ns["B_p"], ns["free"], ns["pushed"]
    md.design("# x'' + {2}x' + {3}x = u", _plant_coefficients(A, B))
    md.design("t_c)                  # u = {0}", np.abs(free.u).max())
    md.design("Step(1.0))   # u = {1}", pushed.u.min(), pushed.u.max())
    # the constant input x_eq is the equilibrium of: A x_eq + B u = 0
    md.design("# -A^-1 B u for u = {1}", -np.linalg.pinv(B) @ A @ ns["x_eq"])
